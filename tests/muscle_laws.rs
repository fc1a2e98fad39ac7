//! The pluggable muscle laws: curves (value, derivative, integral), every law's exact partials
//! against finite differences, energy balance along a stretch-hold-release path, the stiff-tendon
//! limit, robust initial states, and per-muscle laws in the model YAML.

mod common;

use common::params;
use reductio::config::model::{resolve_model, ModelFile};
use reductio::config::parse_yaml;
use reductio::muscle::curves::{
    Curve, DeGroote2016ForceVelocity, Thelen2003ActiveForceLength, Thelen2003TendonCurve,
    ZajacPassiveCurve,
};
use reductio::muscle::elastic_tendon::{ElasticTendon, ElasticTendonParameters};
use reductio::muscle::elastic_tendon_damped::{ElasticTendonDamped, ElasticTendonDampedParameters};
use reductio::muscle::excitation::Excitation;
use reductio::muscle::kelvin_voigt::{KelvinVoigtParameters, ZajacKelvinVoigt};
use reductio::muscle::registry::LAWS;
use reductio::muscle::thelen2003::{Thelen2003Active, Thelen2003Parameters};
use reductio::muscle::thelen2003_passive::Thelen2003PassiveParameters;
use reductio::muscle::zajac::ZajacPassive;
use reductio::muscle::{LawError, MuscleInput, MuscleLaw, MuscleParameters, StateKind};
use std::path::Path;

/// bifemsh_r (pennated), semiten_r (nearly parallel) and an unpennated muscle.
fn muscles() -> [MuscleParameters; 3] {
    [
        params(804.0, 0.173, 0.089, 23.0),
        params(410.0, 0.201, 0.2555, 5.0),
        params(500.0, 0.12, 0.2, 0.0),
    ]
}

/// Every registered law for a muscle, its parameters at their defaults (so every test over
/// `laws` covers a law added to the registry).
fn laws(p: MuscleParameters) -> Vec<Box<dyn MuscleLaw>> {
    reductio::muscle::registry::LAWS
        .iter()
        .map(|entry| {
            let defaults: Vec<f64> = entry.parameters.iter().map(|q| q.default).collect();
            (entry.build)(&defaults, p)
        })
        .collect()
}

fn close(a: f64, b: f64, rel: f64, abs: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()) + abs
}

// ---------------------------------------------------------------------------------------------
// Curves

fn check_curve<C: Curve>(name: &str, c: &C, xs: &[f64], h: f64) {
    for &x in xs {
        // The generic formula: the same value, its dual part the hand-written derivative.
        let v = c.value(x);
        assert!(
            close(c.value_in(x), v, 1e-15, 1e-300),
            "{name}: value_in at {x}: {} vs {v}",
            c.value_in(x)
        );
        let dual = c.value_in(num_dual::Dual64::new(x, 1.0));
        assert!(
            close(dual.eps, c.derivative(x), 1e-13, 1e-300),
            "{name}: dual derivative at {x}: {} vs {}",
            dual.eps,
            c.derivative(x)
        );
        let fd = (c.value(x + h) - c.value(x - h)) / (2.0 * h);
        let d = c.derivative(x);
        assert!(
            close(fd, d, 1e-6, 1e-9),
            "{name}: derivative at {x}: {d} vs FD {fd}"
        );
        let fd_int = (c.integral(x + h) - c.integral(x - h)) / (2.0 * h);
        let v = c.value(x);
        assert!(
            close(fd_int, v, 1e-6, 1e-9),
            "{name}: d(integral)/dx at {x}: {fd_int} vs value {v}"
        );
    }
    assert!(c.integral(c.integral_origin()).abs() < 1e-15, "{name}");
}

fn grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lo + (hi - lo) * (i as f64 + 0.37) / n as f64)
        .collect()
}

#[test]
fn curves_derivatives_and_integrals_match_finite_differences() {
    check_curve("zajac", &ZajacPassiveCurve, &grid(0.0, 2.2, 60), 1e-6);
    for e0 in [0.033, 0.04, 0.049, 1e-4] {
        let t = Thelen2003TendonCurve { strain_at_f0: e0 };
        check_curve("tendon", &t, &grid(-0.5 * e0, 3.0 * e0, 60), 1e-5 * e0);
        // Value at the strain at F0, and C¹ at the end of the toe.
        assert!((t.value(e0) - 0.998_919).abs() < 1e-6, "{}", t.value(e0));
        let toe = 0.609 * e0;
        let jump = t.derivative(toe * (1.0 + 1e-12)) - t.derivative(toe * (1.0 - 1e-12));
        assert!(jump.abs() < 1e-6 * t.derivative(toe), "slope jump {jump}");
    }
    let fl = Thelen2003ActiveForceLength::default();
    check_curve("force-length", &fl, &grid(0.0, 2.0, 60), 1e-6);
    assert!((fl.value(1.0) - 1.0).abs() < 1e-15);
    assert_eq!(fl.value(0.0), 0.0);
    let fv = DeGroote2016ForceVelocity;
    check_curve("force-velocity", &fv, &grid(-1.2, 1.2, 60), 1e-6);
    assert!((fv.value(0.0) - 1.002_32).abs() < 1e-5);
    assert!(fv.value(-1.0) < 0.013 && fv.value(-1.0) > 0.011);
    // The integral against an independent quadrature (the tendon's closed form).
    let t = Thelen2003TendonCurve { strain_at_f0: 0.04 };
    let q = reductio::quadrature::integrate(|e| t.value(e), 0.0, 0.0243_6, 16)
        + reductio::quadrature::integrate(|e| t.value(e), 0.0243_6, 0.1, 16);
    assert!(
        close(t.integral(0.1), q, 1e-12, 0.0),
        "{} vs {q}",
        t.integral(0.1)
    );
}

// ---------------------------------------------------------------------------------------------
// Law partials

/// Sample points (input, states) away from the laws' kinks.
fn sample_points(law: &dyn MuscleLaw, p: &MuscleParameters) -> Vec<(MuscleInput, Vec<f64>)> {
    let mut out = Vec::new();
    let mut rng = common::Rng(7);
    for _ in 0..25 {
        let length = p.tendon_slack_length_m + rng.range(0.8, 1.6) * p.optimal_fibre_length_m;
        let speed = rng.range(0.005, 0.05);
        let excitation = rng.range(0.0, 1.0);
        let input = MuscleInput {
            length,
            speed,
            excitation,
        };
        let states = match law.kind() {
            "elastic-tendon" | "elastic-tendon-damped" => {
                let w = law.initial_states(&input).unwrap_or_default();
                // Off equilibrium too (a differential state is anywhere).
                vec![w[0] + rng.range(-0.002, 0.002)]
            }
            "thelen2003-active" => {
                // Keep e and a apart: Thelen's switch at e = a is only piecewise smooth.
                let a = (excitation + if rng.uniform() < 0.5 { -0.2 } else { 0.2 }).clamp(0.0, 1.0);
                if (a - excitation).abs() < 0.05 {
                    vec![0.5 * excitation + 0.25]
                } else {
                    vec![a]
                }
            }
            _ => Vec::new(),
        };
        out.push((input, states));
    }
    out
}

#[test]
fn law_partials_match_finite_differences() {
    let mut checked = 0;
    for p in muscles() {
        for law in laws(p) {
            let n = law.states().len();
            for (input, x) in sample_points(law.as_ref(), &p) {
                assert_eq!(x.len(), n);
                let out = law.evaluate(&input, &x);
                let tension = |i: &MuscleInput, x: &[f64]| law.evaluate(i, x).tension;
                let residual = |i: &MuscleInput, x: &[f64]| {
                    let mut g = vec![0.0; n];
                    law.state_residuals(i, x, &mut g);
                    g
                };
                let hl = 1e-7;
                let ip = MuscleInput {
                    length: input.length + hl,
                    ..input
                };
                let im = MuscleInput {
                    length: input.length - hl,
                    ..input
                };
                let hv = 1e-6;
                let sp = MuscleInput {
                    speed: input.speed + hv,
                    ..input
                };
                let sm = MuscleInput {
                    speed: input.speed - hv,
                    ..input
                };
                let scale = p.max_isometric_force_n;
                let what = format!("{} at {input:?} x {x:?}", law.kind());
                let fd = (tension(&ip, &x) - tension(&im, &x)) / (2.0 * hl);
                assert!(
                    close(fd, out.d_tension_d_length, 1e-5, 1e-6 * scale),
                    "df/dL {what}: {} vs {fd}",
                    out.d_tension_d_length
                );
                let fd = (tension(&sp, &x) - tension(&sm, &x)) / (2.0 * hv);
                assert!(
                    close(fd, out.d_tension_d_speed, 1e-5, 1e-6 * scale),
                    "df/dv {what}: {} vs {fd}",
                    out.d_tension_d_speed
                );
                let jac = law.state_jacobian(&input, &x);
                let (gp, gm) = (residual(&ip, &x), residual(&im, &x));
                let (vp, vm) = (residual(&sp, &x), residual(&sm, &x));
                for i in 0..n {
                    let fd = (gp[i] - gm[i]) / (2.0 * hl);
                    assert!(
                        close(fd, jac.d_length[i], 1e-5, 1e-6),
                        "dg{i}/dL {what}: {} vs {fd}",
                        jac.d_length[i]
                    );
                    let fd = (vp[i] - vm[i]) / (2.0 * hv);
                    assert!(
                        close(fd, jac.d_speed[i], 1e-5, 1e-6),
                        "dg{i}/dv {what}: {} vs {fd}",
                        jac.d_speed[i]
                    );
                }
                for j in 0..n {
                    let hx = 1e-7;
                    let mut xp = x.clone();
                    xp[j] += hx;
                    let mut xm = x.clone();
                    xm[j] -= hx;
                    let fd = (tension(&input, &xp) - tension(&input, &xm)) / (2.0 * hx);
                    assert!(
                        close(fd, out.d_tension_d_states[j], 1e-5, 1e-6 * scale),
                        "df/dx{j} {what}: {} vs {fd}",
                        out.d_tension_d_states[j]
                    );
                    let (rp, rm) = (residual(&input, &xp), residual(&input, &xm));
                    for i in 0..n {
                        let fd = (rp[i] - rm[i]) / (2.0 * hx);
                        assert!(
                            close(fd, jac.d_states[i][j], 1e-5, 1e-6),
                            "dg{i}/dx{j} {what}: {} vs {fd}",
                            jac.d_states[i][j]
                        );
                    }
                }
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 3 * LAWS.len() * 25);
}

/// Every law that hand-writes its partials against its own formulas differentiated by dual
/// numbers (the registry's `by_duals` form): the same values and partials to round-off, the
/// constant partials too where the hand-written law gives them.
#[test]
fn hand_written_partials_agree_with_dual_numbers() {
    // Round-off: the two evaluate the same formulas in a different order of operations.
    let agree = |a: f64, b: f64, scale: f64| close(a, b, 1e-11, 1e-13 * scale);
    let mut checked = 0;
    for entry in LAWS {
        let Some(by_duals) = entry.by_duals else {
            continue;
        };
        let defaults: Vec<f64> = entry.parameters.iter().map(|q| q.default).collect();
        for p in muscles() {
            let (law, dual) = ((entry.build)(&defaults, p), by_duals(&defaults, p));
            assert_eq!(dual.kind(), law.kind());
            let n = law.states().len();
            for (input, x) in sample_points(law.as_ref(), &p) {
                let what = format!("{} at {input:?} x {x:?}", law.kind());
                let (a, b) = (law.evaluate(&input, &x), dual.evaluate(&input, &x));
                let f0 = p.max_isometric_force_n;
                let l0 = p.optimal_fibre_length_m;
                assert!(agree(a.tension, b.tension, f0), "f {what}");
                assert!(agree(a.fibre_length, b.fibre_length, l0), "L_m {what}");
                let scale = a.d_tension_d_length.abs() + f0 / l0;
                assert!(
                    agree(a.d_tension_d_length, b.d_tension_d_length, scale),
                    "df/dL {what}: {} vs {}",
                    a.d_tension_d_length,
                    b.d_tension_d_length
                );
                assert!(
                    agree(a.d_tension_d_speed, b.d_tension_d_speed, scale),
                    "df/dv {what}: {} vs {}",
                    a.d_tension_d_speed,
                    b.d_tension_d_speed
                );
                assert_eq!(a.d_tension_d_states.len(), n);
                for (da, db) in a.d_tension_d_states.iter().zip(&b.d_tension_d_states) {
                    assert!(agree(*da, *db, scale), "df/dx {what}: {da} vs {db}");
                }
                let (ja, jb) = (
                    law.state_jacobian(&input, &x),
                    dual.state_jacobian(&input, &x),
                );
                for i in 0..n {
                    let row = ja.d_length[i].abs()
                        + ja.d_speed[i].abs()
                        + ja.d_states[i].iter().map(|v| v.abs()).sum::<f64>();
                    assert!(agree(ja.d_length[i], jb.d_length[i], row), "dg/dL {what}");
                    assert!(agree(ja.d_speed[i], jb.d_speed[i], row), "dg/dv {what}");
                    for j in 0..n {
                        assert!(
                            agree(ja.d_states[i][j], jb.d_states[i][j], row),
                            "dg{i}/dx{j} {what}: {} vs {}",
                            ja.d_states[i][j],
                            jb.d_states[i][j]
                        );
                    }
                    let (mut ga, mut gb) = (vec![0.0; n], vec![0.0; n]);
                    law.state_residuals(&input, &x, &mut ga);
                    dual.state_residuals(&input, &x, &mut gb);
                    assert!(agree(ga[i], gb[i], row * 1e-3), "g {what}");
                }
                let exact = dual
                    .constant_partials(&input, &x)
                    .expect("dual numbers give them");
                if let Some(hand) = law.constant_partials(&input, &x) {
                    for j in 0..4 {
                        let scale = exact.tension.iter().map(|v| v.abs()).sum::<f64>();
                        assert!(
                            agree(hand.tension[j], exact.tension[j], scale),
                            "df/dc{j} {what}: {} vs {}",
                            hand.tension[j],
                            exact.tension[j]
                        );
                        for i in 0..n {
                            let scale = exact.residuals[i].iter().map(|v| v.abs()).sum::<f64>();
                            assert!(
                                agree(hand.residuals[i][j], exact.residuals[i][j], scale),
                                "dg{i}/dc{j} {what}"
                            );
                        }
                    }
                }
                checked += 1;
            }
        }
    }
    // Every law shipped before thelen2003-passive hand-writes its partials.
    assert_eq!(checked, 5 * 3 * 25);
}

/// Every law's constant partials (`[F0, L0, L_ts, α0]`, by dual numbers or hand-written)
/// against central differences of its tension and residuals, the law rebuilt with each
/// constant moved.
#[test]
fn constant_partials_match_central_differences() {
    let mut checked = 0;
    for entry in LAWS {
        let defaults: Vec<f64> = entry.parameters.iter().map(|q| q.default).collect();
        for p in muscles() {
            let law = (entry.build)(&defaults, p);
            let n = law.states().len();
            for (input, x) in sample_points(law.as_ref(), &p) {
                let partials = law
                    .constant_partials(&input, &x)
                    .expect("every registered law gives its constant partials");
                let what = format!("{} at {input:?} x {x:?}", law.kind());
                for j in 0..4 {
                    let at = |s: f64| {
                        let mut q = p;
                        let c = [
                            &mut q.max_isometric_force_n,
                            &mut q.optimal_fibre_length_m,
                            &mut q.tendon_slack_length_m,
                            &mut q.pennation_angle_rad,
                        ]
                        .into_iter()
                        .nth(j)
                        .expect("four constants");
                        // α0 may be 0: an absolute step there.
                        let h = 1e-7 * c.abs().max(1e-1);
                        *c += s * h;
                        let moved = (entry.build)(&defaults, q);
                        let mut g = vec![0.0; n];
                        moved.state_residuals(&input, &x, &mut g);
                        (moved.evaluate(&input, &x).tension, g, h)
                    };
                    let ((fp, gp, h), (fm, gm, _)) = (at(1.0), at(-1.0));
                    let fd = (fp - fm) / (2.0 * h);
                    let d = partials.tension[j];
                    assert!(
                        close(fd, d, 1e-5, 1e-7 * p.max_isometric_force_n),
                        "df/dc{j} {what}: {d} vs {fd}"
                    );
                    for i in 0..n {
                        let fd = (gp[i] - gm[i]) / (2.0 * h);
                        let d = partials.residuals[i][j];
                        assert!(
                            close(fd, d, 1e-5, 1e-7 * p.max_isometric_force_n),
                            "dg{i}/dc{j} {what}: {d} vs {fd}"
                        );
                    }
                }
                checked += 1;
            }
        }
    }
    // zajac-passive, kelvin-voigt, elastic-tendon (hand-written), thelen2003-passive,
    // elastic-tendon-damped and thelen2003-active (dual numbers).
    assert!(checked >= LAWS.len() * 3 * 25, "{checked}");
}

/// Every law's partials with respect to its own parameters (`θ`, the registry's keys, by dual
/// numbers through its generic formulas) against central differences of its `f64` law (the
/// shipped, hand-written one where there is one), the law rebuilt by the registry with each
/// parameter moved by `± 1e-6 θ`: the tension and every state residual, relative 1e-7.
#[test]
fn law_parameter_partials_match_central_differences() {
    let mut checked = 0;
    let mut worst: f64 = 0.0;
    for entry in LAWS {
        let defaults: Vec<f64> = entry.parameters.iter().map(|q| q.default).collect();
        // Each parameter must move something somewhere: a partial that is always 0 is no test.
        let mut moved = vec![false; defaults.len()];
        for p in muscles() {
            let law = (entry.build)(&defaults, p);
            let n = law.states().len();
            for (input, x) in sample_points(law.as_ref(), &p) {
                let partials = law
                    .law_partials(&input, &x)
                    .expect("every registered law gives its law partials");
                let what = format!("{} at {input:?} x {x:?}", law.kind());
                assert_eq!(partials.tension.len(), defaults.len(), "{what}");
                assert_eq!(partials.residuals.len(), n, "{what}");
                for (j, theta) in defaults.iter().enumerate() {
                    let h = 1e-6 * theta.abs();
                    let at = |s: f64| {
                        let mut v = defaults.clone();
                        v[j] += s * h;
                        let moved = (entry.build)(&v, p);
                        let mut g = vec![0.0; n];
                        moved.state_residuals(&input, &x, &mut g);
                        (moved.evaluate(&input, &x).tension, g)
                    };
                    let ((fp, gp), (fm, gm)) = (at(1.0), at(-1.0));
                    let mut pairs = vec![(
                        "f".to_string(),
                        partials.tension[j],
                        (fp - fm) / (2.0 * h),
                        fp.abs() + p.max_isometric_force_n,
                    )];
                    for i in 0..n {
                        assert_eq!(partials.residuals[i].len(), defaults.len(), "{what}");
                        pairs.push((
                            format!("g{i}"),
                            partials.residuals[i][j],
                            (gp[i] - gm[i]) / (2.0 * h),
                            gp[i].abs(),
                        ));
                    }
                    for (name, d, fd, size) in pairs {
                        // Round-off of the difference: ~1e-16 of the value over the step.
                        let floor = 1e-9 * size / theta.abs();
                        assert!(
                            close(fd, d, 1e-7, floor),
                            "d{name}/d{} {what}: {d} vs {fd}",
                            entry.parameters[j].key
                        );
                        if d != 0.0 {
                            moved[j] = true;
                            worst = worst.max((d - fd).abs() / d.abs().max(fd.abs()));
                        }
                    }
                }
                checked += 1;
            }
        }
        for (q, m) in entry.parameters.iter().zip(moved) {
            assert!(m, "{}: {} moves nothing", entry.name, q.key);
        }
    }
    eprintln!("largest relative difference against central differences: {worst:e}");
    assert_eq!(checked, LAWS.len() * 3 * 25);
}

/// `thelen2003-passive`'s curve: Thelen 2003's published shape (zero at `l̃ = 1`, `F0` at
/// `l̃ = 1 + ε0`, slope `k_PE/(ε0 (exp(k_PE) - 1))` just above 1), its integral against
/// quadrature, and its partials (all by dual numbers) against central differences.
#[test]
fn thelen2003_passive_reproduces_the_published_curve() {
    let c = Thelen2003PassiveParameters::default();
    assert_eq!((c.passive_shape_factor, c.fibre_strain_at_f0), (4.0, 0.6));
    assert_eq!(c.force(1.0), 0.0);
    assert_eq!(c.force(0.5), 0.0, "a passive fibre does not push");
    assert!((c.force(1.6f64) - 1.0).abs() < 1e-15, "{}", c.force(1.6f64));
    let slope = c.force(num_dual::Dual64::new(1.0 + 1e-12, 1.0)).eps;
    let expected = 4.0 / (0.6 * 4f64.exp_m1());
    assert!((slope - expected).abs() < 1e-10, "{slope} vs {expected}");
    assert!((expected - 0.1244).abs() < 1e-4);
    for x in [1.05, 1.3, 1.6, 1.9] {
        let q = reductio::quadrature::integrate(|s| c.force(s), 1.0, x, 16);
        assert!(
            close(c.integral(x), q, 1e-12, 0.0),
            "{x}: {} vs {q}",
            c.integral(x)
        );
        let h = 1e-6;
        let fd = (c.force(x + h) - c.force(x - h)) / (2.0 * h);
        let dual = c.force(num_dual::Dual64::new(x, 1.0)).eps;
        assert!(close(fd, dual, 1e-8, 0.0), "{x}: {dual} vs {fd}");
    }
    // The law: F0 f̃_PE(L_m/L0) cos α, its length and speed partials by dual numbers.
    let entry = reductio::muscle::registry::find("thelen2003-passive").expect("registered");
    assert!(
        entry.by_duals.is_none(),
        "written once, partials by dual numbers"
    );
    let p = muscles()[0];
    let law = (entry.build)(&[4.0, 0.6], p);
    let h0 = p.optimal_fibre_length_m * p.pennation_angle_rad.sin();
    for r in [1.05, 1.2, 1.45] {
        let w = ((r * p.optimal_fibre_length_m).powi(2) - h0 * h0).sqrt();
        let input = MuscleInput::passive(p.tendon_slack_length_m + w, 0.02);
        let out = law.evaluate(&input, &[]);
        let cos_a = w / (r * p.optimal_fibre_length_m);
        let f = p.max_isometric_force_n * c.force(r) * cos_a;
        assert!(close(out.tension, f, 1e-13, 0.0), "{} vs {f}", out.tension);
        assert!(close(
            out.fibre_length,
            r * p.optimal_fibre_length_m,
            1e-14,
            0.0
        ));
        let hl = 1e-7;
        let t = |l: f64| law.tension(&MuscleInput::passive(l, 0.02), &[]);
        let fd = (t(input.length + hl) - t(input.length - hl)) / (2.0 * hl);
        assert!(close(out.d_tension_d_length, fd, 1e-6, 0.0), "{fd}");
        assert_eq!(out.d_tension_d_speed, 0.0);
        assert_eq!(law.tension(&input, &[]), out.tension);
    }
    // Slack: no tension, no energy.
    let slack = MuscleInput::passive(0.9 * p.tendon_slack_length_m, 0.0);
    assert_eq!(law.evaluate(&slack, &[]).tension, 0.0);
    assert_eq!(law.elastic_energy(&slack, &[]), 0.0);
}

#[test]
fn passive_limits_reproduce_zajac_exactly() {
    for p in muscles() {
        let zajac = ZajacPassive::new(p);
        let kv = ZajacKelvinVoigt::new(p, KelvinVoigtParameters::default());
        let active = Thelen2003Active::new(p, Thelen2003Parameters::default());
        for l in grid(
            0.5 * p.tendon_slack_length_m,
            p.tendon_slack_length_m + 0.3,
            40,
        ) {
            let still = MuscleInput::passive(l, 0.0);
            let moving = MuscleInput::passive(l, 0.03);
            let z = zajac.evaluate(&still, &[]);
            let k = kv.evaluate(&still, &[]);
            assert_eq!(
                (k.tension, k.d_tension_d_length),
                (z.tension, z.d_tension_d_length)
            );
            // Relaxed (a = 0) the active law is Zajac's at any speed.
            let a = active.evaluate(&moving, &[0.0]);
            assert_eq!(a.tension, z.tension);
            assert!(close(
                a.d_tension_d_length,
                z.d_tension_d_length,
                1e-14,
                0.0
            ));
            assert_eq!(a.d_tension_d_speed, 0.0);
            // The damper only adds tension while lengthening and taut.
            let k = kv.evaluate(&moving, &[]).tension;
            assert!(k >= z.tension);
            assert_eq!(k > z.tension, l > p.tendon_slack_length_m);
        }
    }
}

#[test]
fn kelvin_voigt_never_pushes_and_dissipates() {
    let p = muscles()[0];
    let kv = ZajacKelvinVoigt::new(
        p,
        KelvinVoigtParameters {
            damping_n_s_per_m: 1e4,
        },
    );
    let l = p.tendon_slack_length_m + 1.2 * p.optimal_fibre_length_m;
    for v in [-1.0, -0.1, -1e-3, 0.0, 1e-3, 0.1, 1.0] {
        let i = MuscleInput::passive(l, v);
        assert!(kv.evaluate(&i, &[]).tension >= 0.0);
        assert!(kv.dissipated_power(&i, &[]) >= 0.0, "v = {v}");
    }
    assert_eq!(
        kv.evaluate(&MuscleInput::passive(l, -1.0), &[]).tension,
        0.0
    );
}

// ---------------------------------------------------------------------------------------------
// Energy balance

/// Stretch-hold-release: `L(t) = L_a + ΔL s(t)`, `s` rising over [0, 0.5] s, held to 1 s, falling
/// over [1, 1.5] s to 0.7 (cosine ramps, C¹), so the end differs from the start. Returns
/// (L, dL/dt).
fn path(la: f64, dl: f64, t: f64) -> (f64, f64) {
    use std::f64::consts::PI;
    let ramp = |u: f64| (0.5 - 0.5 * (PI * u).cos(), 0.5 * PI * (PI * u).sin());
    let (s, ds) = if t < 0.5 {
        let (s, d) = ramp(t / 0.5);
        (s, d / 0.5)
    } else if t < 1.0 {
        (1.0, 0.0)
    } else if t < 1.5 {
        let (s, d) = ramp((t - 1.0) / 0.5);
        (1.0 - 0.3 * s, -0.3 * d / 0.5)
    } else {
        (0.7, 0.0)
    };
    (la + dl * s, dl * ds)
}

/// Integrates the law's differential states and the work `W' = f dL/dt - D` by RK4 (algebraic
/// states solved at every stage) and returns (E(T) - E(0), W(T), max E).
fn energy_balance(
    law: &dyn MuscleLaw,
    p: &MuscleParameters,
    e: &Excitation,
    dt: f64,
) -> (f64, f64, f64) {
    let la = p.tendon_slack_length_m + 0.7 * p.optimal_fibre_length_m;
    let dl = 0.8 * p.optimal_fibre_length_m;
    let input = |t: f64| {
        let (length, speed) = path(la, dl, t);
        MuscleInput {
            length,
            speed,
            excitation: e.at(t),
        }
    };
    let kinds: Vec<StateKind> = law.states().iter().map(|s| s.kind).collect();
    let n = kinds.len();
    // Complete the states: algebraic ones from equilibrium, differential ones kept.
    let complete = |i: &MuscleInput, x: &[f64]| -> Vec<f64> {
        let eq = law.initial_states(i).unwrap_or_else(|e| panic!("{e}"));
        (0..n)
            .map(|j| match kinds[j] {
                StateKind::Algebraic => eq[j],
                StateKind::Differential => x[j],
            })
            .collect()
    };
    // y = [x..., W]
    let rhs = |t: f64, y: &[f64]| -> Vec<f64> {
        let i = input(t);
        let x = complete(&i, &y[..n]);
        let mut g = vec![0.0; n];
        law.state_residuals(&i, &x, &mut g);
        let mut d: Vec<f64> = (0..n)
            .map(|j| match kinds[j] {
                StateKind::Differential => g[j],
                StateKind::Algebraic => 0.0,
            })
            .collect();
        d.push(law.evaluate(&i, &x).tension * i.speed - law.dissipated_power(&i, &x));
        d
    };
    let i0 = input(0.0);
    let mut y = law.initial_states(&i0).unwrap_or_else(|e| panic!("{e}"));
    y.push(0.0);
    let e0 = law.elastic_energy(&i0, &complete(&i0, &y[..n]));
    let steps = (1.6 / dt).round() as usize;
    let mut e_max = e0;
    for k in 0..steps {
        let t = k as f64 * dt;
        let k1 = rhs(t, &y);
        let y2: Vec<f64> = y.iter().zip(&k1).map(|(a, b)| a + 0.5 * dt * b).collect();
        let k2 = rhs(t + 0.5 * dt, &y2);
        let y3: Vec<f64> = y.iter().zip(&k2).map(|(a, b)| a + 0.5 * dt * b).collect();
        let k3 = rhs(t + 0.5 * dt, &y3);
        let y4: Vec<f64> = y.iter().zip(&k3).map(|(a, b)| a + dt * b).collect();
        let k4 = rhs(t + dt, &y4);
        for j in 0..y.len() {
            y[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
        if k % 100 == 0 {
            let i = input(t + dt);
            e_max = e_max.max(law.elastic_energy(&i, &complete(&i, &y[..n])));
        }
    }
    let i1 = input(steps as f64 * dt);
    let e1 = law.elastic_energy(&i1, &complete(&i1, &y[..n]));
    (e1 - e0, y[n], e_max)
}

#[test]
fn every_law_balances_energy_along_stretch_hold_release() {
    let twitch = Excitation::series(vec![[0.0, 0.05], [0.3, 0.6], [0.6, 0.2], [1.2, 0.0]])
        .unwrap_or_default();
    for p in muscles() {
        for law in laws(p) {
            let e = if law.kind() == "thelen2003-active" {
                twitch.clone()
            } else {
                Excitation::default()
            };
            let (de, w, e_max) = energy_balance(law.as_ref(), &p, &e, 1e-4);
            assert!(
                e_max > 1.0,
                "{}: the path must load the muscle ({e_max} J)",
                law.kind()
            );
            assert!(
                (de - w).abs() <= 1e-7 * e_max,
                "{} F0 {}: ΔE {de} J vs ∫(f dL/dt - D) dt {w} J (max E {e_max} J)",
                law.kind(),
                p.max_isometric_force_n
            );
            eprintln!(
                "{:22} F0 {:6.0} N: max E {:9.4} J, ΔE {:9.4} J, ΔE - W = {:+.2e} J",
                law.kind(),
                p.max_isometric_force_n,
                e_max,
                de,
                de - w
            );
            assert!(
                de.abs() > 0.05 * e_max,
                "the path must end loaded: ΔE {de} J"
            );
        }
    }
}

#[test]
fn dissipation_is_non_negative_for_passive_laws() {
    let p = muscles()[0];
    let damped = ElasticTendonDamped::new(p, ElasticTendonDampedParameters::default());
    let mut rng = common::Rng(11);
    for _ in 0..200 {
        let i = MuscleInput::passive(
            p.tendon_slack_length_m + rng.range(0.0, 1.7) * p.optimal_fibre_length_m,
            rng.range(-0.5, 0.5),
        );
        let w = rng.range(-0.05, 0.3);
        assert!(damped.dissipated_power(&i, &[w]) >= 0.0);
    }
}

// ---------------------------------------------------------------------------------------------
// Stiff-tendon limit

#[test]
fn very_stiff_tendon_converges_to_the_rigid_tendon() {
    for p in muscles() {
        let zajac = ZajacPassive::new(p);
        let mut last = f64::INFINITY;
        for e0 in [0.04, 4e-3, 4e-4, 4e-5, 4e-6] {
            let law = ElasticTendon::new(
                p,
                ElasticTendonParameters {
                    tendon_strain_at_f0: e0,
                },
            );
            let mut err = 0.0f64;
            for r in [1.0, 1.2, 1.4, 1.6] {
                let i = MuscleInput::passive(
                    p.tendon_slack_length_m + r * p.optimal_fibre_length_m,
                    0.0,
                );
                let x = law.initial_states(&i).unwrap_or_else(|e| panic!("{e}"));
                let f = law.evaluate(&i, &x).tension;
                let rigid = zajac.evaluate(&i, &[]).tension;
                err = err.max((f - rigid).abs() / rigid);
            }
            eprintln!(
                "F0 {:5.0} N, ε0 = {e0:.0e}: max relative tension error vs zajac-passive {err:.3e}",
                p.max_isometric_force_n
            );
            assert!(
                err < 0.2 * last,
                "ε0 {e0}: {err} did not shrink from {last}"
            );
            last = err;
        }
        assert!(last < 1e-4, "{last}");
    }
}

// ---------------------------------------------------------------------------------------------
// Initial states

#[test]
fn initial_states_are_equilibria_from_slack_to_long() {
    for p in muscles() {
        for law in laws(p) {
            let n = law.states().len();
            for k in 0..=200 {
                let length = 0.5 * p.tendon_slack_length_m
                    + (0.5 * p.tendon_slack_length_m + 1.6 * p.optimal_fibre_length_m) * k as f64
                        / 200.0;
                let input = MuscleInput {
                    length,
                    speed: 0.0,
                    excitation: 0.3,
                };
                let x = law
                    .initial_states(&input)
                    .unwrap_or_else(|e| panic!("{} at {length}: {e}", law.kind()));
                assert_eq!(x.len(), n);
                let mut g = vec![0.0; n];
                law.state_residuals(&input, &x, &mut g);
                // Residual in N (elastic-tendon), m/s (damped: N / c) or 1/s (activation).
                let tol = match law.kind() {
                    "elastic-tendon" => 1e-9 * p.max_isometric_force_n,
                    "elastic-tendon-damped" => 1e-9 * p.max_isometric_force_n / 40.0,
                    _ => 0.0,
                };
                for gi in &g {
                    assert!(gi.abs() <= tol, "{} at {length}: residual {gi}", law.kind());
                }
                let f = law.evaluate(&input, &x).tension;
                assert!(f.is_finite() && f >= 0.0);
            }
        }
    }
}

#[test]
fn initial_states_report_which_law_and_length_when_impossible() {
    let p = muscles()[0];
    for law in laws(p) {
        for (input, needle) in [
            (MuscleInput::passive(f64::NAN, 0.0), "length"),
            (MuscleInput::passive(-0.1, 0.0), "length"),
            (
                MuscleInput {
                    length: 0.3,
                    speed: 0.0,
                    excitation: 1.5,
                },
                "excitation",
            ),
        ] {
            let err = law
                .initial_states(&input)
                .expect_err("invalid input must be refused");
            let text = err.to_string();
            assert!(matches!(err, LawError::InvalidInput { .. }));
            assert!(text.contains(law.kind()) && text.contains(needle), "{text}");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// YAML

const MODEL: &str = r#"name: laws-test
source: "test"
frames: "test"
default_law: {elastic-tendon: {tendon_strain_at_f0: 0.033}}
muscles:
  - name: a
    max_isometric_force_n: 800
    optimal_fibre_length_mm: 170
    tendon_slack_length_mm: 120
    pennation_angle_deg: 20
    proximal_mm: [200, 30, -20]
    distal_mm: [-200, 35, -10]
    law: zajac-passive
  - name: b
    max_isometric_force_n: 400
    optimal_fibre_length_mm: 200
    tendon_slack_length_mm: 100
    pennation_angle_deg: 5
    proximal_mm: [250, -40, 10]
    distal_mm: [-150, -30, 30]
    law:
      kelvin-voigt:
        damping_n_s_per_m: 250
  - name: c
    max_isometric_force_n: 600
    optimal_fibre_length_mm: 150
    tendon_slack_length_mm: 160
    pennation_angle_deg: 0
    proximal_mm: [210, 0, 50]
    distal_mm: [-180, 10, 40]
  - name: d
    max_isometric_force_n: 600
    optimal_fibre_length_mm: 150
    tendon_slack_length_mm: 160
    pennation_angle_deg: 0
    proximal_mm: [210, 0, 50]
    distal_mm: [-180, 10, 40]
    law: {elastic-tendon-damped: {fibre_damping: 0.2}}
  - name: e
    max_isometric_force_n: 600
    optimal_fibre_length_mm: 150
    tendon_slack_length_mm: 160
    pennation_angle_deg: 0
    proximal_mm: [210, 0, 50]
    distal_mm: [-180, 10, 40]
    law:
      thelen2003-active:
        excitation: [[0, 0.05], [1.0, 0.25]]
        deactivation_time_constant_s: 0.05
  - name: f
    max_isometric_force_n: 600
    optimal_fibre_length_mm: 150
    tendon_slack_length_mm: 160
    pennation_angle_deg: 0
    proximal_mm: [210, 0, 50]
    distal_mm: [-180, 10, 40]
    law: {thelen2003-active: {excitation: 0.05}}
"#;

fn load(text: &str) -> Result<reductio::config::model::Model, reductio::error::InputError> {
    let path = Path::new("model.yaml");
    let file: ModelFile = parse_yaml(path, text)?;
    resolve_model(path, file)
}

#[test]
fn a_model_with_each_law_per_muscle_loads() {
    use reductio::mechanics::pose::{Pose, Twist};
    let model = load(MODEL).unwrap_or_else(|e| panic!("{e}"));
    let muscles = model.build_muscles();
    let kinds: Vec<&str> = muscles.iter().map(|m| m.law.kind()).collect();
    assert_eq!(
        kinds,
        [
            "zajac-passive",
            "kelvin-voigt",
            "elastic-tendon",
            "elastic-tendon-damped",
            "thelen2003-active",
            "thelen2003-active"
        ]
    );
    assert!((muscles[4].excitation.at(0.5) - 0.15).abs() < 1e-15);
    assert_eq!(muscles[5].excitation, Excitation::Constant(0.05));
    let mech = reductio::mechanics::inverse::Mechanism {
        muscles,
        ..common::mechanism(nalgebra::Vector3::zeros())
    };
    assert_eq!(mech.state_count(), 4);
    let x = mech
        .initial_muscle_states(0.5, &Pose::identity(), &Twist::zero())
        .unwrap_or_else(|e| panic!("{e:?}"));
    assert_eq!(x.len(), 4);
    // States in muscle order: c, d (fibre), e, f (activation, starting at the excitation).
    assert_eq!(x[2], mech.muscles[4].excitation.at(0.5));
    assert_eq!(x[3], 0.05);
    let loads = mech
        .muscle_loads(0.5, &Pose::identity(), &Twist::zero(), &x)
        .unwrap_or_else(|e| panic!("{e:?}"));
    assert!(loads
        .outputs
        .iter()
        .all(|o| o.tension.is_finite() && o.tension >= 0.0));
    assert!(mech
        .muscle_loads(0.5, &Pose::identity(), &Twist::zero(), &x[..3])
        .is_err());
}

#[test]
fn bad_law_parameters_name_the_field_and_line() {
    for (from, to, field) in [
        (
            "damping_n_s_per_m: 250",
            "damping_n_s_per_m: -5",
            "muscles[1].law.kelvin-voigt.damping_n_s_per_m",
        ),
        (
            "{fibre_damping: 0.2}",
            "{fibre_damping: 0}",
            "muscles[3].law.elastic-tendon-damped.fibre_damping",
        ),
        (
            "[[0, 0.05], [1.0, 0.25]]",
            "[[0, 0.05], [0.0, 0.25]]",
            "muscles[4].law.thelen2003-active.excitation",
        ),
        (
            "{excitation: 0.05}",
            "{excitation: 1.2}",
            "muscles[5].law.thelen2003-active.excitation",
        ),
        (
            "deactivation_time_constant_s: 0.05",
            "deactivation_time_constant_s: 3",
            "muscles[4].law.thelen2003-active.deactivation_time_constant_s",
        ),
        (
            "{tendon_strain_at_f0: 0.033}",
            "{tendon_strain_at_f0: 0.5}",
            "default_law.elastic-tendon.tendon_strain_at_f0",
        ),
    ] {
        assert!(MODEL.contains(from), "{from}");
        let text = MODEL.replacen(from, to, 1);
        let line = text
            .lines()
            .position(|l| l.contains(to))
            .map(|i| i as u64 + 1);
        let err = load(&text).expect_err("must be refused");
        assert_eq!(err.field, field, "{err}");
        assert_eq!(err.location.as_ref().map(|l| l.line), line, "{err}");
    }
    // An unknown parameter is a parse error at its line.
    let err = load(&MODEL.replacen("damping_n_s_per_m: 250", "damping: 250", 1))
        .expect_err("must be refused");
    assert!(err.message.contains("unknown field `damping`"), "{err}");
    assert_eq!(err.location.map(|l| l.line), Some(23));
    // An elastic tendon needs a tendon.
    let text = MODEL.replacen(
        "tendon_slack_length_mm: 160",
        "tendon_slack_length_mm: 0",
        1,
    );
    let err = load(&text).expect_err("must be refused");
    assert_eq!(err.field, "muscles[2].tendon_slack_length_mm", "{err}");
}

#[test]
fn a_model_with_each_law_round_trips_through_the_model_writer() {
    // `reductio calibrate` writes models with Model::to_yaml: every law, its parameters and the
    // excitation must come back unchanged.
    let model = load(MODEL).unwrap_or_else(|e| panic!("{e}"));
    let text = model
        .to_yaml("round trip")
        .unwrap_or_else(|e| panic!("{e}"));
    let again = load(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
    for (a, b) in model.muscles.iter().zip(&again.muscles) {
        assert_eq!(a.law, b.law, "{}", a.name);
        assert_eq!(a.excitation, b.excitation, "{}", a.name);
    }
    assert_eq!(model.muscles.len(), again.muscles.len());
}
