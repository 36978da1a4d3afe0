//! The command line with bad input: one clear line naming the file and the problem, exit code
//! 2, and no output written. Runs against the FMUs packaged from the current sources.

// Test code: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// The harness binary, with the FMUs it loads by default packaged from the current sources.
fn harness_cmd() -> Command {
    harness::package::packaged_fmus().expect("packaging the FMUs");
    Command::new(env!("CARGO_BIN_EXE_harness"))
}

fn fmus() -> PathBuf {
    harness::package::packaged_fmus().expect("packaging the FMUs")
}

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// Run `harness run` with `args` and an output folder; return (exit code, stderr, out exists).
fn run(args: &[&str]) -> (i32, String, bool) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let output = harness_cmd()
        .arg("run")
        .args(args)
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .current_dir(dir.path())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    (output.status.code().unwrap_or(-1), stderr, out.exists())
}

fn scenario(text: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.toml");
    std::fs::write(&path, text).unwrap();
    (dir, path)
}

fn assert_refused(args: &[&str], expected: &[&str]) {
    let (code, stderr, out) = run(args);
    assert_eq!(code, 2, "{stderr}");
    assert_eq!(
        stderr.trim().lines().count(),
        1,
        "one line expected: {stderr}"
    );
    for e in expected {
        assert!(stderr.contains(e), "{e:?} not in {stderr:?}");
    }
    assert!(!out, "output written for bad input: {stderr}");
}

fn fmu_dir() -> String {
    fmus().display().to_string()
}

#[test]
fn a_missing_scenario_file() {
    assert_refused(
        &["--scenario", "/nonexistent/s.toml"],
        &["/nonexistent/s.toml", "not found"],
    );
}

#[test]
fn an_unknown_key_in_a_scenario() {
    let (_d, path) = scenario("[run]\nstoptime = 3.0\n");
    let p = path.display().to_string();
    assert_refused(
        &["--scenario", &p, "--fmu-dir", &fmu_dir()],
        &[&p, "stoptime", "line 2"],
    );
}

#[test]
fn an_unknown_variable() {
    assert_refused(
        &["--fmu-dir", &fmu_dir(), "--set", "controller.kappa_q=3"],
        &["controller", "kappa_q", "did you mean"],
    );
    let (_d, path) = scenario("[plant]\nno_such_parameter = 1.0\n");
    let p = path.display().to_string();
    assert_refused(
        &["--scenario", &p, "--fmu-dir", &fmu_dir()],
        &["plant", "no_such_parameter"],
    );
}

#[test]
fn an_invalid_value() {
    assert_refused(
        &["--fmu-dir", &fmu_dir(), "--set", "controller.tau=-1"],
        &["controller.tau", "below the minimum"],
    );
    assert_refused(
        &["--fmu-dir", &fmu_dir(), "--set", "plant.sqrt_flow=3"],
        &["plant.sqrt_flow", "not a valid Boolean"],
    );
    assert_refused(&["--fmu-dir", &fmu_dir(), "--step", "0"], &["step = 0"]);
    assert_refused(
        &["--fmu-dir", &fmu_dir(), "--stop-time", "-5"],
        &["stop_time = -5"],
    );
    // Refused by the FMU itself at initialization, with its reason.
    assert_refused(
        &["--fmu-dir", &fmu_dir(), "--set", "plant.y_start=40000"],
        &["plant", "parameter y_start", "supply pressure"],
    );
}

#[test]
fn a_missing_fmu() {
    assert_refused(
        &["--fmu-dir", "/nonexistent"],
        &["/nonexistent/fatigue_controller.fmu", "not found"],
    );
    assert_refused(
        &["--fmu-dir", &fmu_dir(), "--plant", "steam"],
        &["--plant", "steam"],
    );
}

#[test]
fn a_file_that_is_not_an_fmu() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("fatigue_controller.fmu"), b"not a zip").unwrap();
    let d = dir.path().display().to_string();
    assert_refused(&["--fmu-dir", &d], &["fatigue_controller.fmu", "not a zip"]);
}

#[test]
fn a_short_run_writes_all_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let status = harness_cmd()
        .args([
            "run",
            "--quiet",
            "--cycles",
            "6",
            "--fmu-dir",
            &fmu_dir(),
            "--out",
        ])
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    for f in ["results.csv", "cycles.csv", "summary.json", "figure.png"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let header = std::fs::read_to_string(out.join("results.csv")).unwrap();
    assert!(
        header.starts_with("\"time\",\"y_ref\",\"y\",\"u\",\"e0\",\"K_sp\",\"K_sp_hat\",\"mu\"\n")
    );
}

#[test]
fn help_explains_every_option() {
    let output = harness_cmd().args(["run", "--help"]).output().unwrap();
    let text = String::from_utf8_lossy(&output.stdout);
    for option in [
        "--scenario",
        "--plant",
        "--no-estimator",
        "--out",
        "--fmu-dir",
        "--set",
        "--stop-time",
        "--cycles",
        "--step",
        "--output-interval",
        "--jacobi",
    ] {
        assert!(text.contains(option), "{option} not in --help");
    }
}

/// Kill a run at a random moment after its first checkpoint, check that what it left is valid
/// CSV up to the last row, resume it, and compare with an uninterrupted run.
#[test]
fn a_killed_run_resumes_to_the_same_files() {
    let scenario = workspace().join("scenarios/carbon-steel-accelerated.toml");
    let dir = tempfile::tempdir().unwrap();
    let reference = dir.path().join("reference");
    let killed = dir.path().join("killed");
    let base = |out: &Path| {
        let mut c = harness_cmd();
        c.args([
            "run",
            "--quiet",
            "--no-figure",
            "--fmu-dir",
            &fmu_dir(),
            "--scenario",
        ])
        .arg(&scenario)
        .arg("--out")
        .arg(out);
        c
    };
    assert!(base(&reference).status().unwrap().success());

    let mut child = base(&killed)
        .args(["--checkpoint-every", "100"])
        .spawn()
        .unwrap();
    let checkpoint = killed.join("checkpoint/checkpoint.json");
    let started = std::time::Instant::now();
    while !checkpoint.is_file() && started.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    std::thread::sleep(std::time::Duration::from_millis(150));
    child.kill().unwrap();
    let status = child.wait().unwrap();
    assert!(checkpoint.is_file());
    assert!(
        !status.success(),
        "the run finished before it could be killed"
    );

    for (file, columns) in [("results.csv", 8), ("cycles.csv", 9)] {
        let text = std::fs::read_to_string(killed.join(file)).unwrap();
        assert!(text.ends_with('\n'), "{file} ends in the middle of a row");
        for line in text.lines() {
            assert_eq!(line.split(',').count(), columns, "{file}: {line}");
        }
    }

    let resumed = harness_cmd()
        .args(["run", "--quiet", "--no-figure", "--resume"])
        .arg(&killed)
        .output()
        .unwrap();
    assert!(
        resumed.status.success(),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
    for file in ["results.csv", "cycles.csv"] {
        let a = std::fs::read(reference.join(file)).unwrap();
        let b = std::fs::read(killed.join(file)).unwrap();
        assert!(a == b, "{file} differs after the resume");
    }
    let summary = |d: &Path| {
        let mut v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap())
                .unwrap();
        v.as_object_mut().unwrap().remove("wall_s");
        v
    };
    assert_eq!(summary(&reference), summary(&killed));
}

#[test]
fn resume_without_a_checkpoint_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let output = harness_cmd()
        .args(["run", "--resume"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("no checkpoint"));
}

/// Copy the packaged controller FMU into `dir` with its entries changed by `edit` (name ->
/// new bytes, or None to drop the entry).
fn corrupted_controller(dir: &Path, edit: impl Fn(&str, Vec<u8>) -> Option<Vec<u8>>) {
    use std::io::{Read, Write};
    let source = fmus().join("fatigue_controller.fmu");
    let mut zin = zip::ZipArchive::new(std::fs::File::open(source).unwrap()).unwrap();
    let mut zout =
        zip::ZipWriter::new(std::fs::File::create(dir.join("fatigue_controller.fmu")).unwrap());
    for i in 0..zin.len() {
        let mut f = zin.by_index(i).unwrap();
        let mut data = Vec::new();
        f.read_to_end(&mut data).unwrap();
        let name = f.name().to_string();
        if let Some(data) = edit(&name, data) {
            zout.start_file(name, zip::write::SimpleFileOptions::default())
                .unwrap();
            zout.write_all(&data).unwrap();
        }
    }
    zout.finish().unwrap();
    // The plant stays the good one.
    std::fs::copy(
        fmus().join("plant_hydraulic.fmu"),
        dir.join("plant_hydraulic.fmu"),
    )
    .unwrap();
}

/// How one archive entry is changed: new bytes, or None to drop it.
type Edit = dyn Fn(&str, Vec<u8>) -> Option<Vec<u8>>;

#[test]
fn corrupt_fmus_are_refused_naming_the_file_and_the_problem() {
    let cases: [(&str, Box<Edit>); 4] = [
        (
            "no modelDescription.xml",
            Box::new(|n, d| (n != "modelDescription.xml").then_some(d)),
        ),
        (
            "no binary binaries/linux64/fatigue_controller.so",
            Box::new(|n, d| (!n.starts_with("binaries/")).then_some(d)),
        ),
        (
            "does not match this binary's GUID",
            Box::new(|n, d| {
                if n != "modelDescription.xml" {
                    return Some(d);
                }
                let text = String::from_utf8(d).unwrap();
                let start = text.find("guid=\"{").unwrap() + 7;
                Some(format!("{}0{}", &text[..start], &text[start + 1..]).into_bytes())
            }),
        ),
        (
            "modelDescription.xml is not valid",
            Box::new(|n, d| {
                if n == "modelDescription.xml" {
                    Some(d[..d.len() / 2].to_vec())
                } else {
                    Some(d)
                }
            }),
        ),
    ];
    for (expected, edit) in cases {
        let dir = tempfile::tempdir().unwrap();
        corrupted_controller(dir.path(), edit);
        let d = dir.path().display().to_string();
        assert_refused(&["--fmu-dir", &d], &["fatigue_controller.fmu", expected]);
    }
}

#[test]
fn a_malformed_scenario_file() {
    let (_d, path) = scenario("[run\nplant = \"hydraulic\"\n");
    let p = path.display().to_string();
    assert_refused(
        &["--scenario", &p, "--fmu-dir", &fmu_dir()],
        &[&p, "line 1"],
    );
    let (_d, path) = scenario("[limits]\ncontrol_max = -1.0\n");
    let p = path.display().to_string();
    assert_refused(
        &["--scenario", &p, "--fmu-dir", &fmu_dir()],
        &[&p, "control_max"],
    );
    let (_d, path) = scenario("[limits]\nforce_maximum = 1.0\n");
    let p = path.display().to_string();
    assert_refused(
        &["--scenario", &p, "--fmu-dir", &fmu_dir()],
        &[&p, "force_maximum"],
    );
}
