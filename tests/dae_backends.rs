//! Back-end tests of the generic DAE layer: reference solutions, closed forms, agreement
//! between back-ends, breakpoints, Jacobian checks and failures.

use nalgebra::DMatrix;
use reductio::dae::{
    jacobian_fd_error, solve, DaeProblem, DaeSolution, Method, SolverError, SolverOptions,
};

/// Back-ends compiled into this build.
fn methods() -> Vec<Method> {
    Method::ALL
        .into_iter()
        .filter(|m| m.is_available())
        .collect()
}

fn opts(method: Method, rtol: f64, atol: f64) -> SolverOptions {
    SolverOptions {
        method,
        rtol,
        atol,
        ..SolverOptions::default()
    }
}

fn run(p: &dyn DaeProblem, o: &SolverOptions, times: &[f64]) -> DaeSolution {
    match solve(p, o, times) {
        Ok(s) => s,
        Err(e) => panic!("{} failed: {e}", o.method),
    }
}

// ---------------------------------------------------------------------------------------
// Robertson's DAE.

/// y1' = -0.04 y1 + 1e4 y2 y3; y2' = 0.04 y1 - 1e4 y2 y3 - 3e7 y2^2; 0 = y1 + y2 + y3 - 1.
struct Robertson {
    /// Deliberately corrupt one Jacobian entry (for the FD check test).
    wrong_jacobian: bool,
}

impl DaeProblem for Robertson {
    fn size(&self) -> usize {
        3
    }
    fn is_differential(&self) -> Vec<bool> {
        vec![true, true, false]
    }
    fn initial_time(&self) -> f64 {
        0.0
    }
    fn initial_state(&self) -> Vec<f64> {
        // y3 is a (bad) guess; the consistent value is 0.
        vec![1.0, 0.0, 0.3]
    }
    fn rhs(&self, _t: f64, y: &[f64], f: &mut [f64]) {
        f[0] = -0.04 * y[0] + 1e4 * y[1] * y[2];
        f[1] = 0.04 * y[0] - 1e4 * y[1] * y[2] - 3e7 * y[1] * y[1];
        f[2] = y[0] + y[1] + y[2] - 1.0;
    }
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut DMatrix<f64>) {
        j[(0, 0)] = -0.04;
        j[(0, 1)] = 1e4 * y[2];
        j[(0, 2)] = 1e4 * y[1];
        j[(1, 0)] = 0.04;
        j[(1, 1)] = -1e4 * y[2] - 6e7 * y[1];
        j[(1, 2)] = -1e4 * y[1];
        j[(2, 0)] = 1.0;
        j[(2, 1)] = 1.0;
        j[(2, 2)] = 1.0;
        if self.wrong_jacobian {
            j[(1, 1)] = -1e4 * y[2] - 3e7 * y[1]; // forgot the factor 2
        }
    }
    fn abs_tolerance_scale(&self) -> Vec<f64> {
        vec![1.0, 1e-4, 1.0]
    }
}

const ROBERTSON: Robertson = Robertson {
    wrong_jacobian: false,
};

/// Reference values: t = 40 from the SUNDIALS/Hairer reference (10 digits); t = 0.4 and
/// t = 4e5 to 4-5 digits from the LSODE/CVODE example output.
const ROBERTSON_REF: [(f64, [f64; 3], f64); 3] = [
    (0.4, [9.851712e-01, 3.386380e-05, 1.479493e-02], 2e-4),
    (40.0, [0.7158270687, 9.185534764e-6, 0.2841637457], 2e-5),
    (4e5, [4.9394e-3, 1.9854e-8, 9.9506e-1], 2e-3),
];

#[test]
fn robertson_matches_reference_on_every_backend() {
    let times: Vec<f64> = ROBERTSON_REF.iter().map(|r| r.0).collect();
    for m in methods() {
        let sol = run(&ROBERTSON, &opts(m, 1e-7, 1e-9), &times);
        for (k, (t, yref, rel)) in ROBERTSON_REF.iter().enumerate() {
            for (i, yr) in yref.iter().enumerate() {
                let err = (sol.states[k][i] - yr).abs() / yr.abs();
                assert!(
                    err < *rel,
                    "{m}: y{} at t = {t}: {} vs {} (rel err {err:.2e})",
                    i + 1,
                    sol.states[k][i],
                    yr
                );
            }
            let sum: f64 = sol.states[k].iter().sum();
            assert!((sum - 1.0).abs() < 1e-9, "{m}: conservation at t = {t}");
        }
        assert!(sol.stats.steps > 10 && sol.stats.jacobian_evals > 0);
        assert!(sol.stats.lu_factorizations > 0 && sol.stats.rhs_evals > sol.stats.steps);
        assert_eq!(sol.stats.restarts, 0);
        println!("robertson {m}: {:?}", sol.stats);
    }
}

#[test]
fn first_output_at_t0_is_the_consistent_initial_state() {
    for m in methods() {
        let sol = run(&ROBERTSON, &opts(m, 1e-6, 1e-8), &[0.0, 1.0]);
        assert_eq!(sol.states[0][0], 1.0);
        assert!(
            sol.states[0][2].abs() < 1e-10,
            "{m}: y3(0) = {}",
            sol.states[0][2]
        );
        let only_t0 = run(&ROBERTSON, &opts(m, 1e-6, 1e-8), &[0.0]);
        assert!(only_t0.states[0][2].abs() < 1e-10, "{m}: only t0");
    }
}

// ---------------------------------------------------------------------------------------
// A stiff index-1 DAE with a closed-form solution.

/// y1' = -L (y1 - sin t) + cos t, y2' = -2 y2 + z - y1, 0 = w + w^3 - z - z^3, w = y1 + y2.
/// Solution: y1 = sin t + exp(-L t), y2 = exp(-t), z = y1 + y2.
struct ClosedForm;

const LAMBDA: f64 = 1e3;

impl ClosedForm {
    fn exact(t: f64) -> [f64; 3] {
        let y1 = t.sin() + (-LAMBDA * t).exp();
        let y2 = (-t).exp();
        [y1, y2, y1 + y2]
    }
}

impl DaeProblem for ClosedForm {
    fn size(&self) -> usize {
        3
    }
    fn is_differential(&self) -> Vec<bool> {
        vec![true, true, false]
    }
    fn initial_time(&self) -> f64 {
        0.0
    }
    fn initial_state(&self) -> Vec<f64> {
        vec![1.0, 1.0, 1.5] // z(0) = 2 exactly; 1.5 is a guess
    }
    fn rhs(&self, t: f64, y: &[f64], f: &mut [f64]) {
        let w = y[0] + y[1];
        f[0] = -LAMBDA * (y[0] - t.sin()) + t.cos();
        f[1] = -2.0 * y[1] + y[2] - y[0];
        f[2] = w + w * w * w - y[2] - y[2] * y[2] * y[2];
    }
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut DMatrix<f64>) {
        let w = y[0] + y[1];
        j.fill(0.0);
        j[(0, 0)] = -LAMBDA;
        j[(1, 0)] = -1.0;
        j[(1, 1)] = -2.0;
        j[(1, 2)] = 1.0;
        j[(2, 0)] = 1.0 + 3.0 * w * w;
        j[(2, 1)] = 1.0 + 3.0 * w * w;
        j[(2, 2)] = -1.0 - 3.0 * y[2] * y[2];
    }
}

fn output_grid(t_end: f64, n: usize) -> Vec<f64> {
    (0..=n).map(|k| t_end * k as f64 / n as f64).collect()
}

/// Max over outputs and components of |y - exact|.
fn closed_form_error(sol: &DaeSolution) -> f64 {
    let mut err = 0.0_f64;
    for (t, y) in sol.times.iter().zip(&sol.states) {
        let e = ClosedForm::exact(*t);
        for i in 0..3 {
            err = err.max((y[i] - e[i]).abs());
        }
    }
    err
}

#[test]
fn closed_form_dae_error_shrinks_with_tolerance() {
    let times = output_grid(5.0, 50);
    for m in methods() {
        let loose = closed_form_error(&run(&ClosedForm, &opts(m, 1e-4, 1e-6), &times));
        let tight = closed_form_error(&run(&ClosedForm, &opts(m, 1e-6, 1e-8), &times));
        println!("closed form {m}: error {loose:.2e} (rtol 1e-4) -> {tight:.2e} (rtol 1e-6)");
        assert!(loose < 1e-2, "{m}: loose error {loose:.2e}");
        assert!(tight < 1e-4, "{m}: tight error {tight:.2e}");
        assert!(tight < loose / 5.0, "{m}: {loose:.2e} -> {tight:.2e}");
    }
}

// ---------------------------------------------------------------------------------------
// Agreement between back-ends.

/// max_i |a_i - b_i| / (atol_i + rtol |b_i|) over all outputs.
fn scaled_distance(a: &DaeSolution, b: &DaeSolution, rtol: f64, atol: &[f64]) -> f64 {
    let mut d = 0.0_f64;
    for (ya, yb) in a.states.iter().zip(&b.states) {
        for i in 0..ya.len() {
            d = d.max((ya[i] - yb[i]).abs() / (atol[i] + rtol * yb[i].abs()));
        }
    }
    d
}

#[test]
fn backends_agree_with_each_other() {
    let (rtol, atol) = (1e-6, 1e-8);
    let rob_times = [0.4, 4.0, 40.0, 400.0];
    let cf_times = output_grid(5.0, 20);
    let rob: Vec<DaeSolution> = methods()
        .into_iter()
        .map(|m| run(&ROBERTSON, &opts(m, rtol, atol), &rob_times))
        .collect();
    let cf: Vec<DaeSolution> = methods()
        .into_iter()
        .map(|m| run(&ClosedForm, &opts(m, rtol, atol), &cf_times))
        .collect();
    let rob_atol: Vec<f64> = ROBERTSON
        .abs_tolerance_scale()
        .iter()
        .map(|s| atol * s)
        .collect();
    for i in 0..rob.len() {
        for j in 0..rob.len() {
            let d = scaled_distance(&rob[i], &rob[j], rtol, &rob_atol);
            assert!(
                d < 200.0,
                "robertson {} vs {}: {d:.1}",
                rob[i].method,
                rob[j].method
            );
            let d = scaled_distance(&cf[i], &cf[j], rtol, &[atol; 3]);
            assert!(
                d < 200.0,
                "closed form {} vs {}: {d:.1}",
                cf[i].method,
                cf[j].method
            );
        }
    }
}

// ---------------------------------------------------------------------------------------
// Breakpoints.

/// y' = z, 0 = z - (u(t) - y) with u = 0 before t = 1 and 1 after: a kink in y at t = 1.
struct Switch {
    declare_breakpoint: bool,
}

impl Switch {
    fn exact(t: f64) -> f64 {
        if t <= 1.0 {
            (-t).exp()
        } else {
            1.0 + ((-1.0_f64).exp() - 1.0) * (-(t - 1.0)).exp()
        }
    }
}

impl DaeProblem for Switch {
    fn size(&self) -> usize {
        2
    }
    fn is_differential(&self) -> Vec<bool> {
        vec![true, false]
    }
    fn initial_time(&self) -> f64 {
        0.0
    }
    fn initial_state(&self) -> Vec<f64> {
        vec![1.0, 0.0]
    }
    fn rhs(&self, t: f64, y: &[f64], f: &mut [f64]) {
        let u = if t < 1.0 { 0.0 } else { 1.0 };
        f[0] = y[1];
        f[1] = y[1] - (u - y[0]);
    }
    fn jacobian(&self, _t: f64, _y: &[f64], j: &mut DMatrix<f64>) {
        j[(0, 0)] = 0.0;
        j[(0, 1)] = 1.0;
        j[(1, 0)] = 1.0;
        j[(1, 1)] = 1.0;
    }
    fn breakpoints(&self) -> Vec<f64> {
        if self.declare_breakpoint {
            vec![1.0, 7.0] // 7 is outside the output range and must be ignored
        } else {
            Vec::new()
        }
    }
}

#[test]
fn breakpoint_restart_is_accurate() {
    let times = [0.5, 0.999, 1.0, 1.001, 1.5, 3.0];
    for m in methods() {
        let sol = run(
            &Switch {
                declare_breakpoint: true,
            },
            &opts(m, 1e-8, 1e-10),
            &times,
        );
        assert_eq!(sol.stats.restarts, 1, "{m}");
        // At the breakpoint itself the state is the restarted one, consistent with f(1, y).
        for (t, y) in times.iter().zip(&sol.states) {
            let e = Switch::exact(*t);
            assert!((y[0] - e).abs() < 1e-6, "{m}: y({t}) = {} vs {e}", y[0]);
            let u = if *t < 1.0 { 0.0 } else { 1.0 };
            // diffsol's SDIRK dense output of an algebraic component is only about
            // 3e-4 accurate in the first step after a restart (measured), BDF's is 1e-6.
            let z_tol = if m == Method::Bdf { 1e-6 } else { 1e-3 };
            assert!((y[1] - (u - y[0])).abs() < z_tol, "{m}: z({t}) = {}", y[1]);
        }
        // Without the breakpoint the jump of z at t = 1 must be stepped over (some
        // back-ends fail there): printed for information only.
        let plain = solve(
            &Switch {
                declare_breakpoint: false,
            },
            &opts(m, 1e-8, 1e-10),
            &times,
        );
        match plain {
            Ok(p) => println!(
                "switch {m}: {} steps with the breakpoint, {} without",
                sol.stats.steps, p.stats.steps
            ),
            Err(e) => println!(
                "switch {m}: {} steps with the breakpoint; without: {e}",
                sol.stats.steps
            ),
        }
    }
}

// ---------------------------------------------------------------------------------------
// Finite-difference Jacobian check.

#[test]
fn jacobian_fd_error_detects_wrong_jacobians() {
    let y = [0.7, 9e-6, 0.3];
    let good = jacobian_fd_error(&ROBERTSON, 0.0, &y);
    let bad = jacobian_fd_error(
        &Robertson {
            wrong_jacobian: true,
        },
        0.0,
        &y,
    );
    println!("robertson fd error: correct {good:.2e}, wrong {bad:.2e}");
    assert!(good < 1e-6, "correct Jacobian: {good:.2e}");
    assert!(bad > 1e-2, "wrong Jacobian: {bad:.2e}");
    let cf = jacobian_fd_error(&ClosedForm, 0.3, &ClosedForm::exact(0.3));
    assert!(cf < 1e-6, "closed form: {cf:.2e}");
    assert_eq!(jacobian_fd_error(&ClosedForm, 0.3, &[1.0]), f64::INFINITY);
}

// ---------------------------------------------------------------------------------------
// Failures.

#[cfg(not(feature = "sundials"))]
#[test]
fn ida_without_feature_is_unavailable() {
    let err = solve(&ROBERTSON, &SolverOptions::with_method(Method::Ida), &[1.0]);
    match err {
        Err(e @ SolverError::Unavailable { .. }) => {
            assert!(e.to_string().contains("--features sundials"), "{e}");
        }
        other => panic!("expected Unavailable, got {other:?}"),
    }
}

/// y' = y^2, y(0) = 1: y = 1 / (1 - t) blows up at t = 1. With `nan_after`, f is NaN
/// for t > nan_after instead.
struct BlowUp {
    nan_after: Option<f64>,
}

impl DaeProblem for BlowUp {
    fn size(&self) -> usize {
        1
    }
    fn is_differential(&self) -> Vec<bool> {
        vec![true]
    }
    fn initial_time(&self) -> f64 {
        0.0
    }
    fn initial_state(&self) -> Vec<f64> {
        vec![1.0]
    }
    fn rhs(&self, t: f64, y: &[f64], f: &mut [f64]) {
        f[0] = match self.nan_after {
            Some(tn) if t > tn => f64::NAN,
            _ => y[0] * y[0],
        };
    }
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut DMatrix<f64>) {
        j[(0, 0)] = 2.0 * y[0];
    }
}

#[test]
fn finite_time_blow_up_is_an_error_with_time() {
    for m in methods() {
        let err = match solve(&BlowUp { nan_after: None }, &opts(m, 1e-6, 1e-8), &[2.0]) {
            Ok(s) => panic!("{m}: blow-up integrated to {:?}", s.states),
            Err(e) => e,
        };
        let t = err.time().unwrap_or(f64::NAN);
        println!("blow-up {m}: {err}");
        assert!((0.9..=1.01).contains(&t), "{m}: {err}");
    }
}

#[test]
fn nan_rhs_is_an_error_with_time() {
    for m in methods() {
        let p = BlowUp {
            nan_after: Some(0.5),
        };
        let err = match solve(&p, &opts(m, 1e-6, 1e-8), &[0.25, 0.9]) {
            Ok(s) => panic!("{m}: NaN integrated to {:?}", s.states),
            Err(e) => e,
        };
        println!("nan {m}: {err}");
        let t = err.time().unwrap_or(f64::NAN);
        assert!((0.45..=0.55).contains(&t), "{m}: {err}");
        assert!(
            matches!(err, SolverError::NonFinite { component: 0, .. }),
            "{m}: {err}"
        );
    }
}

#[test]
fn step_limit_is_an_error_with_time() {
    for m in methods() {
        let o = SolverOptions {
            max_steps: Some(20),
            ..opts(m, 1e-6, 1e-8)
        };
        match solve(&ROBERTSON, &o, &[4e5]) {
            Err(SolverError::TooManySteps {
                time, max_steps, ..
            }) => {
                assert_eq!(max_steps, 20);
                assert!(time > 0.0 && time < 4e5, "{m}: t = {time}");
            }
            other => panic!("{m}: expected TooManySteps, got {other:?}"),
        }
    }
}

#[test]
fn invalid_inputs_are_rejected() {
    let o = SolverOptions::default();
    for times in [&[][..], &[2.0, 1.0], &[-1.0, 1.0], &[f64::NAN]] {
        assert!(
            matches!(
                solve(&ROBERTSON, &o, times),
                Err(SolverError::InvalidOptions { .. })
            ),
            "{times:?}"
        );
    }
    for bad in [
        SolverOptions {
            rtol: 0.0,
            ..o.clone()
        },
        SolverOptions {
            atol: f64::NAN,
            ..o.clone()
        },
        SolverOptions {
            max_steps: Some(0),
            ..o.clone()
        },
        SolverOptions {
            initial_step: Some(-1.0),
            ..o.clone()
        },
    ] {
        assert!(matches!(
            solve(&ROBERTSON, &bad, &[1.0]),
            Err(SolverError::InvalidOptions { .. })
        ));
    }
}

#[test]
fn initial_step_option_is_used() {
    for m in methods() {
        let o = SolverOptions {
            initial_step: Some(1e-8),
            ..opts(m, 1e-6, 1e-8)
        };
        let sol = run(&ROBERTSON, &o, &[40.0]);
        let err = (sol.states[0][0] - 0.7158270687).abs();
        assert!(err < 1e-4, "{m}: {err:.2e}");
    }
}
