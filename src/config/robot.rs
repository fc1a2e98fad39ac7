//! The robot file: a 6-6 Stewart platform, its leg limits and its moving body.
//!
//! ```yaml
//! name: fracture-hexapod
//! source: "..."
//! geometry:
//!   generator: {base_radius_mm: 150, platform_radius_mm: 130, base_half_angle_deg: 10,
//!               platform_half_angle_deg: 10, base_axial_mm: 100, platform_axial_mm: -100}
//!   # or: joints: {base_mm: [[x, y, z], ... 6], platform_mm: [[x, y, z], ... 6]}
//! legs: {min_length_mm: 170, max_length_mm: 290, max_force_n: 1500}
//! moving_body: {mass_kg: 5.0, com_mm: [-60, 0, 0], inertia_kg_m2: [[..], [..], [..]]}
//! max_jacobian_condition: 1000
//! ```

use super::Checker;
use crate::mechanics::rigid_body::MassProperties;
use crate::mechanics::stewart::StewartGeometry;
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use serde_saphyr::Spanned;
use std::path::Path;

/// The robot file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotFile {
    /// Robot name.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Where the numbers come from.
    pub source: String,
    /// Joint layout.
    pub geometry: GeometrySpec,
    /// Leg limits.
    pub legs: LegSpec,
    /// Platform + fixing support + distal fragment.
    pub moving_body: BodySpec,
    /// Largest acceptable condition number of the leg Jacobian (default 1000).
    #[serde(default)]
    pub max_jacobian_condition: Option<Spanned<f64>>,
}

/// Joint layout: generator parameters or explicit points.
#[derive(Debug, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum GeometrySpec {
    /// Joints on two circles in planes normal to X (see [`StewartGeometry::from_generator`]).
    Generator(Box<GeneratorSpec>),
    /// Explicit joint points.
    Joints(JointsSpec),
}

/// Generator parameters (mm, deg).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeneratorSpec {
    /// Base joint circle radius (mm).
    pub base_radius_mm: Spanned<f64>,
    /// Platform joint circle radius (mm).
    pub platform_radius_mm: Spanned<f64>,
    /// Half the angle between the two joints of a base pair (deg), in [0, 60).
    pub base_half_angle_deg: Spanned<f64>,
    /// Half the angle between the two joints of a platform pair (deg), in [0, 60).
    pub platform_half_angle_deg: Spanned<f64>,
    /// X of the base joint plane, in B (mm).
    pub base_axial_mm: Spanned<f64>,
    /// X of the platform joint plane, in A (mm).
    pub platform_axial_mm: Spanned<f64>,
}

/// Explicit joints (mm): leg i joins `base_mm[i]` (in B) to `platform_mm[i]` (in A).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointsSpec {
    /// Six base joints in B (mm).
    pub base_mm: Spanned<Vec<[f64; 3]>>,
    /// Six platform joints in A (mm).
    pub platform_mm: Spanned<Vec<[f64; 3]>>,
}

/// Leg stroke and force limits.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LegSpec {
    /// Shortest leg length (mm).
    pub min_length_mm: Spanned<f64>,
    /// Longest leg length (mm).
    pub max_length_mm: Spanned<f64>,
    /// Largest admissible leg force magnitude (N).
    pub max_force_n: Spanned<f64>,
}

/// Mass properties of the moving body.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Mass (kg).
    pub mass_kg: Spanned<f64>,
    /// Centre of mass in A (mm).
    pub com_mm: Spanned<[f64; 3]>,
    /// Inertia about the centre of mass, in A's axes (kg m²), a symmetric 3x3 matrix.
    pub inertia_kg_m2: Spanned<[[f64; 3]; 3]>,
    /// What the body is made of (free text).
    #[serde(default)]
    pub parts: String,
}

/// The resolved robot, SI units.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Robot {
    /// Name.
    pub name: String,
    /// Source of the numbers.
    pub source: String,
    /// Joints (m), as resolved.
    #[serde(serialize_with = "serialize_geometry")]
    pub geometry: StewartGeometry,
    /// Shortest leg (m).
    pub min_leg_length_m: f64,
    /// Longest leg (m).
    pub max_leg_length_m: f64,
    /// Leg force limit (N).
    pub max_leg_force_n: f64,
    /// Moving body.
    #[serde(serialize_with = "serialize_body")]
    pub body: MassProperties,
    /// What the body is made of.
    pub body_parts: String,
    /// Largest acceptable Jacobian condition number.
    pub max_jacobian_condition: f64,
}

fn serialize_geometry<S: serde::Serializer>(g: &StewartGeometry, s: S) -> Result<S::Ok, S::Error> {
    #[derive(Serialize)]
    struct G {
        base_joints_m: Vec<[f64; 3]>,
        platform_joints_m: Vec<[f64; 3]>,
    }
    G {
        base_joints_m: g.base.iter().map(|v| [v.x, v.y, v.z]).collect(),
        platform_joints_m: g.platform.iter().map(|v| [v.x, v.y, v.z]).collect(),
    }
    .serialize(s)
}

fn serialize_body<S: serde::Serializer>(b: &MassProperties, s: S) -> Result<S::Ok, S::Error> {
    #[derive(Serialize)]
    struct B {
        mass_kg: f64,
        com_in_a_m: [f64; 3],
        inertia_about_com_in_a_kg_m2: [[f64; 3]; 3],
    }
    let i = &b.inertia_com;
    B {
        mass_kg: b.mass,
        com_in_a_m: [b.com.x, b.com.y, b.com.z],
        inertia_about_com_in_a_kg_m2: [
            [i[(0, 0)], i[(0, 1)], i[(0, 2)]],
            [i[(1, 0)], i[(1, 1)], i[(1, 2)]],
            [i[(2, 0)], i[(2, 1)], i[(2, 2)]],
        ],
    }
    .serialize(s)
}

const MM: f64 = 1e-3;

/// Largest robot dimension (mm): joint coordinates, radii, leg lengths, centre of mass.
pub const ROBOT_SIZE_MM: f64 = 10_000.0;

/// Read and resolve a robot file.
pub fn load_robot(path: &Path) -> Result<Robot, crate::error::InputError> {
    let file: RobotFile = super::read_yaml(path)?;
    resolve_robot(path, file)
}

/// Check a parsed robot file and convert it to SI.
pub fn resolve_robot(path: &Path, file: RobotFile) -> Result<Robot, crate::error::InputError> {
    let c = Checker { file: path };
    let geometry = match &file.geometry {
        GeometrySpec::Generator(g) => {
            let half =
                |field: &str, v: &Spanned<f64>| c.in_range(field, v, 0.0, 60.0, 1f64.to_radians());
            let radius = |field: &str, v: &Spanned<f64>| {
                c.bounded(field, v, (1e-3, ROBOT_SIZE_MM), "mm", MM)
            };
            let axial = |field: &str, v: &Spanned<f64>| {
                c.bounded(field, v, (-ROBOT_SIZE_MM, ROBOT_SIZE_MM), "mm", MM)
            };
            StewartGeometry::from_generator(
                radius("geometry.generator.base_radius_mm", &g.base_radius_mm)?,
                radius(
                    "geometry.generator.platform_radius_mm",
                    &g.platform_radius_mm,
                )?,
                half(
                    "geometry.generator.base_half_angle_deg",
                    &g.base_half_angle_deg,
                )?,
                half(
                    "geometry.generator.platform_half_angle_deg",
                    &g.platform_half_angle_deg,
                )?,
                axial("geometry.generator.base_axial_mm", &g.base_axial_mm)?,
                axial("geometry.generator.platform_axial_mm", &g.platform_axial_mm)?,
            )
        }
        GeometrySpec::Joints(j) => {
            let six = |field: &str, v: &Spanned<Vec<[f64; 3]>>| -> Result<[Vector3<f64>; 6], _> {
                if v.value.len() != 6 {
                    return Err(c.error_at(
                        field,
                        v,
                        format!("expected 6 joints, got {}", v.value.len()),
                    ));
                }
                let mut out = [Vector3::zeros(); 6];
                for (i, (o, p)) in out.iter_mut().zip(&v.value).enumerate() {
                    let spanned = Spanned::new(*p, v.referenced, v.defined);
                    *o = c.bounded_vector(
                        &format!("{field}[{i}]"),
                        &spanned,
                        ROBOT_SIZE_MM,
                        "mm",
                        MM,
                    )?;
                }
                Ok(out)
            };
            StewartGeometry {
                base: six("geometry.joints.base_mm", &j.base_mm)?,
                platform: six("geometry.joints.platform_mm", &j.platform_mm)?,
            }
        }
    };
    let leg = |field: &str, v: &Spanned<f64>| c.bounded(field, v, (1e-3, ROBOT_SIZE_MM), "mm", MM);
    let min_leg_length_m = leg("legs.min_length_mm", &file.legs.min_length_mm)?;
    let max_leg_length_m = leg("legs.max_length_mm", &file.legs.max_length_mm)?;
    if max_leg_length_m <= min_leg_length_m {
        return Err(c.error_at(
            "legs.max_length_mm",
            &file.legs.max_length_mm,
            "expected max_length_mm > min_length_mm",
        ));
    }
    let max_leg_force_n = c.bounded(
        "legs.max_force_n",
        &file.legs.max_force_n,
        (1e-3, 1e7),
        "N",
        1.0,
    )?;
    let b = &file.moving_body;
    let mass = c.bounded("moving_body.mass_kg", &b.mass_kg, (1e-6, 1e4), "kg", 1.0)?;
    let com = c.bounded_vector("moving_body.com_mm", &b.com_mm, ROBOT_SIZE_MM, "mm", MM)?;
    if b.inertia_kg_m2
        .value
        .iter()
        .flatten()
        .any(|x| !super::at_most(x.abs(), 1e4))
    {
        return Err(c.error_at(
            "moving_body.inertia_kg_m2",
            &b.inertia_kg_m2,
            "expected entries in [-1e4, 1e4] kg m^2",
        ));
    }
    let inertia = Matrix3::from_fn(|i, j| b.inertia_kg_m2.value[i][j]);
    if (inertia - inertia.transpose()).abs().max() > 1e-9 * inertia.abs().max().max(1e-300) {
        return Err(c.error_at(
            "moving_body.inertia_kg_m2",
            &b.inertia_kg_m2,
            "expected a symmetric matrix",
        ));
    }
    let eig = inertia.symmetric_eigenvalues();
    if eig.min() <= 0.0 {
        return Err(c.error_at(
            "moving_body.inertia_kg_m2",
            &b.inertia_kg_m2,
            format!(
                "expected a positive definite matrix, smallest eigenvalue {:.3e}",
                eig.min()
            ),
        ));
    }
    let mut sorted = [eig[0], eig[1], eig[2]];
    sorted.sort_by(f64::total_cmp);
    if sorted[0] + sorted[1] < sorted[2] * (1.0 - 1e-9) {
        return Err(c.error_at(
            "moving_body.inertia_kg_m2",
            &b.inertia_kg_m2,
            "principal moments violate the triangle inequality (not a physical body)",
        ));
    }
    let max_jacobian_condition = match &file.max_jacobian_condition {
        Some(v) => c.bounded("max_jacobian_condition", v, (1.0, 1e12), "", 1.0)?,
        None => 1000.0,
    };
    Ok(Robot {
        name: file.name,
        source: file.source,
        geometry,
        min_leg_length_m,
        max_leg_length_m,
        max_leg_force_n,
        body: MassProperties {
            mass,
            com,
            inertia_com: inertia,
        },
        body_parts: b.parts.clone(),
        max_jacobian_condition,
    })
}
