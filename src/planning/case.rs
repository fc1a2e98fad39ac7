//! The fracture case file: a displaced start pose, the fragment-end geometry, the goal, the
//! constraints and the weighted objectives of a reduction-path plan.
//!
//! ```yaml
//! name: oblique-20-10
//! description: "..."
//! source: "..."
//! robot: ../../models/hexapod-default.yaml            # relative to this file
//! model: ../../models/femur-lower-middle-8b-calibrated.yaml
//! gravity_m_s2: [0, 0, -9.81]
//! displacement:              # start pose of the distal fragment, from the reduced pose
//!   shortening_mm: 20        # overlap along the bone axis (+X, proximally)
//!   translation_mm: 10       # perpendicular to the axis, towards translation_direction_deg
//!   translation_direction_deg: 180   # in the YZ plane, from +Y towards +Z
//!   angulation_deg: 10       # about an axis in the YZ plane through the fracture centre
//!   angulation_axis_deg: 90
//!   rotation_deg: 15         # about the bone axis (+X), through the fracture centre
//! fragments:
//!   shaft_radius_mm: 13.5    # adult femoral shaft about 25-30 mm across
//!   end_length_mm: 60
//!   fracture: {oblique: {angle_deg: 60, direction_deg: 0}}   # or: transverse
//! goal: {gap_mm: 2}          # the reduced pose, distracted by the gap
//! constraints:
//!   clearance_mm: 1
//!   max_muscle_force_n: 600  # optional; default each muscle's own F0
//!   max_traction_n: 250.7    # default: Maeda et al.
//!   max_speed_mm_s: 5
//!   max_speed_deg_s: 8
//!   max_accel_mm_s2: 10
//!   max_accel_deg_s2: 16
//! objectives: {peak_muscle_force_per_n: 1, peak_rod_force_per_n: 0.1, path_length_per_mm: 0.5, duration_per_s: 0.2}
//! ```
//!
//! The start pose: `R₀ = Rot(a, α) Rot(X, ρ)` with `a = (0, cos ψ, sin ψ)`, and the fracture
//! centre (A's origin, the pivot of every planned rotation) at `(s, t cos τ, t sin τ)`. The goal
//! is `R = I` with A's origin at `(-gap, 0, 0)`: the fragments aligned, `gap` apart along the axis.

use super::geometry::FractureGeometry;
use crate::config::model::{load_model, Model};
use crate::config::robot::{load_robot, Robot};
use crate::config::{read_yaml, relative_to, Checker};
use crate::error::InputError;
use crate::mechanics::pose::Pose;
use nalgebra::{UnitQuaternion, Vector3};
use serde::Deserialize;
use serde_saphyr::Spanned;
use std::path::{Path, PathBuf};

/// Maeda et al. (FRAC-Robo): healthy volunteers tolerated a mean maximum traction of 250.7 N
/// (`../shared/reference/literature.md`).
pub const MAEDA_TRACTION_N: f64 = 250.7;
/// Table 1 of Li et al. 2015: translation speed 5 mm/s.
pub const TABLE1_SPEED_MM_S: f64 = 5.0;
/// Table 1 of Li et al. 2015: rotation speed 8 deg/s.
pub const TABLE1_SPEED_DEG_S: f64 = 8.0;
/// The shipped experiments' 0.5 s acceleration ramps at the Table 1 speeds: 10 mm/s².
pub const DEFAULT_ACCEL_MM_S2: f64 = 10.0;
/// The same for rotations: 16 deg/s².
pub const DEFAULT_ACCEL_DEG_S2: f64 = 16.0;
/// The planners' default clearance margin (mm). Between two samples whose clearances exceed
/// the limit by `m`, the Lipschitz bound of
/// [`super::geometry::FractureGeometry::segment_clearance`] proves the limit once the pieces
/// are no more than `δ <= 2m` long, so a path held `m` above the limit at its samples costs
/// about `δ / 2m` distance queries per sample step (δ about 1.6 mm for a 1 mm step of pure
/// rotation about a transverse axis with 80 mm ends, 0.27 mm about the bone axis) instead of
/// bisecting to full depth. 0.3 mm cut the optimiser's time on the benchmark cases more than
/// 0.1 mm did (README, "Planning").
pub const DEFAULT_CLEARANCE_MARGIN_MM: f64 = 0.3;

/// The case file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseFile {
    /// Case name.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Where the displacement comes from.
    #[serde(default)]
    pub source: String,
    /// Robot file, relative to this file.
    pub robot: Spanned<String>,
    /// Musculoskeletal model file, relative to this file.
    pub model: Spanned<String>,
    /// Gravity in B (m/s²).
    pub gravity_m_s2: Spanned<[f64; 3]>,
    /// The displaced start pose.
    pub displacement: Spanned<DisplacementSpec>,
    /// Fragment-end geometry.
    pub fragments: FragmentsSpec,
    /// The goal.
    pub goal: Spanned<GoalSpec>,
    /// Constraints.
    #[serde(default)]
    pub constraints: Option<Spanned<ConstraintsSpec>>,
    /// Objective weights.
    #[serde(default)]
    pub objectives: Option<ObjectivesSpec>,
    /// Planner settings.
    #[serde(default)]
    pub planner: Option<PlannerSpec>,
}

/// The displacement as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DisplacementSpec {
    /// Axial overlap (mm), >= 0.
    #[serde(default)]
    pub shortening_mm: Option<Spanned<f64>>,
    /// Transverse translation (mm), >= 0.
    #[serde(default)]
    pub translation_mm: Option<Spanned<f64>>,
    /// Its direction in the YZ plane (deg from +Y towards +Z).
    #[serde(default)]
    pub translation_direction_deg: Option<Spanned<f64>>,
    /// Angulation (deg), in [0, 90).
    #[serde(default)]
    pub angulation_deg: Option<Spanned<f64>>,
    /// The angulation axis in the YZ plane (deg from +Y towards +Z).
    #[serde(default)]
    pub angulation_axis_deg: Option<Spanned<f64>>,
    /// Rotation about the bone axis (deg), in (-180, 180).
    #[serde(default)]
    pub rotation_deg: Option<Spanned<f64>>,
}

/// Fragment geometry as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FragmentsSpec {
    /// Shaft radius (mm), > 0.
    pub shaft_radius_mm: Spanned<f64>,
    /// Modelled length of each end (mm), > the radius times tan(obliquity).
    pub end_length_mm: Spanned<f64>,
    /// Fracture surface.
    pub fracture: Spanned<FractureSpec>,
    /// Sides of the polygon that approximates the circle (default 64, at least 8).
    #[serde(default)]
    pub polygon_sides: Option<Spanned<usize>>,
}

/// The fracture surface as written.
#[derive(Debug, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub enum FractureSpec {
    /// Perpendicular to the axis.
    Transverse,
    /// A plane tilted by `angle_deg` from the transverse plane.
    Oblique {
        /// Obliquity (deg), in (0, 80].
        angle_deg: Spanned<f64>,
        /// Direction of the tilt in the YZ plane (deg from +Y towards +Z).
        #[serde(default)]
        direction_deg: Option<Spanned<f64>>,
    },
}

/// The goal as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalSpec {
    /// Axial gap between the fragment ends at the goal (mm), >= 0.
    pub gap_mm: Spanned<f64>,
}

/// Constraints as written (every field optional, with cited defaults).
#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ConstraintsSpec {
    /// Least distance between the fragment ends (mm), >= 0.
    #[serde(default)]
    pub clearance_mm: Option<Spanned<f64>>,
    /// Per-muscle force limit (N); default each muscle's maximum isometric force F0.
    #[serde(default)]
    pub max_muscle_force_n: Option<Spanned<f64>>,
    /// Limit of the resultant muscle force on the fragment (N); default 250.7 N (Maeda et al.).
    #[serde(default)]
    pub max_traction_n: Option<Spanned<f64>>,
    /// Speed of the fracture centre (mm/s); default 5 (Table 1).
    #[serde(default)]
    pub max_speed_mm_s: Option<Spanned<f64>>,
    /// Angular speed (deg/s); default 8 (Table 1).
    #[serde(default)]
    pub max_speed_deg_s: Option<Spanned<f64>>,
    /// Acceleration of the fracture centre (mm/s²); default 10.
    #[serde(default)]
    pub max_accel_mm_s2: Option<Spanned<f64>>,
    /// Angular acceleration (deg/s²); default 16.
    #[serde(default)]
    pub max_accel_deg_s2: Option<Spanned<f64>>,
}

/// Objective weights as written (all >= 0, at least one > 0).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectivesSpec {
    /// Weight of the peak muscle force (1/N).
    #[serde(default)]
    pub peak_muscle_force_per_n: Option<Spanned<f64>>,
    /// Weight of the peak rod (leg) force (1/N).
    #[serde(default)]
    pub peak_rod_force_per_n: Option<Spanned<f64>>,
    /// Weight of the path length (1/mm).
    #[serde(default)]
    pub path_length_per_mm: Option<Spanned<f64>>,
    /// Weight of the duration (1/s).
    #[serde(default)]
    pub duration_per_s: Option<Spanned<f64>>,
}

/// Planner settings as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlannerSpec {
    /// Path length of a rotation (mm per rad) in the path-length metric; default 50.
    #[serde(default)]
    pub rotation_length_mm_per_rad: Option<Spanned<f64>>,
    /// Spacing of the evaluation samples along a path (mm of path length); default 1.
    #[serde(default)]
    pub sample_step_mm: Option<Spanned<f64>>,
    /// A* lattice step in translation (mm); default 3.
    #[serde(default)]
    pub lattice_step_mm: Option<Spanned<f64>>,
    /// A* lattice step in rotation (deg); default 5.
    #[serde(default)]
    pub lattice_step_deg: Option<Spanned<f64>>,
    /// A* node budget; default 200000.
    #[serde(default)]
    pub max_expansions: Option<Spanned<usize>>,
    /// Optimiser: intermediate via poses; default 3.
    #[serde(default)]
    pub via_poses: Option<Spanned<usize>>,
    /// Optimiser: Nelder-Mead iterations; default 3000.
    #[serde(default)]
    pub max_iterations: Option<Spanned<u64>>,
    /// Planning margin on the clearance (mm), >= 0; default 0.3: the A* nodes and edge samples
    /// and the optimiser's samples (start and goal excepted) must clear
    /// `constraints.clearance_mm` plus this, while the geodesic between samples is proven clear
    /// of `constraints.clearance_mm` itself.
    #[serde(default)]
    pub clearance_margin_mm: Option<Spanned<f64>>,
}

/// Resolved constraints (SI).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Constraints {
    /// Least fragment-end distance (m).
    pub clearance_m: f64,
    /// Per-muscle force limit (N), one per muscle of the model.
    pub max_muscle_force_n: Vec<f64>,
    /// Resultant muscle force limit (N).
    pub max_traction_n: f64,
    /// Leg length range (m), from the robot file.
    pub leg_length_m: [f64; 2],
    /// Leg force limit (N), from the robot file.
    pub max_leg_force_n: f64,
    /// Jacobian condition limit, from the robot file.
    pub max_jacobian_condition: f64,
    /// Linear speed limit (m/s).
    pub max_speed_m_s: f64,
    /// Angular speed limit (rad/s).
    pub max_speed_rad_s: f64,
    /// Linear acceleration limit (m/s²).
    pub max_accel_m_s2: f64,
    /// Angular acceleration limit (rad/s²).
    pub max_accel_rad_s2: f64,
}

/// Resolved objective weights.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Objectives {
    /// Per N of peak muscle force.
    pub peak_muscle_force_per_n: f64,
    /// Per N of peak rod force.
    pub peak_rod_force_per_n: f64,
    /// Per mm of path length.
    pub path_length_per_mm: f64,
    /// Per s of duration.
    pub duration_per_s: f64,
}

/// Resolved planner settings (SI).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PlannerSettings {
    /// Path length of a rotation (m/rad).
    pub rotation_length_m_per_rad: f64,
    /// Sample spacing (m of path length).
    pub sample_step_m: f64,
    /// Lattice step (m).
    pub lattice_step_m: f64,
    /// Lattice step (rad).
    pub lattice_step_rad: f64,
    /// A* node budget.
    pub max_expansions: usize,
    /// Optimiser via poses.
    pub via_poses: usize,
    /// Optimiser iterations.
    pub max_iterations: u64,
    /// Planning margin on the clearance (m), [`FractureCase::planning_clearance`].
    pub clearance_margin_m: f64,
}

/// A resolved fracture case.
#[derive(Debug, Clone)]
pub struct FractureCase {
    /// Name.
    pub name: String,
    /// Free text.
    pub description: String,
    /// Source of the displacement.
    pub source: String,
    /// The case file.
    pub file: PathBuf,
    /// Robot file.
    pub robot_file: PathBuf,
    /// Model file.
    pub model_file: PathBuf,
    /// Gravity (m/s²).
    pub gravity_m_s2: [f64; 3],
    /// Robot.
    pub robot: Robot,
    /// Model.
    pub model: Model,
    /// Start pose.
    pub start: Pose,
    /// Goal pose.
    pub goal: Pose,
    /// The displacement as given (mm, deg), for tables.
    pub displacement: [f64; 4],
    /// Fragment-end geometry.
    pub geometry: FractureGeometry,
    /// Constraints.
    pub constraints: Constraints,
    /// Objective weights.
    pub objectives: Objectives,
    /// Planner settings.
    pub planner: PlannerSettings,
}

const MM: f64 = 1e-3;

fn opt(
    c: &Checker,
    field: &str,
    v: &Option<Spanned<f64>>,
    default: f64,
    positive: bool,
) -> Result<f64, InputError> {
    match v {
        None => Ok(default),
        Some(s) if positive => c.positive(field, s, 1.0),
        Some(s) => c.non_negative(field, s, 1.0),
    }
}

fn angle(v: &Option<Spanned<f64>>) -> f64 {
    v.as_ref().map_or(0.0, |s| s.value.to_radians())
}

/// Read and resolve a case file, with its robot and model; refuse a start in collision or
/// outside the limits, an unreachable goal, and contradictory limits.
pub fn load_case(path: &Path) -> Result<FractureCase, InputError> {
    let file: CaseFile = read_yaml(path)?;
    let c = Checker { file: path };
    let robot_file = relative_to(path, &file.robot.value);
    if !robot_file.is_file() {
        return Err(c.error_at(
            "robot",
            &file.robot,
            format!("robot file {} not found", robot_file.display()),
        ));
    }
    let model_file = relative_to(path, &file.model.value);
    if !model_file.is_file() {
        return Err(c.error_at(
            "model",
            &file.model,
            format!("model file {} not found", model_file.display()),
        ));
    }
    let robot = load_robot(&robot_file)?;
    let Some(platform) = robot.stewart().cloned() else {
        return Err(c.error_at(
            "robot",
            &file.robot,
            format!(
                "robot '{}' is a serial arm: the planners check leg stroke and leg force \
                 limits and write prescribed-leg forward experiments, so they need a Stewart \
                 platform",
                robot.name
            ),
        ));
    };
    let model = load_model(&model_file)?;

    // Displacement.
    let d = &file.displacement.value;
    let shortening = opt(
        &c,
        "displacement.shortening_mm",
        &d.shortening_mm,
        0.0,
        false,
    )?;
    let translation = opt(
        &c,
        "displacement.translation_mm",
        &d.translation_mm,
        0.0,
        false,
    )?;
    let angulation = match &d.angulation_deg {
        Some(a) => c.in_range("displacement.angulation_deg", a, 0.0, 90.0, 1.0)?,
        None => 0.0,
    };
    let rotation = match &d.rotation_deg {
        Some(a) if a.value.abs() < 180.0 => a.value,
        Some(a) => {
            return Err(c.error_at(
                "displacement.rotation_deg",
                a,
                format!("expected a number in (-180, 180), got {}", a.value),
            ))
        }
        None => 0.0,
    };
    let tau = angle(&d.translation_direction_deg);
    let psi = angle(&d.angulation_axis_deg);
    let axis = nalgebra::Unit::new_normalize(Vector3::new(0.0, psi.cos(), psi.sin()));
    let start = Pose {
        position: Vector3::new(shortening, translation * tau.cos(), translation * tau.sin()) * MM,
        rotation: UnitQuaternion::from_axis_angle(&axis, angulation.to_radians())
            * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), rotation.to_radians()),
    };

    // Fragments.
    let fr = &file.fragments;
    let radius = c.positive("fragments.shaft_radius_mm", &fr.shaft_radius_mm, MM)?;
    let end_length = c.positive("fragments.end_length_mm", &fr.end_length_mm, MM)?;
    let (obliquity, direction) = match &fr.fracture.value {
        FractureSpec::Transverse => (0.0, 0.0),
        FractureSpec::Oblique {
            angle_deg,
            direction_deg,
        } => {
            if !(angle_deg.value > 0.0 && angle_deg.value <= 80.0) {
                return Err(c.error_at(
                    "fragments.fracture.oblique.angle_deg",
                    angle_deg,
                    format!("expected a number in (0, 80], got {}", angle_deg.value),
                ));
            }
            (angle_deg.value.to_radians(), angle(direction_deg))
        }
    };
    if end_length <= 1.01 * radius * obliquity.tan() {
        return Err(c.error_at(
            "fragments.end_length_mm",
            &fr.end_length_mm,
            format!("the end must reach past the oblique fracture surface: expected more than {:.3} mm (radius x tan(obliquity))", 1.01 * radius * obliquity.tan() / MM),
        ));
    }
    let sides = match &fr.polygon_sides {
        Some(s) if s.value >= 8 && s.value <= 1024 => s.value,
        Some(s) => {
            return Err(c.error_at(
                "fragments.polygon_sides",
                s,
                format!("expected a number from 8 to 1024, got {}", s.value),
            ))
        }
        None => 64,
    };
    let geometry = FractureGeometry::new(radius, end_length, obliquity, direction, sides);

    // Goal.
    let gap = c.non_negative("goal.gap_mm", &file.goal.value.gap_mm, MM)?;
    let goal = Pose {
        position: Vector3::new(-gap, 0.0, 0.0),
        rotation: UnitQuaternion::identity(),
    };

    // Constraints.
    let empty = ConstraintsSpec::default();
    let cs = file.constraints.as_ref().map_or(&empty, |s| &s.value);
    let clearance = opt(&c, "constraints.clearance_mm", &cs.clearance_mm, 1.0, false)? * MM;
    let per_muscle = match &cs.max_muscle_force_n {
        Some(v) => vec![c.positive("constraints.max_muscle_force_n", v, 1.0)?; model.muscles.len()],
        None => model
            .muscles
            .iter()
            .map(|m| m.parameters.max_isometric_force_n)
            .collect(),
    };
    let constraints = Constraints {
        clearance_m: clearance,
        max_muscle_force_n: per_muscle,
        max_traction_n: opt(
            &c,
            "constraints.max_traction_n",
            &cs.max_traction_n,
            MAEDA_TRACTION_N,
            true,
        )?,
        leg_length_m: platform.stroke_m,
        max_leg_force_n: platform.max_force_n,
        max_jacobian_condition: robot.max_jacobian_condition,
        max_speed_m_s: opt(
            &c,
            "constraints.max_speed_mm_s",
            &cs.max_speed_mm_s,
            TABLE1_SPEED_MM_S,
            true,
        )? * MM,
        max_speed_rad_s: opt(
            &c,
            "constraints.max_speed_deg_s",
            &cs.max_speed_deg_s,
            TABLE1_SPEED_DEG_S,
            true,
        )?
        .to_radians(),
        max_accel_m_s2: opt(
            &c,
            "constraints.max_accel_mm_s2",
            &cs.max_accel_mm_s2,
            DEFAULT_ACCEL_MM_S2,
            true,
        )? * MM,
        max_accel_rad_s2: opt(
            &c,
            "constraints.max_accel_deg_s2",
            &cs.max_accel_deg_s2,
            DEFAULT_ACCEL_DEG_S2,
            true,
        )?
        .to_radians(),
    };

    // Objectives.
    let objectives = match &file.objectives {
        None => Objectives {
            peak_muscle_force_per_n: 1.0,
            peak_rod_force_per_n: 0.0,
            path_length_per_mm: 0.1,
            duration_per_s: 0.0,
        },
        Some(o) => {
            let w = Objectives {
                peak_muscle_force_per_n: opt(
                    &c,
                    "objectives.peak_muscle_force_per_n",
                    &o.peak_muscle_force_per_n,
                    0.0,
                    false,
                )?,
                peak_rod_force_per_n: opt(
                    &c,
                    "objectives.peak_rod_force_per_n",
                    &o.peak_rod_force_per_n,
                    0.0,
                    false,
                )?,
                path_length_per_mm: opt(
                    &c,
                    "objectives.path_length_per_mm",
                    &o.path_length_per_mm,
                    0.0,
                    false,
                )?,
                duration_per_s: opt(
                    &c,
                    "objectives.duration_per_s",
                    &o.duration_per_s,
                    0.0,
                    false,
                )?,
            };
            if w.path_length_per_mm
                + w.duration_per_s
                + w.peak_muscle_force_per_n
                + w.peak_rod_force_per_n
                == 0.0
            {
                return Err(c.error("objectives", "expected at least one weight > 0"));
            }
            w
        }
    };

    // Planner settings.
    let planner = match &file.planner {
        None => PlannerSettings {
            rotation_length_m_per_rad: 0.05,
            sample_step_m: 1e-3,
            lattice_step_m: 3e-3,
            lattice_step_rad: 5f64.to_radians(),
            max_expansions: 200_000,
            via_poses: 3,
            max_iterations: 3000,
            clearance_margin_m: DEFAULT_CLEARANCE_MARGIN_MM * MM,
        },
        Some(p) => PlannerSettings {
            rotation_length_m_per_rad: opt(
                &c,
                "planner.rotation_length_mm_per_rad",
                &p.rotation_length_mm_per_rad,
                50.0,
                true,
            )? * MM,
            sample_step_m: opt(&c, "planner.sample_step_mm", &p.sample_step_mm, 1.0, true)? * MM,
            lattice_step_m: opt(&c, "planner.lattice_step_mm", &p.lattice_step_mm, 3.0, true)? * MM,
            lattice_step_rad: opt(
                &c,
                "planner.lattice_step_deg",
                &p.lattice_step_deg,
                5.0,
                true,
            )?
            .to_radians(),
            max_expansions: match &p.max_expansions {
                Some(v) if v.value > 0 => v.value,
                Some(v) => {
                    return Err(c.error_at("planner.max_expansions", v, "expected a number > 0"))
                }
                None => 200_000,
            },
            via_poses: match &p.via_poses {
                Some(v) if (1..=8).contains(&v.value) => v.value,
                Some(v) => {
                    return Err(c.error_at("planner.via_poses", v, "expected a number from 1 to 8"))
                }
                None => 3,
            },
            max_iterations: match &p.max_iterations {
                Some(v) if v.value > 0 => v.value,
                Some(v) => {
                    return Err(c.error_at("planner.max_iterations", v, "expected a number > 0"))
                }
                None => 3000,
            },
            clearance_margin_m: opt(
                &c,
                "planner.clearance_margin_mm",
                &p.clearance_margin_mm,
                DEFAULT_CLEARANCE_MARGIN_MM,
                false,
            )? * MM,
        },
    };

    let case = FractureCase {
        name: file.name.clone(),
        description: file.description.clone(),
        source: file.source.clone(),
        file: path.to_path_buf(),
        robot_file,
        model_file,
        gravity_m_s2: file.gravity_m_s2.value,
        robot,
        model,
        start,
        goal,
        displacement: [shortening, translation, angulation, rotation],
        geometry,
        constraints,
        objectives,
        planner,
    };

    // Contradictory limits: the goal itself cannot hold the clearance.
    let goal_clearance = case.geometry.clearance(&case.goal);
    if goal_clearance < case.constraints.clearance_m {
        let at = cs
            .clearance_mm
            .as_ref()
            .map(|s| c.error_at("constraints.clearance_mm", s, ""));
        let message = format!(
            "contradictory limits: the goal's fragment clearance is {:.3} mm (gap {:.3} mm along the axis), below the required clearance {:.3} mm; raise goal.gap_mm or lower constraints.clearance_mm",
            goal_clearance / MM,
            gap / MM,
            case.constraints.clearance_m / MM
        );
        return Err(match at {
            Some(mut e) => {
                e.message = message;
                e
            }
            None => c.error_at("goal.gap_mm", &file.goal.value.gap_mm, message),
        });
    }
    // Start and goal must satisfy every pose constraint.
    let mech = super::evaluate::PoseEvaluator::new(&case);
    let start_eval = mech.evaluate(&case.start);
    if start_eval.clearance < case.constraints.clearance_m {
        return Err(c.error_at(
            "displacement",
            &file.displacement,
            format!(
                "the start pose is already in collision: fragment clearance {:.3} mm, required {:.3} mm (an overlap with a translation below the shaft diameter needs an oblique fracture to slide along)",
                start_eval.clearance / MM,
                case.constraints.clearance_m / MM
            ),
        ));
    }
    if let Some(v) = start_eval.violation(&case.constraints) {
        return Err(c.error_at(
            "displacement",
            &file.displacement,
            format!("the start pose violates a limit: {v}"),
        ));
    }
    let goal_eval = mech.evaluate(&case.goal);
    if let Some(v) = goal_eval.violation(&case.constraints) {
        return Err(c.error_at("goal", &file.goal, format!("unreachable goal: {v}")));
    }
    Ok(case)
}

impl FractureCase {
    /// The clearance (m) the planners hold at their samples and lattice nodes other than the
    /// start and the goal (fixed poses, held to the declared limit at load, which may hold less
    /// than this): the declared limit plus the planning margin. Between samples the planners
    /// prove the declared limit itself, and the replay checks that limit, so the margin costs
    /// path length, not safety.
    pub fn planning_clearance(&self) -> f64 {
        self.constraints.clearance_m + self.planner.clearance_margin_m
    }
}
