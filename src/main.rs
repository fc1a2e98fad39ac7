//! The `reductio` command line: run experiments, validate input files.

mod commands_variability;

use clap::{Parser, Subcommand};
use reductio::config::{self, experiment::load_experiment};
use reductio::error::{Error, EXIT_CHECK_FAILED, EXIT_INVALID_INPUT, EXIT_OK};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Robot-musculoskeletal dynamics of robot-assisted fracture reduction (Li et al. 2015).
#[derive(Parser)]
#[command(name = "reductio", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run an experiment and write timeseries.csv, summary.json, resolved.json and figures.
    Run {
        /// The experiment YAML file.
        experiment: PathBuf,
        /// Output directory (default: out/<experiment name>).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Fit the experiment's `calibration:` section; write the calibrated model and calibration.json.
    ///
    /// Exit code 0: every target residual within the declared tolerance; 1: not; 2: invalid input.
    Calibrate {
        /// The experiment YAML file (with a `calibration:` section).
        experiment: PathBuf,
        /// Directory for calibration.json (default: out/<experiment name>).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Run the experiment and write the reproduction report README.md (and run/, figures) to --out.
    Report {
        /// The experiment YAML file.
        experiment: PathBuf,
        /// Output directory.
        #[arg(long, default_value = "paper")]
        out: PathBuf,
        /// Further experiments to report side by side (repeatable).
        #[arg(long = "variant")]
        variants: Vec<PathBuf>,
    },
    /// Import an OpenSim model (.osim) as a reductio musculoskeletal model YAML.
    ///
    /// Muscles whose path crosses the fracture plane are kept; their load points are the ends
    /// of the path segment that spans the fracture, and the rest of each path becomes a constant
    /// `fixed_path_length_mm`.
    ImportOsim {
        /// The OpenSim model file.
        model: PathBuf,
        /// Output YAML file, its parent folders created (default: standard output). Never the
        /// input .osim.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Fracture level as a fraction of the hip-knee length from the hip (default 0.63, the
        /// lower middle third of the shaft, when neither this nor --fracture-y-mm is given).
        #[arg(long, conflicts_with = "fracture_y_mm")]
        fracture_fraction: Option<f64>,
        /// Fracture level as y in the femur frame (mm, negative below the hip).
        #[arg(long, allow_hyphen_values = true)]
        fracture_y_mm: Option<f64>,
        /// Locked knee angle (deg; OpenSim's knee_angle, flexion negative in gait2392).
        #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
        knee_angle_deg: f64,
        /// Comma-separated muscle names to keep (default: every muscle that crosses).
        #[arg(long, value_delimiter = ',')]
        muscles: Option<Vec<String>>,
        /// The femur body's name in the model.
        #[arg(long, default_value = "femur_r")]
        femur_body: String,
        /// Name written into the model file.
        #[arg(long, default_value = "femur-shaft-fracture")]
        name: String,
    },
    /// Export a model (and a run) for playback in OpenSim: DIR/fractured.osim, the source
    /// model with the femur split at the model's fracture plane and a 6-DOF fracture joint;
    /// with --run, DIR/motion.mot (the six fracture coordinates over time) and DIR/forces.sto
    /// (leg forces or joint torques, and muscle forces), read from RUN_DIR/timeseries.csv.
    ///
    /// Exit code 0: written; 2: invalid input (nothing written); 4: a file cannot be written.
    ExportOsim {
        /// The reductio model YAML (written by import-osim, or calibrated from one).
        model: PathBuf,
        /// The OpenSim model it was imported from.
        #[arg(long)]
        osim: PathBuf,
        /// A run's output folder (with timeseries.csv): adds motion.mot and forces.sto.
        #[arg(long)]
        run: Option<PathBuf>,
        /// The femur body's name in the model.
        #[arg(long, default_value = "femur_r")]
        femur_body: String,
        /// Output folder (created).
        #[arg(long)]
        out: PathBuf,
    },
    /// Work-precision benchmark of a forward experiment: every available method at every
    /// tolerance against a reference of a different method; writes work-precision.csv/.svg/.png
    /// (and, with --cost-muscles, cost-growth.csv/.svg/.png).
    ///
    /// Exit code 0: done and the two references agree better than every measured error; 1: they
    /// do not (the files are still written); 2: invalid input; 3: a reference solve failed.
    Bench {
        /// The forward experiment YAML file.
        experiment: PathBuf,
        /// Output directory (default: out/<experiment name>/bench).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Relative tolerances, at least one (atol = rtol x the experiment's atol/rtol, 1e-2
        /// by default).
        #[arg(
            long,
            value_delimiter = ',',
            default_value = "1e-3,1e-4,1e-5,1e-6,1e-7,1e-8,1e-9,1e-10"
        )]
        tolerances: Vec<f64>,
        /// Runs per point (median wall time).
        #[arg(long, default_value_t = 3)]
        repeats: usize,
        /// Methods (default: every method of this build).
        #[arg(long, value_delimiter = ',')]
        methods: Option<Vec<reductio::dae::Method>>,
        /// Relative tolerance of the references (default: min(1e-11, tightest / 10)).
        #[arg(long)]
        reference_rtol: Option<f64>,
        /// Cost growth: muscle counts of the synthetic models (e.g. 8,32,128,512).
        #[arg(long, value_delimiter = ',')]
        cost_muscles: Vec<usize>,
        /// Cost growth: path length factors.
        #[arg(long, value_delimiter = ',', default_value = "1,4,16")]
        cost_paths: Vec<usize>,
        /// Cost growth: relative tolerance.
        #[arg(long, default_value_t = 1e-6)]
        cost_rtol: f64,
    },
    #[command(flatten)]
    Study(commands_variability::StudyCommand),
    /// Plan reduction paths for a fracture case; write the planned experiments (inverse and
    /// forward), comparison.md, plan.json and figures of force and clearance along each path.
    ///
    /// With several cases (a benchmark), each case goes to <out>/<case name>/ and <out> gets
    /// planning.md (every case and planner, and the reduction of the peak muscle force against
    /// the clinical baseline: mean and worst case) and a figure; the cases run in parallel.
    /// Planning times are printed, never written, so the files are reproducible byte for byte.
    ///
    /// Every planned path is replayed (`reductio run`, inverse dynamics) and every constraint is
    /// re-checked on the replay. Exit code 0: every planner found a path that held every
    /// constraint (on every case); 1: not; 2: invalid input; 3: numerical failure.
    Plan {
        /// The fracture case YAML file(s).
        #[arg(required = true)]
        cases: Vec<PathBuf>,
        /// Which planner.
        #[arg(long, value_enum, default_value = "all")]
        planner: PlannerChoice,
        /// Output directory (default: out/<case name>, or out/planning for several cases).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Plot columns of a saved timeseries.csv (or any CSV table) against one another; writes
    /// STEM.svg and STEM.png.
    ///
    /// Exit code 0: written; 2: the file, a column or a cell is invalid (an unknown column is
    /// listed with the columns there are); 4: the figure could not be written.
    Plot {
        /// The CSV file (for example out/paper-table1/timeseries.csv).
        table: PathBuf,
        /// The x column (for example time_s).
        #[arg(long)]
        x: String,
        /// The y columns, one series each (for example leg1_force_n leg2_force_n).
        #[arg(long, num_args = 1.., required = true)]
        y: Vec<String>,
        /// Only the rows of this action (1-based).
        #[arg(long)]
        action: Option<u32>,
        /// Figure title (default: the file's path).
        #[arg(long, default_value = "")]
        title: String,
        /// Output path without extension (default: plot beside the table).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Print what a robot, model or experiment file holds: for a model each muscle's law,
    /// constants, length at the reduced pose and whether it is slack or taut there; for a robot
    /// the joints, leg lengths and stroke margins; for an experiment its actions, checkpoints and
    /// checks, and its robot and muscles at the experiment's start pose.
    ///
    /// Exit code 0: shown; 2: invalid input.
    Show {
        /// The YAML file.
        file: PathBuf,
    },
    /// Check a robot, model, experiment, study or fracture-case file without running it.
    Validate {
        /// The YAML file.
        file: PathBuf,
    },
}

/// `--planner`: one planner or all of them.
#[derive(Clone, Copy, clap::ValueEnum)]
enum PlannerChoice {
    /// (a) The clinical baseline.
    Baseline,
    /// (b) A* on the pose lattice.
    Astar,
    /// (c) Via-pose optimisation started from the baseline.
    Optimize,
    /// Every planner.
    All,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let code = match cli.command {
        Command::Run { experiment, out } => run(&experiment, out.as_deref()),
        Command::Calibrate { experiment, out } => calibrate(&experiment, out.as_deref()),
        Command::Report {
            experiment,
            out,
            variants,
        } => report(&experiment, &out, &variants),
        Command::Validate { file } => validate(&file),
        Command::Plot {
            table,
            x,
            y,
            action,
            title,
            out,
        } => {
            let spec = reductio::plots::ColumnPlot {
                x,
                y,
                action,
                title,
            };
            plot(&table, &spec, out.as_deref())
        }
        Command::Show { file } => match reductio::show::show(&file) {
            Ok(text) => {
                print!("{text}");
                EXIT_OK
            }
            Err(e) => report_error(&e),
        },
        Command::Study(c) => commands_variability::run(c),
        Command::Plan {
            cases,
            planner,
            out,
        } => plan(&cases, planner, out.as_deref()),
        Command::Bench {
            experiment,
            out,
            tolerances,
            repeats,
            methods,
            reference_rtol,
            cost_muscles,
            cost_paths,
            cost_rtol,
        } => {
            let opts = reductio::bench::BenchOptions {
                tolerances,
                repeats,
                methods: methods.unwrap_or_else(|| reductio::dae::Method::ALL.to_vec()),
                reference_rtol,
            };
            let growth = reductio::bench::CostGrowthOptions {
                muscles: cost_muscles,
                path_factors: cost_paths,
                rtol: cost_rtol,
            };
            bench(&experiment, out.as_deref(), &opts, &growth)
        }
        Command::ExportOsim {
            model,
            osim,
            run,
            femur_body,
            out,
        } => export_osim(&reductio::osim::playback::ExportOptions {
            model,
            osim,
            run,
            femur_body,
            out,
        }),
        Command::ImportOsim {
            model,
            out,
            fracture_fraction,
            fracture_y_mm,
            knee_angle_deg,
            muscles,
            femur_body,
            name,
        } => {
            let fracture = match (fracture_fraction, fracture_y_mm) {
                (_, Some(y)) => reductio::osim::FractureLevel::YFemur(y * 1e-3),
                (Some(f), None) => reductio::osim::FractureLevel::Fraction(f),
                (None, None) => reductio::osim::ImportOptions::default().fracture,
            };
            let opts = reductio::osim::ImportOptions {
                femur_body,
                fracture,
                knee_angle_rad: knee_angle_deg.to_radians(),
                muscles,
                model_name: name,
            };
            import_osim(&model, &opts, out.as_deref())
        }
    };
    ExitCode::from(code as u8)
}

fn import_osim(model: &Path, opts: &reductio::osim::ImportOptions, out: Option<&Path>) -> i32 {
    let osim_error = |e: reductio::osim::OsimError| {
        if e.names_file() {
            eprintln!("error: {e}");
        } else {
            eprintln!("error: {}: {e}", model.display());
        }
        EXIT_INVALID_INPUT
    };
    let imported = match reductio::osim::import_osim(model, opts) {
        Ok(m) => m,
        Err(e) => return osim_error(e),
    };
    // Record the command line without the machine-specific directories.
    let args: Vec<String> = std::env::args()
        .skip(1)
        .map(|a| match Path::new(&a).file_name() {
            Some(f) if a.contains('/') && Path::new(&a).exists() => {
                f.to_string_lossy().into_owned()
            }
            _ => a,
        })
        .collect();
    let yaml = match imported.to_checked_yaml(&format!("reductio {}", args.join(" "))) {
        Ok(y) => y,
        Err(e) => return osim_error(e),
    };
    match out {
        Some(path) => match reductio::output::refuse_overwrite(&[path.to_path_buf()], &[model])
            .and_then(|()| match path.parent() {
                Some(dir) if !dir.as_os_str().is_empty() => {
                    reductio::output::ensure_dir(dir).map(|_| ())
                }
                _ => Ok(()),
            })
            .and_then(|()| reductio::output::write_atomic(path, yaml.as_bytes()))
        {
            Ok(()) => {
                println!(
                    "wrote {} ({} muscles)",
                    path.display(),
                    imported.muscles.len()
                );
                EXIT_OK
            }
            Err(e) => report_error(&e),
        },
        None => {
            print!("{yaml}");
            EXIT_OK
        }
    }
}

fn export_osim(opts: &reductio::osim::playback::ExportOptions) -> i32 {
    match reductio::osim::playback::export_osim(opts) {
        Ok(r) => {
            let f = &r.fractured;
            println!(
                "fractured {} at y = {} mm: body {}, joint {} ({}), {} path points, {} markers and \
                 {} wrap objects moved, joints {} re-parented; the model's muscles match the .osim \
                 to {:.1e} mm and the fractured model to {:.1e} mm",
                f.femur_body,
                reductio::config::num(f.level_y_femur_m * 1e3),
                f.distal_body,
                f.joint,
                f.coordinates.join(", "),
                f.moved_points.len(),
                f.moved_markers.len(),
                f.moved_wrap_objects.len(),
                if f.reparented_joints.is_empty() {
                    "none".to_string()
                } else {
                    f.reparented_joints.join(", ")
                },
                r.model_difference_mm,
                r.export_difference_mm,
            );
            for file in &r.files {
                println!("wrote {}", file.display());
            }
            if r.rows > 0 {
                println!("{} rows of motion and forces", r.rows);
            }
            EXIT_OK
        }
        Err(e) => report_error(&e),
    }
}

fn report_error(e: &Error) -> i32 {
    eprintln!("error: {e}");
    e.exit_code()
}

fn plan(paths: &[PathBuf], choice: PlannerChoice, out: Option<&Path>) -> i32 {
    use reductio::planning::{benchmark, case::load_case, plan_case, PlannerKind};
    let mut cases = Vec::with_capacity(paths.len());
    for path in paths {
        match load_case(path) {
            Ok(c) => cases.push(c),
            Err(e) => return report_error(&Error::Input(e)),
        }
    }
    let planners: Vec<PlannerKind> = match choice {
        PlannerChoice::Baseline => vec![PlannerKind::Baseline],
        PlannerChoice::Astar => vec![PlannerKind::Astar],
        PlannerChoice::Optimize => vec![PlannerKind::Optimize],
        PlannerChoice::All => PlannerKind::ALL.to_vec(),
    };
    if let [case] = cases.as_slice() {
        let out = out
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from("out").join(&case.name));
        let bar = reductio::progress::progress_bar(planners.len(), "planning");
        let result = plan_case(case, &planners, &out, |done, _, what| {
            bar.set_position(done as u64);
            bar.set_message(format!("planning: {what}"));
        });
        bar.finish_and_clear();
        return match result {
            Ok(report) => {
                print!("{}", reductio::planning::comparison_table(&report, true));
                println!("wrote {}", out.display());
                if report.all_held() {
                    EXIT_OK
                } else {
                    EXIT_CHECK_FAILED
                }
            }
            Err(e) => report_error(&e),
        };
    }
    let out = out.map_or_else(|| PathBuf::from("out/planning"), Path::to_path_buf);
    let command = format!(
        "reductio plan {}{} --out {}",
        paths
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(" "),
        match choice {
            PlannerChoice::All => String::new(),
            _ => format!(" --planner {}", planners[0].name()),
        },
        out.display()
    );
    let bar = reductio::progress::progress_bar(cases.len() * planners.len(), "planning");
    let result = benchmark::plan_benchmark(&cases, &planners, &out, &command, || bar.inc(1));
    bar.finish_and_clear();
    match result {
        Ok(reports) => {
            print!("{}", benchmark::timing_table(&reports));
            let summaries = benchmark::summarize(&reports);
            if !summaries.is_empty() {
                println!("Against the clinical baseline (reduction of the peak muscle force):");
                print!("{}", benchmark::summary_table(&summaries));
            }
            println!("wrote {}", out.join("planning.md").display());
            if reports.iter().all(|r| r.all_held()) {
                EXIT_OK
            } else {
                EXIT_CHECK_FAILED
            }
        }
        Err(e) => report_error(&e),
    }
}

fn run(path: &Path, out: Option<&Path>) -> i32 {
    match reductio::cli::run_experiment(path, out) {
        Ok(report) => {
            print!("{}", report.text);
            if let Some(failure) = &report.failure {
                eprintln!("error: {failure}");
            }
            report.exit_code
        }
        Err(e) => report_error(&e),
    }
}

fn plot(table: &Path, spec: &reductio::plots::ColumnPlot, out: Option<&Path>) -> i32 {
    use reductio::schema::{ReadError, Table};
    let input = |e: ReadError| report_error(&Error::Input(e.into()));
    let stem = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| table.with_file_name("plot"));
    let files = reductio::plots::chart_files(&stem);
    if let Err(e) = reductio::output::refuse_overwrite(&files, &[table]) {
        return report_error(&e);
    }
    let chart = match Table::read(table).and_then(|t| spec.chart(&t)) {
        Ok(c) => c,
        Err(e) => return input(e),
    };
    match reductio::plots::line_chart(&chart, &stem) {
        Ok(written) => {
            for f in written {
                println!("wrote {}", f.display());
            }
            EXIT_OK
        }
        Err(e) => report_error(&Error::Plot(e)),
    }
}

fn calibrate(path: &Path, out: Option<&Path>) -> i32 {
    match reductio::calibration::calibrate_experiment(path, out) {
        Ok(report) => {
            print!("{}", report.text);
            if report.fit.reached {
                EXIT_OK
            } else {
                EXIT_CHECK_FAILED
            }
        }
        Err(e) => report_error(&e),
    }
}

fn report(path: &Path, out: &Path, variants: &[PathBuf]) -> i32 {
    match reductio::report::write_report(path, out, variants) {
        Ok(outcome) => {
            for f in &outcome.files {
                println!("wrote {}", f.display());
            }
            if !outcome.missing_figures.is_empty() {
                println!(
                    "note: no {} in the run directory yet (plotting not available)",
                    outcome.missing_figures.join(", ")
                );
            }
            EXIT_OK
        }
        Err(e) => report_error(&e),
    }
}

fn bench(
    path: &Path,
    out: Option<&Path>,
    opts: &reductio::bench::BenchOptions,
    growth: &reductio::bench::CostGrowthOptions,
) -> i32 {
    match reductio::bench::run_bench(path, out, opts, growth) {
        Ok(report) => {
            print!("{}", report.text);
            match &report.work_precision {
                Some(wp) if !wp.references_agree() => {
                    eprintln!(
                        "error: the references disagree by {:.2e}, more than the smallest \
                         measured error {:.2e}: tighten --reference-rtol or drop the tightest \
                         tolerances",
                        wp.reference_distance,
                        wp.smallest_error()
                    );
                    EXIT_CHECK_FAILED
                }
                _ => EXIT_OK,
            }
        }
        Err(e) => report_error(&e),
    }
}

fn validate(path: &Path) -> i32 {
    let keys: BTreeMap<String, serde::de::IgnoredAny> = match config::read_yaml(path) {
        Ok(k) => k,
        Err(e) => return report_error(&Error::Input(e)),
    };
    let result = if keys.contains_key("actions") {
        load_experiment(path).map(|e| {
            format!(
                "experiment '{}': robot '{}', model '{}' ({} muscles), {} actions over {:.2} s, {} checks",
                e.name,
                e.robot.name,
                e.model.name,
                e.model.muscles.len(),
                e.path.actions.len(),
                e.path.duration(),
                e.checks.len()
            )
        })
    } else if keys.contains_key("geometry") || keys.contains_key("serial") {
        config::robot::load_robot(path).map(|r| {
            format!(
                "robot '{}': {} {}s, moving mass {} kg",
                r.name,
                r.actuator_count(),
                r.joint_kind().noun(),
                r.body.mass
            )
        })
    } else if keys.contains_key("muscles") {
        config::model::load_model(path)
            .map(|m| format!("model '{}': {} muscles", m.name, m.muscles.len()))
    } else if keys.contains_key("displacement") {
        reductio::planning::case::load_case(path).map(|c| {
            format!(
                "fracture case '{}': robot '{}', model '{}' ({} muscles)",
                c.name,
                c.robot.name,
                c.model.name,
                c.model.muscles.len()
            )
        })
    } else if keys.contains_key("experiment") && keys.contains_key("parameters") {
        reductio::variability::study::load_study(path).map(|s| {
            format!(
                "study '{}': experiment '{}', {} parameters, seed {}",
                s.name,
                s.experiment.name,
                s.parameters.len(),
                s.seed
            )
        })
    } else {
        eprintln!(
            "error: {}: not a reductio file (expected an experiment with `actions`, a robot with `geometry` or `serial`, a model with `muscles`, a fracture case with `displacement`, or a study with `experiment` and `parameters`)",
            path.display()
        );
        return EXIT_INVALID_INPUT;
    };
    match result {
        Ok(text) => {
            println!("ok: {}: {text}", path.display());
            EXIT_OK
        }
        Err(e) => report_error(&Error::Input(e)),
    }
}
