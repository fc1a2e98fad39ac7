//! The generic DAE layer: `M y' = f(t, y)` with a constant diagonal mass matrix.
//!
//! Solvers see only [`DaeProblem`]; they know nothing of bones, legs or muscles.
//!
//! ```text
//!   M y' = f(t, y),   M = diag(m_1 .. m_n),  m_i = 1 (differential) or 0 (algebraic)
//! ```
//!
//! One entry point, [`solve`], dispatches on [`SolverOptions::method`] to a back-end:
//! diffsol's BDF, TR-BDF2 and ESDIRK34 (always built) or SUNDIALS IDA (cargo feature
//! `sundials`). Breakpoints ([`DaeProblem::breakpoints`]) split the integration into
//! segments; each back-end stops exactly at a breakpoint and restarts there, making the
//! algebraic components consistent again.

use std::fmt;
use std::str::FromStr;
use std::time::Instant;

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

mod diffsol_backend;
#[cfg(feature = "sundials")]
mod ida;

/// A semi-explicit DAE `M y' = f(t, y)` with a constant diagonal 0/1 mass matrix.
///
/// Implementors must be pure functions of `(t, y)`: solvers may call them in any order.
pub trait DaeProblem {
    /// Number of unknowns n.
    fn size(&self) -> usize;

    /// `true` for a differential component (mass 1), `false` for an algebraic one (mass 0).
    fn is_differential(&self) -> Vec<bool>;

    /// Start time t0 (s).
    fn initial_time(&self) -> f64;

    /// Initial values y(t0). Algebraic entries may be a guess; back-ends make them consistent.
    fn initial_state(&self) -> Vec<f64>;

    /// Right-hand side f(t, y), written into `f` (length n).
    fn rhs(&self, t: f64, y: &[f64], f: &mut [f64]);

    /// Exact Jacobian df/dy (n x n), written into `jac` (already sized, entries arbitrary).
    fn jacobian(&self, t: f64, y: &[f64], jac: &mut DMatrix<f64>);

    /// Times (s) where f or its derivatives are not smooth (path segment boundaries).
    /// Back-ends stop and restart there instead of stepping over them.
    fn breakpoints(&self) -> Vec<f64> {
        Vec::new()
    }

    /// f(t, y) as [`Self::rhs`], on the smooth piece that covers `segment`: back-ends call
    /// this (never `rhs`) while they integrate `segment`, so a problem can take the piece
    /// from the segment (for example the one that contains [`Segment::midpoint`]) instead
    /// of from `t`, which at a restart may lie an ulp on the wrong side of the breakpoint.
    /// Default: [`Self::rhs`].
    fn rhs_on(&self, segment: Segment, t: f64, y: &[f64], f: &mut [f64]) {
        let _ = segment;
        self.rhs(t, y, f);
    }

    /// Number of event functions that [`Self::events`] writes (default 0).
    fn event_count(&self) -> usize {
        0
    }

    /// Event functions g(t, y), written into `g` (length [`Self::event_count`]): positive
    /// where the integration may go on. An event is the first time a component becomes
    /// `<= 0`; the back-ends locate it on their interpolant (diffsol: a sign check after every
    /// accepted step, refined by bisection to round-off; IDA: its own root finding) and
    /// record it in [`DaeSolution::events`]. Default: none.
    fn events(&self, t: f64, y: &[f64], g: &mut [f64]) {
        let _ = (t, y);
        g.fill(1.0);
    }

    /// Whether event `index` ends the integration (default: every event does).
    fn event_stops(&self, index: usize) -> bool {
        let _ = index;
        true
    }

    /// df/dy as [`Self::jacobian`], on the piece of `segment` (see [`Self::rhs_on`]).
    /// Default: [`Self::jacobian`].
    fn jacobian_on(&self, segment: Segment, t: f64, y: &[f64], jac: &mut DMatrix<f64>) {
        let _ = segment;
        self.jacobian(t, y, jac);
    }

    /// Typical magnitude of each component (in the component's own unit), length n.
    ///
    /// The absolute tolerance of component i is `SolverOptions::atol * scale[i]`, and
    /// [`jacobian_fd_error`] uses it as the smallest finite-difference step base. All
    /// entries must be finite and positive. Default: all 1.0.
    fn abs_tolerance_scale(&self) -> Vec<f64> {
        vec![1.0; self.size()]
    }
}

/// Forward sensitivities of a [`DaeProblem`] with respect to `n_p` parameters `p_k`, at their
/// nominal values: `s_k = ∂y/∂p_k` solves the linear sensitivity DAE
///
/// ```text
///   M s_k' = f_y(t, y) s_k + f_{p_k}(t, y),    s_k(t0) = ∂y(t0)/∂p_k       k = 1 .. n_p
/// ```
///
/// (the mass matrix does not depend on the parameters). On the algebraic rows it reads
/// `0 = f_y s_k + f_{p_k}`: the back-end makes the algebraic entries of `s_k(t0)` consistent
/// with it, as it does for `y(t0)`, at the start and after every restart at a breakpoint.
pub trait DaeSensitivities: DaeProblem {
    /// Number of parameters `n_p` (> 0).
    fn parameter_count(&self) -> usize;

    /// `s_k(t0)` for every parameter (each of length n). The algebraic entries may be a guess;
    /// the differential ones must be exact.
    fn initial_sensitivities(&self) -> Vec<Vec<f64>>;

    /// `∂f/∂p` (n x n_p) at `(t, y)` on the piece of `segment` (see [`DaeProblem::rhs_on`]),
    /// written into `fp` (already sized, entries arbitrary): column k is `f_{p_k}`.
    fn parameter_jacobian_on(&self, segment: Segment, t: f64, y: &[f64], fp: &mut DMatrix<f64>);
}

/// The result of [`solve_sensitivities`].
#[derive(Debug, Clone, PartialEq)]
pub struct SensitivitySolution {
    /// Output times (s), the ones requested.
    pub times: Vec<f64>,
    /// `states[k]` is y(`times[k]`).
    pub states: Vec<Vec<f64>>,
    /// `sensitivities[k][j]` is `s_j(times[k]) = ∂y/∂p_j`, length n.
    pub sensitivities: Vec<Vec<Vec<f64>>>,
    /// Work counters.
    pub stats: SolverStats,
    /// The method that produced the solution.
    pub method: Method,
}

/// Integrates `problem` and its forward sensitivities ([`DaeSensitivities`]) with diffsol's
/// forward sensitivity equations, and returns both at `output_times` (the rules of [`solve`]:
/// same segments, same restarts, same output times).
///
/// The sensitivities are part of the local error test (with the states' `rtol` and `atol`, per
/// unit of each parameter), so the step sequence controls their error as well as the states';
/// each step's sensitivity solve reuses the step's Newton matrix. No event functions.
///
/// # Errors
/// As [`solve`]; [`SolverError::Unavailable`] for IDA (its sensitivities are not wired up: use
/// a diffsol method), [`SolverError::InvalidOptions`] for a problem without parameters or with
/// initial sensitivities of the wrong shape, [`SolverError::NonFinite`] for a non-finite
/// sensitivity.
pub fn solve_sensitivities<P: DaeSensitivities + ?Sized>(
    problem: &P,
    options: &SolverOptions,
    output_times: &[f64],
) -> Result<SensitivitySolution, SolverError> {
    let start = Instant::now();
    let plan = make_plan(problem, options, output_times)?;
    let n = plan.y0.len();
    let np = problem.parameter_count();
    let s0 = problem.initial_sensitivities();
    if np == 0 || s0.len() != np || s0.iter().any(|s| s.len() != n) {
        return Err(SolverError::InvalidOptions {
            reason: format!(
                "initial sensitivities: expected {np} > 0 vectors of length {n}, got {} of \
                 lengths {:?}",
                s0.len(),
                s0.iter().map(Vec::len).collect::<Vec<_>>()
            ),
        });
    }
    if !s0.iter().flatten().all(|v| v.is_finite()) {
        return Err(SolverError::InvalidOptions {
            reason: "initial sensitivities are not finite".into(),
        });
    }
    let (mut states, mut sens, mut stats) = match options.method {
        Method::Bdf | Method::TrBdf2 | Method::Esdirk34 => {
            diffsol_backend::integrate_sensitivities(problem, &plan, &s0)?
        }
        Method::Ida => {
            return Err(SolverError::Unavailable {
                method: Method::Ida,
                reason: "forward sensitivities are solved by diffsol's methods (bdf, tr-bdf2, \
                         esdirk34); IDA's sensitivity module is not wired up"
                    .to_string(),
            })
        }
    };
    states.truncate(output_times.len());
    sens.truncate(output_times.len());
    for (k, (y, s)) in states.iter().zip(&sens).enumerate() {
        let bad = y
            .iter()
            .chain(s.iter().flatten())
            .position(|v| !v.is_finite());
        if let Some(i) = bad {
            return Err(SolverError::NonFinite {
                method: options.method,
                time: output_times[k],
                component: i % n,
            });
        }
    }
    stats.restarts = plan.segment_ends.len().saturating_sub(1);
    stats.wall_time_s = start.elapsed().as_secs_f64();
    Ok(SensitivitySolution {
        times: output_times[..states.len()].to_vec(),
        states,
        sensitivities: sens,
        stats,
        method: options.method,
    })
}

/// One integration segment: the interval between two consecutive breakpoints (or the ends
/// of the integration), exactly as the back-end stops and restarts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Start time (s): t0 or a breakpoint.
    pub start: f64,
    /// End time (s): a breakpoint or the last output time.
    pub end: f64,
}

impl Segment {
    /// The middle of the segment (s): strictly inside it, far from round-off of its ends,
    /// so the problem's piece that contains it is the one the whole segment lies in.
    pub fn midpoint(&self) -> f64 {
        0.5 * (self.start + self.end)
    }
}

/// Integration method (serde and [`Display`](fmt::Display) names in parentheses).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Variable-order BDF (1-5) of diffsol (`"bdf"`).
    #[default]
    Bdf,
    /// TR-BDF2, a second-order L-stable singly diagonally implicit Runge-Kutta method of
    /// diffsol (`"tr-bdf2"`).
    TrBdf2,
    /// ESDIRK34, a third-order L-stable singly diagonally implicit Runge-Kutta method of
    /// diffsol (`"esdirk34"`).
    Esdirk34,
    /// SUNDIALS IDA, variable-order BDF on the residual form (`"ida"`); needs the cargo
    /// feature `sundials`.
    Ida,
}

impl Method {
    /// Every method, in declaration order (including ones not compiled in).
    pub const ALL: [Method; 4] = [Method::Bdf, Method::TrBdf2, Method::Esdirk34, Method::Ida];

    /// The serde / command-line name: `"bdf"`, `"tr-bdf2"`, `"esdirk34"` or `"ida"`.
    pub fn name(self) -> &'static str {
        match self {
            Method::Bdf => "bdf",
            Method::TrBdf2 => "tr-bdf2",
            Method::Esdirk34 => "esdirk34",
            Method::Ida => "ida",
        }
    }

    /// Whether this build can run the method (IDA needs the `sundials` feature).
    pub fn is_available(self) -> bool {
        match self {
            Method::Bdf | Method::TrBdf2 | Method::Esdirk34 => true,
            Method::Ida => cfg!(feature = "sundials"),
        }
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Method {
    type Err = SolverError;

    /// Parses the names printed by [`Method::name`].
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Method::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| SolverError::InvalidOptions {
                reason: format!("unknown method {s:?} (expected bdf, tr-bdf2, esdirk34 or ida)"),
            })
    }
}

/// Options shared by all back-ends.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SolverOptions {
    /// Integration method.
    pub method: Method,
    /// Relative tolerance (dimensionless), > 0.
    pub rtol: f64,
    /// Absolute tolerance (units of each component, times
    /// [`DaeProblem::abs_tolerance_scale`]), > 0.
    pub atol: f64,
    /// Step budget per second of simulated time (1/s), > 0: the integration may take at most
    /// `1000 + ceil(max_steps_per_s * (t_end - t0))` accepted steps over all segments, so the
    /// cap grows with the path instead of failing a long path that a short one passes.
    /// Default 5000 per second, about 19x the 260 per second that the shipped servo drive
    /// takes on the Table 1 path (`experiments/forward-servo.yaml`, 5580 steps over 21.5 s).
    pub max_steps_per_s: f64,
    /// An absolute cap on the accepted steps over the whole integration, > 0, replacing the
    /// per-second budget when set.
    pub max_steps: Option<usize>,
    /// First step size (s) of every segment; `None` lets the back-end estimate it.
    pub initial_step: Option<f64>,
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self {
            method: Method::Bdf,
            rtol: 1e-6,
            atol: 1e-8,
            max_steps_per_s: 5000.0,
            max_steps: None,
            initial_step: None,
        }
    }
}

impl SolverOptions {
    /// The step cap (accepted steps over all segments) for an integration from `t0` to
    /// `t_end` (s): [`Self::max_steps`] if set, else `1000 + ceil(max_steps_per_s * (t_end - t0))`.
    pub fn step_cap(&self, t0: f64, t_end: f64) -> usize {
        match self.max_steps {
            Some(n) => n,
            None => {
                let budget = (self.max_steps_per_s * (t_end - t0).max(0.0)).ceil();
                // Saturating float-to-int conversion: a huge budget becomes usize::MAX.
                1000usize.saturating_add(budget as usize)
            }
        }
    }

    /// Default options with the given method.
    pub fn with_method(method: Method) -> Self {
        Self {
            method,
            ..Self::default()
        }
    }
}

/// Work counters, summed over all segments.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct SolverStats {
    /// Accepted time steps.
    pub steps: usize,
    /// Calls of [`DaeProblem::rhs`] made by the back-end (IDA: residual evaluations, which
    /// call `rhs` once each; finite-difference calls excluded, none are made).
    pub rhs_evals: usize,
    /// Calls of [`DaeProblem::jacobian`].
    pub jacobian_evals: usize,
    /// Iteration-matrix set-ups, each one LU factorisation of `M - h γ J` (diffsol) or
    /// `cj M - J` (IDA).
    pub lu_factorizations: usize,
    /// Steps rejected by the local error test.
    pub error_test_failures: usize,
    /// Newton (nonlinear solver) convergence failures.
    pub nonlinear_failures: usize,
    /// Restarts at breakpoints (number of segments minus one).
    pub restarts: usize,
    /// Wall-clock time of the whole [`solve`] call (s).
    pub wall_time_s: f64,
}

impl SolverStats {
    /// Adds the counters (not the wall time) of `other` to `self`.
    fn accumulate(&mut self, other: &SolverStats) {
        self.steps += other.steps;
        self.rhs_evals += other.rhs_evals;
        self.jacobian_evals += other.jacobian_evals;
        self.lu_factorizations += other.lu_factorizations;
        self.error_test_failures += other.error_test_failures;
        self.nonlinear_failures += other.nonlinear_failures;
    }
}

/// Why an integration ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum StopReason {
    /// The last output time was reached.
    ReachedFinalTime,
    /// An event that stops the integration ([`DaeProblem::event_stops`]) fired: the last
    /// entry of [`DaeSolution::events`].
    Event,
    /// The integration failed ([`DaeSolution::failure`]); the states are those computed
    /// before the failure.
    Failed,
}

/// One event: the first time an event function became `<= 0`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EventHit {
    /// Index of the event function.
    pub index: usize,
    /// Time (s), located to round-off on the back-end's interpolant.
    pub time: f64,
    /// The state at that time (the interpolant's; algebraic components to its accuracy).
    pub state: Vec<f64>,
}

/// The result of [`solve`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DaeSolution {
    /// Output times (s), the ones requested.
    pub times: Vec<f64>,
    /// `states[k]` is y(`times[k]`), length n, algebraic components consistent.
    pub states: Vec<Vec<f64>>,
    /// Work counters.
    pub stats: SolverStats,
    /// Why the integration ended.
    pub stop: StopReason,
    /// The method that produced the solution.
    pub method: Method,
    /// Every event, in time order, each function at most once (its first crossing).
    pub events: Vec<EventHit>,
    /// What failed, when `stop` is [`StopReason::Failed`].
    #[serde(skip)]
    pub failure: Option<SolverError>,
}

/// A failed integration. Every variant raised while integrating carries the time (s).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SolverError {
    /// A step could not be completed (step size too small, repeated error test or Newton
    /// failures, a failing linear solve).
    #[error("{method}: step failed at t = {time} s: {cause}")]
    StepFailed {
        /// Method used.
        method: Method,
        /// Time reached (s).
        time: f64,
        /// The back-end's message.
        cause: String,
    },
    /// [`SolverOptions::max_steps`] accepted steps were taken before the final time.
    #[error("{method}: reached the maximum of {max_steps} steps at t = {time} s")]
    TooManySteps {
        /// Method used.
        method: Method,
        /// Time reached (s).
        time: f64,
        /// The step limit.
        max_steps: usize,
    },
    /// Consistent algebraic initial values could not be computed (at t0 or at a restart).
    #[error("{method}: no consistent initial values at t = {time} s: {cause}")]
    InitialConditions {
        /// Method used.
        method: Method,
        /// Start time of the segment (s).
        time: f64,
        /// The back-end's message.
        cause: String,
    },
    /// The method is not compiled into this build.
    #[error("method {method} is unavailable: {reason}")]
    Unavailable {
        /// Method requested.
        method: Method,
        /// What to do about it.
        reason: String,
    },
    /// Options, output times or the problem's description are invalid.
    #[error("invalid solver input: {reason}")]
    InvalidOptions {
        /// What is wrong.
        reason: String,
    },
    /// The solution became NaN or infinite.
    #[error("{method}: non-finite value in component {component} at t = {time} s")]
    NonFinite {
        /// Method used.
        method: Method,
        /// Time (s) of the first non-finite value seen.
        time: f64,
        /// Index of the component.
        component: usize,
    },
}

impl SolverError {
    /// The time (s) at which the failure happened, if it happened while integrating.
    pub fn time(&self) -> Option<f64> {
        match self {
            SolverError::StepFailed { time, .. }
            | SolverError::TooManySteps { time, .. }
            | SolverError::InitialConditions { time, .. }
            | SolverError::NonFinite { time, .. } => Some(*time),
            SolverError::Unavailable { .. } | SolverError::InvalidOptions { .. } => None,
        }
    }
}

/// What a back-end receives: validated inputs, shared by all back-ends.
pub(crate) struct Plan<'a> {
    /// Options (validated).
    pub options: &'a SolverOptions,
    /// Initial time t0 (s).
    pub t0: f64,
    /// Initial values (length n, finite; algebraic entries a guess).
    pub y0: Vec<f64>,
    /// Mass diagonal: 1.0 differential, 0.0 algebraic.
    pub mass: Vec<f64>,
    /// Absolute tolerance per component (`atol * scale`).
    pub atol: Vec<f64>,
    /// Output times, non-decreasing, first >= t0: the requested ones, except that a time
    /// within round-off of a breakpoint is moved onto it ([`snap_to_breakpoints`]).
    pub output_times: Vec<f64>,
    /// The step cap over all segments ([`SolverOptions::step_cap`]).
    pub max_steps: usize,
    /// End times of the segments: breakpoints strictly inside (t0, t_end), then t_end.
    /// Empty when the only output time is t0.
    pub segment_ends: Vec<f64>,
}

/// What a back-end fills in, also when it fails part-way.
#[derive(Default)]
pub(crate) struct BackendOutput {
    /// One state per output time reached.
    pub states: Vec<Vec<f64>>,
    /// Counters summed over segments (wall time and restarts are filled in by [`solve`]).
    pub stats: SolverStats,
    /// The events so far, and whether one of them stopped the integration.
    pub events: EventLog,
}

/// The events recorded by a back-end: each function at most once.
#[derive(Default)]
pub(crate) struct EventLog {
    /// Events in time order.
    pub hits: Vec<EventHit>,
    /// `fired[i]`: event function i has fired.
    fired: Vec<bool>,
    /// An event that stops the integration has fired.
    pub stopped: bool,
}

impl EventLog {
    /// Whether function `i` has not fired yet.
    pub fn armed(&self, i: usize) -> bool {
        !self.fired.get(i).copied().unwrap_or(false)
    }

    /// Records the first crossing of function `index`; returns whether the integration
    /// must stop.
    pub fn record<P: DaeProblem + ?Sized>(
        &mut self,
        problem: &P,
        index: usize,
        time: f64,
        state: &[f64],
    ) -> bool {
        if self.fired.len() < problem.event_count() {
            self.fired.resize(problem.event_count(), false);
        }
        if self.armed(index) {
            self.fired[index] = true;
            self.hits.push(EventHit {
                index,
                time,
                state: state.to_vec(),
            });
            if problem.event_stops(index) {
                self.stopped = true;
            }
        }
        self.stopped
    }

    /// Records every armed function that is already `<= 0` at `(t, y)` (the start of the
    /// integration); returns whether the integration must stop.
    pub fn check_start<P: DaeProblem + ?Sized>(&mut self, problem: &P, t: f64, y: &[f64]) -> bool {
        let n = problem.event_count();
        if n == 0 {
            return false;
        }
        let mut g = vec![0.0; n];
        problem.events(t, y, &mut g);
        for (i, &gi) in g.iter().enumerate() {
            if gi <= 0.0 || gi.is_nan() {
                self.record(problem, i, t, y);
            }
        }
        self.stopped
    }
}

/// Integrates `problem` and returns the states at `output_times`.
///
/// `output_times` must be strictly increasing with `output_times[0] >= t0`; the first may
/// equal t0, in which case the first state is the consistent initial state. Breakpoints of
/// the problem that lie strictly inside the output range split the integration into
/// segments; the integrator stops exactly at each one and restarts from the current state
/// with consistent algebraic components. The output states are checked to be finite.
///
/// # Errors
/// [`SolverError::InvalidOptions`] for bad options/times/problem dimensions,
/// [`SolverError::Unavailable`] for IDA without the `sundials` feature, and the integration
/// failures ([`SolverError::StepFailed`], [`SolverError::TooManySteps`],
/// [`SolverError::InitialConditions`], [`SolverError::NonFinite`]), each with the time.
pub fn solve<P: DaeProblem + ?Sized>(
    problem: &P,
    options: &SolverOptions,
    output_times: &[f64],
) -> Result<DaeSolution, SolverError> {
    let solution = solve_until_failure(problem, options, output_times)?;
    match solution.failure {
        Some(e) => Err(e),
        None => Ok(solution),
    }
}

/// [`solve`], but an integration failure returns what was computed before it: the states at
/// the output times reached, the statistics and the events, with `stop` =
/// [`StopReason::Failed`] and the error in [`DaeSolution::failure`]. `times` then holds only
/// the output times reached. An event that stops the integration ends it the same way with
/// `stop` = [`StopReason::Event`].
///
/// # Errors
/// Only the failures before any integration: [`SolverError::InvalidOptions`] and
/// [`SolverError::Unavailable`].
pub fn solve_until_failure<P: DaeProblem + ?Sized>(
    problem: &P,
    options: &SolverOptions,
    output_times: &[f64],
) -> Result<DaeSolution, SolverError> {
    let start = Instant::now();
    let plan = make_plan(problem, options, output_times)?;
    let mut out = BackendOutput::default();
    let result = match options.method {
        Method::Bdf | Method::TrBdf2 | Method::Esdirk34 => {
            diffsol_backend::integrate(problem, &plan, &mut out)
        }
        #[cfg(feature = "sundials")]
        Method::Ida => ida::integrate(problem, &plan, &mut out),
        #[cfg(not(feature = "sundials"))]
        Method::Ida => {
            return Err(SolverError::Unavailable {
                method: Method::Ida,
                reason: "this build has no SUNDIALS; rebuild with `--features sundials` \
                         (needs cmake and libclang)"
                    .to_string(),
            })
        }
    };
    let mut failure = result.err();
    if let Some(k) = out
        .states
        .iter()
        .position(|s| s.iter().any(|v| !v.is_finite()))
    {
        let component = out.states[k]
            .iter()
            .position(|v| !v.is_finite())
            .unwrap_or(0);
        out.states.truncate(k);
        failure.get_or_insert(SolverError::NonFinite {
            method: options.method,
            time: output_times[k],
            component,
        });
    }
    out.states.truncate(output_times.len());
    let stop = if failure.is_some() {
        StopReason::Failed
    } else if out.events.stopped {
        StopReason::Event
    } else {
        StopReason::ReachedFinalTime
    };
    out.stats.restarts = plan.segment_ends.len().saturating_sub(1);
    out.stats.wall_time_s = start.elapsed().as_secs_f64();
    Ok(DaeSolution {
        times: output_times[..out.states.len()].to_vec(),
        states: out.states,
        stats: out.stats,
        stop,
        method: options.method,
        events: out.events.hits,
        failure,
    })
}

/// Validates the inputs and computes the segments.
fn make_plan<'a, P: DaeProblem + ?Sized>(
    problem: &P,
    options: &'a SolverOptions,
    output_times: &'a [f64],
) -> Result<Plan<'a>, SolverError> {
    let invalid = |reason: String| Err(SolverError::InvalidOptions { reason });
    let n = problem.size();
    if n == 0 {
        return invalid("the problem has no unknowns".into());
    }
    if !(options.rtol.is_finite() && options.rtol > 0.0) {
        return invalid(format!("rtol must be finite and > 0, got {}", options.rtol));
    }
    if !(options.atol.is_finite() && options.atol > 0.0) {
        return invalid(format!("atol must be finite and > 0, got {}", options.atol));
    }
    if options.max_steps == Some(0) {
        return invalid("max_steps must be > 0".into());
    }
    if !(options.max_steps_per_s.is_finite() && options.max_steps_per_s > 0.0) {
        return invalid(format!(
            "max_steps_per_s must be finite and > 0, got {}",
            options.max_steps_per_s
        ));
    }
    if let Some(h) = options.initial_step {
        if !(h.is_finite() && h > 0.0) {
            return invalid(format!("initial_step must be finite and > 0, got {h}"));
        }
    }
    let t0 = problem.initial_time();
    if !t0.is_finite() {
        return invalid(format!("initial time must be finite, got {t0}"));
    }
    let (first, last) = match (output_times.first(), output_times.last()) {
        (Some(&first), Some(&last)) => (first, last),
        _ => return invalid("no output times".into()),
    };
    if output_times.iter().any(|t| !t.is_finite()) {
        return invalid("output times must be finite".into());
    }
    if first < t0 {
        return invalid(format!("first output time {first} is before t0 = {t0}"));
    }
    if output_times.windows(2).any(|w| w[1] <= w[0]) {
        return invalid("output times must be strictly increasing".into());
    }
    let y0 = problem.initial_state();
    let is_diff = problem.is_differential();
    let scale = problem.abs_tolerance_scale();
    for (what, len) in [
        ("initial_state", y0.len()),
        ("is_differential", is_diff.len()),
        ("abs_tolerance_scale", scale.len()),
    ] {
        if len != n {
            return invalid(format!("{what} has length {len}, size() is {n}"));
        }
    }
    if let Some(i) = y0.iter().position(|v| !v.is_finite()) {
        return invalid(format!("initial_state[{i}] is not finite"));
    }
    if let Some(i) = scale.iter().position(|s| !(s.is_finite() && *s > 0.0)) {
        return invalid(format!("abs_tolerance_scale[{i}] must be finite and > 0"));
    }
    let segment_ends = if last > t0 {
        segment_ends(t0, last, problem.breakpoints())
    } else {
        Vec::new()
    };
    Ok(Plan {
        options,
        t0,
        y0,
        mass: is_diff.iter().map(|&d| if d { 1.0 } else { 0.0 }).collect(),
        atol: scale.iter().map(|s| options.atol * s).collect(),
        output_times: snap_to_breakpoints(output_times, &segment_ends),
        max_steps: options.step_cap(t0, last),
        segment_ends,
    })
}

/// How close (s) an output time must be to a breakpoint `b` to be moved onto it: 64 ulps of
/// `max(|b|, 1)`. Round-off in a sum of durations is a few ulps; a real output time that
/// close to a breakpoint is indistinguishable from it.
fn snap_distance(b: f64) -> f64 {
    64.0 * f64::EPSILON * b.abs().max(1.0)
}

/// The output times, with each one within [`snap_distance`] of a segment end moved onto it.
///
/// Without this, an output time 4.0 s one ulp after the breakpoint 3.9999999999999996 s
/// makes IDA refuse the restarted segment (`IDA_ILL_INPUT`: the output lies too close to the
/// new start), and an output one ulp before a breakpoint gets an interpolated state instead
/// of the one at the breakpoint. The result is non-decreasing (two requested times may meet
/// on one breakpoint).
fn snap_to_breakpoints(times: &[f64], ends: &[f64]) -> Vec<f64> {
    times
        .iter()
        .map(|&t| {
            let k = ends.partition_point(|&b| b < t);
            [k.checked_sub(1), Some(k)]
                .into_iter()
                .flatten()
                .filter_map(|i| ends.get(i).copied())
                .find(|&b| (t - b).abs() <= snap_distance(b))
                .unwrap_or(t)
        })
        .collect()
}

/// Breakpoints strictly inside (t0, t_end) (farther than a few ulps from both ends), sorted
/// and deduplicated, followed by t_end.
fn segment_ends(t0: f64, t_end: f64, mut breakpoints: Vec<f64>) -> Vec<f64> {
    let guard = 16.0 * f64::EPSILON * t0.abs().max(t_end.abs()).max(1.0);
    breakpoints.retain(|&b| b.is_finite() && b > t0 + guard && b < t_end - guard);
    breakpoints.sort_by(f64::total_cmp);
    breakpoints.dedup_by(|a, b| (*a - *b).abs() <= guard);
    breakpoints.push(t_end);
    breakpoints
}

/// The time in `[t_lo, t_hi]` where `margin` first reaches zero, by bisection, given
/// `margin(t_lo) > 0 >= margin(t_hi)` (a NaN margin counts as `<= 0`): the smallest time
/// found with a non-positive margin, to within `4 ulp(t_hi)` (about 1e-15 s on a 20 s
/// path), at most 200 halvings.
pub fn bisect_crossing(mut t_lo: f64, mut t_hi: f64, mut margin: impl FnMut(f64) -> f64) -> f64 {
    let tol = 4.0 * f64::EPSILON * t_hi.abs().max(1.0);
    for _ in 0..200 {
        if t_hi - t_lo <= tol {
            break;
        }
        let mid = 0.5 * (t_lo + t_hi);
        if margin(mid) > 0.0 {
            t_lo = mid;
        } else {
            t_hi = mid;
        }
    }
    t_hi
}

/// Checks [`DaeProblem::jacobian`] against central finite differences of
/// [`DaeProblem::rhs`] at `(t, y)`.
///
/// Column j uses the step `h_j = sqrt(eps) * max(|y_j|, scale_j)` with `scale_j` from
/// [`DaeProblem::abs_tolerance_scale`]. Returns `max_j |J_j - D_j|_inf / d_j`, where `J_j`
/// and `D_j` are the analytic and finite-difference columns and
/// `d_j = max(|J_j|_inf, |D_j|_inf) + 100 eps |f|_inf / h_j + tiny` (the second term is the
/// roundoff level of the difference quotient, so columns that are zero up to roundoff count
/// as exact). A correct Jacobian gives about 1e-7 or less; a wrong entry gives O(1).
/// Returns `f64::INFINITY` if `y` has the wrong length or a value is not finite.
pub fn jacobian_fd_error<P: DaeProblem + ?Sized>(problem: &P, t: f64, y: &[f64]) -> f64 {
    let n = problem.size();
    let scale = problem.abs_tolerance_scale();
    if y.len() != n || scale.len() != n {
        return f64::INFINITY;
    }
    let mut jac = DMatrix::zeros(n, n);
    problem.jacobian(t, y, &mut jac);
    let mut f0 = vec![0.0; n];
    problem.rhs(t, y, &mut f0);
    let f_norm = f0.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let mut yp = y.to_vec();
    let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
    let mut worst = 0.0_f64;
    for j in 0..n {
        let h = f64::EPSILON.sqrt() * y[j].abs().max(scale[j]);
        yp[j] = y[j] + h;
        problem.rhs(t, &yp, &mut fp);
        yp[j] = y[j] - h;
        problem.rhs(t, &yp, &mut fm);
        yp[j] = y[j];
        let (mut diff, mut jn, mut dn) = (0.0_f64, 0.0_f64, 0.0_f64);
        for i in 0..n {
            let d = (fp[i] - fm[i]) / (2.0 * h);
            let a = jac[(i, j)];
            if !(d.is_finite() && a.is_finite()) {
                return f64::INFINITY;
            }
            diff = diff.max((a - d).abs());
            jn = jn.max(a.abs());
            dn = dn.max(d.abs());
        }
        let denom = jn.max(dn) + 100.0 * f64::EPSILON * f_norm / h + f64::MIN_POSITIVE;
        worst = worst.max(diff / denom);
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dae_segment_ends_filters_and_sorts() {
        let ends = segment_ends(0.0, 3.0, vec![2.0, f64::NAN, 1.0, 1.0, 0.0, 3.0, 5.0, -1.0]);
        assert_eq!(ends, vec![1.0, 2.0, 3.0]);
        assert_eq!(segment_ends(0.0, 1.0, Vec::new()), vec![1.0]);
    }

    #[test]
    fn dae_output_times_snap_onto_breakpoints() {
        let b = 3.9999999999999996;
        let ends = segment_ends(0.0, 5.0, vec![b, 1.0]);
        let snapped = snap_to_breakpoints(&[0.5, 1.0 - 1e-16, b, 4.0, 4.0 + 1e-9, 5.0], &ends);
        assert_eq!(snapped, vec![0.5, 1.0, b, b, 4.0 + 1e-9, 5.0]);
    }

    #[test]
    fn dae_step_cap_grows_with_the_span() {
        let o = SolverOptions::default();
        assert_eq!(o.step_cap(0.0, 21.5), 1000 + 107_500);
        assert_eq!(o.step_cap(0.0, 215.0), 1000 + 1_075_000);
        let fixed = SolverOptions {
            max_steps: Some(20),
            ..SolverOptions::default()
        };
        assert_eq!(fixed.step_cap(0.0, 1e6), 20);
    }

    #[test]
    fn dae_bisection_finds_a_linear_crossing() {
        let t = bisect_crossing(0.0, 2.0, |t| 0.7 - 0.5 * t);
        assert!((t - 1.4).abs() < 1e-14, "{t}");
    }

    #[test]
    fn dae_method_names_round_trip() {
        for m in Method::ALL {
            assert_eq!(m.to_string().parse::<Method>(), Ok(m));
            let json = serde_json::to_string(&m).unwrap();
            assert_eq!(json, format!("\"{}\"", m.name()));
        }
        assert!("rk4".parse::<Method>().is_err());
    }
}
