//! Monte Carlo studies: zero variance reproduces the nominal run, shards merge bit for bit,
//! failing samples are recorded, bad study files exit 2 with file and line, Ctrl-C leaves nothing.

use nalgebra::Vector6;
use reductio::config::experiment::load_experiment;
use reductio::runner;
use reductio::variability::engine::{evaluate_with, Outcome, PathTable, Workspace};
use reductio::variability::study::{load_study, Study};
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn experiment() -> String {
    root()
        .join("experiments/paper-table1.yaml")
        .display()
        .to_string()
}

/// A study file in `dir` on the paper experiment, with `body` as its `parameters:` items.
fn study(dir: &Path, name: &str, body: &str) -> PathBuf {
    let text = format!("experiment: {}\nseed: 7\nparameters:\n{body}", experiment());
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

const ZERO_VARIANCE: &str = "
  - {name: lts, parameter: tendon_slack_length, draw: per-muscle, factor: {normal: {mean: 1, sd: 0}}}
  - {name: f0, parameter: max_isometric_force, factor: {log-normal: {median: 1, sigma: 0}}}
  - {name: fix, parameter: fixation_y, offset: {uniform: {min: 0, max: 0}}}
  - {name: mass, parameter: body_mass, offset: {normal: {mean: 0, sd: 0}}}
";

const SPREAD: &str = "
  - {name: lts, parameter: tendon_slack_length, draw: per-muscle, factor: {normal: {mean: 1, sd: 0.02, min: 0.95, max: 1.05}}}
  - {name: f0, parameter: max_isometric_force, factor: {log-normal: {median: 1, sigma: 0.2}}}
  - {name: fix, parameter: fixation_y, offset: {uniform: {min: -3, max: 3}}}
correlations:
  - {parameters: [f0, fix], matrix: [[1, 0.6], [0.6, 1]]}
limits:
  - leg-force: {name: rod above 150 N, max_n: 150}
";

fn reductio() -> Command {
    Command::new(env!("CARGO_BIN_EXE_reductio"))
}

/// `reductio COMMAND... DIR/out<i>` on the study `bad<i>.yaml` exits 2 with `message` at line
/// `line` of that file, and writes nothing.
fn assert_refused_at(dir: &Path, i: usize, command: &[&str], message: &str, line: usize) {
    let out = reductio()
        .args(command)
        .arg(dir.join(format!("out{i}")))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{i}: {err}");
    assert!(err.contains(message), "{i}: {err}");
    assert!(
        err.contains(&format!("bad{i}.yaml:{line}:")),
        "{i}: no file:line in {err}"
    );
    assert!(!dir.join(format!("out{i}")).exists());
}

#[test]
fn zero_variance_reproduces_the_nominal_run_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let s = load_study(&study(dir.path(), "zero.yaml", ZERO_VARIANCE)).unwrap();
    let exp = load_experiment(Path::new(&experiment())).unwrap();
    let run = runner::run_inverse(&exp, |_, _| {}).unwrap();
    let table = PathTable::new(&s);
    assert_eq!(table.len(), run.samples.len());
    for index in [0, 1, 12345] {
        let values = s.draw(index);
        assert_eq!(values, s.nominal_values());
        let patient = s.patient(&values).unwrap();
        let mut mismatches = 0;
        let outcome = evaluate_with(
            &s,
            &table,
            &patient,
            &mut Workspace::default(),
            true,
            &mut |j, legs, muscles| {
                let r = &run.samples[j];
                if *legs != r.leg_forces || muscles != r.muscle_forces.as_slice() {
                    mismatches += 1;
                }
            },
        )
        .unwrap();
        assert_eq!(
            mismatches, 0,
            "leg or muscle forces differ from `reductio run`"
        );
        let actions = runner::summarize_actions(&exp, &run);
        for (a, s) in actions.iter().enumerate() {
            assert_eq!(outcome.action_leg[a], (s.peak_leg_force_n, s.peak_leg - 1));
            assert_eq!(outcome.action_muscle[a].0, s.peak_muscle_force_n);
            assert_eq!(outcome.action_leg_growth[a], s.leg_force_growth_n_per_s);
        }
        for (c, &j) in run.checkpoint_samples.iter().enumerate() {
            let (f, leg) = run.samples[j].peak_leg();
            assert_eq!(outcome.checkpoint_leg[c], (f, leg));
            assert_eq!(outcome.checkpoint_muscle[c], run.samples[j].peak_muscle());
        }
        let checks: Vec<bool> = runner::evaluate_checks(&exp, &run, &actions)
            .iter()
            .map(|c| c.passed)
            .collect();
        assert_eq!(outcome.checks, checks);
    }
}

/// Every sample's leg and muscle forces and the outcome of patient `index` of `s` on `table`.
type Trace = (Result<Outcome, String>, Vec<(Vector6<f64>, Vec<f64>)>);
fn trace(s: &Study, table: &PathTable, index: u64) -> Trace {
    let patient = s.patient(&s.draw(index)).unwrap();
    let mut forces = Vec::new();
    let outcome = evaluate_with(
        s,
        table,
        &patient,
        &mut Workspace::default(),
        true,
        &mut |_, legs, muscles| forces.push((*legs, muscles.to_vec())),
    );
    (outcome, forces)
}

/// The lean path (straight muscles inline, the law's thickness once per patient, the body's
/// mass-independent terms tabulated, the unrolled LU solve) gives the general path's forces and
/// outcome bit for bit, on the paper population (fixation offsets, body mass, per-muscle `L_ts`,
/// `L0`, `F0`) and on the same population with a speed-dependent law (kelvin-voigt, called
/// through its trait object with `dL_mt/dt`); a wrapped model takes the general path.
#[test]
fn the_lean_path_equals_the_general_path_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let models = root().join("models").display().to_string();
    let paper = std::fs::read_to_string(experiment())
        .unwrap()
        .replace("../models/", &format!("{models}/"));
    let paper_file = dir.path().join("paper.yaml");
    std::fs::write(&paper_file, paper).unwrap();
    let kv = kelvin_voigt_experiment(dir.path(), 100.0);
    let population =
        std::fs::read_to_string(root().join("experiments/studies/paper-table1-population.yaml"))
            .unwrap();
    for (name, exp) in [("paper", paper_file), ("kv", kv)] {
        let file = dir.path().join(format!("{name}-population.yaml"));
        std::fs::write(
            &file,
            population.replace(
                "experiment: ../paper-table1.yaml",
                &format!("experiment: {}", exp.display()),
            ),
        )
        .unwrap();
        let s = load_study(&file).unwrap();
        let lean = PathTable::new(&s);
        let general = PathTable::general(&s);
        assert!(lean.is_lean() && !general.is_lean());
        for index in 0..3 {
            let values = s.draw(index);
            let patient = s.patient(&values).unwrap();
            assert_ne!(
                patient.body, s.experiment.robot.body,
                "{name}: the mass varies"
            );
            let (a, b) = (trace(&s, &lean, index), trace(&s, &general, index));
            assert_eq!(a.0.unwrap(), b.0.unwrap(), "{name}, patient {index}");
            assert_eq!(a.1.len(), lean.len());
            let bits = |f: &[(Vector6<f64>, Vec<f64>)]| -> Vec<u64> {
                f.iter()
                    .flat_map(|(l, m)| l.iter().chain(m).map(|x| x.to_bits()).collect::<Vec<_>>())
                    .collect()
            };
            assert_eq!(bits(&a.1), bits(&b.1), "{name}, patient {index}");
        }
    }
    let wrapped = study(
        dir.path(),
        "wrapped.yaml",
        "  - {name: f0, parameter: max_isometric_force, factor: {log-normal: {median: 1, sigma: 0.2}}}\n",
    );
    let text = std::fs::read_to_string(&wrapped)
        .unwrap()
        .replace("paper-table1.yaml", "paper-table1-wrapped.yaml");
    std::fs::write(&wrapped, text).unwrap();
    assert!(!PathTable::new(&load_study(&wrapped).unwrap()).is_lean());
}

#[test]
fn bad_study_files_exit_2_with_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "  - {name: a, parameter: tendon_slack_length, factor: {normal: {mean: 1, sd: -0.1}}}\n",
            "expected a number >= 0",
        ),
        (
            "  - {name: a, parameter: tendon_slak_length, factor: {normal: {mean: 1, sd: 0.1}}}\n",
            "no parameter named 'tendon_slak_length'",
        ),
        (
            "  - {name: a, parameter: tendon_slack_length, factor: {normal: {mean: 1, sd: 0.01, min: 1.5, max: 2}}}\n",
            "truncation bounds exclude every value",
        ),
    ];
    for (i, (body, message)) in cases.iter().enumerate() {
        let file = study(dir.path(), &format!("bad{i}.yaml"), body);
        let command = [
            "montecarlo",
            file.to_str().unwrap(),
            "--samples",
            "3",
            "--out",
        ];
        assert_refused_at(dir.path(), i, &command, message, 4);
    }
    let i = cases.len();
    let file = study(
        dir.path(),
        &format!("bad{i}.yaml"),
        "  - {name: a, parameter: tendon_slack_length, factor: {normal: {mean: 1, sd: 0.1}}}\n  \
         - {name: a, parameter: optimal_fibre_length, factor: {normal: {mean: 1, sd: 0.1}}}\n",
    );
    let command = [
        "montecarlo",
        file.to_str().unwrap(),
        "--samples",
        "3",
        "--out",
    ];
    assert_refused_at(dir.path(), i, &command, "duplicate parameter name 'a'", 5);
}

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

#[test]
fn merged_shards_equal_the_unsharded_run_bitwise() {
    let dir = tempfile::tempdir().unwrap();
    let file = study(dir.path(), "spread.yaml", SPREAD);
    let run = |args: &[&str]| {
        let out = reductio().args(args).output().unwrap();
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    };
    let f = file.to_str().unwrap();
    let whole = dir.path().join("whole");
    run(&[
        "montecarlo",
        f,
        "--samples",
        "30",
        "--out",
        whole.to_str().unwrap(),
    ]);
    let mut shards = Vec::new();
    for i in [2, 0, 1] {
        let d = dir.path().join(format!("shard{i}"));
        let shard = format!("{i}/3");
        run(&[
            "montecarlo",
            f,
            "--samples",
            "30",
            "--shard",
            &shard,
            "--out",
            d.to_str().unwrap(),
        ]);
        shards.push(d.to_str().unwrap().to_string());
    }
    let merged = dir.path().join("merged");
    let mut args = vec!["merge".to_string()];
    args.extend(shards.iter().cloned());
    args.extend(["--out".into(), merged.to_str().unwrap().into()]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    run(&args);
    let (a, b) = (files(&whole), files(&merged));
    let names: Vec<&str> = a.iter().map(|(n, _)| n.as_str()).collect();
    for want in [
        "samples.csv",
        "bands.bin",
        "bands.csv",
        "summary.json",
        "fig4.png",
        "fig7.svg",
    ] {
        assert!(names.contains(&want), "{want} missing from {names:?}");
    }
    assert_eq!(a.len(), b.len());
    for ((na, da), (nb, db)) in a.iter().zip(&b) {
        assert_eq!(na, nb);
        assert!(
            da == db,
            "{na} differs between the unsharded run and the merge"
        );
    }
    // A missing shard is refused.
    let out = reductio()
        .args(["merge", &shards[0], &shards[1], "--out"])
        .arg(dir.path().join("partial"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(!dir.path().join("partial").exists());

    // The spread is real and the limit probability is counted from the rows.
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(whole.join("summary.json")).unwrap()).unwrap();
    let out = summary["outputs"]
        .as_array()
        .unwrap()
        .iter()
        .find(|o| o["column"] == "stretch-20mm_peak_leg_force_n")
        .unwrap()
        .clone();
    assert!(out["p5"].as_f64().unwrap() < out["p95"].as_f64().unwrap());
    let rows = std::fs::read_to_string(whole.join("samples.csv")).unwrap();
    let limit = summary["limits"]
        .as_array()
        .unwrap()
        .iter()
        .position(|l| l["name"] == "rod above 150 N")
        .unwrap();
    let col = format!("limit{}_crossed", limit + 1);
    let mut reader = csv::Reader::from_reader(rows.as_bytes());
    let c = reader
        .headers()
        .unwrap()
        .iter()
        .position(|h| h == col)
        .unwrap();
    let crossed = reader
        .records()
        .filter(|r| r.as_ref().unwrap().get(c) == Some("true"))
        .count();
    // serde_json's float parsing may differ from the written value in the last bit.
    let p = summary["limits"][limit]["probability"].as_f64().unwrap();
    assert!(
        (p - crossed as f64 / 30.0).abs() < 1e-15,
        "{p} vs {crossed}/30"
    );
}

#[test]
fn a_failing_sample_is_recorded_and_the_run_goes_on() {
    let dir = tempfile::tempdir().unwrap();
    // F0 offsets with a spread of 2000 N: some patients get a negative F0 (an invalid model).
    let file = study(
        dir.path(),
        "failing.yaml",
        "  - {name: f0, parameter: max_isometric_force, draw: per-muscle, offset: {normal: {mean: 0, sd: 2000}}}\n",
    );
    let out_dir = dir.path().join("out");
    let out = reductio()
        .args([
            "montecarlo",
            file.to_str().unwrap(),
            "--samples",
            "12",
            "--out",
        ])
        .arg(&out_dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out_dir.join("summary.json")).unwrap()).unwrap();
    let failed = summary["failed"].as_u64().unwrap();
    assert!(failed > 0 && failed < 12, "failed = {failed}");
    assert_eq!(summary["succeeded"].as_u64().unwrap() + failed, 12);
    let rows = std::fs::read_to_string(out_dir.join("samples.csv")).unwrap();
    assert_eq!(rows.lines().count(), 13);
    assert!(rows.contains("failed: invalid constants of "));
    assert!(String::from_utf8_lossy(&out.stderr).contains("failed numerically"));
}

#[test]
fn ctrl_c_leaves_no_output_behind() {
    let dir = tempfile::tempdir().unwrap();
    let file = study(dir.path(), "spread.yaml", SPREAD);
    let out_dir = dir.path().join("out");
    let mut child = reductio()
        .args([
            "montecarlo",
            file.to_str().unwrap(),
            "--samples",
            "100000000",
            "--out",
        ])
        .arg(&out_dir)
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130));
    let left: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        left,
        vec!["spread.yaml".to_string()],
        "left behind: {left:?}"
    );
}

#[test]
fn correlated_draws_follow_the_declared_matrix() {
    let dir = tempfile::tempdir().unwrap();
    let s = load_study(&study(dir.path(), "spread.yaml", SPREAD)).unwrap();
    // Scalars: 8 lts, then f0, then fix; f0 and fix are correlated with rho = 0.6 in their
    // normal scores. Spearman's rank correlation of a Gaussian copula is (6/pi) asin(rho/2).
    let n = 4000;
    let (f0, fix) = (s.scalars.len() - 2, s.scalars.len() - 1);
    let mut a: Vec<(f64, usize)> = Vec::new();
    let mut b: Vec<(f64, usize)> = Vec::new();
    for i in 0..n {
        let v = s.draw(i as u64);
        assert!((-3.0..=3.0).contains(&v[fix]));
        a.push((v[f0], i));
        b.push((v[fix], i));
    }
    let ranks = |v: &mut Vec<(f64, usize)>| {
        v.sort_by(|x, y| x.0.total_cmp(&y.0));
        let mut r = vec![0.0; v.len()];
        for (k, &(_, i)) in v.iter().enumerate() {
            r[i] = k as f64;
        }
        r
    };
    let (ra, rb) = (ranks(&mut a), ranks(&mut b));
    let mean = (n as f64 - 1.0) / 2.0;
    let cov: f64 = ra
        .iter()
        .zip(&rb)
        .map(|(x, y)| (x - mean) * (y - mean))
        .sum();
    let var: f64 = ra.iter().map(|x| (x - mean).powi(2)).sum();
    let spearman = cov / var;
    let expected = 6.0 / std::f64::consts::PI * (0.3f64).asin();
    // Standard error of Spearman's rho at n = 4000 is about 0.013.
    assert!(
        (spearman - expected).abs() < 0.04,
        "{spearman} vs {expected}"
    );
}

#[test]
fn load_point_parameters_on_a_wrapped_muscle_are_refused() {
    // On a wrapped model the load points only report the path's spanning segment: moving them
    // would change nothing, so a study that varies them must not run as if it did. (A fixation
    // offset moves the path's whole A side: it runs, `fixation_moves_a_wrapped_models_a_side`.)
    let dir = tempfile::tempdir().unwrap();
    for (i, (experiment, body)) in [
        (
            "paper-table1-wrapped.yaml",
            "  - {name: d, parameter: distal_y, offset: {uniform: {min: -1, max: 1}}}\n",
        ),
        (
            "paper-table1-wrapped-13.yaml",
            "  - {name: p, parameter: proximal_x, muscles: [bfsh_r], offset: {uniform: {min: -1, max: 1}}}\n",
        ),
    ]
    .iter()
    .enumerate()
    {
        let file = dir.path().join(format!("wrapped{i}.yaml"));
        let text = format!(
            "experiment: {}\nseed: 7\nparameters:\n{body}",
            root().join("experiments").join(experiment).display()
        );
        std::fs::write(&file, text).unwrap();
        let out = reductio()
            .args([
                "montecarlo",
                file.to_str().unwrap(),
                "--samples",
                "3",
                "--out",
            ])
            .arg(dir.path().join(format!("out{i}")))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(
            err.contains("wraps") && err.contains("list only straight muscles under `muscles`"),
            "{err}"
        );
        assert!(err.contains(&format!("wrapped{i}.yaml:4:")), "{err}");
        assert!(!dir.path().join(format!("out{i}")).exists());
    }
}

/// The 13-muscle Rajagopal experiment (10 muscles wrap, every cylinder on A), with its model
/// written to `dir` with everything fixed to A moved by `delta_mm` (in A) by hand: every path
/// point in frame A, every cylinder centre in frame A, every straight muscle's `distal_mm`.
/// Returns the experiment's path and how many (points, centres, distal points) moved.
fn moved_rajagopal(dir: &Path, delta_mm: [f64; 3]) -> (PathBuf, [usize; 3]) {
    let models = root().join("models").display().to_string();
    let nominal = root().join("experiments/paper-table1-wrapped-13.yaml");
    let exp = std::fs::read_to_string(&nominal)
        .unwrap()
        .replace("../models/", &format!("{models}/"));
    let model =
        std::fs::read_to_string(root().join("models/femur-lower-middle-rajagopal.yaml")).unwrap();
    let shift = |line: &str, key: &str| -> String {
        let at = line.find(key).unwrap() + key.len();
        let close = at + line[at..].find(']').unwrap();
        let v: Vec<f64> = line[at..close]
            .split(',')
            .map(|x| x.trim().parse().unwrap())
            .collect();
        format!(
            "{}{}, {}, {}{}",
            &line[..at],
            v[0] + delta_mm[0],
            v[1] + delta_mm[1],
            v[2] + delta_mm[2],
            &line[close..]
        )
    };
    let mut moved = [0; 3];
    let mut wrap_frame = "";
    let mut out = String::new();
    for line in model.lines() {
        let t = line.trim();
        let line = if line.contains("frame: A, mm: [") {
            moved[0] += 1;
            shift(line, "mm: [")
        } else if t == "frame: A" || t == "frame: B" {
            wrap_frame = t;
            line.to_string()
        } else if t.starts_with("centre_mm: [") && wrap_frame == "frame: A" {
            moved[1] += 1;
            shift(line, "centre_mm: [")
        } else if t.starts_with("distal_mm: [") {
            moved[2] += 1;
            shift(line, "distal_mm: [")
        } else {
            line.to_string()
        };
        out.push_str(&line);
        out.push('\n');
    }
    std::fs::write(dir.join("moved-model.yaml"), out).unwrap();
    let moved_exp = exp.replace(
        &format!("model: {models}/femur-lower-middle-rajagopal.yaml"),
        &format!("model: {}", dir.join("moved-model.yaml").display()),
    );
    assert_ne!(moved_exp, exp);
    let path = dir.join("moved.yaml");
    std::fs::write(&path, moved_exp).unwrap();
    (path, moved)
}

/// Fixation offsets on a wrapped model (the 13-muscle Rajagopal model): zero variance
/// reproduces `reductio run` bit for bit; a drawn offset gives the forces of `reductio run` on a
/// model file whose A-side points and cylinders are moved by that offset by hand (the same
/// problem two ways; up to the rounding of the file's mm to m).
#[test]
fn fixation_moves_a_wrapped_models_a_side() {
    let dir = tempfile::tempdir().unwrap();
    let wrapped = root().join("experiments/paper-table1-wrapped-13.yaml");
    let nominal = load_experiment(&wrapped).unwrap();
    assert_eq!(
        nominal
            .model
            .muscles
            .iter()
            .filter(|m| m.wrapped_path.is_some())
            .count(),
        10
    );
    let zero = load_study(&study_on(
        dir.path(),
        "zero.yaml",
        &wrapped,
        "  - {name: fx, parameter: fixation_x, offset: {uniform: {min: 0, max: 0}}}
  - {name: fy, parameter: fixation_y, offset: {normal: {mean: 0, sd: 0}}}
  - {name: fz, parameter: fixation_z, offset: {uniform: {min: 0, max: 0}}}
",
    ))
    .unwrap();
    let table = PathTable::new(&zero);
    assert!(!table.is_lean(), "a wrapped model takes the general path");
    let patient = zero.patient(&zero.draw(3)).unwrap();
    assert_eq!(patient.model, nominal.model);
    let nominal_bits = run_bits(&nominal);
    assert_eq!(force_bits(&zero, &table, &patient), nominal_bits);

    let s = load_study(&study_on(
        dir.path(),
        "spread.yaml",
        &wrapped,
        "  - {name: fx, parameter: fixation_x, offset: {uniform: {min: -3, max: 3}}}
  - {name: fy, parameter: fixation_y, offset: {uniform: {min: -3, max: 3}}}
  - {name: fz, parameter: fixation_z, offset: {uniform: {min: -3, max: 3}}}
",
    ))
    .unwrap();
    let values = s.draw(5);
    assert!(
        values.iter().all(|v| v.abs() > 0.1 && v.abs() <= 3.0),
        "{values:?}"
    );
    let patient = s.patient(&values).unwrap();
    let (moved, counts) = moved_rajagopal(dir.path(), [values[0], values[1], values[2]]);
    // 13 muscles, each with its distal point(s) in A; 10 cylinders, all on A; 3 straight.
    assert_eq!(counts[1], 10);
    assert_eq!(counts[2], 3);
    assert!(counts[0] >= 10, "{counts:?}");
    let by_hand = load_experiment(&moved).unwrap();
    // The moved model as loaded and the patient's: the same points, up to mm -> m rounding.
    for (a, b) in patient.model.muscles.iter().zip(&by_hand.model.muscles) {
        let close =
            |x: &[f64; 3], y: &[f64; 3]| x.iter().zip(y).all(|(x, y)| (x - y).abs() <= 1e-15);
        assert!(close(&a.distal_in_a_m, &b.distal_in_a_m), "{}", a.name);
        assert!(close(&a.proximal_in_b_m, &b.proximal_in_b_m), "{}", a.name);
        match (&a.wrapped_path, &b.wrapped_path) {
            (Some(x), Some(y)) => {
                for (p, q) in x.points.iter().zip(&y.points) {
                    assert!(close(&p.location_m, &q.location_m), "{}", a.name);
                }
                let (w, v) = (x.wrap.as_ref().unwrap(), y.wrap.as_ref().unwrap());
                assert!(close(&w.centre_m, &v.centre_m), "{}", a.name);
                assert_eq!((w.x_axis, w.z_axis), (v.x_axis, v.z_axis));
            }
            (None, None) => {}
            _ => panic!("{}: wrapped in one model only", a.name),
        }
    }
    let forces = |bits: &[u64]| bits.iter().map(|b| f64::from_bits(*b)).collect::<Vec<_>>();
    let expected = forces(&run_bits(&by_hand));
    let got = forces(&force_bits(&s, &PathTable::new(&s), &patient));
    let reference = forces(&nominal_bits);
    assert_eq!(got.len(), expected.len());
    let scale = expected.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let worst = got
        .iter()
        .zip(&expected)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    let moved_by = expected
        .iter()
        .zip(&reference)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    // The file's points differ from the patient's by the rounding of mm to m (~1e-19 m); the
    // forces then agree to 6e-11 relative but at one sample of the rotations, where the leg
    // solve amplifies it to 1.3e-9 of the largest force (measured): bound 1e-8.
    assert!(worst <= 1e-8 * scale, "worst {worst} N of {scale} N");
    assert!(
        moved_by > 1e-3 * scale,
        "the offset changes the forces: {moved_by} N"
    );
}

/// The paper experiment in `dir` with every muscle on the kelvin-voigt law (damping 100 N s/m),
/// written as `kv.yaml`; returns its path.
fn kelvin_voigt_experiment(dir: &Path, damping: f64) -> PathBuf {
    let models = root().join("models").display().to_string();
    let paper = std::fs::read_to_string(experiment())
        .unwrap()
        .replace("../models/", &format!("{models}/"));
    let model =
        std::fs::read_to_string(root().join("models/femur-lower-middle-rajagopal-identified.yaml"))
            .unwrap()
            .replace(
                "law: zajac-passive",
                &format!("law: {{kelvin-voigt: {{damping_n_s_per_m: {damping}}}}}"),
            );
    let name = format!("kv-model-{damping}.yaml");
    std::fs::write(dir.join(&name), model).unwrap();
    let kv = paper.replace(
        &format!("model: {models}/femur-lower-middle-rajagopal-identified.yaml"),
        &format!("model: {}", dir.join(&name).display()),
    );
    assert_ne!(kv, paper);
    let path = dir.join(format!("kv-{damping}.yaml"));
    std::fs::write(&path, kv).unwrap();
    path
}

/// A study file in `dir` on `experiment` with `body` as its `parameters:` items (line 4).
fn study_on(dir: &Path, name: &str, experiment: &Path, body: &str) -> PathBuf {
    let text = format!(
        "experiment: {}\nseed: 7\nparameters:\n{body}",
        experiment.display()
    );
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// Every sample's leg and muscle forces of `patient` on `table`, as bits.
fn force_bits(
    s: &Study,
    table: &PathTable,
    patient: &reductio::variability::study::Patient,
) -> Vec<u64> {
    let mut bits = Vec::new();
    evaluate_with(
        s,
        table,
        patient,
        &mut Workspace::default(),
        false,
        &mut |_, legs, muscles| bits.extend(legs.iter().chain(muscles).map(|x| x.to_bits())),
    )
    .unwrap();
    bits
}

/// `reductio run`'s leg and muscle forces of `exp`, as bits.
fn run_bits(exp: &reductio::config::experiment::Experiment) -> Vec<u64> {
    let run = runner::run_inverse(exp, |_, _| {}).unwrap();
    run.samples
        .iter()
        .flat_map(|r| {
            r.leg_forces
                .iter()
                .chain(&r.muscle_forces)
                .map(|x| x.to_bits())
                .collect::<Vec<_>>()
        })
        .collect()
}

/// A law parameter (kelvin-voigt's damping, per muscle): zero variance reproduces the nominal
/// run bit for bit; a drawn patient's forces are those of `reductio run` on a model file that
/// declares the drawn damping (the same problem two ways), on the lean and the general path.
#[test]
fn law_parameters_are_drawn_into_the_patients_law() {
    let dir = tempfile::tempdir().unwrap();
    let kv = kelvin_voigt_experiment(dir.path(), 100.0);
    let zero = load_study(&study_on(
        dir.path(),
        "zero.yaml",
        &kv,
        "  - {name: c, parameter: law.damping_n_s_per_m, draw: per-muscle, factor: {normal: {mean: 1, sd: 0}}}\n",
    ))
    .unwrap();
    let nominal = load_experiment(&kv).unwrap();
    let patient = zero.patient(&zero.draw(3)).unwrap();
    assert_eq!(patient.model, nominal.model);
    assert_eq!(
        force_bits(&zero, &PathTable::new(&zero), &patient),
        run_bits(&nominal)
    );

    // One shared draw on every muscle's damping, offset in N s/m.
    let s = load_study(&study_on(
        dir.path(),
        "spread.yaml",
        &kv,
        "  - {name: c, parameter: law.damping_n_s_per_m, offset: {uniform: {min: 200, max: 400}}}\n",
    ))
    .unwrap();
    let values = s.draw(5);
    let damping = 100.0 + values[0];
    assert!((300.0..=500.0).contains(&damping), "{damping}");
    let patient = s.patient(&values).unwrap();
    assert!(patient
        .model
        .muscles
        .iter()
        .all(|m| m.law.values == [damping]));
    let drawn = load_experiment(&kelvin_voigt_experiment(dir.path(), damping)).unwrap();
    assert_eq!(patient.model.muscles, drawn.model.muscles);
    let expected = run_bits(&drawn);
    assert_ne!(
        expected,
        run_bits(&nominal),
        "the damping changes the forces"
    );
    let lean = PathTable::new(&s);
    assert!(lean.is_lean());
    assert_eq!(force_bits(&s, &lean, &patient), expected);
    assert_eq!(force_bits(&s, &PathTable::general(&s), &patient), expected);
    assert_eq!(
        s.parameters[0].target.catalogue_name(),
        "law.damping_n_s_per_m"
    );
}

/// Robot joints: zero variance reproduces the nominal run bit for bit (each patient's leg
/// kinematics computed per sample); a drawn patient's forces are those of `reductio run` with
/// the drawn joints, on the lean (per-patient legs, unrolled solve) and the general path; a
/// study without joint parameters keeps its patients on the tabulated kinematics.
#[test]
fn robot_joint_parameters_move_each_patients_joints() {
    let dir = tempfile::tempdir().unwrap();
    let zero = load_study(&study(
        dir.path(),
        "zero.yaml",
        "  - {name: by, parameter: base_joint_y, draw: per-joint, offset: {normal: {mean: 0, sd: 0}}}\n  - {name: pr, parameter: platform_radius, factor: {uniform: {min: 1, max: 1}}}\n",
    ))
    .unwrap();
    let nominal = load_experiment(Path::new(&experiment())).unwrap();
    let patient = zero.patient(&zero.draw(1)).unwrap();
    assert_eq!(
        patient.robot.as_ref(),
        nominal.robot.stewart().map(|p| &p.geometry)
    );
    assert_eq!(
        force_bits(&zero, &PathTable::new(&zero), &patient),
        run_bits(&nominal)
    );
    assert_eq!(zero.scalars.len(), 7, "six legs, then the radius");
    assert_eq!(zero.scalars[2].label, "by[leg3]");

    let s = load_study(&study(
        dir.path(),
        "spread.yaml",
        "  - {name: by, parameter: base_joint_y, joints: [2, 5], draw: per-joint, offset: {normal: {mean: 0, sd: 2}}}\n  - {name: pz, parameter: platform_joint_z, offset: {uniform: {min: -3, max: 3}}}\n  - {name: br, parameter: base_radius, factor: {uniform: {min: 0.95, max: 1.05}}}\n",
    ))
    .unwrap();
    let values = s.draw(2);
    let patient = s.patient(&values).unwrap();
    let g0 = &nominal.robot.stewart().unwrap().geometry;
    let g = patient.robot.clone().unwrap();
    let (r, z) = (values[3], values[2] * 1e-3);
    for i in 0..6 {
        let dy = [0.0, values[0], 0.0, 0.0, values[1], 0.0][i] * 1e-3;
        assert_eq!(g.base[i].x, g0.base[i].x);
        assert_eq!(g.base[i].y, (g0.base[i].y + dy) * r);
        assert_eq!(g.base[i].z, g0.base[i].z * r);
        assert_eq!(g.platform[i].z, g0.platform[i].z + z);
        assert_eq!(g.platform[i].y, g0.platform[i].y);
    }
    let mut drawn = nominal.clone();
    drawn.robot.stewart_mut().unwrap().geometry = g;
    let expected = run_bits(&drawn);
    assert_ne!(
        expected,
        run_bits(&nominal),
        "the joints change the leg forces"
    );
    assert_eq!(force_bits(&s, &PathTable::new(&s), &patient), expected);
    assert_eq!(force_bits(&s, &PathTable::general(&s), &patient), expected);

    // Per-joint draws correlate leg by leg (one copula per leg), over the same legs only.
    let pair = "  - {name: a, parameter: base_joint_x, joints: [1, 2], draw: per-joint, offset: {normal: {mean: 0, sd: 1}}}\n  - {name: b, parameter: platform_joint_x, joints: [1, 2], draw: per-joint, offset: {normal: {mean: 0, sd: 1}}}\ncorrelations:\n  - {parameters: [a, b], matrix: [[1, 0.5], [0.5, 1]]}\n";
    let c = load_study(&study(dir.path(), "pair.yaml", pair)).unwrap();
    assert_eq!(c.copulas.len(), 2);
    assert_eq!(
        c.copulas[1].members,
        vec![1, 3],
        "leg 2 of a with leg 2 of b"
    );
    let err = load_study(&study(
        dir.path(),
        "mismatch.yaml",
        &pair.replacen("joints: [1, 2]", "joints: [1, 3]", 1),
    ))
    .unwrap_err()
    .to_string();
    assert!(err.contains("per-joint draws over the same legs"), "{err}");

    // Without joint parameters a patient carries no robot of its own.
    let plain = load_study(&study(dir.path(), "plain.yaml", ZERO_VARIANCE)).unwrap();
    assert!(plain.patient(&plain.draw(0)).unwrap().robot.is_none());

    // A Monte Carlo run of the joint study goes through the command.
    let file = dir.path().join("spread.yaml");
    let out = reductio()
        .args([
            "montecarlo",
            file.to_str().unwrap(),
            "--samples",
            "4",
            "--out",
        ])
        .arg(dir.path().join("mc"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let samples = std::fs::read_to_string(dir.path().join("mc/samples.csv")).unwrap();
    assert!(
        samples.lines().next().unwrap().contains("by[leg5]"),
        "{samples}"
    );
    assert_eq!(samples.lines().count(), 5);
    assert!(!samples.contains("failed"), "{samples}");
}

/// Law and robot-joint parameters that cannot be drawn exit 2 with file and line: a key no law
/// has, a key the muscles' law does not have (the message lists the keys it has), a distribution
/// that can leave the law's bounds, a radius offset, a leg out of range, a per-joint draw of a
/// muscle parameter, a joint on a serial arm; and the damped-tendon study of `fibre_damping`
/// loads for `reductio sensitivity` but is forward, which `montecarlo` refuses.
#[test]
fn bad_law_and_joint_parameters_exit_2_with_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let kv = kelvin_voigt_experiment(dir.path(), 100.0);
    let paper = PathBuf::from(experiment());
    let serial = root().join("experiments/serial-arm-table1.yaml");
    let damped = root().join("experiments/muscle-laws-elastic-tendon-damped.yaml");
    // (experiment, parameters, message, line); every case through `montecarlo` but the damped
    // tendon's bounds, which `sensitivity` checks (a forward experiment).
    let cases: [(&Path, &str, &str, usize); 11] = [
        (
            &kv,
            "  - {name: a, parameter: law.damping, factor: {uniform: {min: 0.9, max: 1.1}}}\n",
            "no law parameter 'damping': law 'kelvin-voigt' (8 muscles) has law.damping_n_s_per_m",
            4,
        ),
        (
            &paper,
            "  - {name: a, parameter: law.fibre_damping, factor: {uniform: {min: 0.9, max: 1.1}}}\n",
            "has no law parameter 'fibre_damping': law 'zajac-passive' (1 muscle) has no parameters",
            4,
        ),
        (
            &kv,
            "  - {name: a, parameter: law.damping_n_s_per_m, factor: {normal: {mean: 1, sd: 0.1}}}\n",
            "range over (-inf, inf), outside the law's bounds [0, 100000]",
            4,
        ),
        (
            &kv,
            "  - {name: a, parameter: law.damping_n_s_per_m, offset: {uniform: {min: -200, max: 0}}}\n",
            "range over [-100, 100], outside the law's bounds [0, 100000]",
            4,
        ),
        (
            &kv,
            "  - {name: a, parameter: law.damping_n_s_per_m, factor: {log-normal: {median: 1, sigma: 0.1}}}\n",
            "range over (0, inf)",
            4,
        ),
        (
            &damped,
            "  - {name: a, parameter: law.fibre_damping, factor: {uniform: {min: 0, max: 2}}}\n",
            "range over [0, 0.2], outside the law's bounds (0, 10]",
            4,
        ),
        (
            &paper,
            "  - {name: a, parameter: base_radius, offset: {uniform: {min: 0, max: 1}}}\n",
            "give a `factor`",
            4,
        ),
        (
            &paper,
            "  - {name: a, parameter: base_joint_x, joints: [0, 7], offset: {uniform: {min: 0, max: 1}}}\n",
            "expected legs 1..6, got 0",
            4,
        ),
        (
            &paper,
            "  - {name: a, parameter: tendon_slack_length, draw: per-joint, factor: {uniform: {min: 0.9, max: 1}}}\n",
            "per-joint draws apply to robot joint parameters only",
            4,
        ),
        (
            &serial,
            "  - {name: a, parameter: base_joint_x, offset: {uniform: {min: 0, max: 1}}}\n",
            "is a serial arm",
            1,
        ),
        (
            &damped,
            "  - {name: a, parameter: law.fibre_damping, factor: {uniform: {min: 0.5, max: 2}}}\n",
            "must have `analysis: inverse`",
            1,
        ),
    ];
    for (i, (exp, body, message, line)) in cases.iter().enumerate() {
        let file = study_on(dir.path(), &format!("bad{i}.yaml"), exp, body);
        let command = if *exp == damped.as_path() && *line == 4 {
            vec!["sensitivity", file.to_str().unwrap(), "--out"]
        } else {
            vec![
                "montecarlo",
                file.to_str().unwrap(),
                "--samples",
                "3",
                "--out",
            ]
        };
        assert_refused_at(dir.path(), i, &command, message, *line);
    }
    // The damped-tendon study of `fibre_damping` itself is valid (for `reductio sensitivity`).
    let s = reductio::variability::study::load_sensitivity_study(&dir.path().join("bad10.yaml"))
        .unwrap();
    assert_eq!(
        s.parameters[0].target,
        reductio::variability::study::Target::Law("fibre_damping")
    );
    let patient = s.patient(&[2.0]).unwrap();
    assert!(patient.model.muscles.iter().all(|m| m.law.values[1] == 0.2));
}
