//! `import-osim` with a `WrapCylinder`: a small hand-written model (the wrapped length against
//! an independent brute-force minimisation), the YAML round trip, the located errors, and, when
//! the real Rajagopal2016.osim is present (`REDUCTIO_RAJAGOPAL_OSIM`, or `data/Rajagopal2016.osim`
//! beside the repository), OpenSim 4.6's lengths at 55 poses.

mod common;

use common::beside;
use common::osim::{knee_axes, GROUND_AND_HIP};
use nalgebra::Vector3;
use reductio::config::model::load_model;
use reductio::mechanics::pose::{Pose, Twist};
use reductio::mechanics::wrap::Fragment;
use reductio::osim::{import_osim, FractureLevel, ImportOptions, OsimError};
use std::path::{Path, PathBuf};

fn temp_file(tag: &str, ext: &str, text: &str) -> PathBuf {
    let path = std::env::temp_dir().join(format!(
        "reductio-osim-wrap-{}-{tag}.{ext}",
        std::process::id()
    ));
    std::fs::write(&path, text).unwrap();
    path
}

/// Pelvis, femur (hip at pelvis (-0.07, -0.07, 0.08)), tibia (knee 0.4 m below the hip), a
/// floating body `loose` joined to nothing; `tibia_wraps` is the tibia's WrapObjectSet content,
/// `wrap` the muscle's PathWrapSet content.
fn model(tibia_wraps: &str, wrap: &str) -> String {
    let (knee, hip) = (knee_axes(), GROUND_AND_HIP);
    let point = |name: &str, body: &str, p: &str| {
        format!(
            "<PathPoint name=\"{name}\"><socket_parent_frame>/bodyset/{body}</socket_parent_frame>\
             <location>{p}</location></PathPoint>"
        )
    };
    let points = [
        point("wm-P1", "pelvis", "-0.07 -0.12 0.08"),
        point("wm-P2", "tibia", "0 0 0"),
    ]
    .concat();
    format!(
        r#"<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
<Model name="small-wrap">
<credits>Test authors. License: CC0.</credits>
<BodySet><objects><Body name="pelvis"/><Body name="femur"/>
<Body name="tibia"><WrapObjectSet name="wrapobjectset"><objects>{tibia_wraps}</objects></WrapObjectSet></Body>
<Body name="loose"><WrapObjectSet name="wrapobjectset"><objects>
<WrapCylinder name="adrift"><active>true</active><xyz_body_rotation>0 0 0</xyz_body_rotation><translation>0 0 0</translation><quadrant>all</quadrant><radius>0.02</radius><length>0.1</length></WrapCylinder>
</objects></WrapObjectSet></Body>
</objects></BodySet>
<JointSet><objects>
{hip}
<CustomJoint name="knee"><socket_parent_frame>/bodyset/femur</socket_parent_frame><socket_child_frame>/bodyset/tibia</socket_child_frame>
<coordinates><Coordinate name="knee_angle"/></coordinates>
<SpatialTransform>{knee}</SpatialTransform>
</CustomJoint>
</objects></JointSet>
<ForceSet><objects>
<Thelen2003Muscle name="wm"><GeometryPath name="geometrypath"><PathPointSet><objects>{points}</objects></PathPointSet>
<PathWrapSet><objects>{wrap}</objects></PathWrapSet></GeometryPath>
<max_isometric_force>500</max_isometric_force><optimal_fiber_length>0.1</optimal_fiber_length>
<tendon_slack_length>0.2</tendon_slack_length><pennation_angle_at_optimal>0.1</pennation_angle_at_optimal></Thelen2003Muscle>
</objects></ForceSet>
</Model>
</OpenSimDocument>
"#
    )
}

/// A cylinder on the tibia at tibia (0.01, 0.15, 0) = femur (0.01, -0.25, 0), axis along z.
fn cylinder(name: &str, radius: &str, quadrant: &str) -> String {
    format!(
        "<WrapCylinder name=\"{name}\"><active>true</active><xyz_body_rotation>0 0 0\
         </xyz_body_rotation><translation>0.01 0.15 0</translation><quadrant>{quadrant}</quadrant>\
         <radius>{radius}</radius><length>0.1</length></WrapCylinder>"
    )
}

fn path_wrap(object: &str, range: &str) -> String {
    format!(
        "<PathWrap name=\"pathwrap\"><wrap_object>{object}</wrap_object><method>hybrid</method>\
         <range>{range}</range></PathWrap>"
    )
}

fn options() -> ImportOptions {
    ImportOptions {
        femur_body: "femur".into(),
        fracture: FractureLevel::Fraction(0.5),
        model_name: "small-wrap".into(),
        ..ImportOptions::default()
    }
}

/// Shortest planar path from `p` to `q` around the circle of radius `r` at the origin, by a
/// grid search over the two points where it leaves the straight lines (each must see its end
/// point without crossing the disk: `c · p >= r²`), independent of the closed form.
fn brute_force_wrap(p: [f64; 2], q: [f64; 2], r: f64) -> f64 {
    let on = |a: f64| [r * a.cos(), r * a.sin()];
    let d = |u: [f64; 2], v: [f64; 2]| ((u[0] - v[0]).powi(2) + (u[1] - v[1]).powi(2)).sqrt();
    let sees = |c: [f64; 2], x: [f64; 2]| c[0] * x[0] + c[1] * x[1] >= r * r - 1e-15;
    let len = |a: f64, b: f64| {
        if sees(on(a), p) && sees(on(b), q) {
            // The shorter arc between the two angles.
            let gap = (b - a).rem_euclid(std::f64::consts::TAU);
            d(p, on(a)) + r * gap.min(std::f64::consts::TAU - gap) + d(on(b), q)
        } else {
            f64::INFINITY
        }
    };
    let (mut a0, mut b0, mut span) = (
        std::f64::consts::PI,
        std::f64::consts::PI,
        std::f64::consts::PI,
    );
    let mut best = f64::INFINITY;
    for _ in 0..12 {
        let (mut ba, mut bb) = (a0, b0);
        for i in 0..=60 {
            for j in 0..=60 {
                let a = a0 + span * (i as f64 / 30.0 - 1.0);
                let b = b0 + span * (j as f64 / 30.0 - 1.0);
                let l = len(a, b);
                if l < best {
                    (best, ba, bb) = (l, a, b);
                }
            }
        }
        (a0, b0, span) = (ba, bb, span / 10.0);
    }
    best
}

#[test]
fn small_wrap_cylinder_import_matches_brute_force_and_round_trips() {
    let text = model(&cylinder("cyl", "0.02", "all"), &path_wrap("cyl", "-1 -1"));
    let file = temp_file("ok", "osim", &text);
    let m = import_osim(&file, &options()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(m.muscles.len(), 1);
    let w = m.muscles[0].wrapping.as_ref().expect("wrapped");
    assert_eq!(w.cylinder.fragment, Fragment::Distal);
    // Fracture origin femur (0, -0.2, 0); A axes (y, z, x)_femur.
    assert!((w.cylinder.centre - Vector3::new(-0.05, 0.0, 0.01)).norm() < 1e-12);
    assert!((w.cylinder.axes.column(2) - Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-12);
    // The path: femur (0, -0.05, 0) -> (0, -0.4, 0), passing 0.01 m from the axis.
    let expected = brute_force_wrap([-0.01, 0.2], [-0.01, -0.15], 0.02);
    assert!(expected > 0.35 + 1e-4);
    let length = m.muscles[0].path_length_m();
    assert!((length - expected).abs() < 1e-9, "{length} vs {expected}");
    // The YAML loads back (strict schema) and gives the same length at the reduced pose and at
    // a displaced one.
    let yaml = temp_file("ok", "yaml", &m.to_yaml("test"));
    let loaded = load_model(&yaml).unwrap_or_else(|e| panic!("{e}"));
    let path = loaded.muscles[0].path();
    let direct = w.path();
    for pose in [
        Pose::identity(),
        Pose::from_fixed_xyz(Vector3::new(-0.01, 0.003, 0.002), [0.05, -0.1, 0.2]),
    ] {
        let a = path.evaluate(&pose, &Twist::zero()).unwrap().length;
        let b = direct.evaluate(&pose, &Twist::zero()).unwrap().length;
        assert!((a - b).abs() < 1e-6, "{a} vs {b}");
    }
    assert!(loaded.muscles[0]
        .wrapped_path
        .as_ref()
        .and_then(|w| w.wrap.as_ref())
        .and_then(|w| w.source.as_deref())
        .is_some_and(|s| s.contains("WrapCylinder cyl on body tibia")));
    std::fs::remove_file(&file).unwrap();
    std::fs::remove_file(&yaml).unwrap();
}

#[test]
fn bad_wrap_objects_are_located_errors() {
    let cases = [
        (
            "zero-radius",
            cylinder("cyl", "0", "all"),
            path_wrap("cyl", "-1 -1"),
            "cyl",
            "radius must be > 0",
        ),
        (
            "negative-radius",
            cylinder("cyl", "-0.01", "all"),
            path_wrap("cyl", "-1 -1"),
            "cyl",
            "radius must be > 0",
        ),
        (
            "quadrant",
            cylinder("cyl", "0.02", "north"),
            path_wrap("cyl", "-1 -1"),
            "cyl",
            "unknown quadrant",
        ),
        (
            "range",
            cylinder("cyl", "0.02", "all"),
            path_wrap("cyl", "2 5"),
            "cyl",
            "outside the path",
        ),
        (
            "neither",
            cylinder("cyl", "0.02", "all"),
            path_wrap("adrift", "-1 -1"),
            "adrift",
            "neither fragment",
        ),
        (
            "sphere",
            "<WrapSphere name=\"ball\"><radius>0.02</radius></WrapSphere>".to_string(),
            path_wrap("ball", "-1 -1"),
            "ball",
            "<WrapSphere> is not supported",
        ),
    ];
    for (tag, wraps, wrap, object, reason) in cases {
        let file = temp_file(tag, "osim", &model(&wraps, &wrap));
        let e = import_osim(&file, &options()).expect_err(tag);
        let message = e.to_string();
        assert!(matches!(e, OsimError::Wrap { .. }), "{tag}: {message}");
        for part in [
            file.display().to_string(),
            "muscle wm".into(),
            format!("wrap object {object}"),
            reason.into(),
        ] {
            assert!(message.contains(&part), "{tag}: {message:?} lacks {part:?}");
        }
        std::fs::remove_file(&file).unwrap();
    }
}

/// The real model, if present: `REDUCTIO_RAJAGOPAL_OSIM`, or `data/Rajagopal2016.osim` beside
/// the repository (or a parent directory). Never in the repository: the file states no licence.
fn rajagopal_osim() -> Option<PathBuf> {
    match std::env::var_os("REDUCTIO_RAJAGOPAL_OSIM") {
        Some(p) => Some(PathBuf::from(p)).filter(|p| p.exists()),
        None => beside("data/Rajagopal2016.osim"),
    }
}

#[test]
fn rajagopal2016_import_reproduces_opensim_lengths() {
    let (Some(osim), Some(lengths)) = (
        rajagopal_osim(),
        beside("shared/data/rajagopal2016/fractured-lengths.csv"),
    ) else {
        println!("skipped: Rajagopal2016.osim or fractured-lengths.csv not present");
        return;
    };
    let opts = ImportOptions {
        fracture: FractureLevel::YFemur(-0.257_667_173_33),
        model_name: "rajagopal".into(),
        ..ImportOptions::default()
    };
    let m = import_osim(&osim, &opts).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(m.muscles.len(), 13);
    let mut reader = csv::Reader::from_path(&lengths).unwrap();
    let headers = reader.headers().unwrap().clone();
    let mut worst = 0.0f64;
    let mut compared = 0;
    for row in reader.records() {
        let row = row.unwrap();
        let v = |k: &str| -> f64 {
            let i = headers.iter().position(|h| h == k).unwrap();
            row[i].parse().unwrap()
        };
        let pose = Pose::from_fixed_xyz(
            Vector3::new(v("tx_mm"), v("ty_mm"), v("tz_mm")) * 1e-3,
            [v("rx_deg"), v("ry_deg"), v("rz_deg")].map(f64::to_radians),
        );
        for muscle in &m.muscles {
            let path = match &muscle.wrapping {
                Some(w) => w.path(),
                None => reductio::mechanics::muscle_path::MusclePath::straight(
                    muscle.proximal_b_m,
                    muscle.distal_a_m,
                    muscle.fixed_path_length_m,
                ),
            };
            let l = path.evaluate(&pose, &Twist::zero()).unwrap().length * 1e3;
            let reference = v(&format!("{}_mt_length_mm", muscle.name));
            worst = worst.max((l - reference).abs());
            compared += 1;
        }
    }
    assert_eq!(compared, 55 * 13);
    println!("worst |import - OpenSim| = {worst:.2e} mm");
    assert!(worst < 1e-3, "{worst} mm");
}

#[test]
fn import_osim_exits_2_naming_file_muscle_and_object() {
    let file = temp_file(
        "cli",
        "osim",
        &model(&cylinder("cyl", "-0.02", "all"), &path_wrap("cyl", "-1 -1")),
    );
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_reductio"))
        .args([
            "import-osim",
            &file.display().to_string(),
            "--femur-body",
            "femur",
        ])
        .args(["--fracture-fraction", "0.5", "--name", "x"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    for part in [
        file.display().to_string(),
        "muscle wm".into(),
        "wrap object cyl".into(),
        "radius".into(),
    ] {
        assert!(stderr.contains(&part), "{stderr:?} lacks {part:?}");
    }
    std::fs::remove_file(&file).unwrap();
}

/// The model file's wrap surfaces: each bad value is an error at its line naming the muscle and
/// the object.
#[test]
fn wrap_surface_errors_in_the_model_file_are_located() {
    let good = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("models/femur-lower-middle-rajagopal.yaml"),
    )
    .unwrap();
    let cases = [
        ("radius", "radius_mm: 35.2000", "radius_mm: 0", "radius_mm > 0"),
        ("negative", "radius_mm: 35.2000", "radius_mm: -3", "radius_mm > 0"),
        ("quadrant", "quadrant: \"all\"\n      active: true\n      range: [1, 2]\n      source: \"Rajagopal2016 (file Rajagopal2016.osim): WrapCylinder SM", "quadrant: \"up\"\n      active: true\n      range: [1, 2]\n      source: \"Rajagopal2016 (file Rajagopal2016.osim): WrapCylinder SM", "unknown quadrant"),
        ("range", "range: [1, 2]\n      source: \"Rajagopal2016 (file Rajagopal2016.osim): WrapCylinder SM", "range: [1, 3]\n      source: \"Rajagopal2016 (file Rajagopal2016.osim): WrapCylinder SM", "outside the path"),
    ];
    for (tag, from, to, reason) in cases {
        assert!(good.contains(from), "{tag}: fixture text not found");
        let text = good.replacen(from, to, 1);
        let file = temp_file(tag, "yaml", &text);
        let e = load_model(&file).expect_err(tag).to_string();
        for part in [
            file.display().to_string(),
            "muscle semimem_r".into(),
            "wrap object SM_at_condyles_r".into(),
            reason.into(),
        ] {
            assert!(e.contains(&part), "{tag}: {e:?} lacks {part:?}");
        }
        std::fs::remove_file(&file).unwrap();
    }
}
