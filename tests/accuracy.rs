//! Per-run accuracy (issue 10, "wrong answers that exit 0"): the diagnostics over every sample,
//! and the automatic error estimate (a rerun at rtol/10) measured against the true error from a
//! much tighter reference solve with another method, on the two cases the issue found: the
//! stiff servo at a loose tolerance (items 5) and the damped elastic tendon whose consistency
//! metric understates the error (item 7).

use reductio::accuracy::EstimateStatus;
use reductio::config::experiment::{EstimateMode, Experiment, ResolvedDrive};
use reductio::dae::{Method, SolverOptions};
use reductio::runner::SampleSeries;
use std::path::Path;
use std::process::Command;

fn experiment(name: &str) -> Experiment {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("experiments")
        .join(name);
    Experiment::load(path).unwrap_or_else(|e| panic!("{e}"))
}

/// `exp` solved with `method` at `rtol` (atol = rtol / 100), the estimate as `mode`, with
/// `max_error`.
fn solve(
    exp: &Experiment,
    method: Method,
    rtol: f64,
    mode: EstimateMode,
    max_error: Option<f64>,
) -> reductio::RunResults {
    let mut exp = exp.clone();
    let f = exp.forward.as_mut().expect("a forward experiment");
    f.solver = SolverOptions {
        method,
        rtol,
        atol: rtol / 100.0,
        ..Default::default()
    };
    f.error_estimate = mode;
    f.max_error = max_error;
    exp.run()
        .unwrap_or_else(|e| panic!("{method} at {rtol:e}: {e}"))
}

/// max_t max_i |F_i - F_i'| / max_t max_i |F_i'| between two runs on the same samples.
fn leg_force_error(run: &SampleSeries, truth: &SampleSeries) -> f64 {
    assert_eq!(run.samples.len(), truth.samples.len());
    let (mut diff, mut scale) = (0.0f64, 0.0f64);
    for (a, b) in run.samples.iter().zip(&truth.samples) {
        assert_eq!(a.time, b.time);
        diff = diff.max((a.leg_forces - b.leg_forces).amax());
        scale = scale.max(b.leg_forces.amax());
    }
    diff / scale
}

#[test]
fn the_estimate_catches_a_loose_tolerance_on_the_stiff_servo() {
    // The case: a 10x servo gain at rtol 1e-3 (one-step methods are 36% off).
    let mut exp = experiment("forward-servo.yaml");
    let f = exp.forward.as_mut().expect("forward");
    match &mut f.drive {
        ResolvedDrive::Servo {
            kp_n_per_m,
            kd_n_s_per_m,
        } => {
            *kp_n_per_m *= 10.0;
            *kd_n_s_per_m *= 10.0;
        }
        _ => panic!("forward-servo.yaml has a servo"),
    }
    exp.checks.clear();
    // The truth: TR-BDF2 at rtol 1e-9 (ESDIRK34 at 1e-9 agrees with it to 3.3e-7).
    let truth = solve(&exp, Method::TrBdf2, 1e-9, EstimateMode::Never, None);
    let max_error = 1e-3;
    for (rtol, should_pass) in [(1e-3, false), (1e-7, true)] {
        let r = solve(
            &exp,
            Method::TrBdf2,
            rtol,
            EstimateMode::Auto,
            Some(max_error),
        );
        let fwd = r.series.forward.as_ref().expect("forward report");
        let est = fwd.error_estimate.as_ref().expect("an estimate");
        assert_eq!(est.status, EstimateStatus::Done, "{}", est.reason);
        let estimated = est.estimated_error_rel.expect("a value");
        let true_error = leg_force_error(&r.series, &truth.series);
        // The estimate is the error, to within a factor 2, over the whole path: the
        // inverse-consistency metric (0.42, set by the servo's tracking) is blind to it.
        let leg = est.leg_force_error_rel.expect("leg forces");
        assert!(
            leg / true_error > 0.5 && leg / true_error < 2.0,
            "rtol {rtol:e}: estimated {leg:.3e}, true {true_error:.3e}"
        );
        assert_eq!(true_error <= max_error, should_pass, "{true_error:.3e}");
        let check = r
            .checks()
            .iter()
            .find(|c| c.kind == "max-error")
            .expect("the max-error check");
        assert_eq!(check.passed, should_pass, "{check:?}");
        assert_eq!(check.value, Some(estimated));
        assert_eq!(r.exit_code(), if should_pass { 0 } else { 1 });
        // The diagnostics cover every sample, not only t = 0.
        assert_eq!(fwd.diagnostics.samples, r.series.samples.len());
    }
}

#[test]
fn the_estimate_sees_the_damped_tendon_error_that_consistency_understates() {
    // Item 7: ESDIRK34 at rtol 1e-6 reports a forward-vs-inverse consistency of ~1e-7, but its
    // leg forces are 1.3e-5 off (the inverse reference uses the run's own fibre states).
    let exp = experiment("muscle-laws-elastic-tendon-damped.yaml");
    let truth = solve(&exp, Method::Bdf, 1e-10, EstimateMode::Never, None);
    let r = solve(&exp, Method::Esdirk34, 1e-6, EstimateMode::Auto, None);
    let fwd = r.series.forward.as_ref().expect("forward report");
    let est = fwd.error_estimate.as_ref().expect("an estimate");
    let leg = est.leg_force_error_rel.expect("leg forces");
    let true_error = leg_force_error(&r.series, &truth.series);
    assert!(
        fwd.inverse_consistency_rel < true_error / 10.0,
        "premise: consistency {:.3e} understates {true_error:.3e}",
        fwd.inverse_consistency_rel
    );
    assert!(
        leg / true_error > 0.5 && leg / true_error < 2.0,
        "estimated {leg:.3e}, true {true_error:.3e}"
    );
    assert!(est.warning.is_none(), "1e-5 is below the warning level");
}

/// `reductio run` on a copy of forward-prescribed.yaml with `edit` applied: (exit code,
/// stdout, summary.json).
fn cli(edit: impl Fn(String) -> String) -> (i32, String, Option<serde_json::Value>) {
    let dir = tempfile::tempdir().expect("temp dir");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("experiments/forward-prescribed.yaml"))
        .expect("read")
        .replace("../models/", &format!("{}/models/", root.display()));
    let exp = dir.path().join("e.yaml");
    std::fs::write(&exp, edit(text)).expect("write");
    let out = dir.path().join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_reductio"))
        .arg("run")
        .arg(&exp)
        .arg("--out")
        .arg(&out)
        .output()
        .expect("run reductio");
    let text = String::from_utf8_lossy(&o.stdout).to_string() + &String::from_utf8_lossy(&o.stderr);
    let summary = std::fs::read(out.join("summary.json"))
        .ok()
        .map(|b| serde_json::from_slice(&b).expect("summary.json parses"));
    (o.status.code().unwrap_or(-1), text, summary)
}

const SOLVER: &str = "solver: {kind: bdf, rtol: 1.0e-8, atol: 1.0e-10}";

#[test]
fn reductio_run_reports_the_estimate_by_default_and_fails_a_declared_max_error() {
    // Default: the estimate is made (the solve is cheap) and reported in summary.json.
    let (code, text, summary) = cli(|s| s);
    let summary = summary.expect("summary.json");
    assert_eq!(code, 0, "{text}");
    let est = &summary["forward"]["error_estimate"];
    assert_eq!(est["status"], "done", "{est}");
    assert!(
        est["reason"].as_str().unwrap_or("").contains("auto"),
        "{est}"
    );
    assert_eq!(est["reference_rtol"], 1e-9);
    let eps = est["estimated_error_rel"].as_f64().expect("a number");
    assert!(eps > 0.0 && eps < 1e-5, "{eps}");
    assert!(
        text.contains("error estimate (rerun at rtol 1.0e-9)"),
        "{text}"
    );
    let d = &summary["forward"]["diagnostics"];
    assert_eq!(d["samples"], summary["samples"]);
    assert!(d["leg_length_error_mm"]["at_s"].as_f64().is_some(), "{d}");

    // A declared max_error below what a loose tolerance achieves: exit 1, the check failed.
    let loose = "solver: {kind: bdf, rtol: 1.0e-3, atol: 1.0e-5}\n  max_error: 1.0e-6";
    let (code, text, summary) = cli(|s| s.replace(SOLVER, loose));
    let summary = summary.expect("summary.json");
    assert_eq!(code, 1, "{text}");
    let check = summary["checks"]
        .as_array()
        .and_then(|c| c.iter().find(|c| c["kind"] == "max-error"))
        .expect("a max-error check");
    assert_eq!(check["passed"], false, "{check}");
    assert!(check["value"].as_f64().expect("value") > 1e-6);
    assert!(text.contains("check FAIL"), "{text}");

    // `never` skips it and says so.
    let (code, _, summary) =
        cli(|s| s.replace(SOLVER, &format!("{SOLVER}\n  error_estimate: never")));
    assert_eq!(code, 0);
    let est = &summary.expect("summary.json")["forward"]["error_estimate"];
    assert_eq!(est["status"], "skipped", "{est}");
    assert!(est["estimated_error_rel"].is_null());
}

#[test]
fn estimate_settings_are_checked_with_their_line() {
    let (code, text, _) =
        cli(|s| s.replace(SOLVER, &format!("{SOLVER}\n  error_estimate: sometimes")));
    assert_eq!(code, 2, "{text}");
    assert!(
        text.contains("e.yaml:") && text.contains("forward.error_estimate"),
        "{text}"
    );
    let both = format!("{SOLVER}\n  error_estimate: never\n  max_error: 1.0e-4");
    let (code, text, _) = cli(|s| s.replace(SOLVER, &both));
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("forward.max_error"), "{text}");
    let (code, text, _) = cli(|s| s.replace(SOLVER, &format!("{SOLVER}\n  max_error: 0")));
    assert_eq!(code, 2, "{text}");
}

/// Item 6: the constant (paper) profile steps the speed at each action's ends; prescribed legs
/// cannot follow a velocity step (it needs an impulsive leg force), so the combination is
/// refused, with the action and the reason, instead of drifting 0.23 mm without a warning.
#[test]
fn prescribed_legs_refuse_the_constant_profile_with_the_reason() {
    let (code, text, summary) = cli(|s| {
        s.replace(
            "profile: {trapezoidal: {accel_time_s: 0.5}}",
            "profile: constant",
        )
    });
    assert_eq!(code, 2, "{text}");
    assert!(summary.is_none(), "nothing is written");
    for needle in [
        "e.yaml:",
        "forward.drive.prescribed-legs",
        "action 1",
        "impulsive leg force",
        "trapezoidal or quintic",
    ] {
        assert!(text.contains(needle), "lacks {needle:?}: {text}");
    }
}

/// The profiles prescribed legs accept are followed within a declared leg tolerance over every
/// sample, on the Table 1 path and on a path five times as fast with short ramps.
#[test]
fn prescribed_legs_meet_the_declared_leg_tolerance_on_every_accepted_profile() {
    use reductio::path::{PlannedPath, Profile};
    // Declared: 1e-4 mm (the constant profile drifted 0.23 mm on this path).
    const LEG_TOLERANCE_MM: f64 = 1e-4;
    let base = experiment("forward-prescribed.yaml");
    let cases = [
        (
            "trapezoidal 0.5 s",
            Profile::Trapezoidal { accel_time_s: 0.5 },
            1.0,
        ),
        ("quintic", Profile::Quintic, 1.0),
        (
            "trapezoidal 0.1 s, 5x speed",
            Profile::Trapezoidal { accel_time_s: 0.1 },
            5.0,
        ),
    ];
    for (name, profile, speed_up) in cases {
        let mut exp = base.clone();
        let actions = exp
            .path
            .actions
            .iter()
            .cloned()
            .map(|mut a| {
                a.profile = profile;
                a.speed *= speed_up;
                a
            })
            .collect();
        exp.path = PlannedPath::new(exp.path.start, exp.path.pivot, actions);
        exp.checkpoints.clear();
        exp.checks.clear();
        let r = solve(&exp, Method::Bdf, 1e-8, EstimateMode::Never, None);
        let d = &r.series.forward.as_ref().expect("forward").diagnostics;
        assert_eq!(d.samples, r.series.samples.len());
        assert!(
            d.leg_length_error_mm.max <= LEG_TOLERANCE_MM,
            "{name}: legs {:.3e} mm off at t = {} s",
            d.leg_length_error_mm.max,
            d.leg_length_error_mm.at_s
        );
    }
}
