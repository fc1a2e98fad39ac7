//! Forward dynamics of the assembled Kane DAE: consistency with inverse dynamics, agreement of
//! the back-ends, servo convergence and saturation, energy conservation, exact Jacobian.

mod common;

use nalgebra::Vector6;
use reductio::config::experiment::{load_experiment, Experiment, ResolvedDrive};
use reductio::dae::{jacobian_fd_error, solve, DaeProblem, Method, SolverOptions};
use reductio::runner::{mechanism, run_forward, run_inverse};
use reductio::system::{Drive, LegForceTable};
use std::path::Path;

fn experiment(name: &str) -> Experiment {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("experiments")
        .join(name);
    load_experiment(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// The first two actions of the Table 1 path only (keeps the debug-build test fast).
fn shortened(mut exp: Experiment, actions: usize) -> Experiment {
    exp.path = reductio::path::PlannedPath::new(
        exp.path.start,
        exp.path.pivot,
        exp.path.actions[..actions].to_vec(),
    );
    exp.checkpoints.retain(|c| c.action < actions);
    exp.checks.clear();
    exp
}

fn set_solver(exp: &mut Experiment, method: Method, rtol: f64) {
    let f = exp.forward.as_mut().expect("forward settings");
    f.solver = SolverOptions {
        method,
        rtol,
        atol: rtol * 1e-2,
        ..Default::default()
    };
}

#[test]
fn prescribed_legs_reproduce_inverse_dynamics_leg_forces() {
    // The whole Table 1 path at rtol 1e-8 (the experiment's own settings).
    let exp = experiment("forward-prescribed.yaml");
    let r = run_forward(&exp).unwrap_or_else(|e| panic!("{e}"));
    let f = r.forward.expect("forward report");
    assert!(
        f.inverse_consistency_rel <= 1e-5,
        "max relative difference {:e}",
        f.inverse_consistency_rel
    );
    assert!(f.max_position_error_mm < 1e-3 && f.max_leg_length_error_mm < 1e-3);
    // It is a real comparison: the leg forces change by tens of newtons along the path.
    let first = r.samples.first().expect("samples").leg_forces;
    let last = r.samples.last().expect("samples").leg_forces;
    assert!((last - first).amax() > 10.0);
}

#[test]
fn every_back_end_agrees_on_the_same_problem() {
    let base = shortened(experiment("forward-prescribed.yaml"), 2);
    let rtol = 1e-7;
    let mut runs = Vec::new();
    for method in Method::ALL.into_iter().filter(|m| m.is_available()) {
        let mut exp = base.clone();
        set_solver(&mut exp, method, rtol);
        let r = run_forward(&exp).unwrap_or_else(|e| panic!("{method}: {e}"));
        runs.push((method, r));
    }
    assert!(runs.len() >= 3, "diffsol's three methods at least");
    let scale = runs[0]
        .1
        .samples
        .iter()
        .map(|s| s.leg_forces.amax())
        .fold(0.0, f64::max);
    for (ma, a) in &runs {
        for (mb, b) in &runs {
            let diff = a
                .samples
                .iter()
                .zip(&b.samples)
                .map(|(x, y)| (x.leg_forces - y.leg_forces).amax())
                .fold(0.0, f64::max);
            // Tolerance-scaled: within 100 rtol of the force scale.
            assert!(
                diff <= 100.0 * rtol * scale,
                "{ma} vs {mb}: {diff:e} N of {scale:.1} N"
            );
        }
    }
}

#[test]
fn a_high_gain_servo_converges_to_the_path_and_reports_saturation() {
    let base = shortened(experiment("forward-servo.yaml"), 1);
    let mut errors = Vec::new();
    for kp in [2e5, 2e6] {
        let mut exp = base.clone();
        exp.forward.as_mut().expect("forward").drive = ResolvedDrive::Servo {
            kp_n_per_m: kp,
            kd_n_s_per_m: 0.03 * kp,
        };
        set_solver(&mut exp, Method::Bdf, 1e-7);
        let f = run_forward(&exp)
            .unwrap_or_else(|e| panic!("{e}"))
            .forward
            .expect("report");
        assert_eq!(f.saturated_samples, 0);
        errors.push(f.max_leg_length_error_mm);
    }
    // PD without feed-forward: the error falls like 1/K_p.
    assert!(errors[1] < 0.15 * errors[0], "{errors:?}");
    assert!(errors[1] < 0.1, "{errors:?} mm");

    // A leg force limit just above the load (about 40 N on leg 5 at the start): the command
    // enters the saturation, and the run says so and when.
    let mut exp = base.clone();
    exp.robot
        .stewart_mut()
        .expect("a Stewart platform")
        .max_force_n = 42.0;
    set_solver(&mut exp, Method::Bdf, 1e-6);
    let f = run_forward(&exp)
        .unwrap_or_else(|e| panic!("{e}"))
        .forward
        .expect("report");
    assert!(f.saturated_samples > 0, "{f:?}");
    assert!(f.first_saturation_s.is_some());
}

#[test]
fn energy_drift_of_free_motion_shrinks_with_the_tolerance() {
    // Conservative case: no leg forces (free motion), gravity and undamped passive muscles.
    let exp = experiment("forward-prescribed.yaml");
    let mech = mechanism(&exp);
    let table = LegForceTable {
        times: vec![0.0, 1.0],
        forces: vec![vec![0.0; 6]; 2],
    };
    let system =
        common::forward_system(&mech, &exp.path, Drive::LegForces(table), Vector6::zeros());
    let times: Vec<f64> = (0..=30).map(|i| i as f64 * 0.01).collect();
    let mut drifts = Vec::new();
    for rtol in [1e-5, 1e-7, 1e-9] {
        let o = SolverOptions {
            rtol,
            atol: rtol * 1e-2,
            ..Default::default()
        };
        let s = solve(&system, &o, &times).unwrap_or_else(|e| panic!("{e}"));
        let e0 = system.energy(&s.states[0]);
        let drift = s
            .states
            .iter()
            .map(|y| (system.energy(y) - e0).abs())
            .fold(0.0, f64::max);
        drifts.push(drift);
    }
    // 0.3 s of free fall exchanges about m g h = 5 kg * 9.81 * 0.44 m = 22 J.
    assert!(drifts[2] < drifts[0], "{drifts:?}");
    assert!(drifts[2] < 1e-4, "{drifts:?} J");
}

#[test]
fn the_forward_jacobian_is_exact() {
    let exp = experiment("forward-prescribed.yaml");
    let mech = mechanism(&exp);
    let inverse = run_inverse(&exp, |_, _| {}).unwrap_or_else(|e| panic!("{e}"));
    for drive in [
        Drive::PrescribedLegs {
            baumgarte_rate: 50.0,
        },
        Drive::Servo {
            kp: 1e6,
            kd: 1e4,
            max_force: 1500.0,
        },
    ] {
        let system = common::forward_system(&mech, &exp.path, drive, inverse.samples[0].leg_forces);
        // States along the path, including a rotating one, with a little perturbation.
        for (k, t) in [(0usize, 2.0), (2, 15.0), (3, 19.0)] {
            let s = exp.path.state(k, t);
            let mut y = reductio::system::encode(
                &s.pose,
                &s.twist,
                &s.accel,
                &inverse.samples[0].leg_forces,
            );
            y[7] += 1e-3;
            y[11] += 0.05;
            let err = jacobian_fd_error(&system, t, &y);
            assert!(err < 1e-6, "t = {t}: {err:e}");
            assert_eq!(system.size(), y.len());
        }
    }
}

/// Issue 15: a forward run reports its progress in samples as the solver passes them (the bar
/// of `reductio run` shows percent and time left from it), not only at the end.
#[test]
fn a_forward_run_reports_progress_in_samples_as_the_solver_advances() {
    let exp = shortened(experiment("forward-prescribed.yaml"), 1);
    let mut calls: Vec<(usize, usize)> = Vec::new();
    let results = exp
        .run_until_stop(|done, total| calls.push((done, total)))
        .unwrap_or_else(|e| panic!("{e}"));
    let total = results.series.samples.len();
    assert!(calls.len() > 10, "only {} progress calls", calls.len());
    assert!(calls.iter().all(|&(_, t)| t == total), "{calls:?}");
    assert!(calls.windows(2).all(|w| w[0].0 <= w[1].0), "not monotone");
    assert_eq!(calls.last(), Some(&(total, total)));
    // Reports in the middle of the solve, not only at its end.
    assert!(
        calls.iter().any(|&(d, _)| d > 0 && d < total / 2),
        "{calls:?}"
    );
}
