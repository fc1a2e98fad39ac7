//! Exact local sensitivities (`src/sensitivity/`) against central differences, on the paper
//! experiment (Zajac's law, rigid tendon) and with the algebraic fibre state of
//! `elastic-tendon`; the laws' own parameters (`law.KEY`); exact zeros; ties; refusals.
//!
//! Agreement: the central difference with step `h` has truncation `h² f‴/6` (below 1e-7 of the
//! derivative for the steps chosen, see `FACTOR_STEP`) and round-off about `1e-15 · peak / h`
//! (inverse dynamics carries ~1e-15 relative error per sample); the bound used is
//! `1e-6 |D| + 1e-13 · peak / h`, a decade above both.

mod common;

use reductio::config::experiment::Experiment;
use reductio::error::Error;
use reductio::muscle::kelvin_voigt::{KelvinVoigtParameters, ZajacKelvinVoigt};
use reductio::muscle::{MuscleInput, MuscleLaw, MuscleParameters};
use reductio::sensitivity::{self, Direction, Force, Parameter, Scope, Table};
use reductio::variability::study::load_study;
use std::path::Path;

fn paper() -> Experiment {
    Experiment::load("experiments/paper-table1.yaml").expect("paper experiment loads")
}

fn assert_agrees(table: &Table, steps: &[f64]) -> f64 {
    common::assert_table_agrees(table, steps, 1e-6, 1e-13)
}

/// Every study parameter of the population study (per-muscle L_ts, L0, F0; fixation offsets;
/// body mass) at both checkpoints, then the per-action peaks for two of them.
#[test]
fn study_derivatives_match_central_differences_on_the_paper_experiment() {
    let study = load_study(Path::new(
        "experiments/studies/paper-table1-population.yaml",
    ))
    .expect("study loads");
    let params = sensitivity::study_parameters(&study).unwrap();
    assert_eq!(params.len(), 27);
    let steps: Vec<f64> = params.iter().map(|p| p.step).collect();
    let table = sensitivity::table(&study.experiment, &params, false).expect("table");
    assert_eq!(table.peaks.len(), 4, "rod and muscle at two checkpoints");
    assert_agrees(&table, &steps);
    // The muscle peaks do not depend on the moving body: exactly zero, not round-off.
    let mass = params.iter().position(|p| p.label == "mass").expect("mass");
    for (q, peak) in table.peaks.iter().enumerate() {
        if peak.force == Force::Muscle {
            assert_eq!(table.cells[q][mass].derivative, Some(0.0));
        } else {
            assert_ne!(table.cells[q][mass].derivative, Some(0.0));
        }
    }
    // The muscle peak is the short head's: another muscle's F0 leaves it exactly unchanged.
    let f0_long = params
        .iter()
        .position(|p| p.label == "f0[bflh_r]")
        .expect("f0[bflh_r]");
    for (q, peak) in table.peaks.iter().enumerate() {
        if peak.force == Force::Muscle {
            assert_eq!(table.carriers[q].0, "bfsh_r");
            assert_eq!(table.cells[q][f0_long].derivative, Some(0.0));
        }
    }
    // Per-action peaks (a full run per perturbation): L_ts of the short head, fixation y.
    let some: Vec<Parameter> = sensitivity::study_parameters(&study)
        .unwrap()
        .into_iter()
        .filter(|p| p.label == "lts[bfsh_r]" || p.label == "fixation-y")
        .collect();
    let steps: Vec<f64> = some.iter().map(|p| p.step).collect();
    let table = sensitivity::table(&study.experiment, &some, true).expect("table");
    assert_eq!(
        table.peaks.len(),
        4 + 2 * study.experiment.path.actions.len()
    );
    assert!(table
        .peaks
        .iter()
        .any(|p| matches!(p.scope, Scope::Action(_)) && !p.ties.is_empty()));
    assert_agrees(&table, &steps);
}

/// Fixation offsets on a wrapped model (the 13-muscle Rajagopal experiment, 10 muscles wrap
/// on cylinders on A): the exact derivatives (the path at the shifted pose, dual numbers through
/// the wrap) against central differences of whole runs with the A side moved, at both
/// checkpoints and per action.
#[test]
fn fixation_derivatives_on_a_wrapped_model_match_central_differences() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("fixation.yaml");
    let exp = std::fs::canonicalize("experiments/paper-table1-wrapped-13.yaml").unwrap();
    std::fs::write(
        &file,
        format!(
            "experiment: {}\nseed: 1\nparameters:\n{}",
            exp.display(),
            ["x", "y", "z"]
                .map(|a| format!(
                    "  - {{name: fixation-{a}, parameter: fixation_{a}, offset: {{uniform: {{min: -2, max: 2}}}}}}\n"
                ))
                .concat()
        ),
    )
    .unwrap();
    let study = load_study(&file).expect("study loads");
    assert!(study
        .experiment
        .model
        .muscles
        .iter()
        .any(|m| m.name == "bfsh_r" && m.wrapped_path.is_some()));
    let params = sensitivity::study_parameters(&study).unwrap();
    assert_eq!(params.len(), 3);
    let steps: Vec<f64> = params.iter().map(|p| p.step).collect();
    let table = sensitivity::table(&study.experiment, &params, true).expect("table");
    let worst = assert_agrees(&table, &steps);
    // The muscle peak is the short head's, which wraps: its fixation derivatives go through
    // the cylinder, and they are not zero.
    for (q, peak) in table.peaks.iter().enumerate() {
        if peak.force == Force::Muscle && matches!(peak.scope, Scope::Checkpoint(_)) {
            assert_eq!(table.carriers[q].0, "bfsh_r");
            assert!(table.cells[q].iter().all(|c| c.derivative != Some(0.0)));
        }
    }
    eprintln!("fixation on the wrapped model: worst relative difference {worst:e}");
}

/// A direction scaling one constant of every muscle (index 0..4 of `[F0, L0, L_ts, α0]`).
fn constant_group(exp: &Experiment, j: usize, label: &str) -> Parameter<'static> {
    let mut dir = Direction::zero(exp);
    let base = exp.clone();
    for (m, d) in exp.model.muscles.iter().zip(&mut dir.muscles) {
        let c = &m.parameters;
        d.constants[j] = [
            c.max_isometric_force_n,
            c.optimal_fibre_length_m,
            c.tendon_slack_length_m,
            c.pennation_angle_rad,
        ][j];
    }
    Parameter {
        label: label.into(),
        what: label.into(),
        unit: "1".into(),
        nominal: 1.0,
        factor: true,
        step: sensitivity::FACTOR_STEP,
        direction: dir,
        perturbed: Box::new(move |h| {
            let mut e = base.clone();
            for m in &mut e.model.muscles {
                let c = &mut m.parameters;
                let x = [
                    &mut c.max_isometric_force_n,
                    &mut c.optimal_fibre_length_m,
                    &mut c.tendon_slack_length_m,
                    &mut c.pennation_angle_rad,
                ];
                *x.into_iter().nth(j).expect("four constants") *= 1.0 + h;
            }
            Ok(e)
        }),
    }
}

/// The algebraic fibre state of `elastic-tendon`: the derivative goes through its equilibrium
/// by the implicit-function theorem.
#[test]
fn elastic_tendon_derivatives_match_central_differences() {
    let mut exp = paper();
    let law = reductio::muscle::registry::find("elastic-tendon").expect("registered");
    for m in &mut exp.model.muscles {
        m.law = reductio::config::model::ResolvedLaw {
            law,
            values: vec![0.04],
        };
    }
    let params: Vec<Parameter> = ["F0", "L0", "L_ts", "pennation"]
        .iter()
        .enumerate()
        .map(|(j, l)| constant_group(&exp, j, l))
        .collect();
    let table = sensitivity::table(&exp, &params, false).expect("table");
    // The tendon stretches: the peaks differ from the rigid tendon's.
    let rigid = sensitivity::table(&paper(), &params[..1], false).expect("rigid");
    assert_ne!(table.peaks[1].value, rigid.peaks[1].value);
    assert_agrees(&table, &[sensitivity::FACTOR_STEP; 4]);
}

/// Every registered law without differential states (their constant partials hand-written or
/// by dual numbers) on every muscle of the paper experiment: exact sensitivities against
/// central differences.
#[test]
fn every_inverse_law_gives_exact_sensitivities() {
    let mut tested = Vec::new();
    for law in reductio::muscle::registry::LAWS {
        let defaults: Vec<f64> = law.parameters.iter().map(|p| p.default).collect();
        let probe = (law.build)(&defaults, paper().model.muscles[0].parameters);
        if probe
            .states()
            .iter()
            .any(|s| s.kind == reductio::muscle::StateKind::Differential)
        {
            continue;
        }
        let mut exp = paper();
        for m in &mut exp.model.muscles {
            m.law = reductio::config::model::ResolvedLaw {
                law,
                values: defaults.clone(),
            };
        }
        let params: Vec<Parameter> = ["F0", "L0", "L_ts", "pennation"]
            .iter()
            .enumerate()
            .map(|(j, l)| constant_group(&exp, j, l))
            .collect();
        let table = sensitivity::table(&exp, &params, false)
            .unwrap_or_else(|e| panic!("{}: {e}", law.name));
        assert!(table.peaks[1].value > 10.0, "{}: loaded", law.name);
        assert_agrees(&table, &[sensitivity::FACTOR_STEP; 4]);
        tested.push(law.name);
    }
    assert!(tested.contains(&"thelen2003-passive"), "{tested:?}");
}

/// Two muscles with equal tensions: the muscle peak ties. Along a direction that moves only one
/// of them the one-sided derivatives differ (flagged, no number); along one that moves both
/// equally the peak is differentiable.
#[test]
fn a_tie_is_flagged() {
    let mut exp = paper();
    let k = exp.model.muscle_index("bfsh_r").expect("bfsh_r");
    let mut twin = exp.model.muscles[k].clone();
    twin.name = "bfsh_twin".into();
    exp.model.muscles.push(twin);
    let one = {
        let mut dir = Direction::zero(&exp);
        dir.muscles[k].constants[0] = 1.0;
        dir
    };
    let both = {
        let mut dir = one.clone();
        let n = dir.muscles.len();
        dir.muscles[n - 1].constants[0] = 1.0;
        dir
    };
    let param = |label: &str, direction: Direction| Parameter {
        label: label.into(),
        what: label.into(),
        unit: "N".into(),
        nominal: 0.0,
        factor: false,
        step: sensitivity::OFFSET_STEP,
        direction,
        perturbed: Box::new(|_| Err("not needed".into())),
    };
    let table =
        sensitivity::table(&exp, &[param("one", one), param("both", both)], false).expect("table");
    for (q, peak) in table.peaks.iter().enumerate() {
        if peak.force == Force::Muscle {
            assert!(!peak.ties.is_empty());
            assert!(table.cells[q][0].tie);
            assert_eq!(table.cells[q][0].derivative, None);
            assert!(!table.cells[q][1].tie);
            let d = table.cells[q][1].derivative.expect("differentiable");
            // f = F0 f̃(...) cos α: ∂f/∂F0 = f/F0.
            let f0 = exp.model.muscles[k].parameters.max_isometric_force_n;
            assert!((d - peak.value / f0).abs() <= 1e-12 * d.abs(), "{d}");
            assert!(table.csv().contains(",tie,"));
            assert!(table.markdown("t", "c").contains("| one | N | TIE |"));
        } else {
            assert!(table.cells[q][0].derivative.is_some());
        }
    }
}

#[test]
fn forward_experiments_and_wrapped_load_points_are_refused() {
    let fwd = Experiment::load("experiments/forward-prescribed.yaml").expect("loads");
    let err = sensitivity::table(&fwd, &[], false).expect_err("refused");
    assert!(
        matches!(err, Error::Usage(_)) && err.exit_code() == 2,
        "{err}"
    );
    assert!(
        err.to_string().contains("through inverse dynamics"),
        "{err}"
    );

    let wrapped = Experiment::load("experiments/paper-table1-wrapped.yaml").expect("loads");
    let k = wrapped
        .model
        .muscles
        .iter()
        .position(|m| m.wrapped_path.is_some())
        .expect("a wrapped muscle");
    let mut dir = Direction::zero(&wrapped);
    dir.muscles[k].distal[1] = 1e-3;
    let p = Parameter {
        label: "distal_y".into(),
        what: String::new(),
        unit: "mm".into(),
        nominal: 0.0,
        factor: false,
        step: sensitivity::OFFSET_STEP,
        direction: dir,
        perturbed: Box::new(|_| Err("refused first".into())),
    };
    let err = sensitivity::table(&wrapped, &[p], false).expect_err("refused");
    assert_eq!(err.exit_code(), 2);
    assert!(err.to_string().contains("'distal_y'") && err.to_string().contains("wraps"));
}

/// The laws' own constant partials against central differences of their tensions, and their
/// dual-number formulas against the `f64` ones.
#[test]
fn law_constant_partials_match_central_differences() {
    let params = MuscleParameters {
        max_isometric_force_n: 557.0,
        optimal_fibre_length_m: 0.11,
        tendon_slack_length_m: 0.1,
        pennation_angle_rad: 0.2,
    };
    let build = |p: MuscleParameters| -> Vec<Box<dyn MuscleLaw>> {
        vec![
            Box::new(reductio::muscle::zajac::ZajacPassive::new(p)),
            Box::new(ZajacKelvinVoigt::new(p, KelvinVoigtParameters::default())),
        ]
    };
    let input = MuscleInput::passive(0.24, 0.03);
    let nominal = build(params);
    for (l, law) in nominal.iter().enumerate() {
        let partials = law.constant_partials(&input, &[]).expect("exact partials");
        let f = law.evaluate(&input, &[]).tension;
        assert!(f > 10.0, "taut: {f}");
        for j in 0..4 {
            let at = |s: f64| {
                let mut p = params;
                let c = [
                    &mut p.max_isometric_force_n,
                    &mut p.optimal_fibre_length_m,
                    &mut p.tendon_slack_length_m,
                    &mut p.pennation_angle_rad,
                ];
                let c = c.into_iter().nth(j).expect("four");
                let h = 1e-6 * *c;
                *c += s * h;
                (build(p)[l].evaluate(&input, &[]).tension, h)
            };
            let ((fp, h), (fm, _)) = (at(1.0), at(-1.0));
            let fd = (fp - fm) / (2.0 * h);
            let d = partials.tension[j];
            assert!(
                (d - fd).abs() <= 1e-6 * d.abs() + 1e-13 * f / h,
                "{} constant {j}: {d} vs {fd}",
                law.kind()
            );
        }
    }
    let (tension, _) = reductio::muscle::zajac::tension_in(
        &[
            params.max_isometric_force_n,
            params.optimal_fibre_length_m,
            params.tendon_slack_length_m,
            params.pennation_angle_rad,
        ],
        input.length,
    );
    let zajac = reductio::muscle::zajac::ZajacPassive::new(params);
    let f64_tension = zajac.tension_and_slope(input.length).0;
    assert!((tension - f64_tension).abs() <= 1e-14 * f64_tension);
}

/// Robot joints of a study (a base joint per leg, a platform joint shared, both radii as
/// factors): the exact derivatives through the dual-number joints of Eq. 9 against central
/// differences of whole runs with the joints moved through the study's `patient`, at both
/// checkpoints; the muscle peaks do not depend on the robot: exactly zero.
#[test]
fn robot_joint_derivatives_match_central_differences() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("joints.yaml");
    std::fs::write(
        &file,
        format!(
            "experiment: {}\nseed: 1\nparameters:\n\
             \x20 - {{name: by, parameter: base_joint_y, joints: [1, 4], draw: per-joint, offset: {{normal: {{mean: 0, sd: 1}}}}}}\n\
             \x20 - {{name: px, parameter: platform_joint_x, offset: {{normal: {{mean: 0, sd: 1}}}}}}\n\
             \x20 - {{name: br, parameter: base_radius, factor: {{uniform: {{min: 0.9, max: 1.1}}}}}}\n\
             \x20 - {{name: pr, parameter: platform_radius, joints: [2], factor: {{uniform: {{min: 0.9, max: 1.1}}}}}}\n",
            std::fs::canonicalize("experiments/paper-table1.yaml")
                .expect("paper")
                .display()
        ),
    )
    .expect("write study");
    let study = load_study(&file).expect("study loads");
    let params = sensitivity::study_parameters(&study).unwrap();
    assert_eq!(params.len(), 5);
    assert_eq!(params[1].label, "by[leg4]");
    let steps: Vec<f64> = params.iter().map(|p| p.step).collect();
    let table = sensitivity::table(&study.experiment, &params, false).expect("table");
    assert_agrees(&table, &steps);
    for (q, peak) in table.peaks.iter().enumerate() {
        for (p, c) in table.cells[q].iter().enumerate() {
            let d = c.derivative.expect("derivative");
            if peak.force == Force::Muscle {
                assert_eq!(d, 0.0, "{}", table.parameters[p].0);
            } else {
                assert!(d.abs() > 1e-6 * peak.value, "{}", table.parameters[p].0);
            }
        }
    }
}

/// A direction scaling law parameter `j` of every muscle (all on one law) by a factor.
fn law_group(exp: &Experiment, j: usize, label: &str) -> Parameter<'static> {
    let mut dir = Direction::zero(exp);
    let base = exp.clone();
    for (m, d) in exp.model.muscles.iter().zip(&mut dir.muscles) {
        d.law = smallvec::smallvec![0.0; m.law.values.len()];
        d.law[j] = m.law.values[j];
    }
    Parameter {
        label: label.into(),
        what: label.into(),
        unit: "1".into(),
        nominal: 1.0,
        factor: true,
        step: sensitivity::FACTOR_STEP,
        direction: dir,
        perturbed: Box::new(move |h| {
            let mut e = base.clone();
            for m in &mut e.model.muscles {
                m.law.values[j] *= 1.0 + h;
            }
            Ok(e)
        }),
    }
}

/// Every law parameter of every registered law without differential states (`kelvin-voigt`'s
/// damper, `elastic-tendon`'s tendon strain through the algebraic fibre equilibrium by the
/// implicit-function theorem, `thelen2003-passive`'s shape factor and fibre strain) on every
/// muscle of the paper experiment, at the checkpoints and over every action: the exact
/// derivatives (`∂f/∂θ`, `∂g/∂θ` by dual numbers) against central differences of whole runs,
/// and each parameter moves the muscle peaks.
#[test]
fn every_inverse_law_parameter_gives_exact_sensitivities() {
    let mut tested = Vec::new();
    for law in reductio::muscle::registry::LAWS {
        let defaults: Vec<f64> = law.parameters.iter().map(|p| p.default).collect();
        let probe = (law.build)(&defaults, paper().model.muscles[0].parameters);
        if defaults.is_empty()
            || probe
                .states()
                .iter()
                .any(|s| s.kind == reductio::muscle::StateKind::Differential)
        {
            continue;
        }
        let mut exp = paper();
        for m in &mut exp.model.muscles {
            m.law = reductio::config::model::ResolvedLaw {
                law,
                values: defaults.clone(),
            };
        }
        let params: Vec<Parameter> = law
            .parameters
            .iter()
            .enumerate()
            .map(|(j, q)| law_group(&exp, j, q.key))
            .collect();
        let table =
            sensitivity::table(&exp, &params, true).unwrap_or_else(|e| panic!("{}: {e}", law.name));
        let steps = vec![sensitivity::FACTOR_STEP; params.len()];
        let worst = common::assert_table_agrees(&table, &steps, 1e-6, 1e-13);
        eprintln!("{}: largest relative difference {worst:.1e}", law.name);
        for (p, q) in law.parameters.iter().enumerate() {
            let moves = table.peaks.iter().enumerate().any(|(k, peak)| {
                peak.force == Force::Muscle
                    && table.cells[k][p]
                        .derivative
                        .is_some_and(|d| d.abs() > 1e-6 * peak.value)
            });
            assert!(moves, "{}: {} moves no muscle peak", law.name, q.key);
        }
        tested.push(law.name);
    }
    assert_eq!(
        tested,
        ["kelvin-voigt", "elastic-tendon", "thelen2003-passive"],
        "{tested:?}"
    );
}

/// A study's law parameters (`law.KEY`: a shared factor on the damper of every muscle, and a
/// per-muscle offset for two muscles, in N s/m) map to directions in the laws' parameters and
/// agree with central differences of runs perturbed through the study's `patient`;
/// `reductio sensitivity` exits 0 and writes them.
#[test]
fn study_law_parameters_have_exact_derivatives() {
    let dir = tempfile::tempdir().expect("temp dir");
    let paper = std::fs::read_to_string("experiments/paper-table1.yaml").expect("paper");
    let models = std::fs::canonicalize("models").expect("models");
    let model =
        std::fs::read_to_string(models.join("femur-lower-middle-rajagopal-identified.yaml"))
            .expect("model")
            .replace(
                "law: zajac-passive",
                "law: {kelvin-voigt: {damping_n_s_per_m: 100}}",
            );
    std::fs::write(dir.path().join("kv-model.yaml"), model).expect("write");
    let exp = dir.path().join("kv.yaml");
    std::fs::write(
        &exp,
        paper
            .replace("../models/", &format!("{}/", models.display()))
            .replace(
                &format!(
                    "{}/femur-lower-middle-rajagopal-identified.yaml",
                    models.display()
                ),
                &dir.path().join("kv-model.yaml").display().to_string(),
            ),
    )
    .expect("write");
    let file = dir.path().join("law.yaml");
    std::fs::write(
        &file,
        format!(
            "experiment: {}\nseed: 1\nparameters:\n\
             \x20 - {{name: damping, parameter: law.damping_n_s_per_m, factor: {{uniform: {{min: 0.5, max: 2}}}}}}\n\
             \x20 - {{name: c, parameter: law.damping_n_s_per_m, muscles: [bfsh_r, bflh_r], draw: per-muscle, offset: {{uniform: {{min: -10, max: 10}}}}}}\n",
            exp.display()
        ),
    )
    .expect("write study");
    let study = load_study(&file).expect("study loads");
    let params = sensitivity::study_parameters(&study).expect("law parameters have directions");
    assert_eq!(params.len(), 3);
    let c = params
        .iter()
        .find(|p| p.label == "c[bfsh_r]")
        .expect("one scalar per muscle");
    assert_eq!((c.unit.as_str(), params[0].unit.as_str()), ("N s/m", "1"));
    // The offset steps relative to the nominal damping, 1e-6 of 100 N s/m.
    assert!((c.step - 1e-4).abs() < 1e-18, "{}", c.step);
    let steps: Vec<f64> = params.iter().map(|p| p.step).collect();
    let table = sensitivity::table(&study.experiment, &params, true).expect("table");
    assert_agrees(&table, &steps);
    // The shared factor moves the muscle peaks: d f / d ln c = c cos²α dL_mt/dt.
    assert!(table.peaks.iter().enumerate().any(|(q, peak)| {
        peak.force == Force::Muscle && table.cells[q][0].derivative.is_some_and(|d| d > 0.0)
    }));
    let out = dir.path().join("out");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_reductio"))
        .arg("sensitivity")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .output()
        .expect("runs");
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(0), "{stderr}");
    let csv = std::fs::read_to_string(out.join("sensitivity.csv")).expect("csv");
    assert!(csv.contains(",damping,1,exact,"), "{csv}");
    assert!(csv.contains(",c[bflh_r],N s/m,exact,"), "{csv}");
    let md = std::fs::read_to_string(out.join("sensitivity.md")).expect("markdown");
    assert!(md.contains("| c[bfsh_r] | N s/m |"), "{md}");
}
