//! One wrong sample of y or mu (a load cell's glitch, a master that hands over 0 for a step)
//! must not cost a test: the guard replaces a sample that jumps from the last one by more
//! than a bound beyond what the command itself moved, with that prediction, for one step at
//! most (docs/equations.md, a wrong sample). A real jump (a specimen that breaks, a grip
//! that slips) persists and is taken at the next sample.

use serde::{Deserialize, Serialize};

/// The last samples taken and whether the one before was replaced.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SampleGuard {
    /// (y, mu, the command y_cmd) at the last sample, N (`None` before the first).
    last: Option<(f64, f64, f64)>,
    /// Whether the last sample of each was replaced (the next is then taken as it is).
    replaced: (bool, bool),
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
            };
        };
        // The loop follows the command: y moves as it did, mu as y (plus the small inertial
        // and damping forces, which change little in a step).
        let y_predicted = y0 + (command_n - command0);
        // A NaN is no measurement either: it counts as a jump.
        let within = |x: f64, predicted: f64| (x - predicted).abs() <= bound_n;
        let jump = |x: f64, predicted: f64, after_replacement: bool| {
            !after_replacement && !within(x, predicted)
        };
        let replace_y = jump(y, y_predicted, self.replaced.0);
        let y_used = if replace_y { y_predicted } else { y };
        let mu_predicted = mu0 + (y_used - y0);
        let replace_mu = jump(mu, mu_predicted, self.replaced.1);
        Guarded {
            y: y_used,
            mu: if replace_mu { mu_predicted } else { mu },
            replaced: (replace_y, replace_mu),
        }
    }

    /// Move on past the sample `guarded` at the command `command_n`.
    pub fn take(&mut self, guarded: &Guarded, command_n: f64) {
        self.last = Some((guarded.y, guarded.mu, command_n));
        self.replaced = guarded.replaced;
        self.count += u64::from(guarded.replaced.0) + u64::from(guarded.replaced.1);
    }

    pub fn replaced_samples(&self) -> u64 {
        self.count
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(samples: &[(f64, f64)], bound: f64) -> Vec<Guarded> {
        let mut guard = SampleGuard::default();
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
        // A start from zeroed inputs: the first real sample is the jump, the second is taken.
        let out = run(&[(0.0, 5000.0), (5000.0, 5000.0), (5000.0, 5000.0)], 300.0);
        assert_eq!([out[1].y, out[2].y], [0.0, 5000.0]);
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
