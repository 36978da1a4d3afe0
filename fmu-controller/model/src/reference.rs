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

impl Reference {
    /// y_ref, y_ref', y_ref'' at `t_s` seconds after the start.
    pub fn at(&self, t_s: f64) -> ReferenceValue {
        let w = 2.0 * std::f64::consts::PI * self.frequency_hz;
        let (sin, cos) = (w * t_s).sin_cos();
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
