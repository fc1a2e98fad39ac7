//! BDF, TR-BDF2 and ESDIRK34 through diffsol 0.19 on nalgebra (dense LU).
//!
//! diffsol sees `M y' = f(t, y)` as closures: `f`, the Jacobian-vector product `J v` and the
//! mass product `M v`. diffsol assembles the dense Jacobian from `J e_j` for the unit vectors
//! e_j, all at the same `(t, y)`; [`Evaluator`] therefore caches one call of
//! [`DaeProblem::jacobian`] per `(t, y)`, so each Jacobian assembly costs one analytic
//! evaluation and n sparse column copies.
//!
//! Each segment between breakpoints is a fresh diffsol problem whose initial state is the
//! end state of the previous segment; diffsol makes the algebraic components consistent when
//! the solver state is created.
//!
//! Forward sensitivities ([`integrate_sensitivities`]) use diffsol's own forward sensitivity
//! equations (`rhs_sens_implicit`, `init_sens`, `bdf_solver_sens`, `*_solver_sens`): after each
//! step's Newton solve of the states diffsol solves the linear sensitivity equations of the same
//! step with the step's iteration matrix, includes them in the local error test, and keeps them
//! in its interpolant. At a restart the sensitivities are carried over like the states and
//! their algebraic entries made consistent (`0 = f_y s + f_p` on the algebraic rows).

use std::cell::{Cell, RefCell};

use diffsol::error::{DiffsolError, OdeSolverError};
use diffsol::{
    NalgebraLU, NalgebraMat, NalgebraVec, OdeBuilder, OdeEquationsImplicit, OdeSolverMethod,
    OdeSolverState, OdeSolverStopReason, Tableau, VectorCommon,
};
use nalgebra::DMatrix;

use super::{
    bisect_crossing, BackendOutput, DaeProblem, DaeSensitivities, EventLog, Method, Plan, Segment,
    SolverError, SolverStats,
};

type Mat = NalgebraMat<f64>;
type Lu = NalgebraLU<f64>;

/// Counts calls and caches the analytic Jacobian at the last `(t, y)`.
struct Evaluator<'p, P: ?Sized> {
    problem: &'p P,
    /// The segment being integrated, passed to [`DaeProblem::rhs_on`].
    segment: Cell<Segment>,
    rhs_evals: Cell<usize>,
    jac_evals: Cell<usize>,
    /// First non-finite rhs value seen since the last reset: (time, component).
    non_finite: Cell<Option<(f64, usize)>>,
    cache: RefCell<JacCache>,
}

/// The Jacobian at `(t, y)`, if `valid`.
struct JacCache {
    valid: bool,
    t: f64,
    y: Vec<f64>,
    jac: DMatrix<f64>,
}

impl<'p, P: DaeProblem + ?Sized> Evaluator<'p, P> {
    fn new(problem: &'p P, n: usize) -> Self {
        Self {
            problem,
            segment: Cell::new(Segment {
                start: 0.0,
                end: 0.0,
            }),
            rhs_evals: Cell::new(0),
            jac_evals: Cell::new(0),
            non_finite: Cell::new(None),
            cache: RefCell::new(JacCache {
                valid: false,
                t: 0.0,
                y: vec![0.0; n],
                jac: DMatrix::zeros(n, n),
            }),
        }
    }

    /// Starts the segment from `t0` to `end` (`t0` itself if `None`): its own piece of the
    /// problem, and no Jacobian from the previous segment.
    fn begin_segment(&self, t0: f64, end: Option<(f64, bool)>) {
        self.segment.set(Segment {
            start: t0,
            end: end.map_or(t0, |(t_end, _)| t_end),
        });
        self.cache.borrow_mut().valid = false;
    }

    fn rhs(&self, t: f64, y: &[f64], f: &mut [f64]) {
        self.rhs_evals.set(self.rhs_evals.get() + 1);
        self.problem.rhs_on(self.segment.get(), t, y, f);
        if self.non_finite.get().is_none() {
            if let Some(i) = f.iter().position(|v| !v.is_finite()) {
                self.non_finite.set(Some((t, i)));
            }
        }
    }

    /// `out = J(t, y) v`, skipping the zero entries of `v` (diffsol passes unit vectors).
    fn jac_mul(&self, t: f64, y: &[f64], v: &[f64], out: &mut [f64]) {
        let mut c = self.cache.borrow_mut();
        if !(c.valid && c.t == t && c.y.as_slice() == y) {
            let JacCache { jac, .. } = &mut *c;
            self.problem.jacobian_on(self.segment.get(), t, y, jac);
            c.t = t;
            c.y.copy_from_slice(y);
            c.valid = true;
            self.jac_evals.set(self.jac_evals.get() + 1);
        }
        out.fill(0.0);
        for (j, &vj) in v.iter().enumerate() {
            if vj != 0.0 {
                for (o, &a) in out.iter_mut().zip(c.jac.column(j).iter()) {
                    *o += a * vj;
                }
            }
        }
    }
}

/// Runs the diffsol method `plan.options.method` over all segments, filling `result` with
/// the outputs, events and counters reached (also when it fails).
pub(crate) fn integrate<P: DaeProblem + ?Sized>(
    problem: &P,
    plan: &Plan<'_>,
    result: &mut BackendOutput,
) -> Result<(), SolverError> {
    let n = plan.y0.len();
    let ev = Evaluator::new(problem, n);
    let mut out = Output {
        times: &plan.output_times,
        states: Vec::with_capacity(plan.output_times.len()),
        events: EventLog::default(),
    };
    let outcome = integrate_segments(&ev, plan, &mut out, &mut result.stats);
    result.states = out.states;
    result.events = out.events;
    result.stats.rhs_evals = ev.rhs_evals.get();
    result.stats.jacobian_evals = ev.jac_evals.get();
    outcome
}

fn integrate_segments<P: DaeProblem + ?Sized>(
    ev: &Evaluator<'_, P>,
    plan: &Plan<'_>,
    out: &mut Output<'_>,
    stats: &mut SolverStats,
) -> Result<(), SolverError> {
    let mut y = plan.y0.clone();
    let mut t = plan.t0;
    if plan.segment_ends.is_empty() {
        // Only output is t0: make the state consistent and return it.
        run_segment(ev, plan, t, &mut y, None, out, stats)?;
    }
    for (k, &t_end) in plan.segment_ends.iter().enumerate() {
        if out.events.stopped {
            break;
        }
        let last = k + 1 == plan.segment_ends.len();
        run_segment(ev, plan, t, &mut y, Some((t_end, last)), out, stats)?;
        t = t_end;
    }
    Ok(())
}

/// Output times, the states written so far, and the events.
struct Output<'a> {
    times: &'a [f64],
    states: Vec<Vec<f64>>,
    events: EventLog,
}

impl Output<'_> {
    /// The next output time not yet written.
    fn next(&self) -> Option<f64> {
        self.times.get(self.states.len()).copied()
    }
}

/// `f = M v + beta f` for the diagonal mass matrix `mass`; with `beta == 0` the old `f` (maybe
/// uninitialised) is ignored.
fn mass_product(mass: &[f64], v: &[f64], beta: f64, f: &mut [f64]) {
    for ((fi, &vi), &mi) in f.iter_mut().zip(v).zip(mass) {
        *fi = if beta == 0.0 {
            mi * vi
        } else {
            mi * vi + beta * *fi
        };
    }
}

/// Adds a diffsol solver's step and failure counters to `stats`.
fn add_counters(stats: &mut SolverStats, s: &diffsol::ode_solver::OdeSolverStatistics) {
    stats.accumulate(&SolverStats {
        steps: s.number_of_steps,
        lu_factorizations: s.number_of_linear_solver_setups,
        error_test_failures: s.number_of_error_test_failures,
        nonlinear_failures: s.number_of_nonlinear_solver_fails,
        ..SolverStats::default()
    });
}

/// A fresh solver state with `h0`, if given, as its first step.
fn with_first_step<S: OdeSolverState<NalgebraVec<f64>>>(mut state: S, h0: Option<f64>) -> S {
    if let Some(h) = h0 {
        *state.as_mut().h = h;
    }
    state
}

/// Creates `method`'s diffsol state and solver from `problem` (first step `h0`) and drives it
/// with `seg.drive(solver, args...)`: one body for the plain and the sensitivity segments, whose
/// diffsol constructors differ in name and type. The five names are, in order, BDF's state and
/// solver, the Runge-Kutta state, and the TR-BDF2 and ESDIRK34 solvers.
macro_rules! solve_with_method {
    ($method:expr, $problem:ident, $h0:expr, $ic_error:ident, $seg:ident.$drive:ident($($arg:expr),*),
     [$bdf_state:ident, $bdf:ident, $rk_state:ident, $tr_bdf2:ident, $esdirk34:ident $(,)?]) => {
        match $method {
            Method::Bdf => {
                let state = with_first_step($problem.$bdf_state::<Lu>().map_err($ic_error)?, $h0);
                let solver = $problem.$bdf::<Lu>(state).map_err($ic_error)?;
                $seg.$drive(solver, $($arg),*)?
            }
            Method::TrBdf2 => {
                let state = $problem
                    .$rk_state::<Lu>(&Tableau::<f64>::tr_bdf2())
                    .map_err($ic_error)?;
                let solver = $problem
                    .$tr_bdf2::<Lu>(with_first_step(state, $h0))
                    .map_err($ic_error)?;
                $seg.$drive(solver, $($arg),*)?
            }
            Method::Esdirk34 => {
                let state = $problem
                    .$rk_state::<Lu>(&Tableau::<f64>::esdirk34())
                    .map_err($ic_error)?;
                let solver = $problem
                    .$esdirk34::<Lu>(with_first_step(state, $h0))
                    .map_err($ic_error)?;
                $seg.$drive(solver, $($arg),*)?
            }
            Method::Ida => {
                return Err(SolverError::Unavailable {
                    method: $method,
                    reason: "IDA is not a diffsol method".to_string(),
                })
            }
        }
    };
}

/// Integrates from `(t0, y)` to `t_end` (or only makes `y` consistent, if `end` is `None`),
/// leaving the end state in `y`. `end = Some((t_end, last))`; outputs at t0 itself get the
/// consistent initial state, outputs in `(t0, t_end)` are interpolated, and an output at
/// t_end is written here only if `last` (otherwise by the next segment, after the restart).
fn run_segment<P: DaeProblem + ?Sized>(
    ev: &Evaluator<'_, P>,
    plan: &Plan<'_>,
    t0: f64,
    y: &mut Vec<f64>,
    end: Option<(f64, bool)>,
    out: &mut Output<'_>,
    stats: &mut SolverStats,
) -> Result<(), SolverError> {
    let method = plan.options.method;
    let n = y.len();
    ev.begin_segment(t0, end);
    let start: &[f64] = y;
    let mass = &plan.mass;
    let ic_error = |e: DiffsolError| SolverError::InitialConditions {
        method,
        time: t0,
        cause: e.to_string(),
    };
    let mut problem = OdeBuilder::<Mat>::new()
        .t0(t0)
        .rtol(plan.options.rtol)
        .atol(plan.atol.clone())
        .rhs_implicit(
            |x: &[f64], _p: &[f64], t: f64, f: &mut [f64]| ev.rhs(t, x, f),
            |x: &[f64], _p: &[f64], t: f64, v: &[f64], f: &mut [f64]| ev.jac_mul(t, x, v, f),
        )
        .mass(|v: &[f64], _p: &[f64], _t: f64, beta: f64, f: &mut [f64]| {
            mass_product(mass, v, beta, f)
        })
        .init(
            |_p: &[f64], _t: f64, y0: &mut [f64]| y0.copy_from_slice(start),
            n,
        )
        .build()
        .map_err(|e| SolverError::InvalidOptions {
            reason: format!("diffsol rejected the problem: {e}"),
        })?;
    problem.ode_options.max_number_timesteps = plan.max_steps.saturating_sub(stats.steps);
    let h0 = plan.options.initial_step;
    let seg = SegmentRun::new(ev, plan, t0, end);
    let end = solve_with_method!(
        method,
        problem,
        h0,
        ic_error,
        seg.drive(out, stats),
        [
            bdf_state,
            bdf_solver,
            rk_state_and_consistent,
            tr_bdf2_solver,
            esdirk34_solver
        ]
    );
    *y = end;
    Ok(())
}

/// One segment's settings.
struct SegmentRun<'a, P: ?Sized> {
    method: Method,
    max_steps: usize,
    /// End time and whether this is the last segment; `None`: no integration.
    end: Option<(f64, bool)>,
    ev_non_finite: &'a Cell<Option<(f64, usize)>>,
    /// The problem, for its event functions.
    problem: &'a P,
    /// Whether this segment starts at t0 (events already past at the start are recorded).
    first: bool,
}

impl<'a, P: DaeProblem + ?Sized> SegmentRun<'a, P> {
    /// The settings of the segment from `t0` to `end` of `plan`, with `ev`'s non-finite flag
    /// cleared.
    fn new(ev: &'a Evaluator<'_, P>, plan: &Plan<'_>, t0: f64, end: Option<(f64, bool)>) -> Self {
        ev.non_finite.set(None);
        SegmentRun {
            method: plan.options.method,
            max_steps: plan.max_steps,
            end,
            ev_non_finite: &ev.non_finite,
            problem: ev.problem,
            first: t0 == plan.t0,
        }
    }
}

impl<P: DaeProblem + ?Sized> SegmentRun<'_, P> {
    /// Maps a diffsol error raised at `time` to a [`SolverError`].
    fn error(&self, e: DiffsolError, time: f64) -> SolverError {
        let method = self.method;
        if let DiffsolError::OdeSolverError(OdeSolverError::TooManyTimesteps { time, .. }) = e {
            return SolverError::TooManySteps {
                method,
                time,
                max_steps: self.max_steps,
            };
        }
        if let Some((time, component)) = self.ev_non_finite.get() {
            return SolverError::NonFinite {
                method,
                time,
                component,
            };
        }
        SolverError::StepFailed {
            method,
            time,
            cause: e.to_string(),
        }
    }

    /// Steps `solver` to the end of the segment, writing outputs; returns the end state and
    /// adds the solver's counters to `stats`.
    fn drive<'a, Eqn, S>(
        &self,
        mut solver: S,
        out: &mut Output<'_>,
        stats: &mut SolverStats,
    ) -> Result<Vec<f64>, SolverError>
    where
        Eqn: OdeEquationsImplicit<T = f64, V = NalgebraVec<f64>, M = Mat> + 'a,
        S: OdeSolverMethod<'a, Eqn>,
    {
        let result = self.step_to_end(&mut solver, out);
        add_counters(stats, solver.get_statistics());
        result?;
        Ok(solver.state().y.inner().as_slice().to_vec())
    }

    fn step_to_end<'a, Eqn, S>(
        &self,
        solver: &mut S,
        out: &mut Output<'_>,
    ) -> Result<(), SolverError>
    where
        Eqn: OdeEquationsImplicit<T = f64, V = NalgebraVec<f64>, M = Mat> + 'a,
        S: OdeSolverMethod<'a, Eqn>,
    {
        // Outputs at the start time: t0, or a breakpoint where the state was just restarted.
        let t_start = solver.state().t;
        while out.next().is_some_and(|t| t <= t_start) {
            out.states
                .push(solver.state().y.inner().as_slice().to_vec());
        }
        let n_events = self.problem.event_count();
        let (mut g_prev, mut g_now) = (vec![0.0; n_events], vec![0.0; n_events]);
        if n_events > 0 {
            let y0 = solver.state().y.inner().as_slice().to_vec();
            if self.first && out.events.check_start(self.problem, t_start, &y0) {
                return Ok(());
            }
            self.problem.events(t_start, &y0, &mut g_prev);
        }
        let Some((t_end, last_segment)) = self.end else {
            return Ok(());
        };
        solver
            .set_stop_time(t_end)
            .map_err(|e| self.error(e, t_start))?;
        let mut buf = solver.state().y.clone();
        let mut t_prev = t_start;
        loop {
            let reason = solver.step().map_err(|e| self.error(e, solver.state().t))?;
            let t_now = solver.state().t;
            let last = match reason {
                OdeSolverStopReason::InternalTimestep => false,
                OdeSolverStopReason::TstopReached => true,
                OdeSolverStopReason::RootFound(t, _) => {
                    return Err(SolverError::StepFailed {
                        method: self.method,
                        time: t,
                        cause: "unexpected root found (no root function is defined)".into(),
                    })
                }
            };
            if n_events > 0 {
                self.problem
                    .events(t_now, solver.state().y.inner().as_slice(), &mut g_now);
                // Functions that crossed zero in this step, each located on the interpolant.
                let mut crossings: Vec<(f64, usize)> = Vec::new();
                for i in 0..n_events {
                    let crossed = g_prev[i] > 0.0 && (g_now[i] <= 0.0 || g_now[i].is_nan());
                    if crossed && out.events.armed(i) {
                        let mut g = vec![0.0; n_events];
                        let mut y = solver.state().y.clone();
                        let t_root = bisect_crossing(t_prev, t_now, |t| {
                            if solver.interpolate_inplace(t, &mut y).is_err() {
                                return f64::NAN;
                            }
                            self.problem.events(t, y.inner().as_slice(), &mut g);
                            g[i]
                        });
                        crossings.push((t_root, i));
                    }
                }
                crossings.sort_by(|a, b| a.0.total_cmp(&b.0));
                for (t_root, i) in crossings {
                    // Outputs up to the event first, so that a stop leaves them in order.
                    self.write_outputs(solver, out, &mut buf, t_root, t_now, t_end, last_segment)?;
                    if t_root < t_now {
                        solver
                            .interpolate_inplace(t_root, &mut buf)
                            .map_err(|e| self.error(e, t_now))?;
                    } else {
                        buf = solver.state().y.clone();
                    }
                    if out
                        .events
                        .record(self.problem, i, t_root, buf.inner().as_slice())
                    {
                        return Ok(());
                    }
                }
                std::mem::swap(&mut g_prev, &mut g_now);
            }
            t_prev = t_now;
            self.write_outputs(solver, out, &mut buf, t_now, t_now, t_end, last_segment)?;
            if last {
                return Ok(());
            }
        }
    }

    /// Writes the pending outputs at times `<= upto` (never past `t_now`, the solver's
    /// time; an output at `t_end` only in the last segment), interpolating inside the step.
    #[allow(clippy::too_many_arguments)]
    fn write_outputs<'a, Eqn, S>(
        &self,
        solver: &S,
        out: &mut Output<'_>,
        buf: &mut NalgebraVec<f64>,
        upto: f64,
        t_now: f64,
        t_end: f64,
        last_segment: bool,
    ) -> Result<(), SolverError>
    where
        Eqn: OdeEquationsImplicit<T = f64, V = NalgebraVec<f64>, M = Mat> + 'a,
        S: OdeSolverMethod<'a, Eqn>,
    {
        let pending = |t: f64| t <= upto && t <= t_now && (t < t_end || last_segment);
        while let Some(t) = out.next().filter(|&t| pending(t)) {
            if t >= t_now {
                out.states
                    .push(solver.state().y.inner().as_slice().to_vec());
            } else {
                solver
                    .interpolate_inplace(t, buf)
                    .map_err(|e| self.error(e, t_now))?;
                out.states.push(buf.inner().as_slice().to_vec());
            }
        }
        Ok(())
    }
}

/// `∂f/∂p` at the last `(t, y)`, if `valid` (diffsol assembles it from `f_p e_k`, one column
/// per parameter, all at the same `(t, y)`).
struct ParameterCache {
    valid: bool,
    t: f64,
    y: Vec<f64>,
    fp: DMatrix<f64>,
}

/// [`Evaluator`] with the parameter Jacobian of a [`DaeSensitivities`] problem.
struct SensEvaluator<'p, P: ?Sized> {
    ev: Evaluator<'p, P>,
    params: RefCell<ParameterCache>,
}

impl<P: DaeSensitivities + ?Sized> SensEvaluator<'_, P> {
    /// `out = f_p(t, y) v`, skipping the zero entries of `v`.
    fn fp_mul(&self, t: f64, y: &[f64], v: &[f64], out: &mut [f64]) {
        let mut c = self.params.borrow_mut();
        if !(c.valid && c.t == t && c.y.as_slice() == y) {
            let ParameterCache { fp, .. } = &mut *c;
            self.ev
                .problem
                .parameter_jacobian_on(self.ev.segment.get(), t, y, fp);
            c.t = t;
            c.y.copy_from_slice(y);
            c.valid = true;
        }
        out.fill(0.0);
        for (k, &vk) in v.iter().enumerate() {
            if vk != 0.0 {
                for (o, &a) in out.iter_mut().zip(c.fp.column(k).iter()) {
                    *o += a * vk;
                }
            }
        }
    }
}

/// States and sensitivities at the output times.
struct SensOutput<'a> {
    times: &'a [f64],
    states: Vec<Vec<f64>>,
    /// Per output time, one vector per parameter.
    sens: Vec<Vec<Vec<f64>>>,
}

/// The columns of a batched sensitivity vector (one lane per parameter).
fn lanes(s: &NalgebraVec<f64>) -> Vec<Vec<f64>> {
    s.inner()
        .column_iter()
        .map(|c| c.iter().copied().collect())
        .collect()
}

/// The states, the sensitivities (per output time, one vector per parameter) and the counters.
type SensitivityOutputs = (Vec<Vec<f64>>, Vec<Vec<Vec<f64>>>, SolverStats);

/// Integrates the states and the forward sensitivities over all segments of `plan` with
/// the diffsol method `plan.options.method`, from the sensitivities `s0` (one vector per
/// parameter) at t0; returns the states, the sensitivities at every output time and the
/// counters.
pub(crate) fn integrate_sensitivities<P: DaeSensitivities + ?Sized>(
    problem: &P,
    plan: &Plan<'_>,
    s0: &[Vec<f64>],
) -> Result<SensitivityOutputs, SolverError> {
    let n = plan.y0.len();
    let np = s0.len();
    let sev = SensEvaluator {
        ev: Evaluator::new(problem, n),
        params: RefCell::new(ParameterCache {
            valid: false,
            t: 0.0,
            y: vec![0.0; n],
            fp: DMatrix::zeros(n, np),
        }),
    };
    let mut out = SensOutput {
        times: &plan.output_times,
        states: Vec::with_capacity(plan.output_times.len()),
        sens: Vec::with_capacity(plan.output_times.len()),
    };
    let mut stats = SolverStats::default();
    let mut y = plan.y0.clone();
    let mut s = s0.to_vec();
    let mut t = plan.t0;
    let result = (|| {
        if plan.segment_ends.is_empty() {
            run_sens_segment(&sev, plan, t, &mut y, &mut s, None, &mut out, &mut stats)?;
        }
        for (k, &t_end) in plan.segment_ends.iter().enumerate() {
            let last = k + 1 == plan.segment_ends.len();
            run_sens_segment(
                &sev,
                plan,
                t,
                &mut y,
                &mut s,
                Some((t_end, last)),
                &mut out,
                &mut stats,
            )?;
            t = t_end;
        }
        Ok(())
    })();
    stats.rhs_evals = sev.ev.rhs_evals.get();
    stats.jacobian_evals = sev.ev.jac_evals.get();
    result?;
    if out.states.len() < plan.output_times.len() {
        return Err(SolverError::StepFailed {
            method: plan.options.method,
            time: t,
            cause: format!(
                "{} of {} outputs written",
                out.states.len(),
                plan.output_times.len()
            ),
        });
    }
    Ok((out.states, out.sens, stats))
}

/// [`run_segment`] with the sensitivities `s` carried along (no events).
#[allow(clippy::too_many_arguments)]
fn run_sens_segment<P: DaeSensitivities + ?Sized>(
    sev: &SensEvaluator<'_, P>,
    plan: &Plan<'_>,
    t0: f64,
    y: &mut Vec<f64>,
    s: &mut Vec<Vec<f64>>,
    end: Option<(f64, bool)>,
    out: &mut SensOutput<'_>,
    stats: &mut SolverStats,
) -> Result<(), SolverError> {
    let ev = &sev.ev;
    let method = plan.options.method;
    let n = y.len();
    let np = s.len();
    ev.begin_segment(t0, end);
    sev.params.borrow_mut().valid = false;
    let start: &[f64] = y;
    let start_sens: &[Vec<f64>] = s;
    let mass = &plan.mass;
    let ic_error = |e: DiffsolError| SolverError::InitialConditions {
        method,
        time: t0,
        cause: e.to_string(),
    };
    let mut problem = OdeBuilder::<Mat>::new()
        .t0(t0)
        .rtol(plan.options.rtol)
        .atol(plan.atol.clone())
        .sens_rtol(plan.options.rtol)
        .sens_atol(plan.atol.clone())
        .p(vec![0.0; np])
        .rhs_sens_implicit(
            |x: &[f64], _p: &[f64], t: f64, f: &mut [f64]| ev.rhs(t, x, f),
            |x: &[f64], _p: &[f64], t: f64, v: &[f64], f: &mut [f64]| ev.jac_mul(t, x, v, f),
            |x: &[f64], _p: &[f64], t: f64, v: &[f64], f: &mut [f64]| sev.fp_mul(t, x, v, f),
        )
        .mass(|v: &[f64], _p: &[f64], _t: f64, beta: f64, f: &mut [f64]| {
            mass_product(mass, v, beta, f)
        })
        .init_sens(
            |_p: &[f64], _t: f64, y0: &mut [f64]| y0.copy_from_slice(start),
            |_p: &[f64], _t: f64, v: &[f64], f: &mut [f64]| {
                f.fill(0.0);
                for (sk, &vk) in start_sens.iter().zip(v) {
                    if vk != 0.0 {
                        for (fi, &si) in f.iter_mut().zip(sk) {
                            *fi += vk * si;
                        }
                    }
                }
            },
            n,
        )
        .build()
        .map_err(|e| SolverError::InvalidOptions {
            reason: format!("diffsol rejected the sensitivity problem: {e}"),
        })?;
    problem.ode_options.max_number_timesteps = plan.max_steps.saturating_sub(stats.steps);
    let h0 = plan.options.initial_step;
    let seg = SegmentRun::new(ev, plan, t0, end);
    let (y_end, s_end) = solve_with_method!(
        method,
        problem,
        h0,
        ic_error,
        seg.drive_sens(out, stats),
        [
            bdf_state_sens,
            bdf_solver_sens,
            rk_state_sens_and_consistent,
            tr_bdf2_solver_sens,
            esdirk34_solver_sens
        ]
    );
    debug_assert_eq!(y_end.len(), n);
    *y = y_end;
    *s = s_end;
    Ok(())
}

impl<P: DaeProblem + ?Sized> SegmentRun<'_, P> {
    /// [`Self::drive`] for a solver with forward sensitivities: steps to the end of the
    /// segment, writing the states and sensitivities at the output times (interpolated inside
    /// a step, diffsol's own interpolant of both); returns the end state and sensitivities.
    fn drive_sens<'a, Eqn, S>(
        &self,
        mut solver: S,
        out: &mut SensOutput<'_>,
        stats: &mut SolverStats,
    ) -> Result<(Vec<f64>, Vec<Vec<f64>>), SolverError>
    where
        Eqn: OdeEquationsImplicit<T = f64, V = NalgebraVec<f64>, M = Mat> + 'a,
        S: OdeSolverMethod<'a, Eqn>,
    {
        let result = self.step_sens_to_end(&mut solver, out);
        add_counters(stats, solver.get_statistics());
        result?;
        let state = solver.state();
        Ok((state.y.inner().as_slice().to_vec(), lanes(state.s)))
    }

    fn step_sens_to_end<'a, Eqn, S>(
        &self,
        solver: &mut S,
        out: &mut SensOutput<'_>,
    ) -> Result<(), SolverError>
    where
        Eqn: OdeEquationsImplicit<T = f64, V = NalgebraVec<f64>, M = Mat> + 'a,
        S: OdeSolverMethod<'a, Eqn>,
    {
        let push_state = |solver: &S, out: &mut SensOutput<'_>| {
            let state = solver.state();
            out.states.push(state.y.inner().as_slice().to_vec());
            out.sens.push(lanes(state.s));
        };
        let t_start = solver.state().t;
        while out.states.len() < out.times.len() && out.times[out.states.len()] <= t_start {
            push_state(solver, out);
        }
        let Some((t_end, last_segment)) = self.end else {
            return Ok(());
        };
        solver
            .set_stop_time(t_end)
            .map_err(|e| self.error(e, t_start))?;
        let mut ybuf = solver.state().y.clone();
        let mut sbuf = solver.state().s.clone();
        loop {
            let reason = solver.step().map_err(|e| self.error(e, solver.state().t))?;
            let t_now = solver.state().t;
            let last = match reason {
                OdeSolverStopReason::InternalTimestep => false,
                OdeSolverStopReason::TstopReached => true,
                OdeSolverStopReason::RootFound(t, _) => {
                    return Err(SolverError::StepFailed {
                        method: self.method,
                        time: t,
                        cause: "unexpected root found (no root function is defined)".into(),
                    })
                }
            };
            while let Some(&t) = out.times.get(out.states.len()) {
                if !(t <= t_now && (t < t_end || last_segment)) {
                    break;
                }
                if t >= t_now {
                    push_state(solver, out);
                } else {
                    solver
                        .interpolate_inplace(t, &mut ybuf)
                        .and_then(|()| solver.interpolate_sens_inplace(t, &mut sbuf))
                        .map_err(|e| self.error(e, t_now))?;
                    out.states.push(ybuf.inner().as_slice().to_vec());
                    out.sens.push(lanes(&sbuf));
                }
            }
            if last {
                return Ok(());
            }
        }
    }
}
