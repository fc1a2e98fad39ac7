//! The serial arm (issue 9 item 5): a KUKA KR 16-2 by standard DH parameters behind the same
//! actuator trait as the Stewart platform. Checked here: forward kinematics of the closed-form
//! inverse reproduces the pose on every branch, the geometric Jacobian against central finite
//! differences of forward kinematics (so `τ = Jᵀ W` against virtual work), the power balance
//! `Σ τᵢ q̇ᵢ = W · u` along the Table 1 path, a static case computed by hand, and the refusals
//! (forward dynamics, leg limits, an unreachable pose, a joint leaving its range).

use nalgebra::{Isometry3, Vector3, Vector6};
use reductio::config::experiment::{load_experiment, Experiment};
use reductio::config::robot::load_robot;
use reductio::error::NumericalError;
use reductio::mechanics::actuator::{Actuation, Actuators};
use reductio::mechanics::pose::Pose;
use reductio::mechanics::serial::{Configuration, Elbow, SerialArm, Shoulder, Wrist};
use reductio::path::Sample;
use reductio::runner::{mechanism, run_inverse_until_stop, StopKind};
use std::path::Path;

fn root(rel: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn kr16() -> SerialArm {
    let robot = load_robot(&root("models/kuka-kr16-2.yaml")).unwrap_or_else(|e| panic!("{e}"));
    match robot.actuation {
        Actuation::Serial(arm) => arm,
        Actuation::Stewart(_) => panic!("a serial arm"),
    }
}

fn experiment() -> Experiment {
    load_experiment(&root("experiments/serial-arm-table1.yaml")).unwrap_or_else(|e| panic!("{e}"))
}

/// A small deterministic generator (xorshift), uniform in [-1, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// The branch a set of joint values lies on, found from the geometry (not from the solver).
fn branch_of(arm: &SerialArm, q: &Vector6<f64>) -> Configuration {
    let frames = arm.frames(q);
    let shoulder = frames[1].translation.vector;
    let elbow = frames[2].translation.vector;
    let wrist = frames[4].translation.vector;
    let base = arm.base.inverse();
    let (s, e, w) = (
        base * nalgebra::Point3::from(shoulder),
        base * nalgebra::Point3::from(elbow),
        base * nalgebra::Point3::from(wrist),
    );
    // Front: the wrist centre on the side link 1 points to (its x axis, horizontal).
    let x1 = arm.base.rotation.inverse() * (frames[1].rotation * Vector3::x());
    let front = Vector3::new(w.x, w.y, 0.0).dot(&Vector3::new(x1.x, x1.y, 0.0)) > 0.0;
    let chord = (w - s).normalize();
    let up = Vector3::z() - chord * chord.z;
    let theta5 = q[4] + arm.links[4].theta_offset_rad;
    Configuration {
        shoulder: if front {
            Shoulder::Front
        } else {
            Shoulder::Back
        },
        elbow: if (e - s).dot(&up) > 0.0 {
            Elbow::Up
        } else {
            Elbow::Down
        },
        wrist: if theta5.sin() > 0.0 {
            Wrist::Positive
        } else {
            Wrist::Negative
        },
    }
}

#[test]
fn inverse_kinematics_reproduces_the_pose_on_every_branch() {
    // Random joint values inside the ranges (away from the singular q5 = 0 and a straight
    // elbow), their pose by forward kinematics, then the closed form on the branch they lie on:
    // the same pose (to 1e-9, the solver's own check) and the same joint values.
    let mut arm = kr16();
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut branches = std::collections::HashSet::new();
    let mut solved = 0;
    for _ in 0..400 {
        let q = Vector6::from_fn(|i, _| {
            let [lo, hi] = arm.joint_range_rad[i];
            let mid = 0.5 * (lo + hi);
            let half = (0.5 * (hi - lo)).min(std::f64::consts::PI) * 0.9;
            mid + half * rng.next()
        });
        let theta5 = q[4] + arm.links[4].theta_offset_rad;
        let elbow = q[2] + arm.links[2].theta_offset_rad;
        if theta5.sin().abs() < 0.1 || elbow.sin().abs() < 0.05 {
            continue;
        }
        arm.configuration = branch_of(&arm, &q);
        let pose = arm.forward(&q);
        let back = arm.inverse(&pose).unwrap_or_else(|e| panic!("{q:?}: {e}"));
        let again = arm.forward(&back);
        assert!((again.position - pose.position).norm() < 1e-9);
        assert!(again.rotation.angle_to(&pose.rotation) < 1e-9);
        assert!(
            (back - q).amax() < 1e-7,
            "branch {:?}: q {q:?} back {back:?}",
            arm.configuration
        );
        branches.insert(format!("{:?}", arm.configuration));
        solved += 1;
    }
    assert!(solved > 200, "{solved}");
    assert_eq!(branches.len(), 8, "{branches:?}");
}

/// Twist `u = [v; ω]` of A between two poses `h` apart in time (central differences).
fn twist_between(before: &Pose, after: &Pose, h: f64) -> Vector6<f64> {
    let v = (after.position - before.position) / (2.0 * h);
    let w = (after.rotation * before.rotation.inverse()).scaled_axis() / (2.0 * h);
    Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z)
}

#[test]
fn torques_are_virtual_work_by_central_differences() {
    // τ · δq = W · (J δq) with J δq the twist of forward kinematics by central differences.
    let arm = kr16();
    let q0 = arm
        .inverse(&Pose::identity())
        .expect("the reduced pose is reachable");
    let mut rng = Rng(7);
    for _ in 0..20 {
        let q = q0 + Vector6::from_fn(|_, _| 0.3 * rng.next());
        let wrench = Vector6::from_fn(|i, _| if i < 3 { 400.0 } else { 40.0 } * rng.next());
        let dq = Vector6::from_fn(|_, _| rng.next());
        let h = 1e-6;
        let fd = twist_between(&arm.forward(&(q - dq * h)), &arm.forward(&(q + dq * h)), h);
        let j = arm.jacobian(&q);
        assert!((j * dq - fd).amax() < 1e-7, "J dq {} fd {}", j * dq, fd);
        let tau = arm.torques(&q, &wrench);
        let work = wrench.dot(&fd);
        assert!(
            (tau.dot(&dq) - work).abs() < 1e-6 * (1.0 + work.abs()),
            "{} vs {work}",
            tau.dot(&dq)
        );
    }
}

#[test]
fn a_static_load_gives_the_hand_computed_torques() {
    // The KR 16-2 at q = 0 (ARTE's zero: upper arm vertical, forearm horizontal along the
    // base's x), base and tool at identity so A is the flange: the flange sits at x = a1 + d4
    // + d6 = 1045 mm, z = d1 + a2 + a3 = 1320 mm. A downward force f on the fragment turns
    // axes 2 and 3 (horizontal, along +y) with the arm 670 + 115 = 785 mm to the flange, and
    // axis 5 (through the wrist centre) with 115 mm; axes 1, 4, 6 are parallel to or meet
    // the force's line. A moment m about x loads only axes 4 and 6 (along x).
    let mut arm = kr16();
    arm.base = Isometry3::identity();
    arm.tool = Isometry3::identity();
    let q = Vector6::zeros();
    let flange = arm.forward(&q).position;
    assert!(
        (flange - Vector3::new(1.045, 0.0, 1.32)).norm() < 1e-12,
        "{flange}"
    );
    let f = 300.0;
    let tau = arm.torques(&q, &Vector6::new(0.0, 0.0, -f, 0.0, 0.0, 0.0));
    let want = Vector6::new(0.0, 0.785 * f, 0.785 * f, 0.0, 0.115 * f, 0.0);
    assert!((tau - want).amax() < 1e-10, "{tau}");
    let m = 20.0;
    let tau = arm.torques(&q, &Vector6::new(0.0, 0.0, 0.0, m, 0.0, 0.0));
    let want = Vector6::new(0.0, 0.0, 0.0, m, 0.0, m);
    assert!((tau - want).amax() < 1e-12, "{tau}");
}

#[test]
fn joint_power_equals_the_power_delivered_to_the_fragment_along_the_path() {
    // Σ τᵢ q̇ᵢ = W · u at samples of the Table 1 path, with q̇ from central differences of the
    // closed-form inverse kinematics along the planned path (independent of J).
    let exp = experiment();
    let mech = mechanism(&exp);
    let h = 1e-5;
    let mut checked = 0;
    let mut largest = 0.0f64;
    for (action, t) in [
        (0, 1.3),
        (0, 3.9),
        (1, 8.0),
        (2, 14.0),
        (3, 19.0),
        (3, 20.9),
    ] {
        let s = exp.path.state(action, t);
        let q = |t: f64| {
            mech.actuation
                .kinematics(&exp.path.state(action, t).pose)
                .expect("reachable")
                .values
        };
        let q_dot = (q(t + h) - q(t - h)) / (2.0 * h);
        let x = mech
            .initial_muscle_states(t, &s.pose, &s.twist)
            .expect("states");
        let id = mech
            .inverse_dynamics(t, &s.pose, &s.twist, &s.accel, &x)
            .expect("inverse dynamics");
        let w = mech.required_wrench(&s.pose, &s.twist, &s.accel, &id.muscles);
        let fragment = w.dot(&s.twist.as_vector());
        let joints = id.leg_forces.dot(&q_dot);
        largest = largest.max(fragment.abs());
        assert!(
            (joints - fragment).abs() < 1e-6 * (1.0 + fragment.abs()),
            "t = {t}: joints {joints} W.u {fragment}"
        );
        checked += 1;
    }
    assert_eq!(checked, 6);
    assert!(largest > 1.0, "the path does work: {largest} W");
}

#[test]
fn the_arm_run_has_the_hexapod_runs_muscle_forces_and_joint_columns() {
    // Same muscles, path and samples as paper-table1.yaml: the muscle forces are the same
    // numbers; the actuator columns are joint angles (deg) and torques (N m).
    let arm = experiment();
    let hexapod =
        load_experiment(&root("experiments/paper-table1.yaml")).unwrap_or_else(|e| panic!("{e}"));
    let mech_arm = mechanism(&arm);
    let mech_hex = mechanism(&hexapod);
    for (action, t) in [(0, 4.0), (1, 10.0), (3, 20.0)] {
        let s = Sample { time: t, action };
        let a = reductio::runner::solve_sample(&arm, &mech_arm, &s).expect("arm sample");
        let b = reductio::runner::solve_sample(&hexapod, &mech_hex, &s).expect("hexapod sample");
        assert_eq!(a.muscle_forces, b.muscle_forces);
        assert_ne!(a.leg_forces, b.leg_forces);
    }
    let header = reductio::output::timeseries::header(&arm);
    assert!(header.contains(&"joint3_torque_n_m".to_string()));
    assert!(header.contains(&"joint5_angle_deg".to_string()));
    assert!(!header.iter().any(|h| h.starts_with("leg")));
}

/// A copy of the arm experiment with `edit` applied to its text, in a temporary directory
/// beside copies of its robot and model.
fn edited(edit: impl Fn(String) -> String) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().expect("temp dir");
    let models = dir.path().join("models");
    let exps = dir.path().join("experiments");
    std::fs::create_dir_all(&models).expect("dir");
    std::fs::create_dir_all(&exps).expect("dir");
    for m in [
        "kuka-kr16-2.yaml",
        "femur-lower-middle-rajagopal-identified.yaml",
    ] {
        std::fs::copy(root("models").join(m), models.join(m)).expect("copy");
    }
    let text = std::fs::read_to_string(root("experiments/serial-arm-table1.yaml")).expect("read");
    let file = exps.join("arm.yaml");
    std::fs::write(&file, edit(text)).expect("write");
    (dir, file)
}

#[test]
fn forward_dynamics_and_leg_limits_are_refused_at_load_with_file_field_and_line() {
    let (_d, file) = edited(|t| {
        t.replace(
            "analysis: inverse",
            "analysis: forward\nforward: {drive: {servo: {kp_n_per_mm: 2000, kd_n_s_per_mm: 60}}}",
        )
    });
    let e = load_experiment(&file).expect_err("forward with an arm");
    assert_eq!(e.field, "robot");
    let text = std::fs::read_to_string(&file).expect("read");
    let robot_line = text
        .lines()
        .position(|l| l.starts_with("robot:"))
        .expect("robot")
        + 1;
    assert_eq!(e.location.as_ref().map(|l| l.line), Some(robot_line as u64));
    assert!(
        e.message.contains("serial arm") && e.message.contains("forward"),
        "{e}"
    );
    let (_d, file) = edited(|t| t + "stop_on: [leg-force]\n");
    let e = load_experiment(&file).expect_err("a leg limit on an arm");
    assert_eq!(e.field, "stop_on");
    assert!(e.location.is_some());
    assert!(e.message.contains("joint-range, joint-torque"), "{e}");
    let (_d, file) = edited(|t| {
        t + "  - peak-leg-force: {name: \"rod\", at: stretch-20mm, target_n: 600, rel_tol: 0.1}\n"
    });
    let e = load_experiment(&file).expect_err("a leg-force check on an arm");
    assert_eq!(e.field, "checks[1].peak-leg-force");
    assert!(e.message.contains("N m"), "{e}");
}

#[test]
fn an_unreachable_pose_and_a_joint_out_of_range_end_the_run_with_time_and_joint() {
    // Out of reach: the first action lifts the fragment 1 m (+Z); the wrist centre leaves the
    // arm's reach (a2 + L3 = 1351 mm from the shoulder) after about 0.9 m.
    let (_d, file) = edited(|t| {
        t.replace(
            "axis: [-1, 0, 0], amount_mm: 20, speed_mm_s: 5",
            "axis: [0, 0, 1], amount_mm: 1000, speed_mm_s: 500",
        )
    });
    let mut exp = load_experiment(&file).unwrap_or_else(|e| panic!("{e}"));
    // Approaching the edge of the reach the elbow straightens (a singularity) and joints
    // reach their ranges: with those limits open, the first sample past the edge is refused.
    exp.robot.max_jacobian_condition = f64::INFINITY;
    if let Actuation::Serial(arm) = &mut exp.robot.actuation {
        arm.joint_range_rad = [[-6.0, 6.0]; 6];
    }
    let run = run_inverse_until_stop(&exp, |_, _| {}).expect("runs");
    assert!(run.stop.failed);
    assert_eq!(
        run.stop.reason,
        StopKind::NumericalFailure,
        "{:?}",
        run.stop
    );
    match run.stop.error {
        Some(NumericalError::Unreachable { time, ref reason }) => {
            assert!(time > 1.5 && time < 2.5, "{time}");
            assert!(reason.contains("reach"), "{reason}");
        }
        ref other => panic!("{other:?}"),
    }
    // Joint 5 moves during the stretch; a range that ends halfway between its start and end
    // values is crossed, at the time bisection finds, and ends the run (exit 3).
    let mut exp = experiment();
    let q5_start = exp
        .robot
        .actuation
        .kinematics(&exp.path.state(0, 0.0).pose)
        .expect("reachable")
        .values[4];
    let q5_end = exp
        .robot
        .actuation
        .kinematics(&exp.path.state(0, 4.5).pose)
        .expect("reachable")
        .values[4];
    let bound = 0.5 * (q5_start + q5_end);
    if let Actuation::Serial(arm) = &mut exp.robot.actuation {
        if q5_end > q5_start {
            arm.joint_range_rad[4][1] = bound;
        } else {
            arm.joint_range_rad[4][0] = bound;
        }
    }
    let run = run_inverse_until_stop(&exp, |_, _| {}).expect("runs");
    assert_eq!(run.stop.reason, StopKind::LimitCrossed);
    let event = run.events.last().expect("an event");
    assert_eq!(event.joint, Some(5));
    assert_eq!(event.leg, None);
    assert_eq!(event.unit, "deg");
    assert!((event.value - bound.to_degrees()).abs() < 1e-6, "{event:?}");
    match run.stop.error {
        Some(NumericalError::JointOutOfRange { joint, time, .. }) => {
            assert_eq!(joint, 5);
            assert!((time - event.time_s).abs() < 1e-12);
        }
        ref other => panic!("{other:?}"),
    }
    assert!(
        run.stop.message.contains("joint 5 out of range"),
        "{}",
        run.stop.message
    );
}

#[test]
fn the_run_text_says_the_models_fitted_support_is_not_the_arms() {
    // The arm runs the model fitted with paper-table1.yaml's hexapod: its support offset was
    // written into the hexapod's file, so the text must not present it as part of this run.
    let arm = experiment().run().unwrap_or_else(|e| panic!("{e}"));
    let text = arm.text();
    let fitted = text
        .lines()
        .find(|l| l.trim_start().starts_with("fitted ("))
        .expect("a fitted line");
    assert!(
        fitted.contains("= 1.82865 (not in effect: fitted into the robot of that calibration; this experiment's robot 'kuka-kr16-2' is another)"),
        "{fitted}"
    );
    // Joint ranges print as "from a to b", with no negative zero.
    let limits = text
        .lines()
        .find(|l| l.trim_start().starts_with("limits:"))
        .expect("a limits line");
    assert!(limits.contains("joint 1 from -11.2 to 0.0 deg"), "{limits}");
    assert!(!limits.contains("-0.0 deg"), "{limits}");

    let hexapod = load_experiment(&root("experiments/paper-table1.yaml"))
        .unwrap_or_else(|e| panic!("{e}"))
        .run()
        .unwrap_or_else(|e| panic!("{e}"));
    let text = hexapod.text();
    assert!(text.contains("= 1.82865, contracture"), "{text}");
    assert!(!text.contains("not in effect"), "{text}");
}
