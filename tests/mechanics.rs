//! Physics tests of the mechanics layer: Jacobian (Eq. 9), equilibrium, an analytic single-muscle
//! case, power balance along a path, and the paper's Eqs. 5 and 7.

mod common;

use common::{advance, hexapod, mechanism, params, unlimited, Rng};
use nalgebra::{Matrix3, Matrix6, UnitQuaternion, Vector3, Vector6};
use reductio::mechanics::inverse::{Mechanism, Muscle};
use reductio::mechanics::muscle_path::MusclePath;
use reductio::mechanics::pose::{Pose, Twist};
use reductio::mechanics::rigid_body::MassProperties;
use reductio::mechanics::skew;
use reductio::muscle::zajac::ZajacPassive;
use reductio::path::{Action, Motion, PlannedPath, Profile};

#[test]
fn leg_jacobian_matches_finite_differences_of_leg_lengths() {
    let g = hexapod();
    common::assert_leg_jacobian_matches_finite_differences(&g, 7);
}

#[test]
fn inverse_kinematics_is_consistent_with_joint_geometry_and_symmetry() {
    let g = hexapod();
    let mut rng = Rng(11);
    for _ in 0..20 {
        let pose = rng.pose();
        let lengths = g.leg_lengths(&pose);
        let k = g.kinematics(&pose);
        for i in 0..6 {
            let world = pose.position + pose.rotation * g.platform[i];
            assert!(((world - g.base[i]).norm() - lengths[i]).abs() < 1e-15);
            assert!((k.lengths[i] - lengths[i]).abs() < 1e-15);
            assert!((k.directions[i].norm() - 1.0).abs() < 1e-14);
        }
    }
    // The generator's three-fold symmetry: turning a pose by 120 deg about X (both frames) moves
    // every leg's length to the leg two places on.
    let turn =
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 2.0 * std::f64::consts::PI / 3.0);
    let pose = rng.pose();
    let turned = Pose {
        position: turn * pose.position,
        rotation: turn * pose.rotation * turn.inverse(),
    };
    let a = g.leg_lengths(&pose);
    let b = g.leg_lengths(&turned);
    for i in 0..6 {
        assert!(
            (a[i] - b[(i + 2) % 6]).abs() < 1e-14,
            "leg {i}: {} vs {}",
            a[i],
            b[(i + 2) % 6]
        );
    }
}

#[test]
fn muscle_lengthening_speed_matches_finite_differences() {
    let m = mechanism(Vector3::zeros());
    let mut rng = Rng(3);
    for _ in 0..30 {
        let pose = rng.pose();
        let twist = rng.twist();
        for muscle in &m.muscles {
            let s = muscle.path.evaluate(&pose, &twist).expect("non-degenerate");
            let h = 1e-6;
            let lp = muscle
                .path
                .evaluate(&advance(&pose, &twist, h), &twist)
                .expect("ok")
                .length;
            let lm = muscle
                .path
                .evaluate(&advance(&pose, &twist, -h), &twist)
                .expect("ok")
                .length;
            assert!(((lp - lm) / (2.0 * h) - s.speed).abs() < 1e-8);
            // The unit wrench's power on u is -dL/dt.
            assert!((s.unit_wrench().dot(&twist.as_vector()) + s.speed).abs() < 1e-14);
        }
    }
}

#[test]
fn static_equilibrium_holds_about_an_independent_point() {
    // At rest, J^T F_a + G + F_m = 0. Check it with forces and moments rebuilt from the world
    // points, about B's origin (not A's, where the solver works).
    let m = mechanism(Vector3::new(0.0, 0.0, -9.81));
    let mut rng = Rng(5);
    for _ in 0..20 {
        common::assert_static_equilibrium_about_b_origin(&m, &hexapod(), &rng.pose(), 0.3);
    }
}

#[test]
fn one_muscle_along_the_axis_loads_every_leg_equally() {
    // One muscle from (0.3, 0, 0) in B to A's origin, along X; no gravity. By the hexapod's
    // symmetry each leg carries F_i = f L_leg / (6 * 0.2 m), pushing (positive), where 0.2 m is
    // the axial distance between the joint planes and f the Zajac tension at L_mt = 0.3 m.
    let prm = params(500.0, 0.2, 0.0, 0.0);
    let m = Mechanism {
        actuation: unlimited(hexapod()),
        body: MassProperties {
            mass: 5.0,
            com: Vector3::zeros(),
            inertia_com: Matrix3::identity() * 0.02,
        },
        gravity: Vector3::zeros(),
        muscles: vec![Muscle {
            name: "axial".into(),
            path: MusclePath::straight(Vector3::new(0.3, 0.0, 0.0), Vector3::zeros(), 0.0),
            law: Box::new(ZajacPassive { params: prm }),
            excitation: Default::default(),
        }],
    };
    let id = m
        .inverse_dynamics(0.0, &Pose::identity(), &Twist::zero(), &Twist::zero(), &[])
        .expect("regular");
    // Hand-derived: L_m = L_mt = 0.3 m = 1.5 L0, no pennation, f = 1.3 F0 atan(0.1 (1.5 - 0.22)^10).
    let f = 1.3 * 500.0 * (0.1f64 * 1.28f64.powi(10)).atan();
    assert!((id.muscles.outputs[0].tension - f).abs() < 1e-9 * f);
    // Leg length at the reduced pose: axial 0.2 m and the chord between joints at -10 and -50 deg.
    let chord = (Vector3::new(
        0.0,
        0.15 * (-10f64).to_radians().cos(),
        0.15 * (-10f64).to_radians().sin(),
    ) - Vector3::new(
        0.0,
        0.13 * (-50f64).to_radians().cos(),
        0.13 * (-50f64).to_radians().sin(),
    ))
    .norm();
    let leg = (0.2f64 * 0.2 + chord * chord).sqrt();
    let expected = f * leg / (6.0 * 0.2);
    for i in 0..6 {
        assert!(
            (id.leg_forces[i] - expected).abs() < 1e-9 * expected,
            "leg {}: {} N, expected {} N",
            i + 1,
            id.leg_forces[i],
            expected
        );
    }
}

#[test]
fn with_the_centre_of_mass_at_the_origin_m_and_c_are_the_papers_eqs_5_and_7() {
    let mut rng = Rng(13);
    let inertia = Matrix3::new(
        0.03, 0.002, 0.001, 0.002, 0.025, -0.001, 0.001, -0.001, 0.027,
    );
    let body = MassProperties {
        mass: 4.0,
        com: Vector3::zeros(),
        inertia_com: inertia,
    };
    for _ in 0..10 {
        let pose = rng.pose();
        let twist = rng.twist();
        let r = pose.rotation.to_rotation_matrix();
        let i_b = r.matrix() * inertia * r.matrix().transpose(); // Eq. 6
        let mut m5 = Matrix6::zeros();
        m5.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Matrix3::identity() * 4.0));
        m5.fixed_view_mut::<3, 3>(3, 3).copy_from(&i_b);
        let mut c7 = Matrix6::zeros();
        c7.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(skew(&twist.angular) * i_b));
        assert!((body.mass_matrix(&pose) - m5).amax() < 1e-15);
        assert!((body.velocity_matrix(&pose, &twist) - c7).amax() < 1e-15);
    }
}

#[test]
fn velocity_matrix_times_u_is_the_velocity_term_for_an_offset_centre_of_mass() {
    let m = mechanism(Vector3::zeros());
    let mut rng = Rng(17);
    for _ in 0..10 {
        let pose = rng.pose();
        let twist = rng.twist();
        let cu = m.body.velocity_matrix(&pose, &twist) * twist.as_vector();
        assert!((cu - m.body.velocity_term(&pose, &twist)).amax() < 1e-14);
        // The mass matrix is symmetric positive definite.
        let mm = m.body.mass_matrix(&pose);
        assert!((mm - mm.transpose()).amax() < 1e-15);
        assert!(mm.symmetric_eigenvalues().min() > 0.0);
    }
}

#[test]
fn leg_power_balances_kinetic_energy_muscle_and_gravity_power_along_a_path() {
    // sum F_a,i dL_i/dt = dT/dt + sum f_k dL_k/dt - m g . v_com, along a fast path with
    // accelerations (quintic profiles), a rotation about an off-centre pivot and an offset COM.
    let m = mechanism(Vector3::new(0.0, 0.0, -9.81));
    let act = |motion, amount, speed| Action {
        label: String::new(),
        motion,
        amount,
        speed,
        profile: Profile::Quintic,
    };
    let path = PlannedPath::new(
        Pose::identity(),
        Vector3::new(-0.05, 0.01, 0.0),
        vec![
            act(
                Motion::Translate(nalgebra::Unit::new_normalize(Vector3::new(-1.0, 0.3, 0.1))),
                0.02,
                0.2,
            ),
            act(
                Motion::Rotate(nalgebra::Unit::new_normalize(Vector3::new(0.2, 0.1, 1.0))),
                0.4,
                3.0,
            ),
            act(Motion::Rotate(Vector3::x_axis()), 0.4, 3.0),
        ],
    );
    let ke = |t: f64| {
        let s = path.state_at(t);
        m.body.kinetic_energy(&s.pose, &s.twist)
    };
    let h = 1e-5;
    let mut checked = 0;
    let mut inertia_share = 0.0f64;
    for k in 0..path.actions.len() {
        let (t0, t1) = path.action_interval(k);
        for j in 1..20 {
            let t = t0 + (t1 - t0) * j as f64 / 20.0;
            let s = path.state(k, t);
            let id = m
                .inverse_dynamics(0.0, &s.pose, &s.twist, &s.accel, &[])
                .expect("regular");
            let leg_rates = id.legs.jacobian * s.twist.as_vector();
            let leg_power = id.leg_forces.dot(&leg_rates);
            let dt_ke = (ke(t + h) - ke(t - h)) / (2.0 * h);
            let muscle_power: f64 = id
                .muscles
                .paths
                .iter()
                .zip(&id.muscles.outputs)
                .map(|(p, o)| o.tension * p.speed)
                .sum();
            let gravity_power =
                m.body.mass * m.gravity.dot(&m.body.com_velocity(&s.pose, &s.twist));
            let scale = leg_power.abs() + dt_ke.abs() + muscle_power.abs() + gravity_power.abs();
            let residual = leg_power - (dt_ke + muscle_power - gravity_power);
            inertia_share = inertia_share.max(dt_ke.abs() / scale);
            assert!(
                residual.abs() < 1e-6 * scale,
                "t = {t}: residual {residual:e} of {scale:e}"
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 57);
    assert!(
        inertia_share > 0.05,
        "the case must exercise inertia: {inertia_share}"
    );
}

#[test]
fn path_actions_chain_and_hit_their_amounts() {
    let act = |motion, amount, speed, profile| Action {
        label: String::new(),
        motion,
        amount,
        speed,
        profile,
    };
    let path = PlannedPath::new(
        Pose::identity(),
        Vector3::zeros(),
        vec![
            act(
                Motion::Translate(-Vector3::x_axis()),
                0.02,
                0.005,
                Profile::Constant,
            ),
            act(
                Motion::Translate(Vector3::y_axis()),
                0.04,
                0.005,
                Profile::Trapezoidal { accel_time_s: 0.5 },
            ),
            act(
                Motion::Rotate(Vector3::z_axis()),
                30f64.to_radians(),
                8f64.to_radians(),
                Profile::Quintic,
            ),
        ],
    );
    assert!((path.action_interval(0).1 - 4.0).abs() < 1e-12);
    assert!((path.action_interval(1).1 - path.action_interval(1).0 - 8.5).abs() < 1e-12);
    let end = path.state(1, path.action_interval(1).1);
    assert!((end.pose.position - Vector3::new(-0.02, 0.04, 0.0)).norm() < 1e-15);
    assert!(end.twist.linear.norm() < 1e-15);
    let end = path.state(2, path.duration());
    assert!((end.pose.fixed_xyz_angles()[2] - 30f64.to_radians()).abs() < 1e-12);
    // Rotation about A's origin leaves A's origin in place.
    assert!((end.pose.position - Vector3::new(-0.02, 0.04, 0.0)).norm() < 1e-15);
    // Samples include both ends of every action and never go backwards.
    let samples = path.samples(100.0);
    for k in 0..3 {
        let (t0, t1) = path.action_interval(k);
        assert!(samples.iter().any(|s| s.action == k && s.time == t0));
        assert!(samples.iter().any(|s| s.action == k && s.time == t1));
    }
    assert!(samples.windows(2).all(|w| w[1].time >= w[0].time));
    // Speed profiles: the quintic's peak speed is the action speed; accelerations are finite.
    let (t0, t1) = path.action_interval(2);
    let mid = path.state(2, 0.5 * (t0 + t1));
    assert!((mid.twist.angular.norm() - 8f64.to_radians()).abs() < 1e-12);
    // Progress-time inversion.
    let t = path.progress_time(1, 0.01);
    assert!((path.state(1, t).progress - 0.01).abs() < 1e-12);
    let _ = Vector6::<f64>::zeros();
}
