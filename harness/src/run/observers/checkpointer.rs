//! When a run asks for its checkpoints.

use crate::error::Result;
use crate::run::observer::{Flow, Observer, Point};

/// Asks for a checkpoint every `every` steps (not at the first or last point).
#[derive(Debug)]
pub struct Checkpointer {
    every: u64,
    steps: u64,
}

impl Checkpointer {
    pub fn new(every: u64, steps: u64) -> Self {
        Self {
            every: every.max(1),
            steps,
        }
    }
}

impl Observer for Checkpointer {
    fn name(&self) -> &'static str {
        "checkpointer"
    }

    fn observe(&mut self, point: &mut Point) -> Result<Flow> {
        let next = point.step + 1;
        Ok(if next < self.steps && next.is_multiple_of(self.every) {
            Flow::Checkpoint
        } else {
            Flow::Continue
        })
    }

    /// The next step s with s + 1 a multiple of `every`.
    fn next_step(&self, step: u64) -> u64 {
        (step + 2).next_multiple_of(self.every) - 1
    }
}
