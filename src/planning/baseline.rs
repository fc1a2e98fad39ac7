//! Planner (a): the clinical baseline, the logic of Li et al. 2015's Table 1.
//!
//! 1. stretch: translate along -X to `x = x_goal - d` (distraction `d` beyond the goal's gap);
//! 2. translate normal to the axis onto the goal's axis;
//! 3. rotate about the fracture centre to the goal orientation (one rotation about a fixed axis);
//! 4. shorten: translate along +X to the goal.
//!
//! The stretch is the least that keeps the fragment ends at least the declared clearance apart
//! along the whole path (at samples no more than the case's sample step apart, and in between
//! by a Lipschitz bound, so the replay's denser samples cannot find less): `d` is scanned upwards in 0.5 mm steps from 0 to 100 mm, then the first
//! clear step is refined by bisection to 0.01 mm. Only the clearance decides the stretch (as a
//! surgeon judges it); the force limits are reported, not enforced, for this planner.

use super::case::FractureCase;
use super::plan::{Plan, SegmentKind};
use crate::mechanics::pose::Pose;
use nalgebra::Vector3;

/// The path for an extra distraction `d` (m).
pub fn baseline_path(case: &FractureCase, d: f64) -> Plan {
    let s = case.start;
    let g = case.goal;
    let x1 = g.position.x - d;
    let mut plan = Plan::new(s);
    let stretched = Pose {
        position: Vector3::new(x1, s.position.y, s.position.z),
        rotation: s.rotation,
    };
    let kind = if stretched.position.x <= s.position.x {
        "stretch along the axis (-X)"
    } else {
        "shorten along the axis (+X)"
    };
    plan.push(stretched, SegmentKind::Translate, kind);
    let aligned = Pose {
        position: Vector3::new(x1, g.position.y, g.position.z),
        rotation: s.rotation,
    };
    plan.push(
        aligned,
        SegmentKind::Translate,
        "translate normal to the axis",
    );
    let rotated = Pose {
        position: aligned.position,
        rotation: g.rotation,
    };
    plan.push(
        rotated,
        SegmentKind::Rotate,
        "rotate to the goal orientation",
    );
    plan.push(g, SegmentKind::Translate, "shorten to the goal (+X)");
    plan
}

/// Whether `plan` keeps the declared clearance everywhere: at every sample but the first and
/// the last (the case's start and goal, held to the declared limit at load) at least `sampled`
/// (m, the declared limit or more) and, by the Lipschitz bound between consecutive samples, the
/// declared limit in between.
fn clears(case: &FractureCase, plan: &Plan, sampled: f64) -> bool {
    let s = &case.planner;
    let poses = plan.sample_poses(s.sample_step_m, s.rotation_length_m_per_rad);
    let g = &case.geometry;
    let mut hint = nalgebra::Vector3::zeros();
    let d: Vec<f64> = poses
        .iter()
        .map(|p| g.clearance_near(p, &mut hint))
        .collect();
    let c = case.constraints.clearance_m;
    let interior = d.len().saturating_sub(2);
    d.iter().skip(1).take(interior).all(|&x| x >= sampled)
        && (1..poses.len()).all(|i| {
            g.segment_clearance((&poses[i - 1], d[i - 1]), (&poses[i], d[i]), c, &mut hint) >= c
        })
}

/// Plan the clinical baseline; `None` when no stretch up to 100 mm clears.
pub fn plan_baseline(case: &FractureCase) -> Option<(Plan, f64)> {
    plan_baseline_sampled(case, case.constraints.clearance_m)
}

/// [`plan_baseline`] with the samples held to `sampled` (m, at least the declared limit): with
/// [`FractureCase::planning_clearance`], the optimiser's initial path.
pub fn plan_baseline_sampled(case: &FractureCase, sampled: f64) -> Option<(Plan, f64)> {
    let step = 0.5e-3;
    let mut prev = None;
    for i in 0..=200 {
        let d = i as f64 * step;
        if clears(case, &baseline_path(case, d), sampled) {
            let Some(mut lo) = prev else {
                return Some((baseline_path(case, d), d));
            };
            let mut hi = d;
            while hi - lo > 1e-5 {
                let mid = 0.5 * (lo + hi);
                if clears(case, &baseline_path(case, mid), sampled) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return Some((baseline_path(case, hi), hi));
        }
        prev = Some(d);
    }
    None
}
