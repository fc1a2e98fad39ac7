//! Muscle-set and calibration study (issue 5, item 3): which muscle carries the peak force, and
//! the rod and muscle peaks at 10 and 20 mm of stretch, for candidate muscle sets and candidate
//! calibrations, on the experiment's robot, path and checks.
//!
//! ```text
//! cargo run --release --example muscle_set_study -- \
//!     experiments/paper-table1-gait2392.yaml models/femur-lower-middle-12.yaml paper
//! ```
//!
//! writes `paper/muscle-set-study.md`. Every candidate set is a subset of the 12-muscle model (all
//! gait2392 muscles crossing the fracture); every calibration is fitted with the same code as
//! `reductio calibrate` (Nelder-Mead, bounded factors) to the experiment's 20 mm checks,
//! then the whole path is run and every declared check evaluated.

use reductio::calibration::{fit, FitProblem};
use reductio::config::calibration::{apply_parameters, Parameter, ParameterKind};
use reductio::config::experiment::{load_experiment, Check, Experiment};
use reductio::config::model::{load_model, Model};
use reductio::runner;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

/// A candidate muscle set: a label, why it is a candidate, and its muscles.
struct MuscleSet {
    label: &'static str,
    rationale: &'static str,
    muscles: &'static [&'static str],
}

const HAMSTRINGS_ETC: [&str; 7] = [
    "bifemlh_r",
    "bifemsh_r",
    "semiten_r",
    "semimem_r",
    "grac_r",
    "sar_r",
    "rect_fem_r",
];

const SETS: [MuscleSet; 6] = [
    MuscleSet {
        label: "S1 current 8",
        rationale: "every crossing muscle from pelvis/proximal femur to the leg (the project's model)",
        muscles: &[
            "bifemlh_r", "bifemsh_r", "semiten_r", "semimem_r", "grac_r", "sar_r", "rect_fem_r",
            "tfl_r",
        ],
    },
    MuscleSet {
        label: "S2 8 - TFL",
        rationale: "TFL acts on the fracture only through the iliotibial tract (fascia), not as a fibre crossing it",
        muscles: &HAMSTRINGS_ETC,
    },
    MuscleSet {
        label: "S3 8 - TFL + add_mag3",
        rationale: "the paper's likely 8: the 7 above and adductor magnus (ischiocondylar part), a classic deforming muscle of distal shaft fractures",
        muscles: &[
            "bifemlh_r", "bifemsh_r", "semiten_r", "semimem_r", "grac_r", "sar_r", "rect_fem_r",
            "add_mag3_r",
        ],
    },
    MuscleSet {
        label: "S4 8 - TFL - sar + 3 vasti",
        rationale: "quadriceps complete instead of the two long thin muscles",
        muscles: &[
            "bifemlh_r", "bifemsh_r", "semiten_r", "semimem_r", "grac_r", "rect_fem_r",
            "vas_lat_r", "vas_med_r", "vas_int_r",
        ],
    },
    MuscleSet {
        label: "S5 8 + add_mag3",
        rationale: "the project's 8 and adductor magnus part 3",
        muscles: &[
            "bifemlh_r", "bifemsh_r", "semiten_r", "semimem_r", "grac_r", "sar_r", "rect_fem_r",
            "tfl_r", "add_mag3_r",
        ],
    },
    MuscleSet {
        label: "S6 all 12",
        rationale: "every gait2392 muscle crossing the plane",
        muscles: &[
            "bifemlh_r", "bifemsh_r", "semiten_r", "semimem_r", "grac_r", "sar_r", "rect_fem_r",
            "tfl_r", "vas_lat_r", "vas_med_r", "vas_int_r", "add_mag3_r",
        ],
    },
];

/// A candidate calibration: global factors and which targets they are fitted to.
struct Candidate {
    label: &'static str,
    parameters: Vec<Parameter>,
    /// Which of the 20 mm targets: 0 = peak rod force, 1 = peak muscle force.
    use_targets: &'static [usize],
}

fn global(name: &str, kind: ParameterKind, min: f64, max: f64) -> Parameter {
    Parameter {
        name: name.to_string(),
        kind,
        initial: 1.0,
        min,
        max,
        muscles: None,
    }
}

fn candidates() -> Vec<Candidate> {
    vec![
        Candidate {
            label: "C0 none (Delp values)",
            parameters: vec![],
            use_targets: &[],
        },
        Candidate {
            label: "C1 rest-length (muscle 230 N)",
            parameters: vec![global(
                "rest-length",
                ParameterKind::RestLengthFactor,
                0.7,
                1.1,
            )],
            use_targets: &[1],
        },
        Candidate {
            label: "C2 rest-length + force (both)",
            parameters: vec![
                global("rest-length", ParameterKind::RestLengthFactor, 0.7, 1.1),
                global("force", ParameterKind::ForceFactor, 0.25, 8.0),
            ],
            use_targets: &[0, 1],
        },
        Candidate {
            label: "C3 fibre-length + tendon-slack (both)",
            parameters: vec![
                global("fibre-length", ParameterKind::FibreLengthFactor, 0.4, 1.5),
                global("tendon-slack", ParameterKind::TendonSlackFactor, 0.7, 1.3),
            ],
            use_targets: &[0, 1],
        },
    ]
}

fn subset(model: &Model, set: &MuscleSet) -> Result<Model, String> {
    let mut out = model.clone();
    out.muscles.clear();
    for name in set.muscles {
        let k = model
            .muscle_index(name)
            .ok_or_else(|| format!("muscle {name} not in {}", model.name))?;
        out.muscles.push(model.muscles[k].clone());
    }
    out.name = set.label.to_string();
    Ok(out)
}

struct Row {
    set: &'static str,
    calibration: &'static str,
    fit: String,
    cells: Vec<String>,
}

/// The `peak-leg-force` and `peak-muscle-force` checks at the `stretch-20mm` checkpoint: the
/// paper's 20 mm values (rod 600 N, muscle 230 N), the study's calibration targets.
fn targets_20mm(exp: &Experiment) -> Result<[usize; 2], String> {
    let cp = exp
        .checkpoints
        .iter()
        .position(|c| c.name == "stretch-20mm")
        .ok_or("the experiment has no checkpoint 'stretch-20mm'")?;
    let find = |leg: bool| {
        exp.checks
            .iter()
            .position(|c| match c {
                Check::PeakLegForce { checkpoint, .. } => leg && *checkpoint == cp,
                Check::PeakMuscleForce { checkpoint, .. } => !leg && *checkpoint == cp,
                _ => false,
            })
            .ok_or(
                "the experiment lacks a peak-leg-force or peak-muscle-force check at stretch-20mm",
            )
    };
    Ok([find(true)?, find(false)?])
}

/// Tolerance on |residual| and iteration cap of every fit of the study.
const TOLERANCE: f64 = 0.005;
const MAX_ITERATIONS: u64 = 600;

fn study_one(exp: &Experiment, base: &Model, cand: &Candidate) -> Result<Row, String> {
    let both = targets_20mm(exp)?;
    let targets: Vec<usize> = cand.use_targets.iter().map(|&i| both[i]).collect();
    let (values, fit_text) = if cand.parameters.is_empty() {
        (vec![], "-".to_string())
    } else {
        let report = fit(&FitProblem {
            experiment: exp,
            base_model: base,
            base_robot: None,
            parameters: &cand.parameters,
            targets: &targets,
            tolerance: TOLERANCE,
            max_iterations: MAX_ITERATIONS,
        })
        .map_err(|e| e.to_string())?;
        let params = report
            .parameters
            .iter()
            .map(|p| format!("{} {:.3}", p.name, p.value))
            .collect::<Vec<_>>()
            .join(", ");
        let res = report
            .residuals
            .iter()
            .map(|r| format!("{:+.2}", r.residual))
            .collect::<Vec<_>>()
            .join("/");
        let text = format!(
            "{params}; r = {res}{}",
            if report.reached { "" } else { " (not reached)" }
        );
        (report.values(), text)
    };
    let mut e = exp.clone();
    e.model = apply_parameters(base, &cand.parameters, &values);
    let results = runner::run_inverse(&e, |_, _| {}).map_err(|e| e.to_string())?;
    let actions = runner::summarize_actions(&e, &results);
    let checks = runner::evaluate_checks(&e, &results, &actions);
    let mut cells = Vec::new();
    for (i, _) in e.checkpoints.iter().enumerate() {
        let s = &results.samples[results.checkpoint_samples[i]];
        let (fl, _) = s.peak_leg();
        let (fm, k) = s.peak_muscle();
        cells.push(format!("{fl:.0}"));
        cells.push(format!("{fm:.0} {}", short(&e.model.muscles[k].name)));
    }
    let dominant = [1usize, 2, 3]
        .iter()
        .map(|&a| short(&actions[a].peak_muscle))
        .collect::<Vec<_>>()
        .join("/");
    cells.push(dominant);
    let passed = checks.iter().filter(|c| c.passed).count();
    cells.push(format!("{passed}/{}", checks.len()));
    Ok(Row {
        set: "",
        calibration: cand.label,
        fit: fit_text,
        cells,
    })
}

fn short(name: &str) -> String {
    name.trim_end_matches("_r").to_string()
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [exp_path, model_path, out_dir] = args.as_slice() else {
        eprintln!("usage: muscle_set_study EXPERIMENT.yaml MODEL-12.yaml OUT_DIR");
        return ExitCode::from(2);
    };
    match run(exp_path, model_path, out_dir) {
        Ok(path) => {
            println!("wrote {}", path.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

fn run(exp_path: &str, model_path: &str, out_dir: &str) -> Result<PathBuf, String> {
    let exp = load_experiment(exp_path.as_ref()).map_err(|e| e.to_string())?;
    let all = load_model(model_path.as_ref()).map_err(|e| e.to_string())?;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Muscle-set and calibration study\n\n\
         Generated by `cargo run --release --example muscle_set_study -- {exp_path} {model_path} {out_dir}`.\n\
         Robot, path, checkpoints and checks: `{exp_path}`; muscles: subsets of `{model_path}`.\n\
         Calibrations are fitted with `reductio calibrate`'s optimizer to the experiment's targets\n\
         (r = residuals (model - paper)/paper of the targets used: rod 600 N and/or muscle 230 N at 20 mm).\n\
         Columns: peak rod force (N) and peak muscle force (N, carrier) at each checkpoint; the muscle\n\
         carrying the largest force in actions 2/3/4 (paper: bifemlh in all three); declared checks passed.\n"
    );
    let _ = writeln!(md, "## Candidate sets\n");
    for s in &SETS {
        let _ = writeln!(
            md,
            "- **{}** ({} muscles): {}.",
            s.label,
            s.muscles.len(),
            s.rationale
        );
    }
    let mut head = vec!["set".to_string(), "calibration".into(), "fit".into()];
    for cp in &exp.checkpoints {
        head.push(format!("rod {}", cp.name));
        head.push(format!("muscle {}", cp.name));
    }
    head.push("largest in actions 2/3/4".into());
    head.push("checks passed".into());
    let _ = writeln!(md, "\n## Results\n");
    let _ = writeln!(md, "| {} |", head.join(" | "));
    let _ = writeln!(md, "|{}", "---|".repeat(head.len()));
    for set in &SETS {
        let base = subset(&all, set)?;
        for cand in candidates() {
            let mut row = study_one(&exp, &base, &cand)?;
            row.set = set.label;
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} |",
                row.set,
                row.calibration,
                row.fit,
                row.cells.join(" | ")
            );
            eprintln!("{} / {}: done", row.set, row.calibration);
        }
    }
    std::fs::create_dir_all(out_dir).map_err(|e| format!("{out_dir}: {e}"))?;
    let path = PathBuf::from(out_dir).join("muscle-set-study.md");
    std::fs::write(&path, md).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(path)
}
