//! The set-up figure: three orthographic views of the robot, the fixing support, the two bone
//! fragments and every muscle path, at chosen poses of a run.
//!
//! Views (B's axes; X the bone's axis, superior; Y lateral; Z anterior, up for a supine
//! patient): top (X-Y, looking down -Z), side (X-Z, looking along +Y) and axial (Y-Z, looking
//! along -X, from the hip). One row per pose. Drawn from a run's resolved robot and model and
//! the poses of its saved samples; nothing is simulated here.
//!
//! Shown per pose, for a Stewart platform: base joints b_i (in B) and platform joints c + R a_i,
//! the legs between them,
//! the fixing support (from the distal fragment's axis to the platform's joint centroid, when the
//! robot declares one) and the base mount (from the proximal fragment's axis to the base
//! centroid), the proximal fragment (B's origin to 250 mm along +X), the distal fragment (A's
//! origin to 200 mm along -X of A) and each muscle's path: the straight load line p_k -> c + R d_k,
//! or for a muscle given by its whole path (a wrapped model) the polyline through its path
//! points, proximal ones in B and distal ones at c + R x (a wrap arc is drawn as the chord
//! between the points it joins). For a serial arm, instead of the legs: the arm as the polyline
//! through its DH frame origins (base, joints, flange) at the joint values of the pose (closed
//! form, [`crate::mechanics::serial`]), and the tool (flange to A's origin).

use super::chart::{line_chart, ChartSpec, Markers, Panel, Series};
use super::PlotError;
use crate::mechanics::pose::Pose;
use crate::mechanics::serial::SerialArm;
use crate::mechanics::stewart::StewartGeometry;
use nalgebra::Vector3;
use std::path::{Path, PathBuf};

/// What the figure draws, in SI units.
#[derive(Debug, Clone)]
pub struct SetupScene {
    /// Robot name (for the title).
    pub robot: String,
    /// The robot to draw.
    pub geometry: SceneRobot,
    /// Whether the robot holds the bone through a fixing support (draw the support arm).
    pub has_support: bool,
    /// Every muscle's path.
    pub muscles: Vec<SetupMuscle>,
    /// The poses to draw, each with a caption.
    pub poses: Vec<(String, Pose)>,
}

/// The robot of a set-up figure.
#[derive(Debug, Clone)]
pub enum SceneRobot {
    /// A Stewart platform: base joints in B, platform joints in A.
    Legs(Box<StewartGeometry>),
    /// A serial arm.
    Arm(Box<SerialArm>),
}

/// A muscle as the figure draws it.
#[derive(Debug, Clone)]
pub struct SetupMuscle {
    /// Name.
    pub name: String,
    /// Path points in order, each with whether it rides on A (the distal fragment; the point is
    /// then in A, else in B), m.
    pub points: Vec<(bool, Vector3<f64>)>,
}

const VIEWS: [(&str, usize, usize); 3] = [
    ("top view (X-Y)", 0, 1),
    ("side view (X-Z)", 0, 2),
    ("axial view (Y-Z)", 1, 2),
];

fn segment(name: &str, a: &Vector3<f64>, b: &Vector3<f64>, i: usize, j: usize) -> Series {
    Series::new(
        name,
        vec![a[i] * 1e3, b[i] * 1e3],
        vec![a[j] * 1e3, b[j] * 1e3],
    )
}

fn centroid(points: &[Vector3<f64>; 6]) -> Vector3<f64> {
    points.iter().sum::<Vector3<f64>>() / 6.0
}

/// The panel of `caption`'s pose in one of [`VIEWS`]: `series` (the robot and the fragments)
/// with every muscle's path at `pose` drawn over them, in mm.
fn view_panel(
    scene: &SetupScene,
    pose: &Pose,
    caption: &str,
    (view, i, j): (&str, usize, usize),
    mut series: Vec<Series>,
) -> Panel {
    muscle_series(scene, pose, i, j, &mut series);
    Panel::new(
        format!("{caption}: {view}"),
        format!("{} (mm)", ["X", "Y", "Z"][i]),
        format!("{} (mm)", ["X", "Y", "Z"][j]),
        series,
    )
}

/// Each muscle's path at `pose` in the view `(i, j)`.
fn muscle_series(scene: &SetupScene, pose: &Pose, i: usize, j: usize, series: &mut Vec<Series>) {
    for muscle in &scene.muscles {
        let placed: Vec<Vector3<f64>> = muscle
            .points
            .iter()
            .map(|(on_a, x)| if *on_a { pose.transform_point(x) } else { *x })
            .collect();
        series.push(Series::new(
            "muscle paths",
            placed.iter().map(|x| x[i] * 1e3).collect(),
            placed.iter().map(|x| x[j] * 1e3).collect(),
        ));
    }
}

/// The three views of a serial arm at `pose`: its links through the DH frame origins, the
/// tool from the flange to A's origin, the fragments and the muscles. An unreachable pose
/// draws no arm (the run reports it).
fn arm_panels(
    scene: &SetupScene,
    arm: &SerialArm,
    caption: &str,
    pose: &Pose,
    site: &Vector3<f64>,
    distal_tip: &Vector3<f64>,
    panels: &mut Vec<Panel>,
) {
    let origins: Option<Vec<Vector3<f64>>> = arm.inverse(pose).ok().map(|q| {
        arm.frames(&q)
            .iter()
            .map(|f| f.translation.vector)
            .collect()
    });
    for (view, i, j) in VIEWS {
        let mut series = vec![
            segment(
                "proximal fragment",
                &Vector3::zeros(),
                &Vector3::new(0.25, 0.0, 0.0),
                i,
                j,
            ),
            segment("distal fragment", site, distal_tip, i, j),
        ];
        if let Some(o) = &origins {
            series.push(Series::new(
                "arm (DH frame origins)",
                o.iter().map(|p| p[i] * 1e3).collect(),
                o.iter().map(|p| p[j] * 1e3).collect(),
            ));
            series.push(segment("tool (flange to fragment)", &o[6], site, i, j));
        }
        panels.push(view_panel(scene, pose, caption, (view, i, j), series));
    }
}

/// Draw `scene` to `out_stem.svg` and `out_stem.png`; returns both paths.
pub fn write_setup_figure(scene: &SetupScene, out_stem: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let mut panels = Vec::new();
    for (caption, pose) in &scene.poses {
        let site = pose.transform_point(&Vector3::zeros());
        let distal_tip = pose.transform_point(&Vector3::new(-0.2, 0.0, 0.0));
        let g = match &scene.geometry {
            SceneRobot::Legs(g) => g,
            SceneRobot::Arm(arm) => {
                arm_panels(scene, arm, caption, pose, &site, &distal_tip, &mut panels);
                continue;
            }
        };
        let platform: Vec<Vector3<f64>> =
            g.platform.iter().map(|a| pose.transform_point(a)).collect();
        let base_c = centroid(&g.base);
        let plat_a = centroid(&g.platform);
        let plat_c = pose.transform_point(&plat_a);
        let bone_at_support = pose.transform_point(&Vector3::new(plat_a.x, 0.0, 0.0));
        for (view, i, j) in VIEWS {
            let mut series = Vec::new();
            series.push(segment(
                "proximal fragment",
                &Vector3::zeros(),
                &Vector3::new(0.25, 0.0, 0.0),
                i,
                j,
            ));
            series.push(segment("distal fragment", &site, &distal_tip, i, j));
            for (b, a) in g.base.iter().zip(&platform) {
                series.push(segment("legs", b, a, i, j));
            }
            let ring = |pts: &[Vector3<f64>]| {
                let mut x: Vec<f64> = pts.iter().map(|p| p[i] * 1e3).collect();
                let mut y: Vec<f64> = pts.iter().map(|p| p[j] * 1e3).collect();
                x.push(pts[0][i] * 1e3);
                y.push(pts[0][j] * 1e3);
                (x, y)
            };
            let (x, y) = ring(&g.base);
            series.push(Series::new("base joints", x, y));
            let (x, y) = ring(&platform);
            series.push(Series::new("platform joints", x, y));
            if scene.has_support {
                series.push(segment(
                    "fixing support / base mount",
                    &bone_at_support,
                    &plat_c,
                    i,
                    j,
                ));
                series.push(segment(
                    "fixing support / base mount",
                    &Vector3::new(base_c.x, 0.0, 0.0),
                    &base_c,
                    i,
                    j,
                ));
            }
            panels.push(view_panel(scene, pose, caption, (view, i, j), series));
        }
    }
    let rows = scene.poses.len().max(1) as u32;
    let spec = ChartSpec {
        title: format!(
            "Set-up: {}, fragments, {} muscle paths (axes scaled per view)",
            scene.robot,
            scene.muscles.len()
        ),
        panels,
        columns: 3,
        width: 1800,
        height: 150 + 520 * rows,
        markers: Markers::All,
    };
    line_chart(&spec, out_stem)
}
