//! The harness's run against the thinnest possible master on the same FMUs, in one run:
//! the reference loop calls the FMUs' C functions directly (getReal, setReal, doStep; no
//! observers, no error context), in the same Gauss-Seidel order. Also the controller period's
//! latency (set y, mu + doStep + get u) as percentiles.
//!
//! `cargo bench --bench masters` (packages the FMUs first). Prints, per case, µs per coupled
//! step of each and the ratio harness / reference.

// Bench code: a failed unwrap is a failed benchmark.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::time::Instant;

use harness::run::{Archives, Instances, RunOptions, fmu_paths, run_with};
use harness::scenario::{Duration, PlantKind, Scenario, Value, paper};
use harness::slave::{FmiSlave, FmuArchive, Slave};
use harness::system::set_parameter;

const H: f64 = 1e-3;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The FMUs, packaged from the current sources.
fn fmu_dir() -> PathBuf {
    harness::package::packaged_fmus().expect("packaging the FMUs")
}

fn fmu(id: &str) -> FmuArchive {
    FmuArchive::open(&fmu_dir().join(format!("{id}.fmu"))).expect("open the packaged FMU")
}

/// The thinnest master: the six calls of a coupled step through raw function pointers.
fn reference_loop(scenario: &Scenario, steps: u64) -> f64 {
    let controller = fmu("fatigue_controller");
    let plant = fmu(scenario.plant.model_identifier());
    // Timed from instantiation on, as the harness's run (both on FMUs opened already).
    let started = Instant::now();
    let mut c = controller.instantiate("controller").unwrap();
    let mut p = plant.instantiate("plant").unwrap();
    let vr = |s: &FmuArchive, name: &str| s.description.variable(name).unwrap().1.value_reference;
    let (plant_out, ctrl_in, ctrl_out, plant_in) = (
        [vr(&plant, "y"), vr(&plant, "mu")],
        [vr(&controller, "y"), vr(&controller, "mu")],
        [vr(&controller, "u")],
        [vr(&plant, "u")],
    );
    configure(&mut c, &mut p, scenario, steps);
    let ((capi, c), (papi, p)) = (c.raw(), p.raw());
    let mut yv = [0.0; 2];
    let mut u = [0.0];
    for n in 0..steps {
        let t = n as f64 * H;
        // SAFETY: live components of these libraries; arrays of the lengths passed.
        unsafe {
            (papi.get_real)(p, plant_out.as_ptr(), 2, yv.as_mut_ptr());
            (capi.set_real)(c, ctrl_in.as_ptr(), 2, yv.as_ptr());
            (capi.get_real)(c, ctrl_out.as_ptr(), 1, u.as_mut_ptr());
            (papi.set_real)(p, plant_in.as_ptr(), 1, u.as_ptr());
            (capi.do_step)(c, t, H, 1);
            (papi.do_step)(p, t, H, 1);
        }
    }
    started.elapsed().as_secs_f64() * 1e6 / steps as f64
}

/// Set the scenario's parameters and initialize both, with one exchange of the initial
/// outputs in initialization mode, as a run does.
fn configure<'a>(c: &mut FmiSlave<'a>, p: &mut FmiSlave<'a>, scenario: &Scenario, steps: u64) {
    for s in [&mut *c, &mut *p] {
        s.setup_experiment(0.0, Some(steps as f64 * H)).unwrap();
    }
    set_parameter(
        c,
        "actuator",
        &Value::Integer(i64::from(scenario.plant.actuator_code())),
    )
    .unwrap();
    for (name, value) in &scenario.controller {
        set_parameter(c, name, value).unwrap();
    }
    for (name, value) in &scenario.plant_parameters {
        set_parameter(p, name, value).unwrap();
    }
    for s in [&mut *c, &mut *p] {
        s.enter_initialization_mode().unwrap();
    }
    let vr = |s: &FmiSlave, name: &str| s.description().variable(name).unwrap().1.value_reference;
    let (py, pmu, cy, cmu, cu, pu) = (
        vr(p, "y"),
        vr(p, "mu"),
        vr(c, "y"),
        vr(c, "mu"),
        vr(c, "u"),
        vr(p, "u"),
    );
    let mut v = [0.0; 2];
    p.get_real(&[py, pmu], &mut v).unwrap();
    c.set_real(&[cy, cmu], &v).unwrap();
    let mut u = [0.0];
    c.get_real(&[cu], &mut u).unwrap();
    p.set_real(&[pu], &u).unwrap();
    for s in [&mut *c, &mut *p] {
        s.exit_initialization_mode().unwrap();
    }
}

/// µs per coupled step of `harness run` as a library call (all observers, files written), on
/// FMUs opened already (as the reference loop's), from instantiation to the summary.
fn harness_run(scenario: &Scenario, steps: u64, out: &Path) -> f64 {
    let options = RunOptions {
        lean: false,
        out_dir: out.to_path_buf(),
        fmu_dir: fmu_dir(),
        progress: false,
        figure: false,
        checkpoint_every_cycles: None,
    };
    let mut archives = Archives::default();
    let (controller, plant) = fmu_paths(scenario, &options.fmu_dir);
    archives.open(&controller).unwrap();
    archives.open(&plant).unwrap();
    let started = Instant::now();
    let report = run_with(scenario, &options, &archives, &mut Instances::default()).unwrap();
    assert_eq!(report.summary.steps, steps);
    started.elapsed().as_secs_f64() * 1e6 / steps as f64
}

fn load(path: &str) -> Scenario {
    Scenario::load(&root().join(path)).unwrap()
}

/// Controller period latencies (set y, mu + doStep + get u) in ns: p50, p99, p99.9.
fn controller_latency(steps: u64) -> [f64; 3] {
    let controller = fmu("fatigue_controller");
    let mut c = controller.instantiate("controller").unwrap();
    c.setup_experiment(0.0, None).unwrap();
    c.enter_initialization_mode().unwrap();
    c.exit_initialization_mode().unwrap();
    let vr = |name: &str| {
        controller
            .description
            .variable(name)
            .unwrap()
            .1
            .value_reference
    };
    let (ins, out) = ([vr("y"), vr("mu")], [vr("u")]);
    let (api, component) = c.raw();
    let mut samples = Vec::with_capacity(steps as usize);
    let mut u = [0.0];
    for n in 0..steps {
        let t = n as f64 * H;
        let y = 5000.0 + 3000.0 * (t * std::f64::consts::TAU).sin();
        let values = [y, y + 147.15];
        let started = Instant::now();
        // SAFETY: a live component of this library; arrays of the lengths passed.
        unsafe {
            (api.set_real)(component, ins.as_ptr(), 2, values.as_ptr());
            (api.do_step)(component, t, H, 1);
            (api.get_real)(component, out.as_ptr(), 1, u.as_mut_ptr());
        }
        samples.push(started.elapsed().as_nanos() as f64);
    }
    samples.sort_by(f64::total_cmp);
    let at = |q: f64| samples[((samples.len() - 1) as f64 * q).round() as usize];
    [at(0.5), at(0.99), at(0.999)]
}

fn main() {
    let out = tempfile::tempdir().unwrap();
    let mut paper_scenario = paper();
    paper_scenario.name = "paper".into();
    let mut constant = paper();
    constant
        .plant_parameters
        .insert("K_sp_profile".into(), Value::Integer(0));
    let mut slice = load("scenarios/carbon-steel-130k.toml");
    slice.duration = Duration::Cycles(2000.0);
    let cases: [(&str, Scenario, u64); 3] = [
        ("paper scenario (200 000 steps)", paper_scenario, 200_000),
        ("constant K_sp (200 000 steps)", constant, 200_000),
        ("Paris-law slice, 2 000 cycles", slice, 2_000_000),
    ];
    println!(
        "{:<34} {:>14} {:>14} {:>12} {:>8} {:>9}",
        "case", "harness", "harness 1 s", "reference", "ratio", "ratio 1 s"
    );
    for (k, (name, scenario, steps)) in cases.iter().enumerate() {
        // "harness": results.csv at the default interval (100 000 rows at most); "harness 1 s":
        // one row per second, which leaves the loop and its observers.
        let mut sparse = scenario.clone();
        sparse.output_interval_s = Some(1.0);
        // Best of three of each, alternating, in this one run. Each harness run writes into
        // a folder of its own, as a new test does: into the last run's folder it would also
        // remove that run's files first (1–2 ms for a 6 MB results.csv's pages).
        let mut best = [f64::INFINITY; 3];
        for r in 0..3 {
            let dir = |variant: &str| out.path().join(format!("{k}-{variant}-{r}"));
            best[0] = best[0].min(harness_run(scenario, *steps, &dir("default")));
            best[1] = best[1].min(harness_run(&sparse, *steps, &dir("1s")));
            best[2] = best[2].min(reference_loop(scenario, *steps));
        }
        println!(
            "{name:<34} {:>11.3} µs {:>11.3} µs {:>9.3} µs {:>7.2}x {:>8.2}x",
            best[0],
            best[1],
            best[2],
            best[0] / best[2],
            best[1] / best[2]
        );
    }
    // The changing stiffness against a constant one, per machine, through the FMUs (the
    // reference loop): K_sp_profile 0 (constant), 1 (the paper's ramp), 3 (Paris-law growth,
    // the 130k test's parameters).
    println!(
        "{:<14} {:>14} {:>14} {:>14} {:>12}",
        "plant", "constant K_sp", "ramp", "crack growth", "worst ratio"
    );
    for plant in PlantKind::all() {
        let costs = [0, 1, 3].map(|profile| {
            let mut s = load("scenarios/carbon-steel-130k.toml");
            s.plant = plant;
            s.plant_parameters
                .insert("K_sp_profile".into(), Value::Integer(profile));
            (0..3)
                .map(|_| reference_loop(&s, 200_000))
                .fold(f64::INFINITY, f64::min)
        });
        println!(
            "{:<14} {:>11.3} µs {:>11.3} µs {:>11.3} µs {:>11.2}x",
            plant.name(),
            costs[0],
            costs[1],
            costs[2],
            costs[1].max(costs[2]) / costs[0]
        );
    }
    let [p50, p99, p999] = controller_latency(1_000_000);
    println!(
        "controller period (set y, mu + doStep + get u), 1e6 periods: p50 {p50:.0} ns, p99 {p99:.0} ns, p99.9 {p999:.0} ns"
    );
}
