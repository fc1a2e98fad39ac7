//! Zajac's passive law (Li et al. 2015, Eq. 2): values, clamps, derivative and energy.

mod common;

use common::params;
use reductio::muscle::zajac::ZajacPassive;
use reductio::muscle::{MuscleInput, MuscleLaw};

fn eq2(f0: f64, l0: f64, alpha0: f64, lm: f64) -> f64 {
    1.3 * f0 * (0.1 * (lm / l0 - 0.22).powi(10)).atan() * (l0 * alpha0.sin() / lm).asin().cos()
}

#[test]
fn matches_equation_2_at_known_points() {
    // bifemsh_r (gait2392): F0 804 N, L0 0.173 m, Lts 0.089 m, alpha0 23 deg.
    let law = ZajacPassive::new(params(804.0, 0.173, 0.089, 23.0));
    for lm_over_l0 in [0.5, 0.9, 1.0, 1.1, 1.2, 1.4, 1.6] {
        let l0 = 0.173;
        let lm = lm_over_l0 * l0;
        let h = l0 * 23f64.to_radians().sin();
        let lmt = 0.089 + (lm * lm - h * h).sqrt();
        let out = law.evaluate(&MuscleInput::passive(lmt, 0.0), &[]);
        let expected = eq2(804.0, l0, 23f64.to_radians(), lm);
        assert!((out.fibre_length - lm).abs() < 1e-15);
        assert!(
            (out.tension - expected).abs() <= 1e-12 * expected.max(1e-300),
            "{lm_over_l0}"
        );
    }
    // Unpennated: at L_m = L0 the tension is 1.3 F0 atan(0.1 * 0.78^10) = 0.0108363 F0.
    let law = ZajacPassive::new(params(1000.0, 0.1, 0.2, 0.0));
    let f = law.evaluate(&MuscleInput::passive(0.3, 0.0), &[]).tension;
    assert!((f - 10.8363).abs() < 1e-3, "{f}");
    // At 1.5 L0: 1.3 atan(0.1 * 1.28^10) F0 = 1.12844 F0 (hand-computed).
    let f = law.evaluate(&MuscleInput::passive(0.35, 0.0), &[]).tension;
    assert!((f / 1000.0 - 1.3 * (0.1f64 * 1.28f64.powi(10)).atan()).abs() < 1e-12);
    assert!((f - 1128.44).abs() < 0.01, "{f}");
}

#[test]
fn is_zero_when_slack_and_below_the_clamp() {
    let law = ZajacPassive::new(params(800.0, 0.1, 0.2, 0.0));
    // Slack: L_mt <= L_ts.
    assert_eq!(
        law.evaluate(&MuscleInput::passive(0.15, 0.0), &[]).tension,
        0.0
    );
    assert_eq!(
        law.evaluate(&MuscleInput::passive(0.2, 0.0), &[]).tension,
        0.0
    );
    // Below 0.22 L0 Eq. 2 as printed would rise again (even power): clamped to zero.
    let below = law.evaluate(&MuscleInput::passive(0.2 + 0.02, 0.0), &[]);
    assert_eq!(below.tension, 0.0);
    assert_eq!(below.d_tension_d_length, 0.0);
    let printed = 1.3 * 800.0 * (0.1f64 * (0.2f64 - 0.22).powi(10)).atan();
    assert!(
        printed > 0.0,
        "the printed formula is positive there, which the clamp removes"
    );
    // Just above the clamp it is tiny and positive: continuous.
    let above = law
        .evaluate(&MuscleInput::passive(0.2 + 0.0221, 0.0), &[])
        .tension;
    assert!(above > 0.0 && above < 1e-20);
}

#[test]
fn derivative_matches_finite_differences() {
    for prm in [
        params(804.0, 0.173, 0.089, 23.0),
        params(410.0, 0.201, 0.2555, 5.0),
        params(233.0, 0.095, 0.425, 3.0),
    ] {
        let law = ZajacPassive::new(prm);
        let start = prm.tendon_slack_length_m + 0.3 * prm.optimal_fibre_length_m;
        for i in 0..40 {
            let l = start + i as f64 * 0.03 * prm.optimal_fibre_length_m;
            let h = 1e-7;
            let fd = (law.evaluate(&MuscleInput::passive(l + h, 0.0), &[]).tension
                - law.evaluate(&MuscleInput::passive(l - h, 0.0), &[]).tension)
                / (2.0 * h);
            let exact = law
                .evaluate(&MuscleInput::passive(l, 0.0), &[])
                .d_tension_d_length;
            assert!(
                (fd - exact).abs() <= 1e-6 * exact.abs().max(1.0),
                "L = {l}: {fd} vs {exact}"
            );
        }
    }
}

#[test]
fn elastic_energy_is_the_integral_of_tension() {
    let law = ZajacPassive::new(params(804.0, 0.173, 0.089, 23.0));
    let mut rng = common::Rng(19);
    for _ in 0..20 {
        let l = 0.089 + rng.range(0.05, 0.3);
        let h = 1e-6;
        let de = (law.elastic_energy(&MuscleInput::passive(l + h, 0.0), &[])
            - law.elastic_energy(&MuscleInput::passive(l - h, 0.0), &[]))
            / (2.0 * h);
        let f = law.evaluate(&MuscleInput::passive(l, 0.0), &[]).tension;
        assert!((de - f).abs() < 1e-6 * f.max(1.0), "dE/dL {de} vs f {f}");
    }
    assert_eq!(
        law.elastic_energy(&MuscleInput::passive(0.05, 0.0), &[]),
        0.0
    );
}
