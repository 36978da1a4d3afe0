//! `harness`: package the FMUs, run scenarios through them, and reproduce the paper's claim.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use harness::package;
use harness::run::{RunOptions, RunReport, run};
use harness::scenario::{Algorithm, Duration, Machine, PlantKind, Scenario, Value, paper};

/// A line on stdout; a closed pipe (`harness sweep ... | head -1`) ends the output quietly
/// instead of panicking.
macro_rules! out {
    ($($t:tt)*) => {{
        use std::io::Write;
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}

/// Text on stdout as it is (see [`out!`]).
macro_rules! out_raw {
    ($($t:tt)*) => {{
        use std::io::Write;
        let _ = write!(std::io::stdout(), $($t)*);
    }};
}

#[derive(Parser, Debug)]
#[command(
    name = "harness",
    version,
    about = "Co-simulation master for force control of fatigue testing machines (FMI 2.0 Co-Simulation)",
    long_about = "Loads the controller and plant FMUs, connects them by variable name, steps them with a \
fixed communication step and evaluates every load cycle against ISO 12108 (peak and range within +-2 %)."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Build the FMU libraries in release mode and write target/fmu/<modelIdentifier>.fmu
    /// (run inside the project's source folder: it builds from the sources).
    Package {
        /// Folder for the .fmu files [default: target/fmu of the project folder the working
        /// directory is in].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Package the libraries already built (target/release, target/x86_64-pc-windows-gnu/release)
        /// without running cargo build.
        #[arg(long)]
        no_build: bool,
        /// Linux binaries only (no cross-build of binaries/win64).
        #[arg(long)]
        no_win64: bool,
    },
    /// Run a scenario (the paper's Fig. 3 when no scenario file is given).
    Run(RunArgs),
    /// Run a scenario with and without the estimator and print both verdicts side by side.
    Paper(PaperArgs),
    /// Write an SSP 1.0 archive of a scenario (SystemStructure.ssd, the FMUs under resources/,
    /// connections and parameter values) for other masters; --out names the .ssp file.
    ExportSsp(SspArgs),
    /// Run a sweep plan's points (every core by default) and write DIR/points.csv, one row per
    /// point, and DIR/map.png for a grid over numeric axes.
    Sweep(SweepArgs),
    /// List the machine presets of catalogue.toml with the values each sets.
    Machines,
}

#[derive(clap::Args, Debug, Clone)]
#[command(after_help = SWEEP_HELP)]
struct SweepArgs {
    /// The sweep plan (TOML): a base scenario and the axes.
    #[arg(long)]
    plan: PathBuf,
    /// The sweep folder [default: out/sweep-<the plan file's name>].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Points run at once [default: every core].
    #[arg(long)]
    jobs: Option<usize>,
    /// Keep the points an earlier, interrupted sweep of the same plan finished in --out.
    #[arg(long)]
    resume: bool,
    /// Keep each point's whole run folder (results.csv, waveforms.csv, figure) in DIR/runs/.
    #[arg(long)]
    keep_runs: bool,
    /// Folder with the .fmu files [default: target/fmu beside the harness's own target/].
    #[arg(long)]
    fmu_dir: Option<PathBuf>,
    /// Print the points as JSON lines and stop (nothing is written).
    #[arg(long, conflicts_with_all = ["prepare", "points", "collect", "resume"])]
    list: bool,
    /// Only make --out hold the plan's sweep (fresh, or kept with --resume), to run its points
    /// elsewhere with --points.
    #[arg(long, conflicts_with_all = ["points", "collect"])]
    prepare: bool,
    /// Run only these points (comma-separated ids) in a prepared folder; no points.csv.
    #[arg(long, value_delimiter = ',', conflicts_with = "collect")]
    points: Option<Vec<usize>>,
    /// Only assemble points.csv and the map from the rows in --out.
    #[arg(long)]
    collect: bool,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

fn sweep(args: SweepArgs) -> harness::Result<Status> {
    use harness::sweep;
    let plan = sweep::Plan::load(&args.plan)?;
    if args.list {
        out_raw!("{}", sweep::list(&plan)?);
        return Ok(0);
    }
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from("out").join(format!(
            "sweep-{}",
            args.plan
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "plan".into())
        ))
    });
    if let Some(ids) = &args.points
        && let Some(bad) = ids.iter().find(|&&id| id >= plan.len())
    {
        return Err(harness::HarnessError::Flag {
            flag: format!("--points {bad}"),
            message: format!("the plan has points 0 to {}", plan.len() - 1),
        });
    }
    if args.jobs == Some(0) {
        return Err(harness::HarnessError::Flag {
            flag: "--jobs 0".into(),
            message: "must be at least 1".into(),
        });
    }
    let report = if args.collect {
        sweep::collect(&plan, &out)?
    } else {
        // The FMUs are opened and the plan's names checked before the folder is touched.
        let fmu_dir = args.fmu_dir.clone().unwrap_or_else(default_fmu_dir);
        let archives = sweep::open_fmus(&plan, &fmu_dir)?;
        // A worker's --points joins the prepared sweep, as a resume does.
        sweep::prepare(&plan, &out, args.resume || args.points.is_some())?;
        if args.prepare {
            out!("sweep: {} points prepared in {}", plan.len(), out.display());
            return Ok(0);
        }
        let jobs = args.jobs.unwrap_or_else(|| {
            std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
        });
        sweep::run_points(
            &plan,
            &archives,
            &sweep::SweepOptions {
                out_dir: out.clone(),
                fmu_dir,
                jobs,
                keep_runs: args.keep_runs,
                only: args.points.clone(),
                progress: !args.quiet,
            },
        )?
    };
    out!(
        "sweep {}: {} points ({} run now) in {:.2} s; {} not passing, {} did not run to the end",
        args.plan.display(),
        report.points,
        report.ran,
        report.wall_s,
        report.not_passing,
        report.errors
    );
    if report.ran > 0 {
        out!(
            "per point {:.3} s, of it start-up {:.2} ms",
            report.mean_point_s,
            report.mean_start_up_s * 1e3
        );
    }
    match &report.points_csv {
        Some(p) => out!("points: {}", p.display()),
        None => out!("points: {} (not every point has a row yet)", out.display()),
    }
    if let Some(m) = &report.figure {
        out!("figure: {}", m.display());
    }
    if let Some(i) = report.interruption {
        eprintln!(
            "{} stopped the sweep: the points under way were abandoned and {} of {} have their row; continue with `harness sweep --plan {} --out {} --resume`",
            i.name(),
            report.finished,
            report.points,
            args.plan.display(),
            out.display()
        );
        return Ok(i.exit_status());
    }
    Ok(0)
}

/// What every command that runs or describes a test takes: the scenario and what changes it.
#[derive(clap::Args, Debug, Clone)]
struct ScenarioArgs {
    /// Scenario file (TOML); without it, the paper's Fig. 3 scenario (scenarios/paper.toml
    /// is that scenario written out, with units; scenarios/ has more).
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// Plant: hydraulic, dc-motor or linear-motor (overrides the scenario).
    #[arg(long, conflicts_with = "machine")]
    plant: Option<String>,
    /// Machine preset of catalogue.toml (sets the plant): paper-hydraulic, hydraulic-25kN,
    /// ... (`harness machines` lists them); the scenario's own values win over the preset's.
    #[arg(long)]
    machine: Option<String>,
    /// Leave out the machine preset's imperfections (friction, leakage, offsets, noise,
    /// compliance): the frame alone.
    #[arg(long)]
    perfect: bool,
    /// Folder with the .fmu files [default: target/fmu beside the harness's own target/].
    #[arg(long)]
    fmu_dir: Option<PathBuf>,
    /// Set an FMU parameter: controller.NAME=VALUE or plant.NAME=VALUE (repeatable).
    #[arg(long = "set", value_name = "INSTANCE.NAME=VALUE")]
    set: Vec<String>,
    /// Stop time in s (overrides the scenario's duration).
    #[arg(long, conflicts_with = "cycles")]
    stop_time: Option<f64>,
    /// Number of load cycles (overrides the scenario's duration).
    #[arg(long)]
    cycles: Option<f64>,
    /// Communication step in s (overrides the scenario).
    #[arg(long)]
    step: Option<f64>,
}

/// What a command that runs a test takes besides the scenario.
#[derive(clap::Args, Debug, Clone)]
struct Running {
    /// Seconds between rows of results.csv [default: the step, or stop_time / 100000 if larger].
    #[arg(long)]
    output_interval: Option<f64>,
    /// Allow a run of more than 10 million load cycles (a fatigue test's usual runout).
    #[arg(long)]
    no_cycle_limit: bool,
    /// Use the Jacobi algorithm (one step of delay on feedthrough paths) instead of Gauss-Seidel.
    #[arg(long)]
    jacobi: bool,
    /// Do not draw figure.png and figure.svg.
    #[arg(long)]
    no_figure: bool,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

#[derive(clap::Args, Debug, Clone)]
#[command(allow_negative_numbers = true, after_help = RUN_HELP)]
struct RunArgs {
    #[command(flatten)]
    test: ScenarioArgs,
    #[command(flatten)]
    running: Running,
    /// Fixed K_sp_nom instead of the on-line estimate (sets controller.estimator_on = false).
    #[arg(long)]
    no_estimator: bool,
    /// Output folder [default: out/<scenario>-<machine or plant>[-no-estimator]].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write a checkpoint to <out>/checkpoint/ every N load cycles (for --resume; a run of
    /// more than 1000 cycles keeps one every 1000 without it).
    #[arg(long, value_name = "N")]
    checkpoint_every: Option<f64>,
    /// Continue the run in DIR from its last checkpoint, to the same files an uninterrupted run
    /// writes (the scenario and options come from the checkpoint).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["scenario", "plant", "machine", "perfect", "no_estimator", "out", "set", "stop_time", "cycles", "step", "jacobi", "checkpoint_every", "output_interval"])]
    resume: Option<PathBuf>,
}

#[derive(clap::Args, Debug, Clone)]
#[command(allow_negative_numbers = true, after_help = PAPER_HELP)]
struct PaperArgs {
    #[command(flatten)]
    test: ScenarioArgs,
    #[command(flatten)]
    running: Running,
    /// Folder for the two runs, DIR/with-estimator and DIR/without-estimator [default:
    /// out/paper-<machine or plant>; with a scenario or a change, out/<scenario>-<plant>-estimator-on-off].
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(clap::Args, Debug, Clone)]
#[command(allow_negative_numbers = true, after_help = SSP_HELP)]
struct SspArgs {
    #[command(flatten)]
    test: ScenarioArgs,
    /// Fixed K_sp_nom instead of the on-line estimate (sets controller.estimator_on = false).
    #[arg(long)]
    no_estimator: bool,
    /// The .ssp file to write [default: out/<scenario>-<plant>.ssp].
    #[arg(long)]
    out: Option<PathBuf>,
}

const RUN_HELP: &str = "\
Exit status: 0 every evaluated cycle within +-2 % (ISO 12108); 1 a cycle outside it, or none
evaluated; 2 bad input (one line on stderr, nothing written); 3 an interlock stopped the test;
4 an FMU failed or a file could not be written (summary.json says what is on disk); 130/143
Ctrl-C or SIGTERM (stopped at a checkpoint: continue with --resume DIR).

Example:
  harness run --scenario scenarios/paper.toml --machine hydraulic-25kN --cycles 1000 --out out/lab
  (scenarios/paper.toml is the paper's test written out with units; docs/cli.md lists every
  key of a scenario file)";

const PAPER_HELP: &str = "\
Exit status: 0 the paper's claim reproduced (every cycle within +-2 % with the estimator, not
without); 1 not; with a scenario or a change the first run's verdict as `harness run` gives it;
2 bad input; 4 an FMU failed or a file could not be written; 130/143 interrupted.

Example:
  harness paper --machine screw-25kN";

const SWEEP_HELP: &str = "\
Exit status: 0 every point has run (points that do not pass are findings, counted in the last
lines); 2 a bad plan (one line, nothing written); 4 a point could not write its files (the
sweep stops; --resume continues it); 130/143 Ctrl-C or SIGTERM (finished points keep their
rows; --resume continues).

Example:
  harness sweep --plan scenarios/shootout.toml   (docs/studies.md: the plan format)";

const SSP_HELP: &str = "\
Exit status: 0 written; 2 bad input or a file that could not be written.

Example:
  harness export-ssp --machine linear-10kN --out out/linear.ssp";

impl ScenarioArgs {
    /// The scenario with the plant or machine, the `--set` values and the duration and step
    /// flags applied (each flag's value checked, so that a message names the flag).
    fn scenario(&self) -> harness::Result<Scenario> {
        let mut s = match &self.scenario {
            Some(path) => Scenario::load(path)?,
            None => paper(),
        };
        if let Some(p) = &self.plant {
            s.plant = PlantKind::parse(p).ok_or_else(|| harness::HarnessError::Flag {
                flag: format!("--plant {p:?}"),
                message: format!("expected {}", harness::catalogue::plant_names()),
            })?;
            s.machine = None;
        }
        if let Some(m) = &self.machine {
            let machine = Machine::parse(m).ok_or_else(|| harness::HarnessError::Flag {
                flag: format!("--machine {m:?}"),
                message: format!("expected {}", harness::catalogue::machine_names()),
            })?;
            s.machine = Some(machine);
            s.plant = machine.plant();
        }
        if self.perfect {
            if s.machine.is_none() {
                return Err(harness::HarnessError::Flag {
                    flag: "--perfect".into(),
                    message: "leaves out a machine preset's imperfections, and this run has no preset: give --machine NAME (`harness machines` lists them)".into(),
                });
            }
            s.imperfections = false;
        }
        for assignment in &self.set {
            s.apply_override(assignment)?;
        }
        positive("--stop-time", self.stop_time, " of seconds")?;
        positive("--cycles", self.cycles, " of load cycles")?;
        positive("--step", self.step, " of seconds")?;
        // A later refusal of the duration or step (not a whole number of steps, say) names
        // the flags along with the scenario they changed.
        let flags: Vec<String> = [
            ("--stop-time", self.stop_time),
            ("--cycles", self.cycles),
            ("--step", self.step),
        ]
        .iter()
        .filter_map(|(flag, v)| v.map(|v| format!("{flag} {v}")))
        .collect();
        if !flags.is_empty() {
            s.source = PathBuf::from(format!("{} with {}", s.source.display(), flags.join(" ")));
        }
        if let Some(t) = self.stop_time {
            s.duration = Duration::Seconds(t);
        }
        if let Some(c) = self.cycles {
            s.duration = Duration::Cycles(c);
        }
        if let Some(h) = self.step {
            s.step_s = h;
        }
        Ok(s)
    }

    /// Whether the scenario is the paper's as it is (no file, no change).
    fn is_papers(&self) -> bool {
        self.scenario.is_none()
            && self.set.is_empty()
            && self.stop_time.is_none()
            && self.cycles.is_none()
            && self.step.is_none()
    }

    fn fmu_dir(&self) -> PathBuf {
        self.fmu_dir.clone().unwrap_or_else(default_fmu_dir)
    }
}

/// The FMUs `harness package` writes for this harness: target/fmu beside the target/ folder
/// the executable runs from (`target/release/harness`), else ./target/fmu.
fn default_fmu_dir() -> PathBuf {
    std::env::current_exe()
        .ok()
        .and_then(|exe| {
            exe.ancestors()
                .find(|p| p.file_name().is_some_and(|n| n == "target"))
                .map(|target| target.join("fmu"))
        })
        .unwrap_or_else(|| PathBuf::from("target/fmu"))
}

/// A flag's value must be a positive, finite number.
fn positive(flag: &str, value: Option<f64>, unit: &str) -> harness::Result<()> {
    match value {
        Some(v) if !(v.is_finite() && v > 0.0) => Err(harness::HarnessError::Flag {
            flag: format!("{flag} {v}"),
            message: format!("must be a positive number{unit}"),
        }),
        _ => Ok(()),
    }
}

impl Running {
    /// `s` with the output interval and the algorithm applied, checked whole.
    fn apply(&self, mut s: Scenario, step_flag: bool) -> harness::Result<Scenario> {
        positive("--output-interval", self.output_interval, " of seconds")?;
        if let Some(i) = self.output_interval {
            s.output_interval_s = Some(i);
        }
        if let (Some(i), true) = (
            s.output_interval_s,
            self.output_interval.is_some() || step_flag,
        ) && let Some(problem) = harness::scenario::output_interval_problem(i, s.step_s)
        {
            let flag = if self.output_interval.is_some() {
                format!("--output-interval {i}")
            } else {
                format!(
                    "--step {} with the scenario's output_interval = {i} s",
                    s.step_s
                )
            };
            return Err(harness::HarnessError::Flag {
                flag,
                message: problem,
            });
        }
        if self.jacobi {
            s.algorithm = Algorithm::Jacobi;
        }
        s.check()?;
        Ok(s)
    }

    fn options(
        &self,
        test: &ScenarioArgs,
        out_dir: PathBuf,
        checkpoint_every: Option<f64>,
    ) -> RunOptions {
        RunOptions {
            out_dir,
            fmu_dir: test.fmu_dir(),
            progress: !self.quiet,
            figure: !self.no_figure,
            checkpoint_every_cycles: checkpoint_every,
            lean: false,
            max_cycles: (!self.no_cycle_limit).then_some(harness::run::RUNOUT_CYCLES),
            observers: Vec::new(),
        }
    }
}

impl RunArgs {
    fn scenario(&self) -> harness::Result<Scenario> {
        let mut s = self.test.scenario()?;
        if self.no_estimator {
            s.controller
                .insert("estimator_on".into(), Value::Bool(false));
        }
        self.running.apply(s, self.test.step.is_some())
    }

    fn options(&self, out_dir: PathBuf) -> RunOptions {
        self.running
            .options(&self.test, out_dir, self.checkpoint_every)
    }
}

fn default_out(s: &Scenario, suffix: &str) -> PathBuf {
    let machine = s.machine.map_or(s.plant.name(), |m| m.entry().name);
    let perfect = if s.machine.is_some() && !s.imperfections {
        "-perfect"
    } else {
        ""
    };
    PathBuf::from("out").join(format!("{}-{machine}{perfect}{suffix}", s.name))
}

fn verdict_line(label: &str, r: &RunReport) -> String {
    let s = &r.summary;
    let mut line = format!(
        "{label:<22} ISO 12108 {:<4}  cycles evaluated {:>6}  failed {:>6}  max peak error {:>8.4} %  max range error {:>8.4} %  final K_sp {:.4e}  K_sp_hat {:.4e}  -> {}",
        s.verdict.label(),
        s.cycles_evaluated,
        s.cycles_failed,
        s.max_peak_error_pct,
        s.max_range_error_pct,
        s.final_k_sp,
        s.final_k_sp_hat,
        r.out_dir.display()
    );
    if let Some(reason) = &s.verdict_reason {
        line.push_str(&format!("\n{:<22} {reason}", ""));
    }
    if let Some([first, last]) = s.injected_fault_s {
        let readings = ((last - first) / s.step_s).round() as u64 + 1;
        let which = if readings == 1 {
            format!("1 load-cell reading at {first} s, an injected fault (the plant's fault_*), is")
        } else {
            format!(
                "{readings} load-cell readings from {first} s to {last} s, an injected fault (the plant's fault_*), are"
            )
        };
        line.push_str(&format!(
            "\n{:<22} {which} left out of the ISO 12108 evaluation",
            ""
        ));
    }
    line
}

/// The exit status of a finished command (bad input exits 2 from `main`).
type Status = u8;

fn execute(cli: Cli) -> harness::Result<Status> {
    match cli.command {
        Command::Package {
            out,
            no_build,
            no_win64,
        } => {
            let here = std::env::current_dir().map_err(|e| harness::HarnessError::io(".", e))?;
            let root = package::workspace_of(&here).ok_or_else(|| harness::HarnessError::Flag {
                flag: "harness package".into(),
                message: format!(
                    "{} is not inside the project's source folder (none of its parents holds catalogue.toml and Cargo.toml): packaging builds the FMUs from the sources, so run it from the cloned project",
                    here.display()
                ),
            })?;
            let out = out.unwrap_or_else(|| root.join("target/fmu"));
            let (linux, win) = if no_build {
                package::library_dirs(&root)
            } else {
                package::build_libraries(&root, false, !no_win64)?
            };
            let win = (!no_win64).then_some(win.as_path());
            for path in package::package_all(&root, &linux, win, &out)? {
                out!("{}", path.display());
            }
            Ok(0)
        }
        Command::Run(args) => {
            if let Some(dir) = &args.resume {
                let report = harness::run::resume(dir, &args.options(dir.clone()))?;
                out!("{}", verdict_line(&report.summary.scenario, &report));
                return Ok(report.exit_status());
            }
            let s = args.scenario()?;
            let out = args.out.clone().unwrap_or_else(|| {
                default_out(
                    &s,
                    if args.no_estimator {
                        "-no-estimator"
                    } else {
                        ""
                    },
                )
            });
            let report = run(&s, &args.options(out))?;
            out!("{}", verdict_line(&s.name, &report));
            Ok(report.exit_status())
        }
        Command::ExportSsp(args) => {
            let mut s = args.test.scenario()?;
            if args.no_estimator {
                s.controller
                    .insert("estimator_on".into(), Value::Bool(false));
            }
            s.check()?;
            let out = args.out.clone().unwrap_or_else(|| {
                PathBuf::from("out").join(format!("{}-{}.ssp", s.name, s.plant.name()))
            });
            if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
                std::fs::create_dir_all(parent)
                    .map_err(|e| harness::HarnessError::io(parent, e))?;
            }
            out!(
                "{}",
                harness::ssp::export(&s, &args.test.fmu_dir(), &out)?.display()
            );
            Ok(0)
        }
        Command::Sweep(args) => sweep(args),
        Command::Machines => {
            for m in harness::catalogue::MACHINES {
                out!("{:<20} {}", m.name, m.title);
                let machine = Machine::parse(m.name);
                let list = |imperfections: bool| -> String {
                    machine
                        .map(|m| m.values(imperfections))
                        .unwrap_or_default()
                        .iter()
                        .filter(|(_, name, _)| {
                            imperfections == m.imperfections.iter().any(|(n, _)| n == name)
                        })
                        .map(|(instance, name, value)| format!("{instance}.{name}={value}"))
                        .collect::<Vec<_>>()
                        .join(" ")
                };
                let (values, imperfect) = (list(false), list(true));
                if values.is_empty() && imperfect.is_empty() {
                    out!("{:<20} the FMUs' defaults ({})", "", m.source);
                } else {
                    out!("{:<20} {values}", "");
                    out!("{:<20} imperfections: {imperfect}", "");
                    out!("{:<20} sources: {}", "", m.source);
                }
            }
            Ok(0)
        }
        Command::Paper(args) => {
            let with = args
                .running
                .apply(args.test.scenario()?, args.test.step.is_some())?;
            let mut without = with.clone();
            without
                .controller
                .insert("estimator_on".into(), Value::Bool(false));
            // The paper's claim is a claim about its scenario; any other scenario is compared,
            // with and without the estimator, under its own name.
            let is_papers = args.test.is_papers();
            // A lab frame (a preset other than the paper's) runs the paper's test as well.
            let lab_frame = with
                .machine
                .map(|m| m.entry().name)
                .filter(|name| !name.starts_with("paper-"));
            let base = args.out.clone().unwrap_or_else(|| {
                PathBuf::from("out").join(if is_papers {
                    let perfect = if with.imperfections { "" } else { "-perfect" };
                    match lab_frame {
                        Some(name) => format!("paper-{name}{perfect}"),
                        None => format!("paper-{}", with.plant.name()),
                    }
                } else {
                    format!("{}-{}-estimator-on-off", with.name, with.plant.name())
                })
            });
            let options = |dir: &str| args.running.options(&args.test, base.join(dir), None);
            let a = run(&with, &options("with-estimator"))?;
            if a.interruption.is_some() {
                out!("{}", verdict_line("with estimator", &a));
                return Ok(a.exit_status());
            }
            let b = run(&without, &options("without-estimator"))?;
            if b.interruption.is_some() {
                out!("{}", verdict_line("without estimator", &b));
                return Ok(b.exit_status());
            }
            out!("{}: {}", with.name, with.description);
            out!("{}", verdict_line("with estimator", &a));
            out!("{}", verdict_line("without estimator", &b));
            if !is_papers {
                return Ok(a.summary.verdict.exit_status());
            }
            let claim = a.summary.iso12108_pass && !b.summary.iso12108_pass;
            let verdict = if claim {
                "reproduced"
            } else {
                "NOT reproduced"
            };
            match lab_frame {
                None => out!(
                    "paper's claim (estimator keeps every cycle within +-2 %, fixed K_sp_nom does not): {verdict}"
                ),
                Some(name) => out!(
                    "paper's claim on the lab frame {name}{} (docs/machines.md): {verdict}",
                    if with.imperfections {
                        ", with its imperfections"
                    } else {
                        ", without imperfections"
                    }
                ),
            }
            Ok(if claim { 0 } else { 1 })
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if matches!(
        cli.command,
        Command::Run(_) | Command::Paper(_) | Command::Sweep(_)
    ) {
        // Ctrl-C and SIGTERM stop a run or sweep at a checkpoint instead of killing it.
        harness::interrupt::install();
    }
    match execute(cli) {
        Ok(status) => ExitCode::from(status),
        Err(e) => {
            // One line, whatever the message's source put in it.
            let text = e.to_string();
            eprintln!(
                "error: {}",
                text.lines()
                    .map(str::trim)
                    .filter(|l| !l.is_empty())
                    .collect::<Vec<_>>()
                    .join("; ")
            );
            // A run that started and failed mid-way has its summary written: exit 4.
            ExitCode::from(match e {
                harness::HarnessError::RunFailed { .. }
                | harness::HarnessError::SweepStopped { .. } => 4,
                _ => 2,
            })
        }
    }
}
