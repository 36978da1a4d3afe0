//! The autoclave through the packaged FMUs (docs/machines.md, "The autoclave"), on short
//! runs at 1 Hz: the end load the outside load cell misses, against p A_rod by hand; the
//! controller adding it back from the measured pressure; ISO 12108 judging the specimen's
//! force, which an inside cell reads; and the pressure-loss interlock.

// Test code: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;
use std::process::Command;

/// 30 MPa on a 20 mm rod, N.
const END_LOAD_N: f64 = 30e6 * std::f64::consts::PI * 1e-4;

/// The hydraulic frame in a 30 MPa vessel pressurized in 10 s, the preload held 12 cycles
/// at 1 Hz, then 8 cycles of the paper's test; `extra` on top.
fn run(out: &Path, extra: &[&str]) -> (Option<i32>, serde_json::Value) {
    let fmus = harness::package::packaged_fmus().expect("packaging the FMUs");
    let mut args = vec![
        "run",
        "--quiet",
        "--no-figure",
        "--machine",
        "hydraulic-25kN",
        "--cycles",
        "20",
        "--set",
        "plant.p_set=30e6",
        "--set",
        "plant.p_rate=3e6",
        "--set",
        "plant.A_rod=3.14159265e-4",
        "--set",
        "controller.start_hold_cycles=12",
        "--set",
        "controller.estimator_hold_cycles=14",
    ];
    args.extend(extra);
    let output = Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(&args)
        .arg("--fmu-dir")
        .arg(&fmus)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    let text = std::fs::read_to_string(out.join("summary.json")).unwrap_or_else(|e| {
        panic!(
            "no summary ({e}): {}",
            String::from_utf8_lossy(&output.stderr)
        )
    });
    (output.status.code(), serde_json::from_str(&text).unwrap())
}

fn scenario_with_judge(dir: &Path) -> String {
    let path = dir.join("judge.toml");
    std::fs::write(&path, "[iso]\njudge = \"specimen\"\n").unwrap();
    path.display().to_string()
}

#[test]
fn the_outside_cell_misses_the_end_load_and_the_controller_adds_it_back() {
    let dir = tempfile::tempdir().unwrap();
    let judge = scenario_with_judge(dir.path());
    // Not told of the vessel: the controller holds the cell's reading, and the specimen
    // carries the end load on top: about 5 kN + 9.4 kN at the hold, far beyond the test.
    let (code, blind) = run(&dir.path().join("blind"), &["--scenario", &judge]);
    assert_eq!(code, Some(1), "{blind}");
    assert_eq!(blind["judged"], "specimen");
    let [lo, _hi] = [0, 1].map(|i| blind["cell_minus_specimen_n"][i].as_f64().unwrap());
    // The cell reads the specimen less the end load, plus the seal's friction (at most
    // 50 N + 1.3e-5 N/Pa x 30 MPa = 440 N the plant's defaults) against the motion.
    assert!(
        lo < -END_LOAD_N + 1.0 && lo > -END_LOAD_N - 441.0,
        "cell - specimen down to {lo} N"
    );
    let peak = blind["max_peak_error_pct"].as_f64().unwrap();
    assert!(peak > 100.0, "{peak} %: the end load went unnoticed");

    // Told the rod's area, it adds p A_end back from the measured pressure: the specimen's
    // cycles sit about the preload again (their mean within 1 % of 5 kN), the seal's
    // friction still taking range from them: 5.5 % here.
    let told_dir = dir.path().join("told");
    let (code, told) = run(
        &told_dir,
        &[
            "--scenario",
            &judge,
            "--set",
            "controller.A_end=3.14159265e-4",
        ],
    );
    assert_eq!(code, Some(1), "{told}");
    let cycles = std::fs::read_to_string(told_dir.join("cycles.csv")).unwrap();
    let header: Vec<&str> = cycles.lines().next().unwrap().split(',').collect();
    let mean_column = header.iter().position(|h| h.contains("mean_N")).unwrap();
    let last = cycles
        .lines()
        .last()
        .unwrap()
        .split(',')
        .collect::<Vec<_>>();
    let mean: f64 = last[mean_column].parse().unwrap();
    assert!((mean / 5000.0 - 1.0).abs() < 0.01, "mean {mean} N");
    let range = told["max_range_error_pct"].as_f64().unwrap();
    assert!(range > 2.0, "{range} %: the friction took no range");

    // With the cell inside the vessel it reads the specimen's force: the test passes, the
    // cell and the specimen differing by the cell's noise and offset alone.
    let (code, inside) = run(
        &dir.path().join("inside"),
        &[
            "--scenario",
            &judge,
            "--set",
            "controller.A_end=3.14159265e-4",
            "--set",
            "plant.cell_inside=true",
            "--set",
            "controller.cell_inside=true",
        ],
    );
    assert_eq!(code, Some(0), "{inside}");
    let [lo, hi] = [0, 1].map(|i| inside["cell_minus_specimen_n"][i].as_f64().unwrap());
    // offset_y = 5 N, noise σ = 2 N: within 5 +- 6σ.
    assert!(lo > 5.0 - 12.0 && hi < 5.0 + 12.0, "{lo} .. {hi} N");
}

#[test]
fn a_vessel_losing_its_pressure_unloads_the_specimen_and_stops_the_test() {
    let dir = tempfile::tempdir().unwrap();
    // The seal fails at 15 s (3 s into the test): 5 % below 30 MPa after
    // tau ln(1 / 0.95) = 0.26 s with tau = 5 s.
    let (code, s) = run(
        &dir.path().join("loss"),
        &[
            "--set",
            "controller.A_end=3.14159265e-4",
            "--set",
            "plant.p_loss_time=15",
            "--set",
            "plant.tau_p_loss=5",
        ],
    );
    assert_eq!(code, Some(3), "{s}");
    let reason = s["stop_reason"].as_str().unwrap();
    assert!(reason.contains("interlock = 5"), "{reason}");
    let t = s["stopped_at_s"].as_f64().unwrap();
    // Tripped 0.26 s after the loss began, then unloaded in 0.5 s.
    assert!(t > 15.2 && t < 16.0, "stopped at {t} s");
}
