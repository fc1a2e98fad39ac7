//! Global sensitivity: the Saltelli/Jansen estimators on the Ishigami function against its
//! analytic indices, and `reductio sobol` on the paper experiment.

use reductio::variability::distribution::Stream;
use reductio::variability::saltelli::{sobol_indices, sobol_indices_at};
use reductio::variability::sobol::{design_row, factors, Grouping};
use reductio::variability::study::load_study;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Ishigami: `y = sin x1 + a sin² x2 + b x3⁴ sin x1`, `x_i ~ U(-π, π)`.
fn ishigami(x: &[f64], a: f64, b: f64) -> f64 {
    x[0].sin() + a * x[1].sin().powi(2) + b * x[2].powi(4) * x[0].sin()
}

/// The analytic indices (Ishigami & Homma 1990; Saltelli et al. 2008, "Global Sensitivity
/// Analysis. The Primer", section 4.9), derived here from the partial variances:
///   V1 = 1/2 (1 + b π⁴/5)²,  V2 = a²/8,  V13 = b² π⁸ (1/18 - 1/50),  V3 = V12 = V23 = 0.
fn ishigami_indices(a: f64, b: f64) -> ([f64; 3], [f64; 3]) {
    let v1 = 0.5 * (1.0 + b * PI.powi(4) / 5.0).powi(2);
    let v2 = a * a / 8.0;
    let v13 = b * b * PI.powi(8) * (1.0 / 18.0 - 1.0 / 50.0);
    let v = v1 + v2 + v13;
    ([v1 / v, v2 / v, 0.0], [(v1 + v13) / v, v2 / v, v13 / v])
}

#[test]
fn ishigami_indices_within_their_bootstrap_intervals() {
    let (a, b) = (7.0, 0.1);
    let (s, st) = ishigami_indices(a, b);
    // The published values, to 4 decimals.
    for (x, want) in s
        .iter()
        .chain(&st)
        .zip([0.3139, 0.4424, 0.0, 0.5576, 0.4424, 0.2437])
    {
        assert!((x - want).abs() < 5e-5, "analytic {x} vs published {want}");
    }
    // Saltelli's design from the same seeded streams as a study (seed 2008, streams 0..N).
    let n = 1 << 13;
    let d = 3;
    let (mut fa, mut fb) = (Vec::new(), Vec::new());
    let mut fab = vec![Vec::new(); d];
    let x = |u: &[f64]| u.iter().map(|&u| -PI + 2.0 * PI * u).collect::<Vec<_>>();
    for j in 0..n {
        let (ua, ub) = design_row(2008, j, d);
        let (xa, xb) = (x(&ua), x(&ub));
        fa.push(ishigami(&xa, a, b));
        fb.push(ishigami(&xb, a, b));
        for (i, f) in fab.iter_mut().enumerate() {
            let mut m = xa.clone();
            m[i] = xb[i];
            f.push(ishigami(&m, a, b));
        }
    }
    // Six intervals at once: at 95 % each, about one seed in four has one that misses (this
    // seed's 95 % ST1 interval, [0.489, 0.551], misses 0.5576). The joint claim "all six
    // cover" at 95 % needs each at 1 - 0.05/6 (Bonferroni).
    let ix = sobol_indices_at(&fa, &fb, &fab, 1000, 2008, 1.0 - 0.05 / 6.0);
    // Var(y) = 1/2 + a²/8 + b π⁴/5 + b² π⁸/18 (about 13.84).
    let v = 0.5 + a * a / 8.0 + b * PI.powi(4) / 5.0 + b * b * PI.powi(8) / 18.0;
    assert!(
        (ix.variance - v).abs() < 0.05 * v,
        "V {} vs {v}",
        ix.variance
    );
    for i in 0..d {
        let f = ix.factors[i];
        let [lo, hi] = f.first_order_ci;
        assert!(
            lo <= s[i] && s[i] <= hi,
            "S{}: {} not in [{lo}, {hi}]",
            i + 1,
            s[i]
        );
        let [lo, hi] = f.total_ci;
        assert!(
            lo <= st[i] && st[i] <= hi,
            "ST{}: {} not in [{lo}, {hi}]",
            i + 1,
            st[i]
        );
        // Intervals narrow enough to tell the factors apart.
        assert!(f.first_order_ci[1] - f.first_order_ci[0] < 0.1, "{f:?}");
        assert!(f.total_ci[1] - f.total_ci[0] < 0.1, "{f:?}");
    }
}

#[test]
fn bootstrap_resamples_come_from_their_own_streams() {
    // The same evaluations give the same intervals; another seed other intervals.
    let mut s = Stream::new(1, 0);
    let fa: Vec<f64> = (0..64).map(|_| s.uniform()).collect();
    let fb: Vec<f64> = (0..64).map(|_| s.uniform()).collect();
    let fab = vec![fa.iter().zip(&fb).map(|(a, b)| 0.5 * (a + b)).collect()];
    let one = sobol_indices(&fa, &fb, &fab, 100, 5);
    assert_eq!(one, sobol_indices(&fa, &fb, &fab, 100, 5));
    assert_ne!(
        one.factors[0].total_ci,
        sobol_indices(&fa, &fb, &fab, 100, 6).factors[0].total_ci
    );
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn correlated_parameters_are_one_factor() {
    let study =
        load_study(&root().join("experiments/studies/paper-table1-population.yaml")).unwrap();
    let by_parameter: Vec<String> = factors(&study, Grouping::Parameter)
        .into_iter()
        .map(|f| f.label)
        .collect();
    assert_eq!(
        by_parameter,
        ["lts+l0", "f0", "fixation-y", "fixation-z", "mass"]
    );
    let by_scalar = factors(&study, Grouping::Scalar);
    let n = study.experiment.model.muscles.len();
    assert_eq!(by_scalar.len(), 2 * n + 3);
    let m = &study.experiment.model.muscles[0].name;
    assert_eq!(by_scalar[0].label, format!("lts[{m}]+l0[{m}]"));
    assert!(by_scalar[0].rest_length && !by_scalar[n].rest_length);
    // Every scalar is in exactly one factor.
    let mut all: Vec<usize> = by_scalar.iter().flat_map(|f| f.scalars.clone()).collect();
    all.sort();
    assert_eq!(all, (0..study.scalars.len()).collect::<Vec<_>>());
}

fn reductio() -> Command {
    Command::new(env!("CARGO_BIN_EXE_reductio"))
}

fn study(dir: &Path) -> PathBuf {
    let text = format!(
        "experiment: {}\nseed: 11\nparameters:\n\
  - {{name: lts, parameter: tendon_slack_length, factor: {{normal: {{mean: 1, sd: 0.02}}}}}}\n\
  - {{name: f0, parameter: max_isometric_force, factor: {{log-normal: {{median: 1, sigma: 0.2}}}}}}\n\
  - {{name: fix, parameter: fixation_y, offset: {{uniform: {{min: 0, max: 0}}}}}}\n",
        root().join("experiments/paper-table1.yaml").display()
    );
    let path = dir.join("s.yaml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn sobol_command_writes_the_indices_and_a_fixed_factor_gets_zero() {
    let dir = tempfile::tempdir().unwrap();
    let s = study(dir.path());
    let out = dir.path().join("out");
    let run = |out: &Path| {
        reductio()
            .arg("sobol")
            .arg(&s)
            .args(["--samples", "8", "--bootstrap", "50", "--out"])
            .arg(out)
            .output()
            .unwrap()
    };
    let r = run(&out);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    for f in [
        "sobol.csv",
        "sobol.json",
        "sobol.svg",
        "sobol.png",
        "sensitivity.md",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sobol.json")).unwrap()).unwrap();
    assert_eq!(json["evaluations"], 8 * 5);
    let outputs = json["outputs"].as_array().unwrap();
    // 2 checkpoints and 4 actions, rod and muscle peaks each.
    assert_eq!(outputs.len(), 12);
    for o in outputs {
        let f = o["factors"].as_array().unwrap();
        // `fix` has no spread: A_B^(fix) = A, so both of its indices are exactly zero.
        assert_eq!(f[2]["first_order"], 0.0, "{o}");
        assert_eq!(f[2]["total"], 0.0, "{o}");
        assert!(o["variance"].as_f64().unwrap() > 0.0, "{o}");
    }
    let csv = std::fs::read_to_string(out.join("sobol.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 12 * 3);
    // Reproducible: a second run (replacing the first) writes the same bytes.
    let again = dir.path().join("again");
    assert!(run(&again).status.success());
    // (sensitivity.md differs in the command line it quotes.)
    for f in ["sobol.csv", "sobol.json", "sobol.svg", "sobol.png"] {
        assert_eq!(
            std::fs::read(out.join(f)).unwrap(),
            std::fs::read(again.join(f)).unwrap(),
            "{f} differs"
        );
    }
    // Bad input: exit 2, nothing written.
    let bad = dir.path().join("bad");
    let r = reductio()
        .arg("sobol")
        .arg(&s)
        .args(["--samples", "1", "--out"])
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(2));
    assert!(!bad.exists());
}
