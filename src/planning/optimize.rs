//! Planner (c): continuous optimisation of the via poses of a path, started from another
//! planner's path.
//!
//! The path is piecewise geodesic: start, `K` via poses, goal, joined by combined moves
//! (translation of the fracture centre and rotation about it at once, each segment at the speed
//! limits with acceleration-limited ramps). The parameters are the 6K offsets of the via poses
//! from their initial values (fracture centre in mm, rotation vector in deg, applied as
//! `R = exp([δφ]×) R_init`). The cost is the case's weighted objective plus a penalty on the
//! constraint excesses summed over the samples,
//!
//! ```text
//!   J(x) = w_m max f_m + w_r max |F_a| + w_ℓ ℓ + w_T T + 10⁴ Σ_samples excess(pose)
//! ```
//!
//! where a sample's clearance is held to the planning clearance `c + m` (the declared limit plus
//! the planning margin, [`FractureCase::planning_clearance`]) and the geodesic between two
//! samples to `c` itself ([`PoseEvaluator::evaluate_path`]). The optimum lies on the binding
//! constraint; with the margin that is the samples' exact distance, and the segments between
//! them are `m` from their limit, so their Lipschitz proof takes a few distance queries instead
//! of a bisection to full depth at every evaluation.
//!
//! minimised by argmin's Nelder-Mead (derivative-free: the peaks are maxima with kinks where the
//! carrying muscle or leg changes, so gradients would be unreliable). The initial simplex
//! includes the initial path, so the result is never worse than it by `J`.
//!
//! Why via poses and not a B-spline: each segment replays exactly as one `move` action of the
//! experiment file with the path layer's own profiles, so the replayed path is the optimised one
//! and the speed and acceleration limits hold by construction; the price is a stop at each via
//! pose (C⁰ in pose, zero velocity at the via poses).

use super::case::FractureCase;
use super::evaluate::PoseEvaluator;
use super::plan::{interpolate, rotation_between, Plan, SegmentKind};
use crate::mechanics::pose::Pose;
use argmin::core::{CostFunction, Executor, State};
use argmin::solver::neldermead::NelderMead;
use nalgebra::{UnitQuaternion, Vector3};
use std::cell::Cell;

/// Weight of the summed constraint excess in the cost.
const PENALTY: f64 = 1e4;
/// Initial simplex step: 2 mm and 2 deg.
const INITIAL_STEP: f64 = 2.0;

/// The initial via poses: the interior waypoints of `initial` (at most 8, evenly chosen), with
/// the longest segments split at their geodesic midpoints until there are `wanted`.
pub fn initial_via_poses(initial: &Plan, wanted: usize, rho: f64) -> Vec<Pose> {
    let mut pts = initial.waypoints.clone();
    let seg_len =
        |a: &Pose, b: &Pose| (b.position - a.position).norm() + rho * rotation_between(a, b).norm();
    while pts.len() < wanted + 2 {
        let (k, _) = pts
            .windows(2)
            .enumerate()
            .map(|(k, w)| (k, seg_len(&w[0], &w[1])))
            .fold((0, f64::NEG_INFINITY), |b, x| if x.1 > b.1 { x } else { b });
        let mid = interpolate(&pts[k], &pts[k + 1], 0.5);
        pts.insert(k + 1, mid);
    }
    let interior = &pts[1..pts.len() - 1];
    if interior.len() <= 8 {
        return interior.to_vec();
    }
    (0..8)
        .map(|i| interior[i * (interior.len() - 1) / 7])
        .collect()
}

/// The path through `via` (offset by `x`) from the case's start to its goal.
pub fn via_plan(case: &FractureCase, via: &[Pose], x: &[f64]) -> Plan {
    let mut plan = Plan::new(case.start);
    for (k, v) in via.iter().enumerate() {
        let o = &x[6 * k..6 * k + 6];
        let pose = Pose {
            position: v.position + Vector3::new(o[0], o[1], o[2]) * 1e-3,
            rotation: UnitQuaternion::from_scaled_axis(
                Vector3::new(o[3], o[4], o[5]).map(f64::to_radians),
            ) * v.rotation,
        };
        plan.push(
            pose,
            SegmentKind::Move,
            &format!("optimised move {}", k + 1),
        );
    }
    plan.push(
        case.goal,
        SegmentKind::Move,
        &format!("optimised move {}", via.len() + 1),
    );
    plan
}

struct Cost<'a> {
    case: &'a FractureCase,
    eval: &'a PoseEvaluator<'a>,
    via: &'a [Pose],
    evaluations: &'a Cell<usize>,
}

impl CostFunction for Cost<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Self::Param) -> Result<f64, argmin::core::Error> {
        self.evaluations.set(self.evaluations.get() + 1);
        let e = self.eval.evaluate_path(&via_plan(self.case, self.via, x));
        Ok(e.objective + PENALTY * e.excess)
    }
}

/// Optimise the via poses of a path started from `initial`; returns the plan and the number
/// of cost evaluations.
pub fn plan_optimized(case: &FractureCase, initial: &Plan) -> Result<(Plan, usize), String> {
    let eval = PoseEvaluator::new(case);
    let via = initial_via_poses(
        initial,
        case.planner.via_poses,
        case.planner.rotation_length_m_per_rad,
    );
    let n = 6 * via.len();
    let x0 = vec![0.0; n];
    let mut simplex = vec![x0.clone()];
    for i in 0..n {
        let mut x = x0.clone();
        x[i] = INITIAL_STEP;
        simplex.push(x);
    }
    let solver = NelderMead::new(simplex)
        .with_sd_tolerance(1e-10)
        .map_err(|e| format!("optimiser: {e}"))?;
    let evaluations = Cell::new(0);
    let cost = Cost {
        case,
        eval: &eval,
        via: &via,
        evaluations: &evaluations,
    };
    let outcome = Executor::new(cost, solver)
        .configure(|s| s.max_iters(case.planner.max_iterations))
        .run()
        .map_err(|e| format!("optimiser: {e}"))?;
    let best = outcome.state().get_best_param().cloned().unwrap_or(x0);
    Ok((via_plan(case, &via, &best), evaluations.get()))
}
