//! Accuracy of a forward run: diagnostics over every output sample, and the automatic error
//! estimate by a second solve at a tenth of the tolerances.
//!
//! **Diagnostics** ([`Diagnostics`]), the largest value over every output sample with the time
//! it occurs:
//!
//! ```text
//!   leg-length error   e_L(t) = max_i |L_i(q(t)) - L_i*(t)|            (m)
//!   position error     e_c(t) = |c(t) - c*(t)|                          (m)
//!   orientation error  e_R(t) = angle(R*(t)^T R(t))                     (rad)
//!   force difference   e_F(t) = max_i |F_i(t) - F_i^inv(t)|             (N)
//! ```
//!
//! `*` is the planned path and `F^inv` inverse dynamics on it (with the forward run's muscle
//! states). With prescribed legs `e_L` is the constraint residual and `e_F` the consistency of
//! the two dynamics; with the servo `e_L` and `e_c` are its tracking error and `e_F` the force
//! the tracking error costs (not a solver error: the servo's 0.42 is physics).
//!
//! **Error estimate** ([`ErrorEstimate`]). The same problem is solved again with the same
//! method at `rtol / 10` and `atol / 10`, and the two runs are compared at every output sample:
//!
//! ```text
//!   ε_F = max_t max_i |F_i(t) - F_i'(t)| / max_t max_i |F_i'(t)|        leg forces
//!   ε_m = max_t max_k |f_k(t) - f_k'(t)| / max_t max_k |f_k'(t)|        muscle forces
//!   ε   = max(ε_F, ε_m)                                                 (the estimate)
//! ```
//!
//! `'` marks the reference run. When the global error scales with the tolerance, the reference
//! is about ten times more accurate, and `ε` estimates the error of the reported run to within
//! about 10%. It cannot see an error that does not shrink with the tolerance: a modelling error,
//! or the drift of an acceleration-level constraint across a velocity step. `reductio run` makes
//! the estimate by default when the first solve was cheap ([`AUTO_ESTIMATE_MAX_STEPS`]), always
//! when `forward.max_error` is declared (then a check: exit 1 when `ε > max_error`), and warns
//! when `ε` exceeds [`WARN_ERROR_REL`].

use crate::config::experiment::EstimateMode;
use crate::dae::{SolverOptions, SolverStats};
use crate::forward::ForwardProblem;
use crate::runner::SampleRecord;
use crate::system::{decode, muscle_states};
use serde::Serialize;

/// `error_estimate: auto` makes the estimate when the first solve took at most this many
/// accepted steps. The reference took 0.1-2.5x the steps of the first solve on the shipped
/// experiments (prescribed legs 757 -> 941, damped tendon 1058 -> 1496, given forces 607 ->
/// 1499, servo 14406 -> 1653: BDF at rtol 1e-6 struggles on the stiff servo more than at
/// 1e-7), so the default run costs at most a few single solves, well under a second on the
/// shipped experiments. A step count, not a wall time, decides: the same experiment makes the
/// same choice on every machine.
pub const AUTO_ESTIMATE_MAX_STEPS: usize = 50_000;

/// Without a declared `max_error`, an estimate above this relative error (1%) is reported as a
/// warning in `summary.json` and on the terminal (the exit code stays that of the checks).
pub const WARN_ERROR_REL: f64 = 1e-2;

/// The smallest reference tolerance: below it the estimate is skipped (round-off, not the
/// tolerance, would set the reference's error).
pub const MIN_REFERENCE_RTOL: f64 = 1e-14;

/// The largest value of a diagnostic over the samples and when it occurs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct Peak {
    /// Largest value (unit in the field's name).
    pub max: f64,
    /// Time of the largest value (s).
    pub at_s: f64,
}

impl Peak {
    /// Take `value` at `time` if it is larger (or NaN: a NaN is never hidden).
    pub fn see(&mut self, time: f64, value: f64) {
        if value > self.max || value.is_nan() && !self.max.is_nan() {
            self.max = value;
            self.at_s = time;
        }
    }
}

/// The accuracy diagnostics of a forward run over every output sample (see the module doc).
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct Diagnostics {
    /// Output samples the diagnostics were taken over.
    pub samples: usize,
    /// Largest leg-length error against the planned path (mm): the constraint residual of the
    /// prescribed-leg drive, the servo's leg tracking error.
    pub leg_length_error_mm: Peak,
    /// Largest distance of A's origin from the planned path (mm).
    pub position_error_mm: Peak,
    /// Largest rotation from the planned orientation (deg).
    pub orientation_error_deg: Peak,
    /// Largest leg-force difference from inverse dynamics on the planned path (N).
    pub leg_force_difference_n: Peak,
}

/// Whether and how the error estimate was made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum EstimateStatus {
    /// Made: the numbers are there.
    Done,
    /// Not made (`reason` says why).
    Skipped,
    /// The reference solve failed (`reason`); no estimate.
    Failed,
}

impl EstimateStatus {
    /// The name written to `summary.json`.
    pub fn name(self) -> &'static str {
        match self {
            EstimateStatus::Done => "done",
            EstimateStatus::Skipped => "skipped",
            EstimateStatus::Failed => "failed",
        }
    }
}

/// `summary.json`'s `forward.error_estimate`: what was done and what it found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ErrorEstimate {
    /// What the estimate is: a rerun with the same method at a tenth of the tolerances.
    pub method: &'static str,
    /// `done`, `skipped` or `failed`.
    pub status: EstimateStatus,
    /// Why it was skipped or failed, or why it was made (`auto` and cheap, `always`,
    /// `max_error` declared).
    pub reason: String,
    /// The reference run's relative tolerance.
    pub reference_rtol: f64,
    /// The reference run's absolute tolerance.
    pub reference_atol: f64,
    /// ε: the larger of the two relative force errors below (the number `max_error` bounds).
    pub estimated_error_rel: Option<f64>,
    /// ε_F: leg forces, relative to the largest reference leg force.
    pub leg_force_error_rel: Option<f64>,
    /// Largest leg-force difference (N) and when.
    pub leg_force_error_n: Option<Peak>,
    /// ε_m: muscle forces, relative to the largest reference muscle force (0 when every muscle
    /// is slack in both runs).
    pub muscle_force_error_rel: Option<f64>,
    /// Largest difference of A's origin between the runs (mm) and when.
    pub position_error_mm: Option<Peak>,
    /// Largest orientation difference between the runs (deg) and when.
    pub orientation_error_deg: Option<Peak>,
    /// The declared bound, if any.
    pub max_error: Option<f64>,
    /// A warning when there is no declared bound and ε > [`WARN_ERROR_REL`] or the reference
    /// solve failed.
    pub warning: Option<String>,
    /// The reference solve's statistics.
    pub reference_stats: Option<SolverStats>,
}

impl ErrorEstimate {
    fn not_made(
        status: EstimateStatus,
        reason: String,
        reference: &SolverOptions,
        max_error: Option<f64>,
    ) -> Self {
        ErrorEstimate {
            method: "rerun with the same method at rtol/10 and atol/10",
            status,
            reason,
            reference_rtol: reference.rtol,
            reference_atol: reference.atol,
            estimated_error_rel: None,
            leg_force_error_rel: None,
            leg_force_error_n: None,
            muscle_force_error_rel: None,
            position_error_mm: None,
            orientation_error_deg: None,
            max_error,
            warning: None,
            reference_stats: None,
        }
    }
}

/// The error estimate of a completed forward run: `samples` are its records (in the order of
/// `problem.samples`), `first_steps` the steps its solve took.
pub fn estimate(
    problem: &ForwardProblem<'_>,
    mode: EstimateMode,
    max_error: Option<f64>,
    first_steps: usize,
    samples: &[SampleRecord],
) -> ErrorEstimate {
    let reference = SolverOptions {
        rtol: problem.solver.rtol / 10.0,
        atol: problem.solver.atol / 10.0,
        ..problem.solver.clone()
    };
    let skip = |reason: String| {
        ErrorEstimate::not_made(EstimateStatus::Skipped, reason, &reference, max_error)
    };
    let why = match (mode, max_error) {
        (EstimateMode::Never, _) => return skip("forward.error_estimate: never".into()),
        (_, Some(_)) => "forward.max_error is declared".to_string(),
        (EstimateMode::Always, None) => "forward.error_estimate: always".to_string(),
        (EstimateMode::Auto, None) if first_steps <= AUTO_ESTIMATE_MAX_STEPS => format!(
            "forward.error_estimate: auto, and the solve took {first_steps} <= \
             {AUTO_ESTIMATE_MAX_STEPS} steps"
        ),
        (EstimateMode::Auto, None) => {
            return skip(format!(
                "forward.error_estimate: auto, and the solve took {first_steps} > \
                 {AUTO_ESTIMATE_MAX_STEPS} steps (set `error_estimate: always` to make it)"
            ))
        }
    };
    if reference.rtol < MIN_REFERENCE_RTOL {
        return skip(format!(
            "rtol/10 = {:e} is below {MIN_REFERENCE_RTOL:e}: no tighter reference",
            reference.rtol
        ));
    }
    let solution = match problem.solve(&reference) {
        Ok(s) => s,
        Err(e) => {
            let mut failed = ErrorEstimate::not_made(
                EstimateStatus::Failed,
                format!("the reference solve failed: {e}"),
                &reference,
                max_error,
            );
            failed.warning = max_error.is_none().then(|| {
                format!(
                    "no error estimate: the reference solve at rtol {:.1e} failed, so the \
                     accuracy of this run is not verified",
                    reference.rtol
                )
            });
            return failed;
        }
    };
    let mech = &problem.mechanism;
    let (mut leg, mut pos, mut rot) = (Peak::default(), Peak::default(), Peak::default());
    let (mut leg_scale, mut muscle_diff, mut muscle_scale) = (0.0f64, 0.0f64, 0.0f64);
    for ((s, y), record) in solution.samples().zip(samples) {
        let state = decode(&y);
        leg.see(s.time, (record.leg_forces - state.leg_forces).amax());
        leg_scale = leg_scale.max(state.leg_forces.amax());
        pos.see(
            s.time,
            (record.pose.position - state.pose.position).norm() * 1e3,
        );
        rot.see(
            s.time,
            record
                .pose
                .rotation
                .angle_to(&state.pose.rotation)
                .to_degrees(),
        );
        match mech.muscle_loads(s.time, &state.pose, &state.twist, muscle_states(&y)) {
            Ok(loads) => {
                for (o, &f) in loads.outputs.iter().zip(&record.muscle_forces) {
                    muscle_diff = muscle_diff.max((f - o.tension).abs());
                    muscle_scale = muscle_scale.max(o.tension.abs());
                }
            }
            Err(_) => muscle_diff = f64::INFINITY,
        }
    }
    let rel = |diff: f64, scale: f64| {
        if diff == 0.0 {
            0.0
        } else if scale > 0.0 {
            diff / scale
        } else {
            f64::INFINITY
        }
    };
    let leg_rel = rel(leg.max, leg_scale);
    let muscle_rel = rel(muscle_diff, muscle_scale);
    let eps = leg_rel.max(muscle_rel);
    // A NaN estimate warns too.
    let warning = (max_error.is_none() && (eps > WARN_ERROR_REL || eps.is_nan())).then(|| {
        format!(
            "the estimated solver error {eps:.3e} exceeds {WARN_ERROR_REL:e}: tighten \
             forward.solver.rtol or change the method (declare forward.max_error to make it a check)"
        )
    });
    ErrorEstimate {
        method: "rerun with the same method at rtol/10 and atol/10",
        status: EstimateStatus::Done,
        reason: why,
        reference_rtol: reference.rtol,
        reference_atol: reference.atol,
        estimated_error_rel: Some(eps),
        leg_force_error_rel: Some(leg_rel),
        leg_force_error_n: Some(leg),
        muscle_force_error_rel: Some(muscle_rel),
        position_error_mm: Some(pos),
        orientation_error_deg: Some(rot),
        max_error,
        warning,
        reference_stats: Some(solution.stats().clone()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accuracy_peak_keeps_the_largest_and_any_nan() {
        let mut p = Peak::default();
        p.see(1.0, 2.0);
        p.see(2.0, 1.0);
        assert_eq!(
            p,
            Peak {
                max: 2.0,
                at_s: 1.0
            }
        );
        p.see(3.0, f64::NAN);
        assert!(p.max.is_nan() && p.at_s == 3.0);
        p.see(4.0, 5.0);
        assert_eq!(p.at_s, 3.0, "a NaN is not replaced");
    }
}
