//! Muscle-law states in the forward-dynamics DAE: exact Jacobian with differential and algebraic
//! muscle states, the stiff-tendon limit against the rigid-tendon law, and back-end agreement.

mod common;

use reductio::config::experiment::{load_experiment, Experiment};
use reductio::dae::{jacobian_fd_error, DaeProblem};
use reductio::runner::{self, SampleSeries};
use reductio::system::{encode_with_states, MUSCLE_STATE};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The 8-muscle model with `default_law` replaced by `law` and, if given, the first muscle's
/// law set to `first`.
fn model_text(law: &str, first: Option<&str>) -> String {
    let text = std::fs::read_to_string(root().join("models/femur-lower-middle-8.yaml"))
        .expect("model file");
    let default = "default_law: zajac-passive\n";
    assert!(
        text.contains(default),
        "the model's default_law line changed"
    );
    let text = text.replacen(default, &format!("default_law: {law}\n"), 1);
    match first {
        Some(l) => {
            let name = "  - name: \"bifemlh_r\"\n";
            assert!(text.contains(name), "the model's first muscle changed");
            text.replacen(name, &format!("{name}    law: {l}\n"), 1)
        }
        None => text,
    }
}

/// A short forward prescribed-legs experiment (2 mm stretch then 1 deg rotation) on `model`.
/// (Accel time 0.5 s as in the Table 1 experiments: with 0.1 s the zajac-passive run already
/// fails to restart BDF at the first action end.)
fn experiment(dir: &Path, model: &str, solver: &str) -> Experiment {
    std::fs::write(dir.join("model.yaml"), model).expect("write model");
    let robot = root().join("models/hexapod-default.yaml");
    let exp = format!(
        r#"name: forward-muscle-states
description: test
robot: {robot}
model: model.yaml
analysis: forward
gravity_m_s2: [0, 0, -9.81]
start_pose: {{translation_mm: [0, 0, 0], rotation_deg: [0, 0, 0]}}
pivot_in_platform_mm: [0, 0, 0]
sample_rate_hz: 50
profile: {{trapezoidal: {{accel_time_s: 0.5}}}}
actions:
  - translate: {{label: stretch, axis: [-1, 0, 0], amount_mm: 2, speed_mm_s: 5}}
  - rotate: {{label: rotate, axis: [0, 0, 1], amount_deg: 1, speed_deg_s: 4}}
forward:
  drive: {{prescribed-legs: {{baumgarte_rate_rad_s: 50}}}}
  solver: {solver}
"#,
        robot = robot.display()
    );
    let path = dir.join("exp.yaml");
    std::fs::write(&path, exp).expect("write experiment");
    load_experiment(&path).expect("experiment loads")
}

const BDF: &str = "{kind: bdf, rtol: 1.0e-8, atol: 1.0e-10}";

fn run(model: &str, solver: &str) -> SampleSeries {
    let dir = tempfile::tempdir().expect("temp dir");
    let exp = experiment(dir.path(), model, solver);
    runner::run_forward(&exp).expect("forward run")
}

/// max over samples of |ΔF_a|∞, over max |F_a|∞ of `b`.
fn leg_force_difference(a: &SampleSeries, b: &SampleSeries) -> f64 {
    assert_eq!(a.samples.len(), b.samples.len());
    let (mut diff, mut scale) = (0.0f64, 0.0f64);
    for (x, y) in a.samples.iter().zip(&b.samples) {
        diff = diff.max((x.leg_forces - y.leg_forces).amax());
        scale = scale.max(y.leg_forces.amax());
    }
    diff / scale
}

#[test]
fn forward_jacobian_is_exact_with_muscle_states() {
    let dir = tempfile::tempdir().expect("temp dir");
    let model = model_text(
        "{elastic-tendon-damped: {fibre_damping: 0.1}}",
        Some("{thelen2003-active: {excitation: [[0, 0.02], [0.2, 0.3]]}}"),
    );
    let exp = experiment(dir.path(), &model, BDF);
    let mech = runner::mechanism(&exp);
    // 8 muscles: thelen (activation; rigid tendon) and 7 damped fibres.
    assert_eq!(mech.state_count(), 8);
    // A moving state mid-stretch, muscle states off equilibrium so every residual is non-zero.
    let t = 0.15;
    let s = exp.path.state_at(t);
    let mut x = mech
        .initial_muscle_states(t, &s.pose, &s.twist)
        .expect("equilibrium");
    for (j, v) in x.iter_mut().enumerate() {
        *v *= 1.0 + 0.01 * (j as f64 + 1.0) / 8.0;
    }
    let system = common::forward_system(
        &mech,
        &exp.path,
        common::PRESCRIBED_LEGS,
        nalgebra::Vector6::zeros(),
    );
    assert_eq!(system.size(), MUSCLE_STATE + 8);
    let diff = system.is_differential();
    // Activation and damped fibres: all differential.
    assert!(diff[MUSCLE_STATE..].iter().all(|&d| d));
    let y = encode_with_states(
        &s.pose,
        &s.twist,
        &s.accel,
        &nalgebra::Vector6::from_element(50.0),
        &x,
    );
    let err = jacobian_fd_error(&system, t, &y);
    assert!(err < 1e-5, "Jacobian FD error {err}");

    // The same with algebraic fibre states (elastic-tendon).
    let model = model_text("{elastic-tendon: {}}", None);
    let exp = experiment(dir.path(), &model, BDF);
    let mech = runner::mechanism(&exp);
    let x = mech
        .initial_muscle_states(t, &s.pose, &s.twist)
        .expect("equilibrium");
    let system = common::forward_system(
        &mech,
        &exp.path,
        common::PRESCRIBED_LEGS,
        nalgebra::Vector6::zeros(),
    );
    assert!(system.is_differential()[MUSCLE_STATE..].iter().all(|&d| !d));
    let x: Vec<f64> = x.iter().map(|v| v * 1.001).collect();
    let y = encode_with_states(
        &s.pose,
        &s.twist,
        &s.accel,
        &nalgebra::Vector6::from_element(50.0),
        &x,
    );
    let err = jacobian_fd_error(&system, t, &y);
    assert!(err < 1e-5, "Jacobian FD error {err} (elastic-tendon)");
}

/// Every registered law (its defaults; an excitation of 0.2 where it takes one) as the model's
/// `default_law`: the forward Jacobian, assembled from the law's partials (hand-written or by
/// dual numbers), against finite differences, mid-stretch, the law states off equilibrium.
#[test]
fn forward_jacobian_is_exact_with_every_registered_law() {
    let dir = tempfile::tempdir().expect("temp dir");
    for entry in reductio::muscle::registry::LAWS {
        let law = if entry.takes_excitation {
            format!("{{{}: {{excitation: 0.2}}}}", entry.name)
        } else {
            entry.name.to_string()
        };
        let exp = experiment(dir.path(), &model_text(&law, None), BDF);
        let mech = runner::mechanism(&exp);
        let t = 0.15;
        let s = exp.path.state_at(t);
        let x: Vec<f64> = mech
            .initial_muscle_states(t, &s.pose, &s.twist)
            .expect("equilibrium")
            .iter()
            .map(|v| v * 1.001)
            .collect();
        let system = common::forward_system(
            &mech,
            &exp.path,
            common::PRESCRIBED_LEGS,
            nalgebra::Vector6::zeros(),
        );
        let y = encode_with_states(
            &s.pose,
            &s.twist,
            &s.accel,
            &nalgebra::Vector6::from_element(50.0),
            &x,
        );
        let err = jacobian_fd_error(&system, t, &y);
        assert!(err < 1e-5, "Jacobian FD error {err} ({})", entry.name);
    }
}

/// `thelen2003-passive` (partials by dual numbers only) in a forward run: the muscles are
/// loaded, and forward dynamics reproduces inverse dynamics as with Zajac's law.
#[test]
fn thelen2003_passive_runs_forward_consistently_with_inverse_dynamics() {
    let run = run(&model_text("thelen2003-passive", None), BDF);
    let peak = run
        .samples
        .iter()
        .flat_map(|s| s.muscle_forces.iter().copied())
        .fold(0.0f64, f64::max);
    assert!(peak > 10.0, "the muscles must carry load: {peak} N");
    let f = run.forward.as_ref().expect("forward report");
    assert!(f.inverse_consistency_rel < 1e-5, "{f:?}");
}

#[test]
fn stiff_elastic_tendon_reproduces_the_rigid_tendon_law() {
    let rigid = run(&model_text("zajac-passive", None), BDF);
    let stiff = run(
        &model_text("{elastic-tendon: {tendon_strain_at_f0: 1.0e-5}}", None),
        BDF,
    );
    let rel = leg_force_difference(&stiff, &rigid);
    assert!(rel < 1e-3, "stiff tendon vs rigid: {rel}");
    // Fibre lengths come from the states and match the rigid tendon's.
    for (a, b) in stiff.samples.iter().zip(&rigid.samples) {
        for (la, lb) in a.fibre_lengths.iter().zip(&b.fibre_lengths) {
            assert!((la - lb).abs() < 1e-4, "fibre {la} vs {lb}");
        }
    }
    // Inverse consistency (same muscle states, planned pose): the tendon stiffness, about
    // F0 / (1e-5 L_ts) ~ 1e8-1e9 N/m, turns the forward pose's 1e-10 m tracking error into a
    // tension difference of a fraction of a newton, so this is looser than for rigid tendons.
    let f = stiff.forward.as_ref().expect("forward report");
    assert!(f.inverse_consistency_rel < 2e-3, "{f:?}");
    let f = rigid.forward.as_ref().expect("forward report");
    assert!(f.inverse_consistency_rel < 1e-5, "{f:?}");
}

#[test]
fn damped_fibres_agree_across_back_ends() {
    let model = model_text("{elastic-tendon-damped: {}}", None);
    let (rtol, atol) = (1e-7, 1e-9);
    let solver = |kind: &str| format!("{{kind: {kind}, rtol: {rtol:e}, atol: {atol:e}}}");
    let bdf = run(&model, &solver("bdf"));
    let esdirk = run(&model, &solver("esdirk34"));
    let rel = leg_force_difference(&esdirk, &bdf);
    // Global error of a few hundred local tolerances.
    assert!(rel < 1e3 * rtol, "bdf vs esdirk34: {rel}");
    for (a, b) in esdirk.samples.iter().zip(&bdf.samples) {
        for (la, lb) in a.fibre_lengths.iter().zip(&b.fibre_lengths) {
            assert!(
                (la - lb).abs() < 1e3 * (atol + rtol * lb.abs()),
                "{la} vs {lb}"
            );
        }
    }
    // And inverse analysis still refuses the differential states.
    let dir = tempfile::tempdir().expect("temp dir");
    let exp = experiment(dir.path(), &model, BDF);
    let err = runner::run_inverse(&exp, |_, _| {}).expect_err("refused");
    assert!(err.to_string().contains("differential states"), "{err}");
}

#[test]
fn muscle_state_tolerance_scale_and_breakpoints() {
    let dir = tempfile::tempdir().expect("temp dir");
    let model = model_text(
        "zajac-passive",
        Some("{thelen2003-active: {excitation: [[0, 0.0], [0.25, 0.1]]}}"),
    );
    let exp = experiment(dir.path(), &model, BDF);
    let mech = runner::mechanism(&exp);
    let system = common::forward_system(
        &mech,
        &exp.path,
        common::PRESCRIBED_LEGS,
        nalgebra::Vector6::zeros(),
    );
    let scale = system.abs_tolerance_scale();
    assert_eq!(scale.len(), MUSCLE_STATE + 1);
    assert_eq!(&scale[MUSCLE_STATE..], &[1.0]);
    assert!(system.breakpoints().contains(&0.25));
}
