//! `import-osim`: builds a reductio musculoskeletal model (muscles crossing a femoral shaft
//! fracture, with their attachment points in the robot frames) from an OpenSim model file.
//!
//! # What is computed
//!
//! * **Posture.** Every coordinate is 0 (hip flexion/adduction/rotation, ankle, subtalar, ...)
//!   except the knee coordinate, which is set to the locked knee angle. Joint transforms follow
//!   OpenSim's `CustomJoint`: the three rotation axes are applied in order about the successively
//!   rotated axes, the translation functions act along axes of the parent joint frame; splines
//!   are evaluated as SIMM/OpenSim `SimmSpline` (see [`Spline`]). Conditional path points are used
//!   only while their coordinate is within range (inclusive); moving path points are evaluated at
//!   the posture. Coordinates coupled by constraints are not followed (they stay 0).
//! * **Fracture.** A transverse plane `y_femur = const` of the femur frame, placed at a fraction
//!   of the hip-knee (mechanical axis) length from the hip, or at a given `y`. The hip centre is the
//!   origin of the hip joint's child frame, the knee centre that of the knee joint's child frame at
//!   knee angle 0 (full extension), both in the femur frame. Points on the femur with
//!   `y >= plane` and every body reached through the hip (pelvis, trunk, other leg) are on the
//!   proximal fragment; femur points below the plane and every body reached through the knee
//!   (tibia and fibula, the patellar insertions carried as tibia moving points, the foot) are on
//!   the distal fragment.
//! * **Load points (a departure from the paper).** Li et al. (2015) pull each muscle along its
//!   origin-insertion line. Here a crossing muscle acts along the straight path segment that spans
//!   the fracture (its ends lie on different fragments); all the other segments lie on one rigid
//!   fragment each, so their total, `fixed_path_length`, is constant. `fixed_path_length + |span|`
//!   is OpenSim's own musculotendon length for any rigid motion of the distal fragment (for
//!   models without wrap objects; muscles with wrapping are rejected). A path that crosses the
//!   plane more than once cannot be represented by one spanning segment and is an error.
//! * **Frames of the output.** B (robot base, proximal fragment) and A (moving platform, distal
//!   fragment) have their origin at the point of the hip-knee line in the fracture plane, with
//!   `X = +y_femur` (superior, axial), `Y = +z_femur` (lateral for a right leg), `Z = +x_femur`
//!   (anterior). A coincides with B in the reduced pose at the import posture. See
//!   [`FractureFrame`].
//!
//! * **A model already fractured** (by `reductio export-osim`, [`fracture`]): its fracture joint
//!   is recognised (see [`kinematics`]); the femur body is then the proximal fragment, the
//!   joint's child body the distal one, and the plane must be at the joint's level.
//!
//! Units: SI (m, N, rad) in the API; millimetres and degrees in the YAML.

mod export;
pub mod fracture;
mod kinematics;
mod model;
mod names;
pub mod playback;
mod spline;

use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, Vector3};

use kinematics::{Fragment, Posture};
use model::Model;
pub use spline::{Function, Spline};

/// Errors of the OpenSim importer. Every message names the element, muscle or file concerned.
#[derive(Debug, thiserror::Error)]
pub enum OsimError {
    /// The model file does not exist.
    #[error("OpenSim model file not found: {}", path.display())]
    FileNotFound { path: PathBuf },
    /// The model file could not be read (permissions, not UTF-8, ...).
    #[error("cannot read OpenSim model file {}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The file is not well-formed XML.
    #[error("XML parse error in {} at line {line}, column {column}: {message}", path.display())]
    Xml {
        path: PathBuf,
        line: u32,
        column: u32,
        message: String,
    },
    /// A required element is absent.
    #[error("missing element <{element}> in {context}")]
    MissingElement { element: String, context: String },
    /// An element's value cannot be used (not a number, wrong count, non-increasing knots, ...).
    #[error("invalid <{element}> in {context}: {reason}")]
    InvalidValue {
        element: String,
        context: String,
        reason: String,
    },
    /// A joint type, function type, path point type or wrap object the importer does not handle.
    #[error("unsupported {what} <{kind}> in {context}")]
    Unsupported {
        what: &'static str,
        kind: String,
        context: String,
    },
    /// A path point is on a body that is not connected to the femur by joints.
    #[error("body {body} ({context}) is not connected to the femur through the joint tree")]
    UnknownBody { body: String, context: String },
    /// A muscle path crosses the fracture plane more than once.
    #[error(
        "muscle {muscle} crosses the fracture {crossings} times; it cannot be represented by one \
         spanning segment (leave it out of the selection or move the fracture level)"
    )]
    CrossesMoreThanOnce { muscle: String, crossings: usize },
    /// A selected muscle is not in the model.
    #[error("muscle {name} in the selection is not in the model")]
    UnknownMuscle { name: String },
    /// A selected muscle does not cross the fracture.
    #[error("muscle {name} in the selection does not cross the fracture")]
    NotCrossing { name: String },
    /// An import option is out of range.
    #[error("invalid import option: {0}")]
    InvalidOption(String),
    /// A muscle whose values the reductio model cannot hold (missing or duplicate name,
    /// non-finite or out-of-range parameters), named with its element and line.
    #[error("muscle {muscle} (<{element}> at line {line}): {reason}")]
    InvalidMuscle {
        muscle: String,
        element: String,
        line: u32,
        reason: String,
    },
    /// No muscle to write.
    #[error("no muscle to import: {0}")]
    NoMuscles(String),
    /// A wrap object of a selected muscle cannot be used (bad radius, quadrant, range, type, or a
    /// body on neither fragment).
    #[error("{}: muscle {muscle}, wrap object {object}: {reason}", file.display())]
    Wrap {
        file: PathBuf,
        muscle: String,
        object: String,
        reason: String,
    },
}

impl OsimError {
    /// Whether the message already names the model file (the command line adds it otherwise).
    pub fn names_file(&self) -> bool {
        matches!(
            self,
            Self::FileNotFound { .. } | Self::Io { .. } | Self::Xml { .. }
        )
    }

    /// Replaces the context of an `InvalidValue` error by a more precise one.
    fn within(self, context: &str) -> Self {
        match self {
            Self::InvalidValue {
                element, reason, ..
            } => Self::InvalidValue {
                element,
                context: context.into(),
                reason,
            },
            other => other,
        }
    }
}

/// Where the transverse fracture plane is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FractureLevel {
    /// Fraction of the hip-knee length from the hip, strictly between 0 and 1.
    Fraction(f64),
    /// `y` of the plane in the femur frame, metres (negative: below the hip centre).
    YFemur(f64),
}

/// Options of [`import_osim`].
#[derive(Debug, Clone, PartialEq)]
pub struct ImportOptions {
    /// Body holding the fracture (default `femur_r`).
    pub femur_body: String,
    /// Fracture level (default `Fraction(0.63)`: y = -0.249 m in gait2392, lower middle third).
    pub fracture: FractureLevel,
    /// Locked knee angle in radians, OpenSim sign convention (gait2392: flexion negative);
    /// default 0 (full extension).
    pub knee_angle_rad: f64,
    /// Muscles to import; `None` = every muscle that crosses the fracture.
    pub muscles: Option<Vec<String>>,
    /// `name` of the reductio model written to the YAML.
    pub model_name: String,
}

impl Default for ImportOptions {
    fn default() -> Self {
        Self {
            femur_body: "femur_r".into(),
            fracture: FractureLevel::Fraction(0.63),
            knee_angle_rad: 0.0,
            muscles: None,
            model_name: "femur-shaft-fracture".into(),
        }
    }
}

/// The B/A frames at the fracture: `p_B = R (p_femur - origin)` with `R` mapping
/// `(x, y, z)_femur` to `(y, z, x)`, so `X_B = +y_femur`, `Y_B = +z_femur`, `Z_B = +x_femur`.
/// Distal points use the same map into A (A = B at the import posture).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FractureFrame {
    /// Origin: the point of the hip-knee line in the fracture plane, femur frame, m.
    pub origin_femur_m: Vector3<f64>,
}

impl FractureFrame {
    /// Rotation from femur axes to B (or A) axes.
    pub fn rotation() -> Matrix3<f64> {
        Matrix3::new(0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0)
    }

    /// A femur-frame point (m) in B (proximal) or A (distal) coordinates (m).
    pub fn from_femur(&self, p_femur: &Vector3<f64>) -> Vector3<f64> {
        Self::rotation() * (p_femur - self.origin_femur_m)
    }

    /// Inverse of [`FractureFrame::from_femur`].
    pub fn to_femur(&self, p: &Vector3<f64>) -> Vector3<f64> {
        Self::rotation().transpose() * p + self.origin_femur_m
    }
}

/// One imported muscle, SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportedMuscle {
    /// OpenSim name, e.g. `bifemsh_r`.
    pub name: String,
    /// Anatomical name from the built-in gait2392 table, if known.
    pub full_name: Option<&'static str>,
    /// OpenSim element type, e.g. `Thelen2003Muscle`.
    pub element: String,
    /// F0, N.
    pub max_isometric_force_n: f64,
    /// L0, m.
    pub optimal_fibre_length_m: f64,
    /// Lts, m.
    pub tendon_slack_length_m: f64,
    /// alpha0, rad.
    pub pennation_angle_rad: f64,
    /// Proximal end of the spanning segment, in B, m.
    pub proximal_b_m: Vector3<f64>,
    /// Distal end of the spanning segment, in A, m.
    pub distal_a_m: Vector3<f64>,
    /// Length of all the other path segments, m.
    pub fixed_path_length_m: f64,
    /// Names of the spanning segment's path points, in path order.
    pub span_points: (String, String),
    /// Number of active path points at the import posture.
    pub active_points: usize,
    /// Line of the muscle's element in the .osim file.
    pub line: u32,
    /// For a muscle with a wrap object: the whole active path and the cylinder, in B and A.
    pub wrapping: Option<ImportedWrapping>,
}

/// A wrapped muscle's active path (at the import posture) and its wrap cylinder, in B and A.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportedWrapping {
    /// Active path points in order: name, fragment, location in B (proximal) or A (distal), m.
    pub points: Vec<(String, crate::mechanics::wrap::Fragment, Vector3<f64>)>,
    /// The cylinder; `range` holds 0-based indices into `points`.
    pub cylinder: crate::mechanics::wrap::WrapCylinder,
    /// The body carrying it in the .osim.
    pub body: String,
    /// The .osim `translation` (m) and `xyz_body_rotation` (rad) in that body.
    pub translation_body_m: Vector3<f64>,
    pub xyz_body_rotation_rad: Vector3<f64>,
    /// The .osim `range` of the PathWrap.
    pub osim_range: [i64; 2],
}

impl ImportedWrapping {
    /// The mechanics-layer path.
    pub fn path(&self) -> crate::mechanics::muscle_path::MusclePath {
        let points = self
            .points
            .iter()
            .map(
                |(_, fragment, location)| crate::mechanics::muscle_path::PathPoint {
                    fragment: *fragment,
                    location: *location,
                },
            )
            .collect();
        crate::mechanics::muscle_path::MusclePath::new(points, Some(self.cylinder.clone()), 0.0)
            .unwrap_or_else(|e| unreachable!("checked on import: {e}"))
    }
}

impl ImportedMuscle {
    /// The mechanics-layer path: the spanning segment plus the fixed length, or the wrapped path.
    pub fn path(&self) -> crate::mechanics::muscle_path::MusclePath {
        match &self.wrapping {
            Some(w) => w.path(),
            None => crate::mechanics::muscle_path::MusclePath::straight(
                self.proximal_b_m,
                self.distal_a_m,
                self.fixed_path_length_m,
            ),
        }
    }

    /// Musculotendon path length at the reduced pose, m (`fixed + |span|`, or the wrapped path).
    pub fn path_length_m(&self) -> f64 {
        match &self.wrapping {
            Some(w) => w
                .path()
                .evaluate(
                    &crate::mechanics::pose::Pose::identity(),
                    &crate::mechanics::pose::Twist::zero(),
                )
                .map_or(f64::NAN, |s| s.length),
            None => self.fixed_path_length_m + (self.distal_a_m - self.proximal_b_m).norm(),
        }
    }
}

/// Result of [`import_osim`]: the muscles and everything the YAML records about their origin.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportedModel {
    /// reductio model name.
    pub name: String,
    /// The `.osim` file name (without directories).
    pub file_name: String,
    /// OpenSim `Model` name attribute.
    pub osim_model_name: String,
    /// The model's `credits` text (authors, licence), if present.
    pub credits: Option<String>,
    pub femur_body: String,
    /// Coordinate set to the knee angle.
    pub knee_coordinate: String,
    pub knee_angle_rad: f64,
    /// Hip and knee centres in the femur frame, m.
    pub hip_centre_femur_m: Vector3<f64>,
    pub knee_centre_femur_m: Vector3<f64>,
    /// Fracture level as a fraction of the hip-knee length and as y in the femur frame (m).
    pub level_fraction: f64,
    pub level_y_femur_m: f64,
    pub frame: FractureFrame,
    /// Selected muscles, in selection order (model order by default).
    pub muscles: Vec<ImportedMuscle>,
    /// Muscles that cross the fracture but were not selected.
    pub crossing_not_selected: Vec<String>,
}

impl ImportedModel {
    /// The model's YAML ([`ImportedModel::to_yaml`]) after it has passed the same checks as a
    /// hand-written model file (read back by the model loader). A value that fails them (an F0
    /// that rounds to 0, a negative slack length, a coordinate that overflows, a name with a
    /// comma) is refused, naming the muscle's .osim element and line.
    pub fn to_checked_yaml(&self, command_line: &str) -> Result<String, OsimError> {
        if self.muscles.is_empty() {
            return Err(OsimError::NoMuscles(format!(
                "none selected of the muscles that cross the fracture plane y_{} = {} mm \
                 (crossing: {})",
                self.femur_body,
                crate::config::num(self.level_y_femur_m * 1e3),
                if self.crossing_not_selected.is_empty() {
                    "none".to_string()
                } else {
                    self.crossing_not_selected.join(", ")
                }
            )));
        }
        let yaml = self.to_yaml(command_line);
        let as_file = Path::new(&self.name);
        let checked = crate::config::parse_yaml(as_file, &yaml)
            .and_then(|file| crate::config::model::resolve_model(as_file, file));
        match checked {
            Ok(_) => Ok(yaml),
            Err(e) => {
                let index = e
                    .field
                    .strip_prefix("muscles[")
                    .and_then(|r| r.split(']').next())
                    .and_then(|i| i.parse::<usize>().ok());
                let field = e
                    .field
                    .split_once("].")
                    .map_or(e.field.as_str(), |(_, f)| f);
                match index.and_then(|i| self.muscles.get(i)) {
                    Some(m) => Err(OsimError::InvalidMuscle {
                        muscle: m.name.clone(),
                        element: m.element.clone(),
                        line: m.line,
                        reason: format!(
                            "it would be written as {field} that a reductio model refuses: {}",
                            e.message
                        ),
                    }),
                    None => Err(OsimError::InvalidOption(format!(
                        "the imported model fails the model checks: {}{}{}",
                        e.field,
                        if e.field.is_empty() { "" } else { ": " },
                        e.message
                    ))),
                }
            }
        }
    }

    /// Hip-knee (mechanical axis) length, m.
    pub fn hip_knee_length_m(&self) -> f64 {
        (self.knee_centre_femur_m - self.hip_centre_femur_m).norm()
    }
}

/// A muscle's active path at the import posture, classified by fragment.
struct ActivePath {
    /// 0-based indices of the active points in the muscle's `PathPointSet`.
    indices: Vec<usize>,
    names: Vec<String>,
    femur: Vec<Vector3<f64>>,
    sides: Vec<Fragment>,
}

impl ActivePath {
    /// Indices `i` where segment `i -> i + 1` changes fragment.
    fn spans(&self) -> Vec<usize> {
        (0..self.sides.len().saturating_sub(1))
            .filter(|&i| self.sides[i] != self.sides[i + 1])
            .collect()
    }
}

fn active_path(
    muscle: &model::Muscle,
    posture: &Posture,
    plane_y: f64,
) -> Result<ActivePath, OsimError> {
    let q = |c: &str| posture.coordinate(c);
    let mut path = ActivePath {
        indices: Vec::new(),
        names: Vec::new(),
        femur: Vec::new(),
        sides: Vec::new(),
    };
    for (index, point) in muscle.points.iter().enumerate() {
        let Some(local) = point.active_location(&q) else {
            continue;
        };
        path.indices.push(index);
        let context = format!("path point {} of muscle {}", point.name, muscle.name);
        let p = posture.point_in_femur(&point.body, &local, &context)?;
        let side = match posture.fragment(&point.body) {
            Some(side) => side,
            // In a fractured model the femur body is the proximal fragment.
            None if p.y >= plane_y || posture.fracture_joint.is_some() => Fragment::Proximal,
            None => Fragment::Distal,
        };
        path.names.push(point.name.clone());
        path.femur.push(p);
        path.sides.push(side);
    }
    Ok(path)
}

fn to_mechanics(side: Fragment) -> crate::mechanics::wrap::Fragment {
    match side {
        Fragment::Proximal => crate::mechanics::wrap::Fragment::Proximal,
        Fragment::Distal => crate::mechanics::wrap::Fragment::Distal,
    }
}

/// The wrap cylinder of a selected muscle, in B or A, with the whole active path (see
/// [`crate::mechanics::wrap`] for OpenSim's semantics). `None` for a muscle without wrap
/// objects. Only `WrapCylinder` is implemented; `WrapSphere`, `WrapEllipsoid`, `WrapTorus` (and
/// any other type) are rejected naming the muscle and the object, as is a second wrap object on
/// one path.
fn wrapping(
    file: &Path,
    model: &Model,
    muscle: &model::Muscle,
    path: &ActivePath,
    posture: &Posture,
    frame: &FractureFrame,
) -> Result<Option<ImportedWrapping>, OsimError> {
    let Some(first) = muscle.wraps.first() else {
        return Ok(None);
    };
    let err = |object: &str, reason: String| OsimError::Wrap {
        file: file.to_path_buf(),
        muscle: muscle.name.clone(),
        object: object.to_string(),
        reason,
    };
    if let Some(second) = muscle.wraps.get(1) {
        return Err(err(
            &second.object,
            format!(
                "more than one wrap object on one path ({} wrap objects) is not supported",
                muscle.wraps.len()
            ),
        ));
    }
    let object = first.object.as_str();
    let w = model
        .wrap_objects
        .iter()
        .find(|w| w.name == object)
        .ok_or_else(|| err(object, "no wrap object of that name on any body".into()))?;
    if w.kind != "WrapCylinder" {
        return Err(err(
            object,
            format!(
                "wrap object type <{}> is not supported (only WrapCylinder is implemented; WrapSphere, WrapEllipsoid and WrapTorus are rejected)",
                w.kind
            ),
        ));
    }
    let dimension = |what: &str, v: Option<f64>| match v {
        Some(x) if x.is_finite() && x > 0.0 => Ok(x),
        Some(x) => Err(err(object, format!("{what} must be > 0, got {x} m"))),
        None => Err(err(object, format!("missing <{what}>"))),
    };
    let radius = dimension("radius", w.radius)?;
    let length = dimension("length", w.length)?;
    let quadrant =
        crate::mechanics::wrap::Quadrant::parse(&w.quadrant).map_err(|m| err(object, m))?;
    // Range: 1-based PathPointSet indices, < 1 for the first / last point (OpenSim).
    let n = muscle.points.len() as i64;
    let [a, b] = first.range;
    let start = if a < 1 { 0 } else { a - 1 };
    let end = if b < 1 { n - 1 } else { b - 1 };
    if start >= n || end >= n || start > end {
        return Err(err(
            object,
            format!("range {a} {b} is outside the path of {n} path points"),
        ));
    }
    // The active points OpenSim scans: the first active at or after `start`, the last at or
    // before `end`.
    let inside: Vec<usize> = (0..path.indices.len())
        .filter(|&k| (start..=end).contains(&(path.indices[k] as i64)))
        .collect();
    let (Some(&lo), Some(&hi)) = (inside.first(), inside.last()) else {
        return Err(err(
            object,
            format!("range {a} {b} holds no active path point"),
        ));
    };
    if hi == lo {
        return Err(err(
            object,
            format!("range {a} {b} holds one active path point: no segment to wrap"),
        ));
    }
    let context = format!("wrap object {object} of muscle {}", muscle.name);
    let body_pose = posture
        .body_in_femur(&w.body, &context)
        .map_err(|e| match e {
            OsimError::UnknownBody { body, .. } => err(
                object,
                format!("its body {body} is on neither fragment (not connected to the femur)"),
            ),
            other => other,
        })?;
    let centre_femur = (body_pose * nalgebra::Point3::from(w.translation)).coords;
    let side = match posture.fragment(&w.body) {
        Some(side) => side,
        None if centre_femur.y >= frame.origin_femur_m.y || posture.fracture_joint.is_some() => {
            Fragment::Proximal
        }
        None => Fragment::Distal,
    };
    let axes_femur = (body_pose.rotation * w.rotation())
        .to_rotation_matrix()
        .into_inner();
    let cylinder = crate::mechanics::wrap::WrapCylinder {
        name: w.name.clone(),
        fragment: to_mechanics(side),
        centre: frame.from_femur(&centre_femur),
        axes: FractureFrame::rotation() * axes_femur,
        radius,
        length,
        quadrant,
        active: w.active,
        range: (lo, hi),
    };
    let points = (0..path.femur.len())
        .map(|k| {
            (
                path.names[k].clone(),
                to_mechanics(path.sides[k]),
                frame.from_femur(&path.femur[k]),
            )
        })
        .collect();
    Ok(Some(ImportedWrapping {
        points,
        cylinder,
        body: w.body.clone(),
        translation_body_m: w.translation,
        xyz_body_rotation_rad: w.xyz_body_rotation,
        osim_range: first.range,
    }))
}

/// The text of a .osim file (at most [`crate::files::MAX_INPUT_BYTES`], UTF-8).
pub(crate) fn read_text(path: &Path) -> Result<String, OsimError> {
    let bytes = crate::files::read_input(path, crate::files::MAX_INPUT_BYTES).map_err(|why| {
        if why == "not found" {
            OsimError::FileNotFound {
                path: path.to_path_buf(),
            }
        } else {
            OsimError::Io {
                path: path.to_path_buf(),
                source: std::io::Error::other(why),
            }
        }
    })?;
    String::from_utf8(bytes).map_err(|e| OsimError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(format!(
            "not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        )),
    })
}

/// The parsed XML of a .osim text; errors name `path`.
pub(crate) fn parse_document<'t>(
    path: &Path,
    text: &'t str,
) -> Result<roxmltree::Document<'t>, OsimError> {
    roxmltree::Document::parse(text).map_err(|e| OsimError::Xml {
        path: path.to_path_buf(),
        line: e.pos().row,
        column: e.pos().col,
        message: e.to_string(),
    })
}

/// Every value of an imported muscle, in the units it is written in, must be finite (a
/// `<location>` of 1e308 overflows when moved to the fracture frame or converted to mm).
fn check_finite(m: &ImportedMuscle) -> Result<(), OsimError> {
    let values = [
        ("max_isometric_force_n", m.max_isometric_force_n),
        ("optimal_fibre_length_mm", m.optimal_fibre_length_m * 1e3),
        ("tendon_slack_length_mm", m.tendon_slack_length_m * 1e3),
        ("pennation_angle_deg", m.pennation_angle_rad.to_degrees()),
        ("fixed_path_length_mm", m.fixed_path_length_m * 1e3),
    ];
    let points = [("proximal_mm", m.proximal_b_m), ("distal_mm", m.distal_a_m)];
    let bad = values
        .iter()
        .find(|(_, v)| !v.is_finite())
        .map(|(f, _)| *f)
        .or_else(|| {
            points
                .iter()
                .find(|(_, p)| !(p * 1e3).iter().all(|x| x.is_finite()))
                .map(|(f, _)| *f)
        });
    match bad {
        None => Ok(()),
        Some(field) => Err(OsimError::InvalidMuscle {
            muscle: m.name.clone(),
            element: m.element.clone(),
            line: m.line,
            reason: format!(
                "{field} is not a finite number after the import (a value in the file overflows)"
            ),
        }),
    }
}

/// How far (m) the requested plane may be from the fracture joint of an already fractured model.
const FRACTURE_LEVEL_TOLERANCE_M: f64 = 1e-6;

/// Imports the muscles that cross the fracture from an OpenSim 4 model file.
///
/// See the module documentation for the posture, the fragments, the frames and the spanning
/// segment rule. Errors name the file, element or muscle concerned; no input makes it panic.
pub fn import_osim(path: &Path, opts: &ImportOptions) -> Result<ImportedModel, OsimError> {
    import_text(path, &read_text(path)?, opts)
}

/// [`import_osim`] of a .osim text already in memory (`path` names it in messages and in the
/// model's provenance).
pub(crate) fn import_text(
    path: &Path,
    text: &str,
    opts: &ImportOptions,
) -> Result<ImportedModel, OsimError> {
    if !opts.knee_angle_rad.is_finite() {
        return Err(OsimError::InvalidOption("knee angle is not finite".into()));
    }
    if opts.model_name.trim().is_empty() {
        return Err(OsimError::InvalidOption("empty model name".into()));
    }
    let model = Model::from_document(&parse_document(path, text)?)?;
    let posture = Posture::new(&model, &opts.femur_body, opts.knee_angle_rad)?;
    if let Some((name, [lo, hi], line)) = model
        .coordinate_ranges
        .iter()
        .find(|(n, _, _)| n == posture.knee_coordinate())
    {
        if !(*lo..=*hi).contains(&opts.knee_angle_rad) {
            // The file's range is in rad; in degrees it is shown to 1e-6 deg, so that
            // -2.0944 rad reads -120 deg rather than -119.99999986287999.
            let deg = |x: f64| crate::config::num((x.to_degrees() * 1e6).round() / 1e6);
            return Err(OsimError::InvalidOption(format!(
                "knee angle {} deg is outside the range [{}, {}] deg ([{}, {}] rad in the file) \
                 of coordinate {name} (line {line}); its splines would be extrapolated",
                crate::config::num(opts.knee_angle_rad.to_degrees()),
                deg(*lo),
                deg(*hi),
                crate::config::num(*lo),
                crate::config::num(*hi),
            )));
        }
    }
    let (hip, knee) = (posture.hip_centre, posture.knee_centre);
    let axial = knee.y - hip.y;
    if axial >= 0.0 || !axial.is_finite() {
        return Err(OsimError::InvalidOption(format!(
            "the knee centre ({:.6} m) is not below the hip centre ({:.6} m) along y of {}",
            knee.y, hip.y, opts.femur_body
        )));
    }
    let level_fraction = match opts.fracture {
        FractureLevel::Fraction(f) => f,
        FractureLevel::YFemur(y) => (y - hip.y) / axial,
    };
    if !(level_fraction > 0.0 && level_fraction < 1.0) {
        let level = match opts.fracture {
            FractureLevel::Fraction(f) => format!("--fracture-fraction {}", crate::config::num(f)),
            FractureLevel::YFemur(y) => {
                format!("--fracture-y-mm {}", crate::config::num(y * 1e3))
            }
        };
        return Err(OsimError::InvalidOption(format!(
            "fracture level {level} is not strictly between the hip (y = {} mm) and the knee \
             (y = {} mm), fraction 0 to 1 of the hip-knee length",
            crate::config::num(hip.y * 1e3),
            crate::config::num(knee.y * 1e3)
        )));
    }
    let origin = hip + (knee - hip) * level_fraction;
    let plane_y = origin.y;
    if let Some((joint, site)) = &posture.fracture_joint {
        // The fracture is already in the model: the plane must be where its joint is.
        if (site.y - plane_y).abs() > FRACTURE_LEVEL_TOLERANCE_M {
            return Err(OsimError::InvalidOption(format!(
                "the model is already fractured (joint {joint}, parent frame at y_{} = {} mm); \
                 import it at that level (--fracture-y-mm {}), not at y = {} mm",
                opts.femur_body,
                crate::config::num(site.y * 1e3),
                crate::config::num(site.y * 1e3),
                crate::config::num(plane_y * 1e3),
            )));
        }
    }
    let frame = FractureFrame {
        origin_femur_m: origin,
    };

    let mut analysed = Vec::with_capacity(model.muscles.len());
    for m in &model.muscles {
        let path = active_path(m, &posture, plane_y)?;
        let spans = path.spans();
        analysed.push((m, path, spans));
    }
    let crossing: Vec<&str> = analysed
        .iter()
        .filter(|(_, _, s)| !s.is_empty())
        .map(|(m, _, _)| m.name.as_str())
        .collect();
    let selected: Vec<String> = match &opts.muscles {
        None => crossing.iter().map(|s| s.to_string()).collect(),
        Some(list) => {
            for (i, name) in list.iter().enumerate() {
                if list[..i].contains(name) {
                    return Err(OsimError::InvalidOption(format!(
                        "muscle {name} is selected twice"
                    )));
                }
            }
            list.clone()
        }
    };
    let file = path;
    let mut muscles = Vec::with_capacity(selected.len());
    for name in &selected {
        let (m, path, spans) = analysed
            .iter()
            .find(|(m, _, _)| &m.name == name)
            .ok_or_else(|| OsimError::UnknownMuscle { name: name.clone() })?;
        let &[span] = spans.as_slice() else {
            return Err(if spans.is_empty() {
                OsimError::NotCrossing { name: name.clone() }
            } else {
                OsimError::CrossesMoreThanOnce {
                    muscle: name.clone(),
                    crossings: spans.len(),
                }
            });
        };
        let wrapping = wrapping(file, &model, m, path, &posture, &frame)?;
        let fixed: f64 = (0..path.femur.len() - 1)
            .filter(|&i| i != span)
            .map(|i| (path.femur[i + 1] - path.femur[i]).norm())
            .sum();
        let (a, b) = (span, span + 1);
        let (prox, dist) = if path.sides[a] == Fragment::Proximal {
            (a, b)
        } else {
            (b, a)
        };
        if name.trim().is_empty() {
            return Err(OsimError::InvalidMuscle {
                muscle: format!("{name:?}"),
                element: m.kind.clone(),
                line: m.line,
                reason: "the element has no name attribute (a reductio muscle needs a name)".into(),
            });
        }
        if let Some(other) = model
            .muscles
            .iter()
            .find(|o| o.name == m.name && !std::ptr::eq(*o, &**m))
        {
            return Err(OsimError::InvalidMuscle {
                muscle: name.clone(),
                element: m.kind.clone(),
                line: m.line,
                reason: format!(
                    "the name is used twice (also at line {}); muscle names must be unique",
                    other.line
                ),
            });
        }
        muscles.push(ImportedMuscle {
            line: m.line,
            name: name.clone(),
            full_name: names::full_name(name),
            element: m.kind.clone(),
            max_isometric_force_n: m.max_isometric_force,
            optimal_fibre_length_m: m.optimal_fiber_length,
            tendon_slack_length_m: m.tendon_slack_length,
            pennation_angle_rad: m.pennation_angle_at_optimal,
            proximal_b_m: frame.from_femur(&path.femur[prox]),
            distal_a_m: frame.from_femur(&path.femur[dist]),
            fixed_path_length_m: fixed,
            span_points: (path.names[a].clone(), path.names[b].clone()),
            active_points: path.femur.len(),
            wrapping,
        });
    }
    for m in &muscles {
        check_finite(m)?;
    }
    let crossing_not_selected = crossing
        .iter()
        .filter(|c| !selected.iter().any(|s| s == *c))
        .map(|s| s.to_string())
        .collect();
    Ok(ImportedModel {
        name: opts.model_name.clone(),
        file_name: path.file_name().map_or_else(
            || path.display().to_string(),
            |f| f.to_string_lossy().into_owned(),
        ),
        osim_model_name: model.name.clone(),
        credits: model.credits.clone(),
        femur_body: opts.femur_body.clone(),
        knee_coordinate: posture.knee_coordinate().to_string(),
        knee_angle_rad: opts.knee_angle_rad,
        hip_centre_femur_m: hip,
        knee_centre_femur_m: knee,
        level_fraction,
        level_y_femur_m: plane_y,
        frame,
        muscles,
        crossing_not_selected,
    })
}
