//! The model file's wrapped muscle paths: the full path (points on B or A) and one wrap
//! cylinder, each in the frame of its fragment, with its source.
//!
//! ```yaml
//! - name: semimem_r
//!   ...                             # constants as for a straight muscle
//!   path:                           # replaces proximal_mm / distal_mm
//!     - {name: semimem_r-P1, frame: B, mm: [222.1572, -14.1231, -37.3144]}
//!     - {name: semimem_r-P2, frame: A, mm: [-188.458, -19.1284, -23.8908]}
//!   wrap:
//!     name: SM_at_condyles_r
//!     type: cylinder                # OpenSim WrapCylinder
//!     frame: A                      # the fragment carrying it (B or A)
//!     centre_mm: [-166.758, 0.4716, 4.1092]
//!     x_axis: [0, 0.0998, 0.995]    # cylinder x axis (quadrants refer to x and y)
//!     z_axis: [0, 0.995, -0.0998]   # the cylinder's axis; y = z × x
//!     radius_mm: 35.2               # > 0
//!     length_mm: 100                # > 0, centred on centre_mm
//!     quadrant: all                 # all, +x, -x, +y, -y (OpenSim's strings)
//!     active: true                  # default true
//!     range: [1, 2]                 # 1-based first and last path point; default the whole path
//!     source: "..."
//! ```
//!
//! Lengths in mm, SI after loading. The mechanics is in [`crate::mechanics::wrap`].

use super::Checker;
use crate::error::InputError;
use crate::mechanics::muscle_path::{MusclePath, PathPoint};
use crate::mechanics::wrap::{Fragment, Quadrant, WrapCylinder};
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use serde_saphyr::Spanned;

const MM: f64 = 1e-3;

/// A fragment as written: `B` (proximal) or `A` (distal).
#[derive(Debug, Deserialize, Serialize, Clone, Copy, PartialEq, Eq)]
pub enum FrameSpec {
    /// Proximal fragment, robot base frame.
    B,
    /// Distal fragment, moving-platform frame.
    A,
}

impl FrameSpec {
    fn fragment(self) -> Fragment {
        match self {
            FrameSpec::B => Fragment::Proximal,
            FrameSpec::A => Fragment::Distal,
        }
    }
}

/// One path point as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathPointSpec {
    /// Name (as in the source model).
    #[serde(default)]
    pub name: Option<String>,
    /// `B` or `A`.
    pub frame: FrameSpec,
    /// Location in that frame (mm).
    pub mm: Spanned<[f64; 3]>,
}

/// The kind of wrap surface (only cylinders).
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum SurfaceKind {
    /// OpenSim `WrapCylinder`.
    Cylinder,
}

/// A wrap surface as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WrapSpec {
    /// Name (as in the source model).
    pub name: String,
    /// Surface type.
    #[serde(rename = "type")]
    pub kind: SurfaceKind,
    /// `B` or `A`: the fragment carrying it.
    pub frame: FrameSpec,
    /// Centre in that frame (mm).
    pub centre_mm: Spanned<[f64; 3]>,
    /// Cylinder x axis in that frame (unit).
    pub x_axis: Spanned<[f64; 3]>,
    /// Cylinder axis (z) in that frame (unit), orthogonal to `x_axis`.
    pub z_axis: Spanned<[f64; 3]>,
    /// Radius (mm), > 0.
    pub radius_mm: Spanned<f64>,
    /// Length along the axis (mm), > 0.
    pub length_mm: Spanned<f64>,
    /// OpenSim quadrant string.
    #[serde(default)]
    pub quadrant: Option<Spanned<String>>,
    /// Whether the surface is used (default true).
    #[serde(default)]
    pub active: Option<bool>,
    /// 1-based first and last path point whose segments may wrap (default: all).
    #[serde(default)]
    pub range: Option<Spanned<[usize; 2]>>,
    /// Where the numbers come from.
    #[serde(default)]
    pub source: Option<String>,
}

/// A checked path point (SI).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResolvedPathPoint {
    /// Name.
    pub name: Option<String>,
    /// `B` or `A`.
    pub frame: FrameSpec,
    /// Location in that frame (m).
    pub location_m: [f64; 3],
}

/// A checked wrap cylinder (SI).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResolvedWrap {
    /// Name.
    pub name: String,
    /// `B` or `A`.
    pub frame: FrameSpec,
    /// Centre (m).
    pub centre_m: [f64; 3],
    /// Unit x axis, orthogonal to `z_axis`.
    pub x_axis: [f64; 3],
    /// Unit cylinder axis.
    pub z_axis: [f64; 3],
    /// Radius (m).
    pub radius_m: f64,
    /// Length (m).
    pub length_m: f64,
    /// Quadrant.
    pub quadrant: Quadrant,
    /// Active flag.
    pub active: bool,
    /// 1-based first and last path point.
    pub range: [usize; 2],
    /// Source.
    pub source: Option<String>,
}

/// A checked wrapped path.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WrappedPath {
    /// Points in path order.
    pub points: Vec<ResolvedPathPoint>,
    /// The wrap surface, if any.
    pub wrap: Option<ResolvedWrap>,
}

impl WrappedPath {
    /// The mechanics-layer path, with `fixed_length` (m) added.
    pub fn build(&self, fixed_length: f64) -> Result<MusclePath, String> {
        let points = self
            .points
            .iter()
            .map(|p| PathPoint {
                fragment: p.frame.fragment(),
                location: p.location_m.into(),
            })
            .collect();
        let wrap = self.wrap.as_ref().map(|w| {
            let z = Vector3::from(w.z_axis);
            let x = Vector3::from(w.x_axis);
            WrapCylinder {
                name: w.name.clone(),
                fragment: w.frame.fragment(),
                centre: w.centre_m.into(),
                axes: Matrix3::from_columns(&[x, z.cross(&x), z]),
                radius: w.radius_m,
                length: w.length_m,
                quadrant: w.quadrant,
                active: w.active,
                range: (w.range[0] - 1, w.range[1] - 1),
            }
        });
        MusclePath::new(points, wrap, fixed_length).map_err(|e| e.to_string())
    }

    /// Applies `f` to every location (path points and the cylinder centre, m), as a sensitivity
    /// study perturbs load points.
    pub fn map_locations(&mut self, mut f: impl FnMut(&mut [f64; 3])) {
        for p in &mut self.points {
            f(&mut p.location_m);
        }
        if let Some(w) = &mut self.wrap {
            f(&mut w.centre_m);
        }
    }

    /// Applies `f` to every location fixed to the distal fragment A (m): the points in frame A
    /// and the centre of a cylinder in frame A (its axes stay), as a fixation offset moves them.
    /// Points and a cylinder on B stay.
    pub fn map_distal_locations(&mut self, mut f: impl FnMut(&mut [f64; 3])) {
        for p in self.points.iter_mut().filter(|p| p.frame == FrameSpec::A) {
            f(&mut p.location_m);
        }
        if let Some(w) = self.wrap.as_mut().filter(|w| w.frame == FrameSpec::A) {
            f(&mut w.centre_m);
        }
    }
}

/// Checks a written path and wrap of muscle `muscle` (`prefix` names it in errors:
/// `muscles[3]`). Every message names the muscle and, for the surface, the object.
pub fn resolve(
    c: &Checker,
    prefix: &str,
    muscle: &str,
    path: &Spanned<Vec<PathPointSpec>>,
    wrap: Option<&WrapSpec>,
) -> Result<WrappedPath, InputError> {
    let f = |key: &str| format!("{prefix}.{key}");
    if path.value.len() < 2 {
        return Err(c.error_at(
            &f("path"),
            path,
            format!("muscle {muscle}: a path needs at least two points"),
        ));
    }
    let points: Vec<ResolvedPathPoint> = path
        .value
        .iter()
        .map(|p| ResolvedPathPoint {
            name: p.name.clone(),
            frame: p.frame,
            location_m: (Vector3::from(p.mm.value) * MM).into(),
        })
        .collect();
    if !points.windows(2).any(|w| w[0].frame != w[1].frame) {
        return Err(c.error_at(
            &f("path"),
            path,
            format!(
                "muscle {muscle}: the path does not cross the fracture (all points in one frame)"
            ),
        ));
    }
    let Some(w) = wrap else {
        return Ok(WrappedPath { points, wrap: None });
    };
    let g = |key: &str| format!("{prefix}.wrap.{key}");
    let who = format!("muscle {muscle}, wrap object {}", w.name);
    let positive = |key: &str, v: &Spanned<f64>| {
        if v.value.is_finite() && v.value > 0.0 {
            Ok(v.value * MM)
        } else {
            Err(c.error_at(
                &g(key),
                v,
                format!("{who}: expected {key} > 0, got {}", v.value),
            ))
        }
    };
    let radius_m = positive("radius_mm", &w.radius_mm)?;
    let length_m = positive("length_mm", &w.length_mm)?;
    let quadrant = match &w.quadrant {
        None => Quadrant::All,
        Some(q) => Quadrant::parse(&q.value)
            .map_err(|m| c.error_at(&g("quadrant"), q, format!("{who}: {m}")))?,
    };
    let unit = |key: &str, v: &Spanned<[f64; 3]>| {
        let a = Vector3::from(v.value);
        if (a.norm() - 1.0).abs() < 1e-6 {
            Ok(a.normalize())
        } else {
            Err(c.error_at(
                &g(key),
                v,
                format!("{who}: expected a unit vector, |{key}| = {}", a.norm()),
            ))
        }
    };
    let z = unit("z_axis", &w.z_axis)?;
    let x = unit("x_axis", &w.x_axis)?;
    if x.dot(&z).abs() > 1e-6 {
        return Err(c.error_at(
            &g("x_axis"),
            &w.x_axis,
            format!(
                "{who}: x_axis is not orthogonal to z_axis (dot {})",
                x.dot(&z)
            ),
        ));
    }
    let x = (x - z * x.dot(&z)).normalize();
    let n = points.len();
    let range = match &w.range {
        None => [1, n],
        Some(r) => {
            let [a, b] = r.value;
            if !(1 <= a && a < b && b <= n) {
                return Err(c.error_at(
                    &g("range"),
                    r,
                    format!(
                        "{who}: range [{a}, {b}] is outside the path (1-based points, first < last <= {n})"
                    ),
                ));
            }
            r.value
        }
    };
    Ok(WrappedPath {
        points,
        wrap: Some(ResolvedWrap {
            name: w.name.clone(),
            frame: w.frame,
            centre_m: (Vector3::from(w.centre_mm.value) * MM).into(),
            x_axis: x.into(),
            z_axis: z.into(),
            radius_m,
            length_m,
            quadrant,
            active: w.active.unwrap_or(true),
            range,
            source: w.source.clone(),
        }),
    })
}

/// A path point written back (mm).
#[derive(Debug, Serialize)]
pub struct PathPointOut {
    #[serde(skip_serializing_if = "Option::is_none")]
    name: Option<String>,
    frame: FrameSpec,
    mm: [f64; 3],
}

/// A wrap surface written back (mm).
#[derive(Debug, Serialize)]
pub struct WrapOut {
    name: String,
    #[serde(rename = "type")]
    kind: &'static str,
    frame: FrameSpec,
    centre_mm: [f64; 3],
    x_axis: [f64; 3],
    z_axis: [f64; 3],
    radius_mm: f64,
    length_mm: f64,
    quadrant: &'static str,
    active: bool,
    range: [usize; 2],
    #[serde(skip_serializing_if = "Option::is_none")]
    source: Option<String>,
}

/// Round to `decimals` through the decimal text (the short number is the one written).
fn round(x: f64, decimals: usize) -> f64 {
    format!("{x:.decimals$}").parse().unwrap_or(x)
}

fn mm4(v: [f64; 3]) -> [f64; 3] {
    v.map(|x| round(x / MM, 4))
}

impl WrappedPath {
    /// The ends of the first segment that spans the fracture: (point in B, point in A), m.
    pub fn spanning_points(&self) -> (Vector3<f64>, Vector3<f64>) {
        for w in self.points.windows(2) {
            match (w[0].frame, w[1].frame) {
                (FrameSpec::B, FrameSpec::A) => {
                    return (w[0].location_m.into(), w[1].location_m.into())
                }
                (FrameSpec::A, FrameSpec::B) => {
                    return (w[1].location_m.into(), w[0].location_m.into())
                }
                _ => {}
            }
        }
        (
            self.points[0].location_m.into(),
            self.points[1].location_m.into(),
        )
    }

    /// The path as written in a model file.
    pub fn path_out(&self) -> Vec<PathPointOut> {
        self.points
            .iter()
            .map(|p| PathPointOut {
                name: p.name.clone(),
                frame: p.frame,
                mm: mm4(p.location_m),
            })
            .collect()
    }

    /// The wrap surface as written in a model file.
    pub fn wrap_out(&self) -> Option<WrapOut> {
        self.wrap.as_ref().map(|w| WrapOut {
            name: w.name.clone(),
            kind: "cylinder",
            frame: w.frame,
            centre_mm: mm4(w.centre_m),
            x_axis: w.x_axis.map(|x| round(x, 12)),
            z_axis: w.z_axis.map(|x| round(x, 12)),
            radius_mm: round(w.radius_m / MM, 4),
            length_mm: round(w.length_m / MM, 4),
            quadrant: w.quadrant.as_str(),
            active: w.active,
            range: w.range,
            source: w.source.clone(),
        })
    }
}

impl WrappedPath {
    /// Moves every point (and the cylinder) of B by `b` and of A by `a` (m).
    pub fn shift_fragments(&mut self, b: [f64; 3], a: [f64; 3]) {
        let add = |frame: FrameSpec, p: &mut [f64; 3]| {
            let o = match frame {
                FrameSpec::B => b,
                FrameSpec::A => a,
            };
            for (x, d) in p.iter_mut().zip(o) {
                *x += d;
            }
        };
        for p in &mut self.points {
            add(p.frame, &mut p.location_m);
        }
        if let Some(w) = &mut self.wrap {
            add(w.frame, &mut w.centre_m);
        }
    }
}
