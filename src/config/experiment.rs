//! The experiment file: which robot and model, the planned path, sampling, checkpoints, checks.
//!
//! ```yaml
//! name: paper-table1
//! robot: ../models/hexapod-default.yaml        # relative to this file
//! model: ../models/femur-lower-middle-8.yaml
//! analysis: inverse
//! gravity_m_s2: [0, 0, -9.81]
//! start_pose: {translation_mm: [0, 0, 0], rotation_deg: [0, 0, 0]}   # fixed-axis X-Y-Z
//! pivot_in_platform_mm: [0, 0, 0]
//! sample_rate_hz: 100
//! profile: {trapezoidal: {accel_time_s: 0.5}}   # default for every action
//! sequence: cumulative                          # or independent: each action from start_pose
//! actions:
//!   - translate: {label: "stretch", axis: [-1, 0, 0], amount_mm: 20, speed_mm_s: 5}
//!   - rotate: {label: "rotate about Z", axis: [0, 0, 1], amount_deg: 30, speed_deg_s: 8}
//! checkpoints:
//!   - {name: stretch-10mm, action: 1, progress: 10}    # progress in mm or deg
//! checks:
//!   - peak-leg-force: {name: "...", at: stretch-20mm, target_n: 600, rel_tol: 0.10}
//! ```

use super::calibration::{resolve_calibration, Calibration, CalibrationSpec, CheckCatalogue};
use super::model::{load_model, Model};
use super::robot::{load_robot, Robot};
use super::{check_named_file, relative_to, Checker};
use crate::error::InputError;
use crate::mechanics::pose::Pose;
use crate::path::{Action, Motion, PlannedPath, Profile, Sequence};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use serde_saphyr::Spanned;
use std::path::{Path, PathBuf};

/// The experiment file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentFile {
    /// Experiment name: the output folder's name, so restricted to [`check_name`]'s set.
    pub name: Spanned<String>,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Robot file, relative to this file.
    pub robot: Spanned<String>,
    /// Musculoskeletal model file, relative to this file.
    pub model: Spanned<String>,
    /// `inverse` (prescribed pose path, Eq. 3 solved for F_a).
    #[serde(default)]
    pub analysis: Analysis,
    /// Gravity in B (m/s²).
    pub gravity_m_s2: Spanned<[f64; 3]>,
    /// Pose at t = 0.
    #[serde(default)]
    pub start_pose: Option<PoseSpec>,
    /// Pivot of rotations, a point of A (mm).
    #[serde(default)]
    pub pivot_in_platform_mm: Option<Spanned<[f64; 3]>>,
    /// Output sampling rate (Hz).
    pub sample_rate_hz: Spanned<f64>,
    /// Default speed profile.
    #[serde(default)]
    pub profile: Option<ProfileSpec>,
    /// `cumulative` (default: each action starts where the previous ended) or `independent`
    /// (each action from `start_pose`; inverse analysis only).
    #[serde(default)]
    pub sequence: Option<Spanned<Sequence>>,
    /// The actions, in order.
    pub actions: Spanned<Vec<ActionSpec>>,
    /// Named points along the path.
    #[serde(default)]
    pub checkpoints: Vec<CheckpointSpec>,
    /// Declared checks.
    #[serde(default)]
    pub checks: Vec<CheckSpec>,
    /// Which outputs to write.
    #[serde(default)]
    pub outputs: OutputsSpec,
    /// What `reductio calibrate` fits (see [`super::calibration`]).
    #[serde(default)]
    pub calibration: Option<CalibrationSpec>,
    /// Forward dynamics settings (`analysis: forward`).
    #[serde(default)]
    pub forward: Option<ForwardSpec>,
    /// Safety limits whose first crossing ends the run (exit code 5): any of `leg-stroke`,
    /// `leg-force`, `jacobian-condition` for a Stewart platform, `joint-range`, `joint-torque`,
    /// `jacobian-condition` for a serial arm (see [`crate::safety`]). Default: none (the
    /// stroke, range and condition limits end a run anyway, as a numerical failure, exit
    /// code 3).
    #[serde(default)]
    pub stop_on: Option<Spanned<Vec<crate::safety::LimitKind>>>,
}

/// Forward-dynamics settings as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForwardSpec {
    /// How the legs are driven.
    pub drive: DriveSpec,
    /// The DAE solver.
    #[serde(default)]
    pub solver: Option<SolverSpec>,
    /// The automatic error estimate (a second solve at rtol/10 and atol/10): `auto` (default:
    /// when the first solve was cheap, see [`crate::accuracy::AUTO_ESTIMATE_MAX_STEPS`]),
    /// `always` or `never`.
    #[serde(default)]
    pub error_estimate: Option<Spanned<String>>,
    /// The largest admissible estimated relative error of the leg and muscle forces, in (0, 100]:
    /// a declared check (exit 1 when exceeded); it turns the estimate on.
    #[serde(default)]
    pub max_error: Option<Spanned<f64>>,
}

/// A drive mode as written.
#[derive(Debug, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub enum DriveSpec {
    /// Leg lengths from the inverse kinematics of the planned path.
    PrescribedLegs {
        /// Baumgarte rate Ω (rad/s), default 50.
        #[serde(default)]
        baumgarte_rate_rad_s: Option<Spanned<f64>>,
    },
    /// PD servo on leg length, saturated at the robot's leg force limit.
    Servo {
        /// Proportional gain (N/mm).
        kp_n_per_mm: Spanned<f64>,
        /// Derivative gain (N s/mm).
        kd_n_s_per_mm: Spanned<f64>,
    },
    /// Leg forces from a CSV file (columns `time_s`, `leg1_force_n` .. `leg6_force_n`).
    LegForces {
        /// The CSV file, relative to the experiment file.
        csv: Spanned<String>,
    },
}

/// Solver settings as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSpec {
    /// `bdf`, `tr-bdf2`, `esdirk34` (diffsol) or `ida` (SUNDIALS; build with `--features sundials`).
    #[serde(default)]
    pub kind: Option<Spanned<String>>,
    /// Relative tolerance, in (0, 1).
    #[serde(default)]
    pub rtol: Option<Spanned<f64>>,
    /// Absolute tolerance (m, rad, m/s; leg forces use 1000x), > 0.
    #[serde(default)]
    pub atol: Option<Spanned<f64>>,
    /// Step budget per second of simulated time (default 5000): the cap is
    /// `1000 + ceil(max_steps_per_s * duration)` steps over the run.
    #[serde(default)]
    pub max_steps_per_s: Option<Spanned<f64>>,
    /// An absolute cap on the steps over the run, replacing the per-second budget.
    #[serde(default)]
    pub max_steps: Option<Spanned<usize>>,
}

/// Resolved forward-dynamics settings.
#[derive(Debug, Clone, Serialize)]
pub struct ForwardSettings {
    /// Drive mode.
    pub drive: ResolvedDrive,
    /// Solver options.
    pub solver: crate::dae::SolverOptions,
    /// When to estimate the solver error by a second solve at rtol/10.
    pub error_estimate: EstimateMode,
    /// The declared largest estimated relative error (`max_error`), if any.
    pub max_error: Option<f64>,
}

/// When a forward run estimates its own error (`forward.error_estimate`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum EstimateMode {
    /// When the first solve was cheap ([`crate::accuracy::AUTO_ESTIMATE_MAX_STEPS`]), or when
    /// `max_error` is declared.
    Auto,
    /// Always.
    Always,
    /// Never (refused together with `max_error`).
    Never,
}

/// A resolved drive mode (SI).
#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ResolvedDrive {
    /// Prescribed legs, Baumgarte rate (rad/s).
    PrescribedLegs {
        /// Ω (rad/s).
        baumgarte_rate_rad_s: f64,
    },
    /// Servo gains (N/m, N s/m).
    Servo {
        /// K_p (N/m).
        kp_n_per_m: f64,
        /// K_d (N s/m).
        kd_n_s_per_m: f64,
    },
    /// Leg forces from a CSV file.
    LegForces {
        /// The CSV file.
        csv: PathBuf,
        /// The table.
        #[serde(skip)]
        table: crate::input::LegForceTable,
    },
}

/// What kind of analysis to run.
#[derive(Debug, Deserialize, Serialize, Default, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum Analysis {
    /// Inverse dynamics along the prescribed pose path.
    #[default]
    Inverse,
    /// Forward dynamics of the full Kane equation as a DAE (see the `forward` section).
    Forward,
}

/// A pose as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseSpec {
    /// Position of A's origin in B (mm).
    pub translation_mm: Spanned<[f64; 3]>,
    /// Fixed-axis X-Y-Z angles (deg).
    pub rotation_deg: Spanned<[f64; 3]>,
}

/// A speed profile as written.
#[derive(Debug, Deserialize, Clone)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub enum ProfileSpec {
    /// Constant speed (the paper).
    Constant,
    /// Trapezoidal speed.
    Trapezoidal {
        /// Ramp time (s), > 0.
        accel_time_s: Spanned<f64>,
    },
    /// Minimum-jerk quintic.
    Quintic,
}

/// One action as written.
#[derive(Debug, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub enum ActionSpec {
    /// Translate along `axis` of B.
    Translate(TranslateSpec),
    /// Rotate about `axis` of B through the pivot.
    Rotate(RotateSpec),
    /// Translate the pivot and rotate about it at once (the geodesic between two poses).
    Move(MoveSpec),
}

/// A combined move as written: the pivot moves by `translation_mm` while the fragment turns by
/// the rotation vector `rotation_deg` (axis times angle, in B), both along one progress.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MoveSpec {
    /// Label.
    #[serde(default)]
    pub label: Option<String>,
    /// Pivot displacement in B (mm).
    pub translation_mm: Spanned<[f64; 3]>,
    /// Rotation vector in B (deg): the unit axis times the angle.
    pub rotation_deg: Spanned<[f64; 3]>,
    /// Cruise speed of the pivot (mm/s), > 0.
    pub speed_mm_s: Spanned<f64>,
    /// Cruise angular speed (deg/s), > 0.
    pub speed_deg_s: Spanned<f64>,
    /// Profile, overriding the default.
    #[serde(default)]
    pub profile: Option<ProfileSpec>,
}

/// A translation as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TranslateSpec {
    /// Label.
    #[serde(default)]
    pub label: Option<String>,
    /// Direction in B (normalised on load).
    pub axis: Spanned<[f64; 3]>,
    /// Distance (mm), > 0.
    pub amount_mm: Spanned<f64>,
    /// Cruise speed (mm/s), > 0.
    pub speed_mm_s: Spanned<f64>,
    /// Profile, overriding the default.
    #[serde(default)]
    pub profile: Option<ProfileSpec>,
}

/// A rotation as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotateSpec {
    /// Label.
    #[serde(default)]
    pub label: Option<String>,
    /// Axis in B (normalised on load), right-hand rule.
    pub axis: Spanned<[f64; 3]>,
    /// Angle (deg), > 0.
    pub amount_deg: Spanned<f64>,
    /// Cruise speed (deg/s), > 0.
    pub speed_deg_s: Spanned<f64>,
    /// Profile, overriding the default.
    #[serde(default)]
    pub profile: Option<ProfileSpec>,
}

/// A named point on the path: `progress` (mm or deg) into action `action` (1-based).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckpointSpec {
    /// Name, used by checks.
    pub name: Spanned<String>,
    /// 1-based action index.
    pub action: Spanned<usize>,
    /// Progress within the action (mm for translations, deg for rotations, percent for moves).
    pub progress: Spanned<f64>,
}

/// A declared check, evaluated after the run.
#[derive(Debug, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub enum CheckSpec {
    /// The largest leg force magnitude at a checkpoint.
    PeakLegForce(ValueCheckSpec),
    /// The largest muscle force at a checkpoint, optionally carried by a named muscle.
    PeakMuscleForce(ValueCheckSpec),
    /// The muscle with the largest peak force over some actions.
    DominantMuscle(DominantSpec),
    /// Ordering of actions by how fast the peak leg force grows (N/s).
    GrowthOrder(GrowthSpec),
    /// Forward dynamics: leg forces agree with inverse dynamics.
    InverseConsistency(ConsistencySpec),
    /// Forward dynamics: the pose tracks the planned path.
    MaxTrackingError(TrackingSpec),
}

impl CheckSpec {
    /// The check's YAML key (`peak-leg-force`) and its `name`.
    pub fn kind_and_name(&self) -> (&'static str, &Spanned<String>) {
        match self {
            CheckSpec::PeakLegForce(v) => ("peak-leg-force", &v.name),
            CheckSpec::PeakMuscleForce(v) => ("peak-muscle-force", &v.name),
            CheckSpec::DominantMuscle(d) => ("dominant-muscle", &d.name),
            CheckSpec::GrowthOrder(g) => ("growth-order", &g.name),
            CheckSpec::InverseConsistency(v) => ("inverse-consistency", &v.name),
            CheckSpec::MaxTrackingError(v) => ("max-tracking-error", &v.name),
        }
    }
}

/// Forward against inverse leg forces.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConsistencySpec {
    /// Name.
    pub name: Spanned<String>,
    /// Largest admissible relative difference, > 0.
    pub rel_tol: Spanned<f64>,
}

/// Tracking of the planned path.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackingSpec {
    /// Name.
    pub name: Spanned<String>,
    /// Largest admissible position error (mm), > 0.
    pub max_mm: Spanned<f64>,
}

/// A check of a value against a target with a relative tolerance.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ValueCheckSpec {
    /// Name.
    pub name: Spanned<String>,
    /// Checkpoint name.
    pub at: Spanned<String>,
    /// Target value (N).
    pub target_n: Spanned<f64>,
    /// Relative tolerance, > 0.
    pub rel_tol: Spanned<f64>,
    /// Muscle that must carry the peak (peak-muscle-force only).
    #[serde(default)]
    pub muscle: Option<Spanned<String>>,
}

/// Which muscle carries the largest force over some actions.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DominantSpec {
    /// Name.
    pub name: Spanned<String>,
    /// 1-based action indices.
    pub actions: Spanned<Vec<usize>>,
    /// Expected muscle.
    pub muscle: Spanned<String>,
}

/// Expected ordering of growth rates: groups from fastest to slowest (1-based actions).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GrowthSpec {
    /// Name.
    pub name: Spanned<String>,
    /// E.g. `[[1], [3], [2, 4]]`: action 1 fastest, then 3, then 2 and 4 (in either order).
    pub order: Spanned<Vec<Vec<usize>>>,
}

/// Output switches.
#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(deny_unknown_fields)]
pub struct OutputsSpec {
    /// Write Figures 4-7 (SVG and PNG).
    #[serde(default = "yes")]
    pub figures: bool,
}

fn yes() -> bool {
    true
}

impl Experiment {
    /// Every file this experiment reads: the experiment, robot and model files, the calibration's
    /// base model and the leg-force table. No output may be one of them.
    pub fn input_files(&self) -> Vec<&Path> {
        let mut files: Vec<&Path> = vec![&self.file, &self.robot_file, &self.model_file];
        if let Some(cal) = &self.calibration {
            files.push(&cal.base_model_file);
        }
        if let Some(ForwardSettings {
            drive: ResolvedDrive::LegForces { csv, .. },
            ..
        }) = &self.forward
        {
            files.push(csv);
        }
        files
    }
}

impl Default for OutputsSpec {
    fn default() -> Self {
        OutputsSpec { figures: true }
    }
}

/// A resolved checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Checkpoint {
    /// Name.
    pub name: String,
    /// 0-based action index.
    pub action: usize,
    /// Progress (m or rad).
    pub progress: f64,
    /// Time (s) at which the path reaches it.
    pub time_s: f64,
}

/// A resolved check.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Check {
    /// Peak leg force at a checkpoint.
    PeakLegForce {
        /// Name.
        name: String,
        /// Checkpoint index.
        checkpoint: usize,
        /// Target (N).
        target_n: f64,
        /// Relative tolerance.
        rel_tol: f64,
    },
    /// Peak muscle force at a checkpoint.
    PeakMuscleForce {
        /// Name.
        name: String,
        /// Checkpoint index.
        checkpoint: usize,
        /// Target (N).
        target_n: f64,
        /// Relative tolerance.
        rel_tol: f64,
        /// Muscle that must carry it.
        muscle: Option<String>,
    },
    /// The muscle with the largest force over some actions.
    DominantMuscle {
        /// Name.
        name: String,
        /// 0-based actions.
        actions: Vec<usize>,
        /// Expected muscle.
        muscle: String,
    },
    /// Growth-rate ordering.
    GrowthOrder {
        /// Name.
        name: String,
        /// Groups of 0-based actions, fastest first.
        order: Vec<Vec<usize>>,
    },
    /// Forward dynamics: leg forces against inverse dynamics on the same path.
    InverseConsistency {
        /// Name.
        name: String,
        /// Largest admissible max|ΔF| / max|F_inverse|.
        rel_tol: f64,
    },
    /// Forward dynamics: largest distance of A's origin from the planned path (m).
    MaxTrackingError {
        /// Name.
        name: String,
        /// Limit (m).
        max_m: f64,
    },
}

/// A fully resolved experiment (SI units), with its robot and model.
#[derive(Debug, Clone, Serialize)]
pub struct Experiment {
    /// Name.
    pub name: String,
    /// Description.
    pub description: String,
    /// The experiment file.
    pub file: PathBuf,
    /// Robot file.
    pub robot_file: PathBuf,
    /// Model file.
    pub model_file: PathBuf,
    /// The analysis.
    pub analysis: Analysis,
    /// Gravity in B (m/s²).
    pub gravity_m_s2: [f64; 3],
    /// The robot.
    pub robot: Robot,
    /// The model.
    pub model: Model,
    /// The path.
    #[serde(skip)]
    pub path: PlannedPath,
    /// Output sampling rate (Hz).
    pub sample_rate_hz: f64,
    /// Checkpoints.
    pub checkpoints: Vec<Checkpoint>,
    /// Checks.
    pub checks: Vec<Check>,
    /// Write figures.
    pub figures: bool,
    /// Limits whose first crossing ends the run with exit code 5 (see [`crate::safety`]).
    pub stop_on: Vec<crate::safety::LimitKind>,
    /// Forward-dynamics settings (present when `analysis: forward`).
    pub forward: Option<ForwardSettings>,
    /// The calibration section, if declared.
    pub calibration: Option<Calibration>,
}

const MM: f64 = 1e-3;

/// Declared bounds of the experiment's physical quantities, in the file's units. Wide enough
/// for any fracture-reduction robot, narrow enough that no value makes a run meaningless or its
/// memory unbounded.
pub struct Bounds {
    /// Translation amount (mm).
    pub amount_mm: (f64, f64),
    /// Rotation amount (deg).
    pub amount_deg: (f64, f64),
    /// Translation cruise speed (mm/s).
    pub speed_mm_s: (f64, f64),
    /// Rotation cruise speed (deg/s).
    pub speed_deg_s: (f64, f64),
    /// Trapezoidal ramp time (s).
    pub accel_time_s: (f64, f64),
    /// Output sampling rate (Hz).
    pub sample_rate_hz: (f64, f64),
    /// Largest |component| of a position: start pose, pivot (mm).
    pub position_mm: f64,
    /// Largest |angle| of the start pose (deg).
    pub angle_deg: f64,
    /// Largest |component| of gravity (m/s²).
    pub gravity_m_s2: f64,
    /// Baumgarte rate Ω (rad/s).
    pub baumgarte_rate_rad_s: (f64, f64),
    /// Servo proportional gain (N/mm).
    pub kp_n_per_mm: (f64, f64),
    /// Servo derivative gain (N s/mm).
    pub kd_n_s_per_mm: (f64, f64),
    /// Solver relative tolerance.
    pub rtol: (f64, f64),
    /// Solver absolute tolerance.
    pub atol: (f64, f64),
    /// Check target force (N).
    pub target_n: (f64, f64),
    /// Check relative tolerance.
    pub rel_tol: (f64, f64),
    /// Tracking-error limit (mm).
    pub max_mm: (f64, f64),
}

/// The bounds every experiment is checked against (see [`Bounds`]).
pub const BOUNDS: Bounds = Bounds {
    amount_mm: (1e-6, 1000.0),
    amount_deg: (1e-6, 360.0),
    speed_mm_s: (1e-3, 1000.0),
    speed_deg_s: (1e-3, 360.0),
    accel_time_s: (1e-4, 100.0),
    sample_rate_hz: (1e-2, 1e5),
    position_mm: 1000.0,
    angle_deg: 360.0,
    gravity_m_s2: 100.0,
    baumgarte_rate_rad_s: (1e-3, 1e5),
    kp_n_per_mm: (1e-6, 1e7),
    kd_n_s_per_mm: (0.0, 1e6),
    rtol: (1e-15, 0.5),
    atol: (1e-20, 1.0),
    target_n: (0.0, 1e7),
    rel_tol: (1e-12, 100.0),
    max_mm: (1e-9, 1000.0),
};

/// Longest path (s): one hour. A reduction takes minutes.
pub const MAX_DURATION_S: f64 = 3600.0;

/// Most output samples of a run. Each sample holds the pose, six leg lengths and forces and three
/// numbers per muscle, in memory and as a `timeseries.csv` row, so the memory of a run is bounded
/// by about `MAX_SAMPLES x (40 + 3 x muscles) x 30` bytes (README, "Limits").
pub const MAX_SAMPLES: usize = 1_000_000;

/// Experiment names become a folder name (`out/<name>`): 1 to 64 ASCII letters, digits, `-`,
/// `_` and `.`, starting with a letter or digit (so never `..`, empty, absolute or hidden).
pub fn check_name(c: &Checker, name: &Spanned<String>) -> Result<(), InputError> {
    let n = &name.value;
    let ok = (1..=64).contains(&n.len())
        && n.starts_with(|ch: char| ch.is_ascii_alphanumeric())
        && n.chars()
            .all(|ch| ch.is_ascii_alphanumeric() || matches!(ch, '-' | '_' | '.'));
    if ok {
        Ok(())
    } else {
        Err(c.error_at(
            "name",
            name,
            format!(
                "expected 1 to 64 letters, digits, '-', '_' or '.', starting with a letter or \
                 digit (the name is the output folder's), got {n:?}"
            ),
        ))
    }
}

fn resolve_profile(c: &Checker, field: &str, spec: &ProfileSpec) -> Result<Profile, InputError> {
    Ok(match spec {
        ProfileSpec::Constant => Profile::Constant,
        ProfileSpec::Trapezoidal { accel_time_s } => Profile::Trapezoidal {
            accel_time_s: c.bounded(
                &format!("{field}.trapezoidal.accel_time_s"),
                accel_time_s,
                BOUNDS.accel_time_s,
                "s",
                1.0,
            )?,
        },
        ProfileSpec::Quintic => Profile::Quintic,
    })
}

/// What the experiment asks of its robot that only a Stewart platform offers (forward
/// dynamics), and `stop_on` limits the robot does not have, refused with the field and line.
fn check_robot_kind(
    c: &Checker,
    file: &ExperimentFile,
    robot: &super::robot::Robot,
) -> Result<(), InputError> {
    let kind = robot.joint_kind();
    if robot.stewart().is_none() && file.analysis == Analysis::Forward {
        return Err(c.error_at(
            "robot",
            &file.robot,
            format!(
                "robot '{}' is a serial arm: forward dynamics (`analysis: forward`) drives the \
                 legs of a Stewart platform and is not offered for an arm; use `analysis: \
                 inverse`",
                robot.name
            ),
        ));
    }
    if robot.stewart().is_none() {
        for (i, check) in file.checks.iter().enumerate() {
            if let CheckSpec::PeakLegForce(v) = check {
                return Err(c.error_at(
                    &format!("checks[{i}].peak-leg-force"),
                    &v.name,
                    format!(
                        "robot '{}' is a serial arm: its efforts are joint torques (N m), not leg \
                         forces (N); this check compares a leg force",
                        robot.name
                    ),
                ));
            }
        }
    }
    if let Some(stop_on) = &file.stop_on {
        if let Some(k) = stop_on.value.iter().find(|k| !k.applies_to(kind)) {
            let offered: Vec<&str> = crate::safety::LimitKind::ALL
                .iter()
                .filter(|l| l.applies_to(kind))
                .map(|l| l.name())
                .collect();
            return Err(c.error_at(
                "stop_on",
                stop_on,
                format!(
                    "`{}` is not a limit of robot '{}' ({}s); its limits are {}",
                    k.name(),
                    robot.name,
                    kind.noun(),
                    offered.join(", ")
                ),
            ));
        }
    }
    Ok(())
}

/// Read an experiment file and the robot and model files it names; check and resolve all three.
pub fn load_experiment(path: &Path) -> Result<Experiment, InputError> {
    load_experiment_as(path, false)
}

/// As [`load_experiment`], for `reductio calibrate`: the experiment's model is then the
/// calibration's `base_model` (the `model:` file may be the calibration's output, not yet
/// written). Without a calibration section this is [`load_experiment`].
pub fn load_experiment_for_calibration(path: &Path) -> Result<Experiment, InputError> {
    load_experiment_as(path, true)
}

/// The steps of [`load_experiment`] in order: read the file, the robot and the model, then
/// resolve the path, the sampling, the checkpoints, the checks, the analysis and the
/// calibration (the first error found is the one reported).
fn load_experiment_as(path: &Path, for_calibration: bool) -> Result<Experiment, InputError> {
    let mut file: ExperimentFile = super::read_yaml(path)?;
    let c = Checker { file: path };
    if for_calibration {
        use_calibration_bases(&mut file);
    }
    check_name(&c, &file.name)?;
    let (robot_file, model_file) = input_files(&c, path, &file)?;
    let robot = load_robot(&robot_file)?;
    let model = load_model(&model_file)?;
    let path_plan = resolve_path(&c, &file)?;
    let sample_rate_hz = resolve_sample_rate(&c, &file, &path_plan)?;
    let checkpoints = resolve_checkpoints(&c, &file, &path_plan)?;
    let checks = resolve_checks(&c, &file, &path_plan, &model, &checkpoints)?;
    check_robot_kind(&c, &file, &robot)?;
    let duration = path_plan.duration();
    let forward = resolve_analysis(&c, path, &file, duration, &robot)?;
    refuse_velocity_steps_with_prescribed_legs(&c, &file, &path_plan, forward.as_ref())?;
    let calibration = match &file.calibration {
        None => None,
        Some(spec) => Some(resolve_calibration_section(
            &c,
            spec,
            &checks,
            forward.as_ref(),
            [&robot_file, &model_file],
        )?),
    };

    Ok(Experiment {
        forward,
        name: file.name.value,
        description: file.description,
        file: path.to_path_buf(),
        robot_file,
        model_file,
        analysis: file.analysis,
        gravity_m_s2: file.gravity_m_s2.value,
        robot,
        model,
        path: path_plan,
        sample_rate_hz,
        checkpoints,
        checks,
        figures: file.outputs.figures,
        stop_on: file.stop_on.map(|s| s.value).unwrap_or_default(),
        calibration,
    })
}

/// For `reductio calibrate`: the calibration's `base_model` (and `base_robot`, if given) take
/// the place of the experiment's `model:` (and `robot:`) file.
fn use_calibration_bases(file: &mut ExperimentFile) {
    if let Some(cal) = &file.calibration {
        file.model = cal.base_model.clone();
        if let Some(robot) = &cal.base_robot {
            file.robot = robot.clone();
        }
    }
}

/// The robot and model files, relative to the experiment file, checked to exist.
fn input_files(
    c: &Checker,
    path: &Path,
    file: &ExperimentFile,
) -> Result<(PathBuf, PathBuf), InputError> {
    let robot_file = relative_to(path, &file.robot.value);
    check_named_file(c, "robot", &file.robot, "robot", &robot_file)?;
    let model_file = relative_to(path, &file.model.value);
    check_named_file(c, "model", &file.model, "model", &model_file)?;
    Ok((robot_file, model_file))
}

/// The planned path: the start pose and pivot (mm, deg to SI), the gravity bounds, every action
/// with its profile, the sequence, and the one-hour limit on its duration ([`MAX_DURATION_S`]).
fn resolve_path(c: &Checker, file: &ExperimentFile) -> Result<PlannedPath, InputError> {
    let start = match &file.start_pose {
        Some(p) => Pose::from_fixed_xyz(
            c.bounded_vector(
                "start_pose.translation_mm",
                &p.translation_mm,
                BOUNDS.position_mm,
                "mm",
                MM,
            )?,
            c.bounded_vector(
                "start_pose.rotation_deg",
                &p.rotation_deg,
                BOUNDS.angle_deg,
                "deg",
                1f64.to_radians(),
            )?
            .into(),
        ),
        None => Pose::identity(),
    };
    let pivot = match &file.pivot_in_platform_mm {
        Some(p) => c.bounded_vector("pivot_in_platform_mm", p, BOUNDS.position_mm, "mm", MM)?,
        None => Vector3::zeros(),
    };
    c.bounded_vector(
        "gravity_m_s2",
        &file.gravity_m_s2,
        BOUNDS.gravity_m_s2,
        "m/s^2",
        1.0,
    )?;
    let actions = resolve_actions(c, file)?;
    let sequence = match &file.sequence {
        None => Sequence::Cumulative,
        Some(v) if v.value == Sequence::Independent && file.analysis == Analysis::Forward => {
            return Err(c.error_at(
                "sequence",
                v,
                "`independent` jumps back to the start pose at every action: inverse analysis only",
            ))
        }
        Some(v) => v.value,
    };
    let path_plan = PlannedPath::with_sequence(start, pivot, actions, sequence);
    let duration = path_plan.duration();
    if !super::at_most(duration, MAX_DURATION_S) {
        return Err(c.error_at(
            "actions",
            &file.actions,
            format!(
                "the path lasts {} s, more than the limit of {} s (raise the speeds or shorten \
                 the actions)",
                super::num(duration),
                MAX_DURATION_S
            ),
        ));
    }
    Ok(path_plan)
}

/// Every action (translate, rotate, move) in SI units, each with its own profile or the
/// file's default (trapezoidal, 0.5 s ramps).
fn resolve_actions(c: &Checker, file: &ExperimentFile) -> Result<Vec<Action>, InputError> {
    let default_profile = match &file.profile {
        Some(p) => resolve_profile(c, "profile", p)?,
        None => Profile::Trapezoidal { accel_time_s: 0.5 },
    };
    if file.actions.value.is_empty() {
        return Err(c.error_at("actions", &file.actions, "expected at least one action"));
    }
    let mut actions = Vec::new();
    for (i, a) in file.actions.value.iter().enumerate() {
        let f = |key: &str| format!("actions[{i}].{key}");
        let action = match a {
            ActionSpec::Translate(t) => Action {
                label: t
                    .label
                    .clone()
                    .unwrap_or_else(|| format!("action {}: translation", i + 1)),
                motion: Motion::Translate(c.direction(&f("translate.axis"), &t.axis)?),
                amount: c.bounded(
                    &f("translate.amount_mm"),
                    &t.amount_mm,
                    BOUNDS.amount_mm,
                    "mm",
                    MM,
                )?,
                speed: c.bounded(
                    &f("translate.speed_mm_s"),
                    &t.speed_mm_s,
                    BOUNDS.speed_mm_s,
                    "mm/s",
                    MM,
                )?,
                profile: match &t.profile {
                    Some(p) => resolve_profile(c, &f("translate.profile"), p)?,
                    None => default_profile,
                },
            },
            ActionSpec::Rotate(r) => Action {
                label: r
                    .label
                    .clone()
                    .unwrap_or_else(|| format!("action {}: rotation", i + 1)),
                motion: Motion::Rotate(c.direction(&f("rotate.axis"), &r.axis)?),
                amount: c.bounded(
                    &f("rotate.amount_deg"),
                    &r.amount_deg,
                    BOUNDS.amount_deg,
                    "deg",
                    1f64.to_radians(),
                )?,
                speed: c.bounded(
                    &f("rotate.speed_deg_s"),
                    &r.speed_deg_s,
                    BOUNDS.speed_deg_s,
                    "deg/s",
                    1f64.to_radians(),
                )?,
                profile: match &r.profile {
                    Some(p) => resolve_profile(c, &f("rotate.profile"), p)?,
                    None => default_profile,
                },
            },
            ActionSpec::Move(m) => {
                let translation = c.vector(&m.translation_mm, MM);
                let rotation = c.vector(&m.rotation_deg, 1f64.to_radians());
                if translation.norm() == 0.0 && rotation.norm() == 0.0 {
                    return Err(c.error_at(
                        &f("move.translation_mm"),
                        &m.translation_mm,
                        "a move needs a non-zero translation or rotation",
                    ));
                }
                let v = c.positive(&f("move.speed_mm_s"), &m.speed_mm_s, MM)?;
                let w = c.positive(&f("move.speed_deg_s"), &m.speed_deg_s, 1f64.to_radians())?;
                // The progress rate that keeps both the pivot speed and the angular speed
                // within their cruise values.
                let rate = (v / translation.norm()).min(w / rotation.norm());
                Action {
                    label: m
                        .label
                        .clone()
                        .unwrap_or_else(|| format!("action {}: move", i + 1)),
                    motion: Motion::Move {
                        translation,
                        rotation,
                    },
                    amount: 1.0,
                    speed: rate,
                    profile: match &m.profile {
                        Some(p) => resolve_profile(c, &f("move.profile"), p)?,
                        None => default_profile,
                    },
                }
            }
        };
        actions.push(action);
    }
    Ok(actions)
}

/// The output sampling rate (Hz), bounded, and the [`MAX_SAMPLES`] limit it gives on the path.
fn resolve_sample_rate(
    c: &Checker,
    file: &ExperimentFile,
    path_plan: &PlannedPath,
) -> Result<f64, InputError> {
    let duration = path_plan.duration();
    let sample_rate_hz = c.bounded(
        "sample_rate_hz",
        &file.sample_rate_hz,
        BOUNDS.sample_rate_hz,
        "Hz",
        1.0,
    )?;
    // Grid points plus both ends of every action (see `PlannedPath::samples`).
    let samples = duration * sample_rate_hz + 2.0 * path_plan.actions.len() as f64;
    if !super::at_most(samples, MAX_SAMPLES as f64) {
        return Err(c.error_at(
            "sample_rate_hz",
            &file.sample_rate_hz,
            format!(
                "{} Hz over the path's {} s gives about {} samples, more than the limit of {} \
                 (lower the rate or shorten the path)",
                super::num(sample_rate_hz),
                super::num(duration),
                super::num(samples.round()),
                MAX_SAMPLES
            ),
        ));
    }
    Ok(sample_rate_hz)
}

/// The checkpoints: an action (1-based in the file) and a progress into it (mm, deg or percent
/// of a move), with the time it is reached; names unique.
fn resolve_checkpoints(
    c: &Checker,
    file: &ExperimentFile,
    path_plan: &PlannedPath,
) -> Result<Vec<Checkpoint>, InputError> {
    let mut checkpoints: Vec<Checkpoint> = Vec::new();
    for (i, cp) in file.checkpoints.iter().enumerate() {
        let f = |key: &str| format!("checkpoints[{i}].{key}");
        let n = path_plan.actions.len();
        if cp.action.value == 0 || cp.action.value > n {
            return Err(c.error_at(
                &f("action"),
                &cp.action,
                format!("expected an action number from 1 to {n}"),
            ));
        }
        let k = cp.action.value - 1;
        let action = &path_plan.actions[k];
        let scale = match action.motion {
            Motion::Translate(_) => MM,
            Motion::Rotate(_) => 1f64.to_radians(),
            // A move's progress is given in percent.
            Motion::Move { .. } => 0.01,
        };
        let progress = cp.progress.value * scale;
        if !(0.0..=action.amount * (1.0 + 1e-12)).contains(&progress) {
            return Err(c.error_at(
                &f("progress"),
                &cp.progress,
                format!(
                    "expected a progress from 0 to {} (the action's amount)",
                    action.amount / scale
                ),
            ));
        }
        if checkpoints.iter().any(|o| o.name == cp.name.value) {
            return Err(c.error_at(&f("name"), &cp.name, "duplicate checkpoint name"));
        }
        let time_s = path_plan.progress_time(k, progress);
        checkpoints.push(Checkpoint {
            name: cp.name.value.clone(),
            action: k,
            progress,
            time_s,
        });
    }
    Ok(checkpoints)
}

/// The checks, their checkpoints, muscles and actions resolved by name or number; check names
/// unique (calibration targets and `summary.json` refer to them).
fn resolve_checks(
    c: &Checker,
    file: &ExperimentFile,
    path_plan: &PlannedPath,
    model: &Model,
    checkpoints: &[Checkpoint],
) -> Result<Vec<Check>, InputError> {
    let refs = CheckReferences {
        c,
        checkpoints,
        model,
        actions: path_plan.actions.len(),
    };
    let mut checks = Vec::new();
    for (i, check) in file.checks.iter().enumerate() {
        // Calibration targets and the outputs name checks: a name may be used once.
        let (kind, name) = check.kind_and_name();
        if let Some(j) = file.checks[..i]
            .iter()
            .position(|o| o.kind_and_name().1.value == name.value)
        {
            return Err(c.error_at(
                &format!("checks[{i}].{kind}.name"),
                name,
                format!(
                    "duplicate check name {:?} (also checks[{j}]): calibration targets and \
                     summary.json refer to checks by name, so each name must be unique",
                    name.value
                ),
            ));
        }
        checks.push(resolve_check(c, file, i, check, &refs)?);
    }
    Ok(checks)
}

/// What a check may name: a checkpoint, a muscle of the model, actions (1-based in the file).
struct CheckReferences<'a> {
    c: &'a Checker<'a>,
    checkpoints: &'a [Checkpoint],
    model: &'a Model,
    actions: usize,
}

impl CheckReferences<'_> {
    /// The index of the checkpoint `name`.
    fn checkpoint(&self, field: &str, name: &Spanned<String>) -> Result<usize, InputError> {
        self.checkpoints
            .iter()
            .position(|cp| cp.name == name.value)
            .ok_or_else(|| {
                self.c
                    .error_at(field, name, format!("no checkpoint named '{}'", name.value))
            })
    }

    /// The muscle `name`, which the model must have.
    fn muscle(&self, field: &str, name: &Spanned<String>) -> Result<String, InputError> {
        self.model
            .muscle_index(&name.value)
            .map(|_| name.value.clone())
            .ok_or_else(|| {
                self.c.error_at(
                    field,
                    name,
                    format!("no muscle named '{}' in the model", name.value),
                )
            })
    }

    /// 1-based action numbers as 0-based indices.
    fn actions(&self, field: &str, list: &Spanned<Vec<usize>>) -> Result<Vec<usize>, InputError> {
        let n = self.actions;
        list.value
            .iter()
            .map(|&a| {
                if a >= 1 && a <= n {
                    Ok(a - 1)
                } else {
                    Err(self.c.error_at(
                        field,
                        list,
                        format!("expected action numbers from 1 to {n}, got {a}"),
                    ))
                }
            })
            .collect()
    }
}

/// Check `i` of the file, its fields bounded and its references resolved; the forward-only
/// checks refused on an inverse analysis.
fn resolve_check(
    c: &Checker,
    file: &ExperimentFile,
    i: usize,
    check: &CheckSpec,
    refs: &CheckReferences,
) -> Result<Check, InputError> {
    let f = |kind: &str, key: &str| format!("checks[{i}].{kind}.{key}");
    Ok(match check {
        CheckSpec::PeakLegForce(v) | CheckSpec::PeakMuscleForce(v) => {
            let kind = if matches!(check, CheckSpec::PeakLegForce(_)) {
                "peak-leg-force"
            } else {
                "peak-muscle-force"
            };
            let checkpoint = refs.checkpoint(&f(kind, "at"), &v.at)?;
            let target_n =
                c.bounded(&f(kind, "target_n"), &v.target_n, BOUNDS.target_n, "N", 1.0)?;
            let rel_tol = c.bounded(&f(kind, "rel_tol"), &v.rel_tol, BOUNDS.rel_tol, "", 1.0)?;
            match check {
                CheckSpec::PeakLegForce(_) => {
                    if let Some(m) = &v.muscle {
                        return Err(c.error_at(
                            &f(kind, "muscle"),
                            m,
                            "a leg-force check takes no muscle",
                        ));
                    }
                    Check::PeakLegForce {
                        name: v.name.value.clone(),
                        checkpoint,
                        target_n,
                        rel_tol,
                    }
                }
                _ => Check::PeakMuscleForce {
                    name: v.name.value.clone(),
                    checkpoint,
                    target_n,
                    rel_tol,
                    muscle: v
                        .muscle
                        .as_ref()
                        .map(|m| refs.muscle(&f(kind, "muscle"), m))
                        .transpose()?,
                },
            }
        }
        CheckSpec::DominantMuscle(d) => Check::DominantMuscle {
            name: d.name.value.clone(),
            actions: refs.actions(&f("dominant-muscle", "actions"), &d.actions)?,
            muscle: refs.muscle(&f("dominant-muscle", "muscle"), &d.muscle)?,
        },
        CheckSpec::InverseConsistency(v) => {
            if file.analysis != Analysis::Forward {
                return Err(c.error(
                    &format!("checks[{i}]"),
                    "inverse-consistency needs `analysis: forward`",
                ));
            }
            Check::InverseConsistency {
                name: v.name.value.clone(),
                rel_tol: c.bounded(
                    &f("inverse-consistency", "rel_tol"),
                    &v.rel_tol,
                    BOUNDS.rel_tol,
                    "",
                    1.0,
                )?,
            }
        }
        CheckSpec::MaxTrackingError(v) => {
            if file.analysis != Analysis::Forward {
                return Err(c.error(
                    &format!("checks[{i}]"),
                    "max-tracking-error needs `analysis: forward`",
                ));
            }
            Check::MaxTrackingError {
                name: v.name.value.clone(),
                max_m: c.bounded(
                    &f("max-tracking-error", "max_mm"),
                    &v.max_mm,
                    BOUNDS.max_mm,
                    "mm",
                    MM,
                )?,
            }
        }
        CheckSpec::GrowthOrder(g) => {
            let mut order = Vec::new();
            for group in &g.order.value {
                let spanned = Spanned::new(group.clone(), g.order.referenced, g.order.defined);
                order.push(refs.actions(&f("growth-order", "order"), &spanned)?);
            }
            Check::GrowthOrder {
                name: g.name.value.clone(),
                order,
            }
        }
    })
}

/// The analysis: `forward` needs a `forward:` section (resolved by [`resolve_forward`]),
/// `inverse` refuses one.
fn resolve_analysis(
    c: &Checker,
    path: &Path,
    file: &ExperimentFile,
    duration: f64,
    robot: &Robot,
) -> Result<Option<ForwardSettings>, InputError> {
    match (&file.analysis, &file.forward) {
        (Analysis::Forward, Some(spec)) => Ok(Some(resolve_forward(
            c,
            path,
            spec,
            duration,
            robot.actuator_count(),
        )?)),
        (Analysis::Forward, None) => Err(c.error(
            "forward",
            "`analysis: forward` needs a `forward:` section with a `drive`",
        )),
        (Analysis::Inverse, Some(_)) => {
            Err(c.error("forward", "a `forward:` section needs `analysis: forward`"))
        }
        (Analysis::Inverse, None) => Ok(None),
    }
}

/// The calibration section, its targets among the value checks; the fitted model (robot) may
/// replace the experiment's model (robot) file only, never another input (the experiment, the
/// robot and model files, the base files, a leg-force table).
fn resolve_calibration_section(
    c: &Checker,
    spec: &CalibrationSpec,
    checks: &[Check],
    forward: Option<&ForwardSettings>,
    [robot_file, model_file]: [&Path; 2],
) -> Result<Calibration, InputError> {
    let path = c.file;
    let catalogue = CheckCatalogue {
        checks: checks
            .iter()
            .map(|ch| match ch {
                Check::PeakLegForce { name, .. } | Check::PeakMuscleForce { name, .. } => {
                    (name.as_str(), true)
                }
                Check::DominantMuscle { name, .. }
                | Check::GrowthOrder { name, .. }
                | Check::InverseConsistency { name, .. }
                | Check::MaxTrackingError { name, .. } => (name.as_str(), false),
            })
            .collect(),
    };
    let cal = resolve_calibration(c, path, spec, &catalogue, load_model)?;
    // The fitted model may replace the experiment's `model:` file (that is its purpose),
    // never another input.
    // Likewise the fitted robot may replace the experiment's `robot:` file only.
    let mut inputs: Vec<&Path> = vec![path, &cal.base_model_file];
    if let Some(ForwardSettings {
        drive: ResolvedDrive::LegForces { csv, .. },
        ..
    }) = forward
    {
        inputs.push(csv);
    }
    let mut model_inputs = inputs.clone();
    model_inputs.push(robot_file);
    if let Some(rc) = &cal.robot {
        model_inputs.push(&rc.base_robot_file);
    }
    if let Some(input) = model_inputs
        .iter()
        .find(|i| crate::files::same_file(&cal.writes, i))
    {
        return Err(c.error_at(
            "calibration.writes",
            &spec.writes,
            format!(
                "{} is an input of this experiment ({}); the fitted model must go to \
                 another file",
                cal.writes.display(),
                input.display()
            ),
        ));
    }
    if let (Some(rc), Some(writes)) = (&cal.robot, &spec.writes_robot) {
        let mut robot_inputs = inputs;
        robot_inputs.push(model_file);
        if let Some(input) = robot_inputs
            .iter()
            .find(|i| crate::files::same_file(&rc.writes, i))
        {
            return Err(c.error_at(
                "calibration.writes_robot",
                writes,
                format!(
                    "{} is an input of this experiment ({}); the fitted robot must go to \
                     another file",
                    rc.writes.display(),
                    input.display()
                ),
            ));
        }
    }
    Ok(cal)
}

/// Refuses prescribed legs on a path with a velocity step (an action with the constant
/// profile). The planned leg velocity jumps at such an action's ends; following it needs an
/// impulsive leg force, which the acceleration-level (Baumgarte) constraint of the
/// prescribed-leg drive cannot produce, so the legs would leave their prescribed lengths
/// (measured: 0.23 mm on the Table 1 path, 2.2 mm on a fast path) while every back-end agrees
/// to 1e-8 and nothing would warn. The trapezoidal and quintic profiles have continuous
/// velocities and are followed to the solver tolerance; the servo drive and inverse analysis
/// take the constant profile.
fn refuse_velocity_steps_with_prescribed_legs(
    c: &Checker,
    file: &ExperimentFile,
    path: &PlannedPath,
    forward: Option<&ForwardSettings>,
) -> Result<(), InputError> {
    let Some(ForwardSettings {
        drive: ResolvedDrive::PrescribedLegs { .. },
        ..
    }) = forward
    else {
        return Ok(());
    };
    let Some(k) = path
        .actions
        .iter()
        .position(|a| a.profile == Profile::Constant)
    else {
        return Ok(());
    };
    let message = format!(
        "prescribed legs cannot follow action {} ('{}'): its constant (paper) profile steps the \
         speed at the action's ends, which needs an impulsive leg force; the acceleration-level \
         constraint would let the legs drift from their prescribed lengths (0.23 mm on the \
         Table 1 path) without a warning. Give the action a trapezoidal or quintic profile, or \
         use the servo drive",
        k + 1,
        path.actions[k].label
    );
    let baumgarte = file.forward.as_ref().and_then(|f| match &f.drive {
        DriveSpec::PrescribedLegs {
            baumgarte_rate_rad_s,
        } => baumgarte_rate_rad_s.as_ref(),
        _ => None,
    });
    Err(match baumgarte {
        Some(v) => c.error_at("forward.drive.prescribed-legs", v, message),
        None => c.error("forward.drive.prescribed-legs", message),
    })
}

fn resolve_forward(
    c: &Checker,
    path: &Path,
    spec: &ForwardSpec,
    duration: f64,
    actuators: usize,
) -> Result<ForwardSettings, InputError> {
    let drive = match &spec.drive {
        DriveSpec::PrescribedLegs {
            baumgarte_rate_rad_s,
        } => ResolvedDrive::PrescribedLegs {
            baumgarte_rate_rad_s: match baumgarte_rate_rad_s {
                Some(v) => c.bounded(
                    "forward.drive.prescribed-legs.baumgarte_rate_rad_s",
                    v,
                    BOUNDS.baumgarte_rate_rad_s,
                    "rad/s",
                    1.0,
                )?,
                None => 50.0,
            },
        },
        DriveSpec::Servo {
            kp_n_per_mm,
            kd_n_s_per_mm,
        } => ResolvedDrive::Servo {
            kp_n_per_m: c.bounded(
                "forward.drive.servo.kp_n_per_mm",
                kp_n_per_mm,
                BOUNDS.kp_n_per_mm,
                "N/mm",
                1e3,
            )?,
            kd_n_s_per_m: c.bounded(
                "forward.drive.servo.kd_n_s_per_mm",
                kd_n_s_per_mm,
                BOUNDS.kd_n_s_per_mm,
                "N s/mm",
                1e3,
            )?,
        },
        DriveSpec::LegForces { csv } => {
            let file = relative_to(path, &csv.value);
            check_named_file(c, "forward.drive.leg-forces.csv", csv, "leg force", &file)?;
            let table = crate::input::LegForceTable::from_csv(&file, actuators)?;
            let (first, last) = (table.times[0], table.times[table.times.len() - 1]);
            if first > 0.0 || last < duration * (1.0 - 1e-12) {
                return Err(c.error_at(
                    "forward.drive.leg-forces.csv",
                    csv,
                    format!(
                        "the table covers t = {} to {} s but the run lasts 0 to {} s (a table \
                         must cover the whole run; it is not extrapolated)",
                        super::num(first),
                        super::num(last),
                        super::num(duration)
                    ),
                ));
            }
            ResolvedDrive::LegForces { csv: file, table }
        }
    };
    let mut solver = crate::dae::SolverOptions {
        rtol: 1e-6,
        atol: 1e-8,
        ..Default::default()
    };
    if let Some(s) = &spec.solver {
        if let Some(kind) = &s.kind {
            solver.method = kind.value.parse().map_err(|_| {
                c.error_at(
                    "forward.solver.kind",
                    kind,
                    format!(
                        "expected one of bdf, tr-bdf2, esdirk34, ida; got `{}`",
                        kind.value
                    ),
                )
            })?;
            if !solver.method.is_available() {
                return Err(c.error_at(
                    "forward.solver.kind",
                    kind,
                    "`ida` needs a build with SUNDIALS: cargo build --release --features sundials",
                ));
            }
        }
        if let Some(v) = &s.rtol {
            solver.rtol = c.bounded("forward.solver.rtol", v, BOUNDS.rtol, "", 1.0)?;
        }
        if let Some(v) = &s.atol {
            solver.atol = c.bounded("forward.solver.atol", v, BOUNDS.atol, "", 1.0)?;
        }
        if let Some(v) = &s.max_steps_per_s {
            solver.max_steps_per_s = c.in_range(
                "forward.solver.max_steps_per_s",
                v,
                f64::MIN_POSITIVE,
                1e9,
                1.0,
            )?;
        }
        if let Some(v) = &s.max_steps {
            if v.value == 0 {
                return Err(c.error_at("forward.solver.max_steps", v, "expected at least 1"));
            }
            solver.max_steps = Some(v.value);
        }
    }
    let error_estimate = match &spec.error_estimate {
        None => EstimateMode::Auto,
        Some(v) => match v.value.as_str() {
            "auto" => EstimateMode::Auto,
            "always" => EstimateMode::Always,
            "never" => EstimateMode::Never,
            other => {
                return Err(c.error_at(
                    "forward.error_estimate",
                    v,
                    format!("expected one of auto, always, never; got `{other}`"),
                ))
            }
        },
    };
    let max_error = match &spec.max_error {
        None => None,
        Some(v) => {
            if error_estimate == EstimateMode::Never {
                return Err(c.error_at(
                    "forward.max_error",
                    v,
                    "`max_error` needs the error estimate (`error_estimate: never` turns it off)",
                ));
            }
            Some(c.bounded("forward.max_error", v, BOUNDS.rel_tol, "", 1.0)?)
        }
    };
    Ok(ForwardSettings {
        drive,
        solver,
        error_estimate,
        max_error,
    })
}
