//! One wrong sample of y or mu (a load cell's glitch, a master that hands over 0 for a step)
//! must not cost a test: the guard replaces a sample that jumps from the last one by more
//! than a bound beyond what the command itself moved, with that prediction, for one step at
//! most and only out of a calm signal (docs/equations.md, a wrong sample). A real jump (a
//! specimen that breaks, a grip that slips) persists and is taken at the next sample; a fast
//! transient of the loop itself is never touched.

use serde::{Deserialize, Serialize};

/// Samples in a row within the bound before one outside it counts as wrong: a glitch comes
/// out of a calm signal, a loop's own fast transient does not (20 ms at 1 ms steps).
pub const CALM_SAMPLES: u32 = 20;

/// The last samples taken and how calm each signal has been.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SampleGuard {
    /// (y, mu, the command y_cmd) at the last sample, N (`None` before the first).
    last: Option<(f64, f64, f64)>,
    /// Samples of y and of mu in a row within the bound of their prediction.
    calm: (u32, u32),
    /// Samples replaced so far.
    count: u64,
}

/// What the guard makes of one sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Guarded {
    pub y: f64,
    pub mu: f64,
    /// Whether y and mu were replaced.
    pub replaced: (bool, bool),
    /// Whether y and mu were within the bound of their predictions.
    pub within: (bool, bool),
}

impl SampleGuard {
    /// The y and mu to use for the samples `y`, `mu` at the command `command_n`, with jumps
    /// beyond `bound_n` replaced (`bound_n` <= 0: every sample as it is). Changes nothing:
    /// outputs may be read twice at one instant; [`SampleGuard::take`] moves on.
    pub fn check(&self, y: f64, mu: f64, command_n: f64, bound_n: f64) -> Guarded {
        let Some((y0, mu0, command0)) = self.last.filter(|_| bound_n > 0.0) else {
            return Guarded {
                y,
                mu,
                replaced: (false, false),
                within: (true, true),
            };
        };
        // The loop follows the command: y moves as it did, mu as y (plus the small inertial
        // and damping forces, which change little in a step).
        let y_predicted = y0 + (command_n - command0);
        // A NaN is no measurement either: it is never within.
        let within = |x: f64, predicted: f64| (x - predicted).abs() <= bound_n;
        let within_y = within(y, y_predicted);
        let replace_y = !within_y && (self.calm.0 >= CALM_SAMPLES || y.is_nan());
        let y_used = if replace_y { y_predicted } else { y };
        let mu_predicted = mu0 + (y_used - y0);
        let within_mu = within(mu, mu_predicted);
        let replace_mu = !within_mu && (self.calm.1 >= CALM_SAMPLES || mu.is_nan());
        Guarded {
            y: y_used,
            mu: if replace_mu { mu_predicted } else { mu },
            replaced: (replace_y, replace_mu),
            within: (within_y, within_mu),
        }
    }

    /// Move on past the sample `guarded` at the command `command_n`.
    pub fn take(&mut self, guarded: &Guarded, command_n: f64) {
        self.last = Some((guarded.y, guarded.mu, command_n));
        let count = |calm: u32, within: bool| if within { calm.saturating_add(1) } else { 0 };
        self.calm = (
            count(self.calm.0, guarded.within.0),
            count(self.calm.1, guarded.within.1),
        );
        self.count += u64::from(guarded.replaced.0) + u64::from(guarded.replaced.1);
    }

    pub fn replaced_samples(&self) -> u64 {
        self.count
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The guard over `samples` (y, command), after CALM_SAMPLES calm ones at the first's.
    fn run(samples: &[(f64, f64)], bound: f64) -> Vec<Guarded> {
        let mut guard = SampleGuard::default();
        for _ in 0..CALM_SAMPLES {
            let (y, command) = samples[0];
            let g = guard.check(y, y + 147.0, command, bound);
            guard.take(&g, command);
        }
        samples
            .iter()
            .map(|&(y, command)| {
                let g = guard.check(y, y + 147.0, command, bound);
                guard.take(&g, command);
                g
            })
            .collect()
    }

    #[test]
    fn a_single_wrong_sample_is_replaced_by_the_prediction() {
        // The force follows a command rising 10 N a step; sample 3 reads 0.
        let mut samples: Vec<(f64, f64)> = (0..6)
            .map(|k| (5000.0 + 10.0 * k as f64, 5000.0 + 10.0 * k as f64))
            .collect();
        samples[3].0 = 0.0;
        let out = run(&samples, 300.0);
        // (The helper's mu is y + 147 N: it read wrong as well.)
        assert_eq!(out[3].y, 5030.0);
        assert_eq!(out[3].replaced, (true, true));
        assert_eq!(out[3].mu, 5030.0 + 147.0);
        assert!(out.iter().enumerate().all(|(k, g)| k == 3 || !g.replaced.0));
        assert_eq!(out[4].y, 5040.0);
    }

    #[test]
    fn a_jump_that_persists_is_taken_at_the_next_sample() {
        // A specimen that breaks: the force drops to 0 and stays there.
        let samples: Vec<(f64, f64)> = (0..5)
            .map(|k| (if k < 2 { 5000.0 } else { 0.0 }, 5000.0))
            .collect();
        let out = run(&samples, 300.0);
        assert_eq!(out[2].y, 5000.0);
        assert_eq!(out[3].y, 0.0);
        assert_eq!(out[4].y, 0.0);
        // A start from zeroed inputs: nothing was calm before, so the first real sample is
        // taken as it is.
        let mut guard = SampleGuard::default();
        for (y, expected) in [(0.0, 0.0), (5000.0, 5000.0), (5000.0, 5000.0)] {
            let g = guard.check(y, y, 5000.0, 300.0);
            guard.take(&g, 5000.0);
            assert_eq!(g.y, expected);
        }
    }

    #[test]
    fn a_fast_transient_of_the_loop_is_never_replaced() {
        // The force swings by 400 N a step against a steady command: after the first jump
        // (replaced: it came out of a calm signal) every sample is taken as it is.
        let samples: Vec<(f64, f64)> = (0..40)
            .map(|k| (5000.0 + if k % 2 == 0 { 200.0 } else { -200.0 }, 5000.0))
            .collect();
        let out = run(&samples, 300.0);
        let replaced = out.iter().filter(|g| g.replaced.0).count();
        assert!(replaced <= 1, "{replaced} samples replaced");
    }

    #[test]
    fn without_a_bound_or_within_it_every_sample_is_as_measured() {
        let samples = [
            (5000.0, 5000.0),
            (0.0, 5000.0),
            (5299.0, 5000.0),
            (-1e6, 5000.0),
        ];
        assert!(
            run(&samples, 0.0)
                .iter()
                .zip(&samples)
                .all(|(g, s)| g.y == s.0)
        );
        let out = run(&[(5000.0, 5000.0), (5299.0, 5000.0)], 300.0);
        assert_eq!(out[1].y, 5299.0);
        // NaN is no measurement: replaced.
        let out = run(&[(5000.0, 5000.0), (f64::NAN, 5000.0)], 300.0);
        assert_eq!(out[1].y, 5000.0);
    }
}
