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
//! fixing_support: {offset_mm: [0, 250, 0], rotation_deg: [0, 0, 0]}   # optional
//! ```
//!
//! ## The fixing support (Li et al. 2015, Sec. 2.1)
//!
//! In the paper the distal fragment is held by Schanz screws in a fixing support that a fast
//! connector joins to the moving platform; the proximal fragment is fixed to the robot's body.
//! Without `fixing_support` the joints are given directly in B and A (the coaxial ring of
//! `models/hexapod-default.yaml`). With it, the joints (generator or explicit) are given in the
//! robot's own frame S (its axis along S's X), and the support places S relative to the bone:
//!
//! ```text
//!   b_i = o + R_s b_i^S        (base joints, in B)
//!   a_i = o + R_s a_i^S        (platform joints, in A; A = B at the reduced pose)
//!   R_s = Rz(rz) Ry(ry) Rx(rx) (fixed X-Y-Z angles, `rotation_deg`), o = `offset_mm`
//! ```
//!
//! The same transform for both rings: the platform's own geometry and the legs at the reduced
//! pose are those of the ring robot, only moved. `moving_body` stays in A (the bone frame);
//! changing the offset (for example by `reductio calibrate`, kind `support-offset-factor`)
//! moves the joints, not the declared centre of mass.

use super::Checker;
use crate::mechanics::actuator::{Actuation, Actuators, StewartPlatform};
use crate::mechanics::pose::Pose;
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
    /// Joint layout of a Stewart platform (give this and `legs`, or `serial`).
    #[serde(default)]
    pub geometry: Option<Spanned<GeometrySpec>>,
    /// Leg limits of a Stewart platform.
    #[serde(default)]
    pub legs: Option<Spanned<LegSpec>>,
    /// A 6-axis serial arm instead of a Stewart platform ([`super::serial`]).
    #[serde(default)]
    pub serial: Option<Spanned<super::serial::SerialSpec>>,
    /// Platform + fixing support + distal fragment.
    pub moving_body: BodySpec,
    /// Largest acceptable condition number of the leg Jacobian (default 1000).
    #[serde(default)]
    pub max_jacobian_condition: Option<Spanned<f64>>,
    /// Where the fixing support places the robot frame S relative to the bone (default: S = B).
    #[serde(default)]
    pub fixing_support: Option<SupportSpec>,
    /// Provenance of a calibrated robot (written by `reductio calibrate`, informative on load).
    #[serde(default)]
    pub calibration: Option<super::model::CalibrationRecord>,
}

/// The fixing-support transform as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SupportSpec {
    /// Origin of the robot frame S in B at the reduced pose (mm).
    pub offset_mm: Spanned<[f64; 3]>,
    /// Orientation of S in B, fixed-axis X-Y-Z angles (deg), `R_s = Rz Ry Rx` (default 0).
    #[serde(default)]
    pub rotation_deg: Option<Spanned<[f64; 3]>>,
}

/// The resolved fixing support: S in B (and in A, which equals B at the reduced pose).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FixingSupport {
    /// Origin of S (m).
    pub offset_m: [f64; 3],
    /// Fixed-axis X-Y-Z angles of S (rad).
    pub rotation_rad: [f64; 3],
}

impl FixingSupport {
    /// The transform `x -> o + R_s x` as a pose.
    pub fn transform(&self) -> Pose {
        Pose::from_fixed_xyz(Vector3::from(self.offset_m), self.rotation_rad)
    }

    /// Place robot-frame joints: `b_i = o + R_s b_i^S`, `a_i = o + R_s a_i^S`.
    pub fn place(&self, robot_frame: &StewartGeometry) -> StewartGeometry {
        let t = self.transform();
        StewartGeometry {
            base: robot_frame.base.map(|b| t.transform_point(&b)),
            platform: robot_frame.platform.map(|a| t.transform_point(&a)),
        }
    }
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
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    /// Name.
    pub name: String,
    /// Source of the numbers.
    pub source: String,
    /// The actuators: a Stewart platform (joints in B and A after the fixing support, stroke,
    /// force limit) or a serial arm.
    pub actuation: Actuation,
    /// Stewart platform: joints (m) in the robot frame S, before the fixing support (equal to
    /// the platform's joints without one). `None` for a serial arm.
    pub robot_frame_geometry: Option<StewartGeometry>,
    /// The fixing support of a Stewart platform, if declared (a serial arm's is its tool
    /// transform).
    pub fixing_support: Option<FixingSupport>,
    /// Moving body.
    pub body: MassProperties,
    /// What the body is made of.
    pub body_parts: String,
    /// Largest acceptable Jacobian condition number.
    pub max_jacobian_condition: f64,
    /// Provenance of a calibrated robot (the record `reductio calibrate` wrote into the file):
    /// a model's fitted robot parameter is in effect only with the robot that carries the same
    /// record.
    pub calibration: Option<super::model::CalibrationRecord>,
}

impl Serialize for Robot {
    /// `resolved.json`'s robot: for a Stewart platform the joints, stroke and force limit (the
    /// layout of every earlier version); for a serial arm its `serial` section in SI.
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        struct Geometry<'a>(&'a StewartGeometry);
        impl Serialize for Geometry<'_> {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                serialize_geometry(self.0, s)
            }
        }
        struct Body<'a>(&'a MassProperties);
        impl Serialize for Body<'_> {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                serialize_body(self.0, s)
            }
        }
        let mut m = s.serialize_map(None)?;
        m.serialize_entry("name", &self.name)?;
        m.serialize_entry("source", &self.source)?;
        match &self.actuation {
            Actuation::Stewart(p) => {
                m.serialize_entry("geometry", &Geometry(&p.geometry))?;
                let frame = self.robot_frame_geometry.as_ref().unwrap_or(&p.geometry);
                m.serialize_entry("robot_frame_geometry", &Geometry(frame))?;
                m.serialize_entry("fixing_support", &self.fixing_support)?;
                m.serialize_entry("min_leg_length_m", &p.stroke_m[0])?;
                m.serialize_entry("max_leg_length_m", &p.stroke_m[1])?;
                m.serialize_entry("max_leg_force_n", &p.max_force_n)?;
            }
            Actuation::Serial(arm) => {
                m.serialize_entry("serial", &super::serial::SerialOut::new(arm))?;
            }
        }
        m.serialize_entry("body", &Body(&self.body))?;
        m.serialize_entry("body_parts", &self.body_parts)?;
        m.serialize_entry("max_jacobian_condition", &self.max_jacobian_condition)?;
        m.end()
    }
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

/// The Stewart platform's joints in S, stroke (m) and force limit (N), checked.
fn resolve_stewart(
    c: &Checker,
    geometry: &GeometrySpec,
    legs: &LegSpec,
) -> Result<(StewartGeometry, [f64; 2], f64), crate::error::InputError> {
    let robot_frame_geometry = match geometry {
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
    let min_leg_length_m = leg("legs.min_length_mm", &legs.min_length_mm)?;
    let max_leg_length_m = leg("legs.max_length_mm", &legs.max_length_mm)?;
    if max_leg_length_m <= min_leg_length_m {
        return Err(c.error_at(
            "legs.max_length_mm",
            &legs.max_length_mm,
            "expected max_length_mm > min_length_mm",
        ));
    }
    let max_leg_force_n =
        c.bounded("legs.max_force_n", &legs.max_force_n, (1e-3, 1e7), "N", 1.0)?;
    Ok((
        robot_frame_geometry,
        [min_leg_length_m, max_leg_length_m],
        max_leg_force_n,
    ))
}

/// Check a parsed robot file and convert it to SI.
pub fn resolve_robot(path: &Path, file: RobotFile) -> Result<Robot, crate::error::InputError> {
    let c = Checker { file: path };
    enum Kind {
        Stewart((StewartGeometry, [f64; 2], f64)),
        Serial(crate::mechanics::serial::SerialArm),
    }
    let kind =
        match (&file.geometry, &file.legs, &file.serial) {
            (Some(g), Some(l), None) => Kind::Stewart(resolve_stewart(&c, &g.value, &l.value)?),
            (None, None, Some(s)) => {
                Kind::Serial(super::serial::resolve_serial(&c, &s.value, ROBOT_SIZE_MM)?)
            }
            (Some(_), _, Some(s)) => {
                return Err(c.error_at(
                    "serial",
                    s,
                    "choose one of `geometry` (a Stewart platform) or `serial` (a serial arm)",
                ))
            }
            (_, Some(l), Some(_)) => {
                return Err(c.error_at(
                    "legs",
                    l,
                    "a serial arm has no `legs`: its limits are `serial.joint_range_deg` and \
                 `serial.max_torque_n_m`",
                ))
            }
            (Some(g), None, None) => {
                return Err(c.error_at(
                    "legs",
                    g,
                    "a Stewart platform needs `legs` (min_length_mm, max_length_mm, max_force_n)",
                ))
            }
            (None, Some(l), None) => {
                return Err(c.error_at(
                    "geometry",
                    l,
                    "`legs` belongs to a Stewart platform: give its `geometry` too",
                ))
            }
            (None, None, None) => return Err(c.error(
                "geometry",
                "expected `geometry` and `legs` (a Stewart platform) or `serial` (a serial arm)",
            )),
        };
    if let (Kind::Serial(_), Some(s)) = (&kind, &file.fixing_support) {
        return Err(c.error_at(
            "fixing_support.offset_mm",
            &s.offset_mm,
            "a serial arm holds the fragment through `serial.tool`; `fixing_support` places a \
             Stewart platform",
        ));
    }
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
    let fixing_support = file.fixing_support.as_ref().map(|s| FixingSupport {
        offset_m: s.offset_mm.value.map(|x| x * MM),
        rotation_rad: s
            .rotation_deg
            .as_ref()
            .map_or([0.0; 3], |r| r.value.map(f64::to_radians)),
    });
    if let Some(s) = &file.fixing_support {
        let finite = s.offset_mm.value.iter().all(|x| x.is_finite())
            && s.rotation_deg
                .as_ref()
                .is_none_or(|r| r.value.iter().all(|x| x.is_finite()));
        if !finite {
            return Err(c.error_at(
                "fixing_support.offset_mm",
                &s.offset_mm,
                "expected finite numbers",
            ));
        }
    }
    let (actuation, robot_frame_geometry) = match kind {
        Kind::Stewart((frame, stroke_m, max_force_n)) => {
            let geometry = fixing_support
                .as_ref()
                .map_or_else(|| frame.clone(), |s| s.place(&frame));
            (
                Actuation::Stewart(StewartPlatform {
                    geometry,
                    stroke_m,
                    max_force_n,
                }),
                Some(frame),
            )
        }
        Kind::Serial(arm) => (Actuation::Serial(arm), None),
    };
    Ok(Robot {
        name: file.name,
        source: file.source,
        actuation,
        robot_frame_geometry,
        fixing_support,
        body: MassProperties {
            mass,
            com,
            inertia_com: inertia,
        },
        body_parts: b.parts.clone(),
        max_jacobian_condition,
        calibration: file.calibration,
    })
}

impl Robot {
    /// Number of actuators (the legs of the Stewart platform, the joints of a serial arm): the
    /// columns per actuator in `timeseries.csv` and a leg-force table ([`crate::schema`]).
    pub fn actuator_count(&self) -> usize {
        self.actuation.count()
    }

    /// The Stewart platform, if the robot is one.
    pub fn stewart(&self) -> Option<&StewartPlatform> {
        self.actuation.stewart()
    }

    /// The Stewart platform, if the robot is one, to change (a study or test that moves a
    /// limit).
    pub fn stewart_mut(&mut self) -> Option<&mut StewartPlatform> {
        match &mut self.actuation {
            Actuation::Stewart(p) => Some(p),
            Actuation::Serial(_) => None,
        }
    }

    /// What the actuators are (legs or joints), for units and names.
    pub fn joint_kind(&self) -> crate::mechanics::actuator::JointKind {
        self.actuation.joint_kind()
    }

    /// The same robot with the fixing-support offset `offset_m` (m, in B): the joints are placed
    /// again (see the module docs); a robot without a support gets one with no rotation. A
    /// serial arm (which has no fixing support; the calibration loader refuses the kind) is
    /// returned unchanged.
    pub fn with_support_offset(&self, offset_m: [f64; 3]) -> Robot {
        let (Actuation::Stewart(_), Some(frame)) = (&self.actuation, &self.robot_frame_geometry)
        else {
            return self.clone();
        };
        let support = FixingSupport {
            offset_m,
            rotation_rad: self
                .fixing_support
                .as_ref()
                .map_or([0.0; 3], |s| s.rotation_rad),
        };
        let mut out = self.clone();
        if let Actuation::Stewart(p) = &mut out.actuation {
            p.geometry = support.place(frame);
        }
        out.fixing_support = Some(support);
        out
    }

    /// The robot as a robot file (explicit joints in S, mm and deg), preceded by `header` (each
    /// line a YAML comment), with `record` as its calibration provenance. Stewart platforms
    /// only (what `reductio calibrate` writes); a serial arm is an error.
    pub fn to_yaml(
        &self,
        header: &str,
        description: &str,
        record: Option<&super::model::CalibrationRecord>,
    ) -> Result<String, String> {
        let (Actuation::Stewart(p), Some(frame)) = (&self.actuation, &self.robot_frame_geometry)
        else {
            return Err("only a Stewart platform is written back as a robot file".into());
        };
        let mm = |v: &Vector3<f64>| [v.x, v.y, v.z].map(|x| round(x / MM, 1e-6));
        let i = &self.body.inertia_com;
        let out = RobotOut {
            name: &self.name,
            description,
            source: &self.source,
            geometry: GeometryOut {
                joints: JointsOut {
                    base_mm: frame.base.iter().map(mm).collect(),
                    platform_mm: frame.platform.iter().map(mm).collect(),
                },
            },
            legs: LegsOut {
                min_length_mm: round(p.stroke_m[0] / MM, 1e-6),
                max_length_mm: round(p.stroke_m[1] / MM, 1e-6),
                max_force_n: p.max_force_n,
            },
            moving_body: BodyOut {
                mass_kg: self.body.mass,
                com_mm: mm(&self.body.com),
                inertia_kg_m2: [
                    [i[(0, 0)], i[(0, 1)], i[(0, 2)]],
                    [i[(1, 0)], i[(1, 1)], i[(1, 2)]],
                    [i[(2, 0)], i[(2, 1)], i[(2, 2)]],
                ],
                parts: &self.body_parts,
            },
            max_jacobian_condition: self.max_jacobian_condition,
            fixing_support: self.fixing_support.as_ref().map(|s| SupportOut {
                offset_mm: s.offset_m.map(|x| round(x / MM, 1e-6)),
                rotation_deg: s.rotation_rad.map(|x| round(x.to_degrees(), 1e-9)),
            }),
            calibration: record,
        };
        let body = serde_saphyr::to_string(&out).map_err(|e| e.to_string())?;
        let mut text = String::new();
        for line in header.lines() {
            text.push_str("# ");
            text.push_str(line);
            text.push('\n');
        }
        text.push_str(&body);
        Ok(text)
    }
}

/// `x` rounded to a multiple of `step` (for short, stable written numbers).
fn round(x: f64, step: f64) -> f64 {
    let r = (x / step).round() * step;
    // Print e.g. 250 rather than 250.00000000000003.
    format!("{r:.9}").parse().unwrap_or(r)
}

#[derive(Serialize)]
struct RobotOut<'a> {
    name: &'a str,
    description: &'a str,
    source: &'a str,
    geometry: GeometryOut,
    legs: LegsOut,
    moving_body: BodyOut<'a>,
    max_jacobian_condition: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    fixing_support: Option<SupportOut>,
    #[serde(skip_serializing_if = "Option::is_none")]
    calibration: Option<&'a super::model::CalibrationRecord>,
}

#[derive(Serialize)]
struct GeometryOut {
    joints: JointsOut,
}

#[derive(Serialize)]
struct JointsOut {
    base_mm: Vec<[f64; 3]>,
    platform_mm: Vec<[f64; 3]>,
}

#[derive(Serialize)]
struct LegsOut {
    min_length_mm: f64,
    max_length_mm: f64,
    max_force_n: f64,
}

#[derive(Serialize)]
struct BodyOut<'a> {
    mass_kg: f64,
    com_mm: [f64; 3],
    inertia_kg_m2: [[f64; 3]; 3],
    parts: &'a str,
}

#[derive(Serialize)]
struct SupportOut {
    offset_mm: [f64; 3],
    rotation_deg: [f64; 3],
}
