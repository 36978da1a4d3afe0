//! The stiffness estimate against the test frequency (docs/equations.md, correction 6): with
//! the FMUs' defaults, K_sp_hat ends the paper's test (200 cycles, K_sp falling tenfold)
//! within 1 % of the plant's K_sp at 0.01, 0.1, 1 and 5 Hz on every machine. The truth is the
//! plant's own K_sp at the test's last step, as points.csv reports it.

// Test code: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;
use std::process::Command;

#[test]
fn the_estimate_ends_within_one_percent_of_the_stiffness_at_every_test_frequency() {
    let fmus = harness::package::packaged_fmus().expect("packaging the FMUs");
    let dir = tempfile::tempdir().unwrap();
    let paper = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper.toml");
    let plan = dir.path().join("plan.toml");
    std::fs::write(
        &plan,
        format!(
            "base = {:?}\n[axes]\n\"controller.f\" = [0.01, 0.1, 1.0, 5.0]\n\"run.plant\" = [\"hydraulic\", \"dc-motor\", \"linear-motor\"]\n",
            paper.canonicalize().unwrap()
        ),
    )
    .unwrap();
    let out = dir.path().join("sweep");
    let status = Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(["sweep", "--quiet", "--plan"])
        .arg(&plan)
        .arg("--out")
        .arg(&out)
        .arg("--fmu-dir")
        .arg(&fmus)
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let text = std::fs::read_to_string(out.join("points.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (f, plant, k, k_hat) = (
        column("controller.f"),
        column("run.plant"),
        column("final_K_sp"),
        column("final_K_sp_hat"),
    );
    let mut seen = 0;
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        let truth: f64 = cells[k].parse().unwrap();
        let estimate: f64 = cells[k_hat].parse().unwrap();
        // The plant's stiffness really fell tenfold: this is the end of the test.
        assert!((truth / 3.5e6 - 1.0).abs() < 1e-3, "{line}");
        let error = estimate / truth - 1.0;
        assert!(
            error.abs() < 0.01,
            "{} at {} Hz: K_sp_hat / K_sp - 1 = {:+.3} %",
            cells[plant],
            cells[f],
            100.0 * error
        );
        seen += 1;
    }
    assert_eq!(seen, 12);
}
