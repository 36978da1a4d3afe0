//! The cycle monitor as an observer: per-cycle ISO 12108 evaluation of the transferred
//! force into cycles.csv, with what the FMUs report where each cycle ends.

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::csv::CsvWriter;
use crate::cycle_monitor::{
    CYCLE_END_COLUMNS, CYCLE_LEVEL_OUTPUTS, CYCLE_TARGET_OUTPUT, CycleBoundary, CycleMonitor,
};
use crate::error::Result;
use crate::run::observer::{Flow, Observer, Point, state_error};
use crate::system::{Port, System};

/// Per-cycle ISO 12108 evaluation of the transferred force, into cycles.csv.
#[derive(Debug)]
pub struct CycleObserver {
    pub monitor: CycleMonitor,
    path: PathBuf,
    /// What the FMUs report at a cycle boundary ([`CYCLE_END_COLUMNS`], the controller's
    /// desired levels), read once a cycle where the FMUs have them, by calls of their own:
    /// they do not ride along with the propagation ([`System::reading`]), which would have
    /// the FMUs compute them (a_hat inverts the compliance curve) at every point.
    boundary_ports: BoundaryPorts,
    step_s: f64,
    /// The points whose load-cell reading is an injected fault (first, last): left out of the
    /// evaluation, which judges the force the specimen carried, not a reading known false.
    left_out: Option<(u64, u64)>,
    /// The least and largest y - judged force of the run so far, N (the load cell's
    /// reading against the specimen's force); followed only where the specimen is judged.
    pub cell_minus_judged_n: Option<(f64, f64)>,
    follows_difference: bool,
    /// The last point whose sample the monitor took (`None`: none in this process yet).
    seen_through: Option<u64>,
    /// The first step of the next cycle, and the cycle it was found for (found once a cycle).
    next_cycle: Option<(Option<u64>, u64)>,
    /// When cycles.csv was last written out: it is, at the end of a cycle, once a second,
    /// so that the file lags the run by about a second at most (a full disk is found then,
    /// and what is on it is current).
    flushed_at: Instant,
}

/// How often cycles.csv is written out.
const CYCLES_FLUSH_S: f64 = 1.0;

/// The ports of [`CycleBoundary`]'s values.
#[derive(Debug, Clone, Copy)]
struct BoundaryPorts {
    ended: [Option<Port>; CYCLE_END_COLUMNS.len()],
    levels: Option<[Port; 2]>,
    dk_target: Option<Port>,
}

impl BoundaryPorts {
    fn of(system: &System) -> Self {
        let level = |name| system.real_port("controller", name).ok();
        let [peak, valley] = CYCLE_LEVEL_OUTPUTS.map(level);
        Self {
            ended: CYCLE_END_COLUMNS
                .map(|(_, instance, name)| system.real_port(instance, name).ok()),
            levels: peak.zip(valley).map(|(p, v)| [p, v]),
            dk_target: level(CYCLE_TARGET_OUTPUT),
        }
    }

    fn read(&self, system: &mut System) -> Result<CycleBoundary> {
        let mut boundary = CycleBoundary::NONE;
        for (value, port) in boundary.ended.iter_mut().zip(self.ended) {
            if let Some(port) = port {
                *value = system.get(port)?;
            }
        }
        if let Some([peak, valley]) = self.levels {
            boundary.levels = Some((system.get(peak)?, system.get(valley)?));
        }
        if let Some(port) = self.dk_target {
            boundary.dk_target = system.get(port)?;
        }
        Ok(boundary)
    }
}

impl CycleObserver {
    pub fn new(
        monitor: CycleMonitor,
        path: &Path,
        system: &System,
        step_s: f64,
        left_out: Option<(u64, u64)>,
        follows_difference: bool,
    ) -> Self {
        Self {
            monitor,
            path: path.to_path_buf(),
            boundary_ports: BoundaryPorts::of(system),
            step_s,
            left_out,
            cell_minus_judged_n: None,
            follows_difference,
            seen_through: None,
            next_cycle: None,
            flushed_at: Instant::now(),
        }
    }
}

impl CycleObserver {
    /// The points left out of the evaluation as an injected fault's (first, last).
    pub fn left_out(&self) -> Option<(u64, u64)> {
        self.left_out
    }
}

impl Observer for CycleObserver {
    fn name(&self) -> &'static str {
        "cycle monitor"
    }

    /// The samples since the last call; a cycle can end only at this point's sample, since
    /// [`Observer::next_step`] is the first step of the next cycle.
    fn observe(&mut self, point: &mut Point) -> Result<Flow> {
        let (ports, system) = (self.boundary_ports, &mut *point.system);
        let history = point.history;
        let (from, through) = (history.first_after(self.seen_through), point.step);
        for run in history.between(from, through + 1) {
            self.monitor.effort.take(run.iter().map(|s| s.u));
            // Judging the cell, the judged force is y itself: nothing to follow.
            if self.follows_difference {
                for s in run {
                    let d = s.y - s.judged;
                    let (lo, hi) = self.cell_minus_judged_n.unwrap_or((d, d));
                    self.cell_minus_judged_n = Some((lo.min(d), hi.max(d)));
                }
            }
        }
        let mut finished = None;
        let mut from_each = from;
        let left_out = self
            .left_out
            .filter(|&(first, last)| first <= through && last >= from);
        if left_out.is_none()
            && through > from
            && self.monitor.in_current_cycle(history.time_s(through - 1))
        {
            // Every sample before this point's is in the current cycle (the cycle index
            // never falls): only the peak, valley and mean to follow.
            for run in history.between(from, through) {
                self.monitor.extend_current(run.iter().map(|s| s.judged));
            }
            from_each = through;
        }
        for step in from_each..through + 1 {
            if left_out.is_some_and(|(first, last)| (first..=last).contains(&step)) {
                continue;
            }
            let ended =
                self.monitor
                    .sample_with(history.time_s(step), history.at(step).judged, || {
                        ports.read(system)
                    })?;
            if ended.is_some() {
                finished = ended;
            }
        }
        self.seen_through = Some(through);
        let current = self.monitor.current_cycle();
        if self.next_cycle.is_none_or(|(cycle, _)| cycle != current) {
            let step = self.monitor.next_cycle_step(through, self.step_s);
            self.next_cycle = Some((current, step));
        }
        // Written only where a cycle ended: the point starts with none.
        if finished.is_some() {
            point.finished_cycle = finished;
            if self.flushed_at.elapsed().as_secs_f64() >= CYCLES_FLUSH_S {
                self.monitor.flush()?;
                self.flushed_at = Instant::now();
            }
        }
        Ok(Flow::Continue)
    }

    fn next_step(&self, step: u64) -> u64 {
        match self.next_cycle {
            Some((_, next)) => next.max(step + 1),
            None => step + 1,
        }
    }

    fn follows_every_sample(&self) -> bool {
        true
    }

    fn finish(&mut self) -> Result<()> {
        self.monitor.flush()
    }

    fn save(&mut self) -> Result<Option<Vec<u8>>> {
        let written = self.monitor.written()?;
        postcard::to_allocvec(&(written, &self.monitor, self.cell_minus_judged_n))
            .map(Some)
            .map_err(|e| state_error(self.name(), e))
    }

    fn restore(&mut self, bytes: &[u8]) -> Result<()> {
        let (written, mut monitor, difference): (u64, CycleMonitor, Option<(f64, f64)>) =
            postcard::from_bytes(bytes).map_err(|e| state_error(self.name(), e))?;
        self.cell_minus_judged_n = difference;
        monitor.attach(CsvWriter::resume(&self.path, written)?);
        self.monitor = monitor;
        // Saved at a point it had seen: the resumed run's first stored point is the next.
        self.seen_through = None;
        self.next_cycle = None;
        Ok(())
    }
}
