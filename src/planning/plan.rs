//! A planned path: waypoints of the distal fragment joined by translations, rotations about the
//! fracture centre (A's origin), or combined geodesic moves; and the experiment YAML that
//! replays it with `reductio run`.
//!
//! Every segment runs at the case's speed limits with a trapezoidal profile whose ramps reach
//! the cruise speed at the acceleration limits, so the speed and acceleration bounds hold by
//! construction (and the replay checks them). Path length counts a rotation at `ρ` mm per rad:
//! `ℓ = Σ |Δp| + ρ |θ|`, with `p` the fracture centre and `θ` the rotation vector of a segment.

use super::case::Constraints;
use crate::mechanics::pose::Pose;
use crate::path::{Action, Motion, PlannedPath, Profile};
use nalgebra::{Unit, UnitQuaternion, Vector3};
use std::fmt::Write as _;

/// How a segment moves between its two waypoints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SegmentKind {
    /// Translation only (the orientation of both waypoints must agree).
    Translate,
    /// Rotation about the fracture centre only (the positions must agree).
    Rotate,
    /// Both at once, along the geodesic.
    Move,
}

/// Waypoints and the segments between them.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Poses of A in B, from start to goal.
    pub waypoints: Vec<Pose>,
    /// `waypoints.len() - 1` segment kinds.
    pub kinds: Vec<SegmentKind>,
    /// A label per segment.
    pub labels: Vec<String>,
}

/// Rotation vector (rad, in B) that turns `from` into `to`: `exp([θ]×) R_from = R_to`.
pub fn rotation_between(from: &Pose, to: &Pose) -> Vector3<f64> {
    (to.rotation * from.rotation.inverse()).scaled_axis()
}

/// The pose a fraction `s` along the geodesic from `a` to `b` (pivot at A's origin).
pub fn interpolate(a: &Pose, b: &Pose, s: f64) -> Pose {
    let theta = rotation_between(a, b);
    Pose {
        position: a.position + (b.position - a.position) * s,
        rotation: UnitQuaternion::from_scaled_axis(theta * s) * a.rotation,
    }
}

impl Plan {
    /// A plan that starts at `start`.
    pub fn new(start: Pose) -> Self {
        Plan {
            waypoints: vec![start],
            kinds: Vec::new(),
            labels: Vec::new(),
        }
    }

    /// Append a segment to `to`, skipped when it does not move (below 1 nm and 1 nrad).
    pub fn push(&mut self, to: Pose, kind: SegmentKind, label: &str) {
        let last = self.waypoints[self.waypoints.len() - 1];
        let dp = (to.position - last.position).norm();
        let dr = rotation_between(&last, &to).norm();
        if dp < 1e-9 && dr < 1e-9 {
            return;
        }
        self.waypoints.push(to);
        self.kinds.push(kind);
        self.labels.push(label.to_string());
    }

    /// The last pose.
    pub fn end(&self) -> Pose {
        self.waypoints[self.waypoints.len() - 1]
    }

    /// Path length (m), rotations counted at `rho` m per rad.
    pub fn length(&self, rho: f64) -> f64 {
        self.waypoints
            .windows(2)
            .map(|w| {
                (w[1].position - w[0].position).norm() + rho * rotation_between(&w[0], &w[1]).norm()
            })
            .sum()
    }

    /// Poses along the path, no more than `step` (m of path length) apart, both ends included.
    pub fn sample_poses(&self, step: f64, rho: f64) -> Vec<Pose> {
        let mut out = vec![self.waypoints[0]];
        for w in self.waypoints.windows(2) {
            let len = (w[1].position - w[0].position).norm()
                + rho * rotation_between(&w[0], &w[1]).norm();
            let n = ((len / step).ceil() as usize).max(1);
            for i in 1..=n {
                out.push(interpolate(&w[0], &w[1], i as f64 / n as f64));
            }
        }
        out
    }

    /// The actions of the replay, at the case's speed and acceleration limits.
    pub fn actions(&self, c: &Constraints) -> Vec<Action> {
        self.waypoints
            .windows(2)
            .zip(self.kinds.iter().zip(&self.labels))
            .map(|(w, (kind, label))| segment_action(&w[0], &w[1], *kind, label, c))
            .collect()
    }

    /// Duration (s) of the replay.
    pub fn duration(&self, c: &Constraints) -> f64 {
        self.actions(c).iter().map(Action::duration).sum()
    }

    /// The replayed path (pivot at A's origin).
    pub fn planned_path(&self, c: &Constraints) -> PlannedPath {
        PlannedPath::new(self.waypoints[0], Vector3::zeros(), self.actions(c))
    }
}

/// One segment as an action of the path layer.
fn segment_action(a: &Pose, b: &Pose, kind: SegmentKind, label: &str, c: &Constraints) -> Action {
    let dp = b.position - a.position;
    let theta = rotation_between(a, b);
    let (motion, amount, speed, accel_time) = match kind {
        SegmentKind::Translate => (
            Motion::Translate(Unit::new_normalize(dp)),
            dp.norm(),
            c.max_speed_m_s,
            c.max_speed_m_s / c.max_accel_m_s2,
        ),
        SegmentKind::Rotate => (
            Motion::Rotate(Unit::new_normalize(theta)),
            theta.norm(),
            c.max_speed_rad_s,
            c.max_speed_rad_s / c.max_accel_rad_s2,
        ),
        SegmentKind::Move => {
            let rate = move_rate(dp.norm(), theta.norm(), c);
            // Ramp long enough for both the pivot's and the angular acceleration.
            let tb =
                (rate * dp.norm() / c.max_accel_m_s2).max(rate * theta.norm() / c.max_accel_rad_s2);
            (
                Motion::Move {
                    translation: dp,
                    rotation: theta,
                },
                1.0,
                rate,
                tb,
            )
        }
    };
    Action {
        label: label.to_string(),
        motion,
        amount,
        speed,
        profile: Profile::Trapezoidal {
            accel_time_s: accel_time,
        },
    }
}

/// The progress rate (1/s) of a move that keeps both cruise speeds within their limits, as the
/// experiment loader computes it from `speed_mm_s` and `speed_deg_s`.
fn move_rate(dp: f64, dr: f64, c: &Constraints) -> f64 {
    (c.max_speed_m_s / dp).min(c.max_speed_rad_s / dr)
}

/// Which analysis the written experiment runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReplayAnalysis {
    /// Inverse dynamics.
    Inverse,
    /// Forward dynamics with prescribed legs (BDF, rtol 1e-8).
    Forward,
}

/// The experiment YAML that replays `plan`; `robot` and `model` as written (relative to the
/// experiment's directory).
#[allow(clippy::too_many_arguments)]
pub fn experiment_yaml(
    name: &str,
    description: &str,
    robot: &str,
    model: &str,
    gravity: [f64; 3],
    plan: &Plan,
    c: &Constraints,
    analysis: ReplayAnalysis,
) -> String {
    let mut y = String::new();
    let p0 = plan.waypoints[0];
    let a0 = p0.fixed_xyz_angles();
    let _ = writeln!(
        y,
        "# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`."
    );
    let _ = writeln!(y, "name: {}", quote(name));
    let _ = writeln!(y, "description: {}", quote(description));
    let _ = writeln!(y, "robot: {}", quote(robot));
    let _ = writeln!(y, "model: {}", quote(model));
    let _ = writeln!(
        y,
        "analysis: {}",
        match analysis {
            ReplayAnalysis::Inverse => "inverse",
            ReplayAnalysis::Forward => "forward",
        }
    );
    if analysis == ReplayAnalysis::Forward {
        let _ = writeln!(y, "forward:");
        let _ = writeln!(
            y,
            "  drive: {{prescribed-legs: {{baumgarte_rate_rad_s: 50}}}}"
        );
        let _ = writeln!(y, "  solver: {{kind: bdf, rtol: 1.0e-8, atol: 1.0e-10}}");
    }
    let _ = writeln!(
        y,
        "gravity_m_s2: [{}, {}, {}]",
        gravity[0], gravity[1], gravity[2]
    );
    let _ = writeln!(
        y,
        "start_pose: {{translation_mm: [{}, {}, {}], rotation_deg: [{}, {}, {}]}}",
        p0.position.x * 1e3,
        p0.position.y * 1e3,
        p0.position.z * 1e3,
        a0[0].to_degrees(),
        a0[1].to_degrees(),
        a0[2].to_degrees()
    );
    let _ = writeln!(
        y,
        "pivot_in_platform_mm: [0, 0, 0]   # the distal fragment's fracture centre"
    );
    let _ = writeln!(y, "sample_rate_hz: 100");
    let _ = writeln!(y, "outputs: {{figures: false}}");
    let _ = writeln!(y, "actions:");
    for ((w, kind), label) in plan.waypoints.windows(2).zip(&plan.kinds).zip(&plan.labels) {
        let dp = (w[1].position - w[0].position) * 1e3;
        let th = rotation_between(&w[0], &w[1]).map(f64::to_degrees);
        let v = c.max_speed_m_s * 1e3;
        let wd = c.max_speed_rad_s.to_degrees();
        let action = segment_action(&w[0], &w[1], *kind, label, c);
        let Profile::Trapezoidal { accel_time_s } = action.profile else {
            continue;
        };
        let profile = format!("profile: {{trapezoidal: {{accel_time_s: {accel_time_s}}}}}");
        let _ = match kind {
            SegmentKind::Translate => writeln!(
                y,
                "  - translate: {{label: {}, axis: [{}, {}, {}], amount_mm: {}, speed_mm_s: {v}, {profile}}}",
                quote(label),
                dp.x,
                dp.y,
                dp.z,
                dp.norm()
            ),
            SegmentKind::Rotate => writeln!(
                y,
                "  - rotate: {{label: {}, axis: [{}, {}, {}], amount_deg: {}, speed_deg_s: {wd}, {profile}}}",
                quote(label),
                th.x,
                th.y,
                th.z,
                th.norm()
            ),
            SegmentKind::Move => writeln!(
                y,
                "  - move: {{label: {}, translation_mm: [{}, {}, {}], rotation_deg: [{}, {}, {}], speed_mm_s: {v}, speed_deg_s: {wd}, {profile}}}",
                quote(label),
                dp.x,
                dp.y,
                dp.z,
                th.x,
                th.y,
                th.z
            ),
        };
    }
    y
}

/// A double-quoted YAML string.
fn quote(s: &str) -> String {
    format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""))
}
