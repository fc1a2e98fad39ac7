//! The planners' own evaluation of a pose and of a path: clearance, quasi-static muscle and leg
//! forces, and the constraints. The planners search with this; the replay
//! ([`super::replay`]) re-checks the replayed run's results without it.
//!
//! Quasi-static: at a candidate pose the leg forces are those of inverse dynamics at rest,
//! `F_a = J⁻ᵀ (-G - F_m)` (Eq. 3 with u = du/dt = 0); the paper finds the inertial and velocity
//! terms small at reduction speeds, and the replay includes them.

use super::case::{Constraints, FractureCase};
use super::plan::Plan;
use crate::mechanics::actuator::Actuators;
use crate::mechanics::inverse::Mechanism;
use crate::mechanics::pose::{Pose, Twist};
use crate::mechanics::stewart::condition_number;
use nalgebra::{Vector3, Vector6};

/// Evaluates poses of one case.
#[derive(Debug)]
pub struct PoseEvaluator<'a> {
    case: &'a FractureCase,
    mech: Mechanism,
}

/// Everything the constraints need at one pose.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseEval {
    /// Fragment-end distance (m).
    pub clearance: f64,
    /// Leg lengths (m).
    pub leg_lengths: Vector6<f64>,
    /// Quasi-static leg forces (N); infinite when the pose cannot be evaluated.
    pub leg_forces: Vector6<f64>,
    /// Jacobian condition number.
    pub condition: f64,
    /// Muscle tensions (N).
    pub muscle_forces: Vec<f64>,
    /// Magnitude of the resultant muscle force on the distal fragment (N).
    pub traction: f64,
}

impl PoseEval {
    /// The largest muscle tension (N).
    pub fn peak_muscle(&self) -> f64 {
        self.muscle_forces.iter().copied().fold(0.0, f64::max)
    }

    /// The largest leg force magnitude (N).
    pub fn peak_leg(&self) -> f64 {
        self.leg_forces.amax()
    }

    /// Sum of the normalised constraint excesses (0 when every pose constraint holds, with the
    /// clearance held to `clearance_m`, the declared limit or the planners' margin above it,
    /// [`FractureCase::planning_clearance`]): the clearance deficit in mm, force excesses
    /// relative to their limits, stroke excess in mm, condition excess relative to its limit.
    pub fn excess(&self, c: &Constraints, clearance_m: f64) -> f64 {
        let pos = |x: f64| x.max(0.0);
        let mut e = pos(clearance_m - self.clearance) * 1e3;
        for &l in self.leg_lengths.iter() {
            e += pos(c.leg_length_m[0] - l) * 1e3 + pos(l - c.leg_length_m[1]) * 1e3;
        }
        e += pos(self.peak_leg() / c.max_leg_force_n - 1.0);
        e += pos(self.condition / c.max_jacobian_condition - 1.0);
        for (f, lim) in self.muscle_forces.iter().zip(&c.max_muscle_force_n) {
            e += pos(f / lim - 1.0);
        }
        e += pos(self.traction / c.max_traction_n - 1.0);
        if e.is_nan() {
            f64::INFINITY
        } else {
            e
        }
    }

    /// The first violated pose constraint, in words.
    pub fn violation(&self, c: &Constraints) -> Option<String> {
        if self.clearance < c.clearance_m {
            return Some(format!(
                "fragment clearance {:.3} mm below {:.3} mm",
                self.clearance * 1e3,
                c.clearance_m * 1e3
            ));
        }
        for (i, &l) in self.leg_lengths.iter().enumerate() {
            if !(c.leg_length_m[0]..=c.leg_length_m[1]).contains(&l) {
                return Some(format!(
                    "leg {} length {:.3} mm outside the stroke [{:.3}, {:.3}] mm",
                    i + 1,
                    l * 1e3,
                    c.leg_length_m[0] * 1e3,
                    c.leg_length_m[1] * 1e3
                ));
            }
        }
        if self.condition.is_nan() || self.condition > c.max_jacobian_condition {
            return Some(format!(
                "Jacobian condition {:.3e} above {:.3e}",
                self.condition, c.max_jacobian_condition
            ));
        }
        if self.peak_leg().is_nan() || self.peak_leg() > c.max_leg_force_n {
            return Some(format!(
                "leg force {:.1} N above {:.1} N",
                self.peak_leg(),
                c.max_leg_force_n
            ));
        }
        for (k, (f, lim)) in self
            .muscle_forces
            .iter()
            .zip(&c.max_muscle_force_n)
            .enumerate()
        {
            if f > lim {
                return Some(format!("muscle {} force {f:.1} N above {lim:.1} N", k + 1));
            }
        }
        if self.traction > c.max_traction_n {
            return Some(format!(
                "resultant traction {:.1} N above {:.1} N",
                self.traction, c.max_traction_n
            ));
        }
        None
    }
}

/// The planner's measures of a whole path.
#[derive(Debug, Clone, PartialEq)]
pub struct PathEval {
    /// Peak muscle tension (N).
    pub peak_muscle: f64,
    /// Peak leg force (N).
    pub peak_leg: f64,
    /// Least clearance (m).
    pub min_clearance: f64,
    /// Path length (mm, rotations at the case's mm per rad).
    pub length_mm: f64,
    /// Duration (s).
    pub duration: f64,
    /// Sum of the pose-constraint excesses over the samples.
    pub excess: f64,
    /// Weighted objective (without the excess).
    pub objective: f64,
}

impl<'a> PoseEvaluator<'a> {
    /// The evaluator of `case`.
    pub fn new(case: &'a FractureCase) -> Self {
        PoseEvaluator {
            case,
            mech: Mechanism {
                actuation: case.robot.actuation.clone(),
                body: case.robot.body.clone(),
                gravity: Vector3::from(case.gravity_m_s2),
                muscles: case.model.build_muscles(),
            },
        }
    }

    /// Clearance, quasi-static forces and robot state at `pose`.
    pub fn evaluate(&self, pose: &Pose) -> PoseEval {
        self.evaluate_near(pose, &mut Vector3::zeros())
    }

    /// [`Self::evaluate`], with the clearance query started from the separating direction
    /// `hint` of a nearby pose ([`crate::planning::geometry::FractureGeometry::clearance_near`]).
    pub fn evaluate_near(&self, pose: &Pose, hint: &mut Vector3<f64>) -> PoseEval {
        let clearance = self.case.geometry.clearance_near(pose, hint);
        // A fracture case's robot is a Stewart platform (checked at load), whose kinematics
        // exist at every pose; an unreachable pose would count as infinitely bad.
        let Ok(legs) = self.mech.actuation.kinematics(pose) else {
            return PoseEval {
                clearance,
                leg_lengths: Vector6::repeat(f64::NAN),
                leg_forces: Vector6::repeat(f64::INFINITY),
                condition: f64::INFINITY,
                muscle_forces: vec![f64::INFINITY; self.mech.muscles.len()],
                traction: f64::INFINITY,
            };
        };
        let condition = condition_number(&legs.jacobian);
        let rest = Twist::zero();
        let loads = self
            .mech
            .initial_muscle_states(0.0, pose, &rest)
            .and_then(|x| self.mech.inverse_dynamics(0.0, pose, &rest, &rest, &x));
        match loads {
            Ok(id) => PoseEval {
                clearance,
                leg_lengths: legs.values,
                leg_forces: id.leg_forces,
                condition,
                muscle_forces: id.muscles.outputs.iter().map(|o| o.tension).collect(),
                traction: id.muscles.wrench.fixed_rows::<3>(0).norm(),
            },
            Err(_) => PoseEval {
                clearance,
                leg_lengths: legs.values,
                leg_forces: Vector6::repeat(f64::INFINITY),
                condition: f64::INFINITY,
                muscle_forces: vec![f64::INFINITY; self.mech.muscles.len()],
                traction: f64::INFINITY,
            },
        }
    }

    /// Evaluate `plan` at samples no more than the case's sample step apart (in path length).
    /// The excess counts each sample's pose constraints with the clearance held to
    /// [`FractureCase::planning_clearance`] (the path's first and last pose, the case's start
    /// and goal, to the declared limit), and the deficit (mm) of the clearance proven
    /// between consecutive samples below the declared limit
    /// ([`crate::planning::geometry::FractureGeometry::segment_clearance`]); the least
    /// clearance is the least proven one.
    pub fn evaluate_path(&self, plan: &Plan) -> PathEval {
        let settings = &self.case.planner;
        let mut out = PathEval {
            peak_muscle: 0.0,
            peak_leg: 0.0,
            min_clearance: f64::INFINITY,
            length_mm: plan.length(settings.rotation_length_m_per_rad) * 1e3,
            duration: plan.duration(&self.case.constraints),
            excess: 0.0,
            objective: 0.0,
        };
        let c = &self.case.constraints;
        let planning = self.case.planning_clearance();
        let mut prev: Option<(Pose, f64)> = None;
        let mut hint = Vector3::zeros();
        let poses = plan.sample_poses(settings.sample_step_m, settings.rotation_length_m_per_rad);
        let last = poses.len() - 1;
        for (i, pose) in poses.into_iter().enumerate() {
            let e = self.evaluate_near(&pose, &mut hint);
            let mut clearance = e.clearance;
            let held = if i == 0 || i == last {
                c.clearance_m
            } else {
                planning
            };
            out.excess += e.excess(c, held);
            if let Some((p, d)) = prev {
                clearance = self.case.geometry.segment_clearance(
                    (&p, d),
                    (&pose, e.clearance),
                    c.clearance_m,
                    &mut hint,
                );
                out.excess += (c.clearance_m - clearance).max(0.0) * 1e3;
            }
            prev = Some((pose, e.clearance));
            out.peak_muscle = out.peak_muscle.max(e.peak_muscle());
            out.peak_leg = out.peak_leg.max(e.peak_leg());
            out.min_clearance = out.min_clearance.min(clearance);
        }
        let w = &self.case.objectives;
        out.objective = w.peak_muscle_force_per_n * out.peak_muscle
            + w.peak_rod_force_per_n * out.peak_leg
            + w.path_length_per_mm * out.length_mm
            + w.duration_per_s * out.duration;
        out
    }
}
