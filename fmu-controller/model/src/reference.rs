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
    /// Load cycles the preload is held before the ramp starts (an autoclave's
    /// pressurization): r = 0 until then.
    pub hold_cycles: f64,
    /// The force at the start, N: the mean rises from it to `mean_n` with the amplitude's
    /// envelope (B_d itself in a constant-force test; a K-controlled test's mean follows
    /// from its ΔK and R).
    pub preload_n: f64,
}

/// y_ref and its first two time derivatives at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ReferenceValue {
    pub force_n: f64,
    pub rate_n_per_s: f64,
    pub accel_n_per_s2: f64,
}

/// A force wave B + a sin(w t) + b cos(w t): the level of y_ref, or of the command a
/// compensator puts in its place, N.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Level {
    pub mean_n: f64,
    /// a: the amplitude in phase with sin(w t).
    pub in_phase_n: f64,
    /// b: the amplitude in phase with cos(w t) (a phase lead of atan2(b, a)).
    pub quadrature_n: f64,
}

impl Level {
    /// The amplitude sqrt(a^2 + b^2), N.
    pub fn amplitude_n(&self) -> f64 {
        self.in_phase_n.hypot(self.quadrature_n)
    }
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
        let w = self.angular_frequency();
        self.with_phase(t_s, (w * t_s).sin_cos())
    }

    /// [`Reference::at`] with sin and cos of the phase from `phasor`, for a sequence of
    /// samples.
    pub fn at_with(&self, t_s: f64, phasor: &mut Phasor) -> ReferenceValue {
        self.with_phase(t_s, phasor.at(self.angular_frequency(), t_s))
    }

    /// w = 2 pi f, rad/s.
    pub fn angular_frequency(&self) -> f64 {
        2.0 * std::f64::consts::PI * self.frequency_hz
    }

    /// The desired level: B_d and A_d in phase with sin(w t).
    pub fn level(&self) -> Level {
        Level {
            mean_n: self.mean_n,
            in_phase_n: self.amplitude_n,
            quadrature_n: 0.0,
        }
    }

    /// y_ref at `t_s` for sin and cos of w t.
    pub fn with_phase(&self, t_s: f64, phase: (f64, f64)) -> ReferenceValue {
        self.at_level(t_s, phase, &self.level())
    }

    /// The force `level` under the start ramp at `t_s` for sin and cos of w t: what a
    /// compensator commands in place of y_ref.
    pub fn at_level(&self, t_s: f64, (sin, cos): (f64, f64), level: &Level) -> ReferenceValue {
        let w = self.angular_frequency();
        let ramp_s = self.ramp_cycles / self.frequency_hz;
        let hold_s = self.hold_cycles / self.frequency_hz;
        let t_s = t_s - hold_s;
        let (r, r1, r2) = if t_s <= 0.0 && (ramp_s > 0.0 || hold_s > 0.0) {
            (0.0, 0.0, 0.0)
        } else if t_s <= 0.0 {
            (if ramp_s > 0.0 { 0.0 } else { 1.0 }, 0.0, 0.0)
        } else if t_s < ramp_s {
            let k = std::f64::consts::PI / ramp_s;
            let (s, c) = (k * t_s).sin_cos();
            (0.5 * (1.0 - c), 0.5 * k * s, 0.5 * k * k * c)
        } else {
            (1.0, 0.0, 0.0)
        };
        // r (a sin + b cos) and its derivatives by the product rule: the cos wave is the sin
        // wave a quarter cycle on (sin -> cos, cos -> -sin). Written as a * (...) + b * (...)
        // so that the desired level (b = 0) rounds exactly as y_ref always has.
        let (a, b) = (level.in_phase_n, level.quadrature_n);
        // The mean's rise from the preload, (1 - r) (preload - mean): exactly 0 where the
        // test starts at its mean.
        let rise = self.preload_n - self.mean_n;
        ReferenceValue {
            force_n: level.mean_n + a * r * sin + b * r * cos + rise * (1.0 - r),
            rate_n_per_s: a * (r1 * sin + r * w * cos) + b * (r1 * cos - r * w * sin) - rise * r1,
            accel_n_per_s2: a * (r2 * sin + 2.0 * r1 * w * cos - r * w * w * sin)
                + b * (r2 * cos - 2.0 * r1 * w * sin - r * w * w * cos)
                - rise * r2,
        }
    }

    /// Whether load cycle `index` (0-based) lies inside the start ramp.
    pub fn is_ramp_cycle(&self, index: u64) -> bool {
        (index as f64) < (self.hold_cycles + self.ramp_cycles).ceil()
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
            hold_cycles: 0.0,
            preload_n: 5000.0,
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
    fn a_level_with_a_phase_lead_is_the_shifted_sine_and_its_derivatives() {
        // B + A sin(w t + phi) = B + A cos(phi) sin(w t) + A sin(phi) cos(w t).
        let r = paper();
        let (amplitude, phi) = (3600.0_f64, 0.3_f64);
        let level = Level {
            mean_n: 5100.0,
            in_phase_n: amplitude * phi.cos(),
            quadrature_n: amplitude * phi.sin(),
        };
        assert!((level.amplitude_n() - amplitude).abs() < 1e-9);
        let w = 2.0 * std::f64::consts::PI;
        for &t in &[3.1, 4.37, 7.9] {
            let v = r.at_level(t, (w * t).sin_cos(), &level);
            let x = w * t + phi;
            assert!((v.force_n - (5100.0 + amplitude * x.sin())).abs() < 1e-9);
            assert!((v.rate_n_per_s - amplitude * w * x.cos()).abs() < 1e-8);
            assert!((v.accel_n_per_s2 + amplitude * w * w * x.sin()).abs() < 1e-6);
        }
        // Inside the ramp the envelope multiplies the wave: compare with finite differences.
        let d = 1e-5;
        let at = |t: f64| r.at_level(t, (w * t).sin_cos(), &level);
        for &t in &[0.4, 1.7, 2.95] {
            let rate = (at(t + d).force_n - at(t - d).force_n) / (2.0 * d);
            let accel = (at(t + d).force_n - 2.0 * at(t).force_n + at(t - d).force_n) / (d * d);
            assert!((rate - at(t).rate_n_per_s).abs() < 1e-3, "t = {t}");
            assert!((accel - at(t).accel_n_per_s2).abs() < 5.0, "t = {t}");
        }
        assert_eq!(r.at_level(3.3, (w * 3.3).sin_cos(), &r.level()), r.at(3.3));
    }

    #[test]
    fn a_mean_away_from_the_preload_rises_with_the_envelope() {
        // Preload 1 kN, mean 5 kN: y_ref starts at the preload at rest and is Eq. 8 after
        // the ramp; rate and acceleration match finite differences inside it.
        let r = Reference {
            preload_n: 1000.0,
            ..paper()
        };
        let v0 = r.at(0.0);
        assert_eq!((v0.force_n, v0.rate_n_per_s), (1000.0, 0.0));
        let w = 2.0 * std::f64::consts::PI;
        let t = 3.4;
        assert!((r.at(t).force_n - (5000.0 + 3000.0 * (w * t).sin())).abs() < 1e-9);
        let d = 1e-5;
        for &t in &[0.3, 1.5, 2.9] {
            let rate = (r.at(t + d).force_n - r.at(t - d).force_n) / (2.0 * d);
            let accel =
                (r.at(t + d).force_n - 2.0 * r.at(t).force_n + r.at(t - d).force_n) / (d * d);
            assert!((rate - r.at(t).rate_n_per_s).abs() < 1e-3, "t = {t}");
            assert!((accel - r.at(t).accel_n_per_s2).abs() < 5.0, "t = {t}");
        }
    }

    #[test]
    fn a_hold_keeps_the_preload_and_then_starts_the_ramp() {
        // Held 5 cycles at 1 Hz: the preload exactly, then the paper's ramp 5 s later.
        let held = Reference {
            hold_cycles: 5.0,
            ..paper()
        };
        for t in [0.0, 1.25, 4.999] {
            let v = held.at(t);
            assert_eq!(
                (v.force_n, v.rate_n_per_s, v.accel_n_per_s2),
                (5000.0, 0.0, 0.0)
            );
        }
        for t in [5.3, 6.7, 9.1] {
            let (a, b) = (held.at(t), paper().at(t - 5.0));
            assert!((a.force_n - b.force_n).abs() < 1e-6, "{t}");
        }
        assert!(held.is_ramp_cycle(7) && !held.is_ramp_cycle(8));
        // A hold that ends mid-cycle: the wave keeps its phase from t = 0 (the cycles the
        // master counts), and the envelope starts from 0 there, so force and rate stay
        // continuous across the hold's end.
        let half = Reference {
            hold_cycles: 2.5,
            ..paper()
        };
        let (before, after) = (half.at(2.5 - 1e-6), half.at(2.5 + 1e-6));
        assert!((before.force_n - after.force_n).abs() < 1e-3);
        assert!((before.rate_n_per_s - after.rate_n_per_s).abs() < 1e-3);
        let later = half.at(2.5 + 3.0 + 0.25);
        assert!(
            (later.force_n - (5000.0 + 3000.0 * (std::f64::consts::TAU * 5.75).sin())).abs() < 1e-6
        );
        assert!(half.is_ramp_cycle(5) && !half.is_ramp_cycle(6));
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
