//! Bad input through the command line: every case exits with code 2 (invalid input) or 3
//! (numerical failure), names the file, the field and the line and does not panic. Invalid
//! input leaves no output behind; a numerical failure (issue 10 item 4) leaves the outputs up to
//! the failure, each a whole file, and a summary.json marked failed with the stop reason.

use std::path::{Path, PathBuf};
use std::process::Command;

struct Case {
    dir: tempfile::TempDir,
}

impl Case {
    /// A copy of the paper experiment and its model files, with `from` replaced by `to` in `file`
    /// (`robot`, `model` or `experiment`).
    fn new(file: &str, from: &str, to: &str) -> Case {
        let (from, to) = (from.to_string(), to.to_string());
        Case::with(file, move |text| {
            assert!(text.contains(&from), "fixture lacks {from:?}");
            text.replacen(&from, &to, 1)
        })
    }

    /// A copy of the paper experiment and its model files, with `edit` applied to `file`.
    fn with(file: &str, edit: impl Fn(String) -> String) -> Case {
        let dir = tempfile::tempdir().expect("temp dir");
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        std::fs::create_dir_all(dir.path().join("models")).expect("mkdir");
        std::fs::create_dir_all(dir.path().join("experiments")).expect("mkdir");
        for (key, rel) in [
            ("robot", "models/hexapod-default.yaml"),
            ("model", "models/femur-lower-middle-8.yaml"),
            ("base", "models/femur-lower-middle-8b.yaml"),
            ("experiment", "experiments/paper-table1-gait2392.yaml"),
        ] {
            let text = std::fs::read_to_string(root.join(rel)).expect("read fixture");
            // These cases are about input errors, not calibration: run the uncalibrated 8.
            let text = text.replace(
                "../models/femur-lower-middle-8b-calibrated.yaml   #",
                "../models/femur-lower-middle-8.yaml   #",
            );
            let text = if key == file { edit(text) } else { text };
            std::fs::write(dir.path().join(rel), text).expect("write fixture");
        }
        Case { dir }
    }

    fn experiment(&self) -> PathBuf {
        self.dir
            .path()
            .join("experiments/paper-table1-gait2392.yaml")
    }

    fn out(&self) -> PathBuf {
        self.dir.path().join("out")
    }

    /// Run `reductio run`; return (exit code, stderr).
    fn run(&self) -> (i32, String) {
        let output = Command::new(env!("CARGO_BIN_EXE_reductio"))
            .arg("run")
            .arg(self.experiment())
            .arg("--out")
            .arg(self.out())
            .output()
            .expect("run the binary");
        let stderr = String::from_utf8_lossy(&output.stderr).to_string();
        assert!(!stderr.contains("panicked"), "panic: {stderr}");
        (output.status.code().unwrap_or(-1), stderr)
    }

    fn assert_fails(&self, code: i32, needles: &[&str]) {
        let (got, stderr) = self.run();
        assert_eq!(got, code, "stderr: {stderr}");
        for n in needles {
            assert!(stderr.contains(n), "stderr lacks {n:?}: {stderr}");
        }
        let leftovers: Vec<_> = std::fs::read_dir(self.out())
            .map(|d| d.flatten().map(|e| e.path()).collect())
            .unwrap_or_default();
        assert!(leftovers.is_empty(), "output left behind: {leftovers:?}");
    }

    /// Runs, expects exit `code` with `needles` in stderr, and the outputs a failed run leaves:
    /// `timeseries.csv` (the header and whole rows up to the failure, none after `time_s`),
    /// `resolved.json`, and `summary.json` with `stop` = {`reason`, `failed`: true, `time_s`},
    /// no checks evaluated, no figures and no temporary file. Returns the summary.
    fn assert_fails_leaving_outputs(
        &self,
        code: i32,
        reason: &str,
        needles: &[&str],
    ) -> serde_json::Value {
        let (got, stderr) = self.run();
        assert_eq!(got, code, "stderr: {stderr}");
        for n in needles {
            assert!(stderr.contains(n), "stderr lacks {n:?}: {stderr}");
        }
        let mut written: Vec<String> = std::fs::read_dir(self.out())
            .expect("the output folder exists")
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        written.sort();
        assert_eq!(
            written,
            ["resolved.json", "summary.json", "timeseries.csv"],
            "exactly the three data files, no figure, no temporary"
        );
        let summary: serde_json::Value = serde_json::from_slice(
            &std::fs::read(self.out().join("summary.json")).expect("read summary.json"),
        )
        .expect("summary.json is whole JSON");
        let stop = &summary["stop"];
        assert_eq!(stop["reason"], reason, "{summary}");
        assert_eq!(stop["failed"], true);
        assert_eq!(summary["all_checks_passed"], false);
        assert_eq!(summary["checks"].as_array().map(Vec::len), Some(0));
        let t_stop = stop["time_s"].as_f64().expect("stop time");
        serde_json::from_slice::<serde_json::Value>(
            &std::fs::read(self.out().join("resolved.json")).expect("read resolved.json"),
        )
        .expect("resolved.json is whole JSON");
        let csv = std::fs::read_to_string(self.out().join("timeseries.csv")).expect("read csv");
        let mut lines = csv.lines();
        let width = lines.next().expect("a header").split(',').count();
        let mut rows = 0;
        for line in lines {
            let fields: Vec<&str> = line.split(',').collect();
            assert_eq!(fields.len(), width, "a whole row: {line}");
            let t: f64 = fields[0].parse().expect("a time");
            assert!(t <= t_stop, "a row at {t} s after the stop at {t_stop} s");
            rows += 1;
        }
        assert_eq!(summary["samples"].as_u64(), Some(rows), "{summary}");
        summary
    }
}

#[test]
fn the_unmodified_experiment_runs() {
    let case = Case::new("experiment", "name: paper-table1", "name: paper-table1");
    let (code, stderr) = case.run();
    assert!(code == 0 || code == 1, "{stderr}");
    for f in ["timeseries.csv", "summary.json", "resolved.json"] {
        assert!(case.out().join(f).is_file(), "{f} missing");
    }
}

#[test]
fn a_typo_in_a_key_names_the_key_and_line() {
    Case::new("experiment", "sample_rate_hz: 100", "sample_rate_hx: 100")
        .assert_fails(2, &["paper-table1-gait2392.yaml:", "sample_rate_hx"]);
}

#[test]
fn a_negative_mass_names_the_field_and_line() {
    Case::new("robot", "mass_kg: 5.0", "mass_kg: -5.0").assert_fails(
        2,
        &[
            "hexapod-default.yaml:",
            "moving_body.mass_kg",
            "expected a number in",
        ],
    );
}

#[test]
fn a_non_positive_f0_names_the_muscle_field_and_line() {
    Case::new(
        "model",
        "max_isometric_force_n: 804.0",
        "max_isometric_force_n: 0",
    )
    .assert_fails(
        2,
        &[
            "femur-lower-middle-8.yaml:",
            "muscles[1].max_isometric_force_n",
        ],
    );
}

#[test]
fn a_blank_or_repeated_muscle_name_names_the_entry_and_line() {
    Case::new("model", "name: \"bifemsh_r\"", "name: \"  \"").assert_fails(
        2,
        &[
            "femur-lower-middle-8.yaml:19",
            "muscles[1].name",
            "expected a non-empty name",
        ],
    );
    Case::new("model", "name: \"bifemsh_r\"", "name: \"bifemlh_r\"").assert_fails(
        2,
        &[
            "femur-lower-middle-8.yaml:19",
            "muscles[1].name",
            "duplicate muscle name 'bifemlh_r'",
        ],
    );
}

#[test]
fn a_string_where_a_number_belongs_names_the_line() {
    Case::new("experiment", "amount_mm: 20,", "amount_mm: twenty,")
        .assert_fails(2, &["paper-table1-gait2392.yaml:"]);
}

#[test]
fn nan_is_rejected_with_its_line() {
    Case::new("robot", "mass_kg: 5.0", "mass_kg: .nan").assert_fails(2, &["hexapod-default.yaml:"]);
}

#[test]
fn collinear_legs_are_a_singular_jacobian_with_the_time() {
    // Every leg parallel to X: J has rank 3.
    let joints = "geometry:\n  joints:\n    base_mm: [[100, 150, 0], [100, 75, 130], [100, -75, 130], [100, -150, 0], [100, -75, -130], [100, 75, -130]]\n    platform_mm: [[-100, 150, 0], [-100, 75, 130], [-100, -75, 130], [-100, -150, 0], [-100, -75, -130], [-100, 75, -130]]\nlegs:";
    let summary = Case::with("robot", |text| {
        let start = text.find("geometry:").expect("geometry block");
        let end = text.find("legs:").expect("legs block");
        format!("{}{joints}{}", &text[..start], &text[end + "legs:".len()..])
    })
    .assert_fails_leaving_outputs(3, "limit-crossed", &["singular", "t = 0.0000 s"]);
    assert_eq!(summary["stop"]["time_s"], 0.0);
    let event = &summary["safety_events"][0];
    assert_eq!(event["limit"], "jacobian-condition", "{summary}");
    assert_eq!(event["stopped_run"], true);
}

#[test]
fn a_muscle_with_coincident_points_is_reported_by_name() {
    let summary = Case::new(
        "model",
        "distal_mm: [-181.8207, 29.4300, -31.7578]",
        "distal_mm: [213.5300, -14.0600, -52.4179]",
    )
    .assert_fails_leaving_outputs(
        3,
        "numerical-failure",
        &["bifemlh_r", "zero length", "t = 0.0000 s"],
    );
    assert_eq!(summary["stop"]["time_s"], 0.0);
    // The failure is no limit crossing: no force margin is read from the failed sample.
    assert_eq!(summary["safety_events"], serde_json::json!([]), "{summary}");
}

#[test]
fn validate_reports_ok_and_errors() {
    let case = Case::new(
        "model",
        "pennation_angle_deg: 23.0",
        "pennation_angle_deg: 95",
    );
    let run = |p: &Path| {
        let o = Command::new(env!("CARGO_BIN_EXE_reductio"))
            .arg("validate")
            .arg(p)
            .output()
            .expect("run");
        (
            o.status.code().unwrap_or(-1),
            String::from_utf8_lossy(&o.stdout).to_string() + &String::from_utf8_lossy(&o.stderr),
        )
    };
    let (code, text) = run(&case.dir.path().join("models/hexapod-default.yaml"));
    assert_eq!(code, 0, "{text}");
    let (code, text) = run(&case.dir.path().join("models/femur-lower-middle-8.yaml"));
    assert_eq!(code, 2, "{text}");
    assert!(
        text.contains("muscles[1].pennation_angle_deg") && text.contains("[0, 90)"),
        "{text}"
    );
    // The shipped study and fracture-case files validate too.
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (code, text) = run(&repo.join("experiments/studies/paper-table1-population.yaml"));
    assert_eq!(code, 0, "{text}");
    assert!(text.contains("study 'paper-table1-population'"), "{text}");
    let (code, text) = run(&repo.join("experiments/planning/case-01.yaml"));
    assert_eq!(code, 0, "{text}");
    assert!(text.contains("fracture case 'case-01'"), "{text}");
}

/// Run the binary with `args`; return (exit code, stderr).
fn reductio(args: &[&std::ffi::OsStr]) -> (i32, String) {
    let output = Command::new(env!("CARGO_BIN_EXE_reductio"))
        .args(args)
        .output()
        .expect("run reductio");
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert!(!stderr.contains("panicked"), "panic: {stderr}");
    (output.status.code().unwrap_or(-1), stderr)
}

#[test]
fn a_law_with_differential_states_under_inverse_analysis_is_a_usage_error() {
    // Exit 2 (usage), not 3 "at t = 0": the model is valid, the analysis cannot run it.
    Case::new(
        "model",
        "default_law: zajac-passive",
        "default_law: {elastic-tendon-damped: {}}",
    )
    .assert_fails(2, &["differential states", "analysis: forward"]);
}

#[test]
fn bench_usage_errors_exit_2_and_write_nothing() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("bench");
    let forward = root.join("experiments/forward-prescribed.yaml");
    let inverse = root.join("experiments/stretch-inverse.yaml");
    let cases: [(&Path, &[&str], &str); 5] = [
        (&inverse, &[], "forward experiment"),
        (&forward, &["--repeats", "0"], "--repeats"),
        (&forward, &["--tolerances", "0"], "--tolerances"),
        (&forward, &["--reference-rtol", "0"], "--reference-rtol"),
        (
            &forward,
            &[
                "--tolerances",
                "1e-4",
                "--cost-muscles",
                "8",
                "--cost-rtol",
                "0",
            ],
            "--cost-rtol",
        ),
    ];
    for (experiment, extra, needle) in cases {
        let mut args: Vec<&std::ffi::OsStr> = vec![
            "bench".as_ref(),
            experiment.as_os_str(),
            "--out".as_ref(),
            out.as_os_str(),
        ];
        args.extend(extra.iter().map(|a| std::ffi::OsStr::new(*a)));
        let (code, stderr) = reductio(&args);
        assert_eq!(code, 2, "{extra:?}: {stderr}");
        assert!(
            stderr.contains(needle),
            "{extra:?}: stderr lacks {needle:?}: {stderr}"
        );
        assert!(!stderr.contains("t = 0"), "{extra:?}: {stderr}");
        assert!(!out.exists(), "{extra:?}: output written");
    }
}
