//! Safety limits checked during a run, and the events where a run first crosses them.
//!
//! Every declared limit is a margin function `g(t) > 0` inside the limit, `g(t) <= 0` past it:
//!
//! ```text
//!   leg stroke          g = L_i - L_min,   g = L_max - L_i     (m), per leg i
//!   leg force           g = F_max - |F_i|                      (N), per leg i
//!   joint range         g = q_i - q_min,i, g = q_max,i - q_i   (rad), per joint i (serial arm)
//!   joint torque        g = τ_max,i - |τ_i|                    (N m), per joint i, where declared
//!   Jacobian condition  g = κ_max - κ(J)                       (1)
//! ```
//!
//! The limits come from the robot's [`Actuators::limits`]: a Stewart platform has the
//! stroke and force kinds, a serial arm the range and torque kinds.
//!
//! An event is the first time a margin reaches zero. Inverse runs find it on the planned path
//! by bisection between the two output samples that bracket the sign change (the path is
//! analytic, so the time is exact to round-off); forward runs hand the margins to the solver's
//! own root finding ([`crate::dae::DaeProblem::events`]), which stops on the step where a
//! margin changes sign and locates the root on the solver's interpolant.
//!
//! A run stops at an event if the limit is in the experiment's `stop_on` list (exit code
//! [`crate::error::EXIT_STOPPED_ON_LIMIT`]), or if it is a stroke or condition limit: past
//! them the robot cannot move (stroke) or the leg forces are not defined (a singular
//! Jacobian), so the run ends as a numerical failure (exit 3) with what it computed so far.
//! A leg force above the limit is recorded and the run goes on.

use crate::dae::{DaeProblem, Segment};
use crate::mechanics::actuator::{Actuators, JointKind};
use crate::mechanics::pose::Pose;
use crate::mechanics::stewart::condition_number;
use crate::system::{decode, ForwardSystem};
use nalgebra::{DMatrix, Vector6};
use serde::{Deserialize, Serialize};

/// The kinds of limits a run checks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LimitKind {
    /// A leg's length outside the robot's stroke (`legs.min_length_mm`, `legs.max_length_mm`).
    LegStroke,
    /// A leg's force magnitude above the robot's `legs.max_force_n`.
    LegForce,
    /// The robot Jacobian's condition number above the robot's `max_jacobian_condition`.
    JacobianCondition,
    /// A serial arm's joint angle outside its range (`serial.joint_range_deg`).
    JointRange,
    /// A serial arm's joint torque magnitude above its `serial.max_torque_n_m`.
    JointTorque,
}

impl LimitKind {
    /// Every kind, in declaration order.
    pub const ALL: [LimitKind; 5] = [
        LimitKind::LegStroke,
        LimitKind::LegForce,
        LimitKind::JacobianCondition,
        LimitKind::JointRange,
        LimitKind::JointTorque,
    ];

    /// The YAML / JSON name (`leg-stroke`, `leg-force`, `jacobian-condition`, `joint-range`,
    /// `joint-torque`).
    pub fn name(self) -> &'static str {
        match self {
            LimitKind::LegStroke => "leg-stroke",
            LimitKind::LegForce => "leg-force",
            LimitKind::JacobianCondition => "jacobian-condition",
            LimitKind::JointRange => "joint-range",
            LimitKind::JointTorque => "joint-torque",
        }
    }

    /// Whether a robot with actuators of `kind` has limits of this kind.
    pub fn applies_to(self, kind: JointKind) -> bool {
        match self {
            LimitKind::LegStroke | LimitKind::LegForce => kind == JointKind::Prismatic,
            LimitKind::JointRange | LimitKind::JointTorque => kind == JointKind::Revolute,
            LimitKind::JacobianCondition => true,
        }
    }

    /// Whether the limited value is an actuator effort (known only from inverse dynamics).
    pub fn is_effort(self) -> bool {
        matches!(self, LimitKind::LegForce | LimitKind::JointTorque)
    }

    /// Whether a run must end when it crosses this limit even if `stop_on` does not list it:
    /// the stroke (the robot cannot go there) and the condition limit (the leg forces are not
    /// defined near a singular pose).
    pub fn always_stops(self) -> bool {
        matches!(
            self,
            LimitKind::LegStroke | LimitKind::JointRange | LimitKind::JacobianCondition
        )
    }
}

/// One margin function.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limit {
    /// What it limits.
    pub kind: LimitKind,
    /// 0-based actuator (leg or joint), for the per-actuator limits.
    pub leg: Option<usize>,
    /// `true` for a lower bound (`value >= bound`), `false` for an upper one.
    pub lower: bool,
    /// The bound, in SI (m, N, rad, N m, 1).
    pub bound: f64,
}

/// What the margins are computed from at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimitInputs {
    /// Actuator coordinates: leg lengths (m) or joint angles (rad).
    pub leg_lengths: Vector6<f64>,
    /// Actuator efforts: leg forces (N) or joint torques (N m).
    pub leg_forces: Vector6<f64>,
    /// Condition number of the robot's Jacobian.
    pub jacobian_condition: f64,
}

/// The declared limits of a run and which of them stop it.
#[derive(Debug, Clone, PartialEq)]
pub struct SafetyLimits {
    /// The margin functions, in a fixed order.
    pub limits: Vec<Limit>,
    /// Kinds that end the run at their first crossing with exit code 5.
    pub stop_on: Vec<LimitKind>,
}

impl SafetyLimits {
    /// The robot's limits: range (two per actuator: the legs' stroke or the joints' range),
    /// effort (one per actuator that declares one) and condition.
    pub fn for_robot(robot: &crate::config::robot::Robot, stop_on: Vec<LimitKind>) -> Self {
        let (range_kind, effort_kind) = match robot.joint_kind() {
            JointKind::Prismatic => (LimitKind::LegStroke, LimitKind::LegForce),
            JointKind::Revolute => (LimitKind::JointRange, LimitKind::JointTorque),
        };
        let declared = robot.actuation.limits();
        let mut limits = Vec::with_capacity(19);
        for (leg, &[min, max]) in declared.range.iter().enumerate() {
            for (lower, bound) in [(true, min), (false, max)] {
                limits.push(Limit {
                    kind: range_kind,
                    leg: Some(leg),
                    lower,
                    bound,
                });
            }
        }
        for (leg, bound) in declared.max_effort.iter().enumerate() {
            if let Some(bound) = *bound {
                limits.push(Limit {
                    kind: effort_kind,
                    leg: Some(leg),
                    lower: false,
                    bound,
                });
            }
        }
        limits.push(Limit {
            kind: LimitKind::JacobianCondition,
            leg: None,
            lower: false,
            bound: robot.max_jacobian_condition,
        });
        Self { limits, stop_on }
    }

    /// Number of margins.
    pub fn len(&self) -> usize {
        self.limits.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.limits.is_empty()
    }

    /// Whether crossing limit `i` ends the run (declared in `stop_on`, or
    /// [`LimitKind::always_stops`]).
    pub fn stops(&self, i: usize) -> bool {
        let kind = self.limits[i].kind;
        kind.always_stops() || self.stop_on.contains(&kind)
    }

    /// The limited value of limit `i` (m, N or 1).
    pub fn value(&self, i: usize, x: &LimitInputs) -> f64 {
        let l = &self.limits[i];
        match (l.kind, l.leg) {
            (LimitKind::LegStroke | LimitKind::JointRange, Some(k)) => x.leg_lengths[k],
            (LimitKind::LegForce | LimitKind::JointTorque, Some(k)) => x.leg_forces[k].abs(),
            _ => x.jacobian_condition,
        }
    }

    /// The margins `g` (> 0 inside every limit), written into `g` (length [`Self::len`]).
    /// A NaN value counts as past the limit (`-inf`).
    pub fn margins(&self, x: &LimitInputs, g: &mut [f64]) {
        for (i, (gi, l)) in g.iter_mut().zip(&self.limits).enumerate() {
            let v = self.value(i, x);
            let m = if l.lower { v - l.bound } else { l.bound - v };
            *gi = if m.is_nan() { f64::NEG_INFINITY } else { m };
        }
    }
}

/// The pose at an event, in the output units.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EventPose {
    /// Position of A's origin in B (mm).
    pub position_mm: [f64; 3],
    /// Fixed-axis X-Y-Z angles (deg), `R = Rz Ry Rx`.
    pub rotation_deg: [f64; 3],
}

impl From<&Pose> for EventPose {
    fn from(p: &Pose) -> Self {
        let (rx, ry, rz) = p.rotation.euler_angles();
        EventPose {
            position_mm: [p.position.x * 1e3, p.position.y * 1e3, p.position.z * 1e3],
            rotation_deg: [rx.to_degrees(), ry.to_degrees(), rz.to_degrees()],
        }
    }
}

/// The first crossing of one limit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SafetyEvent {
    /// Which kind of limit.
    pub limit: LimitKind,
    /// 1-based leg, for the per-leg limits of a Stewart platform.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub leg: Option<usize>,
    /// 1-based joint, for the per-joint limits of a serial arm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joint: Option<usize>,
    /// `min` or `max`.
    pub side: &'static str,
    /// The bound, in output units (mm, N, deg, N m, 1).
    pub bound: f64,
    /// The unit of `bound` and `value`.
    pub unit: &'static str,
    /// The limited value at the crossing (output units): equal to the bound up to the
    /// accuracy of the crossing time.
    pub value: f64,
    /// Crossing time (s).
    pub time_s: f64,
    /// How the time was found: `bisection` of the planned path (inverse runs) or
    /// `solver-root-finding` (forward runs).
    pub located_by: &'static str,
    /// The pose at the crossing.
    pub pose: EventPose,
    /// Whether the run stopped here.
    pub stopped_run: bool,
}

impl SafetyEvent {
    /// The 1-based leg or joint of a per-actuator limit.
    pub fn actuator(&self) -> Option<usize> {
        self.leg.or(self.joint)
    }
}

impl SafetyLimits {
    /// The event record of limit `i` crossed at `time` with `inputs` at `pose`.
    pub fn event(
        &self,
        i: usize,
        time: f64,
        pose: &Pose,
        inputs: &LimitInputs,
        located_by: &'static str,
        stopped_run: bool,
    ) -> SafetyEvent {
        let l = &self.limits[i];
        let (scale, unit) = match l.kind {
            LimitKind::LegStroke => (1e3, "mm"),
            LimitKind::LegForce => (1.0, "N"),
            LimitKind::JacobianCondition => (1.0, "1"),
            LimitKind::JointRange => (1f64.to_degrees(), "deg"),
            LimitKind::JointTorque => (1.0, "N m"),
        };
        let is_joint = matches!(l.kind, LimitKind::JointRange | LimitKind::JointTorque);
        SafetyEvent {
            limit: l.kind,
            leg: l.leg.filter(|_| !is_joint).map(|k| k + 1),
            joint: l.leg.filter(|_| is_joint).map(|k| k + 1),
            side: if l.lower { "min" } else { "max" },
            bound: l.bound * scale,
            unit,
            value: self.value(i, inputs) * scale,
            time_s: time,
            located_by,
            pose: EventPose::from(pose),
            stopped_run,
        }
    }
}

/// The limited quantities of a forward-dynamics state `y`: leg lengths and the Jacobian's
/// condition at its pose, and its leg forces.
pub fn forward_inputs(system: &ForwardSystem<'_>, y: &[f64]) -> (Pose, LimitInputs) {
    let s = decode(y);
    let legs = system.legs.kinematics(&s.pose);
    (
        s.pose,
        LimitInputs {
            leg_lengths: legs.lengths,
            leg_forces: s.leg_forces,
            jacobian_condition: condition_number(&legs.jacobian),
        },
    )
}

/// A forward system whose event functions are the margins of `limits`: the solver stops at
/// the first crossing of a limit that [`SafetyLimits::stops`] the run, and records the first
/// crossing of every other one. Everything else is the system's own.
///
/// The solvers evaluate the event functions at every step, so `progress`, if given, hears the
/// time (s) the integration has reached (for a progress bar; it may hear a time twice or, during
/// root finding, an earlier one).
pub struct Monitored<'a, 'm> {
    /// The system.
    pub system: &'a ForwardSystem<'m>,
    /// The limits.
    pub limits: &'a SafetyLimits,
    /// Called with the time of each event evaluation.
    pub progress: Option<&'a dyn Fn(f64)>,
}

impl DaeProblem for Monitored<'_, '_> {
    fn size(&self) -> usize {
        self.system.size()
    }
    fn is_differential(&self) -> Vec<bool> {
        self.system.is_differential()
    }
    fn initial_time(&self) -> f64 {
        self.system.initial_time()
    }
    fn initial_state(&self) -> Vec<f64> {
        self.system.initial_state()
    }
    fn rhs(&self, t: f64, y: &[f64], f: &mut [f64]) {
        self.system.rhs(t, y, f);
    }
    fn jacobian(&self, t: f64, y: &[f64], jac: &mut DMatrix<f64>) {
        self.system.jacobian(t, y, jac);
    }
    fn breakpoints(&self) -> Vec<f64> {
        self.system.breakpoints()
    }
    fn rhs_on(&self, segment: Segment, t: f64, y: &[f64], f: &mut [f64]) {
        self.system.rhs_on(segment, t, y, f);
    }
    fn jacobian_on(&self, segment: Segment, t: f64, y: &[f64], jac: &mut DMatrix<f64>) {
        self.system.jacobian_on(segment, t, y, jac);
    }
    fn abs_tolerance_scale(&self) -> Vec<f64> {
        self.system.abs_tolerance_scale()
    }
    fn event_count(&self) -> usize {
        self.limits.len()
    }
    fn events(&self, t: f64, y: &[f64], g: &mut [f64]) {
        if let Some(progress) = self.progress {
            progress(t);
        }
        let (_, inputs) = forward_inputs(self.system, y);
        self.limits.margins(&inputs, g);
    }
    fn event_stops(&self, index: usize) -> bool {
        self.limits.stops(index)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn safety_margins_are_positive_inside_and_nan_is_past() {
        let limits = SafetyLimits {
            limits: vec![
                Limit {
                    kind: LimitKind::LegStroke,
                    leg: Some(2),
                    lower: true,
                    bound: 0.2,
                },
                Limit {
                    kind: LimitKind::LegForce,
                    leg: Some(0),
                    lower: false,
                    bound: 100.0,
                },
                Limit {
                    kind: LimitKind::JacobianCondition,
                    leg: None,
                    lower: false,
                    bound: 1000.0,
                },
            ],
            stop_on: vec![LimitKind::LegForce],
        };
        let x = LimitInputs {
            leg_lengths: Vector6::from_element(0.25),
            leg_forces: Vector6::new(-120.0, 0.0, 0.0, 0.0, 0.0, 0.0),
            jacobian_condition: f64::NAN,
        };
        let mut g = [0.0; 3];
        limits.margins(&x, &mut g);
        assert!((g[0] - 0.05).abs() < 1e-15);
        assert_eq!(g[1], -20.0);
        assert_eq!(g[2], f64::NEG_INFINITY);
        assert!(limits.stops(0) && limits.stops(1) && limits.stops(2));
        let free = SafetyLimits {
            stop_on: Vec::new(),
            ..limits
        };
        assert!(!free.stops(1));
    }
}
