//! The desired force y_ref(t) = B_d + A_d r(t) sin(2 pi f t) (Eq. 8) with a smooth start: the
//! amplitude envelope r(t) rises as (1 - cos(pi t / T_r)) / 2 over T_r = ramp_cycles / f, so the
//! test starts at the preload with continuous force, rate and (for whole ramp cycles) acceleration.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Reference {
    pub frequency_hz: f64,
    pub amplitude_n: f64,
    pub mean_n: f64,
    pub ramp_cycles: f64,
}

/// y_ref and its first two time derivatives at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ReferenceValue {
    pub force_n: f64,
    pub rate_n_per_s: f64,
    pub accel_n_per_s2: f64,
}

/// sin and cos of w t, advanced from the previous sample by the rotation through the step's
/// small angle instead of a libm call with full range reduction at every step.
///
/// The step's angle x = w (t - t_prev) < 0.1 goes through its Taylor series to x^9 (the
/// next term is below 3e-17 of the result); successive differences of sample times are
/// exact (Sterbenz), so the angles add up to w (t - t_anchor) up to one rounding each. A
/// fresh sin_cos every [`Phasor::ANCHOR_EVERY`] samples, on a larger or backward step and
/// at the first call bounds the accumulated rounding to about 1e-13.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Phasor {
    t_s: f64,
    sin: f64,
    cos: f64,
    /// Rotations since the last exact evaluation (0 = none yet).
    since_anchor: u32,
}

impl Phasor {
    pub const ANCHOR_EVERY: u32 = 1024;

    /// (sin, cos) of `w` `t_s`.
    pub fn at(&mut self, w: f64, t_s: f64) -> (f64, f64) {
        let x = w * (t_s - self.t_s);
        if x == 0.0 && self.since_anchor > 0 {
            // The same instant again (outputs read twice, a restored state): nothing moves,
            // and the anchors stay where an uninterrupted run puts them.
            return (self.sin, self.cos);
        }
        if self.since_anchor == 0
            || self.since_anchor >= Self::ANCHOR_EVERY
            || !(0.0..0.1).contains(&x)
        {
            let (sin, cos) = (w * t_s).sin_cos();
            *self = Self {
                t_s,
                sin,
                cos,
                since_anchor: 1,
            };
            return (sin, cos);
        }
        // Horner in x^2 with the factorials' reciprocals (multiplications, not divisions).
        let x2 = x * x;
        let sx = x
            * (1.0
                - x2 * (1.0 / 6.0)
                    * (1.0
                        - x2 * (1.0 / 20.0)
                            * (1.0 - x2 * (1.0 / 42.0) * (1.0 - x2 * (1.0 / 72.0)))));
        let cx = 1.0
            - x2 * 0.5
                * (1.0 - x2 * (1.0 / 12.0) * (1.0 - x2 * (1.0 / 30.0) * (1.0 - x2 * (1.0 / 56.0))));
        let (sin, cos) = (self.sin * cx + self.cos * sx, self.cos * cx - self.sin * sx);
        *self = Self {
            t_s,
            sin,
            cos,
            since_anchor: self.since_anchor + 1,
        };
        (sin, cos)
    }
}

impl Reference {
    /// y_ref, y_ref', y_ref'' at `t_s` seconds after the start.
    pub fn at(&self, t_s: f64) -> ReferenceValue {
        let w = 2.0 * std::f64::consts::PI * self.frequency_hz;
        self.with_phase(t_s, (w * t_s).sin_cos())
    }

    /// [`Reference::at`] with sin and cos of the phase from `phasor`, for a sequence of
    /// samples.
    pub fn at_with(&self, t_s: f64, phasor: &mut Phasor) -> ReferenceValue {
        let w = 2.0 * std::f64::consts::PI * self.frequency_hz;
        self.with_phase(t_s, phasor.at(w, t_s))
    }

    fn with_phase(&self, t_s: f64, (sin, cos): (f64, f64)) -> ReferenceValue {
        let w = 2.0 * std::f64::consts::PI * self.frequency_hz;
        let ramp_s = self.ramp_cycles / self.frequency_hz;
        let (r, r1, r2) = if t_s <= 0.0 {
            (if ramp_s > 0.0 { 0.0 } else { 1.0 }, 0.0, 0.0)
        } else if t_s < ramp_s {
            let k = std::f64::consts::PI / ramp_s;
            let (s, c) = (k * t_s).sin_cos();
            (0.5 * (1.0 - c), 0.5 * k * s, 0.5 * k * k * c)
        } else {
            (1.0, 0.0, 0.0)
        };
        let a = self.amplitude_n;
        ReferenceValue {
            force_n: self.mean_n + a * r * sin,
            rate_n_per_s: a * (r1 * sin + r * w * cos),
            accel_n_per_s2: a * (r2 * sin + 2.0 * r1 * w * cos - r * w * w * sin),
        }
    }

    /// Whether load cycle `index` (0-based) lies inside the start ramp.
    pub fn is_ramp_cycle(&self, index: u64) -> bool {
        (index as f64) < self.ramp_cycles.ceil()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper() -> Reference {
        Reference {
            frequency_hz: 1.0,
            amplitude_n: 3000.0,
            mean_n: 5000.0,
            ramp_cycles: 3.0,
        }
    }

    #[test]
    fn starts_at_the_preload_and_reaches_eq_8_after_the_ramp() {
        let r = paper();
        let v0 = r.at(0.0);
        assert_eq!(v0.force_n, 5000.0);
        assert_eq!(v0.rate_n_per_s, 0.0);
        let t = 3.25;
        let v = r.at(t);
        let w = 2.0 * std::f64::consts::PI;
        assert!((v.force_n - (5000.0 + 3000.0 * (w * t).sin())).abs() < 1e-9);
        assert!((v.accel_n_per_s2 + 3000.0 * w * w * (w * t).sin()).abs() < 1e-6);
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let r = paper();
        let d = 1e-5;
        for &t in &[0.3, 1.1, 2.7, 2.99, 3.5] {
            let (a, b, c) = (r.at(t - d), r.at(t), r.at(t + d));
            let rate = (c.force_n - a.force_n) / (2.0 * d);
            let accel = (c.force_n - 2.0 * b.force_n + a.force_n) / (d * d);
            assert!(
                (rate - b.rate_n_per_s).abs() < 1e-3,
                "t = {t}: {rate} vs {}",
                b.rate_n_per_s
            );
            assert!(
                (accel - b.accel_n_per_s2).abs() < 5.0,
                "t = {t}: {accel} vs {}",
                b.accel_n_per_s2
            );
        }
    }

    #[test]
    fn the_phasor_follows_sin_cos_over_a_long_test() {
        // 1 kHz samples of a 1 Hz test up to t = 1.3e5 s, the 130 000-cycle test's end,
        // against libm's sin_cos(w t), whose argument w t is itself rounded by up to
        // |w t| 2^-53 (1e-10 rad at the end): the rotations add nothing beyond that.
        let w = std::f64::consts::TAU;
        let mut phasor = Phasor::default();
        let mut worst: f64 = 0.0;
        for n in (0..2_000_000u64).chain(129_000_000..130_000_000) {
            let t = n as f64 * 1e-3;
            let (s, c) = phasor.at(w, t);
            let (es, ec) = (w * t).sin_cos();
            let allowed = 1e-13 + (w * t) * f64::EPSILON;
            worst = worst.max(((s - es).abs()).max((c - ec).abs()) / allowed);
        }
        assert!(worst <= 1.0, "{worst} of the allowed difference");
        // 5 Hz, the step changing from 1 ms to 0.25 ms, then a jump back in time.
        let w = 5.0 * std::f64::consts::TAU;
        let mut phasor = Phasor::default();
        let mut worst: f64 = 0.0;
        let times = (0..20_000u32)
            .map(|n| f64::from(n) * 1e-3)
            .chain((0..80_000u32).map(|n| 20.0 + f64::from(n) * 2.5e-4));
        for t in times {
            let (s, c) = phasor.at(w, t);
            let (es, ec) = (w * t).sin_cos();
            let allowed = 1e-13 + (w * t) * f64::EPSILON;
            worst = worst.max(((s - es).abs()).max((c - ec).abs()) / allowed);
        }
        assert!(worst <= 1.0, "{worst} of the allowed difference");
        assert_eq!(
            phasor.at(w, 0.25),
            (w * 0.25).sin_cos(),
            "a backward step is exact"
        );
    }

    #[test]
    fn no_ramp_means_full_amplitude_from_the_start() {
        let r = Reference {
            ramp_cycles: 0.0,
            ..paper()
        };
        assert!((r.at(0.25).force_n - 8000.0).abs() < 1e-9);
        assert!(!r.is_ramp_cycle(0));
        assert!(paper().is_ramp_cycle(2));
        assert!(!paper().is_ramp_cycle(3));
    }
}
