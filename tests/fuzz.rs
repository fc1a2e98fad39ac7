//! Fuzz targets for every input reader: the robot, model, experiment and study YAML loaders, the
//! leg-force CSV reader and the OpenSim importer (issue 15).
//!
//! Each target draws near-valid files: a shipped file (or, for .osim, a small hand-built model)
//! with one to six structured mutations: a number replaced by a hostile one (`5e-324`, `1e308`,
//! `.nan`, `-0`, a list, a string), a line deleted, duplicated or swapped, an element added to or
//! taken from a flow list, a key replaced by another key of the file, a string value replaced by
//! a hostile one (`../..`, a comma, a newline, 300 characters), YAML or XML syntax inserted, or
//! the file cut short. The property: the reader does not panic, and every rejection is a clean
//! error (it names a file, says something, and shows no Rust type name or parser option). What
//! the importer accepts must load through the model loader, as a hand-written model would.
//! proptest shrinks a failing input to a minimal one and prints it.
//!
//! Budget: `REDUCTIO_FUZZ_CASES` inputs per target (default 64, a second or two for all
//! targets); `.ci/run` runs about a minute; `REDUCTIO_FUZZ_SEED` (a number) changes the
//! deterministic seed. Each target prints how many inputs it tried and how fast (with
//! `--nocapture`). A long run, for example 10^6 inputs in all:
//!
//! ```sh
//! REDUCTIO_FUZZ_CASES=170000 cargo test --release --test fuzz -- --nocapture
//! ```

mod common;

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};
use reductio::error::InputError;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Inputs per target.
fn cases() -> u32 {
    std::env::var("REDUCTIO_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(64)
}

/// The deterministic seed of the generator (a different one per target).
fn rng(target: u8) -> TestRng {
    let base: u64 = std::env::var("REDUCTIO_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(15);
    let mut seed = [0u8; 32];
    seed[..8].copy_from_slice(&base.to_le_bytes());
    seed[8] = target;
    TestRng::from_seed(RngAlgorithm::ChaCha, &seed)
}

/// Numbers and values that have broken readers before, or could.
const HOSTILE_VALUES: &[&str] = &[
    "0",
    "-0",
    "-1",
    "1e308",
    "-1e308",
    "5e-324",
    "1e-300",
    ".nan",
    ".inf",
    "-.inf",
    "1e400",
    "99999999999999999999999",
    "0x10",
    "1_000",
    "abc",
    "\"\"",
    "[]",
    "[1, 2]",
    "[1, 2, 3, 4]",
    "{}",
    "{a: 1}",
    "null",
    "~",
    "true",
    "'5'",
    "3.0.1",
    "-",
    "1e-7",
    "360",
    "1e6",
    "7",
    "2",
];

/// Strings for string values.
const HOSTILE_STRINGS: &[&str] = &[
    "\"../../../x\"",
    "\"\"",
    "\"a,b\"",
    "\"a\\nb\"",
    "\".\"",
    "\"..\"",
    "/dev/zero",
    "\"name with space\"",
    "\"x\\ty\"",
    "\"\\u0000\"",
    "\"é\"",
];

/// Syntax to insert.
const INSERTS: &[&str] = &[
    "\n",
    "\t",
    "  foo: 1\n",
    "- ",
    ": ",
    "[",
    "]",
    "{",
    "}",
    "#",
    "&a ",
    "*a",
    "<<: *a\n",
    "---\n",
    "\"",
    "'",
    ",",
    "? ",
    "|\n",
    "\r\n",
    "<",
    ">",
    "&amp;",
    "&#0;",
    "</objects>",
    "<objects>",
    "=\"",
];

/// One structured change to a file; the selectors are taken modulo what the file has.
#[derive(Debug, Clone)]
enum Mutation {
    Number(usize, usize),
    DeleteLine(usize),
    DuplicateLine(usize),
    SwapLines(usize, usize),
    Truncate(usize),
    Insert(usize, usize),
    ListShrink(usize),
    ListGrow(usize, usize),
    KeySwap(usize, usize),
    StringValue(usize, usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let n = any::<usize>();
    prop_oneof![
        4 => (n, n).prop_map(|(a, b)| Mutation::Number(a, b)),
        1 => n.prop_map(Mutation::DeleteLine),
        1 => n.prop_map(Mutation::DuplicateLine),
        1 => (n, n).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        1 => n.prop_map(Mutation::Truncate),
        2 => (n, n).prop_map(|(a, b)| Mutation::Insert(a, b)),
        2 => n.prop_map(Mutation::ListShrink),
        2 => (n, n).prop_map(|(a, b)| Mutation::ListGrow(a, b)),
        1 => (n, n).prop_map(|(a, b)| Mutation::KeySwap(a, b)),
        2 => (n, n).prop_map(|(a, b)| Mutation::StringValue(a, b)),
    ]
}

/// Byte ranges of the number tokens of `text` (runs of `0-9 . e E + -` that parse as f64).
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit() || ((b[i] == b'-' || b[i] == b'.') && i + 1 < b.len());
        let boundary = i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_');
        if starts && boundary {
            let mut j = i + 1;
            while j < b.len() && (b[j].is_ascii_digit() || b"eE.+-".contains(&b[j])) {
                j += 1;
            }
            if text[i..j].parse::<f64>().is_ok() {
                out.push((i, j));
            }
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

/// Char-boundary position `k` of `text` (modulo its length + 1).
fn position(text: &str, k: usize) -> usize {
    let n = text.len() + 1;
    let mut p = k % n;
    while !text.is_char_boundary(p) {
        p -= 1;
    }
    p
}

fn apply(text: &str, m: &Mutation) -> String {
    let lines: Vec<&str> = text.split_inclusive('\n').collect();
    let pick = |k: usize, n: usize| if n == 0 { 0 } else { k % n };
    match *m {
        Mutation::Number(k, v) => {
            let nums = numbers(text);
            if nums.is_empty() {
                return text.to_string();
            }
            let (a, b) = nums[pick(k, nums.len())];
            let with = HOSTILE_VALUES[pick(v, HOSTILE_VALUES.len())];
            format!("{}{with}{}", &text[..a], &text[b..])
        }
        Mutation::DeleteLine(k) if !lines.is_empty() => {
            let i = pick(k, lines.len());
            lines[..i].concat() + &lines[i + 1..].concat()
        }
        Mutation::DuplicateLine(k) if !lines.is_empty() => {
            let i = pick(k, lines.len());
            lines[..=i].concat() + &lines[i..].concat()
        }
        Mutation::SwapLines(a, b) if !lines.is_empty() => {
            let mut l = lines.clone();
            let (i, j) = (pick(a, l.len()), pick(b, l.len()));
            l.swap(i, j);
            l.concat()
        }
        Mutation::Truncate(k) => text[..position(text, k)].to_string(),
        Mutation::Insert(k, s) => {
            let p = position(text, k);
            format!(
                "{}{}{}",
                &text[..p],
                INSERTS[pick(s, INSERTS.len())],
                &text[p..]
            )
        }
        Mutation::ListShrink(k) => {
            // Drop the first element of the k-th flow list `[a, b, ...]`.
            let opens: Vec<usize> = text.match_indices('[').map(|(i, _)| i).collect();
            if opens.is_empty() {
                return text.to_string();
            }
            let o = opens[pick(k, opens.len())];
            match text[o..].find([',', ']']) {
                Some(e) if text.as_bytes()[o + e] == b',' => {
                    format!("{}{}", &text[..=o], &text[o + e + 1..])
                }
                _ => text.to_string(),
            }
        }
        Mutation::ListGrow(k, v) => {
            let opens: Vec<usize> = text.match_indices('[').map(|(i, _)| i).collect();
            if opens.is_empty() {
                return text.to_string();
            }
            let o = opens[pick(k, opens.len())];
            let with = HOSTILE_VALUES[pick(v, HOSTILE_VALUES.len())];
            format!("{}{with}, {}", &text[..=o], &text[o + 1..])
        }
        Mutation::KeySwap(a, b) => {
            // Replace one `key:` by another key of the file.
            let keys: Vec<(usize, usize)> = text
                .match_indices(':')
                .filter_map(|(i, _)| {
                    let start = text[..i]
                        .rfind(|c: char| !(c.is_alphanumeric() || c == '_' || c == '-'))
                        .map(|s| s + 1)
                        .unwrap_or(0);
                    (start < i).then_some((start, i))
                })
                .collect();
            if keys.is_empty() {
                return text.to_string();
            }
            let (s, e) = keys[pick(a, keys.len())];
            let (s2, e2) = keys[pick(b, keys.len())];
            format!("{}{}{}", &text[..s], &text[s2..e2], &text[e..])
        }
        Mutation::StringValue(k, v) => {
            // Replace the k-th quoted string.
            let quotes: Vec<usize> = text.match_indices('"').map(|(i, _)| i).collect();
            if quotes.len() < 2 {
                return text.to_string();
            }
            let i = pick(k, quotes.len() / 2) * 2;
            let with = if pick(v, HOSTILE_STRINGS.len() + 1) == HOSTILE_STRINGS.len() {
                format!("\"{}\"", "x".repeat(300))
            } else {
                HOSTILE_STRINGS[pick(v, HOSTILE_STRINGS.len())].to_string()
            };
            format!("{}{with}{}", &text[..quotes[i]], &text[quotes[i + 1] + 1..])
        }
        _ => text.to_string(),
    }
}

/// Near-valid files: a seed and one to six mutations.
fn near_valid(seeds: Vec<String>) -> impl Strategy<Value = String> {
    let n = seeds.len();
    (0..n, proptest::collection::vec(mutation(), 1..7))
        .prop_map(move |(i, ms)| ms.iter().fold(seeds[i].clone(), |text, m| apply(&text, m)))
}

/// What no message may show: Rust type and option names, serde's enum representations.
const INTERNALS: &[&str] = &[
    "DuplicateKeyPolicy",
    "untagged enum",
    "struct ",
    "Spanned",
    "usize",
    "u64",
    "f64",
    "i64",
    "Options",
    "configured policy",
    "panicked",
    ".partial",
];

/// A rejection is clean: it names a file and a reason, and shows no internals.
fn clean(text: &str, file: &Path) -> Result<(), TestCaseError> {
    if file.as_os_str().is_empty() || text.trim().is_empty() {
        return Err(TestCaseError::fail(format!(
            "unlocated or empty error: {text:?}"
        )));
    }
    match INTERNALS.iter().find(|leak| text.contains(*leak)) {
        Some(leak) => Err(TestCaseError::fail(format!(
            "{leak:?} in the message: {text}"
        ))),
        None => Ok(()),
    }
}

fn clean_input(e: &InputError) -> Result<(), TestCaseError> {
    if e.message.trim().is_empty() {
        return Err(TestCaseError::fail(format!("empty message: {e}")));
    }
    clean(&e.to_string(), &e.file)
}

/// Run `check` on `cases()` near-valid files from `seeds`; print the count and rate.
fn fuzz(
    name: &str,
    target: u8,
    seeds: Vec<String>,
    check: impl Fn(&str) -> Result<(), TestCaseError>,
) {
    fuzz_n(name, target, cases(), seeds, check);
}

/// [`fuzz`] with `n` inputs.
fn fuzz_n(
    name: &str,
    target: u8,
    n: u32,
    seeds: Vec<String>,
    check: impl Fn(&str) -> Result<(), TestCaseError>,
) {
    assert!(!seeds.is_empty(), "{name}: no seeds");
    let config = Config {
        cases: n,
        failure_persistence: None,
        max_shrink_iters: 2000,
        ..Config::default()
    };
    let mut runner = TestRunner::new_with_rng(config, rng(target));
    let start = Instant::now();
    let result = runner.run(&near_valid(seeds), |text| check(&text));
    let s = start.elapsed().as_secs_f64();
    println!(
        "fuzz {name}: {n} inputs in {s:.2} s ({:.0} inputs/s)",
        f64::from(n) / s.max(1e-9)
    );
    if let Err(e) = result {
        panic!("fuzz {name}: {e}");
    }
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn read(rel: &str) -> String {
    std::fs::read_to_string(root().join(rel)).expect("read a shipped file")
}

/// The shipped YAML files of `dir` with `key` at the start of a line.
fn shipped(dir: &str, key: &str) -> Vec<String> {
    let mut out: Vec<String> = std::fs::read_dir(root().join(dir))
        .expect("read dir")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .filter_map(|p| std::fs::read_to_string(p).ok())
        .filter(|t| t.lines().any(|l| l.starts_with(key)))
        .collect();
    out.sort();
    out
}

/// A copy of `models/` and `experiments/` (the YAML files and their data), for the loaders that
/// follow relative paths.
fn tree() -> tempfile::TempDir {
    fn copy(from: &Path, to: &Path) {
        std::fs::create_dir_all(to).expect("mkdir");
        for e in std::fs::read_dir(from).expect("read dir").flatten() {
            let p = e.path();
            if p.is_dir() {
                copy(&p, &to.join(e.file_name()));
            } else if p.extension().is_some_and(|x| x == "yaml" || x == "csv") {
                std::fs::copy(&p, to.join(e.file_name())).expect("copy");
            }
        }
    }
    let dir = tempfile::tempdir().expect("temp dir");
    copy(&root().join("models"), &dir.path().join("models"));
    copy(&root().join("experiments"), &dir.path().join("experiments"));
    dir
}

#[test]
fn fuzz_robot_loader() {
    let path = Path::new("models/fuzz-robot.yaml");
    fuzz("robot", 1, shipped("models", "geometry:"), |text| {
        let parsed = reductio::config::parse_yaml(path, text)
            .and_then(|f| reductio::config::robot::resolve_robot(path, f));
        match parsed {
            Ok(_) => Ok(()),
            Err(e) => clean_input(&e),
        }
    });
}

#[test]
fn fuzz_model_loader() {
    let path = Path::new("models/fuzz-model.yaml");
    fuzz("model", 2, shipped("models", "muscles:"), |text| {
        let parsed = reductio::config::parse_yaml(path, text)
            .and_then(|f| reductio::config::model::resolve_model(path, f));
        match parsed {
            Ok(m) => {
                // What loads can be shown (lengths and tensions at the reduced pose).
                m.build_muscles();
                Ok(())
            }
            Err(e) => clean_input(&e),
        }
    });
}

#[test]
fn fuzz_experiment_loader() {
    let dir = tree();
    let path = dir.path().join("experiments/fuzz-experiment.yaml");
    fuzz(
        "experiment",
        3,
        shipped("experiments", "actions:"),
        |text| {
            std::fs::write(&path, text).expect("write");
            match reductio::config::experiment::load_experiment(&path) {
                Ok(e) => {
                    // What loads can be planned and sampled, within the declared bounds.
                    let _ = e.path.samples(e.sample_rate_hz);
                    Ok(())
                }
                Err(e) => clean_input(&e),
            }
        },
    );
}

#[test]
fn fuzz_study_loader() {
    let dir = tree();
    let path = dir.path().join("experiments/studies/fuzz-study.yaml");
    fuzz(
        "study",
        4,
        shipped("experiments/studies", "parameters:"),
        |text| {
            std::fs::write(&path, text).expect("write");
            match reductio::variability::study::load_study(&path) {
                Ok(_) => Ok(()),
                Err(e) => clean_input(&e),
            }
        },
    );
}

#[test]
fn fuzz_leg_force_csv_reader() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("fuzz-legs.csv");
    // The shipped table, and its first 40 rows (more mutations land in the header).
    let full = read("experiments/data/stretch-inverse-timeseries.csv");
    let short: String = full.split_inclusive('\n').take(40).collect();
    fuzz("leg-force csv", 5, vec![short, full], |text| {
        std::fs::write(&path, text).expect("write");
        match reductio::input::leg_forces::LegForceTable::from_csv(&path, 6) {
            Ok(table) => {
                // Interpolation anywhere in (and just outside) the table must not panic.
                let mut f = vec![0.0; table.actuators()];
                if let (Some(&a), Some(&b)) = (table.times.first(), table.times.last()) {
                    for k in 0..=8 {
                        let t = a + (b - a) * (f64::from(k) / 8.0);
                        table.forces_at(t, &mut f);
                    }
                    table.forces_at(b + 1.0, &mut f);
                }
                Ok(())
            }
            Err(e) => clean_input(&e),
        }
    });
}

/// A small OpenSim model: pelvis welded to ground, femur on a pin hip, tibia on a knee that
/// rotates about z and sits 0.4 m below the hip, one muscle crossing a mid-shaft fracture over
/// a wrap cylinder and one that does not cross.
fn small_osim() -> String {
    let (knee, hip) = (common::osim::knee_axes(), common::osim::GROUND_AND_HIP);
    let point = |name: &str, body: &str, p: [f64; 3]| {
        format!(
            "<PathPoint name=\"{name}\"><socket_parent_frame>/bodyset/{body}</socket_parent_frame>\
             <location>{} {} {}</location></PathPoint>\n",
            p[0], p[1], p[2]
        )
    };
    let muscle = |name: &str, points: String, wrap: &str| {
        format!(
            "<Thelen2003Muscle name=\"{name}\"><GeometryPath name=\"geometrypath\"><PathPointSet>\
             <objects>\n{points}</objects></PathPointSet><PathWrapSet><objects>{wrap}</objects>\
             </PathWrapSet></GeometryPath>\n<max_isometric_force>500</max_isometric_force>\n\
             <optimal_fiber_length>0.1</optimal_fiber_length>\n\
             <tendon_slack_length>0.2</tendon_slack_length>\n\
             <pennation_angle_at_optimal>0.1</pennation_angle_at_optimal></Thelen2003Muscle>\n"
        )
    };
    let wrap = "<PathWrap name=\"pw\"><wrap_object>cyl</wrap_object><method>hybrid</method>\
                <range>-1 -1</range></PathWrap>";
    let muscles = [
        muscle(
            "cross",
            [
                point("cross-P1", "pelvis", [0.01, -0.03, 0.02]),
                point("cross-P2", "femur", [0.02, -0.1, 0.03]),
                point("cross-P3", "tibia", [0.01, -0.05, 0.0]),
            ]
            .concat(),
            wrap,
        ),
        muscle(
            "stay",
            [
                point("stay-P1", "pelvis", [0.0, 0.0, 0.0]),
                point("stay-P2", "femur", [0.0, -0.1, 0.0]),
            ]
            .concat(),
            "",
        ),
    ]
    .concat();
    format!(
        r#"<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
<Model name="small">
<credits>Test authors. License: CC0.</credits>
<BodySet><objects>
<Body name="pelvis"/>
<Body name="femur"><WrapObjectSet><objects>
<WrapCylinder name="cyl"><xyz_body_rotation>0 0 0</xyz_body_rotation><translation>0.05 -0.35 0</translation><active>true</active><quadrant>all</quadrant><radius>0.02</radius><length>0.1</length></WrapCylinder>
</objects></WrapObjectSet></Body>
<Body name="tibia"/>
</objects></BodySet>
<JointSet><objects>
{hip}
<CustomJoint name="knee"><socket_parent_frame>femur_offset</socket_parent_frame><socket_child_frame>tibia_offset</socket_child_frame>
<coordinates><Coordinate name="knee_angle"><range>-2 0.2</range></Coordinate></coordinates>
<frames>
<PhysicalOffsetFrame name="femur_offset"><socket_parent>/bodyset/femur</socket_parent><translation>0 0 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>
<PhysicalOffsetFrame name="tibia_offset"><socket_parent>/bodyset/tibia</socket_parent><translation>0 0 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>
</frames>
<SpatialTransform>
{knee}</SpatialTransform>
</CustomJoint>
</objects></JointSet>
<ForceSet><objects>
{muscles}</objects></ForceSet>
</Model>
</OpenSimDocument>
"#
    )
}

/// Fuzz `import-osim` from `seed` (which itself imports) with `opts`: no panic, clean
/// rejections, and what the importer accepts, the model loader accepts.
fn fuzz_osim(name: &str, target: u8, n: u32, seed: String, opts: &reductio::osim::ImportOptions) {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("fuzz.osim");
    // The seed itself imports: the mutations start from a valid model.
    std::fs::write(&path, &seed).expect("write");
    let imported = reductio::osim::import_osim(&path, opts).expect("the seed model imports");
    imported
        .to_checked_yaml("fuzz")
        .expect("the seed model's YAML loads");
    let yaml_path = dir.path().join("fuzz.yaml");
    fuzz_n(name, target, n, vec![seed], |text| {
        std::fs::write(&path, text).expect("write");
        let yaml = reductio::osim::import_osim(&path, opts)
            .and_then(|m| m.to_checked_yaml("reductio import-osim fuzz.osim"));
        match yaml {
            // What the importer accepts, the model loader accepts.
            Ok(y) => match reductio::config::parse_yaml(&yaml_path, &y)
                .and_then(|f| reductio::config::model::resolve_model(&yaml_path, f))
            {
                Ok(_) => Ok(()),
                Err(e) => Err(TestCaseError::fail(format!(
                    "import-osim wrote a model its loader rejects: {e}\n{y}"
                ))),
            },
            Err(e) => clean(&e.to_string(), &path),
        }
    });
}

#[test]
fn fuzz_osim_importer() {
    let opts = reductio::osim::ImportOptions {
        femur_body: "femur".into(),
        fracture: reductio::osim::FractureLevel::Fraction(0.5),
        model_name: "fuzz".into(),
        ..reductio::osim::ImportOptions::default()
    };
    fuzz_osim("osim", 6, cases(), small_osim(), &opts);
}

/// The whole gait2392 model (576 kB, 92 muscles, splines and conditional points) as the seed,
/// from `shared/data/` beside the repository (as in `tests/osim_export.rs`). One input in 16 of the other targets' count
/// (at least 4): each import of the full model takes milliseconds, not microseconds.
#[test]
fn fuzz_osim_importer_on_gait2392() {
    let file = common::beside("shared/data/gait2392/gait2392_thelen2003muscle.osim")
        .expect("shared/data/gait2392 beside the repository");
    let seed = std::fs::read_to_string(&file).expect("read gait2392");
    let opts = reductio::osim::ImportOptions {
        fracture: reductio::osim::FractureLevel::Fraction(0.5),
        model_name: "fuzz-gait2392".into(),
        ..reductio::osim::ImportOptions::default()
    };
    fuzz_osim("osim-gait2392", 7, (cases() / 16).max(4), seed, &opts);
}

#[test]
fn mutations_change_the_seed_and_find_its_numbers() {
    let text = "a: [1, 2.5, -3e-2]\nb: \"x\"\n";
    assert_eq!(numbers(text).len(), 3);
    assert_eq!(
        apply(text, &Mutation::Number(1, 5)),
        "a: [1, 5e-324, -3e-2]\nb: \"x\"\n"
    );
    assert_eq!(
        apply(text, &Mutation::ListShrink(0)),
        "a: [ 2.5, -3e-2]\nb: \"x\"\n"
    );
    assert_eq!(apply(text, &Mutation::DeleteLine(0)), "b: \"x\"\n");
    assert_eq!(
        apply(text, &Mutation::StringValue(0, 2)),
        "a: [1, 2.5, -3e-2]\nb: \"a,b\"\n"
    );
}
