//! `reductio calibrate` and `reductio report`: the fit recovers a parameter from targets the
//! model itself made, respects its bounds, rejects bad calibration sections with located errors,
//! and the commands write their files.

use reductio::calibration::{fit, residuals, FitProblem};
use reductio::config::calibration::{apply_parameters, Parameter, ParameterKind};
use reductio::config::experiment::{load_experiment_for_calibration, Check, Experiment};
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn paper() -> Experiment {
    load_experiment_for_calibration(&root().join("experiments/paper-table1-gait2392.yaml"))
        .expect("paper experiment loads")
}

fn contracture(min: f64, max: f64) -> Parameter {
    Parameter {
        name: "contracture".into(),
        kind: ParameterKind::RestLengthFactor,
        initial: 1.0,
        min,
        max,
        muscles: None,
    }
}

/// The paper experiment with its target checks' values replaced by the model's own values at
/// `true_values` of `params`.
fn synthetic(params: &[Parameter], true_values: &[f64], targets: &[usize]) -> Experiment {
    let mut exp = paper();
    let cal = exp.calibration.clone().expect("calibration section");
    let problem = FitProblem {
        experiment: &exp,
        base_model: &cal.base_model,
        base_robot: None,
        parameters: params,
        targets,
        tolerance: 1e-3,
        max_iterations: 400,
    };
    let measured: Vec<f64> = residuals(&problem, true_values)
        .expect("evaluate")
        .iter()
        .map(|r| r.measured_n)
        .collect();
    for (&k, m) in targets.iter().zip(measured) {
        match &mut exp.checks[k] {
            Check::PeakLegForce { target_n, .. } | Check::PeakMuscleForce { target_n, .. } => {
                *target_n = m
            }
            _ => panic!("target {k} is not a value check"),
        }
    }
    exp
}

fn value_check_indices(exp: &Experiment, at: &str) -> Vec<usize> {
    let cp = exp
        .checkpoints
        .iter()
        .position(|c| c.name == at)
        .expect("checkpoint");
    exp.checks
        .iter()
        .enumerate()
        .filter(|(_, c)| match c {
            Check::PeakLegForce { checkpoint, .. } | Check::PeakMuscleForce { checkpoint, .. } => {
                *checkpoint == cp
            }
            _ => false,
        })
        .map(|(i, _)| i)
        .collect()
}

/// The fit of `parameters` to the `targets` of a [`synthetic`] experiment, from its base model.
fn fit_synthetic(
    exp: &Experiment,
    parameters: &[Parameter],
    targets: &[usize],
    tolerance: f64,
    max_iterations: u64,
) -> reductio::calibration::FitReport {
    let cal = exp.calibration.as_ref().expect("calibration");
    fit(&FitProblem {
        experiment: exp,
        base_model: &cal.base_model,
        base_robot: None,
        parameters,
        targets,
        tolerance,
        max_iterations,
    })
    .expect("fit runs")
}

#[test]
fn the_fit_recovers_a_contracture_factor_from_its_own_forces() {
    let params = [contracture(0.7, 1.1)];
    let targets = value_check_indices(&paper(), "stretch-20mm")[1..].to_vec(); // muscle peak
    let exp = synthetic(&params, &[0.93], &targets);
    let report = fit_synthetic(&exp, &params, &targets, 1e-4, 400);
    assert!(report.reached, "{}", report.text());
    assert!(
        (report.parameters[0].value - 0.93).abs() < 1e-3,
        "{}",
        report.text()
    );
    assert!(report.evaluations > 2 && report.iterations >= 1);
}

#[test]
fn two_factors_are_recovered_from_two_targets() {
    let params = [
        contracture(0.7, 1.1),
        Parameter {
            name: "strength".into(),
            kind: ParameterKind::ForceFactor,
            initial: 1.0,
            min: 0.25,
            max: 8.0,
            muscles: None,
        },
    ];
    let targets = value_check_indices(&paper(), "stretch-20mm");
    assert_eq!(targets.len(), 2);
    let exp = synthetic(&params, &[0.95, 1.7], &targets);
    let report = fit_synthetic(&exp, &params, &targets, 1e-4, 1000);
    assert!(report.reached, "{}", report.text());
    assert!(
        (report.parameters[0].value - 0.95).abs() < 2e-3,
        "{}",
        report.text()
    );
    assert!(
        (report.parameters[1].value - 1.7).abs() < 2e-2,
        "{}",
        report.text()
    );
}

#[test]
fn bounds_hold_when_the_truth_lies_outside_them() {
    let params = [contracture(0.7, 1.1)];
    let targets = value_check_indices(&paper(), "stretch-20mm")[1..].to_vec();
    let exp = synthetic(&params, &[0.93], &targets);
    let bounded = [contracture(0.96, 1.1)];
    let report = fit_synthetic(&exp, &bounded, &targets, 1e-3, 200);
    let v = report.parameters[0].value;
    assert!((0.96..=1.1).contains(&v), "{v}");
    assert!(
        (v - 0.96).abs() < 1e-3,
        "the best bounded value is the bound, got {v}"
    );
    assert!(!report.reached);
}

#[test]
fn apply_parameters_touches_only_the_named_muscles() {
    let exp = paper();
    let base = &exp.calibration.as_ref().expect("calibration").base_model;
    let p = Parameter {
        muscles: Some(vec!["bifemsh_r".into()]),
        kind: ParameterKind::TendonSlackFactor,
        ..contracture(0.5, 2.0)
    };
    let m = apply_parameters(base, &[p], &[1.5]);
    for (a, b) in m.muscles.iter().zip(&base.muscles) {
        let expect = if a.name == "bifemsh_r" { 1.5 } else { 1.0 };
        let ratio = a.parameters.tendon_slack_length_m / b.parameters.tendon_slack_length_m;
        assert!((ratio - expect).abs() < 1e-12, "{}", a.name);
        assert_eq!(
            a.parameters.optimal_fibre_length_m,
            b.parameters.optimal_fibre_length_m
        );
    }
}

/// A temporary copy of the paper experiment and its files, the experiment edited by `edit`.
fn temp_case(edit: impl Fn(String) -> String) -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("temp dir");
    for sub in ["models", "experiments"] {
        std::fs::create_dir_all(dir.path().join(sub)).expect("mkdir");
    }
    for rel in [
        "models/hexapod-default.yaml",
        "models/femur-lower-middle-8b.yaml",
        "experiments/paper-table1-gait2392.yaml",
    ] {
        let text = std::fs::read_to_string(root().join(rel)).expect("read");
        let text = if rel.starts_with("experiments") {
            edit(text)
        } else {
            text
        };
        std::fs::write(dir.path().join(rel), text).expect("write");
    }
    dir
}

fn reductio(args: &[&Path]) -> (i32, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_reductio"))
        .args(args)
        .output()
        .expect("run reductio");
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn calibrate_case(edit: impl Fn(String) -> String) -> (i32, String, String, tempfile::TempDir) {
    let dir = temp_case(edit);
    let exp = dir.path().join("experiments/paper-table1-gait2392.yaml");
    let out = dir.path().join("out");
    let (code, stdout, stderr) =
        reductio(&[Path::new("calibrate"), &exp, Path::new("--out"), &out]);
    (code, stdout, stderr, dir)
}

#[test]
fn calibrate_writes_a_model_that_reproduces_its_target() {
    let (code, stdout, stderr, dir) = calibrate_case(|t| t);
    assert_eq!(code, 0, "{stdout}{stderr}");
    assert!(stdout.contains("tolerance reached"), "{stdout}");
    let model = dir
        .path()
        .join("models/femur-lower-middle-8b-calibrated.yaml");
    let text = std::fs::read_to_string(&model).expect("calibrated model written");
    assert!(
        text.starts_with("# GENERATED by `reductio calibrate"),
        "{text}"
    );
    let json = std::fs::read_to_string(dir.path().join("out/calibration.json")).expect("json");
    let v: serde_json::Value = serde_json::from_str(&json).expect("valid json");
    assert_eq!(v["reached"], true);
    assert!(v["evaluations"].as_u64().unwrap_or(0) > 0);
    // The experiment now runs on the written model: the target check's value is 230 N.
    let exp = dir.path().join("experiments/paper-table1-gait2392.yaml");
    let (_, run_out, run_err) = reductio(&[
        Path::new("run"),
        &exp,
        Path::new("--out"),
        &dir.path().join("run"),
    ]);
    assert!(
        run_out.contains("peak muscle force 230.0 N"),
        "{run_out}{run_err}"
    );
}

#[test]
fn calibrate_exits_1_when_the_tolerance_cannot_be_reached() {
    let (code, stdout, stderr, _dir) = calibrate_case(|t| {
        t.replace("min: 0.7, max: 1.1}", "min: 1.05, max: 1.1}")
            .replace("initial: 1.0, min", "initial: 1.05, min")
    });
    assert_eq!(code, 1, "{stdout}{stderr}");
    assert!(stdout.contains("NOT reached"), "{stdout}");
}

fn assert_located(edit: impl Fn(String) -> String, needles: &[&str]) {
    let (code, stdout, stderr, dir) = calibrate_case(edit);
    assert_eq!(code, 2, "{stdout}{stderr}");
    for n in needles {
        assert!(stderr.contains(n), "missing {n:?} in {stderr}");
    }
    assert!(
        !dir.path()
            .join("models/femur-lower-middle-8b-calibrated.yaml")
            .exists(),
        "no model is written on invalid input"
    );
}

#[test]
fn an_unknown_muscle_is_a_located_error() {
    assert_located(
        |t| t.replace("max: 1.1}", "max: 1.1, muscles: [quadriceps]}"),
        &[
            "paper-table1-gait2392.yaml:",
            "calibration.parameters[0].muscles",
            "quadriceps",
        ],
    );
}

#[test]
fn a_start_outside_the_bounds_is_a_located_error() {
    assert_located(
        |t| t.replace("initial: 1.0, min: 0.7", "initial: 1.5, min: 0.7"),
        &["calibration.parameters[0].initial", "[0.7, 1.1]"],
    );
}

#[test]
fn an_unknown_kind_is_a_located_error() {
    assert_located(
        |t| t.replace("kind: rest-length-factor", "kind: stiffness-factor"),
        &["paper-table1-gait2392.yaml:", "stiffness-factor"],
    );
}

#[test]
fn a_target_must_be_a_value_check() {
    assert_located(
        |t| {
            t.replace(
                "    - \"peak muscle force at 20 mm (paper: about 230 N, biceps femoris short head)\"\n  tolerance",
                "    - \"biceps femoris long head largest during the translation and rotation actions\"\n  tolerance",
            )
        },
        &[
            "calibration.targets[0]",
            "peak-leg-force or peak-muscle-force",
        ],
    );
}

#[test]
fn an_experiment_without_a_calibration_section_is_invalid_input() {
    assert_located(
        |t| {
            t[..t.find("calibration:\n").expect("section")].replace(
                "femur-lower-middle-8b-calibrated.yaml",
                "femur-lower-middle-8b.yaml",
            )
        },
        &["calibration", "no calibration section"],
    );
}

#[test]
fn report_writes_the_readme_with_its_tables() {
    let dir = temp_case(|t| t);
    let exp = dir.path().join("experiments/paper-table1-gait2392.yaml");
    let (code, _, stderr, _) = {
        let (c, o, e) = reductio(&[
            Path::new("calibrate"),
            &exp,
            Path::new("--out"),
            &dir.path().join("out"),
        ]);
        (c, o, e, ())
    };
    assert_eq!(code, 0, "{stderr}");
    let paper = dir.path().join("paper");
    let (code, stdout, stderr) = reductio(&[Path::new("report"), &exp, Path::new("--out"), &paper]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    let md = std::fs::read_to_string(paper.join("README.md")).expect("README.md");
    for section in [
        "## Model and assumptions",
        "## Departures from the paper",
        "## Reported against reproduced",
        "## Measured loads from the literature",
        "## Local sensitivity (exact derivatives)",
        "## Figures 4-7",
        "contracture (rest-length-factor",
    ] {
        assert!(md.contains(section), "missing {section}");
    }
    assert!(paper.join("run/timeseries.csv").is_file());
}

/// A temporary copy of the identified paper experiment (robot and model calibration), edited.
fn identified_case(edit: impl Fn(String) -> String) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().expect("temp dir");
    for sub in ["models", "experiments"] {
        std::fs::create_dir_all(dir.path().join(sub)).expect("mkdir");
    }
    for rel in [
        "models/hexapod-support-arm.yaml",
        "models/femur-lower-middle-rajagopal-straight.yaml",
        "experiments/paper-table1.yaml",
    ] {
        let text = std::fs::read_to_string(root().join(rel)).expect("read");
        let text = if rel.starts_with("experiments") {
            edit(text)
        } else {
            text
        };
        std::fs::write(dir.path().join(rel), text).expect("write");
    }
    let exp = dir.path().join("experiments/paper-table1.yaml");
    (dir, exp)
}

#[test]
fn the_fitted_robot_must_not_go_over_an_input_or_the_fitted_model() {
    for (to, needle) in [
        ("paper-table1.yaml", "input of this experiment"),
        (
            "../models/hexapod-support-arm.yaml",
            "other than the base robot",
        ),
        (
            "../models/femur-lower-middle-rajagopal-straight.yaml",
            "input of this experiment",
        ),
        (
            "../models/femur-lower-middle-rajagopal-identified.yaml",
            "other than the base robot and the fitted model",
        ),
    ] {
        let (dir, exp) = identified_case(|t| {
            t.replace(
                "writes_robot: ../models/hexapod-support-arm-identified.yaml",
                &format!("writes_robot: {to}"),
            )
        });
        let before = std::fs::read(&exp).expect("read");
        let out = dir.path().join("out");
        let (code, stdout, stderr) =
            reductio(&[Path::new("calibrate"), &exp, Path::new("--out"), &out]);
        assert_eq!(code, 2, "writes_robot {to}: {stdout}{stderr}");
        assert!(
            stderr.contains("calibration.writes_robot") && stderr.contains(needle),
            "writes_robot {to}: {stderr}"
        );
        assert_eq!(std::fs::read(&exp).expect("read"), before);
        assert!(!out.exists(), "nothing written on invalid input");
        assert!(!dir
            .path()
            .join("models/femur-lower-middle-rajagopal-identified.yaml")
            .exists());
    }
}

#[test]
fn report_puts_each_variant_in_a_row_and_marks_only_its_own_fits() {
    let dir = temp_case(|t| t);
    let exp = dir.path().join("experiments/paper-table1-gait2392.yaml");
    let (code, _, stderr) = reductio(&[
        Path::new("calibrate"),
        &exp,
        Path::new("--out"),
        &dir.path().join("out"),
    ]);
    assert_eq!(code, 0, "{stderr}");
    // The variant: the same path and checks on the uncalibrated model, nothing fitted.
    let text = std::fs::read_to_string(&exp).expect("read");
    let head = text.split("\ncalibration:").next().expect("text");
    let variant_text = head
        .replace("name: paper-table1-gait2392", "name: uncalibrated")
        .replace(
            "../models/femur-lower-middle-8b-calibrated.yaml",
            "../models/femur-lower-middle-8b.yaml",
        );
    let variant = dir.path().join("experiments/uncalibrated.yaml");
    std::fs::write(&variant, variant_text).expect("write");
    let paper = dir.path().join("paper");
    let (code, stdout, stderr) = reductio(&[
        Path::new("report"),
        &exp,
        Path::new("--out"),
        &paper,
        Path::new("--variant"),
        &variant,
    ]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    let md = std::fs::read_to_string(paper.join("README.md")).expect("README.md");
    let row = |name: &str| -> String {
        md.lines()
            .find(|l| l.starts_with(&format!("| `{name}` |")))
            .unwrap_or_else(|| panic!("no row for {name} in\n{md}"))
            .to_string()
    };
    let fitted = row("paper-table1-gait2392");
    let uncalibrated = row("uncalibrated");
    assert!(fitted.contains("1: contracture = 0.9504"), "{fitted}");
    assert_eq!(fitted.matches("[fitted]").count(), 1, "{fitted}");
    assert!(uncalibrated.contains("| 0 |"), "{uncalibrated}");
    assert!(!uncalibrated.contains("[fitted]"), "{uncalibrated}");
    // Six check columns plus the passed count, in both rows.
    for r in [&fitted, &uncalibrated] {
        assert_eq!(
            r.matches("PASS").count() + r.matches("FAIL").count(),
            6,
            "{r}"
        );
        assert!(r.contains(" of 6 |"), "{r}");
    }
    assert!(md.contains("every variant declares the same ones"), "{md}");
    assert!(
        md.contains("\n1. peak rod force at 10 mm of stretch"),
        "{md}"
    );
    // The variant runs on the same robot file: no second set-up figure.
    assert!(!paper.join("setup-uncalibrated.png").exists());
    assert!(paper.join("run-uncalibrated/summary.json").is_file());
}
