//! Cycle-by-cycle compensators of the kind commercial fatigue controllers run on top of their
//! loop: they measure each completed load cycle of the force and correct the level of the
//! command the law follows in the next one (docs/equations.md, compensators).
//!
//! - Peak-valley compensation (PVC): the command's peak and valley move by a gain times the
//!   feedback's peak and valley errors; it needs no model and works on any waveform shape.
//! - Amplitude-phase control (APC): the first harmonic and the mean of the feedback, against
//!   the desired ones, correct the command's complex amplitude (amplitude and phase) and mean.
//!
//! Both learn only on cycles at the full test level, keep every correction within a bound
//! (a fraction of the desired amplitude, so that a broken specimen or a lost feedback cannot
//! drive the command without limit), and start again from the desired level when it changes.

use model_api::ModelError;
use serde::{Deserialize, Serialize};

use crate::reference::Level;

/// Values of the `compensator` parameter.
pub const COMPENSATOR_NONE: i32 = 0;
pub const COMPENSATOR_PEAK_VALLEY: i32 = 1;
pub const COMPENSATOR_AMPLITUDE_PHASE: i32 = 2;

/// Which compensator corrects the command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Kind {
    None,
    PeakValley,
    AmplitudePhase,
}

impl Kind {
    pub fn from_code(code: i32) -> Result<Self, ModelError> {
        match code {
            COMPENSATOR_NONE => Ok(Kind::None),
            COMPENSATOR_PEAK_VALLEY => Ok(Kind::PeakValley),
            COMPENSATOR_AMPLITUDE_PHASE => Ok(Kind::AmplitudePhase),
            other => Err(ModelError::InvalidParameter {
                name: "compensator".into(),
                reason: format!(
                    "{other} is not a compensator (0 = none, 1 = peak-valley, 2 = amplitude-phase)"
                ),
            }),
        }
    }
}

/// A compensator's tuning.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    pub kind: Kind,
    /// Fraction of a cycle's error corrected in the next cycle (0 < g <= 1).
    pub gain: f64,
    /// The largest correction, as a fraction of the desired amplitude.
    pub limit: f64,
}

/// What one load cycle of the feedback showed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct CycleSums {
    index: i64,
    peak_n: f64,
    valley_n: f64,
    /// Integrals over the cycle of y, y sin(w t), y cos(w t) and of dt.
    force_n_s: f64,
    sin_n_s: f64,
    cos_n_s: f64,
    duration_s: f64,
}

impl CycleSums {
    fn new(index: i64) -> Self {
        Self {
            index,
            peak_n: f64::NEG_INFINITY,
            valley_n: f64::INFINITY,
            force_n_s: 0.0,
            sin_n_s: 0.0,
            cos_n_s: 0.0,
            duration_s: 0.0,
        }
    }

    fn take(&mut self, force_n: f64, (sin, cos): (f64, f64), step_s: f64) {
        if force_n > self.peak_n {
            self.peak_n = force_n;
        }
        if force_n < self.valley_n {
            self.valley_n = force_n;
        }
        self.force_n_s += force_n * step_s;
        self.sin_n_s += force_n * sin * step_s;
        self.cos_n_s += force_n * cos * step_s;
        self.duration_s += step_s;
    }

    /// The cycle's mean and first harmonic (y = Y0 + a sin + b cos + higher harmonics).
    fn fundamental(&self) -> Level {
        let t = self.duration_s;
        Level {
            mean_n: self.force_n_s / t,
            in_phase_n: 2.0 * self.sin_n_s / t,
            quadrature_n: 2.0 * self.cos_n_s / t,
        }
    }
}

/// The per-cycle state of a compensator: the command level it learned, the desired level it
/// learned it for, and the sums of the cycle under way.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Compensator {
    settings: Settings,
    desired: Level,
    command: Level,
    cycle: Option<CycleSums>,
    /// Cycles whose measurement corrected the command.
    corrections: u64,
}

impl Compensator {
    pub fn new(settings: Settings, desired: Level) -> Self {
        Self {
            settings,
            desired,
            command: desired,
            cycle: None,
            corrections: 0,
        }
    }

    pub fn kind(&self) -> Kind {
        self.settings.kind
    }

    /// The level the law commands in the cycle under way.
    pub fn command(&self) -> Level {
        self.command
    }

    pub fn corrections(&self) -> u64 {
        self.corrections
    }

    /// Take the sample `force_n` of cycle `index` at the phase (sin, cos) of w t, held for
    /// `step_s`. `desired` is that cycle's desired level, `full_level` whether the cycle
    /// runs at it (not the start ramp). The first sample of a new cycle closes the last one.
    pub fn observe(
        &mut self,
        index: i64,
        force_n: f64,
        phase: (f64, f64),
        step_s: f64,
        desired: Level,
        full_level: bool,
    ) {
        if self.settings.kind == Kind::None {
            return;
        }
        if desired != self.desired || !full_level {
            // A new test level (or the ramp to it): what was learned belongs to another.
            self.desired = desired;
            self.command = desired;
            self.cycle = None;
        }
        if !full_level {
            return;
        }
        match self.cycle {
            Some(c) if c.index == index => {}
            Some(c) if c.index + 1 == index => {
                self.correct(&c);
                self.cycle = Some(CycleSums::new(index));
            }
            // The first cycle seen at this level, or one after a gap (a restored state from
            // elsewhere, a skipped cycle): measured from its next start only if incomplete.
            _ => self.cycle = Some(CycleSums::new(index)),
        }
        if let Some(c) = self.cycle.as_mut() {
            c.take(force_n, phase, step_s);
        }
    }

    /// Correct the command by the completed cycle `c`, within the bounds.
    fn correct(&mut self, c: &CycleSums) {
        let Settings { kind, gain, limit } = self.settings;
        let d = self.desired;
        let bound_n = limit * d.amplitude_n();
        let c_level = self.command;
        let next = match kind {
            Kind::None => return,
            Kind::PeakValley => {
                // Peak and valley corrections from the command's own: P_c = B_c + A_c.
                let (peak_d, valley_d) = (d.mean_n + d.in_phase_n, d.mean_n - d.in_phase_n);
                let peak_c = c_level.mean_n + c_level.in_phase_n + gain * (peak_d - c.peak_n);
                let valley_c = c_level.mean_n - c_level.in_phase_n + gain * (valley_d - c.valley_n);
                let peak_c = peak_d + (peak_c - peak_d).clamp(-bound_n, bound_n);
                let valley_c = valley_d + (valley_c - valley_d).clamp(-bound_n, bound_n);
                Level {
                    mean_n: 0.5 * (peak_c + valley_c),
                    in_phase_n: 0.5 * (peak_c - valley_c),
                    quadrature_n: 0.0,
                }
            }
            Kind::AmplitudePhase => {
                let y = c.fundamental();
                // The loop's gain at w is G = Y / C (complex, sin as the real axis); the
                // command that gives D is C D / Y, and the step goes a fraction g of the way.
                let (yr, yi) = (y.in_phase_n, y.quadrature_n);
                let magnitude2 = yr * yr + yi * yi;
                if !(magnitude2 > 0.0 && magnitude2.is_finite()) {
                    return;
                }
                let (cr, ci) = (c_level.in_phase_n, c_level.quadrature_n);
                let (dr, di) = (d.in_phase_n, d.quadrature_n);
                // C D / Y = C D conj(Y) / |Y|^2
                let (pr, pi) = (cr * dr - ci * di, cr * di + ci * dr);
                let target = (
                    (pr * yr + pi * yi) / magnitude2,
                    (pi * yr - pr * yi) / magnitude2,
                );
                let mut dev = (
                    cr + gain * (target.0 - cr) - dr,
                    ci + gain * (target.1 - ci) - di,
                );
                let size = dev.0.hypot(dev.1);
                if size > bound_n {
                    dev = (dev.0 * bound_n / size, dev.1 * bound_n / size);
                }
                let mean = c_level.mean_n + gain * (d.mean_n - y.mean_n);
                Level {
                    mean_n: d.mean_n + (mean - d.mean_n).clamp(-bound_n, bound_n),
                    in_phase_n: dr + dev.0,
                    quadrature_n: di + dev.1,
                }
            }
        };
        if [next.mean_n, next.in_phase_n, next.quadrature_n]
            .iter()
            .all(|x| x.is_finite())
        {
            self.command = next;
            self.corrections += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const W: f64 = std::f64::consts::TAU;

    fn desired() -> Level {
        Level {
            mean_n: 5000.0,
            in_phase_n: 3000.0,
            quadrature_n: 0.0,
        }
    }

    fn settings(kind: Kind) -> Settings {
        Settings {
            kind,
            gain: 0.5,
            limit: 1.0,
        }
    }

    /// A loop whose force is `gain` times the command's wave about an offset, lagging by
    /// `lag_rad`: y = B_c + offset + gain (a sin(w t - lag) + b cos(w t - lag)). Runs
    /// `cycles` 1 Hz cycles of 1 ms samples through `comp` and returns the last command.
    fn run(comp: &mut Compensator, gain: f64, lag_rad: f64, offset_n: f64, cycles: i64) -> Level {
        let h = 1e-3;
        for n in 0..cycles * 1000 {
            let t = n as f64 * h;
            let c = comp.command();
            let y = c.mean_n
                + offset_n
                + gain
                    * (c.in_phase_n * (W * t - lag_rad).sin()
                        + c.quadrature_n * (W * t - lag_rad).cos());
            comp.observe(n / 1000, y, (W * t).sin_cos(), h, desired(), true);
        }
        comp.command()
    }

    #[test]
    fn peak_valley_compensation_converges_on_a_loop_that_loses_amplitude() {
        // 30 % of the amplitude lost and a 50 N offset: the command's amplitude tends to
        // A_d / 0.7 and its mean to B_d - 50 N, each error halving per cycle (gain 0.5).
        let mut comp = Compensator::new(settings(Kind::PeakValley), desired());
        let c = run(&mut comp, 0.7, 0.4, 50.0, 30);
        // (Sampled peaks of the lagging wave lie within 1 - cos(pi / 1000) of the true ones.)
        assert!((c.in_phase_n - 3000.0 / 0.7).abs() < 0.05, "{c:?}");
        assert!((c.mean_n - 4950.0).abs() < 0.05, "{c:?}");
        assert_eq!(c.quadrature_n, 0.0);
        assert_eq!(comp.corrections(), 29);
    }

    #[test]
    fn amplitude_phase_control_undoes_the_loops_gain_and_lag() {
        let mut comp = Compensator::new(settings(Kind::AmplitudePhase), desired());
        let c = run(&mut comp, 0.7, 0.4, 50.0, 40);
        // The command leads by the lag with the amplitude A_d / 0.7.
        let lead = c.quadrature_n.atan2(c.in_phase_n);
        assert!((lead - 0.4).abs() < 1e-5, "{lead}");
        assert!((c.amplitude_n() - 3000.0 / 0.7).abs() < 0.01, "{c:?}");
        assert!((c.mean_n - 4950.0).abs() < 0.01, "{c:?}");
    }

    #[test]
    fn an_exact_loop_is_left_alone() {
        for kind in [Kind::PeakValley, Kind::AmplitudePhase] {
            let mut comp = Compensator::new(settings(kind), desired());
            let c = run(&mut comp, 1.0, 0.0, 0.0, 10);
            // Sampled peaks at 1 ms lie on the true ones at 1 Hz (a sample at t = 0.25 s).
            assert!((c.in_phase_n - 3000.0).abs() < 1e-6, "{kind:?}: {c:?}");
            assert!((c.mean_n - 5000.0).abs() < 1e-6, "{kind:?}: {c:?}");
            assert!(c.quadrature_n.abs() < 1e-6, "{kind:?}: {c:?}");
        }
    }

    #[test]
    fn corrections_stay_within_the_limit() {
        // Feedback lost (a broken specimen): the force stays at zero, the command may move
        // only limit * A_d from the desired peak and valley.
        let mut comp = Compensator::new(
            Settings {
                limit: 0.25,
                ..settings(Kind::PeakValley)
            },
            desired(),
        );
        let h = 1e-3;
        for n in 0..20_000 {
            let t = n as f64 * h;
            comp.observe(n / 1000, 0.0, (W * t).sin_cos(), h, desired(), true);
        }
        let c = comp.command();
        // Peak 8000 -> 8750 at most, valley 2000 -> 2750: mean 5750, amplitude 3000.
        assert!((c.mean_n - 5750.0).abs() < 1e-9, "{c:?}");
        assert!((c.in_phase_n - 3000.0).abs() < 1e-9, "{c:?}");
        let mut comp = Compensator::new(
            Settings {
                limit: 0.25,
                ..settings(Kind::AmplitudePhase)
            },
            desired(),
        );
        let c = run(&mut comp, 0.1, 1.0, 0.0, 20);
        let deviation = (c.in_phase_n - 3000.0).hypot(c.quadrature_n);
        assert!(deviation <= 750.0 + 1e-9, "{c:?}");
    }

    #[test]
    fn a_new_test_level_or_the_ramp_resets_the_corrections() {
        let mut comp = Compensator::new(settings(Kind::PeakValley), desired());
        run(&mut comp, 0.7, 0.0, 0.0, 10);
        assert!(comp.command().in_phase_n > 4000.0);
        let block = Level {
            mean_n: 6000.0,
            in_phase_n: 2000.0,
            quadrature_n: 0.0,
        };
        comp.observe(10, 6000.0, (0.0, 1.0), 1e-3, block, true);
        assert_eq!(comp.command(), block);
        run(&mut comp, 0.7, 0.0, 0.0, 12);
        comp.observe(12, 5000.0, (0.0, 1.0), 1e-3, desired(), false);
        assert_eq!(comp.command(), desired(), "a ramp cycle");
    }

    #[test]
    fn no_compensator_never_moves_the_command() {
        let mut comp = Compensator::new(settings(Kind::None), desired());
        assert_eq!(run(&mut comp, 0.5, 0.5, 100.0, 5), desired());
        assert_eq!(comp.corrections(), 0);
    }

    #[test]
    fn unknown_codes_are_refused_naming_the_parameter() {
        let err = Kind::from_code(3).unwrap_err().to_string();
        assert!(
            err.contains("compensator") && err.contains("1 = peak-valley"),
            "{err}"
        );
    }
}
