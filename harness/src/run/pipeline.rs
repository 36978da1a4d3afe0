//! The run loop's observers: each a small type behind [`Observer`], fed at every
//! communication point with the values the master transferred there ([`Transferred`]), and
//! reading any other output only when it needs it (the results writer at its output
//! interval, an interlock for the signal it watches).
//!
//! Order in a run: cycle monitor (it publishes a finished cycle to the others), interlocks,
//! results writer, waveform writer, figure data (where the run draws the figure), progress,
//! checkpointer.

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::figure::{FigureData, FigureObserver};
use super::observer::state_error;
pub use super::observer::{
    Events, Flow, HISTORY_STEPS, History, Observer, Point, RESULT_COLUMNS, Stop, TransferSlots,
    Transferred,
};
use crate::csv::{Cell, CsvWriter};
use crate::error::{HarnessError, Result};
use crate::observe::{
    CYCLE_END_COLUMNS, CYCLE_LEVEL_OUTPUTS, CYCLE_TARGET_OUTPUT, CYCLES_HEADER, CycleBoundary,
    CycleMonitor, CycleSpec,
};
use crate::scenario::Limits;
use crate::system::{Port, Reading, System};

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
    ) -> Self {
        Self {
            monitor,
            path: path.to_path_buf(),
            boundary_ports: BoundaryPorts::of(system),
            step_s,
            left_out,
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
                self.monitor.extend_current(run.iter().map(|s| s.y));
            }
            from_each = through;
        }
        for step in from_each..through + 1 {
            if left_out.is_some_and(|(first, last)| (first..=last).contains(&step)) {
                continue;
            }
            let ended =
                self.monitor
                    .sample_with(history.time_s(step), history.at(step).y, || {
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
        postcard::to_allocvec(&(written, &self.monitor))
            .map(Some)
            .map_err(|e| state_error(self.name(), e))
    }

    fn restore(&mut self, bytes: &[u8]) -> Result<()> {
        let (written, mut monitor): (u64, CycleMonitor) =
            postcard::from_bytes(bytes).map_err(|e| state_error(self.name(), e))?;
        monitor.attach(CsvWriter::resume(&self.path, written)?);
        self.monitor = monitor;
        // Saved at a point it had seen: the resumed run's first stored point is the next.
        self.seen_through = None;
        self.next_cycle = None;
        Ok(())
    }
}

/// The test controller's interlocks (the scenario's `[limits]`). Reads beyond the transferred
/// signals only what an enabled limit watches: z or K_sp_hat at every point, the plant's
/// `specimen_failed` flag where a load cycle ends.
#[derive(Debug)]
pub struct Interlocks {
    limits: Limits,
    displacement: Option<Reading>,
    stiffness_estimate: Option<Reading>,
    failed_flag: Option<(usize, u32)>,
    /// The controller's load program: its `program_done` and `e647_valid` flags, and the
    /// a_hat it ended at.
    program: Option<ProgramFlags>,
}

/// Where the controller reports its load program's end.
#[derive(Debug, Clone, Copy)]
struct ProgramFlags {
    slave: usize,
    done_and_valid: [u32; 2],
    crack: Port,
}

impl ProgramFlags {
    fn of(system: &System) -> Option<Self> {
        let slave = system.index_of("controller")?;
        let description = system.slave(slave).description();
        let flag = |name| description.variable(name).map(|(_, v)| v.value_reference);
        Some(Self {
            slave,
            done_and_valid: [flag("program_done")?, flag("e647_valid")?],
            crack: system.real_port("controller", "a_hat").ok()?,
        })
    }

    /// The program's end at this point, if it ended: (reason, planned).
    fn ended(&self, system: &mut System) -> Result<Option<(String, bool)>> {
        let mut flags = [false; 2];
        system.get_booleans(self.slave, &self.done_and_valid, &mut flags)?;
        let [done, valid] = flags;
        if !done {
            return Ok(None);
        }
        let a_mm = system.get(self.crack)? * 1e3;
        Ok(Some(if valid {
            (
                format!(
                    "the load program ended the test as planned at a_hat = {a_mm:.3} mm (aW_final or dK_final)"
                ),
                true,
            )
        } else {
            (
                format!(
                    "E647 validity: the load program stopped the test at a_hat = {a_mm:.3} mm (the controller's log names the check: the ligament or the a/W range)"
                ),
                false,
            )
        }))
    }
}

impl Interlocks {
    pub fn new(system: &mut System, limits: &Limits) -> Result<Self> {
        let mut reading = |limit: Option<f64>, instance: &str, name: &str| -> Result<_> {
            match limit {
                Some(_) => {
                    let port = system.real_port(instance, name)?;
                    Ok(Some(system.reading(port)))
                }
                None => Ok(None),
            }
        };
        let displacement = reading(limits.displacement_max, "plant", "z")?;
        let stiffness_estimate = reading(limits.stiffness_min, "controller", "K_sp_hat")?;
        let failed_flag = if limits.stop_on_specimen_failure.unwrap_or(true) {
            let plant = system
                .index_of("plant")
                .ok_or_else(|| HarnessError::NoInstance("plant".into()))?;
            // Plants without the flag simply have no such interlock.
            system
                .slave(plant)
                .description()
                .variable("specimen_failed")
                .map(|(_, v)| (plant, v.value_reference))
        } else {
            None
        };
        Ok(Self {
            limits: limits.clone(),
            displacement,
            stiffness_estimate,
            failed_flag,
            program: ProgramFlags::of(system),
        })
    }

    /// The reason to stop at this point, if any, with the cycle it is about where that is a
    /// cycle that ended here.
    fn check(&self, point: &mut Point) -> Result<Option<Stop>> {
        if let (Some(program), Some(record)) = (self.program, &point.finished_cycle)
            && let Some((reason, planned)) = program.ended(point.system)?
        {
            return Ok(Some(Stop {
                reason,
                cycle: Some(record.index),
                planned,
            }));
        }
        Ok(self.interlock(point)?.map(|(reason, cycle)| Stop {
            reason,
            cycle,
            planned: false,
        }))
    }

    /// An interlock's reason to stop at this point, with the cycle it is about.
    fn interlock(&self, point: &mut Point) -> Result<Option<(String, Option<u64>)>> {
        let l = &self.limits;
        let Transferred { y, u, .. } = point.transferred;
        if let Some(max) = l.force_max
            && y > max
        {
            let reason = format!("force limit: y = {y:.1} N above force_max = {max} N");
            return Ok(Some((reason, None)));
        }
        if let Some(min) = l.force_min
            && y < min
        {
            let reason = format!("force limit: y = {y:.1} N below force_min = {min} N");
            return Ok(Some((reason, None)));
        }
        if let Some(max) = l.control_max
            && u.abs() > max
        {
            let reason = format!(
                "control limit: |u| = {:.3} V above control_max = {max} V",
                u.abs()
            );
            return Ok(Some((reason, None)));
        }
        if let (Some(max), Some(port)) = (l.displacement_max, self.displacement) {
            let z = point.system.read(port)?;
            if z.abs() > max {
                let reason = format!(
                    "displacement limit: |z| = {:.6} m above displacement_max = {max} m",
                    z.abs()
                );
                return Ok(Some((reason, None)));
            }
        }
        if let (Some(min), Some(port)) = (l.stiffness_min, self.stiffness_estimate) {
            let k_hat = point.system.read(port)?;
            if k_hat < min {
                let reason = format!(
                    "specimen failure: K_sp_hat = {k_hat:.4e} N/m below stiffness_min = {min:.4e} N/m"
                );
                return Ok(Some((reason, None)));
            }
        }
        if let (Some(drop), Some(record)) = (l.range_drop_pct, &point.finished_cycle)
            && !record.ramp
            && record.range_error_pct < -drop
        {
            let reason = format!(
                "specimen failure: cycle {} range {:.1} N is {:.2} % below the desired range (range_drop_pct = {drop})",
                record.index, record.range_n, -record.range_error_pct
            );
            return Ok(Some((reason, Some(record.index))));
        }
        // The flag is read where a load cycle ends (and at the run's last point): a fatigue
        // test counts its life in cycles, and a read at every step would cost the loop an
        // FMI call a step for a flag that rises once in a whole test.
        if let Some((slave, vr)) = self.failed_flag
            && (point.finished_cycle.is_some() || point.last)
        {
            let mut flag = [false];
            point.system.get_booleans(slave, &[vr], &mut flag)?;
            if flag[0] {
                return Ok(Some(match &point.finished_cycle {
                    Some(record) => (
                        format!(
                            "specimen failure: the plant reports specimen_failed at the end of cycle {}",
                            record.index
                        ),
                        Some(record.index),
                    ),
                    None => (
                        "specimen failure: the plant reports specimen_failed".into(),
                        None,
                    ),
                }));
            }
        }
        Ok(None)
    }
}

impl Observer for Interlocks {
    fn name(&self) -> &'static str {
        "interlocks"
    }

    fn observe(&mut self, point: &mut Point) -> Result<Flow> {
        Ok(match self.check(point)? {
            Some(stop) => Flow::Stop(Box::new(stop)),
            None => Flow::Continue,
        })
    }

    /// Every step where a limit watches a signal at every step; else only the points that
    /// end a cycle (the range drop, the failure flag) and the last one.
    fn next_step(&self, step: u64) -> u64 {
        let l = &self.limits;
        let every_step = l.force_max.is_some()
            || l.force_min.is_some()
            || l.control_max.is_some()
            || l.displacement_max.is_some()
            || l.stiffness_min.is_some();
        if every_step { step + 1 } else { u64::MAX }
    }

    /// The points that end a cycle (not the output rows: no limit watches those).
    fn sees_events(&self) -> Events {
        Events {
            finished_cycles: true,
            output_rows: false,
        }
    }
}

/// The outputs the results writer reads at its output points (the others are transferred).
const READ_AT_OUTPUT: [(&str, &str); 4] = [
    ("controller", "y_ref"),
    ("controller", "e0"),
    ("plant", "K_sp"),
    ("controller", "K_sp_hat"),
];

/// A row's cells: `first`, then `row`'s values, as one array (a writer takes an array's
/// cells in one copy, where a chain of iterators is taken cell by cell).
fn cells<const N: usize, const W: usize>(
    first: [Cell; N],
    row: &[f64; RESULT_COLUMNS.len()],
) -> [Cell; W] {
    const { assert!(W == N + RESULT_COLUMNS.len()) };
    std::array::from_fn(|k| match k.checked_sub(N) {
        None => first[k],
        Some(j) => Cell::Real(row[j]),
    })
}

/// A results.csv line (the time, then the row in [`RESULT_COLUMNS`] order) as its time and
/// its row.
fn split_line(line: [f64; 1 + RESULT_COLUMNS.len()]) -> (f64, [f64; RESULT_COLUMNS.len()]) {
    let [time, y_ref, y, u, e0, k_sp, k_sp_hat, mu] = line;
    (time, [y_ref, y, u, e0, k_sp, k_sp_hat, mu])
}

/// The decimated time series `results.csv`, one row every `decimation` steps, at the last
/// point, and at the point an interlock stopped the run.
#[derive(Debug)]
pub struct ResultsWriter {
    writer: CsvWriter,
    decimation: u64,
    reader: RowReader,
    next_output: u64,
    /// The last row written: its time, then the columns (what a checkpoint keeps), filled in
    /// place; meaningful once `wrote` is set.
    line: [f64; 1 + RESULT_COLUMNS.len()],
    wrote: bool,
}

/// Reads the non-transferred results columns at a point ([`READ_AT_OUTPUT`]) and assembles
/// a row with the transferred ones. The outputs ride along with the propagation's gets
/// where they can ([`System::reading`]): a row then costs no FMI call.
#[derive(Debug)]
pub struct RowReader {
    readings: [Reading; READ_AT_OUTPUT.len()],
}

impl RowReader {
    pub fn new(system: &mut System) -> Result<Self> {
        let mut reading = |(instance, name): (&str, &str)| -> Result<Reading> {
            let port = system.real_port(instance, name)?;
            Ok(system.reading(port))
        };
        let [y_ref, e0, k_sp, k_sp_hat] = READ_AT_OUTPUT;
        Ok(Self {
            readings: [
                reading(y_ref)?,
                reading(e0)?,
                reading(k_sp)?,
                reading(k_sp_hat)?,
            ],
        })
    }

    /// A row in [`RESULT_COLUMNS`] order at this point.
    pub fn row(&mut self, point: &mut Point) -> Result<[f64; RESULT_COLUMNS.len()]> {
        let mut line = [0.0; 1 + RESULT_COLUMNS.len()];
        self.line(point, &mut line)?;
        Ok(split_line(line).1)
    }

    /// The point's time and its row, as results.csv has them, written in place (the row
    /// goes on to the file without a copy of its own).
    #[inline]
    pub fn line(
        &mut self,
        point: &mut Point,
        line: &mut [f64; 1 + RESULT_COLUMNS.len()],
    ) -> Result<()> {
        let [y_ref, e0, k_sp, k_sp_hat] = point.system.read_all(&self.readings)?;
        let t = point.transferred;
        *line = [point.time_s, y_ref, t.y, t.u, e0, k_sp, k_sp_hat, t.mu];
        Ok(())
    }
}

impl ResultsWriter {
    pub fn new(system: &mut System, writer: CsvWriter, decimation: u64) -> Result<Self> {
        Ok(Self {
            writer,
            decimation: decimation.max(1),
            reader: RowReader::new(system)?,
            next_output: 0,
            line: [0.0; 1 + RESULT_COLUMNS.len()],
            wrote: false,
        })
    }

    /// The last row written: its time and the columns.
    pub fn last_row(&self) -> Option<(f64, [f64; RESULT_COLUMNS.len()])> {
        self.wrote.then(|| split_line(self.line))
    }
}

impl Observer for ResultsWriter {
    fn name(&self) -> &'static str {
        "results writer"
    }

    fn observe(&mut self, point: &mut Point) -> Result<Flow> {
        // The next output step, kept instead of a division at every step (re-derived after
        // a resume, where the run starts past it).
        if point.step > self.next_output {
            self.next_output = point.step.next_multiple_of(self.decimation);
        }
        let due = point.step == self.next_output;
        if due {
            self.next_output += self.decimation;
        }
        if due || point.last {
            self.reader.line(point, &mut self.line)?;
            self.wrote = true;
            self.writer.reals(&self.line)?;
            point.output_row = Some(split_line(self.line).1);
        }
        Ok(Flow::Continue)
    }

    fn next_step(&self, step: u64) -> u64 {
        self.next_output.max(step + 1)
    }

    fn finish(&mut self) -> Result<()> {
        self.writer.flush()
    }

    fn save(&mut self) -> Result<Option<Vec<u8>>> {
        let written = self.writer.written()?;
        postcard::to_allocvec(&(written, self.last_row()))
            .map(Some)
            .map_err(|e| state_error(self.name(), e))
    }

    fn restore(&mut self, bytes: &[u8]) -> Result<()> {
        let (written, last_row): (u64, Option<(f64, [f64; RESULT_COLUMNS.len()])>) =
            postcard::from_bytes(bytes).map_err(|e| state_error(self.name(), e))?;
        self.writer.cut_back(written)?;
        self.wrote = last_row.is_some();
        if let Some((time, row)) = last_row {
            self.line[0] = time;
            self.line[1..].copy_from_slice(&row);
        }
        Ok(())
    }
}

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

/// The observers every run has, in pipeline order: the cycle monitor (cycles.csv), the
/// interlocks, the results writer (results.csv), the waveform writer (waveforms.csv) and the
/// figure's data.
#[derive(Debug)]
pub struct Recording {
    pub cycles: CycleObserver,
    pub interlocks: Interlocks,
    pub results: ResultsWriter,
    /// waveforms.csv, where the run keeps full-rate cycles.
    pub waveforms: Option<WaveformWriter>,
    /// The figure's data, where the run draws the figure.
    pub figure: Option<FigureObserver>,
}

/// What a [`Recording`] is made of.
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
    /// The planned test: stop time (s), test frequency (Hz), step (s).
    pub planned: (f64, f64, f64),
    /// Keep the figure's data.
    pub figure: bool,
    /// The cycles kept at full rate in waveforms.csv, and the test frequency that numbers
    /// them; `None`: no waveforms.csv.
    pub waveforms: Option<(WaveformSchedule, f64)>,
    /// results.csv and waveforms.csv formatted on threads of their own
    /// ([`CsvWriter::in_background`]): for runs that write many rows.
    pub background_writers: bool,
}

impl Recording {
    /// New files in `spec.out_dir` (which must exist): results.csv and cycles.csv with their
    /// headers.
    pub fn create(system: &mut System, spec: &RecordingSpec) -> Result<Self> {
        let mut header = vec!["time"];
        header.extend(RESULT_COLUMNS);
        let results = CsvWriter::create(&spec.out_dir.join("results.csv"), &header)?;
        let cycles = CsvWriter::create(&spec.out_dir.join("cycles.csv"), &CYCLES_HEADER)?;
        let waveforms = match spec.waveforms {
            Some(_) => Some(CsvWriter::create(
                &spec.out_dir.join("waveforms.csv"),
                &waveform_header(),
            )?),
            None => None,
        };
        Self::with(system, spec, results, Some(cycles), waveforms)
    }

    /// The files of a run in `spec.out_dir` as they are, for [`Recording::restore`].
    pub fn reopen(system: &mut System, spec: &RecordingSpec) -> Result<Self> {
        let results = CsvWriter::reopen(&spec.out_dir.join("results.csv"))?;
        let waveforms = match spec.waveforms {
            Some(_) => Some(CsvWriter::reopen(&spec.out_dir.join("waveforms.csv"))?),
            None => None,
        };
        Self::with(system, spec, results, None, waveforms)
    }

    fn with(
        system: &mut System,
        spec: &RecordingSpec,
        results: CsvWriter,
        cycles: Option<CsvWriter>,
        waveforms: Option<CsvWriter>,
    ) -> Result<Self> {
        let (results, waveforms) = if spec.background_writers {
            (
                results.in_background()?,
                waveforms.map(CsvWriter::in_background).transpose()?,
            )
        } else {
            (results, waveforms)
        };
        let (stop_s, frequency_hz, step_s) = spec.planned;
        Ok(Self {
            cycles: CycleObserver::new(
                CycleMonitor::new(spec.cycles, 0.0, cycles).filtered(step_s),
                &spec.out_dir.join("cycles.csv"),
                system,
                step_s,
                spec.injected_fault,
            ),
            interlocks: Interlocks::new(system, spec.limits)?,
            results: ResultsWriter::new(system, results, spec.decimation)?,
            waveforms: match (waveforms, &spec.waveforms) {
                (Some(writer), Some((schedule, frequency_hz))) => Some(WaveformWriter::new(
                    system,
                    writer,
                    schedule.clone(),
                    *frequency_hz,
                    step_s,
                )?),
                _ => None,
            },
            figure: spec
                .figure
                .then(|| FigureObserver::new(system, FigureData::new(stop_s, frequency_hz, step_s)))
                .transpose()?,
        })
    }

    /// All of them, in pipeline order.
    pub fn observers(&mut self) -> Vec<&mut dyn Observer> {
        let mut all: Vec<&mut dyn Observer> =
            vec![&mut self.cycles, &mut self.interlocks, &mut self.results];
        if let Some(w) = self.waveforms.as_mut() {
            all.push(w);
        }
        if let Some(f) = self.figure.as_mut() {
            all.push(f);
        }
        all
    }

    /// The saved states of the stateful ones (what [`Recording::restore`] takes).
    pub fn save(&mut self) -> Result<Vec<Vec<u8>>> {
        let mut states = Vec::new();
        for observer in self.observers() {
            if let Some(state) = observer.save()? {
                states.push(state);
            }
        }
        Ok(states)
    }

    /// Continue from [`Recording::save`]'s states (cycle monitor, results writer, waveform
    /// writer and figure data where the run has them).
    pub fn restore(&mut self, states: &[Vec<u8>]) -> Result<()> {
        let mut stateful: Vec<&mut dyn Observer> = vec![&mut self.cycles, &mut self.results];
        if let Some(w) = self.waveforms.as_mut() {
            stateful.push(w);
        }
        if let Some(f) = self.figure.as_mut() {
            stateful.push(f);
        }
        if states.len() != stateful.len() {
            return Err(HarnessError::CheckpointState {
                observer: "observers",
                message: format!(
                    "{} observer states; a run has {}",
                    states.len(),
                    stateful.len()
                ),
            });
        }
        for (observer, bytes) in stateful.into_iter().zip(states) {
            observer.restore(bytes)?;
        }
        Ok(())
    }
}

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
