//! Tests of the OpenSim importer: a hand-computed small model, the gait2392 cross-check against
//! `shared/data/gait2392/muscles.csv`, the SimmSpline, and error reporting.

mod common;
use common::osim::{knee_axes, GROUND_AND_HIP};
use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use reductio::osim::{import_osim, FractureLevel, ImportOptions, OsimError, Spline};
use serde::Deserialize;

/// Writes `text` to a file unique to this test process and `tag`.
fn temp_file(tag: &str, text: &str) -> PathBuf {
    let path =
        std::env::temp_dir().join(format!("reductio-osim-{}-{tag}.osim", std::process::id()));
    std::fs::write(&path, text).unwrap();
    path
}

fn path_point(name: &str, body: &str, p: [f64; 3]) -> String {
    format!(
        "<PathPoint name=\"{name}\"><socket_parent_frame>/bodyset/{body}</socket_parent_frame>\
         <location>{} {} {}</location></PathPoint>",
        p[0], p[1], p[2]
    )
}

fn muscle(name: &str, points: &[String]) -> String {
    format!(
        "<Thelen2003Muscle name=\"{name}\"><GeometryPath name=\"geometrypath\"><PathPointSet>\
         <objects>{}</objects></PathPointSet><PathWrapSet><objects /></PathWrapSet></GeometryPath>\
         <max_isometric_force>500</max_isometric_force><optimal_fiber_length>0.1</optimal_fiber_length>\
         <tendon_slack_length>0.2</tendon_slack_length>\
         <pennation_angle_at_optimal>0.1</pennation_angle_at_optimal></Thelen2003Muscle>",
        points.concat()
    )
}

/// Pelvis (welded to ground), femur (pin hip at pelvis (-0.07, -0.07, 0.08)), tibia (knee:
/// rotation about z by knee_angle, constant translation (0, -0.4, 0)).
fn small_model(muscles: &str) -> String {
    let (knee, hip) = (knee_axes(), GROUND_AND_HIP);
    format!(
        r#"<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
<Model name="small">
<credits>Test authors. License: CC0.</credits>
<BodySet><objects><Body name="pelvis"/><Body name="femur"/><Body name="tibia"/></objects></BodySet>
<JointSet><objects>
{hip}
<CustomJoint name="knee"><socket_parent_frame>femur_offset</socket_parent_frame><socket_child_frame>tibia_offset</socket_child_frame>
<coordinates><Coordinate name="knee_angle"/></coordinates>
<frames>
<PhysicalOffsetFrame name="femur_offset"><socket_parent>/bodyset/femur</socket_parent><translation>0 0 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>
<PhysicalOffsetFrame name="tibia_offset"><socket_parent>/bodyset/tibia</socket_parent><translation>0 0 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>
</frames>
<SpatialTransform>{knee}</SpatialTransform>
</CustomJoint>
</objects></JointSet>
<ForceSet><objects>{muscles}</objects></ForceSet>
</Model>
</OpenSimDocument>
"#
    )
}

/// One crossing muscle with a femur via point and an inactive conditional point, and one
/// muscle that stays on the proximal fragment.
fn small_muscles() -> String {
    let inactive = "<ConditionalPathPoint name=\"cross-C\"><socket_parent_frame>/bodyset/femur\
        </socket_parent_frame><location>0.05 -0.3 0</location><socket_coordinate>\
        /jointset/knee/knee_angle</socket_coordinate><range>-2 -1</range></ConditionalPathPoint>";
    [
        muscle(
            "cross",
            &[
                path_point("cross-P1", "pelvis", [0.01, -0.03, 0.02]),
                path_point("cross-P2", "femur", [0.02, -0.1, 0.03]),
                inactive.to_string(),
                path_point("cross-P3", "tibia", [0.01, -0.05, 0.0]),
            ],
        ),
        muscle(
            "stay",
            &[
                path_point("stay-P1", "pelvis", [0.0, 0.0, 0.0]),
                path_point("stay-P2", "femur", [0.0, -0.1, 0.0]),
            ],
        ),
    ]
    .concat()
}

fn assert_vec(actual: &Vector3<f64>, expected: [f64; 3], tol: f64) {
    let e = Vector3::from(expected);
    assert!((actual - e).norm() < tol, "{actual:?} != {e:?}");
}

/// Mirror of reductio's model schema, strict about keys, to check the YAML text.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct YamlModel {
    name: String,
    description: String,
    source: String,
    frames: String,
    fracture: YamlFracture,
    default_law: String,
    muscles: Vec<YamlMuscle>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct YamlFracture {
    level_fraction: f64,
    level_y_femur_mm: f64,
    knee_angle_deg: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct YamlMuscle {
    name: String,
    full_name: Option<String>,
    max_isometric_force_n: f64,
    optimal_fibre_length_mm: f64,
    tendon_slack_length_mm: f64,
    pennation_angle_deg: f64,
    proximal_mm: [f64; 3],
    distal_mm: [f64; 3],
    fixed_path_length_mm: f64,
    source: String,
}

#[test]
fn small_model_hand_computed() {
    let path = temp_file("small", &small_model(&small_muscles()));
    let opts = ImportOptions {
        femur_body: "femur".into(),
        fracture: FractureLevel::Fraction(0.5),
        model_name: "small-test".into(),
        ..ImportOptions::default()
    };
    let m = import_osim(&path, &opts).unwrap();
    // Hip centre (0,0,0), knee centre (0,-0.4,0): plane y = -0.2, origin (0,-0.2,0).
    assert!((m.hip_knee_length_m() - 0.4).abs() < 1e-12);
    assert!((m.level_y_femur_m + 0.2).abs() < 1e-12);
    assert_vec(&m.frame.origin_femur_m, [0.0, -0.2, 0.0], 1e-12);
    assert_eq!(m.muscles.len(), 1);
    assert!(m.crossing_not_selected.is_empty());
    let c = &m.muscles[0];
    assert_eq!(c.name, "cross");
    assert_eq!(c.span_points, ("cross-P2".into(), "cross-P3".into()));
    assert_eq!(c.active_points, 3);
    // P2 femur (0.02,-0.1,0.03) - origin = (0.02, 0.1, 0.03) -> B (y, z, x).
    assert_vec(&c.proximal_b_m, [0.1, 0.03, 0.02], 1e-12);
    // P3 tibia (0.01,-0.05,0) -> femur (0.01,-0.45,0) - origin = (0.01,-0.25,0) -> A.
    assert_vec(&c.distal_a_m, [-0.25, 0.0, 0.01], 1e-12);
    // P1 pelvis (0.01,-0.03,0.02) -> femur (0.08, 0.04, -0.06); |P2 - P1| = sqrt(0.0313).
    assert!((c.fixed_path_length_m - 0.0313f64.sqrt()).abs() < 1e-12);
    assert_eq!(c.max_isometric_force_n, 500.0);

    let yaml = m.to_yaml("reductio import-osim small.osim");
    assert!(yaml.starts_with("# Generated by `reductio import-osim small.osim`"));
    let parsed: YamlModel = serde_saphyr::from_str(&yaml).unwrap();
    assert_eq!(parsed.name, "small-test");
    assert_eq!(parsed.default_law, "zajac-passive");
    // And reductio's own loader accepts it.
    let model = reductio::config::model::resolve_model(
        &path,
        reductio::config::parse_yaml(&path, &yaml).expect("the model loader parses the import"),
    )
    .expect("the model loader accepts the import");
    assert_eq!(model.muscles.len(), 1);
    assert!((parsed.fracture.level_fraction - 0.5).abs() < 1e-15);
    assert!((parsed.fracture.level_y_femur_mm + 200.0).abs() < 1e-9);
    assert_eq!(parsed.fracture.knee_angle_deg, 0.0);
    assert!(parsed.source.contains("License: CC0"));
    assert!(parsed.frames.contains("X = +y_femur"));
    let y = &parsed.muscles[0];
    assert_eq!(y.proximal_mm, [100.0, 30.0, 20.0]);
    assert_eq!(y.distal_mm, [-250.0, 0.0, 10.0]);
    assert!((y.fixed_path_length_mm - 0.0313f64.sqrt() * 1000.0).abs() < 1e-4);
    assert!((y.pennation_angle_deg - 0.1f64.to_degrees()).abs() < 1e-6);
    assert_eq!(y.full_name, None);
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn small_model_knee_flexed_and_selection() {
    let path = temp_file("flexed", &small_model(&small_muscles()));
    let opts = ImportOptions {
        femur_body: "femur".into(),
        fracture: FractureLevel::YFemur(-0.2),
        knee_angle_rad: -std::f64::consts::FRAC_PI_2,
        muscles: Some(vec![]),
        ..ImportOptions::default()
    };
    let m = import_osim(&path, &opts).unwrap();
    assert!(m.muscles.is_empty());
    assert_eq!(m.crossing_not_selected, vec!["cross".to_string()]);
    assert!(m.to_yaml("x").contains("muscles: []"));
    assert!(m.to_yaml("x").contains("Crossing but not selected: cross."));

    let opts = ImportOptions {
        muscles: Some(vec!["cross".into()]),
        ..opts
    };
    let m = import_osim(&path, &opts).unwrap();
    assert!((m.level_fraction - 0.5).abs() < 1e-12);
    // At -90 deg the conditional femur point C (0.05, -0.3, 0) is active and distal, so the
    // span is P2 -> C. The tibia point: Rz(-90 deg) (0.01, -0.05, 0) = (-0.05, -0.01, 0), plus
    // (0, -0.4, 0) = (-0.05, -0.41, 0); fixed = |P2 - P1| + |P3 - C| = sqrt(0.0313) + sqrt(0.0221).
    let c = &m.muscles[0];
    assert_eq!(c.span_points, ("cross-P2".into(), "cross-C".into()));
    assert_vec(&c.distal_a_m, [-0.1, 0.0, 0.05], 1e-12);
    assert!((c.fixed_path_length_m - 0.0313f64.sqrt() - 0.0221f64.sqrt()).abs() < 1e-12);

    let not_crossing = ImportOptions {
        muscles: Some(vec!["stay".into()]),
        ..opts
    };
    match import_osim(&path, &not_crossing) {
        Err(OsimError::NotCrossing { name }) => assert_eq!(name, "stay"),
        other => panic!("expected NotCrossing, got {other:?}"),
    }
    std::fs::remove_file(&path).unwrap();
}

fn gait2392_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/gait2392")
}

#[derive(Deserialize)]
struct CsvMuscle {
    name: String,
    crosses_fracture: String,
    #[serde(rename = "F0_N")]
    f0: f64,
    #[serde(rename = "L0_m")]
    l0: f64,
    #[serde(rename = "Lts_m")]
    lts: f64,
    alpha0_rad: f64,
    #[serde(rename = "segment_spanning_fracture_y-0.25")]
    segment: String,
    span_prox_x_femur_m: Option<f64>,
    span_prox_y_femur_m: Option<f64>,
    span_prox_z_femur_m: Option<f64>,
    span_dist_x_femur_m: Option<f64>,
    span_dist_y_femur_m: Option<f64>,
    span_dist_z_femur_m: Option<f64>,
    path_length_q0_m: f64,
}

#[test]
fn gait2392_matches_muscles_csv() {
    let dir = gait2392_dir();
    let osim = dir.join("gait2392_thelen2003muscle.osim");
    let csv_path = dir.join("muscles.csv");
    if !osim.exists() || !csv_path.exists() {
        println!("skipped: {} not present", osim.display());
        return;
    }
    let rows: Vec<CsvMuscle> = csv::Reader::from_path(&csv_path)
        .unwrap()
        .deserialize()
        .collect::<Result<_, _>>()
        .unwrap();
    let model = import_osim(&osim, &ImportOptions::default()).unwrap();
    let expected: Vec<&CsvMuscle> = rows
        .iter()
        .filter(|r| r.crosses_fracture == "yes")
        .collect();
    assert_eq!(expected.len(), 12);
    let mut names: Vec<&str> = model.muscles.iter().map(|m| m.name.as_str()).collect();
    let mut expected_names: Vec<&str> = expected.iter().map(|r| r.name.as_str()).collect();
    names.sort_unstable();
    expected_names.sort_unstable();
    assert_eq!(names, expected_names);
    assert!((model.hip_knee_length_m() - 0.395846).abs() < 1e-6);

    // Worst disagreement (mm) for the points (6 decimals in the CSV) and the path lengths
    // (4 decimals in the CSV, so up to 0.05 mm of rounding).
    let mut worst_point = (0.0f64, String::new());
    let mut worst_length = (0.0f64, String::new());
    let note = |worst: &mut (f64, String), d: f64, what: String| {
        if d > worst.0 {
            *worst = (d, what);
        }
    };
    for r in expected {
        let m = model.muscles.iter().find(|m| m.name == r.name).unwrap();
        assert_eq!(m.max_isometric_force_n, r.f0, "{}", r.name);
        assert_eq!(m.optimal_fibre_length_m, r.l0, "{}", r.name);
        assert_eq!(m.tendon_slack_length_m, r.lts, "{}", r.name);
        assert!(
            (m.pennation_angle_rad - r.alpha0_rad).abs() < 1e-8,
            "{}",
            r.name
        );
        assert_eq!(
            format!("{} -> {}", m.span_points.0, m.span_points.1),
            r.segment,
            "{}",
            r.name
        );
        let prox = Vector3::new(
            r.span_prox_x_femur_m.unwrap(),
            r.span_prox_y_femur_m.unwrap(),
            r.span_prox_z_femur_m.unwrap(),
        );
        let dist = Vector3::new(
            r.span_dist_x_femur_m.unwrap(),
            r.span_dist_y_femur_m.unwrap(),
            r.span_dist_z_femur_m.unwrap(),
        );
        let d_prox = (model.frame.to_femur(&m.proximal_b_m) - prox).amax() * 1000.0;
        let d_dist = (model.frame.to_femur(&m.distal_a_m) - dist).amax() * 1000.0;
        let d_len = (m.path_length_m() - r.path_length_q0_m).abs() * 1000.0;
        note(
            &mut worst_point,
            d_prox,
            format!("{} proximal point", r.name),
        );
        note(&mut worst_point, d_dist, format!("{} distal point", r.name));
        note(&mut worst_length, d_len, format!("{} path length", r.name));
        assert!(d_prox <= 0.1 && d_dist <= 0.1 && d_len <= 0.1, "{}", r.name);
    }
    println!(
        "worst disagreement with muscles.csv: points {:.6} mm ({}), path lengths {:.6} mm ({})",
        worst_point.0, worst_point.1, worst_length.0, worst_length.1
    );

    let yaml = model.to_yaml("reductio import-osim gait2392_thelen2003muscle.osim");
    let parsed: YamlModel = serde_saphyr::from_str(&yaml).unwrap();
    assert_eq!(parsed.muscles.len(), 12);
    assert!(parsed.source.contains("CCBY 3.0"));
    assert!(parsed
        .description
        .contains("Crossing but not selected: none."));
    for (y, m) in parsed.muscles.iter().zip(&model.muscles) {
        assert_eq!(y.name, m.name);
        assert!(y.source.contains(&m.span_points.0), "{}", y.source);
        assert_eq!(y.max_isometric_force_n, m.max_isometric_force_n);
        assert!((y.optimal_fibre_length_mm - m.optimal_fibre_length_m * 1000.0).abs() < 1e-9);
        assert!((y.tendon_slack_length_mm - m.tendon_slack_length_m * 1000.0).abs() < 1e-9);
        let from_yaml = y.fixed_path_length_mm
            + (Vector3::from(y.distal_mm) - Vector3::from(y.proximal_mm)).norm();
        assert!(
            (from_yaml - m.path_length_m() * 1000.0).abs() < 1e-3,
            "{}",
            y.name
        );
    }
    assert!(parsed
        .muscles
        .iter()
        .any(|m| m.full_name.as_deref() == Some("Biceps femoris, short head")));
}

#[test]
// The knots are gait2392's own (rounded) values, e.g. -1.0472, not multiples of pi.
#[allow(clippy::approx_constant)]
fn simm_spline_reproduces_a_cubic_and_the_knee_splines() {
    let f = |x: f64| 2.0 * x * x * x - x * x + 0.5 * x - 3.0;
    let x = vec![-1.3, -0.7, -0.1, 0.35, 0.8, 1.9];
    let s = Spline::simm(x.clone(), x.iter().map(|&v| f(v)).collect()).unwrap();
    for t in [-1.3, -1.0, -0.4, 0.0, 0.2, 0.5, 1.1, 1.9] {
        assert!((s.eval(t) - f(t)).abs() < 1e-9, "at {t}");
    }
    let tx = Spline::simm(
        vec![
            -2.0944, -1.74533, -1.39626, -1.0472, -0.698132, -0.349066, -0.174533, 0.197344,
            0.337395, 0.490178, 1.52146, 2.0944,
        ],
        vec![
            -0.0032, 0.00179, 0.00411, 0.0041, 0.00212, -0.001, -0.0031, -0.005227, -0.005435,
            -0.005574, -0.005435, -0.00525,
        ],
    )
    .unwrap();
    let ty_x = vec![
        -2.0944, -1.22173, -0.523599, -0.349066, -0.174533, 0.159149, 2.0944,
    ];
    let ty_y = vec![
        -0.4226, -0.4082, -0.399, -0.3976, -0.3966, -0.395264, -0.396,
    ];
    let ty = Spline::simm(ty_x.clone(), ty_y.clone()).unwrap();
    assert!(
        (tx.eval(0.0) + 0.004499857).abs() < 1e-9,
        "{}",
        tx.eval(0.0)
    );
    assert!(
        (ty.eval(0.0) + 0.395820696).abs() < 1e-9,
        "{}",
        ty.eval(0.0)
    );
    // frames.md's natural-spline sensitivity value, and knots reproduced exactly.
    let natural = Spline::natural(ty_x.clone(), ty_y.clone()).unwrap();
    assert!((natural.eval(0.0) + 0.395822741).abs() < 1e-9);
    for (xk, yk) in ty_x.iter().zip(&ty_y) {
        assert!((ty.eval(*xk) - yk).abs() < 1e-15);
    }
    assert!(Spline::simm(vec![0.0, 0.0], vec![1.0, 2.0]).is_err());
}

#[test]
fn malformed_xml_reports_line_and_column() {
    let path = temp_file(
        "malformed",
        "<?xml version=\"1.0\"?>\n<OpenSimDocument>\n<Model name=\"x\">\n</Mdl>\n",
    );
    match import_osim(&path, &ImportOptions::default()) {
        Err(e @ OsimError::Xml { line, column, .. }) => {
            assert_eq!(line, 4);
            assert!(column >= 1);
            assert!(e.to_string().contains("line 4"), "{e}");
        }
        other => panic!("expected an XML error, got {other:?}"),
    }
    std::fs::remove_file(&path).unwrap();
    match import_osim(
        Path::new("/nonexistent/model.osim"),
        &ImportOptions::default(),
    ) {
        Err(OsimError::FileNotFound { .. }) => {}
        other => panic!("expected FileNotFound, got {other:?}"),
    }
}

#[test]
fn selection_errors_name_the_muscle() {
    let path = temp_file("selection", &small_model(&small_muscles()));
    let opts = ImportOptions {
        femur_body: "femur".into(),
        fracture: FractureLevel::Fraction(0.5),
        muscles: Some(vec!["cross".into(), "no_such_muscle".into()]),
        ..ImportOptions::default()
    };
    match import_osim(&path, &opts) {
        Err(e @ OsimError::UnknownMuscle { .. }) => {
            assert!(e.to_string().contains("no_such_muscle"), "{e}")
        }
        other => panic!("expected UnknownMuscle, got {other:?}"),
    }
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn other_errors_name_what_is_wrong() {
    let opts = ImportOptions {
        femur_body: "femur".into(),
        fracture: FractureLevel::Fraction(0.5),
        ..ImportOptions::default()
    };
    // pelvis -> tibia -> femur above the plane: two crossings.
    let zigzag = muscle(
        "zigzag",
        &[
            path_point("z1", "pelvis", [0.0, 0.0, 0.0]),
            path_point("z2", "tibia", [0.0, -0.05, 0.0]),
            path_point("z3", "femur", [0.0, -0.1, 0.0]),
        ],
    );
    let path = temp_file("zigzag", &small_model(&zigzag));
    match import_osim(&path, &opts) {
        Err(OsimError::CrossesMoreThanOnce { muscle, crossings }) => {
            assert_eq!((muscle.as_str(), crossings), ("zigzag", 2))
        }
        other => panic!("expected CrossesMoreThanOnce, got {other:?}"),
    }
    std::fs::remove_file(&path).unwrap();

    let text = small_model(&small_muscles()).replace(
        "<Constant name=\"function\"><value>-0.4</value></Constant>",
        "<StepFunction name=\"function\"/>",
    );
    let path = temp_file("unsupported", &text);
    match import_osim(&path, &opts) {
        Err(e @ OsimError::Unsupported { .. }) => {
            assert!(e.to_string().contains("StepFunction"), "{e}")
        }
        other => panic!("expected Unsupported, got {other:?}"),
    }
    std::fs::remove_file(&path).unwrap();

    let text =
        small_model(&small_muscles()).replace("<max_isometric_force>500</max_isometric_force>", "");
    let path = temp_file("missing", &text);
    match import_osim(&path, &opts) {
        Err(e @ OsimError::MissingElement { .. }) => {
            let msg = e.to_string();
            assert!(
                msg.contains("max_isometric_force") && msg.contains("muscle cross"),
                "{msg}"
            )
        }
        other => panic!("expected MissingElement, got {other:?}"),
    }
    std::fs::remove_file(&path).unwrap();
}

/// Run `reductio import-osim` on `osim` with `args`; (exit code, stdout + stderr).
fn import_cli(osim: &Path, args: &[&str]) -> (i32, String) {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_reductio"))
        .arg("import-osim")
        .arg(osim)
        .args(["--femur-body", "femur"])
        .args(args)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout).to_string() + &String::from_utf8_lossy(&o.stderr);
    assert!(!text.contains("panicked"), "{text}");
    (o.status.code().unwrap_or(-1), text)
}

/// Issue 15: whatever import-osim writes passes the model loader's checks; if it cannot, it
/// refuses, naming the muscle's element and line (the code before wrote these models and exited 0).
#[test]
fn import_refuses_what_the_model_loader_would_refuse() {
    let crossing = |name: &str| {
        muscle(
            name,
            &[
                path_point(&format!("{name}-P1"), "pelvis", [0.01, -0.03, 0.02]),
                path_point(&format!("{name}-P3"), "tibia", [0.01, -0.05, 0.0]),
            ],
        )
    };
    let good = crossing("cross");
    let cases = [
        (
            "negative-pennation",
            good.replace(
                "<pennation_angle_at_optimal>0.1<",
                "<pennation_angle_at_optimal>-0.2<",
            ),
            "pennation_angle_deg",
        ),
        (
            "zero-fibre",
            good.replace("<optimal_fiber_length>0.1<", "<optimal_fiber_length>-0<"),
            "optimal_fibre_length_mm",
        ),
        (
            "negative-slack",
            good.replace("<tendon_slack_length>0.2<", "<tendon_slack_length>-0.2<"),
            "tendon_slack_length_mm",
        ),
        (
            "tiny-f0",
            good.replace("<max_isometric_force>500<", "<max_isometric_force>1e-300<"),
            "max_isometric_force_n",
        ),
        (
            "overflow",
            good.replace("0.01 -0.05 0", "1e308 -0.05 0"),
            "distal_mm",
        ),
        ("duplicate", format!("{good}{good}"), "used twice"),
        (
            "no-name",
            good.replace("name=\"cross\"", ""),
            "no name attribute",
        ),
        ("comma", crossing("a,b"), "commas"),
    ];
    for (tag, muscles, needle) in cases {
        let osim = temp_file(&format!("refuse-{tag}"), &small_model(&muscles));
        let out = std::env::temp_dir().join(format!(
            "reductio-osim-{}-refuse-{tag}.yaml",
            std::process::id()
        ));
        let (code, text) = import_cli(
            &osim,
            &["--fracture-fraction", "0.5", "--out", out.to_str().unwrap()],
        );
        assert_eq!(code, 2, "{tag}: {text}");
        assert!(text.contains(needle), "{tag}: {text}");
        assert!(text.contains("line "), "{tag}: no line in {text}");
        assert!(!out.exists(), "{tag}: wrote {}", out.display());
    }
    // No crossing muscle at all.
    let osim = temp_file("refuse-none", &small_model(""));
    let (code, text) = import_cli(&osim, &["--fracture-fraction", "0.5"]);
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("no muscle"), "{text}");
}

#[test]
fn import_out_over_its_input_is_refused_and_parents_are_created() {
    let osim = temp_file("self-out", &small_model(&small_muscles()));
    let before = std::fs::read(&osim).unwrap();
    let (code, text) = import_cli(
        &osim,
        &[
            "--fracture-fraction",
            "0.5",
            "--out",
            osim.to_str().unwrap(),
        ],
    );
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("refusing to write over an input"), "{text}");
    assert_eq!(std::fs::read(&osim).unwrap(), before);
    let dir = tempfile::tempdir().unwrap();
    let nested = dir.path().join("a/b/model.yaml");
    let (code, text) = import_cli(
        &osim,
        &[
            "--fracture-fraction",
            "0.5",
            "--out",
            nested.to_str().unwrap(),
        ],
    );
    assert_eq!(code, 0, "{text}");
    assert!(nested.is_file());
}

#[test]
fn structural_errors_name_the_file_and_line() {
    let text = small_model(&small_muscles())
        .replace("<JointSet><objects>", "<JointSetX><objects>")
        .replace("</objects></JointSet>", "</objects></JointSetX>");
    let osim = temp_file("no-jointset", &text);
    let (code, out) = import_cli(&osim, &["--fracture-fraction", "0.5"]);
    assert_eq!(code, 2, "{out}");
    assert!(
        out.contains("JointSet")
            && out.contains("line 3")
            && out.contains(osim.file_name().unwrap().to_str().unwrap()),
        "{out}"
    );
}

#[test]
fn a_knee_angle_outside_the_coordinate_range_is_refused() {
    let text = small_model(&small_muscles()).replace(
        "<Coordinate name=\"knee_angle\"/>",
        "<Coordinate name=\"knee_angle\"><range>-2.0944 0.1745</range></Coordinate>",
    );
    let osim = temp_file("knee-range", &text);
    let (code, out) = import_cli(
        &osim,
        &["--fracture-fraction", "0.5", "--knee-angle-deg", "-150"],
    );
    assert_eq!(code, 2, "{out}");
    assert!(
        out.contains("outside the range") && out.contains("knee_angle"),
        "{out}"
    );
    // The range reads in plain degrees, with the file's radians beside it.
    assert!(
        out.contains("[-120.000281, 9.998114] deg ([-2.0944, 0.1745] rad in the file)"),
        "{out}"
    );
    let (code, out) = import_cli(
        &osim,
        &["--fracture-fraction", "0.5", "--knee-angle-deg", "-30"],
    );
    assert_eq!(code, 0, "{out}");
}
