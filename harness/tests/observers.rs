//! An observer added the way docs/extending.md says (a type behind `Observer` and one
//! builder line, here the run's `RunOptions::observers`) keeps its state through an
//! interruption and a resume: its result equals the uninterrupted run's. Its own process: the
//! interruption is process-wide, as a signal is.

// Test code: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};

use harness::error::Result;
use harness::run::pipeline::{Files, Flow, Observer, Point, RecordingSpec};
use harness::run::{RunOptions, Verdict};
use harness::system::System;

/// The step at which the counter asks for a stop as Ctrl-C would (u64::MAX: never).
static INTERRUPT_AT: AtomicU64 = AtomicU64::new(u64::MAX);

/// Counts the points it saw and sums the transferred force; writes both to counted.txt when
/// the run finishes. Without its saved state a resumed run would count from 0.
struct Counter {
    path: PathBuf,
    points: u64,
    force_sum_n: f64,
}

fn build(
    _system: &mut System,
    spec: &RecordingSpec,
    _files: Files,
) -> Result<Option<Box<dyn Observer>>> {
    Ok(Some(Box::new(Counter {
        path: spec.out_dir.join("counted.txt"),
        points: 0,
        force_sum_n: 0.0,
    })))
}

impl Observer for Counter {
    fn name(&self) -> &'static str {
        "test counter"
    }

    fn observe(&mut self, point: &mut Point) -> Result<Flow> {
        self.points += 1;
        self.force_sum_n += point.transferred.y;
        if point.step == INTERRUPT_AT.load(Ordering::Relaxed) {
            harness::interrupt::request(2);
        }
        Ok(Flow::Continue)
    }

    fn finish(&mut self) -> Result<()> {
        let text = format!("{} {:e}\n", self.points, self.force_sum_n);
        std::fs::write(&self.path, text).map_err(|e| harness::HarnessError::io(&self.path, e))
    }

    fn save(&mut self) -> Result<Option<Vec<u8>>> {
        let mut bytes = self.points.to_le_bytes().to_vec();
        bytes.extend(self.force_sum_n.to_bits().to_le_bytes());
        Ok(Some(bytes))
    }

    fn restore(&mut self, bytes: &[u8]) -> Result<()> {
        let word = |i: usize| u64::from_le_bytes(bytes[8 * i..8 * i + 8].try_into().unwrap());
        self.points = word(0);
        self.force_sum_n = f64::from_bits(word(1));
        Ok(())
    }
}

fn options(out_dir: PathBuf) -> RunOptions {
    RunOptions {
        out_dir,
        fmu_dir: harness::package::packaged_fmus().expect("packaging the FMUs"),
        progress: false,
        figure: false,
        checkpoint_every_cycles: None,
        lean: false,
        max_cycles: None,
        observers: vec![build],
    }
}

#[test]
fn an_added_stateful_observer_survives_an_interruption_and_a_resume() {
    let dir = tempfile::tempdir().unwrap();
    let mut scenario = harness::scenario::paper();
    scenario.duration = harness::scenario::Duration::Cycles(20.0);
    scenario.plant_parameters.insert(
        "profile_cycles".into(),
        harness::scenario::Value::Float(20.0),
    );

    let straight = dir.path().join("straight");
    let report = harness::run::run(&scenario, &options(straight.clone())).unwrap();
    assert_eq!(report.summary.verdict, Verdict::Pass);
    let counted = std::fs::read_to_string(straight.join("counted.txt")).unwrap();
    assert!(counted.starts_with("20001 "), "{counted}");

    let broken = dir.path().join("broken");
    INTERRUPT_AT.store(7_345, Ordering::Relaxed);
    let report = harness::run::run(&scenario, &options(broken.clone())).unwrap();
    harness::interrupt::request(0);
    INTERRUPT_AT.store(u64::MAX, Ordering::Relaxed);
    assert_eq!(report.summary.verdict, Verdict::Interrupted);
    let report = harness::run::resume(&broken, &options(broken.clone())).unwrap();
    assert_eq!(report.summary.verdict, Verdict::Pass);
    assert_eq!(
        std::fs::read_to_string(broken.join("counted.txt")).unwrap(),
        counted,
        "the resumed run counts what the uninterrupted one did"
    );
    for file in ["results.csv", "cycles.csv"] {
        assert_eq!(
            std::fs::read(broken.join(file)).unwrap(),
            std::fs::read(straight.join(file)).unwrap(),
            "{file}"
        );
    }

    // A resume without the observer is refused, naming the state it cannot place.
    let mut without = options(broken.clone());
    without.observers.clear();
    INTERRUPT_AT.store(3_000, Ordering::Relaxed);
    let again = dir.path().join("again");
    let report = harness::run::run(&scenario, &options(again.clone())).unwrap();
    harness::interrupt::request(0);
    INTERRUPT_AT.store(u64::MAX, Ordering::Relaxed);
    assert_eq!(report.summary.verdict, Verdict::Interrupted);
    without.out_dir = again.clone();
    let refused = harness::run::resume(&again, &without)
        .unwrap_err()
        .to_string();
    assert!(refused.contains("test counter"), "{refused}");
}
