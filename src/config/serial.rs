//! The `serial:` section of a robot file: a 6-axis arm by standard DH parameters
//! ([`crate::mechanics::serial`]), its base and tool transforms, joint ranges, optional torque
//! limits and the inverse-kinematics branch.
//!
//! ```yaml
//! serial:
//!   convention: standard-dh        # the only one offered: ⁱ⁻¹Tᵢ = Rz(θ) Tz(d) Tx(a) Rx(α)
//!   links:                         # six, base to flange
//!     - {a_mm: 260, alpha_deg: -90, d_mm: 675, theta_offset_deg: 0}
//!     ...
//!   joint_range_deg: [[-185, 185], ...]           # six [min, max]
//!   max_torque_n_m: [null, null, null, 150, 150, 80]   # optional, null = not declared
//!   configuration: {shoulder: front, elbow: up, wrist: negative}
//!   base: {position_mm: [..], rotation_deg: [..]}  # robot base frame 0 in B
//!   tool: {position_mm: [..], rotation_deg: [..]}  # fragment frame A in the flange frame
//! ```
//!
//! Rotations are fixed-axis X-Y-Z angles, `R = Rz Ry Rx`, as everywhere in reductio.

use super::Checker;
use crate::error::InputError;
use crate::mechanics::pose::Pose;
use crate::mechanics::serial::{Configuration, DhLink, Elbow, SerialArm, Shoulder, Wrist};
use nalgebra::{Isometry3, Translation3, Vector3};
use serde::Deserialize;
use serde_saphyr::Spanned;

/// The only DH convention offered.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Convention {
    /// Standard (distal) DH, `Rz(θ) Tz(d) Tx(a) Rx(α)`.
    StandardDh,
}

/// The `serial:` section as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SerialSpec {
    /// DH convention (must be written, so a reader never guesses).
    pub convention: Spanned<Convention>,
    /// Six links, base to flange.
    pub links: Spanned<Vec<LinkSpec>>,
    /// Six `[min, max]` joint ranges (deg).
    pub joint_range_deg: Spanned<Vec<[f64; 2]>>,
    /// Six torque limits (N m), `null` where not declared (default: none declared).
    #[serde(default)]
    pub max_torque_n_m: Option<Spanned<Vec<Option<f64>>>>,
    /// The inverse-kinematics branch.
    pub configuration: ConfigurationSpec,
    /// Robot base frame 0 in B.
    pub base: PlacementSpec,
    /// Fragment frame A in the flange frame (DH frame 6).
    pub tool: PlacementSpec,
}

/// One DH link as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSpec {
    /// `a` (mm).
    pub a_mm: Spanned<f64>,
    /// `α` (deg).
    pub alpha_deg: Spanned<f64>,
    /// `d` (mm).
    pub d_mm: Spanned<f64>,
    /// `θ = q + offset` (deg; default 0).
    #[serde(default)]
    pub theta_offset_deg: Option<Spanned<f64>>,
}

/// The branch as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConfigurationSpec {
    /// `front` or `back`.
    pub shoulder: Shoulder,
    /// `up` or `down`.
    pub elbow: Elbow,
    /// `positive` or `negative` (the sign of θ₅).
    pub wrist: Wrist,
}

/// A rigid placement as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlacementSpec {
    /// Origin (mm).
    pub position_mm: Spanned<[f64; 3]>,
    /// Fixed-axis X-Y-Z angles (deg), `R = Rz Ry Rx`.
    pub rotation_deg: Spanned<[f64; 3]>,
}

const MM: f64 = 1e-3;

impl<'de> Deserialize<'de> for Shoulder {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        match String::deserialize(d)?.as_str() {
            "front" => Ok(Shoulder::Front),
            "back" => Ok(Shoulder::Back),
            other => Err(serde::de::Error::custom(format!(
                "expected `front` or `back`, got `{other}`"
            ))),
        }
    }
}

impl<'de> Deserialize<'de> for Elbow {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        match String::deserialize(d)?.as_str() {
            "up" => Ok(Elbow::Up),
            "down" => Ok(Elbow::Down),
            other => Err(serde::de::Error::custom(format!(
                "expected `up` or `down`, got `{other}`"
            ))),
        }
    }
}

impl<'de> Deserialize<'de> for Wrist {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        match String::deserialize(d)?.as_str() {
            "positive" => Ok(Wrist::Positive),
            "negative" => Ok(Wrist::Negative),
            other => Err(serde::de::Error::custom(format!(
                "expected `positive` or `negative`, got `{other}`"
            ))),
        }
    }
}

fn placement(
    c: &Checker,
    field: &str,
    p: &PlacementSpec,
    max_mm: f64,
) -> Result<Isometry3<f64>, InputError> {
    let position = c.bounded_vector(
        &format!("{field}.position_mm"),
        &p.position_mm,
        max_mm,
        "mm",
        MM,
    )?;
    let angles = c.bounded_vector(
        &format!("{field}.rotation_deg"),
        &p.rotation_deg,
        360.0,
        "deg",
        1f64.to_radians(),
    )?;
    let pose = Pose::from_fixed_xyz(position, [angles.x, angles.y, angles.z]);
    Ok(Isometry3::from_parts(
        Translation3::from(pose.position),
        pose.rotation,
    ))
}

/// Check the `serial:` section and convert it to SI.
pub fn resolve_serial(c: &Checker, s: &SerialSpec, max_mm: f64) -> Result<SerialArm, InputError> {
    if s.links.value.len() != 6 {
        return Err(c.error_at(
            "serial.links",
            &s.links,
            format!("expected 6 links, got {}", s.links.value.len()),
        ));
    }
    let mut links = [DhLink {
        a_m: 0.0,
        alpha_rad: 0.0,
        d_m: 0.0,
        theta_offset_rad: 0.0,
    }; 6];
    for (i, (link, spec)) in links.iter_mut().zip(&s.links.value).enumerate() {
        let f = |name: &str| format!("serial.links[{i}].{name}");
        let length =
            |name: &str, v: &Spanned<f64>| c.bounded(&f(name), v, (-max_mm, max_mm), "mm", MM);
        let angle = |name: &str, v: &Spanned<f64>| {
            c.bounded(&f(name), v, (-360.0, 360.0), "deg", 1f64.to_radians())
        };
        *link = DhLink {
            a_m: length("a_mm", &spec.a_mm)?,
            alpha_rad: angle("alpha_deg", &spec.alpha_deg)?,
            d_m: length("d_mm", &spec.d_mm)?,
            theta_offset_rad: match &spec.theta_offset_deg {
                Some(v) => angle("theta_offset_deg", v)?,
                None => 0.0,
            },
        };
    }
    if let Err((i, name, why)) = SerialArm::closed_form_structure(&links) {
        let spec = &s.links.value[i];
        let field = format!("serial.links[{i}].{name}");
        let at = match name {
            "alpha_deg" => &spec.alpha_deg,
            "a_mm" => &spec.a_mm,
            _ => &spec.d_mm,
        };
        return Err(c.error_at(&field, at, why));
    }
    let ranges = &s.joint_range_deg;
    if ranges.value.len() != 6 {
        return Err(c.error_at(
            "serial.joint_range_deg",
            ranges,
            format!("expected 6 [min, max] ranges, got {}", ranges.value.len()),
        ));
    }
    let mut joint_range_rad = [[0.0; 2]; 6];
    for (i, (out, [lo, hi])) in joint_range_rad.iter_mut().zip(&ranges.value).enumerate() {
        let ok = lo.is_finite() && hi.is_finite() && lo < hi && hi - lo <= 720.0;
        if !ok || lo.abs() > 360.0 || hi.abs() > 360.0 {
            return Err(c.error_at(
                &format!("serial.joint_range_deg[{i}]"),
                ranges,
                format!(
                    "expected min < max within [-360, 360] deg, got [{}, {}]",
                    super::num(*lo),
                    super::num(*hi)
                ),
            ));
        }
        *out = [lo.to_radians(), hi.to_radians()];
    }
    let mut max_torque_n_m = [None; 6];
    if let Some(t) = &s.max_torque_n_m {
        if t.value.len() != 6 {
            return Err(c.error_at(
                "serial.max_torque_n_m",
                t,
                format!(
                    "expected 6 values (null where not declared), got {}",
                    t.value.len()
                ),
            ));
        }
        for (i, (out, v)) in max_torque_n_m.iter_mut().zip(&t.value).enumerate() {
            if let Some(x) = v {
                if !(*x > 0.0 && *x <= 1e6) {
                    return Err(c.error_at(
                        &format!("serial.max_torque_n_m[{i}]"),
                        t,
                        format!("expected a number in (0, 1e6] N m, got {}", super::num(*x)),
                    ));
                }
            }
            *out = *v;
        }
    }
    let cfg = &s.configuration;
    Ok(SerialArm {
        links,
        base: placement(c, "serial.base", &s.base, max_mm)?,
        tool: placement(c, "serial.tool", &s.tool, max_mm)?,
        joint_range_rad,
        max_torque_n_m,
        configuration: Configuration {
            shoulder: cfg.shoulder,
            elbow: cfg.elbow,
            wrist: cfg.wrist,
        },
    })
}

/// The arm's resolved numbers for `resolved.json` (SI).
#[derive(Debug, serde::Serialize)]
pub struct SerialOut<'a> {
    /// Always `standard-dh`.
    pub convention: &'static str,
    /// The links.
    pub links: &'a [DhLink; 6],
    /// `[min, max]` per joint (rad).
    pub joint_range_rad: &'a [[f64; 2]; 6],
    /// Torque limits (N m), `null` where not declared.
    pub max_torque_n_m: &'a [Option<f64>; 6],
    /// The inverse-kinematics branch.
    pub configuration: &'a Configuration,
    /// Base frame 0 in B: origin (m) and fixed X-Y-Z angles (rad).
    pub base: PlacementOut,
    /// A in the flange frame: origin (m) and fixed X-Y-Z angles (rad).
    pub tool: PlacementOut,
}

/// A placement in SI.
#[derive(Debug, serde::Serialize)]
pub struct PlacementOut {
    /// Origin (m).
    pub position_m: [f64; 3],
    /// Fixed-axis X-Y-Z angles (rad).
    pub rotation_rad: [f64; 3],
}

impl PlacementOut {
    /// From an isometry.
    pub fn new(t: &Isometry3<f64>) -> Self {
        let (rx, ry, rz) = t.rotation.euler_angles();
        let p: Vector3<f64> = t.translation.vector;
        PlacementOut {
            position_m: [p.x, p.y, p.z],
            rotation_rad: [rx, ry, rz],
        }
    }
}

impl<'a> SerialOut<'a> {
    /// The written form of `arm`.
    pub fn new(arm: &'a SerialArm) -> Self {
        SerialOut {
            convention: "standard-dh",
            links: &arm.links,
            joint_range_rad: &arm.joint_range_rad,
            max_torque_n_m: &arm.max_torque_n_m,
            configuration: &arm.configuration,
            base: PlacementOut::new(&arm.base),
            tool: PlacementOut::new(&arm.tool),
        }
    }
}
