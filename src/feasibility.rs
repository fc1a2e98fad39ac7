//! What the paper's muscle numbers imply: the feasibility map of Eq. 2 in (F0, L0).
//!
//! Li et al. 2015 (Sec. 3) report that the biceps femoris short head carries about 80 N at 10 mm
//! of stretch and about 230 N at 20 mm. Under Zajac's passive law with a rigid tendon (Eq. 2,
//! [`crate::muscle::zajac::ZajacPassive`]),
//!
//! ```text
//!   L_m = sqrt((L_mt - L_ts)² + (L0 sin α0)²)
//!   f   = 1.3 F0 atan(0.1 (L_m/L0 - 0.22)^10) cos α,   cos α = (L_mt - L_ts) / L_m
//! ```
//!
//! so one muscle's two values constrain (F0, L0, L_ts). For a given (F0, L0) (α0 held at the
//! muscle's value), the force at a fixed length falls monotonically as L_ts grows, so:
//!
//! - the 20 mm condition `|f(L_20) - 230| <= 10 %` holds for L_ts in an interval
//!   `[L_ts(253 N), L_ts(207 N)]` (each end a root of `f(L_20; L_ts) = F`, found by Brent's method,
//!   argmin's `BrentRoot`);
//! - over that interval the 10 mm force runs monotonically from `f(L_10; L_ts(253 N))` down to
//!   `f(L_10; L_ts(207 N))`;
//! - (F0, L0) is *feasible* when that range meets the 10 mm band `80 N ± 15 %`.
//!
//! `L_10`, `L_20` are the muscle's musculotendon lengths at 10 and 20 mm of stretch, from its
//! geometry (for a muscle along the bone axis, `L_0 + 10 mm` and `L_0 + 20 mm`). The *slack
//! offset* `L_mt(0) - L_ts` is what is solved for. The map also gives, per (F0, L0), the 10 mm
//! force when the 20 mm force is exactly the target (the centre line of the band).

use crate::muscle::zajac::ZajacPassive;
use crate::muscle::MuscleParameters;
use argmin::core::{CostFunction, Executor, State};
use argmin::solver::brent::BrentRoot;
use serde::Serialize;

/// The two reported values and their tolerances.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Targets {
    /// Force at the first stretch (N): the paper's 80 N at 10 mm.
    pub near_n: f64,
    /// Relative tolerance on it: 0.15.
    pub near_tol: f64,
    /// Force at the second stretch (N): the paper's 230 N at 20 mm.
    pub far_n: f64,
    /// Relative tolerance on it: 0.10.
    pub far_tol: f64,
}

impl Targets {
    /// The paper's short-head values with the checks' tolerances.
    pub const PAPER: Targets = Targets {
        near_n: 80.0,
        near_tol: 0.15,
        far_n: 230.0,
        far_tol: 0.10,
    };
}

/// One muscle's fixed data: pennation and its lengths along the stretch.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MuscleStretch {
    /// Pennation at optimal fibre length α0 (rad).
    pub pennation_rad: f64,
    /// Musculotendon length at the start pose (m).
    pub length_start_m: f64,
    /// At the first stretch (10 mm) (m).
    pub length_near_m: f64,
    /// At the second stretch (20 mm) (m).
    pub length_far_m: f64,
}

/// The result at one (F0, L0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Point {
    /// F0 (N).
    pub max_isometric_force_n: f64,
    /// L0 (m).
    pub optimal_fibre_length_m: f64,
    /// With the 20 mm force exactly on target: the slack offset `L_mt(0) - L_ts` (m), `None`
    /// when F0 cannot reach the target at any slack length.
    pub slack_offset_m: Option<f64>,
    /// With the 20 mm force exactly on target: the 10 mm force (N).
    pub near_force_n: Option<f64>,
    /// Over the whole 20 mm band: the range of 10 mm forces (N), low to high.
    pub near_range_n: Option<(f64, f64)>,
    /// Whether some slack length meets both bands.
    pub feasible: bool,
}

fn params(f0: f64, l0: f64, alpha0: f64, lts: f64) -> MuscleParameters {
    MuscleParameters {
        max_isometric_force_n: f0,
        optimal_fibre_length_m: l0,
        tendon_slack_length_m: lts,
        pennation_angle_rad: alpha0,
    }
}

/// Eq. 2 with a rigid tendon at musculotendon length `length` (m), N.
pub fn force(f0: f64, l0: f64, alpha0: f64, lts: f64, length: f64) -> f64 {
    ZajacPassive::new(params(f0, l0, alpha0, lts))
        .tension_and_slope(length)
        .0
}

struct Residual {
    f0: f64,
    l0: f64,
    alpha0: f64,
    length: f64,
    target: f64,
}

impl CostFunction for Residual {
    type Param = f64;
    type Output = f64;
    fn cost(&self, lts: &f64) -> Result<f64, argmin::core::Error> {
        Ok(force(self.f0, self.l0, self.alpha0, *lts, self.length) - self.target)
    }
}

/// The tendon slack length (m) at which the force at `length` equals `target` (N), or `None`
/// when no slack length in `[0, length]` gives it (F0 too small).
pub fn slack_for_force(f0: f64, l0: f64, alpha0: f64, length: f64, target: f64) -> Option<f64> {
    let residual = Residual {
        f0,
        l0,
        alpha0,
        length,
        target,
    };
    // L_ts = length: slack, force 0 < target. L_ts = 0: the most stretched fibre available.
    let lo = 0.0;
    let hi = length;
    if residual.cost(&lo).ok()? < 0.0 {
        return None;
    }
    let solver = BrentRoot::new(lo, hi, 1e-13);
    let result = Executor::new(residual, solver)
        .configure(|s| s.param(0.5 * (lo + hi)).max_iters(200))
        .run()
        .ok()?;
    result.state().get_best_param().copied()
}

/// The map at one (F0, L0).
pub fn evaluate(muscle: &MuscleStretch, targets: &Targets, f0: f64, l0: f64) -> Point {
    let a = muscle.pennation_rad;
    let solve = |f: f64| slack_for_force(f0, l0, a, muscle.length_far_m, f);
    let near = |lts: f64| force(f0, l0, a, lts, muscle.length_near_m);
    let centre = solve(targets.far_n);
    let high = solve(targets.far_n * (1.0 + targets.far_tol));
    let low = solve(targets.far_n * (1.0 - targets.far_tol));
    // The high 20 mm force needs the shorter tendon (more stretch), and gives the higher 10 mm force.
    let near_range_n = match (high, low) {
        (Some(h), Some(l)) => Some((near(l), near(h))),
        (None, Some(l)) => Some((near(l), near(0.0))),
        _ => None,
    };
    let band = (
        targets.near_n * (1.0 - targets.near_tol),
        targets.near_n * (1.0 + targets.near_tol),
    );
    let feasible = near_range_n.is_some_and(|(lo, hi)| lo <= band.1 && hi >= band.0);
    Point {
        max_isometric_force_n: f0,
        optimal_fibre_length_m: l0,
        slack_offset_m: centre.map(|lts| muscle.length_start_m - lts),
        near_force_n: centre.map(near),
        near_range_n,
        feasible,
    }
}

/// The map on a grid: `f0s` (N) x `l0s` (m), row-major by L0.
pub fn map(muscle: &MuscleStretch, targets: &Targets, f0s: &[f64], l0s: &[f64]) -> Vec<Point> {
    l0s.iter()
        .flat_map(|&l0| f0s.iter().map(move |&f0| evaluate(muscle, targets, f0, l0)))
        .collect()
}

/// `n` evenly spaced values from `lo` to `hi`.
pub fn linspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lo + (hi - lo) * i as f64 / (n.max(2) - 1) as f64)
        .collect()
}
