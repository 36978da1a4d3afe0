//! waveforms.csv: chosen load cycles at the full rate.

use super::results::{RowReader, cells};
use crate::csv::{Cell, CsvWriter};
use crate::error::Result;
use crate::run::observer::{Flow, Observer, Point, RESULT_COLUMNS, state_error};
use crate::run::spec::{Files, RecordingSpec, WaveformSchedule};
use crate::system::System;

/// The full-rate waveforms of the scheduled cycles, `waveforms.csv`: every point of those
/// cycles with the cycle index and the results columns, so a 130 000-cycle run keeps its
/// telling cycles at full rate in a few MB while results.csv stays decimated. Reads the
/// non-transferred outputs only within those cycles (two calls a step there).
#[derive(Debug)]
pub struct WaveformWriter {
    writer: CsvWriter,
    schedule: WaveformSchedule,
    frequency_hz: f64,
    step_s: f64,
    reader: RowReader,
    /// The cycle of the last point, whether the schedule keeps it, and a time a little before
    /// its end up to which points need no new look (the cycle changes once per cycle).
    current: Option<(u64, bool, f64)>,
}

/// The header of waveforms.csv.
pub fn waveform_header() -> Vec<&'static str> {
    let mut header = vec!["cycle", "time"];
    header.extend(RESULT_COLUMNS);
    header
}

impl WaveformWriter {
    /// waveforms.csv, where the spec keeps full-rate cycles ([`BuildObserver`]).
    pub fn build(
        system: &mut System,
        spec: &RecordingSpec,
        files: Files,
    ) -> Result<Option<Box<dyn Observer>>> {
        let Some((schedule, frequency_hz)) = &spec.waveforms else {
            return Ok(None);
        };
        let writer = files.open(spec, "waveforms.csv", &waveform_header())?;
        Ok(Some(Box::new(Self::new(
            system,
            writer,
            schedule.clone(),
            *frequency_hz,
            spec.planned.step_s,
        )?)))
    }

    pub fn new(
        system: &mut System,
        writer: CsvWriter,
        schedule: WaveformSchedule,
        frequency_hz: f64,
        step_s: f64,
    ) -> Result<Self> {
        Ok(Self {
            writer,
            schedule,
            frequency_hz,
            step_s,
            reader: RowReader::new(system)?,
            current: None,
        })
    }

    /// The cycle of a point at `time_s` and whether it is kept. The cycle is found as the cycle
    /// monitor finds it, anew for points near or past the last one's end.
    fn cycle_at(&mut self, time_s: f64) -> (u64, bool) {
        if let Some((cycle, keeps, sure_until_s)) = self.current
            && time_s < sure_until_s
        {
            return (cycle, keeps);
        }
        // Truncation is the floor for the non-negative position (no libm call).
        let cycle = (time_s * self.frequency_hz + 1e-9).max(0.0) as u64;
        let keeps = self.schedule.keeps(cycle);
        let sure_until_s = ((cycle + 1) as f64 - 1e-6) / self.frequency_hz;
        self.current = Some((cycle, keeps, sure_until_s));
        (cycle, keeps)
    }
}

impl Observer for WaveformWriter {
    fn name(&self) -> &'static str {
        "waveform writer"
    }

    fn observe(&mut self, point: &mut Point) -> Result<Flow> {
        let (cycle, keeps) = self.cycle_at(point.time_s);
        if keeps {
            let row = match point.output_row {
                Some(row) => row,
                None => self.reader.row(point)?,
            };
            let cells: [Cell; 2 + RESULT_COLUMNS.len()] =
                cells([Cell::Int(cycle as i64), Cell::Real(point.time_s)], &row);
            self.writer.row(cells)?;
        }
        Ok(Flow::Continue)
    }

    /// In a cycle the schedule skips: the step at about the time up to which the cycle is
    /// known (at or before it, so the next cycle's first point is never passed).
    fn next_step(&self, step: u64) -> u64 {
        match self.current {
            Some((_, false, sure_until_s)) if self.step_s > 0.0 => {
                ((sure_until_s / self.step_s).floor() as u64).max(step + 1)
            }
            _ => step + 1,
        }
    }

    fn finish(&mut self) -> Result<()> {
        self.writer.flush()
    }

    fn save(&mut self) -> Result<Option<Vec<u8>>> {
        let written = self.writer.written()?;
        postcard::to_allocvec(&written)
            .map(Some)
            .map_err(|e| state_error(self.name(), e))
    }

    fn restore(&mut self, bytes: &[u8]) -> Result<()> {
        let written: u64 = postcard::from_bytes(bytes).map_err(|e| state_error(self.name(), e))?;
        self.writer.cut_back(written)?;
        Ok(())
    }
}
