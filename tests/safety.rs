//! Safety limits checked during the run (issue 10 item 3, issue 13 item 6): the first crossing
//! of a limit is found at its analytic time, stops the run where it must, and a failed or
//! stopped run leaves its outputs and a summary.json that says why.

use reductio::config::experiment::{load_experiment, Experiment};
use reductio::dae::{Method, SolverOptions};
use reductio::error::{Error, NumericalError};
use reductio::path::PlannedPath;
use reductio::runner::{run_forward, run_forward_until_stop, run_inverse_until_stop, StopKind};
use reductio::safety::LimitKind;
use std::path::Path;
use std::process::Command;

fn experiment(name: &str) -> Experiment {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("experiments")
        .join(name);
    load_experiment(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// The experiment's Stewart platform.
fn stewart(exp: &Experiment) -> &reductio::mechanics::actuator::StewartPlatform {
    exp.robot.stewart().expect("a Stewart platform")
}

/// The longest leg (m) on the planned path at `t` in action 0.
fn longest_leg(exp: &Experiment, t: f64) -> f64 {
    let pose = exp.path.state(0, t).pose;
    stewart(exp).geometry.kinematics(&pose).lengths.max()
}

/// Sets the stroke maximum to the longest leg at `t_star` and checks that no leg reaches it
/// before (the legs lengthen monotonically during the stretch), so `t_star` is the analytic
/// crossing time.
fn stroke_ends_at(exp: &mut Experiment, t_star: f64) {
    let bound = longest_leg(exp, t_star);
    for i in 0..1000 {
        let t = t_star * i as f64 / 1000.0;
        assert!(
            longest_leg(exp, t) < bound,
            "premise: no crossing before {t_star} s"
        );
    }
    exp.robot
        .stewart_mut()
        .expect("a Stewart platform")
        .stroke_m[1] = bound;
}

#[test]
fn a_forward_stroke_crossing_stops_at_its_analytic_time() {
    let mut exp = experiment("forward-prescribed.yaml");
    exp.path = PlannedPath::new(
        exp.path.start,
        exp.path.pivot,
        exp.path.actions[..1].to_vec(),
    );
    exp.checkpoints.clear();
    exp.checks.clear();
    let t_star = 2.5;
    stroke_ends_at(&mut exp, t_star);
    for method in Method::ALL.into_iter().filter(|m| m.is_available()) {
        let f = exp.forward.as_mut().expect("forward settings");
        f.solver = SolverOptions {
            method,
            rtol: 1e-8,
            atol: 1e-10,
            ..Default::default()
        };
        let r = run_forward_until_stop(&exp).unwrap_or_else(|e| panic!("{method}: {e}"));
        assert_eq!(r.stop.reason, StopKind::LimitCrossed, "{method}");
        assert!(r.stop.failed);
        let e = r
            .events
            .iter()
            .find(|e| e.limit == LimitKind::LegStroke)
            .expect("a stroke event");
        assert!(e.stopped_run && e.side == "max");
        assert!(
            (e.time_s - t_star).abs() < 1e-6,
            "{method}: crossing at {} s, analytic {t_star} s",
            e.time_s
        );
        // The pose at the crossing is the planned one there (prescribed legs).
        let planned = exp.path.state(0, t_star).pose.position * 1e3;
        assert!((e.pose.position_mm[0] - planned.x).abs() < 1e-5);
        // Outputs stop at the crossing; the library's plain entry point reports the failure.
        let last = r.samples.last().expect("samples before the crossing").time;
        assert!(last <= e.time_s && last > t_star - 0.011, "{last}");
        match run_forward(&exp) {
            Err(Error::Numerical(NumericalError::LegOutOfStroke { time, .. })) => {
                assert!((time - t_star).abs() < 1e-6)
            }
            other => panic!("{method}: expected a stroke failure, got {other:?}"),
        }
    }
}

#[test]
fn an_inverse_stroke_crossing_is_found_to_round_off_on_a_ramp() {
    // During the first ramp (constant acceleration): t* = 0.3 s is not a sample time.
    let mut exp = experiment("stretch-inverse.yaml");
    exp.sample_rate_hz = 7.0;
    let t_star = 0.3;
    stroke_ends_at(&mut exp, t_star);
    let r = run_inverse_until_stop(&exp, |_, _| {}).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(r.stop.reason, StopKind::LimitCrossed);
    let e = &r.events[0];
    assert_eq!(e.limit, LimitKind::LegStroke);
    assert!((e.time_s - t_star).abs() < 1e-9, "{} s", e.time_s);
    assert!((e.value - e.bound).abs() < 1e-9, "{} mm", e.value - e.bound);
}

#[test]
fn a_leg_force_crossing_is_recorded_and_stops_only_when_declared() {
    let mut exp = experiment("stretch-inverse.yaml");
    let full = run_inverse_until_stop(&exp, |_, _| {}).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(full.stop.reason, StopKind::Completed);
    assert!(full.events.is_empty());
    // A force limit between the first and the last sample's peak leg force.
    let first = full.samples.first().expect("samples").peak_leg().0;
    let last = full.samples.last().expect("samples").peak_leg().0;
    assert!(last > first + 1.0, "{first} -> {last} N");
    exp.robot
        .stewart_mut()
        .expect("a Stewart platform")
        .max_force_n = 0.5 * (first + last);
    let r = run_inverse_until_stop(&exp, |_, _| {}).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(r.stop.reason, StopKind::Completed);
    let e = r
        .events
        .iter()
        .find(|e| e.limit == LimitKind::LegForce)
        .expect("a force event");
    assert!(!e.stopped_run);
    assert!(
        (e.value - e.bound).abs() < 1e-6,
        "{} N at the crossing",
        e.value
    );
    assert_eq!(r.samples.len(), full.samples.len());
    // Declared in stop_on, the same crossing ends the run there.
    exp.stop_on = vec![LimitKind::LegForce];
    let stopped = run_inverse_until_stop(&exp, |_, _| {}).unwrap_or_else(|err| panic!("{err}"));
    assert_eq!(stopped.stop.reason, StopKind::StopOnLimit);
    assert!(!stopped.stop.failed);
    assert_eq!(stopped.events[0].time_s, e.time_s);
    assert!(stopped.samples.last().expect("samples").time <= e.time_s);
    assert_eq!(stopped.stop.exit_code(true), 5);
}

/// A copy of forward-prescribed.yaml and its models in a temporary directory, with `edit`
/// applied to the experiment and `edit_robot` to the robot file.
fn cli_run(
    edit: impl Fn(String) -> String,
    edit_robot: impl Fn(String) -> String,
) -> (i32, serde_json::Value, String, tempfile::TempDir) {
    let dir = tempfile::tempdir().expect("temp dir");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for sub in ["models", "experiments"] {
        std::fs::create_dir_all(dir.path().join(sub)).expect("mkdir");
    }
    for (rel, f) in [
        (
            "experiments/forward-prescribed.yaml",
            &edit as &dyn Fn(String) -> String,
        ),
        ("models/hexapod-default.yaml", &edit_robot),
        ("models/femur-lower-middle-8.yaml", &|s| s),
    ] {
        let text = std::fs::read_to_string(root.join(rel)).expect("read fixture");
        std::fs::write(dir.path().join(rel), f(text)).expect("write fixture");
    }
    let out = dir.path().join("out");
    let output = Command::new(env!("CARGO_BIN_EXE_reductio"))
        .arg("run")
        .arg(dir.path().join("experiments/forward-prescribed.yaml"))
        .arg("--out")
        .arg(&out)
        .output()
        .expect("run reductio");
    let summary: serde_json::Value = serde_json::from_slice(
        &std::fs::read(out.join("summary.json")).expect("summary.json is written"),
    )
    .expect("summary.json parses");
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).expect("timeseries.csv");
    (output.status.code().unwrap_or(-1), summary, csv, dir)
}

#[test]
fn a_solver_failure_leaves_the_outputs_and_a_failed_summary() {
    let (code, summary, csv, _dir) = cli_run(
        |s| {
            s.replace(
                "{kind: bdf, rtol: 1.0e-8, atol: 1.0e-10}",
                "{kind: bdf, rtol: 1.0e-8, atol: 1.0e-10, max_steps: 200}",
            )
        },
        |s| s,
    );
    assert_eq!(code, 3);
    let stop = &summary["stop"];
    assert_eq!(stop["reason"], "solver-failure");
    assert_eq!(stop["failed"], true);
    let t = stop["time_s"].as_f64().expect("stop time");
    assert!(t > 0.0 && t < 21.5, "{t}");
    assert!(stop["message"]
        .as_str()
        .expect("message")
        .contains("maximum of 200 steps"));
    assert_eq!(summary["all_checks_passed"], false);
    assert_eq!(summary["forward"]["stats"]["steps"], 200);
    // The samples computed before the failure, and none after it.
    let rows = csv.lines().count() - 1;
    assert!(rows > 1 && (rows as u64) < summary["samples"].as_u64().unwrap_or(0) + 2);
    let last_time: f64 = csv
        .lines()
        .last()
        .and_then(|l| l.split(',').next())
        .and_then(|v| v.parse().ok())
        .expect("a last time");
    assert!(last_time <= t, "{last_time} > {t}");
}

#[test]
fn stop_on_ends_the_run_with_exit_code_5() {
    let (code, summary, _csv, _dir) = cli_run(
        |s| format!("{s}\nstop_on: [leg-force]\n"),
        |s| s.replace("max_force_n: 1500", "max_force_n: 60"),
    );
    assert_eq!(code, 5, "{summary}");
    assert_eq!(summary["stop"]["reason"], "stop-on-limit");
    assert_eq!(summary["stop"]["failed"], false);
    let e = &summary["safety_events"][0];
    assert_eq!(e["limit"], "leg-force");
    assert_eq!(e["located_by"], "solver-root-finding");
    assert_eq!(e["stopped_run"], true);
    let t = e["time_s"].as_f64().expect("time");
    assert!(t > 0.0 && t < 21.5);
    assert!(
        (e["value"].as_f64().expect("value") - 60.0).abs() < 0.5,
        "{e}"
    );
}
