//! Measurement noise of the load cell (y) and of the actuator-force signal (mu): white Gaussian
//! samples, one per communication step, from a seeded generator so that runs repeat exactly.
//! The paper's estimator lives on the small difference v - y (docs/equations.md, correction 4); noise is
//! what shows how well a machine's estimator is conditioned.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SensorParams {
    /// Standard deviation of the load-cell noise, N.
    pub force_noise: f64,
    /// Standard deviation of the noise on mu, in mu's unit.
    pub actuator_noise: f64,
    pub seed: i32,
    /// Zero offset of the load cell, N (added to every reading of y).
    pub force_offset_n: f64,
}

impl Default for SensorParams {
    fn default() -> Self {
        Self {
            force_noise: 0.0,
            actuator_noise: 0.0,
            seed: 1,
            force_offset_n: 0.0,
        }
    }
}

/// The current noise samples and the generator's state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sensors {
    state: u64,
    pub force_n: f64,
    pub actuator: f64,
}

impl Sensors {
    pub fn new(params: &SensorParams) -> Self {
        // splitmix64 of the seed: any seed, including 0, gives a good xorshift state.
        let mut z = (params.seed as u64).wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        let mut s = Self {
            state: (z ^ (z >> 31)) | 1,
            force_n: 0.0,
            actuator: 0.0,
        };
        s.sample(params);
        s
    }

    /// xorshift64*: a uniform in (0, 1).
    fn uniform(&mut self) -> f64 {
        self.state ^= self.state >> 12;
        self.state ^= self.state << 25;
        self.state ^= self.state >> 27;
        let bits = self.state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
        (bits as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// Draw the next pair of samples (Box-Muller).
    pub fn sample(&mut self, params: &SensorParams) {
        if params.force_noise == 0.0 && params.actuator_noise == 0.0 {
            self.force_n = 0.0;
            self.actuator = 0.0;
            return;
        }
        let (u1, u2) = (self.uniform(), self.uniform());
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (2.0 * std::f64::consts::PI * u2).sin_cos();
        self.force_n = params.force_noise * r * c;
        self.actuator = params.actuator_noise * r * s;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_have_the_asked_standard_deviation_and_repeat_per_seed() {
        let p = SensorParams {
            force_noise: 2.0,
            actuator_noise: 0.5,
            seed: 7,
            force_offset_n: 0.0,
        };
        let mut s = Sensors::new(&p);
        let n = 200_000;
        let (mut sum, mut sq, mut sq2) = (0.0, 0.0, 0.0);
        for _ in 0..n {
            s.sample(&p);
            sum += s.force_n;
            sq += s.force_n * s.force_n;
            sq2 += s.actuator * s.actuator;
        }
        let n = f64::from(n);
        assert!((sum / n).abs() < 0.02);
        assert!(((sq / n).sqrt() / 2.0 - 1.0).abs() < 0.01);
        assert!(((sq2 / n).sqrt() / 0.5 - 1.0).abs() < 0.01);
        let (mut a, mut b) = (Sensors::new(&p), Sensors::new(&p));
        for _ in 0..10 {
            a.sample(&p);
            b.sample(&p);
            assert_eq!(a.force_n.to_bits(), b.force_n.to_bits());
        }
        let off = SensorParams::default();
        let quiet = Sensors::new(&off);
        assert_eq!((quiet.force_n, quiet.actuator), (0.0, 0.0));
    }
}
