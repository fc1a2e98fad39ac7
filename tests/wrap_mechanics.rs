//! Mechanics of wrapping paths: the speed is the derivative of the length (finite differences),
//! the wrench is `-f ∂L/∂u`, and on the Rajagopal 2016 model (13 muscles, 10 with a wrap
//! cylinder) the forward DAE's Jacobian is exact and the leg power balances.

mod common;

use common::{advance, Rng};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use reductio::config::experiment::{load_experiment, Experiment};
use reductio::config::model::load_model;
use reductio::dae::jacobian_fd_error;
use reductio::mechanics::muscle_path::{MusclePath, PathPoint};
use reductio::mechanics::pose::Pose;
use reductio::mechanics::wrap::{Fragment, Quadrant, WrapCylinder};
use reductio::runner::{mechanism, run_inverse};
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The wrapped model with the forward-prescribed experiment's robot and path.
fn rajagopal_experiment() -> Experiment {
    let mut exp = load_experiment(&root().join("experiments/forward-prescribed.yaml"))
        .unwrap_or_else(|e| panic!("{e}"));
    exp.model = load_model(&root().join("models/femur-lower-middle-rajagopal.yaml"))
        .unwrap_or_else(|e| panic!("{e}"));
    exp
}

/// A path B -> A over a cylinder on A (axis along Y, like the condyles'), and one over a
/// cylinder on B restricted to its -y side (forced the long way round).
fn hand_made() -> Vec<MusclePath> {
    let pt = |fragment, x: f64, y: f64, z: f64| PathPoint {
        fragment,
        location: Vector3::new(x, y, z),
    };
    let on_a = WrapCylinder {
        name: "a".into(),
        fragment: Fragment::Distal,
        centre: Vector3::new(-0.15, 0.0, 0.0),
        axes: Matrix3::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, -1.0, 0.0),
        radius: 0.03,
        length: 0.1,
        quadrant: Quadrant::All,
        active: true,
        range: (0, 2),
    };
    let on_b = WrapCylinder {
        name: "b".into(),
        fragment: Fragment::Proximal,
        centre: Vector3::new(0.05, 0.0, -0.02),
        axes: Matrix3::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, -1.0, 0.0),
        radius: 0.02,
        length: 0.2,
        quadrant: Quadrant::Half {
            axis: 1,
            positive: false,
        },
        active: true,
        range: (0, 1),
    };
    vec![
        MusclePath::new(
            vec![
                pt(Fragment::Proximal, 0.2, 0.0, -0.02),
                pt(Fragment::Distal, -0.2, 0.0, 0.0),
                pt(Fragment::Distal, -0.25, 0.01, -0.03),
            ],
            Some(on_a),
            0.01,
        )
        .unwrap(),
        MusclePath::new(
            vec![
                pt(Fragment::Proximal, 0.2, 0.0, -0.03),
                pt(Fragment::Distal, -0.1, 0.0, -0.035),
            ],
            Some(on_b),
            0.0,
        )
        .unwrap(),
    ]
}

/// dL/dt against central differences of L along the twist, at poses where the path wraps.
fn check_speeds(paths: &[MusclePath], seed: u64, poses: usize) -> usize {
    let mut rng = Rng(seed);
    let mut wrapped = 0;
    for _ in 0..poses {
        let pose = Pose {
            position: rng.vector(0.01),
            rotation: UnitQuaternion::from_scaled_axis(rng.vector(0.15)),
        };
        let twist = rng.twist();
        for path in paths {
            let s = path.evaluate(&pose, &twist).expect("regular");
            let h = 1e-7;
            let (p, m) = (advance(&pose, &twist, h), advance(&pose, &twist, -h));
            let (sp, sm) = (
                path.evaluate(&p, &twist).unwrap(),
                path.evaluate(&m, &twist).unwrap(),
            );
            // Skip the rare sample that straddles a wrap switch (the length is not smooth there).
            if sp.wrapped != s.wrapped || sm.wrapped != s.wrapped {
                continue;
            }
            wrapped += usize::from(s.wrapped);
            let fd = (sp.length - sm.length) / (2.0 * h);
            assert!(
                (fd - s.speed).abs() < 1e-6 * (1.0 + s.speed.abs()),
                "fd {fd} vs {} (wrapped {})",
                s.speed,
                s.wrapped
            );
            assert!((s.unit_wrench().dot(&twist.as_vector()) + s.speed).abs() < 1e-14);
        }
    }
    wrapped
}

#[test]
fn wrapped_speed_is_the_derivative_of_the_wrapped_length() {
    let paths = hand_made();
    let wrapped = check_speeds(&paths, 17, 40);
    assert!(wrapped > 20, "the cases must wrap: {wrapped}");
}

#[test]
fn rajagopal_speeds_match_finite_differences() {
    let exp = rajagopal_experiment();
    let paths: Vec<MusclePath> = exp.model.muscles.iter().map(|m| m.path()).collect();
    assert_eq!(paths.len(), 13);
    let wrapped = check_speeds(&paths, 23, 30);
    assert!(wrapped > 30, "{wrapped} wrapped samples");
}

#[test]
fn rajagopal_forward_jacobian_is_exact_while_wrapping() {
    let exp = rajagopal_experiment();
    let mech = mechanism(&exp);
    let inverse = run_inverse(&exp, |_, _| {}).unwrap_or_else(|e| panic!("{e}"));
    let system = common::forward_system(
        &mech,
        &exp.path,
        common::PRESCRIBED_LEGS,
        inverse.samples[0].leg_forces,
    );
    let mut wrapped = 0;
    for (k, t) in [(0usize, 2.0), (2, 15.0), (3, 19.0)] {
        let s = exp.path.state(k, t);
        for m in &mech.muscles {
            wrapped += usize::from(m.path.evaluate(&s.pose, &s.twist).unwrap().wrapped);
        }
        let mut y =
            reductio::system::encode(&s.pose, &s.twist, &s.accel, &inverse.samples[0].leg_forces);
        y[7] += 1e-3;
        y[11] += 0.05;
        let err = jacobian_fd_error(&system, t, &y);
        // The same check on the straight model gives < 1e-6; through OpenSim's wrap
        // construction (acos of nearly parallel radii, normals of nearly parallel vectors) the
        // difference quotient is noisier: 1.8e-6 measured at t = 15 s. A wrong entry gives O(1).
        println!("t = {t}: jacobian_fd_error {err:e}");
        assert!(err < 1e-5, "t = {t}: {err:e}");
    }
    assert!(
        wrapped >= 3,
        "{wrapped} wrapped paths at the checked states"
    );
}

#[test]
fn rajagopal_leg_power_balances_with_wrapping() {
    // sum F_a,i dL_i/dt = dT/dt + sum f_k dL_k/dt - m g . v_com, with dL_k/dt from finite
    // differences of the wrapped lengths along the path (not from the path's own speed).
    let exp = rajagopal_experiment();
    let m = mechanism(&exp);
    let path = &exp.path;
    let h = 1e-6;
    let mut checked = 0;
    let mut wrapped = 0;
    for k in 0..path.actions.len() {
        let (t0, t1) = path.action_interval(k);
        for j in 1..10 {
            let t = t0 + (t1 - t0) * j as f64 / 10.0;
            let s = path.state(k, t);
            let id = m
                .inverse_dynamics(t, &s.pose, &s.twist, &s.accel, &[])
                .expect("regular");
            let leg_power = id.leg_forces.dot(&(id.legs.jacobian * s.twist.as_vector()));
            let ke = |t: f64| {
                let s = path.state(k, t);
                m.body.kinetic_energy(&s.pose, &s.twist)
            };
            let dt_ke = (ke(t + h) - ke(t - h)) / (2.0 * h);
            let (sp, sm) = (path.state(k, t + h), path.state(k, t - h));
            let mut muscle_power = 0.0;
            let mut smooth = true;
            for (muscle, o) in m.muscles.iter().zip(&id.muscles.outputs) {
                let (a, b) = (
                    muscle.path.evaluate(&sp.pose, &sp.twist).unwrap(),
                    muscle.path.evaluate(&sm.pose, &sm.twist).unwrap(),
                );
                smooth &= a.wrapped == b.wrapped;
                wrapped += usize::from(a.wrapped);
                muscle_power += o.tension * (a.length - b.length) / (2.0 * h);
            }
            if !smooth {
                continue;
            }
            let gravity_power =
                m.body.mass * m.gravity.dot(&m.body.com_velocity(&s.pose, &s.twist));
            let scale = leg_power.abs() + dt_ke.abs() + muscle_power.abs() + gravity_power.abs();
            let residual = leg_power - (dt_ke + muscle_power - gravity_power);
            assert!(
                residual.abs() < 1e-5 * scale,
                "t = {t}: residual {residual:e} of {scale:e}"
            );
            checked += 1;
        }
    }
    assert!(checked > 30, "{checked}");
    assert!(wrapped > 50, "{wrapped}");
}
