//! The study file: which experiment, which parameters vary and how, which limits to count.
//!
//! ```yaml
//! name: paper-table1-population
//! experiment: ../paper-table1.yaml       # relative to this file; analysis: inverse (forward: `sensitivity` only)
//! seed: 2015
//! parameters:
//!   - name: lts                          # label, unique
//!     parameter: tendon_slack_length     # see the catalogue below
//!     muscles: all                       # or a list of names (muscle parameters only; default all)
//!     draw: per-muscle                   # one draw per muscle, or `shared` (default): one for all
//!     factor: {normal: {mean: 1.0, sd: 0.02, min: 0.9, max: 1.1}}   # multiplies the model value
//!   - name: fixation-y
//!     parameter: fixation_y
//!     offset: {uniform: {min: -5, max: 5}}  # adds, in the parameter's unit (mm here)
//!   - name: tendon-strain
//!     parameter: law.tendon_strain_at_f0  # a parameter of the muscles' law (its registry key)
//!     factor: {normal: {mean: 1, sd: 0.1, min: 0.5, max: 1.5}}  # must stay in the law's bounds
//!   - name: base-y
//!     parameter: base_joint_y
//!     joints: [1, 2]                     # 1-based legs (robot joint parameters only; default all)
//!     draw: per-joint                    # one draw per listed leg, or `shared` (default)
//!     offset: {normal: {mean: 0, sd: 0.5}}  # mm
//! correlations:                          # optional Gaussian copulas
//!   - {parameters: [lts, l0], matrix: [[1, 0.5], [0.5, 1]]}
//! limits:                                # besides the robot's own limits
//!   - leg-force: {name: "rod force above 300 N", max_n: 300}
//!   - muscle-force: {name: "bifemsh_r above 250 N", max_n: 250, muscle: bifemsh_r}
//! ```
//!
//! Distributions: `normal: {mean, sd, min?, max?}`, `log-normal: {median, sigma, min?, max?}`
//! (`sigma` of `ln x`), `uniform: {min, max}`; `min`/`max` truncate.
//!
//! | parameter | what | unit of an offset | factor |
//! |---|---|---|---|
//! | `max_isometric_force` | `F0` per muscle | N | yes |
//! | `optimal_fibre_length` | `L0` per muscle | mm | yes |
//! | `tendon_slack_length` | `L_ts` per muscle | mm | yes |
//! | `pennation_angle` | `α0` per muscle | deg | yes |
//! | `fixed_path_length` | path length outside the fracture gap | mm | yes |
//! | `proximal_x`, `_y`, `_z` | proximal load point, in B | mm | no |
//! | `distal_x`, `_y`, `_z` | distal load point, in A | mm | no |
//! | `fixation_x`, `_y`, `_z` | where the fragment is fixed on the platform: everything fixed to the distal fragment moves by it, in A | mm | no |
//! | `body_mass` | moving-body mass | kg | yes |
//! | `body_com_x`, `_y`, `_z` | moving-body centre of mass, in A | mm | no |
//! | `base_joint_x`, `_y`, `_z` | base joints `b_i` of the listed legs, in B (Eq. 9) | mm | no |
//! | `platform_joint_x`, `_y`, `_z` | platform joints `a_i` of the listed legs, in A (Eq. 9) | mm | no |
//! | `base_radius`, `platform_radius` | the radial (Y, Z) coordinates of the listed legs' base or platform joints (X is the bone axis; the report's "robot radii") | - | only |
//! | `law.KEY` | the parameter `KEY` of the listed muscles' law ([`crate::muscle::registry`], e.g. `law.fibre_damping`, `law.tendon_strain_at_f0`, `law.damping_n_s_per_m`) | the key's unit (SI) | yes |
//!
//! A fixation offset `δ` (in A) moves everything fixed to the distal fragment relative to the
//! robot platform: a straight muscle's distal load point `d`, and every path point in frame A
//! and the centre of every wrap cylinder in frame A of a wrapped muscle (the cylinder's axes do
//! not rotate); points and cylinders in B stay. It applies to straight and wrapped models alike.
//! The per-muscle load-point parameters (`proximal_*`, `distal_*`) apply to straight-line
//! muscles only: on a wrapped muscle they are refused at load, since its path is its whole point
//! list and surface and which of its points they would move is ambiguous.
//!
//! A law parameter must be a parameter of every listed muscle's law (else exit 2, listing the
//! keys the laws have), and its distribution must keep every draw inside the key's bounds: the
//! ends of the draws' range (the truncation bounds, a uniform's ends, a normal's infinite
//! tails, a log-normal's 0), applied to each listed muscle's nominal value, are checked against
//! the registry's bounds at load, and a distribution that can leave them is refused (exit 2:
//! truncate it with `min`/`max`), not clamped. Several parameters on one quantity are checked
//! one by one; their combined draw is checked per patient, and a patient outside the bounds is
//! a failed sample (recorded, not run).
//!
//! Robot joint parameters need a Stewart platform (every study does). A study that varies them
//! gives each patient its own joints ([`Patient::robot`]), and the Monte Carlo engine computes
//! each patient's leg kinematics per sample (the general path, [`super::engine`]); a study
//! without them keeps the kinematics tabulated once per study. Their local sensitivities are
//! exact for inverse runs; forward runs refuse them ([`crate::sensitivity::forward`]).
//!
//! Several parameters on the same quantity apply in declaration order.

use crate::config::experiment::{load_experiment, Analysis, Check, Experiment};
use crate::config::model::Model;
use crate::config::{read_yaml, relative_to, Checker};
use crate::error::InputError;
use crate::mechanics::rigid_body::MassProperties;
use crate::mechanics::stewart::StewartGeometry;
use serde::{Deserialize, Serialize};
use serde_saphyr::Spanned;
use std::path::{Path, PathBuf};

use super::distribution::{Distribution, Marginal, Stream};

/// The study file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyFile {
    /// Name (default: the file stem).
    #[serde(default)]
    pub name: Option<String>,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// The experiment, relative to the study file.
    pub experiment: Spanned<String>,
    /// Seed of every draw.
    pub seed: Spanned<u64>,
    /// The varied parameters (at least one).
    pub parameters: Spanned<Vec<ParameterSpec>>,
    /// Correlated groups.
    #[serde(default)]
    pub correlations: Vec<CorrelationSpec>,
    /// Extra limits.
    #[serde(default)]
    pub limits: Vec<LimitSpec>,
}

/// One varied parameter as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParameterSpec {
    /// Label.
    pub name: Spanned<String>,
    /// Catalogue name.
    pub parameter: Spanned<String>,
    /// `all` or a list of muscle names.
    #[serde(default)]
    pub muscles: Option<Spanned<MusclesSpec>>,
    /// `all` or a list of 1-based legs (robot joint parameters only; default all).
    #[serde(default)]
    pub joints: Option<Spanned<JointsSpec>>,
    /// `shared`, `per-muscle` or `per-joint`.
    #[serde(default)]
    pub draw: Option<Spanned<DrawMode>>,
    /// A multiplicative factor's distribution (dimensionless).
    #[serde(default)]
    pub factor: Option<Spanned<DistributionSpec>>,
    /// An additive offset's distribution (the parameter's unit).
    #[serde(default)]
    pub offset: Option<Spanned<DistributionSpec>>,
}

/// `all` or names.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub enum MusclesSpec {
    /// `all`.
    Word(String),
    /// Names.
    List(Vec<String>),
}

/// `all` or 1-based legs.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub enum JointsSpec {
    /// `all`.
    Word(String),
    /// Legs, 1-based.
    List(Vec<i64>),
}

/// Whether the listed muscles (or joints) share one draw.
#[derive(Debug, Deserialize, Serialize, Clone, Copy, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum DrawMode {
    /// One draw applied to every listed muscle (a group factor, e.g. "every L_ts").
    #[default]
    Shared,
    /// An independent draw per listed muscle.
    PerMuscle,
    /// An independent draw per listed robot joint (leg).
    PerJoint,
}

/// A distribution as written.
#[derive(Debug, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DistributionSpec {
    /// `{mean, sd, min?, max?}`.
    Normal(NormalSpec),
    /// `{median, sigma, min?, max?}`.
    LogNormal(LogNormalSpec),
    /// `{min, max}`.
    Uniform(UniformSpec),
}

/// Normal.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NormalSpec {
    /// Mean.
    pub mean: Spanned<f64>,
    /// Standard deviation, >= 0.
    pub sd: Spanned<f64>,
    /// Truncation lower bound.
    #[serde(default)]
    pub min: Option<Spanned<f64>>,
    /// Truncation upper bound.
    #[serde(default)]
    pub max: Option<Spanned<f64>>,
}

/// Log-normal.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LogNormalSpec {
    /// Median, > 0.
    pub median: Spanned<f64>,
    /// Standard deviation of `ln x`, >= 0.
    pub sigma: Spanned<f64>,
    /// Truncation lower bound.
    #[serde(default)]
    pub min: Option<Spanned<f64>>,
    /// Truncation upper bound.
    #[serde(default)]
    pub max: Option<Spanned<f64>>,
}

/// Uniform.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UniformSpec {
    /// Lower end.
    pub min: Spanned<f64>,
    /// Upper end, >= min.
    pub max: Spanned<f64>,
}

/// A correlated group as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CorrelationSpec {
    /// Parameter labels (at least two).
    pub parameters: Spanned<Vec<String>>,
    /// Correlation matrix of their normal scores: symmetric, unit diagonal, positive definite.
    pub matrix: Spanned<Vec<Vec<f64>>>,
}

/// A limit as written.
#[derive(Debug, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LimitSpec {
    /// Any leg force magnitude above `max_n`.
    LegForce(ForceLimitSpec),
    /// A muscle force (the named one, or any) above `max_n`.
    MuscleForce(ForceLimitSpec),
}

/// A force limit as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForceLimitSpec {
    /// Name.
    pub name: String,
    /// Threshold (N), > 0.
    pub max_n: Spanned<f64>,
    /// Muscle (muscle-force only; default any).
    #[serde(default)]
    pub muscle: Option<Spanned<String>>,
}

/// What a parameter changes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Target {
    /// `F0` (N).
    MaxIsometricForce,
    /// `L0` (m).
    OptimalFibreLength,
    /// `L_ts` (m).
    TendonSlackLength,
    /// `α0` (rad).
    PennationAngle,
    /// Fixed path length (m).
    FixedPathLength,
    /// Proximal point coordinate (m), axis 0..3.
    Proximal(usize),
    /// Distal point coordinate (m), axis 0..3.
    Distal(usize),
    /// Fixation offset of everything fixed to the distal fragment (m), axis 0..3 (module docs).
    Fixation(usize),
    /// Moving-body mass (kg).
    BodyMass,
    /// Moving-body centre of mass (m), axis 0..3.
    BodyCom(usize),
    /// Base joints `b_i` (m, in B), axis 0..3.
    BaseJoint(usize),
    /// Platform joints `a_i` (m, in A), axis 0..3.
    PlatformJoint(usize),
    /// Radial (Y, Z) coordinates of the base joints (a factor).
    BaseRadius,
    /// Radial (Y, Z) coordinates of the platform joints (a factor).
    PlatformRadius,
    /// A parameter of the muscle's law, by its registry key ([`crate::muscle::ParameterInfo`]),
    /// in its SI unit (`law.fibre_damping`).
    Law(&'static str),
}

const AXES: [&str; 3] = ["x", "y", "z"];

/// The catalogue prefix of a law parameter (`law.fibre_damping`).
const LAW_PREFIX: &str = "law.";

impl Target {
    /// From the catalogue name; `law.KEY` for any key a registered law declares (whether the
    /// muscles' own laws have it is checked by the caller).
    fn parse(name: &str) -> Option<Self> {
        if let Some(key) = name.strip_prefix(LAW_PREFIX) {
            return crate::muscle::registry::LAWS
                .iter()
                .flat_map(|l| l.parameters)
                .find(|p| p.key == key)
                .map(|p| Target::Law(p.key));
        }
        let axis = |prefix: &str| {
            name.strip_prefix(prefix)
                .and_then(|a| AXES.iter().position(|x| *x == a))
        };
        Some(match name {
            "max_isometric_force" => Target::MaxIsometricForce,
            "optimal_fibre_length" => Target::OptimalFibreLength,
            "tendon_slack_length" => Target::TendonSlackLength,
            "pennation_angle" => Target::PennationAngle,
            "fixed_path_length" => Target::FixedPathLength,
            "body_mass" => Target::BodyMass,
            "base_radius" => Target::BaseRadius,
            "platform_radius" => Target::PlatformRadius,
            _ => {
                if let Some(a) = axis("proximal_") {
                    Target::Proximal(a)
                } else if let Some(a) = axis("distal_") {
                    Target::Distal(a)
                } else if let Some(a) = axis("fixation_") {
                    Target::Fixation(a)
                } else if let Some(a) = axis("body_com_") {
                    Target::BodyCom(a)
                } else if let Some(a) = axis("base_joint_") {
                    Target::BaseJoint(a)
                } else if let Some(a) = axis("platform_joint_") {
                    Target::PlatformJoint(a)
                } else {
                    return None;
                }
            }
        })
    }

    /// Every catalogue name, for messages.
    fn catalogue() -> &'static str {
        "max_isometric_force, optimal_fibre_length, tendon_slack_length, pennation_angle, \
         fixed_path_length, proximal_x/_y/_z, distal_x/_y/_z, fixation_x/_y/_z, body_mass, \
         body_com_x/_y/_z, base_joint_x/_y/_z, platform_joint_x/_y/_z, base_radius, \
         platform_radius, law.KEY (a parameter of the muscles' law)"
    }

    /// Whether it is a per-muscle quantity.
    pub fn is_muscle(self) -> bool {
        !matches!(
            self,
            Target::Fixation(_) | Target::BodyMass | Target::BodyCom(_)
        ) && !self.is_joint()
    }

    /// Whether it moves robot joints (per leg).
    pub fn is_joint(self) -> bool {
        matches!(
            self,
            Target::BaseJoint(_)
                | Target::PlatformJoint(_)
                | Target::BaseRadius
                | Target::PlatformRadius
        )
    }

    /// Whether a factor makes sense (a positive magnitude, not a coordinate).
    fn takes_factor(self) -> bool {
        !matches!(
            self,
            Target::Proximal(_)
                | Target::Distal(_)
                | Target::Fixation(_)
                | Target::BodyCom(_)
                | Target::BaseJoint(_)
                | Target::PlatformJoint(_)
        )
    }

    /// Whether an offset makes sense (a radius is scaled, not moved).
    fn takes_offset(self) -> bool {
        !matches!(self, Target::BaseRadius | Target::PlatformRadius)
    }

    /// The catalogue name (`tendon_slack_length`, `fixation_y`).
    pub fn catalogue_name(self) -> String {
        match self {
            Target::MaxIsometricForce => "max_isometric_force".into(),
            Target::OptimalFibreLength => "optimal_fibre_length".into(),
            Target::TendonSlackLength => "tendon_slack_length".into(),
            Target::PennationAngle => "pennation_angle".into(),
            Target::FixedPathLength => "fixed_path_length".into(),
            Target::BodyMass => "body_mass".into(),
            Target::Proximal(a) => format!("proximal_{}", AXES[a]),
            Target::Distal(a) => format!("distal_{}", AXES[a]),
            Target::Fixation(a) => format!("fixation_{}", AXES[a]),
            Target::BodyCom(a) => format!("body_com_{}", AXES[a]),
            Target::BaseJoint(a) => format!("base_joint_{}", AXES[a]),
            Target::PlatformJoint(a) => format!("platform_joint_{}", AXES[a]),
            Target::BaseRadius => "base_radius".into(),
            Target::PlatformRadius => "platform_radius".into(),
            Target::Law(key) => format!("{LAW_PREFIX}{key}"),
        }
    }

    /// SI per unit of a written offset (a law parameter's offset is in its registry unit, SI).
    pub fn offset_scale(self) -> f64 {
        match self {
            Target::MaxIsometricForce | Target::BodyMass | Target::Law(_) => 1.0,
            Target::PennationAngle => 1f64.to_radians(),
            _ => 1e-3,
        }
    }
}

/// Factor or offset.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// `x · v`.
    Factor,
    /// `x + v · unit`.
    Offset,
}

/// A resolved parameter.
#[derive(Debug, Clone, Serialize)]
pub struct Parameter {
    /// Label.
    pub name: String,
    /// What it changes.
    pub target: Target,
    /// How.
    pub mode: Mode,
    /// Muscles (indices into the model) it applies to; empty for robot and fixation targets.
    pub muscles: Vec<usize>,
    /// Robot legs (0-based) whose joints it moves; empty unless a joint target (and then not
    /// written, so outputs of studies without joints are as before).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub joints: Vec<usize>,
    /// Shared or per muscle.
    pub draw: DrawMode,
    /// Distribution of the factor or offset.
    pub distribution: Distribution,
}

/// One scalar draw: a parameter, or one muscle's share of a per-muscle parameter.
#[derive(Debug, Clone, Serialize)]
pub struct Scalar {
    /// `name` or `name[muscle]`.
    pub label: String,
    /// Index into [`Study::parameters`].
    pub parameter: usize,
    /// Muscles this draw applies to.
    pub muscles: Vec<usize>,
    /// Robot legs (0-based) this draw applies to (not written when empty).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub joints: Vec<usize>,
}

/// A correlated set of scalars and the Cholesky factor of their correlation.
#[derive(Debug, Clone)]
pub struct Copula {
    /// Scalar indices.
    pub members: Vec<usize>,
    /// Lower-triangular `L`, `L Lᵀ = ρ`, row-major.
    pub cholesky: Vec<Vec<f64>>,
}

/// A counted limit.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum LimitKind {
    /// Some |leg force| above (N).
    LegForce(f64),
    /// A muscle force above (N); `None`: any muscle.
    MuscleForce(f64, Option<usize>),
    /// A leg outside `[min, max]` (m).
    LegStroke(f64, f64),
    /// Jacobian condition number above.
    JacobianCondition(f64),
}

/// A named limit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Limit {
    /// Name.
    pub name: String,
    /// What crosses it.
    pub kind: LimitKind,
}

/// A resolved study.
#[derive(Debug, Clone)]
pub struct Study {
    /// The study file.
    pub file: PathBuf,
    /// Name.
    pub name: String,
    /// Free text.
    pub description: String,
    /// The nominal experiment.
    pub experiment: Experiment,
    /// Seed.
    pub seed: u64,
    /// Declared parameters.
    pub parameters: Vec<Parameter>,
    /// Scalar draws, in stream order.
    pub scalars: Vec<Scalar>,
    /// Correlated groups.
    pub copulas: Vec<Copula>,
    /// Limits: the robot's, then the declared ones.
    pub limits: Vec<Limit>,
}

/// Load and check a study file (its experiment must be inverse: Monte Carlo and Sobol runs are
/// inverse dynamics).
pub fn load_study(path: &Path) -> Result<Study, InputError> {
    load(path, false)
}

/// [`load_study`] for `reductio sensitivity`, whose derivatives are also computed for a forward
/// experiment (through the DAE solve, [`crate::sensitivity::forward`]); only the parameters are
/// used, not their distributions.
pub fn load_sensitivity_study(path: &Path) -> Result<Study, InputError> {
    load(path, true)
}

fn load(path: &Path, forward_ok: bool) -> Result<Study, InputError> {
    let file: StudyFile = read_yaml(path)?;
    let c = Checker { file: path };
    let exp_file = relative_to(path, &file.experiment.value);
    if !exp_file.is_file() {
        return Err(c.error_at(
            "experiment",
            &file.experiment,
            format!("experiment file {} not found", exp_file.display()),
        ));
    }
    let experiment = load_experiment(&exp_file)?;
    let inverse = experiment.analysis == Analysis::Inverse;
    if !(inverse || forward_ok) {
        return Err(c.error_at(
            "experiment",
            &file.experiment,
            "a study runs inverse dynamics: the experiment must have `analysis: inverse`",
        ));
    }
    let Some(platform) = experiment.robot.stewart().cloned() else {
        return Err(c.error_at(
            "experiment",
            &file.experiment,
            format!(
                "robot '{}' is a serial arm: a study's limits and bands are the legs' of a \
                 Stewart platform",
                experiment.robot.name
            ),
        ));
    };
    if inverse
        && experiment.model.muscles.iter().any(|m| {
            crate::config::model::build_law(&m.law, m.parameters)
                .states()
                .iter()
                .any(|s| s.kind == crate::muscle::StateKind::Differential)
        })
    {
        return Err(c.error_at(
            "experiment",
            &file.experiment,
            "the model has laws with differential states, which inverse analysis cannot integrate",
        ));
    }
    let model = &experiment.model;

    if file.parameters.value.is_empty() {
        return Err(c.error_at(
            "parameters",
            &file.parameters,
            "expected at least one parameter",
        ));
    }
    let mut parameters: Vec<Parameter> = Vec::new();
    for (i, p) in file.parameters.value.iter().enumerate() {
        let f = |key: &str| format!("parameters[{i}].{key}");
        c.new_name(
            &f("name"),
            &p.name,
            "parameter",
            parameters.iter().map(|o| o.name.as_str()),
        )?;
        let target = Target::parse(&p.parameter.value).ok_or_else(|| {
            let all: Vec<usize> = (0..model.muscles.len()).collect();
            c.error_at(
                &f("parameter"),
                &p.parameter,
                match p.parameter.value.strip_prefix(LAW_PREFIX) {
                    Some(key) => format!("no law parameter '{key}': {}", law_keys(model, &all)),
                    None => format!(
                        "no parameter named '{}' (expected one of: {})",
                        p.parameter.value,
                        Target::catalogue()
                    ),
                },
            )
        })?;
        let muscles = match (&p.muscles, target.is_muscle()) {
            (None, true) => (0..model.muscles.len()).collect(),
            (None, false) => Vec::new(),
            (Some(m), false) => {
                return Err(c.error_at(
                    &f("muscles"),
                    m,
                    format!("'{}' is not a muscle parameter", p.parameter.value),
                ))
            }
            (Some(m), true) => match &m.value {
                MusclesSpec::Word(w) if w == "all" => (0..model.muscles.len()).collect(),
                MusclesSpec::Word(w) => {
                    return Err(c.error_at(
                        &f("muscles"),
                        m,
                        format!("expected `all` or a list of muscle names, got '{w}'"),
                    ))
                }
                MusclesSpec::List(names) => {
                    if names.is_empty() {
                        return Err(c.error_at(&f("muscles"), m, "expected at least one muscle"));
                    }
                    let mut out: Vec<usize> = Vec::new();
                    for n in names {
                        let k = model.muscle_index(n).ok_or_else(|| {
                            c.error_at(
                                &f("muscles"),
                                m,
                                format!("no muscle named '{n}' in the model {}", model.name),
                            )
                        })?;
                        if out.contains(&k) {
                            return Err(c.error_at(
                                &f("muscles"),
                                m,
                                format!("muscle '{n}' listed twice"),
                            ));
                        }
                        out.push(k);
                    }
                    out
                }
            },
        };
        let legs = platform.geometry.leg_count();
        let joints: Vec<usize> = match (&p.joints, target.is_joint()) {
            (None, true) => (0..legs).collect(),
            (None, false) => Vec::new(),
            (Some(j), false) => {
                return Err(c.error_at(
                    &f("joints"),
                    j,
                    format!("'{}' is not a robot joint parameter", p.parameter.value),
                ))
            }
            (Some(j), true) => match &j.value {
                JointsSpec::Word(w) if w == "all" => (0..legs).collect(),
                JointsSpec::Word(w) => {
                    return Err(c.error_at(
                        &f("joints"),
                        j,
                        format!("expected `all` or a list of legs 1..{legs}, got '{w}'"),
                    ))
                }
                JointsSpec::List(list) => {
                    if list.is_empty() {
                        return Err(c.error_at(&f("joints"), j, "expected at least one leg"));
                    }
                    let mut out: Vec<usize> = Vec::new();
                    for &n in list {
                        if n < 1 || n > legs as i64 {
                            return Err(c.error_at(
                                &f("joints"),
                                j,
                                format!("expected legs 1..{legs}, got {n}"),
                            ));
                        }
                        let i = (n - 1) as usize;
                        if out.contains(&i) {
                            return Err(c.error_at(
                                &f("joints"),
                                j,
                                format!("leg {n} listed twice"),
                            ));
                        }
                        out.push(i);
                    }
                    out
                }
            },
        };
        // A law parameter's declared bounds and nominal value, per listed muscle.
        let mut law_nominals = Vec::new();
        if let Target::Law(key) = target {
            for &k in &muscles {
                let Some(found) = law_parameter(&model.muscles[k], key) else {
                    return Err(c.error_at(
                        &f("parameter"),
                        &p.parameter,
                        format!(
                            "muscle '{}' has no law parameter '{key}': {}{}",
                            model.muscles[k].name,
                            law_keys(model, &[k]),
                            if p.muscles.is_none() {
                                "; list under `muscles` only muscles whose law has it"
                            } else {
                                ""
                            }
                        ),
                    ));
                };
                law_nominals.push((k, found));
            }
        }
        // A wrapped muscle's path is its whole point list and surface; its load points only
        // report that path's spanning segment, so moving them would change nothing. (A fixation
        // offset moves the whole A side of the path, module docs.)
        let moves_points = matches!(target, Target::Proximal(_) | Target::Distal(_));
        if let Some(m) = muscles
            .iter()
            .map(|&k| &model.muscles[k])
            .find(|m| moves_points && m.wrapped_path.is_some())
        {
            return Err(c.error_at(
                &f("parameter"),
                &p.parameter,
                format!(
                    "'{}' moves load points, but muscle '{}' wraps: its path is the whole point \
                     list and its surface, which this parameter does not move; list only \
                     straight muscles under `muscles` (a fixation offset moves a wrapped \
                     path's A side)",
                    p.parameter.value, m.name,
                ),
            ));
        }
        let draw = match &p.draw {
            None => DrawMode::Shared,
            Some(d) if d.value == DrawMode::PerMuscle && !target.is_muscle() => {
                return Err(c.error_at(
                    &f("draw"),
                    d,
                    "per-muscle draws apply to muscle parameters only",
                ))
            }
            Some(d) if d.value == DrawMode::PerJoint && !target.is_joint() => {
                return Err(c.error_at(
                    &f("draw"),
                    d,
                    "per-joint draws apply to robot joint parameters only",
                ))
            }
            Some(d) => d.value,
        };
        let (mode, spec, key) = match (&p.factor, &p.offset) {
            (Some(d), None) => (Mode::Factor, d, "factor"),
            (None, Some(d)) => (Mode::Offset, d, "offset"),
            (Some(_), Some(d)) => {
                return Err(c.error_at(
                    &f("offset"),
                    d,
                    "give either `factor` or `offset`, not both",
                ))
            }
            (None, None) => {
                return Err(c.error_at(
                    &f("name"),
                    &p.name,
                    "expected a `factor:` or an `offset:` distribution",
                ))
            }
        };
        if mode == Mode::Factor && !target.takes_factor() {
            return Err(c.error_at(
                &f("factor"),
                spec,
                format!(
                    "'{}' is a coordinate: give an `offset` (mm)",
                    p.parameter.value
                ),
            ));
        }
        if mode == Mode::Offset && !target.takes_offset() {
            return Err(c.error_at(
                &f("offset"),
                spec,
                format!(
                    "'{}' scales the joints' radial (Y, Z) coordinates: give a `factor`",
                    p.parameter.value
                ),
            ));
        }
        let distribution = resolve_distribution(&c, &f(key), spec)?;
        if let Target::Law(law_key) = target {
            for &(k, (info, nominal)) in &law_nominals {
                let m = &model.muscles[k];
                let ends = distribution.range().map(|(x, attained)| {
                    let v = match mode {
                        Mode::Factor if nominal == 0.0 => 0.0,
                        Mode::Factor => nominal * x,
                        Mode::Offset => nominal + x,
                    };
                    (v, attained || (mode == Mode::Factor && nominal == 0.0))
                });
                if !admits_range(info, ends) {
                    let [(lo, a), (hi, b)] = ends;
                    return Err(c.error_at(
                        &f(key),
                        spec,
                        format!(
                            "the draws of {}{law_key} of muscle '{}' (law '{}', nominal \
                             {nominal}{}) range over {}{lo}, {hi}{}, outside the law's bounds {}: truncate \
                             the distribution (`min`, `max`) so that every draw stays inside",
                            LAW_PREFIX,
                            m.name,
                            m.law.law.name,
                            if info.unit == "1" {
                                String::new()
                            } else {
                                format!(" {}", info.unit)
                            },
                            if a { '[' } else { '(' },
                            if b { ']' } else { ')' },
                            info.bounds()
                        ),
                    ));
                }
            }
        }
        parameters.push(Parameter {
            name: p.name.value.clone(),
            target,
            mode,
            muscles,
            joints,
            draw,
            distribution,
        });
    }

    // Scalars in declaration order; a per-muscle parameter expands in its muscle order.
    let mut scalars = Vec::new();
    for (i, p) in parameters.iter().enumerate() {
        match p.draw {
            DrawMode::Shared => scalars.push(Scalar {
                label: p.name.clone(),
                parameter: i,
                muscles: p.muscles.clone(),
                joints: p.joints.clone(),
            }),
            DrawMode::PerMuscle => {
                for &k in &p.muscles {
                    scalars.push(Scalar {
                        label: format!("{}[{}]", p.name, model.muscles[k].name),
                        parameter: i,
                        muscles: vec![k],
                        joints: Vec::new(),
                    })
                }
            }
            DrawMode::PerJoint => {
                for &j in &p.joints {
                    scalars.push(Scalar {
                        label: format!("{}[leg{}]", p.name, j + 1),
                        parameter: i,
                        muscles: Vec::new(),
                        joints: vec![j],
                    })
                }
            }
        }
    }

    let mut copulas = Vec::new();
    let mut grouped: Vec<usize> = Vec::new();
    for (g, spec) in file.correlations.iter().enumerate() {
        let f = |key: &str| format!("correlations[{g}].{key}");
        let names = &spec.parameters.value;
        if names.len() < 2 {
            return Err(c.error_at(
                &f("parameters"),
                &spec.parameters,
                "expected at least two parameters",
            ));
        }
        let mut members = Vec::new();
        for n in names {
            let i = parameters
                .iter()
                .position(|p| p.name == *n)
                .ok_or_else(|| {
                    c.error_at(
                        &f("parameters"),
                        &spec.parameters,
                        format!("no parameter named '{n}' in `parameters`"),
                    )
                })?;
            if grouped.contains(&i) || members.contains(&i) {
                return Err(c.error_at(
                    &f("parameters"),
                    &spec.parameters,
                    format!("parameter '{n}' is already in a correlated group"),
                ));
            }
            members.push(i);
        }
        let first = &parameters[members[0]];
        if members.iter().any(|&i| {
            parameters[i].draw != first.draw
                || (first.draw == DrawMode::PerMuscle && parameters[i].muscles != first.muscles)
                || (first.draw == DrawMode::PerJoint && parameters[i].joints != first.joints)
        }) {
            return Err(c.error_at(
                &f("parameters"),
                &spec.parameters,
                "a correlated group's parameters must all be shared draws, all per-muscle \
                 draws over the same muscles, or all per-joint draws over the same legs",
            ));
        }
        let n = members.len();
        let rho = &spec.matrix.value;
        let bad = |msg: String| c.error_at(&f("matrix"), &spec.matrix, msg);
        if rho.len() != n || rho.iter().any(|r| r.len() != n) {
            return Err(bad(format!("expected a {n} x {n} matrix")));
        }
        for (a, row) in rho.iter().enumerate() {
            if row[a] != 1.0 {
                return Err(bad(format!("expected 1 on the diagonal, got {}", row[a])));
            }
            for (b, &v) in row.iter().enumerate() {
                if v != rho[b][a] || !(-1.0..=1.0).contains(&v) {
                    return Err(bad(
                        "expected a symmetric matrix with entries in [-1, 1]".into()
                    ));
                }
            }
        }
        let m = nalgebra::DMatrix::from_fn(n, n, |a, b| rho[a][b]);
        let l = m
            .cholesky()
            .ok_or_else(|| bad("the matrix is not positive definite".into()))?
            .l();
        let cholesky: Vec<Vec<f64>> = (0..n)
            .map(|a| (0..n).map(|b| l[(a, b)]).collect())
            .collect();
        grouped.extend(&members);
        // One copula per muscle for per-muscle groups, else one.
        let instances = match first.draw {
            DrawMode::PerMuscle => first.muscles.len(),
            DrawMode::PerJoint => first.joints.len(),
            DrawMode::Shared => 1,
        };
        for j in 0..instances {
            let members = members
                .iter()
                .map(|&i| {
                    scalars
                        .iter()
                        .enumerate()
                        .filter(|(_, s)| s.parameter == i)
                        .nth(j)
                        .map_or(0, |(s, _)| s)
                })
                .collect();
            copulas.push(Copula {
                members,
                cholesky: cholesky.clone(),
            });
        }
    }

    let r = &experiment.robot;
    let [min_leg, max_leg] = platform.stroke_m;
    let mut limits = vec![
        Limit {
            name: format!("robot leg force limit ({} N)", platform.max_force_n),
            kind: LimitKind::LegForce(platform.max_force_n),
        },
        Limit {
            name: format!(
                "robot leg stroke ([{}, {}] mm)",
                min_leg * 1e3,
                max_leg * 1e3
            ),
            kind: LimitKind::LegStroke(min_leg, max_leg),
        },
        Limit {
            name: format!("Jacobian condition limit ({})", r.max_jacobian_condition),
            kind: LimitKind::JacobianCondition(r.max_jacobian_condition),
        },
    ];
    for (i, l) in file.limits.iter().enumerate() {
        let (spec, muscle_limit) = match l {
            LimitSpec::LegForce(s) => (s, false),
            LimitSpec::MuscleForce(s) => (s, true),
        };
        let f = |key: &str| format!("limits[{i}].{key}");
        let max = c.positive(&f("max_n"), &spec.max_n, 1.0)?;
        if limits.iter().any(|o| o.name == spec.name) || spec.name.trim().is_empty() {
            return Err(c.error_at(
                &f("max_n"),
                &spec.max_n,
                format!("limit name '{}' is empty or used twice", spec.name),
            ));
        }
        let kind = match (&spec.muscle, muscle_limit) {
            (Some(m), false) => {
                return Err(c.error_at(&f("muscle"), m, "a leg-force limit names no muscle"))
            }
            (None, false) => LimitKind::LegForce(max),
            (None, true) => LimitKind::MuscleForce(max, None),
            (Some(m), true) => LimitKind::MuscleForce(
                max,
                Some(model.muscle_index(&m.value).ok_or_else(|| {
                    c.error_at(&f("muscle"), m, format!("no muscle named '{}'", m.value))
                })?),
            ),
        };
        limits.push(Limit {
            name: spec.name.clone(),
            kind,
        });
    }

    let name = file.name.clone().unwrap_or_else(|| {
        path.file_stem()
            .map_or("study".into(), |s| s.to_string_lossy().into_owned())
    });
    Ok(Study {
        file: path.to_path_buf(),
        name,
        description: file.description.clone(),
        experiment,
        seed: file.seed.value,
        parameters,
        scalars,
        copulas,
        limits,
    })
}

fn resolve_distribution(
    c: &Checker,
    field: &str,
    spec: &Spanned<DistributionSpec>,
) -> Result<Distribution, InputError> {
    let bound = |b: &Option<Spanned<f64>>, inf: f64| b.as_ref().map_or(inf, |v| v.value);
    let empty = |at: &Spanned<DistributionSpec>| {
        c.error_at(
            field,
            at,
            "the truncation bounds exclude every value of the distribution",
        )
    };
    let (marginal, lower, upper) = match &spec.value {
        DistributionSpec::Normal(n) => {
            let sd = c.non_negative(&format!("{field}.normal.sd"), &n.sd, 1.0)?;
            (
                Marginal::Normal {
                    mean: n.mean.value,
                    sd,
                },
                bound(&n.min, f64::NEG_INFINITY),
                bound(&n.max, f64::INFINITY),
            )
        }
        DistributionSpec::LogNormal(n) => {
            let median = c.positive(&format!("{field}.log-normal.median"), &n.median, 1.0)?;
            let sigma = c.non_negative(&format!("{field}.log-normal.sigma"), &n.sigma, 1.0)?;
            (
                Marginal::LogNormal { median, sigma },
                bound(&n.min, f64::NEG_INFINITY),
                bound(&n.max, f64::INFINITY),
            )
        }
        DistributionSpec::Uniform(u) => {
            if u.max.value < u.min.value {
                return Err(c.error_at(
                    &format!("{field}.uniform.max"),
                    &u.max,
                    format!("expected max >= min ({}), got {}", u.min.value, u.max.value),
                ));
            }
            (
                Marginal::Uniform {
                    min: u.min.value,
                    max: u.max.value,
                },
                f64::NEG_INFINITY,
                f64::INFINITY,
            )
        }
    };
    Distribution::new(marginal, lower, upper).map_err(|_| empty(spec))
}

/// The registry entry and nominal value of `muscle`'s law parameter `key`, if its law has it.
fn law_parameter(
    muscle: &crate::config::model::ResolvedMuscle,
    key: &str,
) -> Option<(&'static crate::muscle::ParameterInfo, f64)> {
    let law = &muscle.law;
    let i = law.law.parameters.iter().position(|p| p.key == key)?;
    Some((&law.law.parameters[i], law.values[i]))
}

/// The law parameters of `muscles` of `model`, per law, for messages:
/// `law 'elastic-tendon' (8 muscles) has: tendon_strain_at_f0`.
fn law_keys(model: &Model, muscles: &[usize]) -> String {
    let mut laws: Vec<(&'static crate::muscle::registry::LawEntry, usize)> = Vec::new();
    for &k in muscles {
        let law = model.muscles[k].law.law;
        match laws.iter_mut().find(|(l, _)| l.name == law.name) {
            Some((_, n)) => *n += 1,
            None => laws.push((law, 1)),
        }
    }
    laws.iter()
        .map(|(l, n)| {
            let keys: Vec<&str> = l.parameters.iter().map(|p| p.key).collect();
            format!(
                "law '{}' ({n} muscle{}) has {}",
                l.name,
                if *n == 1 { "" } else { "s" },
                if keys.is_empty() {
                    "no parameters".to_string()
                } else {
                    format!("{LAW_PREFIX}{}", keys.join(&format!(", {LAW_PREFIX}")))
                }
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// Whether a range with ends `(value, attained)` lies within `info`'s bounds: an attained end
/// must be admitted, an end only approached (an untruncated log-normal's 0, an infinite end)
/// must not lie beyond the bound.
fn admits_range(info: &crate::muscle::ParameterInfo, [lo, hi]: [(f64, bool); 2]) -> bool {
    let low = if lo.1 {
        info.admits(lo.0)
    } else {
        lo.0 >= info.min
    };
    let high = if hi.1 {
        info.admits(hi.0)
    } else {
        hi.0 <= info.max
    };
    low && high
}

/// One virtual patient: the model and moving body a draw gives.
#[derive(Debug, Clone)]
pub struct Patient {
    /// The model with the drawn constants.
    pub model: Model,
    /// The moving body.
    pub body: MassProperties,
    /// The robot's joints, when the study varies them (`None`: the experiment's, whose leg
    /// kinematics are tabulated once per study).
    pub robot: Option<StewartGeometry>,
}

impl Study {
    /// The scalar values of Monte Carlo sample `index` (stream `index`).
    pub fn draw(&self, index: u64) -> Vec<f64> {
        let mut s = Stream::new(self.seed, index);
        let u: Vec<f64> = self.scalars.iter().map(|_| s.uniform()).collect();
        self.values_from_uniforms(u)
    }

    /// Values from independent uniforms (one per scalar), through the copulas and the
    /// marginals' inverse CDFs.
    pub fn values_from_uniforms(&self, mut u: Vec<f64>) -> Vec<f64> {
        use super::distribution::{normal_cdf, normal_quantile};
        for cop in &self.copulas {
            let z: Vec<f64> = cop.members.iter().map(|&m| normal_quantile(u[m])).collect();
            for (a, &m) in cop.members.iter().enumerate() {
                let za: f64 = (0..=a).map(|b| cop.cholesky[a][b] * z[b]).sum();
                u[m] = normal_cdf(za).clamp(f64::MIN_POSITIVE, 1.0 - f64::EPSILON / 2.0);
            }
        }
        self.scalars
            .iter()
            .zip(&u)
            .map(|(s, &u)| self.parameters[s.parameter].distribution.quantile(u))
            .collect()
    }

    /// The nominal values (a factor of 1, an offset of 0) of every scalar.
    pub fn nominal_values(&self) -> Vec<f64> {
        self.scalars
            .iter()
            .map(|s| match self.parameters[s.parameter].mode {
                Mode::Factor => 1.0,
                Mode::Offset => 0.0,
            })
            .collect()
    }

    /// The patient for scalar `values`, or why those values are not a valid model.
    pub fn patient(&self, values: &[f64]) -> Result<Patient, String> {
        let mut model = self.experiment.model.clone();
        let mut body = self.experiment.robot.body.clone();
        let mut robot = self
            .parameters
            .iter()
            .any(|p| p.target.is_joint())
            .then(|| self.experiment.robot.stewart().map(|p| p.geometry.clone()))
            .flatten();
        for (s, &v) in self.scalars.iter().zip(values) {
            let p = &self.parameters[s.parameter];
            let apply = |x: &mut f64, scale: f64| match p.mode {
                Mode::Factor => *x *= v,
                Mode::Offset => *x += v * scale,
            };
            let scale = p.target.offset_scale();
            match p.target {
                Target::BodyMass => apply(&mut body.mass, scale),
                Target::BodyCom(a) => apply(&mut body.com[a], scale),
                Target::Fixation(a) => {
                    for m in &mut model.muscles {
                        m.map_distal_points(|x| apply(&mut x[a], scale));
                    }
                }
                t if t.is_joint() => {
                    let Some(g) = robot.as_mut() else {
                        return Err(
                            "robot joints vary, but the robot is not a Stewart platform".into()
                        );
                    };
                    for &i in &s.joints {
                        match t {
                            Target::BaseJoint(a) => apply(&mut g.base[i][a], scale),
                            Target::PlatformJoint(a) => apply(&mut g.platform[i][a], scale),
                            Target::BaseRadius => {
                                apply(&mut g.base[i][1], scale);
                                apply(&mut g.base[i][2], scale);
                            }
                            _ => {
                                apply(&mut g.platform[i][1], scale);
                                apply(&mut g.platform[i][2], scale);
                            }
                        }
                    }
                }
                t => {
                    for &k in &s.muscles {
                        if let Some(x) = muscle_field(&mut model.muscles[k], t) {
                            apply(x, scale);
                        }
                    }
                }
            }
        }
        if body.mass.is_nan() || body.mass <= 0.0 || body.com.iter().any(|x| !x.is_finite()) {
            return Err(format!("invalid moving body: mass {} kg", body.mass));
        }
        if let Some(g) = &robot {
            if g.base
                .iter()
                .chain(&g.platform)
                .any(|j| !j.iter().all(|x| x.is_finite()))
            {
                return Err("invalid robot joints: a coordinate is not finite".into());
            }
        }
        for m in &model.muscles {
            if let Some((info, v)) = m
                .law
                .law
                .parameters
                .iter()
                .zip(&m.law.values)
                .find(|(info, v)| !info.admits(**v))
            {
                return Err(format!(
                    "invalid law parameter of {}: {LAW_PREFIX}{} = {v} {}, outside {}",
                    m.name,
                    info.key,
                    info.unit,
                    info.bounds()
                ));
            }
            let p = &m.parameters;
            let ok = p.max_isometric_force_n > 0.0
                && p.optimal_fibre_length_m > 0.0
                && p.tendon_slack_length_m >= 0.0
                && (0.0..std::f64::consts::FRAC_PI_2).contains(&p.pennation_angle_rad)
                && m.fixed_path_length_m >= 0.0
                && m.proximal_in_b_m
                    .iter()
                    .chain(&m.distal_in_a_m)
                    .all(|x| x.is_finite());
            if !ok {
                return Err(format!(
                    "invalid constants of {}: F0 {} N, L0 {} mm, L_ts {} mm, pennation {} deg, fixed path {} mm",
                    m.name,
                    p.max_isometric_force_n,
                    p.optimal_fibre_length_m * 1e3,
                    p.tendon_slack_length_m * 1e3,
                    p.pennation_angle_rad.to_degrees(),
                    m.fixed_path_length_m * 1e3
                ));
            }
        }
        Ok(Patient { model, body, robot })
    }

    /// The experiment's value checks and other checks, in order, with their names.
    pub fn check_names(&self) -> Vec<&str> {
        self.experiment
            .checks
            .iter()
            .map(|c| match c {
                Check::PeakLegForce { name, .. }
                | Check::PeakMuscleForce { name, .. }
                | Check::DominantMuscle { name, .. }
                | Check::GrowthOrder { name, .. }
                | Check::InverseConsistency { name, .. }
                | Check::MaxTrackingError { name, .. } => name.as_str(),
            })
            .collect()
    }
}

/// The quantity of muscle `m` a muscle target changes (`None` for robot and fixation targets).
fn muscle_field(m: &mut crate::config::model::ResolvedMuscle, t: Target) -> Option<&mut f64> {
    Some(match t {
        Target::MaxIsometricForce => &mut m.parameters.max_isometric_force_n,
        Target::OptimalFibreLength => &mut m.parameters.optimal_fibre_length_m,
        Target::TendonSlackLength => &mut m.parameters.tendon_slack_length_m,
        Target::PennationAngle => &mut m.parameters.pennation_angle_rad,
        Target::FixedPathLength => &mut m.fixed_path_length_m,
        Target::Proximal(a) => &mut m.proximal_in_b_m[a],
        Target::Distal(a) => &mut m.distal_in_a_m[a],
        Target::Law(key) => {
            let i = m.law.law.parameters.iter().position(|p| p.key == key)?;
            &mut m.law.values[i]
        }
        Target::Fixation(_)
        | Target::BodyMass
        | Target::BodyCom(_)
        | Target::BaseJoint(_)
        | Target::PlatformJoint(_)
        | Target::BaseRadius
        | Target::PlatformRadius => return None,
    })
}
