//! The rod seal's friction identified from the test itself (docs/machines.md, "The
//! autoclave"): outside the vessel the load cell reads the specimen's force plus the seal's
//! friction against the rod's motion, and the actuator's displacement transducer reads the
//! rod. Over a load cycle the elastic specimen puts the cell's reading on a line in z; the
//! friction opens it into a loop. Each cycle's least squares of
//!
//! ```text
//! y + p A_end = a + K z + F s,   s = the direction of motion (the reference's, smoothed)
//! ```
//!
//! gives F, the friction at the cycle's pressure; the next cycle uses it.

use serde::{Deserialize, Serialize};

/// A cycle's fit needs the direction to have swung both ways: the mean of s² at least this.
const MIN_EXCITATION: f64 = 0.25;

/// One cycle's normal equations, about the cycle's first sample (for conditioning).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
struct Sums {
    origin: (f64, f64),
    n: f64,
    /// Sums of z, s, z², z s, s², y, z y, s y (y and z about the origin).
    z: f64,
    s: f64,
    zz: f64,
    zs: f64,
    ss: f64,
    y: f64,
    zy: f64,
    sy: f64,
}

impl Sums {
    fn take(&mut self, y: f64, z: f64, s: f64) {
        if self.n == 0.0 {
            self.origin = (y, z);
        }
        let (y, z) = (y - self.origin.0, z - self.origin.1);
        self.n += 1.0;
        self.z += z;
        self.s += s;
        self.zz += z * z;
        self.zs += z * s;
        self.ss += s * s;
        self.y += y;
        self.zy += z * y;
        self.sy += s * y;
    }

    /// F of the least squares y = a + K z + F s (Cramer's rule on the 3 x 3 system), where
    /// the cycle excited it.
    fn friction_n(&self) -> Option<f64> {
        if self.n < 10.0 || self.ss < MIN_EXCITATION * self.n {
            return None;
        }
        let m = [
            [self.n, self.z, self.s],
            [self.z, self.zz, self.zs],
            [self.s, self.zs, self.ss],
        ];
        let b = [self.y, self.zy, self.sy];
        let det = |m: &[[f64; 3]; 3]| {
            m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
        };
        let d = det(&m);
        let mut with_b = m;
        for (row, value) in with_b.iter_mut().zip(b) {
            row[2] = value;
        }
        let f = det(&with_b) / d;
        (d.abs() > 0.0 && f.is_finite()).then_some(f)
    }
}

/// The identification over the run: the cycle under way and the last cycle's F.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SealIdentifier {
    cycle: i64,
    sums: Sums,
    estimate_n: Option<f64>,
    fitted_cycles: u32,
}

impl SealIdentifier {
    /// Take a sample of cycle `cycle`: the cell's reading with the end load added back, the
    /// displacement and the direction of motion. A new cycle fits the one before.
    pub fn take(&mut self, cycle: i64, y_plus_end_load: f64, z: f64, direction: f64) {
        if cycle != self.cycle {
            if let Some(f) = self.sums.friction_n() {
                self.estimate_n = Some(f.max(0.0));
                self.fitted_cycles += 1;
            }
            self.sums = Sums::default();
            self.cycle = cycle;
        }
        self.sums.take(y_plus_end_load, z, direction);
    }

    /// The friction of the last fitted cycle, N.
    pub fn estimate_n(&self) -> Option<f64> {
        self.estimate_n
    }

    pub fn fitted_cycles(&self) -> u32 {
        self.fitted_cycles
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cycles_loop_gives_the_friction_that_opened_it() {
        // y = 5 kN + 3.5e6 z' + 420 N sign(z') - 9.4 kN, sampled over a 10 s cycle at 1 ms,
        // with the direction smoothed as the controller's (tanh of the rate over 5 % of its
        // peak), and the identifier fed y + p A_end.
        let mut id = SealIdentifier::default();
        for cycle in 0..3i64 {
            for k in 0..10_000 {
                let t = cycle as f64 * 10.0 + k as f64 * 1e-3;
                let w = std::f64::consts::TAU * 0.1;
                let force = 5000.0 + 3000.0 * (w * t).sin();
                let rate = 3000.0 * w * (w * t).cos();
                let direction = (rate / (0.05 * 3000.0 * w)).tanh();
                let z = force / 3.5e6;
                let cell = force + 420.0 * direction - 9424.8;
                id.take(cycle, cell + 9424.8, z, direction);
            }
        }
        id.take(3, 0.0, 0.0, 0.0);
        let f = id.estimate_n().unwrap();
        assert!((f - 420.0).abs() < 1e-6, "{f}");
        assert_eq!(id.fitted_cycles(), 3);
    }

    #[test]
    fn a_held_force_identifies_nothing() {
        let mut id = SealIdentifier::default();
        for k in 0..5000 {
            id.take(0, 5000.0, 1.4e-3 + k as f64 * 1e-12, 0.0);
        }
        id.take(1, 5000.0, 1.4e-3, 0.0);
        assert_eq!(id.estimate_n(), None);
    }
}
