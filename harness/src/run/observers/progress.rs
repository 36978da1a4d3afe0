//! The progress bar.

use std::time::Instant;

use crate::error::Result;
use crate::run::observer::{Flow, Observer, Point};

/// A progress bar on stderr for runs longer than a second.
#[derive(Debug)]
pub struct Progress {
    bar: indicatif::ProgressBar,
    started: Instant,
    shown: bool,
    next_update: u64,
}

impl Progress {
    pub fn new(steps: u64, message: String) -> Self {
        let bar = indicatif::ProgressBar::with_draw_target(
            Some(steps),
            indicatif::ProgressDrawTarget::hidden(),
        );
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{msg} [{bar:40}] {percent}% {elapsed} (eta {eta})",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar.set_message(message);
        Self {
            bar,
            started: Instant::now(),
            shown: false,
            next_update: 0,
        }
    }
}

impl Observer for Progress {
    fn name(&self) -> &'static str {
        "progress bar"
    }

    fn observe(&mut self, point: &mut Point) -> Result<Flow> {
        if point.step >= self.next_update {
            self.next_update = point.step + 1000;
            if !self.shown && self.started.elapsed().as_secs_f64() > 1.0 {
                self.bar
                    .set_draw_target(indicatif::ProgressDrawTarget::stderr());
                self.shown = true;
            }
            self.bar.set_position(point.step);
        }
        Ok(Flow::Continue)
    }

    fn next_step(&self, step: u64) -> u64 {
        self.next_update.max(step + 1)
    }

    fn finish(&mut self) -> Result<()> {
        self.bar.finish_and_clear();
        Ok(())
    }
}
