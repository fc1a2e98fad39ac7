//! `reductio export-osim`: a reductio model and run, as files the OpenSim GUI opens and plays.
//!
//! ```text
//! reductio export-osim MODEL.yaml --osim SOURCE.osim [--run RUN_DIR] [--femur-body femur_r] --out DIR
//! ```
//!
//! * `DIR/fractured.osim`: the source model with the femur split at the model's fracture plane
//!   (the `fracture:` record `import-osim` writes: level fraction and knee angle), see
//!   [`super::fracture`].
//! * `DIR/motion.mot` (with `--run`): the run's motion, read from `RUN_DIR/timeseries.csv` (a saved
//!   result, not a new run, like the figures): time, the six fracture coordinates (m and deg,
//!   `inDegrees=yes`; the reductio pose of A in B, see [`super::fracture`]) and the knee coordinate
//!   at the model's locked angle. Every other coordinate stays at its default: the import posture
//!   is every coordinate 0, which is the default of every joint coordinate in gait2392 and
//!   Rajagopal 2016 (only `pelvis_ty`, the pelvis height above the ground, is not 0, and it moves
//!   the whole model).
//! * `DIR/forces.sto` (with `--run`): time, the actuator efforts (a Stewart run's leg forces
//!   `leg1 .. legN`, N, positive pushing the platform away from the base; a serial-arm run's joint
//!   torques `joint1 .. joint6`, N m) and each muscle's tension under its OpenSim name (N), the
//!   columns OpenSim's force reporter uses for a force.
//!
//! Rows: `timeseries.csv` repeats an action boundary (the end of action k and the start of k+1
//! at one time); OpenSim's tables need strictly increasing times, so only the first row of each
//! time is written (the end of action k). Numbers are written in the shortest form that reads
//! back as the same `f64` as the CSV's cell (translations divided by 1000).
//!
//! Checks before anything is written (exit 2 when one fails, nothing written):
//! * the model's muscles are the .osim's: every muscle of the YAML, imported again from the
//!   source at the recorded level and knee angle, has the YAML's length to
//!   [`MODEL_TOLERANCE_MM`] at [`CHECK_POSES`];
//! * the fractured model gives the same reductio model back: `import-osim` of the written text
//!   gives the source import's lengths to [`EXPORT_TOLERANCE_MM`] at the same poses;
//! * the run's muscles are the model's.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use nalgebra::Vector3;

use super::fracture::{fracture_text, FractureOptions, FracturedModel};
use super::{import_text, FractureLevel, ImportOptions, ImportedModel, OsimError};
use crate::config::model::Model;
use crate::error::{Error, InputError, SourceLocation};
use crate::mechanics::muscle_path::MusclePath;
use crate::mechanics::pose::{Pose, Twist};
use crate::schema;

/// Largest difference (mm) accepted between the YAML's muscle lengths and those imported again
/// from the .osim: the YAML rounds coordinates to 1e-4 mm.
pub const MODEL_TOLERANCE_MM: f64 = 1e-3;

/// Largest difference (mm) accepted between the imports of the source and of the fractured
/// model (the same numbers in other elements: rounding only).
pub const EXPORT_TOLERANCE_MM: f64 = 1e-6;

/// Poses of the checks: translation (mm) and fixed-axis X-Y-Z angles (deg) of A in B.
pub const CHECK_POSES: [([f64; 3], [f64; 3]); 7] = [
    ([0.0, 0.0, 0.0], [0.0, 0.0, 0.0]),
    ([-20.0, 0.0, 0.0], [0.0, 0.0, 0.0]),
    ([0.0, 10.0, -10.0], [0.0, 0.0, 0.0]),
    ([0.0, 0.0, 0.0], [15.0, 0.0, 0.0]),
    ([0.0, 0.0, 0.0], [0.0, -15.0, 0.0]),
    ([0.0, 0.0, 0.0], [0.0, 0.0, 20.0]),
    ([-10.0, 5.0, 5.0], [10.0, -10.0, 10.0]),
];

/// What to export.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportOptions {
    /// The reductio model (written by `import-osim`, possibly calibrated).
    pub model: PathBuf,
    /// The .osim it was imported from.
    pub osim: PathBuf,
    /// A run's output folder (with `timeseries.csv`), for the motion and the forces.
    pub run: Option<PathBuf>,
    /// The femur body.
    pub femur_body: String,
    /// Output folder (created).
    pub out: PathBuf,
}

/// What was written.
#[derive(Debug, Clone)]
pub struct ExportReport {
    /// The fractured model.
    pub fractured: FracturedModel,
    /// Largest |YAML - .osim| and |fractured - source| muscle length over the check poses (mm).
    pub model_difference_mm: f64,
    pub export_difference_mm: f64,
    /// Rows of the motion and force files (0 without a run).
    pub rows: usize,
    /// Files written.
    pub files: Vec<PathBuf>,
}

/// An importer or fracture error as an input error on the .osim (exit 2).
fn osim_error(osim: &Path, e: OsimError) -> Error {
    let (location, message) = match &e {
        OsimError::FileNotFound { .. } => (None, "OpenSim model file not found".to_string()),
        OsimError::Io { source, .. } => (None, format!("cannot read: {source}")),
        OsimError::Xml {
            line,
            column,
            message,
            ..
        } => (
            Some(SourceLocation {
                line: u64::from(*line),
                column: u64::from(*column),
            }),
            format!("XML parse error: {message}"),
        ),
        other => (None, other.to_string()),
    };
    Error::Input(InputError {
        file: osim.to_path_buf(),
        field: String::new(),
        location,
        message,
    })
}

fn input_error(file: &Path, field: &str, line: Option<u64>, message: String) -> Error {
    Error::Input(InputError {
        file: file.to_path_buf(),
        field: field.to_string(),
        location: line.map(|line| SourceLocation { line, column: 1 }),
        message,
    })
}

fn check_poses() -> Vec<Pose> {
    CHECK_POSES
        .iter()
        .map(|(t, r)| Pose::from_fixed_xyz(Vector3::from(*t) * 1e-3, r.map(f64::to_radians)))
        .collect()
}

/// Length (mm) of `path` at `pose`; NaN where it is undefined (coincident points).
fn length_mm(path: &MusclePath, pose: &Pose) -> f64 {
    path.evaluate(pose, &Twist::zero())
        .map_or(f64::NAN, |s| s.length * 1e3)
}

/// Largest |a - b| over the poses, muscle by muscle in order; the muscle and pose of the
/// largest. NaN on either side counts as infinitely different.
fn largest_difference(
    a: &[(String, MusclePath)],
    b: &[(String, MusclePath)],
) -> (f64, String, usize) {
    let mut worst = (0.0, String::new(), 0);
    for ((name, pa), (_, pb)) in a.iter().zip(b) {
        for (k, pose) in check_poses().iter().enumerate() {
            let d = (length_mm(pa, pose) - length_mm(pb, pose)).abs();
            let d = if d.is_nan() { f64::INFINITY } else { d };
            if d > worst.0 {
                worst = (d, name.clone(), k);
            }
        }
    }
    worst
}

fn imported_paths(m: &ImportedModel) -> Vec<(String, MusclePath)> {
    m.muscles
        .iter()
        .map(|k| (k.name.clone(), k.path()))
        .collect()
}

fn pose_words(k: usize) -> String {
    let (t, r) = CHECK_POSES[k];
    format!(
        "translation ({}, {}, {}) mm, rotation ({}, {}, {}) deg",
        t[0], t[1], t[2], r[0], r[1], r[2]
    )
}

/// The fractured model of `model` (checked against the .osim, see the module documentation).
fn fractured_model(
    opts: &ExportOptions,
    model: &Model,
) -> Result<(FracturedModel, f64, f64), Error> {
    let fracture = model.fracture.as_ref().ok_or_else(|| {
        input_error(
            &opts.model,
            "fracture",
            None,
            "the model records no fracture level; export-osim needs a model written by \
             import-osim (or calibrated from one)"
                .into(),
        )
    })?;
    let knee_angle_rad = fracture.knee_angle_deg.to_radians();
    let text = super::read_text(&opts.osim).map_err(|e| osim_error(&opts.osim, e))?;
    let fractured = fracture_text(
        &opts.osim,
        &text,
        &FractureOptions {
            femur_body: opts.femur_body.clone(),
            level_fraction: fracture.level_fraction,
            knee_angle_rad,
        },
    )
    .map_err(|e| osim_error(&opts.osim, e))?;
    let import = ImportOptions {
        femur_body: opts.femur_body.clone(),
        fracture: FractureLevel::Fraction(fracture.level_fraction),
        knee_angle_rad,
        muscles: Some(model.muscles.iter().map(|m| m.name.clone()).collect()),
        model_name: model.name.clone(),
    };
    let source = import_text(&opts.osim, &text, &import).map_err(|e| osim_error(&opts.osim, e))?;
    let yaml: Vec<(String, MusclePath)> = model
        .muscles
        .iter()
        .map(|m| (m.name.clone(), m.path()))
        .collect();
    let (model_difference, muscle, pose) = largest_difference(&yaml, &imported_paths(&source));
    if model_difference > MODEL_TOLERANCE_MM {
        return Err(input_error(
            &opts.model,
            "muscles",
            None,
            format!(
                "muscle {muscle} is not the .osim's {}: imported again from it at the recorded \
                 level (fraction {}) and knee angle ({} deg), its length differs by {} mm at \
                 {} (more than {MODEL_TOLERANCE_MM} mm); was the model imported from this file, \
                 with --femur-body {}?",
                opts.osim.display(),
                crate::config::num(fracture.level_fraction),
                crate::config::num(fracture.knee_angle_deg),
                crate::config::num(model_difference),
                pose_words(pose),
                opts.femur_body,
            ),
        ));
    }
    let written = Path::new("fractured.osim");
    let again = import_text(written, &fractured.text, &import).map_err(|e| {
        Error::Usage(format!(
            "the fractured model cannot be imported again ({e}); this model's structure is not \
             supported by export-osim"
        ))
    })?;
    let (export_difference, muscle, pose) =
        largest_difference(&imported_paths(&source), &imported_paths(&again));
    if export_difference > EXPORT_TOLERANCE_MM {
        return Err(Error::Usage(format!(
            "the fractured model does not reproduce the source: muscle {muscle} differs by {} mm \
             at {} (more than {EXPORT_TOLERANCE_MM} mm); this model's structure is not supported \
             by export-osim",
            crate::config::num(export_difference),
            pose_words(pose),
        )));
    }
    Ok((fractured, model_difference, export_difference))
}

/// The motion and force tables of a run.
struct Tables {
    mot: String,
    sto: String,
    rows: usize,
}

/// Shortest round-trip decimal.
fn num(v: f64) -> String {
    // `+ 0.0` writes a negative zero (an angle printed as -0.000000) as 0.
    format!("{}", v + 0.0)
}

/// OpenSim's storage header: name, version, row and column counts, `inDegrees`, `endheader`.
/// An OpenSim storage text; `units` completes the header's "Units:" line.
fn storage(
    name: &str,
    in_degrees: bool,
    units: &str,
    labels: &[String],
    rows: &[Vec<f64>],
) -> String {
    let mut s = format!(
        "{name}\nversion=1\nnRows={}\nnColumns={}\ninDegrees={}\n",
        rows.len(),
        labels.len(),
        if in_degrees { "yes" } else { "no" }
    );
    let _ = writeln!(
        s,
        "Written by reductio export-osim from a run's timeseries.csv. Units: {units}."
    );
    s.push_str("endheader\n");
    s.push_str(&labels.join("\t"));
    s.push('\n');
    for r in rows {
        s.push_str(&r.iter().map(|v| num(*v)).collect::<Vec<_>>().join("\t"));
        s.push('\n');
    }
    s
}

/// Reads `RUN/timeseries.csv` into the `.mot` and `.sto` texts.
fn tables(csv_path: &Path, model: &Model, fractured: &FracturedModel) -> Result<Tables, Error> {
    let bytes = crate::files::read_input(csv_path, crate::files::MAX_INPUT_BYTES)
        .map_err(|why| input_error(csv_path, "", None, why))?;
    let csv_error = |e: csv::Error| {
        input_error(
            csv_path,
            "",
            e.position().map(csv::Position::line),
            e.to_string(),
        )
    };
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(bytes.as_slice());
    let header: Vec<String> = reader
        .headers()
        .map_err(csv_error)?
        .iter()
        .map(String::from)
        .collect();
    let mut index: HashMap<&str, usize> = HashMap::new();
    for (i, h) in header.iter().enumerate() {
        index.entry(h.as_str()).or_insert(i);
    }
    let column = |name: &str| {
        index.get(name).copied().ok_or_else(|| {
            input_error(
                csv_path,
                name,
                Some(1),
                "no such column (is this a reductio timeseries.csv?)".into(),
            )
        })
    };
    let time = column(schema::TIME)?;
    let pose: Vec<usize> = schema::POSITION_MM
        .iter()
        .chain(&schema::ROTATION_DEG)
        .map(|c| column(c))
        .collect::<Result<_, _>>()?;
    // The layout from the header (crate::schema): legs leg1, leg2, ... and the muscles with all
    // three muscle columns.
    let layout = schema::Schema::from_header(&header);
    // The actuator efforts: leg forces of a Stewart run, joint torques of a serial-arm run.
    let (effort, label, units): (fn(usize) -> String, &str, &str) = match layout.kind {
        schema::ActuatorColumns::Legs => (schema::leg_force, "leg", "s, m, deg (rotations), N"),
        schema::ActuatorColumns::Joints => (
            schema::joint_torque,
            "joint",
            "s, m, deg (rotations), N m (joint torques), N (muscles)",
        ),
    };
    let legs: Vec<usize> = (0..layout.actuators.max(1))
        .map(|i| column(&effort(i)))
        .collect::<Result<_, _>>()?;
    let muscles: Vec<(String, usize)> = layout
        .muscles
        .iter()
        .map(|m| Ok((m.clone(), column(&schema::muscle_force(m))?)))
        .collect::<Result<_, Error>>()?;
    if let Some((m, i)) = muscles
        .iter()
        .find(|(m, _)| !model.muscles.iter().any(|k| &k.name == m))
    {
        return Err(input_error(
            csv_path,
            &header[*i],
            Some(1),
            format!(
                "muscle {m} is not in the model {}: the run is of another model",
                model.name
            ),
        ));
    }
    let mut mot_rows = Vec::new();
    let mut sto_rows = Vec::new();
    let mut last_time = f64::NEG_INFINITY;
    for record in reader.records() {
        let record = record.map_err(csv_error)?;
        let line = record.position().map_or(0, csv::Position::line);
        let cell = |col: usize| -> Result<f64, Error> {
            let t = record.get(col).unwrap_or("");
            match t.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(input_error(
                    csv_path,
                    &header[col],
                    Some(line),
                    format!("expected a finite number, found {t:?}"),
                )),
            }
        };
        let t = cell(time)?;
        if t < last_time {
            return Err(input_error(
                csv_path,
                schema::TIME,
                Some(line),
                format!("time {t} s is before the previous row's {last_time} s"),
            ));
        }
        if t == last_time {
            continue; // the start of the next action at a boundary (see the module docs)
        }
        last_time = t;
        let p: Vec<f64> = pose.iter().map(|&c| cell(c)).collect::<Result<_, _>>()?;
        mot_rows.push(vec![
            t,
            p[0] / 1e3,
            p[1] / 1e3,
            p[2] / 1e3,
            p[3],
            p[4],
            p[5],
            fractured.knee_angle_rad.to_degrees(),
        ]);
        let mut s = vec![t];
        for &c in legs.iter().chain(muscles.iter().map(|(_, c)| c)) {
            s.push(cell(c)?);
        }
        sto_rows.push(s);
    }
    if mot_rows.is_empty() {
        return Err(input_error(csv_path, "", None, "no data rows".into()));
    }
    let c = &fractured.coordinates;
    let mot_labels: Vec<String> = std::iter::once("time".to_string())
        .chain(c.iter().cloned())
        .chain(std::iter::once(fractured.knee_coordinate.clone()))
        .collect();
    let sto_labels: Vec<String> = std::iter::once("time".to_string())
        .chain((1..=legs.len()).map(|i| format!("{label}{i}")))
        .chain(muscles.iter().map(|(m, _)| m.clone()))
        .collect();
    Ok(Tables {
        rows: mot_rows.len(),
        mot: storage(
            "fracture_motion",
            true,
            "s, m, deg (rotations), N",
            &mot_labels,
            &mot_rows,
        ),
        sto: storage("fracture_forces", false, units, &sto_labels, &sto_rows),
    })
}

/// Runs `reductio export-osim` (see the module documentation). Nothing is written unless every
/// check passes; each file is written atomically.
pub fn export_osim(opts: &ExportOptions) -> Result<ExportReport, Error> {
    let model = crate::config::model::load_model(&opts.model)?;
    let (fractured, model_difference_mm, export_difference_mm) = fractured_model(opts, &model)?;
    let timeseries = opts.run.as_ref().map(|r| r.join("timeseries.csv"));
    let tables = timeseries
        .as_deref()
        .map(|csv| tables(csv, &model, &fractured))
        .transpose()?;
    let mut outputs = vec![(opts.out.join("fractured.osim"), fractured.text.clone())];
    if let Some(t) = &tables {
        outputs.push((opts.out.join("motion.mot"), t.mot.clone()));
        outputs.push((opts.out.join("forces.sto"), t.sto.clone()));
    }
    let paths: Vec<PathBuf> = outputs.iter().map(|(p, _)| p.clone()).collect();
    let mut inputs: Vec<&Path> = vec![&opts.model, &opts.osim];
    if let Some(csv) = &timeseries {
        inputs.push(csv);
    }
    crate::output::refuse_overwrite(&paths, &inputs)?;
    crate::output::ensure_dir(&opts.out)?;
    for (path, text) in &outputs {
        crate::output::write_atomic(path, text.as_bytes())?;
    }
    Ok(ExportReport {
        fractured,
        model_difference_mm,
        export_difference_mm,
        rows: tables.as_ref().map_or(0, |t| t.rows),
        files: paths,
    })
}
