//! What `figure.png` / `figure.svg` are drawn from, collected during the run in memory that
//! does not grow with its length: per-cycle peak, valley and errors bucketed over the cycle
//! number, the stiffness and its estimate over time, and a few cycles at full rate at the
//! start, middle and end of the planned test.

use serde::{Deserialize, Serialize};

use super::observer::{Events, Flow, Observer, Point, RESULT_COLUMNS, state_error};
use crate::cycle_monitor::Envelope;
use crate::error::Result;
use crate::system::{Reading, System};

/// Signals of [`FigureData::per_cycle`], over the cycle number.
pub mod per_cycle {
    pub const PEAK: usize = 0;
    pub const VALLEY: usize = 1;
    pub const PEAK_ERROR: usize = 2;
    pub const RANGE_ERROR: usize = 3;
    pub const COUNT: usize = 4;
}

/// Signals of [`FigureData::stiffness`], over time.
pub mod stiffness {
    pub const K_SP: usize = 0;
    pub const K_SP_HAT: usize = 1;
    pub const COUNT: usize = 2;
}

/// Signals of a [`Window`], over time.
pub mod window {
    pub const Y_REF: usize = 0;
    pub const Y: usize = 1;
    pub const COUNT: usize = 2;
}

/// Buckets over the cycle number and over time (a figure is about 1 500 pixels wide).
const BUCKETS: usize = 1500;
/// Load cycles in one zoomed window.
pub const WINDOW_CYCLES: u64 = 3;
/// Samples a cycle, at most, in the recent cycles: a smooth line over a window's cycles (the
/// planned windows are bucketed into about 500 a cycle) at a quarter of the steps at 1 kHz.
const RECENT_PER_CYCLE: f64 = 250.0;

/// A few whole cycles kept at (up to) full rate: y_ref and y.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Window {
    pub first_cycle: u64,
    pub cycles: u64,
    /// y_ref and y over the window's time span.
    pub signals: Envelope,
}

impl Window {
    fn new(first_cycle: u64, cycles: u64, frequency_hz: f64, step_s: f64) -> Self {
        let start = first_cycle as f64 / frequency_hz;
        let stop = (first_cycle + cycles) as f64 / frequency_hz;
        // No more buckets than steps: at full rate each sample is its own bucket.
        let buckets = (((stop - start) / step_s).round() as usize).clamp(1, BUCKETS);
        Self {
            first_cycle,
            cycles,
            signals: Envelope::new(start, stop, buckets, window::COUNT),
        }
    }

    fn end_s(&self) -> f64 {
        let e = &self.signals;
        e.start_s + e.bucket_s * e.bucket_count() as f64
    }

    fn contains(&self, time_s: f64) -> bool {
        time_s >= self.signals.start_s && time_s < self.end_s()
    }

    /// Whether the run got into this window.
    pub fn reached(&self) -> bool {
        !self.signals.series(window::Y).is_empty()
    }
}

/// The first cycles of the zoomed windows for a test of `cycles` planned load cycles: the
/// start, the middle and the end, each [`WINDOW_CYCLES`] long (fewer where the test is short).
pub fn window_starts(cycles: u64) -> Vec<u64> {
    let n = WINDOW_CYCLES.min(cycles.max(1));
    let last = cycles.saturating_sub(n);
    let mut starts = vec![0, last / 2, last];
    starts.dedup();
    starts
}

/// The transferred y over the last few cycles (the current one included), for the end window
/// of a run that stopped before its planned end (an interlock, a failed specimen): a ring of
/// the points at every `every`-th step (at most about [`RECENT_PER_CYCLE`] a cycle), so the
/// observer need not see the steps between. y_ref is not kept here: reading it at every step
/// of the run would cost an FMI call a step.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RecentCycles {
    frequency_hz: f64,
    every: u64,
    /// The step of the next sample (a multiple of `every`).
    next_sample_step: u64,
    /// (time s, y N), a ring: `next` is where the next sample goes (the oldest once full).
    samples: Vec<(f64, f64)>,
    capacity: usize,
    next: usize,
}

impl RecentCycles {
    fn new(frequency_hz: f64, step_s: f64) -> Self {
        let per_cycle = (1.0 / (frequency_hz * step_s)).round().max(1.0);
        let every = (per_cycle / RECENT_PER_CYCLE).ceil().max(1.0);
        // One cycle more than the window, so the window's first cycle is whole.
        let capacity = ((WINDOW_CYCLES + 1) as f64 * (per_cycle / every).ceil()) as usize + 1;
        Self {
            frequency_hz,
            every: every as u64,
            next_sample_step: 0,
            samples: Vec::with_capacity(capacity),
            capacity,
            next: 0,
        }
    }

    /// The point at `step`, kept if a sample is due there.
    fn add(&mut self, step: u64, time_s: f64, y: f64) {
        if step < self.next_sample_step {
            return;
        }
        self.next_sample_step = (step / self.every + 1) * self.every;
        if self.samples.len() < self.capacity {
            self.samples.push((time_s, y));
        } else {
            self.samples[self.next] = (time_s, y);
        }
        // A compare, not a modulo (an integer division at every sample).
        self.next += 1;
        if self.next == self.capacity {
            self.next = 0;
        }
    }

    fn cycle_of(&self, time_s: f64) -> u64 {
        (time_s * self.frequency_hz + 1e-9).max(0.0) as u64
    }

    /// The first and last cycle of the window: the newest sample's cycle and the ones before
    /// (the cycle before it where the newest sample is the first of its cycle: a run that
    /// stopped where a cycle ended shows the whole cycles up to there).
    pub fn cycles(&self) -> Option<(u64, u64)> {
        let newest = if self.samples.len() < self.capacity {
            self.samples.last()
        } else {
            self.samples
                .get((self.next + self.capacity - 1) % self.capacity)
        }?;
        let mut last = self.cycle_of(newest.0);
        let position = newest.0 * self.frequency_hz;
        if last > 0 && (position - position.round()).abs() < 1e-9 {
            last -= 1;
        }
        Some((last.saturating_sub(WINDOW_CYCLES - 1), last))
    }

    /// (time s, y N) of the window's cycles, oldest first.
    pub fn samples(&self) -> Vec<(f64, f64)> {
        let Some((first, _)) = self.cycles() else {
            return Vec::new();
        };
        let (older, newer) = if self.samples.len() < self.capacity {
            (&self.samples[..], &[][..])
        } else {
            (&self.samples[self.next..], &self.samples[..self.next])
        };
        older
            .iter()
            .chain(newer)
            .copied()
            .filter(|&(t, _)| self.cycle_of(t) >= first)
            .collect()
    }
}

/// Everything the figure needs.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FigureData {
    pub frequency_hz: f64,
    /// The run's step, s: where the observer must look next is a step number.
    pub step_s: f64,
    /// Peak, valley and errors of the evaluated cycles (not the start ramp).
    pub per_cycle: Envelope,
    pub stiffness: Envelope,
    pub windows: Vec<Window>,
    pub recent: RecentCycles,
}

impl FigureData {
    /// For a test of `stop_s` seconds at `frequency_hz`, stepped every `step_s`.
    pub fn new(stop_s: f64, frequency_hz: f64, step_s: f64) -> Self {
        let cycles = (stop_s * frequency_hz + 1e-9).floor().max(1.0) as u64;
        let cycle_buckets = (cycles as usize).clamp(1, BUCKETS);
        Self {
            frequency_hz,
            step_s,
            per_cycle: Envelope::new(0.0, cycles as f64, cycle_buckets, per_cycle::COUNT),
            stiffness: Envelope::new(0.0, stop_s, BUCKETS, stiffness::COUNT),
            windows: window_starts(cycles)
                .into_iter()
                .map(|first| Window::new(first, WINDOW_CYCLES.min(cycles), frequency_hz, step_s))
                .collect(),
            recent: RecentCycles::new(frequency_hz, step_s),
        }
    }
}

/// Feeds [`FigureData`]: a finished cycle from the cycle monitor, K_sp and K_sp_hat from the
/// results writer's rows, and inside the windows y (transferred) with y_ref (read there
/// only: one call a step in a few cycles of the test).
#[derive(Debug)]
pub struct FigureObserver {
    pub data: FigureData,
    y_ref: Reading,
    /// The window the points are in, and the time the next one starts or this one ends: a
    /// point outside every window costs one comparison.
    active: Option<usize>,
    next_event_s: f64,
    /// The step at or just before `next_event_s` where no window is active: where the
    /// observer must look next for a window (never past its start; a step short of it is
    /// seen and asks again).
    next_window_step: u64,
    /// The last point whose sample the recent cycles were offered (`None`: none in this
    /// process yet).
    seen_through: Option<u64>,
}

impl FigureObserver {
    pub fn new(system: &mut System, data: FigureData) -> Result<Self> {
        let y_ref = system.real_port("controller", "y_ref")?;
        Ok(Self {
            data,
            y_ref: system.reading(y_ref),
            active: None,
            next_event_s: f64::NEG_INFINITY,
            next_window_step: 0,
            seen_through: None,
        })
    }

    /// The window holding `time_s`, and when that changes next.
    fn locate(&mut self, time_s: f64) {
        let windows = &self.data.windows;
        self.active = windows.iter().position(|w| w.contains(time_s));
        self.next_event_s = match self.active {
            Some(k) => windows[k].end_s(),
            None => windows
                .iter()
                .map(|w| w.signals.start_s)
                .filter(|&start| start > time_s)
                .fold(f64::INFINITY, f64::min),
        };
        self.next_window_step = if self.next_event_s.is_finite() {
            (self.next_event_s / self.data.step_s).floor().max(0.0) as u64
        } else {
            u64::MAX
        };
    }
}

/// Columns of [`RESULT_COLUMNS`] the figure takes from the results writer's rows.
const Y_REF_COLUMN: usize = 0;
const K_SP_COLUMN: usize = 4;
const K_SP_HAT_COLUMN: usize = 5;
const _: () = assert!(RESULT_COLUMNS.len() == 7);

impl Observer for FigureObserver {
    fn name(&self) -> &'static str {
        "figure data"
    }

    fn observe(&mut self, point: &mut Point) -> Result<Flow> {
        let data = &mut self.data;
        if let Some(record) = point.finished_cycle.filter(|r| !r.ramp) {
            let x = record.index as f64 + 0.5;
            for (signal, value) in [
                (per_cycle::PEAK, record.peak_n),
                (per_cycle::VALLEY, record.valley_n),
                (per_cycle::PEAK_ERROR, record.peak_error_pct),
                (per_cycle::RANGE_ERROR, record.range_error_pct),
            ] {
                data.per_cycle.add_signal(x, signal, value);
            }
        }
        if let Some(row) = &point.output_row {
            data.stiffness
                .add_signal(point.time_s, stiffness::K_SP, row[K_SP_COLUMN]);
            data.stiffness
                .add_signal(point.time_s, stiffness::K_SP_HAT, row[K_SP_HAT_COLUMN]);
        }
        let history = point.history;
        let mut step = data
            .recent
            .next_sample_step
            .max(history.first_after(self.seen_through));
        while step <= point.step {
            data.recent
                .add(step, history.time_s(step), history.at(step).judged);
            step = data.recent.next_sample_step;
        }
        self.seen_through = Some(point.step);
        if point.time_s >= self.next_event_s {
            self.locate(point.time_s);
        }
        if let Some(w) = self.active.and_then(|k| self.data.windows.get_mut(k)) {
            let y_ref = match &point.output_row {
                Some(row) => row[Y_REF_COLUMN],
                None => point.system.read(self.y_ref)?,
            };
            w.signals.add_signal(point.time_s, window::Y_REF, y_ref);
            w.signals
                .add_signal(point.time_s, window::Y, point.transferred.judged);
        }
        Ok(Flow::Continue)
    }

    /// Inside a window every step; outside, the step a window starts at (the recent cycles
    /// come from the history; finished cycles and output rows reach it as events).
    fn next_step(&self, step: u64) -> u64 {
        // Active, or not located yet (a new or restored observer).
        if self.active.is_some() || self.next_event_s == f64::NEG_INFINITY {
            return step + 1;
        }
        self.next_window_step.max(step + 1)
    }

    fn follows_every_sample(&self) -> bool {
        true
    }

    fn sees_events(&self) -> Events {
        Events::ALL
    }

    fn save(&mut self) -> Result<Option<Vec<u8>>> {
        postcard::to_allocvec(&self.data)
            .map(Some)
            .map_err(|e| state_error(self.name(), e))
    }

    fn restore(&mut self, bytes: &[u8]) -> Result<()> {
        self.data = postcard::from_bytes(bytes).map_err(|e| state_error(self.name(), e))?;
        self.next_event_s = f64::NEG_INFINITY;
        self.seen_through = None;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_sit_at_the_start_middle_and_end_of_the_test() {
        assert_eq!(window_starts(200), vec![0, 98, 197]);
        assert_eq!(window_starts(130_000), vec![0, 64_998, 129_997]);
        // A short test has one window over all of it.
        assert_eq!(window_starts(3), vec![0]);
        assert_eq!(window_starts(1), vec![0]);
        assert_eq!(window_starts(5), vec![0, 1, 2]);
    }

    #[test]
    fn the_recent_cycles_are_the_last_three_up_to_the_current_one() {
        // 1 Hz at 1 ms: the points at every fourth step kept, 250 a cycle, also where the
        // observer is called at other steps too (a window, a finished cycle).
        let mut r = RecentCycles::new(1.0, 1e-3);
        let mut step = 0;
        while step < 5500 {
            let t = step as f64 * 1e-3;
            r.add(step, t, t);
            step = if (2000..2100).contains(&step) || step % 997 == 0 {
                step + 1
            } else {
                r.next_sample_step
            };
        }
        assert_eq!(r.cycles(), Some((3, 5)));
        let samples = r.samples();
        // Cycles 3 and 4 whole, and what was seen of cycle 5: 3.000 .. 5.496 s.
        assert_eq!(samples.len(), 625);
        assert_eq!(samples[0].0, 3.0);
        assert!((samples[624].0 - 5.496).abs() < 1e-12);
        assert!(
            samples
                .windows(2)
                .all(|w| (w[1].0 - w[0].0 - 0.004).abs() < 1e-9)
        );
        // A run that stops where cycle 5 ends: its newest sample opens cycle 6, the window
        // is cycles 3 to 5.
        for step in (5500..=6000).step_by(4) {
            r.add(step, step as f64 * 1e-3, 0.0);
        }
        assert_eq!(r.cycles(), Some((3, 5)));
    }

    #[test]
    fn a_window_keeps_every_step_up_to_its_bucket_count() {
        // 3 cycles at 1 Hz with 1 ms steps: 3 000 samples into at most 1 500 buckets.
        let w = Window::new(10, 3, 1.0, 1e-3);
        assert_eq!(w.signals.bucket_count(), 1500);
        // 3 cycles at 100 Hz with 1 ms steps: 30 samples, one bucket each.
        let w = Window::new(10, 3, 100.0, 1e-3);
        assert_eq!(w.signals.bucket_count(), 30);
        assert!(w.contains(0.1) && w.contains(0.1299) && !w.contains(0.13));
    }
}
