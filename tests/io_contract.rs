//! The input and output contract of the command line: no output over an input (through symlinks
//! too), no write outside the output folder, bounded work, outputs whole or absent, and errors
//! that say what is wrong with which field and line. Each test fails on the code before issue 15.

use std::path::{Path, PathBuf};
use std::process::Command;

/// A copy of the paper experiment with its robot and models in a temporary folder.
struct Fixture {
    dir: tempfile::TempDir,
}

impl Fixture {
    fn new() -> Fixture {
        Fixture::edited(|t| t)
    }

    /// The fixture with `edit` applied to the experiment's text.
    fn edited(edit: impl Fn(String) -> String) -> Fixture {
        let dir = tempfile::tempdir().expect("temp dir");
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        for d in ["models", "experiments/data"] {
            std::fs::create_dir_all(dir.path().join(d)).expect("mkdir");
        }
        for rel in [
            "models/hexapod-default.yaml",
            "models/femur-lower-middle-8.yaml",
            "models/femur-lower-middle-8b.yaml",
            "experiments/paper-table1.yaml",
            "experiments/forward-leg-forces.yaml",
            "experiments/data/stretch-inverse-timeseries.csv",
        ] {
            // The experiment is the first reproduction attempt (gait2392 muscles on the coaxial
            // ring), named as the paper experiment: it needs only the files copied here.
            let source = match rel {
                "experiments/paper-table1.yaml" => "experiments/paper-table1-gait2392.yaml",
                other => other,
            };
            let mut text = std::fs::read_to_string(root.join(source)).expect("read fixture");
            if rel == "experiments/paper-table1.yaml" {
                text = edit(
                    text.replace("name: paper-table1-gait2392", "name: paper-table1")
                        .replace(
                            "../models/femur-lower-middle-8b-calibrated.yaml   #",
                            "../models/femur-lower-middle-8.yaml   #",
                        ),
                );
            }
            std::fs::write(dir.path().join(rel), text).expect("write fixture");
        }
        Fixture { dir }
    }

    fn path(&self, rel: &str) -> PathBuf {
        self.dir.path().join(rel)
    }

    fn experiment(&self) -> PathBuf {
        self.path("experiments/paper-table1.yaml")
    }

    /// Replace `from` by `to` in the file `rel` (which must contain it).
    fn replace(&self, rel: &str, from: &str, to: &str) {
        let p = self.path(rel);
        let text = std::fs::read_to_string(&p).expect("read");
        assert!(text.contains(from), "{rel} lacks {from:?}");
        std::fs::write(&p, text.replacen(from, to, 1)).expect("write");
    }
}

/// Run the binary with `args` in `cwd`; (exit code, stdout + stderr). Fails on a panic.
fn reductio(cwd: &Path, args: &[&std::ffi::OsStr]) -> (i32, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_reductio"))
        .current_dir(cwd)
        .args(args)
        .output()
        .expect("run the binary");
    let text = String::from_utf8_lossy(&o.stdout).to_string() + &String::from_utf8_lossy(&o.stderr);
    assert!(!text.contains("panicked"), "panic: {text}");
    (o.status.code().unwrap_or(-1), text)
}

fn os(s: &str) -> &std::ffi::OsStr {
    std::ffi::OsStr::new(s)
}

/// Every file under `dir`, recursively.
fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                out.extend(files_under(&p));
            } else {
                out.push(p);
            }
        }
    }
    out
}

/// `validate` on the fixture's experiment: (exit code, output).
fn validate(f: &Fixture) -> (i32, String) {
    reductio(f.dir.path(), &[os("validate"), f.experiment().as_os_str()])
}

#[test]
fn calibration_writes_over_the_experiment_is_refused() {
    let f = Fixture::new();
    f.replace(
        "experiments/paper-table1.yaml",
        "writes: ../models/femur-lower-middle-8b-calibrated.yaml",
        "writes: paper-table1.yaml",
    );
    let before = std::fs::read(f.experiment()).expect("read");
    let (code, text) = reductio(f.dir.path(), &[os("calibrate"), f.experiment().as_os_str()]);
    assert_eq!(code, 2, "{text}");
    assert!(
        text.contains("calibration.writes") && text.contains("input"),
        "{text}"
    );
    assert_eq!(std::fs::read(f.experiment()).expect("read"), before);
}

#[cfg(unix)]
#[test]
fn calibration_writes_through_a_symlink_to_the_robot_is_refused() {
    let f = Fixture::new();
    std::os::unix::fs::symlink("hexapod-default.yaml", f.path("models/alias.yaml"))
        .expect("symlink");
    f.replace(
        "experiments/paper-table1.yaml",
        "writes: ../models/femur-lower-middle-8b-calibrated.yaml",
        "writes: ../models/alias.yaml",
    );
    let (code, text) = validate(&f);
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("calibration.writes"), "{text}");
}

/// `run` of the fixture's experiment into `out` exits 2, refusing to write over an input, and
/// leaves the experiment as it was.
fn assert_run_refused_over_the_experiment(f: &Fixture, out: &Path) {
    let before = std::fs::read(f.experiment()).expect("read");
    let (code, text) = reductio(
        f.dir.path(),
        &[
            os("run"),
            f.experiment().as_os_str(),
            os("--out"),
            out.as_os_str(),
        ],
    );
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("refusing to write over an input"), "{text}");
    assert_eq!(std::fs::read(f.experiment()).expect("read"), before);
}

#[cfg(unix)]
#[test]
fn a_run_output_that_is_an_input_is_refused() {
    let f = Fixture::new();
    let out = f.path("out");
    std::fs::create_dir_all(&out).expect("mkdir");
    // out/summary.json is a symlink to the experiment file itself.
    std::os::unix::fs::symlink(f.experiment(), out.join("summary.json")).expect("symlink");
    assert_run_refused_over_the_experiment(&f, &out);
    assert!(!out.join("timeseries.csv").exists());
}

/// A run that fails part-way writes its outputs up to the failure (issue 10), but through the
/// same check: never over an input, and nothing at all when one output is an input.
#[cfg(unix)]
#[test]
fn a_failed_run_does_not_write_over_an_input_either() {
    let f = Fixture::new();
    // A stroke that the stretch leaves after a few seconds: the run fails with exit 3.
    f.replace(
        "models/hexapod-default.yaml",
        "max_length_mm: 310",
        "max_length_mm: 232",
    );
    let out = f.path("out");
    let (code, text) = reductio(
        f.dir.path(),
        &[
            os("run"),
            f.experiment().as_os_str(),
            os("--out"),
            out.as_os_str(),
        ],
    );
    assert_eq!(code, 3, "{text}");
    assert!(text.contains("out of stroke"), "{text}");
    assert!(out.join("summary.json").is_file() && out.join("timeseries.csv").is_file());
    // The same failing run, with summary.json a symlink to the experiment.
    let out = f.path("out2");
    std::fs::create_dir_all(&out).expect("mkdir");
    std::os::unix::fs::symlink(f.experiment(), out.join("summary.json")).expect("symlink");
    assert_run_refused_over_the_experiment(&f, &out);
    assert_eq!(files_under(&out), vec![out.join("summary.json")]);
}

#[test]
fn a_run_into_the_folder_of_its_leg_force_table_is_refused() {
    // `report --out experiments/data` would copy figures and README.md there; the leg-force
    // table of forward-leg-forces is named timeseries.csv in run/: make it an input.
    let f = Fixture::new();
    std::fs::create_dir_all(f.path("rep/run")).expect("mkdir");
    std::fs::rename(
        f.path("experiments/data/stretch-inverse-timeseries.csv"),
        f.path("rep/run/timeseries.csv"),
    )
    .expect("move");
    f.replace(
        "experiments/forward-leg-forces.yaml",
        "csv: data/stretch-inverse-timeseries.csv",
        "csv: ../rep/run/timeseries.csv",
    );
    let before = std::fs::read(f.path("rep/run/timeseries.csv")).expect("read");
    let (code, text) = reductio(
        f.dir.path(),
        &[
            os("run"),
            f.path("experiments/forward-leg-forces.yaml").as_os_str(),
            os("--out"),
            f.path("rep/run").as_os_str(),
        ],
    );
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("refusing to write over an input"), "{text}");
    assert_eq!(
        std::fs::read(f.path("rep/run/timeseries.csv")).expect("read"),
        before
    );
}

#[test]
fn experiment_names_that_are_not_safe_folder_names_are_refused() {
    for bad in [
        "\"../../../x\"",
        "\"\"",
        "\"/tmp/x\"",
        "\".hidden\"",
        "\"a/b\"",
    ] {
        let f = Fixture::edited(|t| t.replacen("name: paper-table1", &format!("name: {bad}"), 1));
        let (code, text) = reductio(f.dir.path(), &[os("run"), f.experiment().as_os_str()]);
        assert_eq!(code, 2, "{bad}: {text}");
        assert!(
            text.contains("paper-table1.yaml:") && text.contains("name:"),
            "{bad}: {text}"
        );
        // Nothing written anywhere: not in the fixture, not above it.
        let written: Vec<_> = files_under(f.dir.path())
            .into_iter()
            .filter(|p| !p.starts_with(f.path("models")) && !p.starts_with(f.path("experiments")))
            .collect();
        assert!(written.is_empty(), "{bad}: wrote {written:?}");
    }
    assert!(!Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../x")
        .exists());
}

#[test]
fn a_path_too_slow_or_too_long_is_refused_before_allocating() {
    for (from, to, field) in [
        ("speed_mm_s: 5}", "speed_mm_s: 1e-300}", "speed_mm_s"),
        ("amount_mm: 20,", "amount_mm: 1e308,", "amount_mm"),
        ("speed_mm_s: 5}", "speed_mm_s: 5e-324}", "speed_mm_s"),
        (
            "sample_rate_hz: 100",
            "sample_rate_hz: 5e-324",
            "sample_rate_hz",
        ),
        (
            "sample_rate_hz: 100",
            "sample_rate_hz: 100000",
            "sample_rate_hz",
        ),
        ("accel_time_s: 0.5", "accel_time_s: 1e300", "accel_time_s"),
        (
            "gravity_m_s2: [0, 0, -9.81]",
            "gravity_m_s2: [0, 0, -1e308]",
            "gravity_m_s2",
        ),
    ] {
        let f = Fixture::edited(|t| t.replacen(from, to, 1));
        let (code, text) = validate(&f);
        assert_eq!(code, 2, "{to}: {text}");
        assert!(
            text.contains(field) && text.contains("paper-table1.yaml:"),
            "{to}: {text}"
        );
        // Bounds print readably: no 300-digit numbers.
        assert!(
            !text.contains("0000000000000000000"),
            "{to}: unreadable number in {text}"
        );
    }
}

#[test]
fn the_smallest_subnormal_amount_is_an_error_not_a_panic() {
    for (from, to) in [
        ("amount_mm: 20,", "amount_mm: 5e-324,"),
        ("amount_deg: 30,", "amount_deg: 5e-324,"),
    ] {
        let f = Fixture::edited(|t| t.replacen(from, to, 1));
        let (code, text) = validate(&f);
        assert_eq!(code, 2, "{to}: {text}");
        assert!(
            text.contains(from.split(':').next().unwrap_or("")),
            "{text}"
        );
    }
}

#[test]
fn a_tolerance_of_zero_prints_a_readable_bound() {
    let f = Fixture::new();
    f.replace(
        "experiments/forward-leg-forces.yaml",
        "rtol: 1.0e-8",
        "rtol: 0",
    );
    let (code, text) = reductio(
        f.dir.path(),
        &[
            os("validate"),
            f.path("experiments/forward-leg-forces.yaml").as_os_str(),
        ],
    );
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("forward.solver.rtol"), "{text}");
    assert!(text.len() < 400, "{text}");
}

#[test]
fn a_leg_force_table_shorter_than_the_run_is_refused() {
    let f = Fixture::new();
    f.replace(
        "experiments/forward-leg-forces.yaml",
        "amount_mm: 2.5",
        "amount_mm: 100",
    );
    let table = std::fs::read_to_string(f.path("experiments/data/stretch-inverse-timeseries.csv"))
        .expect("read");
    // Keep the header and the first second.
    let short: String = table.lines().take(102).map(|l| format!("{l}\n")).collect();
    std::fs::write(
        f.path("experiments/data/stretch-inverse-timeseries.csv"),
        short,
    )
    .expect("write");
    let (code, text) = reductio(
        f.dir.path(),
        &[
            os("validate"),
            f.path("experiments/forward-leg-forces.yaml").as_os_str(),
        ],
    );
    assert_eq!(code, 2, "{text}");
    assert!(
        text.contains("forward.drive.leg-forces.csv") && text.contains("covers"),
        "{text}"
    );
}

#[cfg(unix)]
#[test]
fn an_input_that_is_not_a_regular_file_is_reported_as_what_it_is() {
    let f = Fixture::new();
    std::fs::create_dir_all(f.path("models/adir.yaml")).expect("mkdir");
    std::os::unix::fs::symlink("loop-b.yaml", f.path("models/loop-a.yaml")).expect("symlink");
    std::os::unix::fs::symlink("loop-a.yaml", f.path("models/loop-b.yaml")).expect("symlink");
    let fifo = Command::new("mkfifo")
        .arg(f.path("models/fifo.yaml"))
        .status()
        .is_ok_and(|s| s.success());
    let mut cases = vec![
        ("adir.yaml", "directory"),
        ("loop-a.yaml", "symlink loop"),
        ("/dev/null", "device"),
    ];
    if fifo {
        cases.push(("fifo.yaml", "FIFO"));
    }
    for (target, what) in cases {
        let to = if target.starts_with('/') {
            target.to_string()
        } else {
            format!("../models/{target}")
        };
        let f2 = Fixture::edited(|t| {
            t.replacen(
                "model: ../models/femur-lower-middle-8.yaml",
                &format!("model: {to}"),
                1,
            )
        });
        // The special files live in `f`; point the experiment at them by absolute path.
        let abs = if target.starts_with('/') {
            target.to_string()
        } else {
            f.path(&format!("models/{target}")).display().to_string()
        };
        f2.replace(
            "experiments/paper-table1.yaml",
            &format!("model: {to}"),
            &format!("model: {abs}"),
        );
        let (code, text) = validate(&f2);
        assert_eq!(code, 2, "{target}: {text}");
        assert!(
            text.contains(what) && !text.contains("not found"),
            "{target}: {text}"
        );
        // And directly, as the file to validate.
        let (code, text) = reductio(f.dir.path(), &[os("validate"), os(&abs)]);
        assert_eq!(code, 2, "{target}: {text}");
        assert!(text.contains(what), "{target}: {text}");
    }
}

#[test]
fn paths_in_messages_are_normalised() {
    let f = Fixture::new();
    f.replace(
        "models/hexapod-default.yaml",
        "mass_kg: 5.0",
        "mass_kg: -5.0",
    );
    let (code, text) = validate(&f);
    assert_eq!(code, 2, "{text}");
    assert!(
        text.contains("models/hexapod-default.yaml:") && !text.contains("experiments/../models"),
        "{text}"
    );
}

/// A failing write (here: the file-size limit, as a full disk would) leaves no file behind
/// and no temporary name in the message.
#[cfg(unix)]
#[test]
fn a_failing_write_leaves_nothing_behind() {
    let f = Fixture::new();
    let out = f.path("out");
    let script = "ulimit -f 8; trap '' XFSZ; exec \"$0\" \"$@\"";
    let o = Command::new("sh")
        .current_dir(f.dir.path())
        .arg("-c")
        .arg(script)
        .arg(env!("CARGO_BIN_EXE_reductio"))
        .arg("run")
        .arg(f.experiment())
        .arg("--out")
        .arg(&out)
        .output()
        .expect("run under sh");
    let text = String::from_utf8_lossy(&o.stderr).to_string();
    assert_ne!(o.status.code(), Some(0), "{text}");
    assert!(
        !text.contains(".partial") && !text.contains("/.timeseries.csv"),
        "temporary name in the message: {text}"
    );
    assert!(text.contains("timeseries.csv"), "{text}");
    let left = files_under(&out);
    assert!(left.is_empty(), "left behind: {left:?}");
}

#[test]
fn plot_draws_named_columns_and_names_an_unknown_one_with_the_columns_there_are() {
    let f = Fixture::new();
    let table = f.path("experiments/data/stretch-inverse-timeseries.csv");
    let out = f.path("figures/forces");
    let plot = |y: &str| {
        reductio(
            f.dir.path(),
            &[
                os("plot"),
                table.as_os_str(),
                os("--x"),
                os("time_s"),
                os("--y"),
                os("leg1_force_n"),
                os(y),
                os("--out"),
                out.as_os_str(),
            ],
        )
    };
    let (code, text) = plot("leg9_force_n");
    assert_eq!(code, 2, "{text}");
    assert!(
        text.contains("leg9_force_n") && text.contains("leg6_force_n, jacobian_condition"),
        "{text}"
    );
    assert!(!f.path("figures").exists(), "nothing written on bad input");
    let (code, text) = plot("leg6_force_n");
    assert_eq!(code, 0, "{text}");
    assert!(f.path("figures/forces.svg").is_file() && f.path("figures/forces.png").is_file());
    // Never over the input: a table named t.svg plotted to the stem t.
    std::fs::copy(&table, f.path("t.svg")).expect("copy");
    let (code, text) = reductio(
        f.dir.path(),
        &[
            os("plot"),
            os("t.svg"),
            os("--x"),
            os("time_s"),
            os("--y"),
            os("x_mm"),
            os("--out"),
            os("t"),
        ],
    );
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("refusing to write over an input"), "{text}");
}

/// `validate FILE` (relative to the fixture) after replacing `from` by `to` in it; the case must
/// exit 2 with one `error:` line, returned.
fn validate_edited(f: &Fixture, rel: &str, from: &str, to: &str) -> String {
    f.replace(rel, from, to);
    let (code, text) = reductio(f.dir.path(), &[os("validate"), os(rel)]);
    assert_eq!(code, 2, "{rel}: {text}");
    assert!(text.starts_with("error: "), "{text}");
    text
}

/// No Rust type name, serde-saphyr option or enum representation reaches a message.
fn assert_no_internals(text: &str) {
    for leak in [
        "DuplicateKeyPolicy",
        "untagged",
        "Spec",
        "struct ",
        "enum ",
        "f64",
        "configured policy",
        "Options",
    ] {
        assert!(!text.contains(leak), "{leak:?} leaks into {text}");
    }
}

#[test]
fn arrays_of_the_wrong_length_name_the_field_line_and_expected_length() {
    let cases = [
        (
            "models/hexapod-default.yaml",
            "    - [0.0, 0.0, 0.025]",
            "    - [0.0, 0.025]",
            "models/hexapod-default.yaml:34:7: moving_body.inertia_kg_m2[2]:",
        ),
        (
            "models/hexapod-default.yaml",
            "com_mm: [-70, 0, 0]",
            "com_mm: [-70, 0]",
            "models/hexapod-default.yaml:28:3: moving_body.com_mm:",
        ),
        (
            "models/femur-lower-middle-8.yaml",
            "proximal_mm: [213.5300, -14.0600, -52.4179]",
            "proximal_mm: [213.5300, -14.0600]",
            "models/femur-lower-middle-8.yaml:15:5: muscles[0].proximal_mm:",
        ),
        (
            "experiments/paper-table1.yaml",
            "gravity_m_s2: [0, 0, -9.81]",
            "gravity_m_s2: [0, -9.81]",
            ": gravity_m_s2:",
        ),
        (
            "experiments/paper-table1.yaml",
            "axis: [0, 1, 0]",
            "axis: [0, 1]",
            ": actions[1].translate.axis:",
        ),
    ];
    for (rel, from, to, located) in cases {
        let f = Fixture::new();
        let text = validate_edited(&f, rel, from, to);
        assert!(text.contains(located), "want {located:?} in {text}");
        assert!(
            text.contains("expected a list of exactly 3 values, got 2"),
            "{text}"
        );
        assert_no_internals(&text);
    }
}

/// A fresh fixture with `from` replaced by `to` in `rel`: `validate` exits 2 with an error that
/// contains `want` and no internals.
fn assert_refused_with(rel: &str, from: &str, to: &str, want: &str) {
    let f = Fixture::new();
    let text = validate_edited(&f, rel, from, to);
    assert!(text.contains(want), "want {want:?} in {text}");
    assert_no_internals(&text);
}

#[test]
fn a_robot_with_both_generator_and_joints_says_choose_one_of() {
    assert_refused_with(
        "models/hexapod-default.yaml",
        "  generator:\n",
        "  joints: {base_mm: [], platform_mm: []}\n  generator:\n",
        ": geometry: choose one of `joints` or `generator`",
    );
}

#[test]
fn nan_inside_a_list_names_the_field_and_index() {
    assert_refused_with(
        "models/femur-lower-middle-8.yaml",
        "proximal_mm: [213.5300, -14.0600, -52.4179]",
        "proximal_mm: [213.5300, .nan, -52.4179]",
        "femur-lower-middle-8.yaml:15:29: muscles[0].proximal_mm[1]: expected a finite number, got `.nan`",
    );
    assert_refused_with(
        "models/hexapod-default.yaml",
        "    - [0.030, 0.0, 0.0]",
        "    - [0.030, .inf, 0.0]",
        "moving_body.inertia_kg_m2[0][1]: expected a finite number",
    );
}

#[test]
fn parser_internals_do_not_reach_the_messages() {
    let cases = [
        // A key given twice: serde-saphyr says "set DuplicateKeyPolicy in Options".
        (
            "models/femur-lower-middle-8.yaml",
            "  - name: \"bifemsh_r\"\n",
            "  - name: \"bifemsh_r\"\n    name: \"x\"\n",
            "muscles[1].name: key `name` is given twice",
        ),
        // An excitation of the wrong shape: serde says "untagged enum ExcitationSpec".
        (
            "models/femur-lower-middle-8.yaml",
            "default_law: zajac-passive",
            "default_law: {thelen2003-active: {excitation: {level: 1}}}",
            "default_law.thelen2003-active.excitation: expected a number (an excitation: a number",
        ),
        // A list where a number belongs, a mapping where a list belongs.
        (
            "models/hexapod-default.yaml",
            "mass_kg: 5.0",
            "mass_kg: [5.0]",
            "moving_body.mass_kg: expected a single value",
        ),
        (
            "experiments/paper-table1.yaml",
            "sample_rate_hz: 100",
            "sample_rate_hz: fast",
            "sample_rate_hz: expected a number, got `fast`",
        ),
    ];
    for (rel, from, to, want) in cases {
        assert_refused_with(rel, from, to, want);
    }
}

#[test]
fn duplicate_check_names_are_refused() {
    let f = Fixture::new();
    let text = std::fs::read_to_string(f.experiment()).expect("read");
    let first = text
        .split("- peak-leg-force: {name: \"")
        .nth(1)
        .and_then(|s| s.split('"').next())
        .expect("a peak-leg-force check")
        .to_string();
    let second = text
        .split("- peak-leg-force: {name: \"")
        .nth(2)
        .and_then(|s| s.split('"').next())
        .expect("a second peak-leg-force check")
        .to_string();
    let text = validate_edited(
        &f,
        "experiments/paper-table1.yaml",
        &format!("{{name: \"{second}\""),
        &format!("{{name: \"{first}\""),
    );
    assert!(
        text.contains("checks[1].peak-leg-force.name: duplicate check name")
            && text.contains("checks[0]"),
        "{text}"
    );
}

/// `reductio show FILE` in the fixture: (exit code, stdout and stderr).
fn show(f: &Fixture, rel: &str) -> (i32, String) {
    reductio(f.dir.path(), &[os("show"), os(rel)])
}

/// The numbers in `[x, y, z]` at the start of `s`.
fn triple(s: &str) -> [f64; 3] {
    let inner = s.trim_start().trim_start_matches('[');
    let inner = &inner[..inner.find(']').expect("]")];
    let v: Vec<f64> = inner
        .split(',')
        .map(|x| x.trim().parse().expect("number"))
        .collect();
    [v[0], v[1], v[2]]
}

#[test]
fn show_a_model_gives_each_law_length_and_slack_or_taut() {
    let f = Fixture::new();
    // A tendon slack length longer than the path makes that muscle slack at the reduced pose.
    f.replace(
        "models/femur-lower-middle-8.yaml",
        "tendon_slack_length_mm: 89.0000",
        "tendon_slack_length_mm: 300.0000",
    );
    let (code, text) = show(&f, "models/femur-lower-middle-8.yaml");
    assert_eq!(code, 0, "{text}");
    assert!(text.contains("at the reduced pose"), "{text}");
    let row = |name: &str| -> Vec<String> {
        text.lines()
            .find(|l| l.trim_start().starts_with(&format!("{name} ")))
            .unwrap_or_else(|| panic!("no row for {name}: {text}"))
            .split_whitespace()
            .map(str::to_string)
            .collect()
    };
    // bifemlh_r: L_mt = |p - d| + fixed, from the model file's numbers.
    let p: [f64; 3] = [213.53, -14.06, -52.4179];
    let d = [-181.8207, 29.43, -31.7578];
    let span = ((p[0] - d[0]) * (p[0] - d[0])
        + (p[1] - d[1]) * (p[1] - d[1])
        + (p[2] - d[2]) * (p[2] - d[2]))
        .sqrt();
    let r = row("bifemlh_r");
    assert_eq!(r[1], "zajac-passive");
    let l_mt: f64 = r[7].parse().expect("L_mt");
    assert!(
        (l_mt - (span + 21.9248)).abs() < 1e-3,
        "{l_mt} vs {}",
        span + 21.9248
    );
    assert_eq!(r[10], "taut", "{r:?}");
    let short = row("bifemsh_r");
    let l: f64 = short[7].parse().expect("L_mt");
    assert!(l < 300.0, "{l}");
    assert_eq!(short[9], "0.000");
    assert_eq!(short[10], "slack", "{short:?}");
}

#[test]
fn show_a_robot_gives_joints_leg_lengths_and_stroke_margins() {
    let f = Fixture::new();
    let (code, text) = show(&f, "models/hexapod-default.yaml");
    assert_eq!(code, 0, "{text}");
    let mut legs = 0;
    for line in text.lines() {
        let t = line.trim_start();
        let Some(rest) = t.strip_prefix(|c: char| c.is_ascii_digit()) else {
            continue;
        };
        if !rest.starts_with("  ") || !rest.contains('[') {
            continue;
        }
        // leg, base [x, y, z], platform [x, y, z], length, above min, below max, in stroke.
        let b = triple(rest);
        let after_b = &rest[rest.find(']').expect("]") + 1..];
        let a = triple(after_b);
        let numbers: Vec<f64> = after_b[after_b.find(']').expect("]") + 1..]
            .split_whitespace()
            .filter_map(|x| x.parse().ok())
            .collect();
        let length = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt();
        assert!((numbers[0] - length).abs() < 2e-3, "{line}");
        assert!((numbers[1] - (numbers[0] - 130.0)).abs() < 2e-3, "{line}");
        assert!((numbers[2] - (310.0 - numbers[0])).abs() < 2e-3, "{line}");
        legs += 1;
    }
    assert_eq!(legs, 6, "{text}");
    assert!(text.contains("smallest stroke margin"), "{text}");
}

#[test]
fn show_an_experiment_gives_actions_checks_and_its_start_pose() {
    let f = Fixture::new();
    f.replace(
        "experiments/paper-table1.yaml",
        "translation_mm: [0, 0, 0]",
        "translation_mm: [-5, 0, 0]",
    );
    let (code, text) = show(&f, "experiments/paper-table1.yaml");
    assert_eq!(code, 0, "{text}");
    for want in [
        "actions:",
        "stretch along the axis (-X)",
        "20 mm",
        "checks (6):",
        "growth-order",
        "[1] > [3] > [2, 4]",
        "at the experiment's start pose",
        "start pose: translation [-5.000, 0.000, 0.000] mm",
    ] {
        assert!(text.contains(want), "{want:?} not in {text}");
    }
    // Bad input: exit 2, the located error, nothing on stdout.
    let text = validate_edited(
        &f,
        "experiments/paper-table1.yaml",
        "sample_rate_hz: 100",
        "sample_rate_hz: -1",
    );
    assert!(text.contains("sample_rate_hz"), "{text}");
    let o = Command::new(env!("CARGO_BIN_EXE_reductio"))
        .current_dir(f.dir.path())
        .args(["show", "experiments/paper-table1.yaml"])
        .output()
        .expect("run");
    assert_eq!(o.status.code(), Some(2));
    assert!(o.stdout.is_empty());
    assert!(String::from_utf8_lossy(&o.stderr).contains("sample_rate_hz"));
}

#[test]
fn a_one_action_run_draws_the_figures_that_apply_and_says_which_it_skipped() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = tempfile::tempdir().expect("temp dir");
    let (code, text) = reductio(
        root,
        &[
            os("run"),
            root.join("experiments/stretch-inverse.yaml").as_os_str(),
            os("--out"),
            out.path().as_os_str(),
        ],
    );
    assert_eq!(code, 0, "{text}");
    // One translation: Figures 4 and 6 apply; 5 and 7 (rotations) are skipped, and said so.
    assert!(
        text.contains("figures skipped: fig5 (no rotation action), fig7 (no rotation action)"),
        "{text}"
    );
    for stem in ["fig4", "fig6"] {
        assert!(out.path().join(format!("{stem}.png")).exists(), "{stem}");
    }
    for stem in ["fig5", "fig7"] {
        assert!(!out.path().join(format!("{stem}.png")).exists(), "{stem}");
    }
}
