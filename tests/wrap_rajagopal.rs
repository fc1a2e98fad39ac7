//! Wrapping paths against OpenSim 4.6: the 13 muscles of the Rajagopal 2016 model that cross a
//! lower-middle femoral fracture, built from `../shared/data/rajagopal2016/` (path points and wrap
//! cylinders already in B and A; no .osim needed), at the 55 poses of `fractured-lengths.csv`.

use nalgebra::{Matrix3, Vector3};
use reductio::mechanics::muscle_path::{MusclePath, PathPoint};
use reductio::mechanics::pose::{Pose, Twist};
use reductio::mechanics::wrap::{Fragment, Quadrant, WrapCylinder};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// `shared/data/rajagopal2016` beside the repository or beside one of its parent directories.
fn data_dir() -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    root.ancestors()
        .skip(1)
        .map(|a| a.join("shared/data/rajagopal2016"))
        .find(|d| d.exists())
        .unwrap_or_else(|| root.join("../shared/data/rajagopal2016"))
}

type Row = BTreeMap<String, String>;

fn rows(file: &str) -> Vec<Row> {
    csv::Reader::from_path(data_dir().join(file))
        .unwrap()
        .deserialize()
        .collect::<Result<_, _>>()
        .unwrap()
}

fn num(r: &Row, k: &str) -> f64 {
    r[k].parse()
        .unwrap_or_else(|_| panic!("{k} = {:?} is not a number", r[k]))
}

fn vec_mm(r: &Row, keys: [&str; 3]) -> Vector3<f64> {
    Vector3::new(num(r, keys[0]), num(r, keys[1]), num(r, keys[2])) * 1e-3
}

/// The muscles (name -> path), in the file's order of names.
fn paths() -> BTreeMap<String, MusclePath> {
    let mut points: BTreeMap<String, Vec<PathPoint>> = BTreeMap::new();
    for r in rows("path_points.csv") {
        let fragment = match r["frame"].as_str() {
            "B" => Fragment::Proximal,
            "A" => Fragment::Distal,
            f => panic!("frame {f}"),
        };
        points
            .entry(r["muscle"].clone())
            .or_default()
            .push(PathPoint {
                fragment,
                location: vec_mm(&r, ["X_mm", "Y_mm", "Z_mm"]),
            });
    }
    let mut wraps: BTreeMap<String, WrapCylinder> = BTreeMap::new();
    for r in rows("wrap-objects-fracture-frames.csv") {
        assert_eq!(r["type"], "WrapCylinder");
        let axis = |p: &str| {
            Vector3::new(
                num(&r, &format!("{p}_X")),
                num(&r, &format!("{p}_Y")),
                num(&r, &format!("{p}_Z")),
            )
        };
        let range: Vec<usize> = r["range_points"]
            .split_whitespace()
            .map(|s| s.parse().unwrap())
            .collect();
        wraps.insert(
            r["muscle"].clone(),
            WrapCylinder {
                name: r["wrap_object"].clone(),
                fragment: if r["frame"] == "A" {
                    Fragment::Distal
                } else {
                    Fragment::Proximal
                },
                centre: vec_mm(&r, ["centre_X_mm", "centre_Y_mm", "centre_Z_mm"]),
                axes: Matrix3::from_columns(&[axis("xaxis"), axis("yaxis"), axis("axis")]),
                radius: num(&r, "radius_mm") * 1e-3,
                length: num(&r, "length_mm") * 1e-3,
                quadrant: Quadrant::parse(&r["quadrant"]).unwrap(),
                active: r["active"] == "True",
                range: (range[0] - 1, range[range.len() - 1] - 1),
            },
        );
    }
    points
        .into_iter()
        .map(|(name, pts)| {
            let wrap = wraps.remove(&name);
            (name, MusclePath::new(pts, wrap, 0.0).unwrap())
        })
        .collect()
}

fn pose(tx: f64, ty: f64, tz: f64, rx: f64, ry: f64, rz: f64) -> Pose {
    Pose::from_fixed_xyz(
        Vector3::new(tx, ty, tz) * 1e-3,
        [rx.to_radians(), ry.to_radians(), rz.to_radians()],
    )
}

fn length_mm(path: &MusclePath, p: &Pose) -> f64 {
    path.evaluate(p, &Twist::zero()).expect("regular").length * 1e3
}

#[test]
fn rajagopal_lengths_match_opensim_at_55_poses() {
    if !data_dir().join("fractured-lengths.csv").exists() {
        println!("skipped: {} not present", data_dir().display());
        return;
    }
    let paths = paths();
    assert_eq!(paths.len(), 13);
    let mut worst = (0.0f64, String::new());
    let mut compared = 0;
    let mut wrapped = 0;
    for r in rows("fractured-lengths.csv") {
        let [tx, ty, tz, rx, ry, rz] =
            ["tx_mm", "ty_mm", "tz_mm", "rx_deg", "ry_deg", "rz_deg"].map(|k| num(&r, k));
        let p = pose(tx, ty, tz, rx, ry, rz);
        for (name, path) in &paths {
            // OpenSim's own 0.55 mm jump (README): not compared within 1 deg of it.
            if name == "addmagDist_r" && (rz + 15.5).abs() <= 1.0 && rx == 0.0 && ry == 0.0 {
                continue;
            }
            let reference = num(&r, &format!("{name}_mt_length_mm"));
            let state = path.evaluate(&p, &Twist::zero()).expect("regular");
            wrapped += usize::from(state.wrapped);
            let signed = state.length * 1e3 - reference;
            if signed.abs() > 0.05 {
                println!(
                    "{name} {} {signed:+.4} mm (wrapped {})",
                    r["pose_id"], state.wrapped
                );
            }
            let err = signed.abs();
            if err > worst.0 {
                worst = (err, format!("{name} at {}", r["pose_id"]));
            }
            compared += 1;
        }
    }
    assert_eq!(compared, 55 * 13);
    println!(
        "worst |reductio - OpenSim| = {:.2e} mm ({}); {wrapped} wrapped",
        worst.0, worst.1
    );
    // The issue asks for 0.1 mm; reductio follows OpenSim's construction, so the only
    // difference left is the 6-decimal rounding of the file (5e-7 mm).
    assert!(worst.0 < 1e-3, "worst {:.6} mm at {}", worst.0, worst.1);
    // The five muscles that wrap at the neutral pose, and more at the other poses.
    assert!(wrapped > 5 * 55 / 2, "only {wrapped} wrapped lengths");
}

#[test]
fn semimembranosus_worked_example() {
    if !data_dir().join("path_points.csv").exists() {
        println!("skipped: {} not present", data_dir().display());
        return;
    }
    let paths = paths();
    let sm = &paths["semimem_r"];
    let s = sm.evaluate(&Pose::identity(), &Twist::zero()).unwrap();
    assert!(s.wrapped);
    // README: OpenSim 411.518802 mm, straight 410.865047 mm.
    assert!(
        (s.length * 1e3 - 411.518802).abs() < 0.01,
        "{}",
        s.length * 1e3
    );
    // The load point on A is the first tangent point T1 = (-167.433740, -19.375525, -29.269682) mm
    // (OpenSim's, tangent to 0.1 deg), not the insertion.
    let t1 = s.arm * 1e3;
    assert!(
        (t1 - Vector3::new(-167.433740, -19.375525, -29.269682)).norm() < 0.5,
        "{t1}"
    );
    let d = length_mm(sm, &pose(-20.0, 0.0, 0.0, 0.0, 0.0, 0.0));
    assert!((d - 431.513043).abs() < 0.01, "{d}");
}

#[test]
fn adductor_magnus_jump_is_where_opensim_has_it() {
    if !data_dir().join("path_points.csv").exists() {
        println!("skipped: {} not present", data_dir().display());
        return;
    }
    let paths = paths();
    let am = &paths["addmagDist_r"];
    // Scan rz from -10 to -20 deg in 0.01 deg steps: one jump, where a tangent point passes the
    // cylinder's end (the finite cylinder), about 0.55 mm, near -15.5 deg.
    let mut jumps = Vec::new();
    let mut last = length_mm(am, &pose(0.0, 0.0, 0.0, 0.0, 0.0, -10.0));
    for i in 1..=1000 {
        let rz = -10.0 - 0.01 * i as f64;
        let l = length_mm(am, &pose(0.0, 0.0, 0.0, 0.0, 0.0, rz));
        if (l - last).abs() > 0.1 {
            jumps.push((rz, l - last));
        }
        last = l;
    }
    println!("jumps: {jumps:?}");
    assert_eq!(jumps.len(), 1, "{jumps:?}");
    let (rz, dl) = jumps[0];
    assert!((rz + 15.5).abs() < 1.0, "jump at rz = {rz}");
    assert!((dl.abs() - 0.55).abs() < 0.15, "jump of {dl} mm");
}
