//! The robot as the paper built it (a fixing support placing the platform beside the bone), the
//! feasibility map of Eq. 2 on a case solved by hand, and the `independent` reading of Table 1.

mod common;

use common::{mechanism, Rng};
use nalgebra::{UnitQuaternion, Vector3};
use reductio::config::robot::load_robot;
use reductio::feasibility::{evaluate, MuscleStretch, Targets};
use reductio::mechanics::pose::Pose;
use reductio::path::{Action, Motion, PlannedPath, Profile, Sequence};
use std::path::Path;

fn support_robot() -> reductio::config::robot::Robot {
    load_robot(Path::new("models/hexapod-support-arm.yaml")).expect("the shipped robot loads")
}

/// The platform's joints in B and A (after the fixing support).
fn placed(r: &reductio::config::robot::Robot) -> &reductio::mechanics::stewart::StewartGeometry {
    &r.stewart().expect("a Stewart platform").geometry
}

/// The joints in the robot frame S (before the fixing support).
fn frame(r: &reductio::config::robot::Robot) -> &reductio::mechanics::stewart::StewartGeometry {
    r.robot_frame_geometry.as_ref().expect("a Stewart platform")
}

#[test]
fn the_support_places_both_rings_by_one_rigid_transform() {
    let r = support_robot();
    let s = r.fixing_support.as_ref().expect("a fixing support");
    let o = Vector3::from(s.offset_m);
    assert!((o - Vector3::new(0.0, 0.25, 0.0)).norm() < 1e-15);
    for i in 0..6 {
        // No rotation declared: every joint is its ring joint moved by the offset.
        assert!((placed(&r).base[i] - frame(&r).base[i] - o).norm() < 1e-15);
        assert!((placed(&r).platform[i] - frame(&r).platform[i] - o).norm() < 1e-15);
    }
    // Legs at the reduced pose are those of the ring robot: the platform is only moved.
    let ring = frame(&r).leg_lengths(&Pose::identity());
    let on_bone = placed(&r).leg_lengths(&Pose::identity());
    assert!((ring - on_bone).amax() < 1e-15);
    // Moving the offset moves the joints and nothing else.
    let moved = r.with_support_offset([0.0, 0.1, 0.05]);
    assert!(
        (placed(&moved).base[3] - frame(&r).base[3] - Vector3::new(0.0, 0.1, 0.05)).norm() < 1e-15
    );
    assert_eq!(moved.body, r.body);
}

#[test]
fn a_rotated_support_keeps_leg_lengths_at_the_reduced_pose_and_rotates_the_joints() {
    let r = support_robot();
    let turn = [0.0, 0.0, 30f64.to_radians()];
    let mut rotated = r.clone();
    let support = reductio::config::robot::FixingSupport {
        offset_m: [0.0, 0.25, 0.0],
        rotation_rad: turn,
    };
    rotated.stewart_mut().expect("a Stewart platform").geometry = support.place(frame(&r));
    let rz = UnitQuaternion::from_euler_angles(0.0, 0.0, turn[2]);
    for i in 0..6 {
        let want = Vector3::new(0.0, 0.25, 0.0) + rz * frame(&r).platform[i];
        assert!((placed(&rotated).platform[i] - want).norm() < 1e-15);
    }
    let a = placed(&rotated).leg_lengths(&Pose::identity());
    let b = frame(&r).leg_lengths(&Pose::identity());
    assert!((a - b).amax() < 1e-14);
}

#[test]
fn support_robot_jacobian_matches_finite_differences() {
    let g = placed(&support_robot()).clone();
    common::assert_leg_jacobian_matches_finite_differences(&g, 17);
}

#[test]
fn support_robot_static_equilibrium_about_b_origin() {
    // At rest J^T F_a + G + F_m = 0; rebuilt from world points about B's origin (the solver
    // works about A's origin), on the support-arm robot with its own moving body.
    let r = support_robot();
    let mut m = mechanism(Vector3::new(0.0, 0.0, -9.81));
    m.actuation = r.actuation.clone();
    m.body = r.body.clone();
    let mut rng = Rng(23);
    for _ in 0..20 {
        common::assert_static_equilibrium_about_b_origin(&m, placed(&r), &rng.pose(), 0.5);
    }
}

#[test]
fn robot_file_round_trips_through_the_writer() {
    let r = support_robot().with_support_offset([0.0, 0.2, 0.0]);
    let text = r
        .to_yaml("test header", "written by the test", None)
        .expect("writes");
    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("robot.yaml");
    std::fs::write(&file, text).expect("write");
    let back = load_robot(&file).expect("reloads");
    for i in 0..6 {
        assert!((placed(&back).base[i] - placed(&r).base[i]).norm() < 1e-9);
        assert!((placed(&back).platform[i] - placed(&r).platform[i]).norm() < 1e-9);
    }
    assert_eq!(back.fixing_support, r.fixing_support);
    assert_eq!(back.body.mass, r.body.mass);
}

#[test]
fn feasibility_matches_the_case_solved_by_hand() {
    // No pennation, a muscle along the axis: L_mt = L + x. With L_ts solved so that the 20 mm
    // force is exactly 230 N:  230 = 1.3 F0 atan(0.1 (x20 - 0.22)^10)  gives
    //   x20 = 0.22 + (10 tan(230 / (1.3 F0)))^(1/10),   L_m(10 mm) = x20 L0 - 0.01 m,
    //   f10 = 1.3 F0 atan(0.1 (x20 - 0.01/L0 - 0.22)^10).
    // F0 = 1000 N, L0 = 0.1 m: x20 = 1.27983, f10 = 86.146 N: inside 80 N ± 15 %.
    let (f0, l0, l) = (1000.0f64, 0.1f64, 0.3f64);
    let stretch = MuscleStretch {
        pennation_rad: 0.0,
        length_start_m: l,
        length_near_m: l + 0.01,
        length_far_m: l + 0.02,
    };
    let x20 = 0.22 + (10.0 * (230.0 / (1.3 * f0)).tan()).powf(0.1);
    let f10 = 1.3 * f0 * (0.1 * (x20 - 0.01 / l0 - 0.22).powi(10)).atan();
    assert!(
        (x20 - 1.27983).abs() < 1e-5 && (f10 - 86.146).abs() < 0.001,
        "{x20} {f10}"
    );
    let p = evaluate(&stretch, &Targets::PAPER, f0, l0);
    let near = p.near_force_n.expect("reachable");
    assert!((near - f10).abs() < 1e-8 * f10, "{near} vs {f10}");
    // Slack offset: L_mt(0) - L_ts = L_m(20 mm) - 20 mm.
    let offset = p.slack_offset_m.expect("reachable");
    assert!((offset - (x20 * l0 - 0.02)).abs() < 1e-10, "{offset}");
    assert!(p.feasible);
    // Delp's short-head fibre length on the same line: f10 = 1.3 F0 atan(0.1 (x20 - 0.01/0.173 -
    // 0.22)^10) with F0 = 804 N is about 130 N, outside the band.
    let (f0, l0) = (804.0f64, 0.173f64);
    let x20 = 0.22 + (10.0 * (230.0 / (1.3 * f0)).tan()).powf(0.1);
    let f10 = 1.3 * f0 * (0.1 * (x20 - 0.01 / l0 - 0.22).powi(10)).atan();
    let q = evaluate(&stretch, &Targets::PAPER, f0, l0);
    assert!((q.near_force_n.expect("reachable") - f10).abs() < 1e-8 * f10);
    assert!(f10 > 120.0 && !q.feasible, "{f10}");
    // Too weak to reach 230 N at any slack length (1.3 F0 pi/2 < 230 N): no solution.
    let weak = evaluate(&stretch, &Targets::PAPER, 100.0, 0.1);
    assert!(weak.near_force_n.is_none() && !weak.feasible);
}

#[test]
fn independent_sequence_starts_every_action_from_the_start_pose() {
    let actions = vec![
        Action {
            label: "stretch".into(),
            motion: Motion::Translate(-Vector3::x_axis()),
            amount: 0.02,
            speed: 0.005,
            profile: Profile::Constant,
        },
        Action {
            label: "rotate".into(),
            motion: Motion::Rotate(Vector3::z_axis()),
            amount: 0.5,
            speed: 0.14,
            profile: Profile::Constant,
        },
    ];
    let start = Pose::identity();
    let cumulative = PlannedPath::with_sequence(
        start,
        Vector3::zeros(),
        actions.clone(),
        Sequence::Cumulative,
    );
    let independent =
        PlannedPath::with_sequence(start, Vector3::zeros(), actions, Sequence::Independent);
    let (t1, _) = independent.action_interval(1);
    assert!((cumulative.state(1, t1).pose.position.x + 0.02).abs() < 1e-12);
    assert!(independent.state(1, t1).pose.position.norm() < 1e-15);
    // The rotation about the fragment's own origin then moves no point of the axis.
    let end = independent.state(1, independent.duration()).pose;
    assert!(end.position.norm() < 1e-15);
    assert!((end.rotation.angle() - 0.5).abs() < 1e-12);
}
