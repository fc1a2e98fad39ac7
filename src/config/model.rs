//! The musculoskeletal model file: muscles with their constants, load points and laws.
//!
//! ```yaml
//! name: femur-lower-middle-8
//! source: "OpenSim gait2392 (Delp et al. 1990) ..."
//! frames: "B: ... A: ..."
//! default_law: zajac-passive        # or a one-key map: {kelvin-voigt: {damping_n_s_per_m: 100}}
//! muscles:
//!   - name: bifemsh_r
//!     max_isometric_force_n: 804
//!     optimal_fibre_length_mm: 173
//!     tendon_slack_length_mm: 89
//!     pennation_angle_deg: 23
//!     proximal_mm: [x, y, z]        # in B (proximal fragment)
//!     distal_mm: [x, y, z]          # in A (distal fragment)
//!     fixed_path_length_mm: 0       # path length within one fragment (constant)
//!     law: {thelen2003-active: {excitation: 0.05}}   # optional, overrides default_law
//! ```
//!
//! Laws: a bare name (`zajac-passive`, every parameter at its default) or a one-key map of the
//! name to its parameters (`{kelvin-voigt: {damping_n_s_per_m: 100}}`, omitted parameters take
//! their defaults). The names, parameters, units, defaults and bounds are those of the law
//! registry, [`crate::muscle::registry`]; this loader knows no law by name.
//!
//! The elastic-tendon laws need `tendon_slack_length_mm > 0`.

use super::Checker;
use crate::error::InputError;
use crate::mechanics::inverse::Muscle;
use crate::mechanics::muscle_path::MusclePath;
use crate::muscle::excitation::Excitation;
use crate::muscle::registry::{self, LawEntry};
use crate::muscle::{MuscleLaw, MuscleParameters};
use serde::{Deserialize, Serialize};
use serde_saphyr::Spanned;
use std::collections::BTreeMap;
use std::path::Path;

/// The model file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    /// Model name.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Where the numbers come from (required: every number must have a source).
    pub source: String,
    /// How B and A sit relative to the bone.
    pub frames: String,
    /// Where the fracture is (informative; the load points already encode it).
    #[serde(default)]
    pub fracture: Option<FractureSpec>,
    /// Law for muscles that do not name one.
    #[serde(default = "default_law")]
    pub default_law: LawSpec,
    /// The muscles that cross the fracture.
    pub muscles: Spanned<Vec<MuscleSpec>>,
    /// Present in models written by `reductio calibrate`: how the constants were fitted.
    #[serde(default)]
    pub calibration: Option<CalibrationRecord>,
}

/// Provenance of a calibrated model (written by `reductio calibrate`, informative on load).
#[derive(Debug, Deserialize, Serialize, Clone, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CalibrationRecord {
    /// The command that wrote the file.
    pub command: String,
    /// The experiment whose targets were fitted (name and file).
    pub experiment: String,
    /// The base model (name and file).
    pub base_model: String,
    /// The fitted parameters.
    pub parameters: Vec<FittedParameter>,
    /// The targets and their residuals at the fitted values.
    pub residuals: Vec<TargetResidual>,
    /// Whether every |residual| reached the declared tolerance.
    pub reached: bool,
    /// The declared tolerance on |residual|.
    pub tolerance: f64,
}

/// One fitted parameter in a [`CalibrationRecord`].
#[derive(Debug, Deserialize, Serialize, Clone, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FittedParameter {
    /// Name.
    pub name: String,
    /// Kind (`rest-length-factor`, ...).
    pub kind: String,
    /// Muscles it applies to (`all` or a comma-separated list).
    pub muscles: String,
    /// Fitted value (dimensionless factor).
    pub value: f64,
    /// Lower bound.
    pub min: f64,
    /// Upper bound.
    pub max: f64,
}

/// One target in a [`CalibrationRecord`].
#[derive(Debug, Deserialize, Serialize, Clone, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TargetResidual {
    /// The check's name.
    pub check: String,
    /// Target (N).
    pub target_n: f64,
    /// Value at the fitted parameters (N).
    pub measured_n: f64,
    /// `(measured - target) / target`.
    pub residual: f64,
}

/// Fracture level and knee angle the model was made for.
#[derive(Debug, Deserialize, Serialize, Clone, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FractureSpec {
    /// Fracture level as a fraction of the hip-knee length from the hip.
    pub level_fraction: f64,
    /// Fracture level as y in the femur frame (mm).
    pub level_y_femur_mm: f64,
    /// Locked knee angle (deg).
    pub knee_angle_deg: f64,
}

/// A muscle law and its parameters as written (YAML: a registered name, `zajac-passive`, or a
/// one-key map of the name to its parameters, `{kelvin-voigt: {damping_n_s_per_m: 100}}`).
/// Omitted parameters take their defaults; see [`crate::muscle::registry`] for units and
/// bounds. An unknown name is refused while parsing (at its line), an unknown parameter when
/// resolving.
#[derive(Debug, Clone)]
pub struct LawSpec {
    /// The law (a registered name).
    pub law: &'static LawEntry,
    /// Parameters as written, by key.
    pub parameters: BTreeMap<String, Spanned<ParameterSpec>>,
}

/// A law parameter as written: a number, or (an excitation) a list of `[t_s, e]` points.
#[derive(Debug, Deserialize, Clone)]
#[serde(untagged)]
pub enum ParameterSpec {
    /// A number.
    Number(f64),
    /// Piecewise-linear `[t_s, value]` points.
    Series(Vec<[f64; 2]>),
}

impl<'de> Deserialize<'de> for LawSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::{Error, MapAccess, Visitor};
        struct Law;
        fn known<E: Error>(name: &str) -> Result<&'static LawEntry, E> {
            registry::find(name).ok_or_else(|| {
                E::custom(format!(
                    "unknown law `{name}`, expected one of {}",
                    registry::names()
                        .iter()
                        .map(|n| format!("`{n}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ))
            })
        }
        impl<'de> Visitor<'de> for Law {
            type Value = LawSpec;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                write!(
                    f,
                    "a law name or a one-key map of a law name to its parameters ({})",
                    registry::names().join(", ")
                )
            }
            fn visit_str<E: Error>(self, name: &str) -> Result<LawSpec, E> {
                Ok(LawSpec {
                    law: known(name)?,
                    parameters: BTreeMap::new(),
                })
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<LawSpec, A::Error> {
                let Some(name) = map.next_key::<String>()? else {
                    return Err(A::Error::custom("expected a law name as the map's one key"));
                };
                let law = known(&name)?;
                let parameters = map.next_value::<Option<_>>()?.unwrap_or_default();
                if let Some(extra) = map.next_key::<String>()? {
                    return Err(A::Error::custom(format!(
                        "a law is a one-key map; `{extra}` is a second key"
                    )));
                }
                Ok(LawSpec { law, parameters })
            }
        }
        d.deserialize_any(Law)
    }
}

/// A checked law with its parameter values (in the units of its
/// [`LawEntry::parameters`], which are SI) for `resolved.json` and [`build_law`]. Serialised as
/// the law's name, or a one-key map of the name to its parameters.
#[derive(Debug, Clone)]
pub struct ResolvedLaw {
    /// The law.
    pub law: &'static LawEntry,
    /// One value per [`LawEntry::parameters`] entry, in order.
    pub values: Vec<f64>,
}

impl PartialEq for ResolvedLaw {
    fn eq(&self, other: &Self) -> bool {
        self.law.name == other.law.name && self.values == other.values
    }
}

impl ResolvedLaw {
    /// Whether the law has an elastic tendon (and so needs `L_ts > 0`).
    fn has_elastic_tendon(&self) -> bool {
        self.law.elastic_tendon
    }

    /// The parameters by key, in the law's order.
    fn named_values(&self) -> impl Iterator<Item = (&'static str, f64)> + '_ {
        self.law
            .parameters
            .iter()
            .map(|p| p.key)
            .zip(self.values.iter().copied())
    }
}

impl Serialize for ResolvedLaw {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        if self.law.parameters.is_empty() {
            return s.serialize_str(self.law.name);
        }
        struct Values<'a>(&'a ResolvedLaw);
        impl Serialize for Values<'_> {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                let mut m = s.serialize_map(Some(self.0.values.len()))?;
                for (k, v) in self.0.named_values() {
                    m.serialize_entry(k, &v)?;
                }
                m.end()
            }
        }
        let mut m = s.serialize_map(Some(1))?;
        m.serialize_entry(self.law.name, &Values(self))?;
        m.end()
    }
}

fn default_law() -> LawSpec {
    LawSpec {
        law: &crate::muscle::zajac::LAW,
        parameters: BTreeMap::new(),
    }
}

/// Check a written law; `prefix` names it in errors (`muscles[3].law`, `default_law`).
pub fn resolve_law(
    c: &Checker,
    prefix: &str,
    spec: &LawSpec,
) -> Result<(ResolvedLaw, Excitation), InputError> {
    let law = spec.law;
    let field = |key: &str| format!("{prefix}.{}.{key}", law.name);
    for (key, value) in &spec.parameters {
        let known = law.parameters.iter().any(|p| p.key == key)
            || (law.takes_excitation && key == EXCITATION);
        if !known {
            let mut keys: Vec<&str> = law.parameters.iter().map(|p| p.key).collect();
            if law.takes_excitation {
                keys.insert(0, EXCITATION);
            }
            let expected = match keys.as_slice() {
                [] => format!("`{}` has no parameters", law.name),
                keys => format!(
                    "expected one of {}",
                    keys.iter()
                        .map(|k| format!("`{k}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            };
            return Err(c.error_at(
                &field(key),
                value,
                format!("unknown field `{key}`, {expected}"),
            ));
        }
    }
    let mut values = Vec::with_capacity(law.parameters.len());
    for info in law.parameters {
        let number = match spec.parameters.get(info.key) {
            None => None,
            Some(v) => match v.value {
                ParameterSpec::Number(x) => Some(Spanned {
                    value: x,
                    referenced: v.referenced,
                    defined: v.defined,
                }),
                ParameterSpec::Series(_) => {
                    return Err(c.error_at(
                        &field(info.key),
                        v,
                        format!("expected a number in {} ({})", info.bounds(), info.unit),
                    ))
                }
            },
        };
        values.push(c.parameter(&field(info.key), &number, info)?);
    }
    let excitation = match spec
        .parameters
        .get(EXCITATION)
        .filter(|_| law.takes_excitation)
    {
        None => Excitation::default(),
        Some(e) => {
            let f = field(EXCITATION);
            match &e.value {
                ParameterSpec::Number(x) if (0.0..=1.0).contains(x) => Excitation::Constant(*x),
                ParameterSpec::Number(x) => {
                    return Err(c.error_at(
                        &f,
                        e,
                        format!("expected an excitation in [0, 1], got {x}"),
                    ))
                }
                ParameterSpec::Series(points) => {
                    Excitation::series(points.clone()).map_err(|m| c.error_at(&f, e, m))?
                }
            }
        }
    };
    Ok((ResolvedLaw { law, values }, excitation))
}

/// The key of a law's excitation ([`LawEntry::takes_excitation`]).
const EXCITATION: &str = "excitation";

/// One muscle as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MuscleSpec {
    /// Name, unique in the model.
    pub name: Spanned<String>,
    /// Anatomical name.
    #[serde(default)]
    pub full_name: Option<String>,
    /// `F0` (N), > 0.
    pub max_isometric_force_n: Spanned<f64>,
    /// `L0` (mm), > 0.
    pub optimal_fibre_length_mm: Spanned<f64>,
    /// `L_ts` (mm), >= 0.
    pub tendon_slack_length_mm: Spanned<f64>,
    /// `α0` (deg), in [0, 90).
    pub pennation_angle_deg: Spanned<f64>,
    /// Proximal load point, in B (mm); with `distal_mm`, a straight path (omit with `path`).
    #[serde(default)]
    pub proximal_mm: Option<Spanned<[f64; 3]>>,
    /// Distal load point, in A (mm).
    #[serde(default)]
    pub distal_mm: Option<Spanned<[f64; 3]>>,
    /// The whole path, points in B or A (instead of `proximal_mm`/`distal_mm`); see
    /// [`super::wrap`].
    #[serde(default)]
    pub path: Option<Spanned<Vec<super::wrap::PathPointSpec>>>,
    /// A wrap surface over `path` (see [`super::wrap`]).
    #[serde(default)]
    pub wrap: Option<super::wrap::WrapSpec>,
    /// Constant path length within the fragments (mm), >= 0.
    #[serde(default)]
    pub fixed_path_length_mm: Option<Spanned<f64>>,
    /// Law, overriding `default_law`.
    #[serde(default)]
    pub law: Option<LawSpec>,
    /// Source of this muscle's numbers.
    #[serde(default)]
    pub source: Option<String>,
}

/// A resolved muscle, SI units (for `resolved.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResolvedMuscle {
    /// Name.
    pub name: String,
    /// Anatomical name.
    pub full_name: Option<String>,
    /// Law and its parameters.
    pub law: ResolvedLaw,
    /// Excitation of the law (zero for passive laws).
    pub excitation: Excitation,
    /// Hill constants (SI).
    pub parameters: MuscleParameters,
    /// Proximal load point in B (m).
    pub proximal_in_b_m: [f64; 3],
    /// Distal load point in A (m).
    pub distal_in_a_m: [f64; 3],
    /// Constant part of the path (m).
    pub fixed_path_length_m: f64,
    /// The whole path and its wrap surface, when given as `path` (then `proximal_in_b_m` and
    /// `distal_in_a_m` are the ends of its first segment that spans the fracture).
    pub wrapped_path: Option<super::wrap::WrappedPath>,
    /// Source.
    pub source: Option<String>,
}

impl ResolvedMuscle {
    /// The mechanics-layer path. A wrapped path was checked on load (a perturbed copy whose
    /// check fails falls back to the straight segment between the load points).
    pub fn path(&self) -> MusclePath {
        let straight = || {
            MusclePath::straight(
                self.proximal_in_b_m.into(),
                self.distal_in_a_m.into(),
                self.fixed_path_length_m,
            )
        };
        match &self.wrapped_path {
            Some(w) => w
                .build(self.fixed_path_length_m)
                .unwrap_or_else(|_| straight()),
            None => straight(),
        }
    }

    /// Applies `f` to every point of the path (the load points, and the whole wrapped path with
    /// its cylinder centre), m.
    pub fn map_points(&mut self, mut f: impl FnMut(&mut [f64; 3])) {
        f(&mut self.proximal_in_b_m);
        f(&mut self.distal_in_a_m);
        if let Some(w) = &mut self.wrapped_path {
            w.map_locations(f);
        }
    }

    /// Applies `f` to everything fixed to the distal fragment A (m), as a fixation offset moves
    /// it: the distal load point of a straight muscle; on a wrapped path its points and cylinder
    /// centre in A ([`super::wrap::WrappedPath::map_distal_locations`]), the load points then
    /// being the moved path's spanning segment again.
    pub fn map_distal_points(&mut self, mut f: impl FnMut(&mut [f64; 3])) {
        match &mut self.wrapped_path {
            Some(w) => {
                w.map_distal_locations(f);
                let (p, d) = w.spanning_points();
                self.proximal_in_b_m = p.into();
                self.distal_in_a_m = d.into();
            }
            None => f(&mut self.distal_in_a_m),
        }
    }
}

/// The resolved model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Model {
    /// Name.
    pub name: String,
    /// Free text.
    pub description: String,
    /// Source.
    pub source: String,
    /// Frames description.
    pub frames: String,
    /// Fracture description.
    pub fracture: Option<FractureSpec>,
    /// Muscles.
    pub muscles: Vec<ResolvedMuscle>,
    /// How the constants were fitted, for a calibrated model.
    pub calibration: Option<CalibrationRecord>,
}

impl Model {
    /// The mechanics-layer muscles: paths and law objects.
    pub fn build_muscles(&self) -> Vec<Muscle> {
        self.muscles
            .iter()
            .map(|m| Muscle {
                name: m.name.clone(),
                path: m.path(),
                law: build_law(&m.law, m.parameters),
                excitation: m.excitation.clone(),
            })
            .collect()
    }

    /// Index of the muscle called `name`.
    pub fn muscle_index(&self, name: &str) -> Option<usize> {
        self.muscles.iter().position(|m| m.name == name)
    }

    /// The model as a model file (same schema as `models/*.yaml`, mm and deg), preceded by
    /// `header` (each line written as a YAML comment).
    pub fn to_yaml(&self, header: &str) -> Result<String, String> {
        let out = ModelOut {
            name: &self.name,
            description: &self.description,
            source: &self.source,
            frames: &self.frames,
            fracture: self.fracture.as_ref(),
            muscles: self
                .muscles
                .iter()
                .map(|m| {
                    let p = &m.parameters;
                    MuscleOut {
                        name: &m.name,
                        full_name: m.full_name.as_deref(),
                        max_isometric_force_n: round(p.max_isometric_force_n, 1e-4),
                        optimal_fibre_length_mm: round(p.optimal_fibre_length_m / MM, 1e-4),
                        tendon_slack_length_mm: round(p.tendon_slack_length_m / MM, 1e-4),
                        pennation_angle_deg: round(p.pennation_angle_rad.to_degrees(), 1e-6),
                        proximal_mm: m
                            .wrapped_path
                            .is_none()
                            .then(|| m.proximal_in_b_m.map(|x| round(x / MM, 1e-4))),
                        distal_mm: m
                            .wrapped_path
                            .is_none()
                            .then(|| m.distal_in_a_m.map(|x| round(x / MM, 1e-4))),
                        path: m.wrapped_path.as_ref().map(|w| w.path_out()),
                        wrap: m.wrapped_path.as_ref().and_then(|w| w.wrap_out()),
                        fixed_path_length_mm: round(m.fixed_path_length_m / MM, 1e-4),
                        law: LawOut::new(&m.law, &m.excitation),
                        source: m.source.as_deref(),
                    }
                })
                .collect(),
            calibration: self.calibration.as_ref(),
        };
        let body = serde_saphyr::to_string(&out).map_err(|e| e.to_string())?;
        let mut text: String = header.lines().map(|l| format!("# {l}\n")).collect();
        text.push_str(&body);
        Ok(text)
    }
}

/// Round `x` to the decimals of `step` (keeps written files free of binary noise such as
/// 88.99999999999999), through the decimal text so the written number is the short one.
fn round(x: f64, step: f64) -> f64 {
    let decimals = (-step.log10()).round().max(0.0) as usize;
    format!("{x:.decimals$}").parse().unwrap_or(x)
}

#[derive(Serialize)]
struct ModelOut<'a> {
    name: &'a str,
    description: &'a str,
    source: &'a str,
    frames: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    fracture: Option<&'a FractureSpec>,
    muscles: Vec<MuscleOut<'a>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    calibration: Option<&'a CalibrationRecord>,
}

#[derive(Serialize)]
struct MuscleOut<'a> {
    name: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    full_name: Option<&'a str>,
    max_isometric_force_n: f64,
    optimal_fibre_length_mm: f64,
    tendon_slack_length_mm: f64,
    pennation_angle_deg: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    proximal_mm: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    distal_mm: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    path: Option<Vec<super::wrap::PathPointOut>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    wrap: Option<super::wrap::WrapOut>,
    fixed_path_length_mm: f64,
    law: LawOut<'a>,
    #[serde(skip_serializing_if = "Option::is_none")]
    source: Option<&'a str>,
}

/// A resolved law written back in the model-file form (the name, or a one-key map with the
/// excitation, if the law takes one, and every parameter spelled out; the parameters are
/// already in their YAML units).
struct LawOut<'a> {
    law: &'a ResolvedLaw,
    excitation: &'a Excitation,
}

#[derive(Serialize)]
#[serde(untagged)]
enum ExcitationOut<'a> {
    Constant(f64),
    Series(&'a [[f64; 2]]),
}

impl<'a> LawOut<'a> {
    fn new(law: &'a ResolvedLaw, excitation: &'a Excitation) -> Self {
        LawOut { law, excitation }
    }
}

impl Serialize for LawOut<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let entry = self.law.law;
        if entry.parameters.is_empty() && !entry.takes_excitation {
            return s.serialize_str(entry.name);
        }
        struct Body<'a>(&'a LawOut<'a>);
        impl Serialize for Body<'_> {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                let out = self.0;
                let mut m = s.serialize_map(None)?;
                if out.law.law.takes_excitation {
                    let e = match out.excitation {
                        Excitation::Constant(e) => ExcitationOut::Constant(*e),
                        Excitation::Series(points) => ExcitationOut::Series(points),
                    };
                    m.serialize_entry(EXCITATION, &e)?;
                }
                for (k, v) in out.law.named_values() {
                    m.serialize_entry(k, &v)?;
                }
                m.end()
            }
        }
        let mut m = s.serialize_map(Some(1))?;
        m.serialize_entry(entry.name, &Body(self))?;
        m.end()
    }
}

/// The law object for a checked law and a muscle's constants.
pub fn build_law(law: &ResolvedLaw, params: MuscleParameters) -> Box<dyn MuscleLaw> {
    (law.law.build)(&law.values, params)
}

const MM: f64 = 1e-3;

/// Declared bounds of a muscle's constants (file units). The largest human muscles have F0 of a
/// few kN, L0 and L_ts of a few hundred mm; a load point is within a limb's length of the
/// fracture.
pub struct MuscleBounds {
    /// F0 (N).
    pub max_isometric_force_n: (f64, f64),
    /// L0 (mm).
    pub optimal_fibre_length_mm: (f64, f64),
    /// L_ts (mm).
    pub tendon_slack_length_mm: (f64, f64),
    /// Largest |component| of a load point (mm).
    pub point_mm: f64,
    /// Constant path length within the fragments (mm).
    pub fixed_path_length_mm: (f64, f64),
}

/// The bounds every model is checked against (pennation: [0, 90) deg).
pub const MUSCLE_BOUNDS: MuscleBounds = MuscleBounds {
    max_isometric_force_n: (1e-3, 1e5),
    optimal_fibre_length_mm: (1e-3, 2000.0),
    tendon_slack_length_mm: (0.0, 2000.0),
    point_mm: 2000.0,
    fixed_path_length_mm: (0.0, 2000.0),
};

/// Read and resolve a model file.
pub fn load_model(path: &Path) -> Result<Model, InputError> {
    let file: ModelFile = super::read_yaml(path)?;
    resolve_model(path, file)
}

/// Check a parsed model file and convert it to SI.
pub fn resolve_model(path: &Path, file: ModelFile) -> Result<Model, InputError> {
    let c = Checker { file: path };
    if file.muscles.value.is_empty() {
        return Err(c.error_at("muscles", &file.muscles, "expected at least one muscle"));
    }
    let default_law = resolve_law(&c, "default_law", &file.default_law)?;
    let mut muscles: Vec<ResolvedMuscle> = Vec::new();
    for (i, m) in file.muscles.value.iter().enumerate() {
        let f = |key: &str| format!("muscles[{i}].{key}");
        c.new_name(
            &f("name"),
            &m.name,
            "muscle",
            muscles.iter().map(|other| other.name.as_str()),
        )?;
        if m.name
            .value
            .contains(|ch: char| ch == ',' || ch.is_control())
            || m.name.value.trim() != m.name.value
        {
            return Err(c.error_at(
                &f("name"),
                &m.name,
                format!(
                    "expected a name without commas, control characters (newlines, tabs) or \
                     surrounding spaces: it heads CSV columns and `--muscles a,b` lists; got {:?}",
                    m.name.value
                ),
            ));
        }
        let parameters = MuscleParameters {
            max_isometric_force_n: c.bounded(
                &f("max_isometric_force_n"),
                &m.max_isometric_force_n,
                MUSCLE_BOUNDS.max_isometric_force_n,
                "N",
                1.0,
            )?,
            optimal_fibre_length_m: c.bounded(
                &f("optimal_fibre_length_mm"),
                &m.optimal_fibre_length_mm,
                MUSCLE_BOUNDS.optimal_fibre_length_mm,
                "mm",
                MM,
            )?,
            tendon_slack_length_m: c.bounded(
                &f("tendon_slack_length_mm"),
                &m.tendon_slack_length_mm,
                MUSCLE_BOUNDS.tendon_slack_length_mm,
                "mm",
                MM,
            )?,
            pennation_angle_rad: c.in_range(
                &f("pennation_angle_deg"),
                &m.pennation_angle_deg,
                0.0,
                90.0,
                1f64.to_radians(),
            )?,
        };
        let (proximal, distal, wrapped_path) = match (&m.path, &m.proximal_mm, &m.distal_mm) {
            (Some(path), None, None) => {
                let w = super::wrap::resolve(
                    &c,
                    &format!("muscles[{i}]"),
                    &m.name.value,
                    path,
                    m.wrap.as_ref(),
                )?;
                let (p, d) = w.spanning_points();
                (p, d, Some(w))
            }
            (None, Some(p), Some(d)) if m.wrap.is_none() => (
                c.bounded_vector(&f("proximal_mm"), p, MUSCLE_BOUNDS.point_mm, "mm", MM)?,
                c.bounded_vector(&f("distal_mm"), d, MUSCLE_BOUNDS.point_mm, "mm", MM)?,
                None,
            ),
            (None, Some(_), Some(_)) => {
                return Err(c.error_at(
                    &f("wrap"),
                    &m.name,
                    format!(
                        "muscle {}: a wrap surface needs the whole path (`path`)",
                        m.name.value
                    ),
                ))
            }
            (Some(_), _, _) => {
                return Err(c.error_at(
                    &f("path"),
                    &m.name,
                    format!(
                        "muscle {}: give either `path` or `proximal_mm` and `distal_mm`, not both",
                        m.name.value
                    ),
                ))
            }
            (None, _, _) => {
                return Err(c.error_at(
                    &f("proximal_mm"),
                    &m.name,
                    format!(
                        "muscle {}: expected `proximal_mm` and `distal_mm` (or a `path`)",
                        m.name.value
                    ),
                ))
            }
        };
        let fixed_path_length_m = match &m.fixed_path_length_mm {
            Some(v) => c.bounded(
                &f("fixed_path_length_mm"),
                v,
                MUSCLE_BOUNDS.fixed_path_length_mm,
                "mm",
                MM,
            )?,
            None => 0.0,
        };
        let (law, excitation) = match &m.law {
            Some(spec) => resolve_law(&c, &f("law"), spec)?,
            None => default_law.clone(),
        };
        if law.has_elastic_tendon() && parameters.tendon_slack_length_m <= 0.0 {
            return Err(c.error_at(
                &f("tendon_slack_length_mm"),
                &m.tendon_slack_length_mm,
                "an elastic-tendon law needs a tendon slack length > 0",
            ));
        }
        muscles.push(ResolvedMuscle {
            name: m.name.value.clone(),
            full_name: m.full_name.clone(),
            law,
            excitation,
            parameters,
            proximal_in_b_m: proximal.into(),
            distal_in_a_m: distal.into(),
            fixed_path_length_m,
            wrapped_path,
            source: m.source.clone(),
        });
    }
    Ok(Model {
        name: file.name,
        description: file.description,
        source: file.source,
        frames: file.frames,
        fracture: file.fracture,
        muscles,
        calibration: file.calibration,
    })
}
