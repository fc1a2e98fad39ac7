//! Exact local sensitivities of forward runs (`src/sensitivity/forward.rs`: diffsol's forward
//! sensitivity equations through the DAE solve) against central differences of whole forward
//! runs, on short forward experiments: prescribed legs with Zajac's rigid-tendon law and with
//! the algebraic fibre state of `elastic-tendon`, and a leg servo (the pose itself then depends
//! on the parameters), for muscle constants, the laws' own parameters, the body mass, load
//! points, the fixation and the robot's joints; refusals with exit 2.
//!
//! Agreement: both sides carry the solver's error. The derivative is the exact derivative of the
//! DAE solution up to an error of the order of the solver's `rtol` relative to the
//! sensitivities (they are in the local error test); the central difference with step `h`
//! carries the forward runs' error (solved at 1/100 of the experiment's tolerances) divided by
//! `h`, plus its truncation `h² f‴/6`: about 2.5e-6 of the derivative for `L_ts` at `h = 1e-4`
//! (an elasticity of about 46, `h² f‴ / 6 f′ ≈ (46 h)² / 6`), which dominates the measured
//! differences (at most 2.5e-6 relative where the derivative is not near zero). The bound used
//! is `1e-5 |D| + 1e-10 · peak / h` (the second term for derivatives near zero, whose central
//! difference is the runs' noise over `2h`).

mod common;

use reductio::dae::Method;
use reductio::sensitivity::{self, forward, Force, Table};
use reductio::variability::study::load_sensitivity_study;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A short forward experiment in `dir` (2 mm stretch at 5 mm/s, then 1 deg rotation; checkpoints
/// at 1 and 2 mm) on `model` (a file under `models/`) with `drive`.
fn experiment(dir: &Path, model: &str, drive: &str) -> PathBuf {
    let path = dir.join("experiment.yaml");
    let text = format!(
        r#"name: forward-sensitivity
description: test
robot: {robot}
model: {model}
analysis: forward
gravity_m_s2: [0, 0, -9.81]
start_pose: {{translation_mm: [0, 0, 0], rotation_deg: [0, 0, 0]}}
pivot_in_platform_mm: [0, 0, 0]
sample_rate_hz: 20
profile: {{trapezoidal: {{accel_time_s: 0.5}}}}
actions:
  - translate: {{label: stretch, axis: [-1, 0, 0], amount_mm: 2, speed_mm_s: 5}}
  - rotate: {{label: rotate, axis: [0, 0, 1], amount_deg: 1, speed_deg_s: 4}}
checkpoints:
  - {{name: stretch-1mm, action: 1, progress: 1}}
  - {{name: stretch-2mm, action: 1, progress: 2}}
forward:
  drive: {drive}
  solver: {{kind: bdf, rtol: 1.0e-8, atol: 1.0e-10}}
"#,
        robot = root().join("models/hexapod-default.yaml").display(),
        model = root().join("models").join(model).display(),
    );
    std::fs::write(&path, text).expect("write experiment");
    path
}

/// `reductio COMMAND INPUT --out OUT`.
fn reductio(command: &str, input: &Path, out: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_reductio"))
        .arg(command)
        .arg(input)
        .arg("--out")
        .arg(out)
        .output()
        .expect("runs")
}

/// `reductio sensitivity STUDY --out OUT`, which must exit 0; its `sensitivity.md`.
fn sensitivity_table(study: &Path, out: &Path) -> String {
    let run = reductio("sensitivity", study, out);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    std::fs::read_to_string(out.join("sensitivity.md")).expect("markdown")
}

/// A study file in `dir` on `experiment` with `parameters` (YAML list entries).
fn study(dir: &Path, experiment: &Path, parameters: &[&str]) -> PathBuf {
    let path = dir.join("study.yaml");
    let mut text = format!(
        "name: forward-sensitivity\nexperiment: {}\nseed: 1\nparameters:\n",
        experiment.display()
    );
    for p in parameters {
        text.push_str(&format!("  - {p}\n"));
    }
    std::fs::write(&path, text).expect("write study");
    path
}

/// F0, L0 and L_ts of the tensor fasciae latae (the muscle peak's carrier on this short
/// stretch), every L_ts (shared), and the body mass (an offset).
const PARAMETERS: [&str; 5] = [
    "{name: f0-tfl, parameter: max_isometric_force, muscles: [tfl_r], factor: {uniform: {min: 0.9, max: 1.1}}}",
    "{name: l0-tfl, parameter: optimal_fibre_length, muscles: [tfl_r], factor: {uniform: {min: 0.9, max: 1.1}}}",
    "{name: lts-tfl, parameter: tendon_slack_length, muscles: [tfl_r], factor: {uniform: {min: 0.99, max: 1.01}}}",
    "{name: lts, parameter: tendon_slack_length, factor: {uniform: {min: 0.99, max: 1.01}}}",
    "{name: mass, parameter: body_mass, offset: {uniform: {min: -1, max: 1}}}",
];

fn assert_agrees(table: &Table, steps: &[f64]) -> f64 {
    common::assert_table_agrees(table, steps, 1e-5, 1e-10)
}

/// Load points (offsets in mm): the fixation along y and z (every distal point moves), the
/// tensor fasciae latae's distal point along x (the bone axis) and the short head's proximal point along x.
const POINT_PARAMETERS: [&str; 4] = [
    "{name: fixation-y, parameter: fixation_y, offset: {uniform: {min: -5, max: 5}}}",
    "{name: fixation-z, parameter: fixation_z, offset: {uniform: {min: -5, max: 5}}}",
    "{name: distal-x-tfl, parameter: distal_x, muscles: [tfl_r], offset: {uniform: {min: -1, max: 1}}}",
    "{name: proximal-x-bfsh, parameter: proximal_x, muscles: [bifemsh_r], offset: {uniform: {min: -1, max: 1}}}",
];

/// Robot joints (offsets in mm, radii as factors): base joint 4 along y (one leg), every
/// platform joint along x (one shared draw), and the two radii.
const JOINT_PARAMETERS: [&str; 4] = [
    "{name: by, parameter: base_joint_y, joints: [4], offset: {uniform: {min: -1, max: 1}}}",
    "{name: px, parameter: platform_joint_x, offset: {uniform: {min: -1, max: 1}}}",
    "{name: br, parameter: base_radius, factor: {uniform: {min: 0.9, max: 1.1}}}",
    "{name: pr, parameter: platform_radius, factor: {uniform: {min: 0.9, max: 1.1}}}",
];

/// The table of the study with `parameters` in `dir` on `model` with `drive`, checked against
/// the central differences; returns it.
fn checked_table(dir: &Path, model: &str, drive: &str, parameters: &[&str]) -> Table {
    let exp = experiment(dir, model, drive);
    let study = load_sensitivity_study(&study(dir, &exp, parameters)).expect("study loads");
    let params = sensitivity::study_parameters(&study).unwrap();
    assert_eq!(params.len(), parameters.len());
    let steps: Vec<f64> = params.iter().map(|p| p.step).collect();
    let table = forward::table(&study.experiment, &params, true).expect("forward table");
    assert_eq!(table.peaks.len(), 4 + 2 * 2, "two checkpoints, two actions");
    let worst = assert_agrees(&table, &steps);
    eprintln!("{model} {drive}: largest relative difference {worst:.1e}");
    table
}

/// [`checked_table`] with [`PARAMETERS`]; the body mass moves every rod peak.
fn checked_constants_table(dir: &Path, model: &str, drive: &str) -> Table {
    let table = checked_table(dir, model, drive, &PARAMETERS);
    let mass = 4;
    for (q, peak) in table.peaks.iter().enumerate() {
        let d = table.cells[q][mass].derivative.expect("derivative");
        if peak.force == Force::Rod {
            assert!(d.abs() > 1e-3 * peak.value, "{}: {d}", table.peak_names[q]);
        }
    }
    table
}

/// Prescribed legs, Zajac's rigid-tendon law. The pose is the planned one (up to the drift of
/// the Baumgarte-stabilised constraint), so the muscle peak's tension depends on its own
/// constants only: `d f / d ln F0 = f` (`f = F0 g(L_mt)`), and scaling every L_ts moves it as
/// much as scaling its own.
#[test]
fn forward_derivatives_match_central_differences_with_prescribed_legs() {
    let dir = tempfile::tempdir().expect("temp dir");
    let table = checked_constants_table(
        dir.path(),
        "femur-lower-middle-8.yaml",
        "{prescribed-legs: {baumgarte_rate_rad_s: 50}}",
    );
    let mut checked = 0;
    for (q, peak) in table.peaks.iter().enumerate() {
        if peak.force == Force::Muscle {
            assert_eq!(table.carriers[q].0, "tfl_r");
            let d = |p: usize| table.cells[q][p].derivative.expect("derivative");
            assert!(
                (d(0) - peak.value).abs() <= 1e-7 * peak.value,
                "{} vs {}",
                d(0),
                peak.value
            );
            assert!(
                (d(2) - d(3)).abs() <= 1e-7 * d(2).abs(),
                "{} vs {}",
                d(2),
                d(3)
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 4);
}

/// Prescribed legs with the algebraic fibre equilibrium of `elastic-tendon`.
#[test]
fn forward_derivatives_match_central_differences_with_an_elastic_tendon() {
    let dir = tempfile::tempdir().expect("temp dir");
    checked_constants_table(
        dir.path(),
        "femur-lower-middle-8-elastic-tendon.yaml",
        "{prescribed-legs: {baumgarte_rate_rad_s: 50}}",
    );
}

/// Prescribed legs with the differential fibre state of `elastic-tendon-damped` (its constant
/// partials by dual numbers through its formulas; the damping `c` depends on `F0` and `L0`).
#[test]
fn forward_derivatives_match_central_differences_with_a_damped_tendon() {
    let dir = tempfile::tempdir().expect("temp dir");
    checked_constants_table(
        dir.path(),
        "femur-lower-middle-8-elastic-tendon-damped.yaml",
        "{prescribed-legs: {baumgarte_rate_rad_s: 50}}",
    );
}

/// A leg servo: the muscles push the fragment off the planned path (about load / K_p), so the
/// pose, and through it every force, depends on the parameters (the differential entries of the
/// sensitivities are not zero).
#[test]
fn forward_derivatives_match_central_differences_with_a_servo() {
    let dir = tempfile::tempdir().expect("temp dir");
    checked_constants_table(
        dir.path(),
        "femur-lower-middle-8.yaml",
        "{servo: {kp_n_per_mm: 200, kd_n_s_per_mm: 20}}",
    );
}

/// Load points and the fixation (Eqs. 10-13 in dual numbers in the points: the length, its
/// speed, and the wrench's direction and moment arm move), with prescribed legs, the algebraic
/// fibre state of `elastic-tendon`, and a servo. With prescribed legs the pose is the planned one,
/// so the tensor fasciae latae's peak tension does not depend on another muscle's point (up to
/// the constraint's drift), while its own distal point and the fixation move it.
#[test]
fn forward_derivatives_of_load_points_and_fixation_match_central_differences() {
    let dir = tempfile::tempdir().expect("temp dir");
    let prescribed = "{prescribed-legs: {baumgarte_rate_rad_s: 50}}";
    let table = checked_table(
        dir.path(),
        "femur-lower-middle-8.yaml",
        prescribed,
        &POINT_PARAMETERS,
    );
    let mut checked = 0;
    for (q, peak) in table.peaks.iter().enumerate() {
        let d = |p: usize| table.cells[q][p].derivative.expect("derivative");
        if peak.force == Force::Muscle {
            assert_eq!(table.carriers[q].0, "tfl_r");
            assert!(d(2).abs() > 1e-2 * peak.value, "own point: {}", d(2));
            assert!(
                d(3).abs() <= 1e-7 * d(2).abs(),
                "{}: another muscle's point moves it by {}",
                table.peak_names[q],
                d(3)
            );
            checked += 1;
        } else {
            // The fixation moves every rod peak.
            assert!(
                d(0).abs() + d(1).abs() > 1e-3 * peak.value,
                "{}",
                peak.value
            );
        }
    }
    assert_eq!(checked, 4);
    checked_table(
        dir.path(),
        "femur-lower-middle-8-elastic-tendon.yaml",
        prescribed,
        &POINT_PARAMETERS,
    );
    checked_table(
        dir.path(),
        "femur-lower-middle-8.yaml",
        "{servo: {kp_n_per_mm: 200, kd_n_s_per_mm: 20}}",
        &POINT_PARAMETERS,
    );
}

/// The fixation of a wrapped model (the 13-muscle Rajagopal model, 10 muscles on cylinders on
/// A): its A side moved by the offset is its path at the shifted pose (dual numbers through the
/// wrap), in the residual's parameter column, the start and the outputs, with prescribed legs.
#[test]
fn forward_derivatives_of_a_wrapped_models_fixation_match_central_differences() {
    let dir = tempfile::tempdir().expect("temp dir");
    let table = checked_table(
        dir.path(),
        "femur-lower-middle-rajagopal.yaml",
        "{prescribed-legs: {baumgarte_rate_rad_s: 50}}",
        &[
            "{name: fixation-x, parameter: fixation_x, offset: {uniform: {min: -2, max: 2}}}",
            "{name: fixation-y, parameter: fixation_y, offset: {uniform: {min: -2, max: 2}}}",
            "{name: fixation-z, parameter: fixation_z, offset: {uniform: {min: -2, max: 2}}}",
        ],
    );
    let exp = reductio::config::experiment::Experiment::load(dir.path().join("experiment.yaml"))
        .expect("loads");
    for (q, peak) in table.peaks.iter().enumerate() {
        let carrier = &table.carriers[q].0;
        if peak.force == Force::Muscle {
            let m = exp
                .model
                .muscles
                .iter()
                .find(|m| &m.name == carrier)
                .unwrap();
            assert!(m.wrapped_path.is_some(), "{carrier} wraps");
        }
        assert!(table.cells[q]
            .iter()
            .any(|c| c.derivative.unwrap().abs() > 1e-3 * peak.value));
    }
}

/// Robot joints (Eq. 9 with the joints in dual numbers, in Kane's `Jᵀ F_a` and in the drive's
/// actual and reference leg lengths) with prescribed legs and with a servo. Every joint moves
/// every rod peak. With prescribed legs the pose is the planned one, whatever the joints (the
/// drive's partials cancel on the plan), so the muscle peaks do not depend on them (up to the
/// constraint's drift); with a servo the leg stiffness seen by the body changes with the joints,
/// so the pose moves and the muscle peaks with it.
#[test]
fn forward_derivatives_of_robot_joints_match_central_differences() {
    let dir = tempfile::tempdir().expect("temp dir");
    for (drive, planned_pose) in [
        ("{prescribed-legs: {baumgarte_rate_rad_s: 50}}", true),
        ("{servo: {kp_n_per_mm: 200, kd_n_s_per_mm: 20}}", false),
    ] {
        let table = checked_table(
            dir.path(),
            "femur-lower-middle-8.yaml",
            drive,
            &JOINT_PARAMETERS,
        );
        for (q, peak) in table.peaks.iter().enumerate() {
            for p in 0..JOINT_PARAMETERS.len() {
                let d = table.cells[q][p].derivative.expect("derivative");
                let name = (&table.peak_names[q], &table.parameters[p].0);
                // Per mm of a joint or per unit factor of a radius: the smallest rod effect,
                // leg 4's base joint, is about 2e-4 of the peak per mm; the servo's smallest
                // muscle effect about 8e-6; with prescribed legs the muscle derivatives are
                // below 1e-11 of the peak (the constraint's drift).
                match (peak.force, planned_pose) {
                    (Force::Rod, _) => assert!(d.abs() > 1e-5 * peak.value, "{name:?}: {d}"),
                    (Force::Muscle, true) => {
                        assert!(d.abs() <= 1e-9 * peak.value, "{name:?}: {d}")
                    }
                    (Force::Muscle, false) => {
                        assert!(d.abs() > 1e-6 * peak.value, "{name:?}: {d}")
                    }
                }
            }
        }
    }
}

/// The joints' `f_p` ([`ForwardSystem::add_joint_partials`]) against central differences of the
/// residual itself with the geometry's joints moved by `± h`, for every drive (the given leg
/// forces too, whose whole runs are open-loop unstable), at a state off the plan (so that the
/// drive's actual and reference terms do not cancel) on every row.
#[test]
fn joint_partials_of_the_residual_match_central_differences_for_every_drive() {
    use reductio::dae::DaeProblem;
    use reductio::system::{ForwardSystem, PieceChoice};
    let dir = tempfile::tempdir().expect("temp dir");
    for drive in [
        "{prescribed-legs: {baumgarte_rate_rad_s: 50}}",
        "{servo: {kp_n_per_mm: 200, kd_n_s_per_mm: 20}}",
        "leg-forces",
    ] {
        // The given leg forces: the shipped open-loop experiment (its table covers its path).
        let path = match drive {
            "leg-forces" => root().join("experiments/forward-leg-forces.yaml"),
            _ => experiment(dir.path(), "femur-lower-middle-8.yaml", drive),
        };
        let exp = reductio::config::experiment::load_experiment(&path).expect("experiment");
        let problem = reductio::forward::ForwardProblem::from_experiment(&exp).expect("problem");
        let system = problem.system();
        let t = 0.3;
        let mut y = system.initial_state();
        // Off the plan: 0.4 mm and 3 mrad away, moving, with accelerations and leg forces.
        for (i, v) in y.iter_mut().enumerate().take(25) {
            *v += [4e-4, -3e-3, 2e-2, 50.0][match i {
                0..=2 => 0,
                3..=6 => 1,
                7..=18 => 2,
                _ => 3,
            }] * (1.0 + 0.1 * i as f64);
        }
        let (mut base, mut platform) = (
            [nalgebra::Vector3::zeros(); 6],
            [nalgebra::Vector3::zeros(); 6],
        );
        base[3] = nalgebra::Vector3::new(0.2, -0.5, 0.3);
        platform[1] = nalgebra::Vector3::new(-0.4, 0.1, 0.6);
        platform[4] = nalgebra::Vector3::new(0.3, 0.3, -0.2);
        let mut exact = vec![0.0; y.len()];
        system.add_joint_partials(t, PieceChoice::At, &y, &base, &platform, &mut exact);
        let h = 1e-6;
        let residual = |s: f64| {
            let mut legs = system.legs.clone();
            for i in 0..6 {
                legs.base[i] += base[i] * s;
                legs.platform[i] += platform[i] * s;
            }
            let moved = ForwardSystem {
                legs: &legs,
                drive: system.drive.clone(),
                ..system
            };
            let mut f = vec![0.0; y.len()];
            moved.rhs(t, &y, &mut f);
            f
        };
        let (plus, minus) = (residual(h), residual(-h));
        let given = drive == "leg-forces";
        let mut moved_rows = 0;
        for (i, e) in exact.iter().enumerate() {
            let central = (plus[i] - minus[i]) / (2.0 * h);
            let scale = plus[i].abs().max(1.0);
            assert!(
                (e - central).abs() <= 1e-6 * scale,
                "{drive}: row {i}: exact {e}, central {central}"
            );
            // A leg's drive row depends on its own joints only (legs 2, 4, 5 move here).
            let still_leg = (19..25).contains(&i) && ![20, 22, 23].contains(&i);
            if !(13..25).contains(&i) || still_leg || (given && i >= 19) {
                assert_eq!(*e, 0.0, "{drive}: row {i} does not depend on the joints");
            } else if e.abs() > 1e-3 * scale {
                moved_rows += 1;
            }
        }
        // Kane's six rows, and the moved legs' three drive rows unless the forces are given.
        let expected = if given { 6 } else { 9 };
        assert_eq!(moved_rows, expected, "{drive}: {exact:?}");
    }
}

/// `reductio sensitivity` on a forward study of robot joints exits 0 and writes a derivative for
/// every peak.
#[test]
fn forward_sensitivity_command_differentiates_robot_joints() {
    let dir = tempfile::tempdir().expect("temp dir");
    let exp = experiment(
        dir.path(),
        "femur-lower-middle-8.yaml",
        "{prescribed-legs: {baumgarte_rate_rad_s: 50}}",
    );
    let out = dir.path().join("out");
    let file = study(dir.path(), &exp, &JOINT_PARAMETERS[..1]);
    let md = sensitivity_table(&file, &out);
    assert!(md.contains("| by |"), "{md}");
    assert!(!md.contains("refused"), "{md}");
    let csv = std::fs::read_to_string(out.join("sensitivity.csv")).expect("csv");
    assert_eq!(csv.lines().count(), 1 + 8, "{csv}");
}

/// The laws' own parameters (`law.KEY`) with prescribed legs: the damped tendon's strain, fibre
/// damping and maximum contraction velocity (its differential fibre state: `∂g/∂θ` in `f_p`
/// and `δx0` by the implicit-function theorem at the equilibrium start), `elastic-tendon`'s
/// strain (its algebraic fibre state), `kelvin-voigt`'s damper (the tension's speed term) and
/// `thelen2003-active`'s maximum contraction velocity, against central differences of whole
/// forward runs; each parameter moves a muscle peak, and the damped tendon's `β` and `v_max`
/// move it in the ratio their product in the damping `c` fixes. `reductio sensitivity` exits 0 and writes
/// them.
#[test]
fn forward_derivatives_of_law_parameters_match_central_differences() {
    let dir = tempfile::tempdir().expect("temp dir");
    let prescribed = "{prescribed-legs: {baumgarte_rate_rad_s: 50}}";
    for (i, (model, parameters)) in [
        (
            "femur-lower-middle-8-elastic-tendon-damped.yaml",
            &[
                "{name: strain, parameter: law.tendon_strain_at_f0, factor: {uniform: {min: 0.9, max: 1.1}}}",
                "{name: beta-tfl, parameter: law.fibre_damping, muscles: [tfl_r], factor: {uniform: {min: 0.5, max: 2}}}",
                "{name: vmax, parameter: law.max_contraction_velocity_l0_per_s, offset: {uniform: {min: -1, max: 1}}}",
            ][..],
        ),
        (
            "femur-lower-middle-8-elastic-tendon.yaml",
            &["{name: strain, parameter: law.tendon_strain_at_f0, factor: {uniform: {min: 0.9, max: 1.1}}}"][..],
        ),
        (
            "femur-lower-middle-8-kelvin-voigt.yaml",
            &["{name: damping, parameter: law.damping_n_s_per_m, factor: {uniform: {min: 0.5, max: 2}}}"][..],
        ),
        (
            "femur-lower-middle-8-thelen2003-active.yaml",
            &["{name: vmax, parameter: law.max_contraction_velocity_l0_per_s, factor: {uniform: {min: 0.9, max: 1.1}}}"][..],
        ),
    ]
    .into_iter()
    .enumerate()
    {
        let table = checked_table(dir.path(), model, prescribed, parameters);
        if i == 0 {
            // `β` and `v_max` enter the damped tendon only through `c = β F0 / (v_max L0)`: with
            // prescribed legs the tensor fasciae latae's tension depends on its own `c` alone,
            // so `d f / d ln β = -v_max d f / d v_max` (`v_max` = 10 L0/s).
            let mut checked = 0;
            for (q, peak) in table.peaks.iter().enumerate() {
                if peak.force == Force::Muscle {
                    assert_eq!(table.carriers[q].0, "tfl_r");
                    let d = |p: usize| table.cells[q][p].derivative.expect("derivative");
                    assert!(
                        (d(1) + 10.0 * d(2)).abs() <= 1e-7 * d(1).abs(),
                        "{}: {} vs {}",
                        table.peak_names[q],
                        d(1),
                        -10.0 * d(2)
                    );
                    checked += 1;
                }
            }
            assert_eq!(checked, 4);
        }
        for (p, label) in table.parameters.iter().map(|p| &p.0).enumerate() {
            let moves = table.peaks.iter().enumerate().any(|(q, peak)| {
                peak.force == Force::Muscle
                    && table.cells[q][p]
                        .derivative
                        .is_some_and(|d| d.abs() > 1e-6 * peak.value)
            });
            assert!(moves, "{model}: {label} moves no muscle peak");
        }
    }
    let exp = experiment(
        dir.path(),
        "femur-lower-middle-8-kelvin-voigt.yaml",
        prescribed,
    );
    let file = study(
        dir.path(),
        &exp,
        &["{name: damping, parameter: law.damping_n_s_per_m, factor: {uniform: {min: 0.5, max: 2}}}"],
    );
    let out = dir.path().join("law-out");
    let md = sensitivity_table(&file, &out);
    assert!(md.contains("| damping | 1 |"), "{md}");
}

/// `reductio sensitivity` on a forward study writes its table; an IDA experiment is refused with
/// exit 2, and nothing is written.
#[test]
fn forward_sensitivity_command_writes_the_table_and_refuses_ida() {
    let dir = tempfile::tempdir().expect("temp dir");
    let exp = experiment(
        dir.path(),
        "femur-lower-middle-8.yaml",
        "{prescribed-legs: {baumgarte_rate_rad_s: 50}}",
    );
    let out = dir.path().join("out");
    let ok = study(dir.path(), &exp, &PARAMETERS[2..3]);
    let md = sensitivity_table(&ok, &out);
    assert!(md.contains("forward sensitivity equations"), "{md}");
    assert!(md.contains("| lts-tfl | 1 |"), "{md}");
    let csv = std::fs::read_to_string(out.join("sensitivity.csv")).expect("csv");
    assert_eq!(csv.lines().count(), 1 + 8, "{csv}");

    // IDA is refused up front by the table (its sensitivities are not wired up), also without
    // `sundials`.
    let st = load_sensitivity_study(&ok).expect("study");
    let mut e = st.experiment.clone();
    e.forward.as_mut().expect("forward").solver.method = Method::Ida;
    let params = sensitivity::study_parameters(&st).unwrap();
    let err = forward::table(&e, &params, false).expect_err("refused");
    assert_eq!(err.exit_code(), 2, "{err}");
    assert!(err.to_string().contains("IDA"), "{err}");

    // IDA is refused (at load without `sundials`, by the sensitivity command with it), and
    // nothing is written.
    let out = dir.path().join("refused");
    let ida = dir.path().join("ida.yaml");
    let text = std::fs::read_to_string(&exp).expect("experiment");
    std::fs::write(&ida, text.replace("kind: bdf", "kind: ida")).expect("write");
    let bad = study(dir.path(), &ida, &PARAMETERS[..1]);
    let run = reductio("sensitivity", &bad, &out);
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{err}");
    assert!(err.to_lowercase().contains("ida"), "{err}");
    assert!(!out.exists());
}

/// `reductio report` on a forward experiment: its sensitivity table comes from the forward
/// sensitivity equations, and each group's derivative, the robot radii's too, agrees with its
/// central difference.
#[test]
fn report_of_a_forward_experiment_has_forward_sensitivities() {
    let dir = tempfile::tempdir().expect("temp dir");
    let exp = experiment(
        dir.path(),
        "femur-lower-middle-8.yaml",
        "{prescribed-legs: {baumgarte_rate_rad_s: 50}}",
    );
    let out = dir.path().join("report");
    let run = reductio("report", &exp, &out);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let md = std::fs::read_to_string(out.join("README.md")).expect("report");
    let section = &md[md
        .find("## Local sensitivity")
        .expect("sensitivity section")..];
    assert!(
        section.contains("forward sensitivity equations"),
        "{section}"
    );
    let rows: Vec<Vec<&str>> = section
        .lines()
        .skip_while(|l| !l.starts_with("|---"))
        .skip(1)
        .take_while(|l| l.starts_with('|'))
        .map(|l| l.split('|').map(str::trim).collect())
        .collect();
    let mut group = "";
    let mut checked = 0;
    for r in &rows {
        if !r[1].is_empty() {
            group = r[1];
        }
        let exact: f64 = r[5].parse().expect("elasticity");
        let central: f64 = r[6].parse().expect("central difference");
        assert!(
            (exact - central).abs() <= 1e-5 * exact.abs() + 1e-6,
            "{group} {}: {exact} vs {central}",
            r[3]
        );
        checked += 1;
    }
    // F0, L0, L_ts, pennation, load points and robot radii, each at 2 checkpoints x (rod,
    // muscle).
    assert_eq!(checked, 6 * 4, "{section}");
}
