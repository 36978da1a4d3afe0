//! One run of a scenario: load and check the FMUs, set parameters, initialize, step, observe,
//! and write `results.csv`, `cycles.csv`, `summary.json` and `figure.png`.
//!
//! Everything that can be wrong with the input (scenario, FMUs, variable names, parameter
//! values refused at initialization) is found before the output folder is touched.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;

use crate::error::{HarnessError, Result};
use crate::observe::{
    CYCLES_HEADER, Cell, CsvWriter, CycleMonitor, CycleRecord, CycleSpec, CycleStats, Envelope,
};
use crate::plot::{FigureSignals, write_figure};

pub mod checkpoint;
use crate::scenario::{Algorithm, Duration, Limits, Scenario, Value};
use crate::slave::FmuArchive;
use crate::system::{Port, System, set_parameter};

/// The signals of `results.csv`, in column order after time.
pub const RECORDED: [(&str, &str); 7] = [
    ("controller", "y_ref"),
    ("plant", "y"),
    ("controller", "u"),
    ("controller", "e0"),
    ("plant", "K_sp"),
    ("controller", "K_sp_hat"),
    ("plant", "mu"),
];

/// Buckets of the figure's envelope.
const FIGURE_BUCKETS: usize = 2000;

#[derive(Debug, Clone)]
pub struct RunOptions {
    pub out_dir: PathBuf,
    /// Folder holding `<modelIdentifier>.fmu` files (used where the scenario names none).
    pub fmu_dir: PathBuf,
    pub progress: bool,
    pub figure: bool,
    /// Write a checkpoint to `<out_dir>/checkpoint/` every this many load cycles.
    pub checkpoint_every_cycles: Option<f64>,
}

/// `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub scenario: String,
    pub plant: String,
    pub estimator: bool,
    pub algorithm: String,
    pub status: String,
    pub error: Option<String>,
    pub cycles_evaluated: u64,
    pub cycles_failed: u64,
    pub first_failed_cycle: Option<u64>,
    pub max_peak_error_pct: f64,
    pub max_range_error_pct: f64,
    pub iso12108_pass: bool,
    /// Why an interlock stopped the test, when one did.
    pub stop_reason: Option<String>,
    pub stopped_at_s: Option<f64>,
    pub stopped_in_cycle: Option<u64>,
    pub tolerance_pct: f64,
    pub ramp_cycles: u64,
    #[serde(rename = "final_K_sp")]
    pub final_k_sp: f64,
    #[serde(rename = "final_K_sp_hat")]
    pub final_k_sp_hat: f64,
    pub steps: u64,
    pub step_s: f64,
    pub stop_time_s: f64,
    pub wall_s: f64,
    pub fmus: Vec<FmuInfo>,
}

#[derive(Debug, Clone, Serialize)]
pub struct FmuInfo {
    pub instance: String,
    pub path: String,
    pub guid: String,
}

/// Where the FMU for `identifier` is, following the scenario or the FMU folder.
fn fmu_path(explicit: &Option<PathBuf>, dir: &Path, identifier: &str) -> PathBuf {
    explicit
        .clone()
        .unwrap_or_else(|| dir.join(format!("{identifier}.fmu")))
}

/// A real parameter's start value from the modelDescription (the FMU's default).
fn start_value(archive: &FmuArchive, name: &str) -> Option<f64> {
    match archive.description.variable(name)?.1.kind {
        model_description::VariableKind::Real(ref r) => r.start,
        _ => None,
    }
}

fn value_as_f64(v: &Value) -> Option<f64> {
    match v {
        Value::Float(x) => Some(*x),
        Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// The controller's test frequency f: the scenario's value, else the FMU's start value.
pub(crate) fn test_frequency_hz(scenario: &Scenario, controller: &FmuArchive) -> f64 {
    scenario
        .controller
        .get("f")
        .and_then(value_as_f64)
        .or_else(|| start_value(controller, "f"))
        .unwrap_or(1.0)
}

/// The stop time in s for a test frequency.
pub(crate) fn stop_time_s(scenario: &Scenario, frequency_hz: f64) -> f64 {
    match scenario.duration {
        Duration::Seconds(t) => t,
        Duration::Cycles(c) => c / frequency_hz,
    }
}

/// The number of communication steps of the run.
fn step_count(scenario: &Scenario, frequency_hz: f64) -> Result<(u64, f64)> {
    let stop = stop_time_s(scenario, frequency_hz);
    let steps = (stop / scenario.step_s).round();
    if steps < 1.0
        || ((steps * scenario.step_s - stop).abs() > 1e-6 * scenario.step_s.max(stop * 1e-9))
    {
        return Err(HarnessError::Scenario {
            path: scenario.source.clone(),
            message: format!(
                "the stop time {stop} s is not a whole number of steps of {} s",
                scenario.step_s
            ),
        });
    }
    Ok((steps as u64, steps * scenario.step_s))
}

/// The test controller's interlocks (the scenario's `[limits]`), checked at every point.
struct Interlocks {
    limits: Limits,
    displacement: Option<Port>,
    failed_flag: Option<(usize, u32)>,
}

impl Interlocks {
    fn new(system: &System, limits: &Limits) -> Result<Self> {
        let displacement = match limits.displacement_max {
            Some(_) => Some(system.real_port("plant", "z")?),
            None => None,
        };
        let failed_flag = if limits.stop_on_specimen_failure.unwrap_or(true) {
            let plant = system
                .index_of("plant")
                .ok_or_else(|| HarnessError::Invalid("no plant instance".into()))?;
            // Plants without the flag simply have no such interlock.
            system.slaves[plant]
                .description()
                .variable("specimen_failed")
                .map(|(_, v)| (plant, v.value_reference))
        } else {
            None
        };
        Ok(Self {
            limits: limits.clone(),
            displacement,
            failed_flag,
        })
    }

    /// The reason to stop now, if any. `values` are the recorded signals (RECORDED order).
    fn check(
        &self,
        system: &mut System,
        values: &[f64],
        finished: Option<&CycleRecord>,
    ) -> Result<Option<String>> {
        let l = &self.limits;
        let (y, u, k_hat) = (values[1], values[2], values[5]);
        if let Some(max) = l.force_max
            && y > max
        {
            return Ok(Some(format!(
                "force limit: y = {y:.1} N above force_max = {max} N"
            )));
        }
        if let Some(min) = l.force_min
            && y < min
        {
            return Ok(Some(format!(
                "force limit: y = {y:.1} N below force_min = {min} N"
            )));
        }
        if let Some(max) = l.control_max
            && u.abs() > max
        {
            return Ok(Some(format!(
                "control limit: |u| = {:.3} V above control_max = {max} V",
                u.abs()
            )));
        }
        if let (Some(max), Some(port)) = (l.displacement_max, self.displacement) {
            let z = system.get(port)?;
            if z.abs() > max {
                return Ok(Some(format!(
                    "displacement limit: |z| = {:.6} m above displacement_max = {max} m",
                    z.abs()
                )));
            }
        }
        if let Some(min) = l.stiffness_min
            && k_hat < min
        {
            return Ok(Some(format!(
                "specimen failure: K_sp_hat = {k_hat:.4e} N/m below stiffness_min = {min:.4e} N/m"
            )));
        }
        if let (Some(drop), Some(record)) = (l.range_drop_pct, finished)
            && !record.ramp
            && record.range_error_pct < -drop
        {
            return Ok(Some(format!(
                "specimen failure: cycle {} range {:.1} N is {:.2} % below the desired range (range_drop_pct = {drop})",
                record.index, record.range_n, -record.range_error_pct
            )));
        }
        if let Some((slave, vr)) = self.failed_flag {
            let mut flag = [false];
            system.slaves[slave].get_boolean(&[vr], &mut flag)?;
            if flag[0] {
                return Ok(Some(
                    "specimen failure: the plant reports specimen_failed".into(),
                ));
            }
        }
        Ok(None)
    }
}

/// The recorded signals of one slave, read with one call per step.
struct ProbeGroup {
    slave: usize,
    vrs: Vec<u32>,
    /// Column of each value in the recorded row.
    columns: Vec<usize>,
    buffer: Vec<f64>,
}

/// The result of [`run`]: the summary and where the files are.
#[derive(Debug, Clone)]
pub struct RunReport {
    pub summary: Summary,
    pub out_dir: PathBuf,
}

/// Run one scenario.
pub fn run(scenario: &Scenario, options: &RunOptions) -> Result<RunReport> {
    execute(scenario, options, None)
}

/// Continue the run whose output folder is `dir` from its last checkpoint, to the same files an
/// uninterrupted run writes.
pub fn resume(dir: &Path, options: &RunOptions) -> Result<RunReport> {
    let point = checkpoint::read(dir)?;
    let options = RunOptions {
        out_dir: dir.to_path_buf(),
        checkpoint_every_cycles: point.meta.checkpoint_every_cycles,
        ..options.clone()
    };
    let scenario = point.scenario.clone();
    execute(&scenario, &options, Some(point))
}

fn execute(
    scenario: &Scenario,
    options: &RunOptions,
    resume_from: Option<checkpoint::Point>,
) -> Result<RunReport> {
    let started = Instant::now();
    let (controller_path, plant_path) = match &resume_from {
        Some(p) => (p.meta.controller_fmu.clone(), p.meta.plant_fmu.clone()),
        None => (
            fmu_path(
                &scenario.controller_fmu,
                &options.fmu_dir,
                "fatigue_controller",
            ),
            fmu_path(
                &scenario.plant_fmu,
                &options.fmu_dir,
                scenario.plant.model_identifier(),
            ),
        ),
    };
    let controller_fmu = FmuArchive::open(&controller_path)?;
    let plant_fmu = FmuArchive::open(&plant_path)?;

    let frequency_hz = test_frequency_hz(scenario, &controller_fmu);
    if !(frequency_hz.is_finite() && frequency_hz > 0.0) {
        return Err(HarnessError::InvalidValue {
            instance: "controller".into(),
            name: "f".into(),
            message: format!("{frequency_hz} Hz must be positive"),
        });
    }
    let (steps, stop_s) = step_count(scenario, frequency_hz)?;
    let h = scenario.step_s;

    let controller = controller_fmu.instantiate("controller")?;
    let plant = plant_fmu.instantiate("plant")?;
    let mut system = System::new(
        vec![Box::new(controller), Box::new(plant)],
        scenario.algorithm,
    )?;
    let (ci, pi) = (0, 1);

    system.initialize(0.0, Some(stop_s), |system| {
        // The controller's actuator follows the plant unless the scenario says otherwise.
        if !scenario.controller.contains_key("actuator") {
            set_parameter(
                system.slaves[ci].as_mut(),
                "actuator",
                &Value::Integer(i64::from(scenario.plant.actuator_code())),
            )?;
        }
        for (name, value) in &scenario.controller {
            set_parameter(system.slaves[ci].as_mut(), name, value)?;
        }
        for (name, value) in &scenario.plant_parameters {
            set_parameter(system.slaves[pi].as_mut(), name, value)?;
        }
        Ok(())
    })?;

    let ports: Vec<Port> = RECORDED
        .iter()
        .map(|(instance, name)| system.real_port(instance, name))
        .collect::<Result<_>>()?;
    let read_param = |system: &mut System, name: &str| -> Result<f64> {
        let port = system.real_port("controller", name)?;
        system.get(port)
    };
    let amplitude = read_param(&mut system, "A_d")?;
    let mean = read_param(&mut system, "B_d")?;
    let ramp = read_param(&mut system, "ramp_cycles")?;
    let estimator_on = {
        let md = system.slaves[ci].description();
        let (_, v) = crate::system::lookup(md, "controller", "estimator_on")?;
        let vr = v.value_reference;
        let mut b = [true];
        system.slaves[ci].get_boolean(&[vr], &mut b)?;
        b[0]
    };
    let spec = CycleSpec {
        frequency_hz,
        desired_peak_n: mean + amplitude,
        desired_range_n: 2.0 * amplitude,
        ramp_cycles: ramp.ceil().max(0.0) as u64,
        tolerance_pct: 2.0,
    };
    if spec.desired_range_n <= 0.0 {
        return Err(HarnessError::InvalidValue {
            instance: "controller".into(),
            name: "A_d".into(),
            message: "the force amplitude must be positive for ISO 12108 evaluation".into(),
        });
    }

    let checkpoint_steps = match options.checkpoint_every_cycles {
        Some(c) => {
            let n = (c / frequency_hz / h).round();
            if !(c > 0.0 && n >= 1.0 && (n * h * frequency_hz - c).abs() < 1e-9 * c.max(1.0)) {
                return Err(HarnessError::Invalid(format!(
                    "--checkpoint-every {c}: must be a positive number of cycles that is a whole number of steps"
                )));
            }
            Some(n as u64)
        }
        None => None,
    };

    // Input is good: from here on the output folder is written.
    let results_path = options.out_dir.join("results.csv");
    let cycles_path = options.out_dir.join("cycles.csv");
    let (mut results, mut monitor, mut envelope, first_step) = match resume_from {
        Some(point) => {
            for (slave, state) in system
                .slaves
                .iter_mut()
                .zip([&point.controller_state, &point.plant_state])
            {
                slave.restore_state(state)?;
            }
            let mut monitor = point.monitor;
            monitor.attach(CsvWriter::resume(&cycles_path, point.meta.cycles_bytes)?);
            (
                CsvWriter::resume(&results_path, point.meta.results_bytes)?,
                monitor,
                point.envelope,
                point.meta.step,
            )
        }
        None => {
            std::fs::create_dir_all(&options.out_dir)
                .map_err(|e| HarnessError::io(&options.out_dir, e))?;
            let mut header = vec!["time"];
            header.extend(RECORDED.iter().map(|(_, n)| *n));
            let results = CsvWriter::create(&results_path, &header)?;
            let cycles = CsvWriter::create(&cycles_path, &CYCLES_HEADER)?;
            (
                results,
                CycleMonitor::new(spec, 0.0, Some(cycles)),
                Envelope::new(0.0, stop_s, FIGURE_BUCKETS, RECORDED.len()),
                0,
            )
        }
    };
    let interval = scenario
        .output_interval_s
        .unwrap_or_else(|| h.max(stop_s / 100_000.0));
    let decimation = ((interval / h).round() as u64).max(1);

    let progress = if options.progress {
        let pb = indicatif::ProgressBar::with_draw_target(
            Some(steps),
            indicatif::ProgressDrawTarget::hidden(),
        );
        pb.set_style(
            indicatif::ProgressStyle::with_template(
                "{msg} [{bar:40}] {percent}% {elapsed} (eta {eta})",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        pb.set_message(format!("{} on {}", scenario.name, scenario.plant.name()));
        Some(pb)
    } else {
        None
    };
    let mut shown = false;

    // Split the ports per slave for one get per slave and step.
    let mut per_slave: Vec<ProbeGroup> = Vec::new();
    for (k, p) in ports.iter().enumerate() {
        let group = match per_slave.iter().position(|g| g.slave == p.slave) {
            Some(i) => &mut per_slave[i],
            None => {
                per_slave.push(ProbeGroup {
                    slave: p.slave,
                    vrs: Vec::new(),
                    columns: Vec::new(),
                    buffer: Vec::new(),
                });
                let last = per_slave.len() - 1;
                &mut per_slave[last]
            }
        };
        group.vrs.push(p.value_reference);
        group.columns.push(k);
        group.buffer.push(0.0);
    }
    let mut values = vec![0.0; RECORDED.len()];
    let force_index = 1;
    let interlocks = Interlocks::new(&system, &scenario.limits)?;
    let mut stop: Option<(String, f64, u64)> = None;

    let mut outcome: Result<()> = Ok(());
    let mut completed_steps = 0;
    for n in first_step..=steps {
        let t = n as f64 * h;
        let step_result = (|| -> Result<()> {
            if let Some(every) = checkpoint_steps
                && n > first_step
                && n < steps
                && n % every == 0
            {
                let meta = checkpoint::Meta {
                    version: checkpoint::VERSION,
                    step: n,
                    time_s: t,
                    results_bytes: results.written()?,
                    cycles_bytes: monitor.written()?,
                    controller_fmu: controller_path.clone(),
                    plant_fmu: plant_path.clone(),
                    checkpoint_every_cycles: options.checkpoint_every_cycles,
                };
                let controller_state = system.slaves[ci].save_state()?;
                let plant_state = system.slaves[pi].save_state()?;
                checkpoint::write(
                    &options.out_dir,
                    &meta,
                    scenario,
                    &monitor,
                    &envelope,
                    &controller_state,
                    &plant_state,
                )?;
            }
            system.propagate()?;
            for g in per_slave.iter_mut() {
                system.slaves[g.slave].get_real(&g.vrs, &mut g.buffer)?;
                for (&k, &v) in g.columns.iter().zip(g.buffer.iter()) {
                    values[k] = v;
                }
            }
            let finished = monitor.sample(t, values[force_index])?;
            envelope.add(t, &values);
            let tripped = interlocks.check(&mut system, &values, finished.as_ref())?;
            if n % decimation == 0 || n == steps || tripped.is_some() {
                results.row(
                    std::iter::once(Cell::Real(t)).chain(values.iter().map(|&v| Cell::Real(v))),
                )?;
            }
            if let Some(reason) = tripped {
                stop = Some((reason, t, (t * frequency_hz + 1e-9).floor() as u64));
                return Ok(());
            }
            if n < steps {
                system.step(t, h)?;
            }
            Ok(())
        })();
        if let Err(e) = step_result {
            outcome = Err(e);
            break;
        }
        completed_steps = n;
        if stop.is_some() {
            break;
        }
        if let Some(pb) = &progress
            && n % 1000 == 0
        {
            if !shown && started.elapsed().as_secs_f64() > 1.0 {
                pb.set_draw_target(indicatif::ProgressDrawTarget::stderr());
                shown = true;
            }
            pb.set_position(n);
        }
    }
    if let Some(pb) = &progress {
        pb.finish_and_clear();
    }
    results.flush()?;
    monitor.flush()?;
    for s in &mut system.slaves {
        let _ = s.terminate();
    }

    let stats: CycleStats = monitor.stats.clone();
    let error = outcome.as_ref().err().map(|e| e.to_string());
    let summary = Summary {
        scenario: scenario.name.clone(),
        plant: scenario.plant.name().to_string(),
        estimator: estimator_on,
        algorithm: match system.algorithm() {
            Algorithm::GaussSeidel => "gauss-seidel".into(),
            Algorithm::Jacobi => "jacobi".into(),
        },
        status: if error.is_some() {
            "failed".into()
        } else if stop.is_some() {
            "stopped".into()
        } else {
            "completed".into()
        },
        error,
        cycles_evaluated: stats.cycles_evaluated,
        cycles_failed: stats.cycles_failed,
        first_failed_cycle: stats.first_failed_cycle,
        max_peak_error_pct: stats.max_peak_error_pct,
        max_range_error_pct: stats.max_range_error_pct,
        iso12108_pass: stats.cycles_evaluated > 0 && stats.cycles_failed == 0 && outcome.is_ok(),
        stop_reason: stop.as_ref().map(|s| s.0.clone()),
        stopped_at_s: stop.as_ref().map(|s| s.1),
        stopped_in_cycle: stop.as_ref().map(|s| s.2),
        tolerance_pct: spec.tolerance_pct,
        ramp_cycles: spec.ramp_cycles,
        final_k_sp: values[4],
        final_k_sp_hat: values[5],
        steps: completed_steps,
        step_s: h,
        stop_time_s: stop_s,
        wall_s: started.elapsed().as_secs_f64(),
        fmus: [("controller", &controller_fmu), ("plant", &plant_fmu)]
            .iter()
            .map(|(i, a)| FmuInfo {
                instance: i.to_string(),
                path: a.path.display().to_string(),
                guid: a.description.guid.clone(),
            })
            .collect(),
    };
    write_json(&options.out_dir.join("summary.json"), &summary)?;
    if options.figure {
        let title = format!(
            "{} on {} machine, estimator {} - max range error {:.3} %, ISO 12108 {}",
            scenario.name,
            scenario.plant.name(),
            if estimator_on { "on" } else { "off" },
            summary.max_range_error_pct,
            if summary.iso12108_pass {
                "pass"
            } else {
                "FAIL"
            }
        );
        write_figure(
            &options.out_dir.join("figure.png"),
            &title,
            &envelope,
            FigureSignals {
                force: 1,
                control: 2,
                stiffness: 4,
                stiffness_estimate: 5,
                error: 3,
            },
            (
                spec.desired_peak_n,
                spec.desired_peak_n - spec.desired_range_n,
            ),
        )?;
    }
    outcome?;
    Ok(RunReport {
        summary,
        out_dir: options.out_dir.clone(),
    })
}

/// Write JSON through a temporary file and a rename, so a reader never sees half a file.
pub fn write_json(path: &Path, value: &impl Serialize) -> Result<()> {
    let text =
        serde_json::to_string_pretty(value).map_err(|e| HarnessError::Invalid(e.to_string()))?;
    let tmp = path.with_extension("json.tmp");
    std::fs::write(&tmp, text + "\n").map_err(|e| HarnessError::io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| HarnessError::io(path, e))
}
