//! The `calibration:` section of an experiment: which muscle parameters `reductio calibrate`
//! fits, within which bounds, to which of the experiment's checks.
//!
//! ```yaml
//! calibration:
//!   base_model: ../models/femur-lower-middle-8.yaml            # the uncalibrated model
//!   writes: ../models/femur-lower-middle-8-calibrated.yaml     # the fitted model (both relative
//!                                                              # to the experiment file)
//!   parameters:
//!     - {name: contracture, kind: rest-length-factor, initial: 1.0, min: 0.6, max: 1.2}
//!     - {name: strength, kind: force-factor, initial: 1.0, min: 0.25, max: 4, muscles: [bifemsh_r]}
//!   targets: ["peak rod force at 20 mm of stretch (paper: about 600 N)"]   # check names
//!   tolerance: 0.005        # the fit is reached when every |residual| <= tolerance
//!   max_iterations: 400     # Nelder-Mead iterations
//! ```
//!
//! Every parameter is a dimensionless multiplicative factor (1 = the base model's value) on one
//! group of Hill constants, applied to the named muscles or, without `muscles`, to all of them;
//! or, kind `support-offset-factor`, on the robot's fixing-support offset (the vector from the
//! fracture site to the robot frame, see [`crate::config::robot`]). A robot parameter needs
//! `base_robot` and `writes_robot` (the robot file it starts from and the fitted robot file
//! `reductio calibrate` writes; the experiment's `robot:` then names the latter):
//!
//! ```yaml
//!   base_robot: ../models/hexapod-support-arm.yaml
//!   writes_robot: ../models/hexapod-support-arm-identified.yaml
//!   parameters:
//!     - {name: support, kind: support-offset-factor, initial: 1.0, min: 0.4, max: 1.6}
//! ```
//! Factors of several parameters on the same constant of the same muscle multiply. A target is a
//! `peak-leg-force` or `peak-muscle-force` check of the experiment; its residual is
//! `(measured - target_n) / target_n`.

use super::model::Model;
use super::robot::{load_robot, Robot};
use super::Checker;
use crate::error::InputError;
use crate::muscle::MuscleParameters;
use serde::{Deserialize, Serialize};
use serde_saphyr::Spanned;
use std::path::PathBuf;

/// The section as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationSpec {
    /// The model whose constants are fitted, relative to the experiment file.
    pub base_model: Spanned<String>,
    /// Where `reductio calibrate` writes the fitted model, relative to the experiment file.
    pub writes: Spanned<String>,
    /// The fitted parameters (at least one).
    pub parameters: Spanned<Vec<ParameterSpec>>,
    /// Names of the checks whose residuals are driven to zero (at least one).
    pub targets: Spanned<Vec<Spanned<String>>>,
    /// Largest acceptable |residual| (dimensionless), > 0.
    pub tolerance: Spanned<f64>,
    /// Iteration cap of the optimizer, >= 1 (default 400).
    #[serde(default)]
    pub max_iterations: Option<Spanned<u64>>,
    /// The robot a `support-offset-factor` applies to, relative to the experiment file.
    #[serde(default)]
    pub base_robot: Option<Spanned<String>>,
    /// Where `reductio calibrate` writes the fitted robot, relative to the experiment file.
    #[serde(default)]
    pub writes_robot: Option<Spanned<String>>,
}

/// One fitted parameter as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParameterSpec {
    /// Name, unique in the section.
    pub name: Spanned<String>,
    /// What it scales.
    pub kind: ParameterKind,
    /// Start value (dimensionless), within `[min, max]`.
    pub initial: Spanned<f64>,
    /// Lower bound (dimensionless), > 0.
    pub min: Spanned<f64>,
    /// Upper bound (dimensionless), > `min`.
    pub max: Spanned<f64>,
    /// Muscles it applies to (default: every muscle of the model).
    #[serde(default)]
    pub muscles: Option<Spanned<Vec<String>>>,
}

/// The group of Hill constants a factor scales.
#[derive(Debug, Deserialize, Serialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum ParameterKind {
    /// Optimal fibre length `L0` and tendon slack length `L_ts` together: a contracture or
    /// shortening factor (< 1: the musculotendon unit is shorter than the cadaver value, as after
    /// a shortened, overriding fracture).
    RestLengthFactor,
    /// `L0` only (the fibres' share of the rest length; sets the strain per mm of stretch).
    FibreLengthFactor,
    /// `L_ts` only (moves the length at which the muscle becomes taut).
    TendonSlackFactor,
    /// Maximum isometric force `F0` (muscle size or strength).
    ForceFactor,
    /// The robot's fixing-support offset `o` (the fracture site to the robot frame): the
    /// length of the support arm, direction kept.
    SupportOffsetFactor,
}

impl ParameterKind {
    /// The YAML name.
    pub fn name(self) -> &'static str {
        match self {
            ParameterKind::RestLengthFactor => "rest-length-factor",
            ParameterKind::FibreLengthFactor => "fibre-length-factor",
            ParameterKind::TendonSlackFactor => "tendon-slack-factor",
            ParameterKind::ForceFactor => "force-factor",
            ParameterKind::SupportOffsetFactor => "support-offset-factor",
        }
    }

    /// Whether it scales a robot quantity (not a muscle constant).
    pub fn is_robot(self) -> bool {
        matches!(self, ParameterKind::SupportOffsetFactor)
    }

    /// Apply `factor` to one muscle's constants.
    pub fn apply(self, p: &mut MuscleParameters, factor: f64) {
        match self {
            ParameterKind::RestLengthFactor => {
                p.optimal_fibre_length_m *= factor;
                p.tendon_slack_length_m *= factor;
            }
            ParameterKind::FibreLengthFactor => p.optimal_fibre_length_m *= factor,
            ParameterKind::TendonSlackFactor => p.tendon_slack_length_m *= factor,
            ParameterKind::ForceFactor => p.max_isometric_force_n *= factor,
            ParameterKind::SupportOffsetFactor => {}
        }
    }
}

/// A resolved parameter.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Parameter {
    /// Name.
    pub name: String,
    /// What it scales.
    pub kind: ParameterKind,
    /// Start value (dimensionless).
    pub initial: f64,
    /// Lower bound (dimensionless).
    pub min: f64,
    /// Upper bound (dimensionless).
    pub max: f64,
    /// Muscles it applies to; `None` = all.
    pub muscles: Option<Vec<String>>,
}

impl Parameter {
    /// Whether it applies to the muscle called `name`.
    pub fn applies_to(&self, name: &str) -> bool {
        self.muscles
            .as_ref()
            .is_none_or(|list| list.iter().any(|m| m == name))
    }

    /// `all` or the comma-separated muscle list.
    pub fn scope(&self) -> String {
        if self.kind.is_robot() {
            return "robot (fixing support)".to_string();
        }
        match &self.muscles {
            None => "all".to_string(),
            Some(list) => list.join(", "),
        }
    }
}

/// Apply the robot parameters among `values` (one per parameter, in order) to a copy of `robot`:
/// a `support-offset-factor` k places the joints with the support offset `k o`.
pub fn apply_robot_parameters(robot: &Robot, parameters: &[Parameter], values: &[f64]) -> Robot {
    let mut factor = 1.0;
    let mut any = false;
    for (p, &v) in parameters.iter().zip(values) {
        if p.kind == ParameterKind::SupportOffsetFactor {
            factor *= v;
            any = true;
        }
    }
    match (&robot.fixing_support, any) {
        (Some(s), true) => robot.with_support_offset(s.offset_m.map(|x| x * factor)),
        _ => robot.clone(),
    }
}

/// Apply `values` (one per parameter, in order) to a copy of `model`.
pub fn apply_parameters(model: &Model, parameters: &[Parameter], values: &[f64]) -> Model {
    let mut out = model.clone();
    for m in &mut out.muscles {
        for (p, &v) in parameters.iter().zip(values) {
            if !p.kind.is_robot() && p.applies_to(&m.name) {
                p.kind.apply(&mut m.parameters, v);
            }
        }
    }
    out
}

/// A resolved calibration section.
#[derive(Debug, Clone, Serialize)]
pub struct Calibration {
    /// The base model's file.
    pub base_model_file: PathBuf,
    /// The base model.
    #[serde(skip)]
    pub base_model: Model,
    /// Where the fitted model goes.
    pub writes: PathBuf,
    /// The parameters.
    pub parameters: Vec<Parameter>,
    /// Indices into the experiment's checks.
    pub targets: Vec<usize>,
    /// Largest acceptable |residual|.
    pub tolerance: f64,
    /// Iteration cap.
    pub max_iterations: u64,
    /// The robot the robot parameters apply to, with its file and the fitted robot's file.
    #[serde(skip)]
    pub robot: Option<RobotCalibration>,
}

/// The robot side of a calibration.
#[derive(Debug, Clone)]
pub struct RobotCalibration {
    /// The base robot's file.
    pub base_robot_file: PathBuf,
    /// The base robot.
    pub base_robot: Robot,
    /// Where the fitted robot goes.
    pub writes: PathBuf,
}

/// What a target may be: the name and kind of each declared check, in order.
pub struct CheckCatalogue<'a> {
    /// `(name, is a value check)` for each check.
    pub checks: Vec<(&'a str, bool)>,
}

/// Check and resolve the section. `load_base` reads the base model (given its resolved path).
pub fn resolve_calibration(
    c: &Checker,
    experiment_file: &std::path::Path,
    spec: &CalibrationSpec,
    catalogue: &CheckCatalogue,
    load_base: impl FnOnce(&std::path::Path) -> Result<Model, InputError>,
) -> Result<Calibration, InputError> {
    let base_model_file = super::relative_to(experiment_file, &spec.base_model.value);
    if !base_model_file.is_file() {
        return Err(c.error_at(
            "calibration.base_model",
            &spec.base_model,
            format!("model file {} not found", base_model_file.display()),
        ));
    }
    if spec.writes.value.trim().is_empty() {
        return Err(c.error_at(
            "calibration.writes",
            &spec.writes,
            "expected the path of the model file to write",
        ));
    }
    let writes = super::relative_to(experiment_file, &spec.writes.value);
    if crate::files::same_file(&writes, &base_model_file) {
        return Err(c.error_at(
            "calibration.writes",
            &spec.writes,
            "the fitted model must not overwrite the base model",
        ));
    }
    let base_model = load_base(&base_model_file)?;

    if spec.parameters.value.is_empty() {
        return Err(c.error_at(
            "calibration.parameters",
            &spec.parameters,
            "expected at least one parameter",
        ));
    }
    let mut parameters: Vec<Parameter> = Vec::new();
    for (i, p) in spec.parameters.value.iter().enumerate() {
        let f = |key: &str| format!("calibration.parameters[{i}].{key}");
        c.new_name(
            &f("name"),
            &p.name,
            "parameter",
            parameters.iter().map(|o| o.name.as_str()),
        )?;
        let min = c.positive(&f("min"), &p.min, 1.0)?;
        let max = p.max.value;
        if max <= min {
            return Err(c.error_at(
                &f("max"),
                &p.max,
                format!("expected a bound > min ({min}), got {max}"),
            ));
        }
        let initial = p.initial.value;
        if !(min..=max).contains(&initial) {
            return Err(c.error_at(
                &f("initial"),
                &p.initial,
                format!("expected a start value in [{min}, {max}], got {initial}"),
            ));
        }
        if p.kind.is_robot() {
            if let Some(list) = &p.muscles {
                return Err(c.error_at(
                    &f("muscles"),
                    list,
                    "a robot parameter applies to no muscle: leave `muscles` out",
                ));
            }
        }
        let muscles = match &p.muscles {
            None => None,
            Some(list) => {
                if list.value.is_empty() {
                    return Err(c.error_at(
                        &f("muscles"),
                        list,
                        "expected at least one muscle (leave the key out for all muscles)",
                    ));
                }
                for name in &list.value {
                    if base_model.muscle_index(name).is_none() {
                        return Err(c.error_at(
                            &f("muscles"),
                            list,
                            format!("no muscle named '{name}' in the base model"),
                        ));
                    }
                }
                Some(list.value.clone())
            }
        };
        parameters.push(Parameter {
            name: p.name.value.clone(),
            kind: p.kind,
            initial,
            min,
            max,
            muscles,
        });
    }

    if spec.targets.value.is_empty() {
        return Err(c.error_at(
            "calibration.targets",
            &spec.targets,
            "expected at least one target check",
        ));
    }
    let mut targets: Vec<usize> = Vec::new();
    for (i, t) in spec.targets.value.iter().enumerate() {
        let field = format!("calibration.targets[{i}]");
        let k = catalogue
            .checks
            .iter()
            .position(|(name, _)| *name == t.value)
            .ok_or_else(|| c.error_at(&field, t, format!("no check named '{}'", t.value)))?;
        if !catalogue.checks[k].1 {
            return Err(c.error_at(
                &field,
                t,
                "a target must be a peak-leg-force or peak-muscle-force check",
            ));
        }
        if targets.contains(&k) {
            return Err(c.error_at(&field, t, "duplicate target"));
        }
        targets.push(k);
    }
    let tolerance = c.positive("calibration.tolerance", &spec.tolerance, 1.0)?;
    let max_iterations = match &spec.max_iterations {
        None => 400,
        Some(v) if v.value >= 1 => v.value,
        Some(v) => {
            return Err(c.error_at(
                "calibration.max_iterations",
                v,
                "expected at least 1 iteration",
            ))
        }
    };
    let has_robot = parameters.iter().any(|p| p.kind.is_robot());
    let robot =
        match (&spec.base_robot, &spec.writes_robot, has_robot) {
            (Some(base), Some(robot_writes), true) => {
                let base_robot_file = super::relative_to(experiment_file, &base.value);
                if !base_robot_file.is_file() {
                    return Err(c.error_at(
                        "calibration.base_robot",
                        base,
                        format!("robot file {} not found", base_robot_file.display()),
                    ));
                }
                let writes_path = super::relative_to(experiment_file, &robot_writes.value);
                if robot_writes.value.trim().is_empty()
                    || crate::files::same_file(&writes_path, &base_robot_file)
                    || crate::files::same_file(&writes_path, &writes)
                {
                    return Err(c.error_at(
                        "calibration.writes_robot",
                        robot_writes,
                        "expected a robot file to write, other than the base robot and the fitted \
                         model",
                    ));
                }
                let base_robot = load_robot(&base_robot_file)?;
                if base_robot.fixing_support.is_none() {
                    return Err(c.error_at(
                        "calibration.base_robot",
                        base,
                        "a support-offset-factor needs a robot with a `fixing_support`",
                    ));
                }
                Some(RobotCalibration {
                    base_robot_file,
                    base_robot,
                    writes: writes_path,
                })
            }
            (None, _, true) => return Err(c.error(
                "calibration.base_robot",
                "a robot parameter (support-offset-factor) needs `base_robot` and `writes_robot`",
            )),
            (Some(_), None, true) => {
                return Err(c.error(
                    "calibration.writes_robot",
                    "a robot parameter (support-offset-factor) needs `writes_robot`",
                ))
            }
            (Some(v), _, false) | (None, Some(v), false) => {
                return Err(c.error_at(
                    "calibration.base_robot",
                    v,
                    "`base_robot`/`writes_robot` without a robot parameter (support-offset-factor)",
                ))
            }
            (None, None, false) => None,
        };
    Ok(Calibration {
        robot,
        base_model_file,
        base_model,
        writes,
        parameters,
        targets,
        tolerance,
        max_iterations,
    })
}
