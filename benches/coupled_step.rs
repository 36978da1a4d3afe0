//! Coupled steps of the paper scenario (200 s at 1 ms, K_sp falling every step), in one run:
//! through the FMUs (the harness's master and its FMI importer), the same master over the
//! models in-process (`master_in_process`: what the FMI boundary costs it), and the models
//! stepped directly without any master (`in_process`). A second group steps past the
//! stiffness ramp, where the plant's step is cheapest, to show the FMI call overhead alone.
//!
//! The FMUs are packaged from the current sources first.

// Test code: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use controller_model::Controller;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use fatigue_fmi::in_process::PaperLoop;
use harness::in_process::InProcessSlave;
use harness::scenario::Algorithm;
use harness::slave::{FmuArchive, Slave};
use harness::system::System;
use plant_physics::HydraulicPlant;

const H: f64 = 1e-3;
const PAPER_STEPS: u64 = 200_000;
const SHORT_STEPS: u64 = 1000;

fn fmu(name: &str) -> FmuArchive {
    let path = harness::package::packaged_fmus()
        .expect("packaging the FMUs")
        .join(name);
    FmuArchive::open(&path).expect("open the packaged FMU")
}

fn system<'a>(controller: &'a FmuArchive, plant: &'a FmuArchive) -> System<'a> {
    let slaves: Vec<Box<dyn Slave + 'a>> = vec![
        Box::new(controller.instantiate("controller").expect("instantiate")),
        Box::new(plant.instantiate("plant").expect("instantiate")),
    ];
    let mut system = System::new(slaves, Algorithm::GaussSeidel).expect("connect");
    system
        .initialize(0.0, None, |_| Ok(()))
        .expect("initialize");
    system
}

/// The harness's master over the same models in-process (no shared library, no C ABI).
fn in_process_system() -> System<'static> {
    let slaves: Vec<Box<dyn Slave>> = vec![
        Box::new(InProcessSlave::<Controller>::new("controller", None).expect("instantiate")),
        Box::new(InProcessSlave::<HydraulicPlant>::new("plant", None).expect("instantiate")),
    ];
    let mut system = System::new(slaves, Algorithm::GaussSeidel).expect("connect");
    system
        .initialize(0.0, None, |_| Ok(()))
        .expect("initialize");
    system
}

fn fmi_steps(system: &mut System, first: u64, count: u64) {
    for n in first..first + count {
        system.propagate().expect("propagate");
        system.step(n as f64 * H, H).expect("step");
    }
}

fn paper_scenario(c: &mut Criterion) {
    let controller = fmu("fatigue_controller.fmu");
    let plant = fmu("plant_hydraulic.fmu");
    let mut group = c.benchmark_group("paper_scenario_200s");
    group.sample_size(10);
    group.throughput(Throughput::Elements(PAPER_STEPS));
    group.bench_function("in_process", |b| {
        b.iter(|| {
            let mut l = PaperLoop::new(H).expect("default parameters are valid");
            for _ in 0..PAPER_STEPS {
                l.step().expect("step");
            }
            l.plant.force_n()
        })
    });
    group.bench_function("master_in_process", |b| {
        b.iter(|| {
            let mut s = in_process_system();
            fmi_steps(&mut s, 0, PAPER_STEPS);
        })
    });
    group.bench_function("fmi", |b| {
        b.iter(|| {
            let mut s = system(&controller, &plant);
            fmi_steps(&mut s, 0, PAPER_STEPS);
        })
    });
    group.finish();

    // Past the ramp K_sp is constant, the plant reuses its discretization, and what is left
    // of a coupled step is mostly the FMI calls.
    let mut group = c.benchmark_group("constant_stiffness_1000_steps");
    group.throughput(Throughput::Elements(SHORT_STEPS));
    let mut l = PaperLoop::new(H).expect("default parameters are valid");
    for _ in 0..PAPER_STEPS {
        l.step().expect("step");
    }
    group.bench_function("in_process", |b| {
        b.iter(|| {
            for _ in 0..SHORT_STEPS {
                l.step().expect("step");
            }
        })
    });
    let mut s = system(&controller, &plant);
    fmi_steps(&mut s, 0, PAPER_STEPS);
    let mut n = PAPER_STEPS;
    group.bench_function("fmi", |b| {
        b.iter(|| {
            fmi_steps(&mut s, n, SHORT_STEPS);
            n += SHORT_STEPS;
        })
    });
    group.finish();
}

criterion_group!(benches, paper_scenario);
criterion_main!(benches);
