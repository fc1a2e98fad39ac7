//! `reductio export-osim`: the fractured model imports back to the same reductio model, the
//! motion's coordinates are the run's poses through the written joint (evaluated here from the
//! XML, independently of the importer), the forces are the run's, and bad input is refused with
//! nothing written. gait2392 (in `../shared/data/`) always; Rajagopal 2016 when the .osim is
//! present (it states no licence and is not in the repository).

mod common;

use common::beside;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use reductio::mechanics::pose::{Pose, Twist};
use reductio::osim::{import_osim, FractureFrame, FractureLevel, ImportOptions, ImportedModel};
use reductio::Experiment;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// gait2392 from `shared/data/` beside the repository (or a parent directory).
fn gait2392() -> PathBuf {
    beside("shared/data/gait2392/gait2392_thelen2003muscle.osim")
        .expect("shared/data/gait2392 beside the repository")
}

/// A fresh directory unique to this test process and `tag`.
fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("reductio-export-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn reductio(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_reductio"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Largest |length difference| (mm) between two imports, muscle by muscle, over a set of poses.
fn largest_difference(a: &ImportedModel, b: &ImportedModel) -> f64 {
    assert_eq!(a.muscles.len(), b.muscles.len());
    let poses = [
        ([0.0, 0.0, 0.0], [0.0, 0.0, 0.0]),
        ([-20.0, 3.0, -4.0], [0.0, 0.0, 0.0]),
        ([0.0, 0.0, 0.0], [25.0, 0.0, 0.0]),
        ([0.0, 0.0, 0.0], [0.0, -20.0, 0.0]),
        ([0.0, 0.0, 0.0], [0.0, 0.0, 30.0]),
        ([-15.0, 8.0, 6.0], [-12.0, 14.0, -9.0]),
    ];
    let mut worst = 0.0f64;
    for (ma, mb) in a.muscles.iter().zip(&b.muscles) {
        assert_eq!(ma.name, mb.name);
        for (t, r) in poses {
            let pose = Pose::from_fixed_xyz(Vector3::from(t) * 1e-3, r.map(f64::to_radians));
            let la = ma.path().evaluate(&pose, &Twist::zero()).unwrap().length;
            let lb = mb.path().evaluate(&pose, &Twist::zero()).unwrap().length;
            worst = worst.max((la - lb).abs() * 1e3);
        }
    }
    worst
}

/// An OpenSim storage file: header keys, column labels, rows.
struct Storage {
    keys: HashMap<String, String>,
    labels: Vec<String>,
    rows: Vec<Vec<f64>>,
}

fn read_storage(path: &Path) -> Storage {
    let text = std::fs::read_to_string(path).unwrap();
    let (head, body) = text.split_once("endheader\n").expect("endheader");
    let keys = head
        .lines()
        .filter_map(|l| l.split_once('='))
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    let mut lines = body.lines();
    let labels = lines
        .next()
        .unwrap()
        .split('\t')
        .map(String::from)
        .collect();
    let rows = lines
        .map(|l| l.split('\t').map(|v| v.parse().unwrap()).collect())
        .collect();
    Storage { keys, labels, rows }
}

fn child<'a, 'i>(n: roxmltree::Node<'a, 'i>, tag: &str) -> roxmltree::Node<'a, 'i> {
    n.children()
        .find(|c| c.has_tag_name(tag))
        .unwrap_or_else(|| panic!("no <{tag}> in <{}>", n.tag_name().name()))
}

fn vec3(n: roxmltree::Node, tag: &str) -> Vector3<f64> {
    let v: Vec<f64> = child(n, tag)
        .text()
        .unwrap()
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    Vector3::new(v[0], v[1], v[2])
}

/// OpenSim's body-fixed x-y-z orientation.
fn xyz(o: Vector3<f64>) -> Matrix3<f64> {
    (Rotation3::from_axis_angle(&Vector3::x_axis(), o.x)
        * Rotation3::from_axis_angle(&Vector3::y_axis(), o.y)
        * Rotation3::from_axis_angle(&Vector3::z_axis(), o.z))
    .into_inner()
}

/// The fracture joint as written: its frames in their bodies and its six transform axes
/// (axis, coordinate), read from the XML.
struct FractureJoint {
    parent: (Matrix3<f64>, Vector3<f64>),
    child: (Matrix3<f64>, Vector3<f64>),
    axes: Vec<(Vector3<f64>, String)>,
}

impl FractureJoint {
    fn read(doc: &roxmltree::Document, name: &str) -> Self {
        let j = doc
            .descendants()
            .find(|n| n.has_tag_name("CustomJoint") && n.attribute("name") == Some(name))
            .expect("fracture joint");
        let frame = |socket: &str| {
            let fname = child(j, socket).text().unwrap().trim().to_string();
            let f = child(j, "frames")
                .children()
                .find(|c| c.attribute("name") == Some(fname.as_str()))
                .unwrap();
            (xyz(vec3(f, "orientation")), vec3(f, "translation"))
        };
        let st = child(j, "SpatialTransform");
        let axes = [
            "rotation1",
            "rotation2",
            "rotation3",
            "translation1",
            "translation2",
            "translation3",
        ]
        .iter()
        .map(|a| {
            let t = st
                .children()
                .find(|c| c.attribute("name") == Some(*a))
                .unwrap();
            let f = child(t, "LinearFunction");
            assert_eq!(child(f, "coefficients").text().unwrap().trim(), "1 0");
            (
                vec3(t, "axis"),
                child(t, "coordinates").text().unwrap().trim().to_string(),
            )
        })
        .collect();
        FractureJoint {
            parent: frame("socket_parent_frame"),
            child: frame("socket_child_frame"),
            axes,
        }
    }

    /// A point of the distal body (its own coordinates) in the femur frame at coordinates `q`:
    /// `X_PF X_FM(q) X_CM^-1`, rotations about the successively rotated axes, translations along
    /// the parent joint frame's axes (OpenSim's CustomJoint).
    fn distal_to_femur(&self, q: &HashMap<String, f64>, p: Vector3<f64>) -> Vector3<f64> {
        let mut r = Matrix3::identity();
        for (axis, c) in &self.axes[..3] {
            r *= Rotation3::from_axis_angle(&Unit::new_normalize(*axis), q[c]).into_inner();
        }
        let t: Vector3<f64> = self.axes[3..].iter().map(|(a, c)| a * q[c]).sum();
        let (rc, tc) = self.child;
        let in_m = rc.transpose() * (p - tc);
        let in_f = t + r * in_m;
        let (rp, tp) = self.parent;
        tp + rp * in_f
    }
}

/// Inverse-dynamics run of the gait2392 Table 1 experiment, its timeseries.csv in `dir`.
fn gait2392_run(dir: &Path) -> Experiment {
    let exp = Experiment::load(root().join("experiments/paper-table1-gait2392.yaml")).unwrap();
    let results = exp.run().unwrap();
    let csv = reductio::output::timeseries::render(&exp, &results.series).unwrap();
    std::fs::write(dir.join("timeseries.csv"), csv).unwrap();
    exp
}

fn read_timeseries(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|x| x.unwrap().iter().map(String::from).collect())
        .collect();
    (header, rows)
}

/// `export-osim` of the calibrated 8-muscle gait2392 model with the run in `run`, into `out`;
/// it must succeed. Returns its standard output.
fn export_gait2392_run(run: &Path, out: &Path) -> String {
    let model = root().join("models/femur-lower-middle-8b-calibrated.yaml");
    let (code, stdout, stderr) = reductio(&[
        "export-osim",
        s(&model),
        "--osim",
        s(&gait2392()),
        "--run",
        s(run),
        "--out",
        s(out),
    ]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    stdout
}

#[test]
fn gait2392_export_reimports_and_plays_the_run() {
    let dir = temp_dir("gait2392");
    let run = dir.join("run");
    std::fs::create_dir_all(&run).unwrap();
    let exp = gait2392_run(&run);
    let out = dir.join("osim");
    let stdout = export_gait2392_run(&run, &out);
    assert!(stdout.contains("joints knee_r re-parented"), "{stdout}");

    // The model: parses, and imports back to the same lengths.
    let fractured = out.join("fractured.osim");
    let text = std::fs::read_to_string(&fractured).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let fracture = exp.model.fracture.clone().unwrap();
    let muscles: Vec<String> = exp.model.muscles.iter().map(|m| m.name.clone()).collect();
    let opts = ImportOptions {
        fracture: FractureLevel::Fraction(fracture.level_fraction),
        muscles: Some(muscles.clone()),
        ..ImportOptions::default()
    };
    let source = import_osim(&gait2392(), &opts).unwrap();
    let again = import_osim(&fractured, &opts).unwrap();
    let worst = largest_difference(&source, &again);
    println!("worst |fractured - source| = {worst:.2e} mm");
    assert!(worst < 1e-4, "{worst} mm");
    // The same level given as y (the way models/README.md imports) is accepted too, another
    // level is refused, naming the fracture joint.
    let by_y = ImportOptions {
        fracture: FractureLevel::YFemur(-0.25),
        ..opts.clone()
    };
    assert!(largest_difference(&source, &import_osim(&fractured, &by_y).unwrap()) < 1e-4);
    let other = ImportOptions {
        fracture: FractureLevel::YFemur(-0.2),
        ..opts.clone()
    };
    let e = import_osim(&fractured, &other).unwrap_err().to_string();
    assert!(
        e.contains("already fractured") && e.contains("fracture_r"),
        "{e}"
    );

    // Mass: the fragments add up to the source femur.
    let mass = |doc: &roxmltree::Document, body: &str| -> f64 {
        let b = doc
            .descendants()
            .find(|n| n.has_tag_name("Body") && n.attribute("name") == Some(body))
            .unwrap();
        child(b, "mass").text().unwrap().trim().parse().unwrap()
    };
    let source_text = std::fs::read_to_string(gait2392()).unwrap();
    let source_doc = roxmltree::Document::parse(&source_text).unwrap();
    let total = mass(&doc, "femur_r") + mass(&doc, "femur_distal_r");
    assert!(
        (total - mass(&source_doc, "femur_r")).abs() < 1e-12,
        "{total}"
    );
    assert!(mass(&doc, "femur_distal_r") > 0.0);

    // The motion: header counts, and the joint written in the .osim puts A where the run put it.
    let mot = read_storage(&out.join("motion.mot"));
    assert_eq!(mot.keys["inDegrees"], "yes");
    assert_eq!(mot.keys["nRows"].parse::<usize>().unwrap(), mot.rows.len());
    assert_eq!(
        mot.keys["nColumns"].parse::<usize>().unwrap(),
        mot.labels.len()
    );
    assert_eq!(
        mot.labels,
        [
            "time",
            "fracture_tx_r",
            "fracture_ty_r",
            "fracture_tz_r",
            "fracture_rx_r",
            "fracture_ry_r",
            "fracture_rz_r",
            "knee_angle_r"
        ]
    );
    let (header, rows) = read_timeseries(&run.join("timeseries.csv"));
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    // First row of each time (boundaries are repeated in the CSV).
    let mut firsts: Vec<&Vec<String>> = Vec::new();
    for r in &rows {
        if firsts.last().is_none_or(|f| f[0] != r[0]) {
            firsts.push(r);
        }
    }
    assert_eq!(mot.rows.len(), firsts.len());
    assert!(
        firsts.len() < rows.len(),
        "the CSV repeats action boundaries"
    );
    let joint = FractureJoint::read(&doc, "fracture_r");
    let frame = FractureFrame {
        origin_femur_m: source.frame.origin_femur_m,
    };
    let points_a = [
        Vector3::new(-0.15, 0.02, -0.01),
        Vector3::new(-0.3, -0.03, 0.04),
        Vector3::new(0.01, 0.0, 0.0),
    ];
    let mut worst_pose = 0.0f64;
    let mut max_rotation = 0.0f64;
    for (m, r) in mot.rows.iter().zip(&firsts) {
        let v = |c: &str| -> f64 { r[col(c)].parse().unwrap() };
        assert_eq!(m[0], v("time_s"));
        let pose = Pose::from_fixed_xyz(
            Vector3::new(v("x_mm"), v("y_mm"), v("z_mm")) * 1e-3,
            [v("rx_deg"), v("ry_deg"), v("rz_deg")].map(f64::to_radians),
        );
        max_rotation = max_rotation.max(pose.rotation.angle());
        let q: HashMap<String, f64> = mot.labels[1..7]
            .iter()
            .zip(&m[1..7])
            .enumerate()
            .map(|(k, (name, x))| (name.clone(), if k < 3 { *x } else { x.to_radians() }))
            .collect();
        for p_a in points_a {
            // The point in the distal body (= femur coordinates at rest), moved by the joint.
            let femur = joint.distal_to_femur(&q, frame.to_femur(&p_a));
            let osim_b = frame.from_femur(&femur);
            worst_pose = worst_pose.max((osim_b - pose.transform_point(&p_a)).norm());
        }
        assert_eq!(m[7], 0.0, "knee locked at 0");
    }
    println!("worst |OpenSim joint - run pose| = {worst_pose:.2e} m, rotations up to {max_rotation:.3} rad");
    assert!(worst_pose < 1e-12, "{worst_pose} m");
    assert!(max_rotation > 0.1, "the path rotates");

    // The forces: every leg and muscle column of the CSV, same values.
    let sto = read_storage(&out.join("forces.sto"));
    assert_eq!(sto.keys["inDegrees"], "no");
    assert_eq!(sto.keys["nRows"].parse::<usize>().unwrap(), sto.rows.len());
    assert_eq!(
        sto.keys["nColumns"].parse::<usize>().unwrap(),
        sto.labels.len()
    );
    let mut expected_labels = vec!["time".to_string()];
    expected_labels.extend((1..=6).map(|i| format!("leg{i}")));
    expected_labels.extend(muscles.iter().cloned());
    assert_eq!(sto.labels, expected_labels);
    for (row, r) in sto.rows.iter().zip(&firsts) {
        for (k, label) in sto.labels.iter().enumerate() {
            let csv_col = match label.as_str() {
                "time" => "time_s".to_string(),
                l if l.starts_with("leg") => format!("{l}_force_n"),
                m => format!("{m}_force_n"),
            };
            let expected: f64 = r[col(&csv_col)].parse().unwrap();
            assert_eq!(row[k], expected, "{label} at t = {}", row[0]);
        }
    }

    // Exporting the exported model again is refused (it is already fractured); nothing written.
    let model = root().join("models/femur-lower-middle-8b-calibrated.yaml");
    let again_out = dir.join("again");
    let (code, _, stderr) = reductio(&[
        "export-osim",
        s(&model),
        "--osim",
        s(&fractured),
        "--out",
        s(&again_out),
    ]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("already fractured"), "{stderr}");
    assert!(!again_out.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_serial_arm_run_exports_its_joint_torques() {
    // The arm experiment on the gait2392 model: forces.sto carries joint1..joint6 (N m), the
    // CSV's joint torques, where a Stewart run has leg1..leg6.
    let dir = temp_dir("arm");
    let run = dir.join("run");
    std::fs::create_dir_all(&run).unwrap();
    let text = std::fs::read_to_string(root().join("experiments/serial-arm-table1.yaml")).unwrap();
    let text = text
        .replace("../models/", &format!("{}/models/", s(root())))
        .replace(
            "femur-lower-middle-rajagopal-identified.yaml",
            "femur-lower-middle-8b-calibrated.yaml",
        );
    // The check names bfsh_r, a Rajagopal muscle: drop the checks section.
    let text = &text[..text.find("checks:").unwrap()];
    let file = dir.join("arm.yaml");
    std::fs::write(&file, text).unwrap();
    let exp = Experiment::load(&file).unwrap();
    let results = exp.run().unwrap();
    let csv = reductio::output::timeseries::render(&exp, &results.series).unwrap();
    std::fs::write(run.join("timeseries.csv"), csv).unwrap();
    let out = dir.join("osim");
    export_gait2392_run(&run, &out);
    let sto = read_storage(&out.join("forces.sto"));
    let muscles: Vec<String> = exp.model.muscles.iter().map(|m| m.name.clone()).collect();
    let mut expected_labels = vec!["time".to_string()];
    expected_labels.extend((1..=6).map(|i| format!("joint{i}")));
    expected_labels.extend(muscles.iter().cloned());
    assert_eq!(sto.labels, expected_labels);
    let (header, rows) = read_timeseries(&run.join("timeseries.csv"));
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let last = rows.last().unwrap();
    let row = sto.rows.last().unwrap();
    for i in 1..=6 {
        let expected: f64 = last[col(&format!("joint{i}_torque_n_m"))].parse().unwrap();
        assert_eq!(row[i], expected, "joint {i}");
    }
    assert!(
        row[1..7].iter().any(|t| t.abs() > 1.0),
        "the arm carries load"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_input_is_refused_with_nothing_written() {
    let dir = temp_dir("bad");
    let osim = gait2392();
    let model = root().join("models/femur-lower-middle-8.yaml");
    let out = dir.join("out");
    // `export-osim ARGS` exits 2 with every one of `needles` in its error.
    let refused = |args: &[&str], needles: &[&str]| {
        let (code, _, e) = reductio(&[&["export-osim"], args].concat());
        assert_eq!(code, 2, "{e}");
        for n in needles {
            assert!(e.contains(n), "no {n:?} in: {e}");
        }
    };

    // A model without a fracture record.
    let straight = root().join("models/femur-lower-middle-rajagopal-straight.yaml");
    refused(
        &[s(&straight), "--osim", s(&osim), "--out", s(&out)],
        &["femur-lower-middle-rajagopal-straight.yaml", "fracture"],
    );

    // A model that is not the .osim's: a muscle moved by 1 mm.
    let yaml = std::fs::read_to_string(&model).unwrap();
    let line = yaml
        .lines()
        .find(|l| l.trim_start().starts_with("distal_mm:"))
        .unwrap();
    let x: f64 = line
        .split('[')
        .nth(1)
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    let edited = yaml.replacen(
        line,
        &line.replacen(&format!("{x:.4}"), &format!("{:.4}", x + 1.0), 1),
        1,
    );
    assert_ne!(edited, yaml);
    let edited_path = dir.join("edited.yaml");
    std::fs::write(&edited_path, edited).unwrap();
    refused(
        &[s(&edited_path), "--osim", s(&osim), "--out", s(&out)],
        &["edited.yaml", "bifemlh_r", "not the .osim"],
    );

    // A timeseries.csv with a bad cell: file, column and line.
    let run_dir = dir.join("run");
    std::fs::create_dir_all(&run_dir).unwrap();
    let mut csv = String::from("time_s,x_mm,y_mm,z_mm,rx_deg,ry_deg,rz_deg,leg1_force_n\n");
    csv.push_str("0,0,0,0,0,0,0,1\n0.01,-0.05,0,0,0,zero,0,2\n");
    std::fs::write(run_dir.join("timeseries.csv"), &csv).unwrap();
    let with_run = [
        s(&model),
        "--osim",
        s(&osim),
        "--run",
        s(&run_dir),
        "--out",
        s(&out),
    ];
    refused(&with_run, &["timeseries.csv:3:1: ry_deg", "\"zero\""]);

    // A run of another model.
    let other = csv
        .replace(
            ",leg1_force_n\n",
            ",leg1_force_n,zz_mt_length_mm,zz_fibre_length_mm,zz_force_n\n",
        )
        .replace(",1\n", ",1,1,1,1\n")
        .replace(",zero,0,2\n", ",0,0,2,1,1,1\n");
    std::fs::write(run_dir.join("timeseries.csv"), other).unwrap();
    refused(&with_run, &["zz_force_n", "another model"]);
    assert!(!out.exists(), "nothing written on bad input");

    // An output over the input .osim.
    let copy = dir.join("fractured.osim");
    std::fs::copy(&osim, &copy).unwrap();
    refused(
        &[s(&model), "--osim", s(&copy), "--out", s(&dir)],
        &["refusing to write over an input"],
    );
    assert_eq!(std::fs::read(&copy).unwrap(), std::fs::read(&osim).unwrap());

    // Broken XML: file, line and column.
    let broken = dir.join("broken.osim");
    std::fs::write(&broken, "<OpenSimDocument>\n<Model>\n</OpenSimDocument>\n").unwrap();
    refused(
        &[s(&model), "--osim", s(&broken), "--out", s(&out)],
        &["broken.osim:3:"],
    );
    assert!(!out.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn rajagopal2016_export_moves_the_distal_wrap_cylinders() {
    let osim = match std::env::var_os("REDUCTIO_RAJAGOPAL_OSIM") {
        Some(p) => Some(PathBuf::from(p)).filter(|p| p.exists()),
        None => beside("data/Rajagopal2016.osim"),
    };
    let Some(osim) = osim else {
        println!("skipped: Rajagopal2016.osim not present");
        return;
    };
    let dir = temp_dir("rajagopal");
    let model = root().join("models/femur-lower-middle-rajagopal.yaml");
    let (code, stdout, stderr) = reductio(&[
        "export-osim",
        s(&model),
        "--osim",
        s(&osim),
        "--out",
        s(&dir),
    ]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    // The reference data's fractured copy moved these four and re-parented these two.
    assert!(
        stdout.contains("joints walker_knee_r, patellofemoral_r re-parented")
            && stdout.contains("4 wrap objects moved"),
        "{stdout}"
    );
    let fractured = dir.join("fractured.osim");
    let text = std::fs::read_to_string(&fractured).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let distal = doc
        .descendants()
        .find(|n| n.has_tag_name("Body") && n.attribute("name") == Some("femur_distal_r"))
        .unwrap();
    let mut wraps: Vec<&str> = distal
        .descendants()
        .filter(|n| n.has_tag_name("WrapCylinder"))
        .filter_map(|n| n.attribute("name"))
        .collect();
    wraps.sort_unstable();
    assert_eq!(
        wraps,
        [
            "AMdist_at_femshaft_r",
            "AMisch_at_condyles_r",
            "Gastroc_at_condyles_r",
            "KnExt_at_fem_r"
        ]
    );
    let opts = ImportOptions {
        fracture: FractureLevel::YFemur(-0.257_667_173_33),
        ..ImportOptions::default()
    };
    let worst = largest_difference(
        &import_osim(&osim, &opts).unwrap(),
        &import_osim(&fractured, &opts).unwrap(),
    );
    println!("worst |fractured - source| = {worst:.2e} mm");
    assert!(worst < 1e-4, "{worst} mm");
    std::fs::remove_dir_all(&dir).unwrap();
}
