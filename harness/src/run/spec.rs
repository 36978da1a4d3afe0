//! What a run's observers are built from: the recording's settings, whether the files are
//! new or continued, and the signature every observer's builder has.

use std::path::PathBuf;

use super::observer::{Observer, StepPlan};
use crate::csv::CsvWriter;
use crate::cycle_monitor::CycleSpec;
use crate::error::Result;
use crate::scenario::Limits;
use crate::system::System;

/// What a run's observers are made of ([`super::pipeline::Recording`]).
#[derive(Debug, Clone)]
pub struct RecordingSpec<'l> {
    pub out_dir: PathBuf,
    pub cycles: CycleSpec,
    pub limits: &'l Limits,
    /// Steps between rows of results.csv.
    pub decimation: u64,
    /// The points (first, last) whose load-cell reading the plant's fault injection makes
    /// wrong: left out of the ISO 12108 evaluation.
    pub injected_fault: Option<(u64, u64)>,
    /// The planned test: its points, step and test frequency.
    pub planned: StepPlan,
    /// Keep the figure's data.
    pub figure: bool,
    /// The judged force is the specimen's, not the cell's reading (`[iso] judge`): the cycle
    /// observer follows their difference.
    pub judging_the_specimen: bool,
    /// The cycles kept at full rate in waveforms.csv, and the test frequency that numbers
    /// them; `None`: no waveforms.csv.
    pub waveforms: Option<(WaveformSchedule, f64)>,
    /// results.csv and waveforms.csv formatted on threads of their own
    /// ([`CsvWriter::in_background`]): for runs that write many rows.
    pub background_writers: bool,
    /// Observers a caller adds to this run, after [`OBSERVERS`].
    pub extra: &'l [BuildObserver],
}

/// Whether a run starts its files or continues them from a checkpoint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Files {
    /// New files with their headers.
    Create,
    /// The files as a checkpoint left them: each observer's restored state says how long.
    Reopen,
}

impl Files {
    /// The observer's CSV file `name` in the run's folder: new with `header`, or as it is.
    pub fn open(self, spec: &RecordingSpec, name: &str, header: &[&str]) -> Result<CsvWriter> {
        let path = spec.out_dir.join(name);
        let writer = match self {
            Files::Create => CsvWriter::create(&path, header)?,
            Files::Reopen => CsvWriter::reopen(&path)?,
        };
        if spec.background_writers {
            writer.in_background()
        } else {
            Ok(writer)
        }
    }
}

/// Builds one observer for a run from the system (the ports it reads), the recording's spec
/// and its files; `None`: this run has no such observer (no waveforms in a lean run).
pub type BuildObserver =
    fn(&mut System, &RecordingSpec, Files) -> Result<Option<Box<dyn Observer>>>;

/// Whether load cycle `k` (0-based) is on the 1-2-5 series 1, 2, 5, 10, 20, 50, ...: the
/// cycles a test controller keeps at full rate by default.
pub fn on_1_2_5_series(k: u64) -> bool {
    let mut decade = 1u64;
    while decade <= k {
        if [1, 2, 5].iter().any(|m| m * decade == k) {
            return true;
        }
        decade = match decade.checked_mul(10) {
            Some(d) => d,
            None => return false,
        };
    }
    false
}

/// Which cycles waveforms.csv keeps at full rate.
#[derive(Debug, Clone)]
pub enum WaveformSchedule {
    /// The 1-2-5 series.
    Series125,
    /// These cycles (sorted).
    Cycles(Vec<u64>),
}

impl WaveformSchedule {
    pub fn keeps(&self, cycle: u64) -> bool {
        match self {
            WaveformSchedule::Series125 => on_1_2_5_series(cycle),
            WaveformSchedule::Cycles(c) => c.binary_search(&cycle).is_ok(),
        }
    }
}
