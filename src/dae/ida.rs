//! SUNDIALS IDA (through sundials-sys, vendored SUNDIALS 7) on the residual form
//! `F(t, y, y') = M y' - f(t, y) = 0`.
//!
//! Dense matrix and dense LU; the analytic iteration matrix `dF/dy + cj dF/dy' = cj M - J`
//! is given through `IDASetJacFn`. `IDASetId` + `IDACalcIC(IDA_YA_YDP_INIT)` make the
//! algebraic components (and y') consistent at t0 and after every breakpoint restart
//! (`IDAReInit`). All SUNDIALS objects are owned by [`Ida`], which frees them on drop.

use std::any::Any;
use std::cell::{Cell, RefCell};
use std::ffi::{c_int, c_long, c_void};
use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};
use std::ptr;

use nalgebra::DMatrix;
use sundials_sys as sun;

use super::{BackendOutput, DaeProblem, Method, Plan, Segment, SolverError, SolverStats};

/// Data the C callbacks see through IDA's `user_data` pointer. Only shared references are
/// ever made to it; mutation goes through cells.
struct UserData<'p, P: ?Sized> {
    problem: &'p P,
    /// The segment being integrated, passed to [`DaeProblem::rhs_on`].
    segment: Cell<Segment>,
    mass: Vec<f64>,
    jac: RefCell<DMatrix<f64>>,
    rhs_evals: Cell<usize>,
    jac_evals: Cell<usize>,
    /// First non-finite rhs value: (time, component).
    non_finite: Cell<Option<(f64, usize)>>,
    /// A panic caught in a callback, re-raised once IDA has returned.
    panic: RefCell<Option<Box<dyn Any + Send>>>,
}

impl<P: DaeProblem + ?Sized> UserData<'_, P> {
    fn residual(&self, t: f64, y: &[f64], yp: &[f64], r: &mut [f64]) -> c_int {
        self.rhs_evals.set(self.rhs_evals.get() + 1);
        self.problem.rhs_on(self.segment.get(), t, y, r);
        if let Some(i) = r.iter().position(|v| !v.is_finite()) {
            if self.non_finite.get().is_none() {
                self.non_finite.set(Some((t, i)));
            }
            return 1; // recoverable: IDA retries with a smaller step
        }
        for ((ri, &m), &ypi) in r.iter_mut().zip(&self.mass).zip(yp) {
            *ri = m * ypi - *ri;
        }
        0
    }

    /// Writes `cj M - J(t, y)` column by column through `column(j)`.
    fn iteration_matrix(&self, t: f64, cj: f64, y: &[f64], column: impl Fn(usize) -> *mut f64) {
        self.jac_evals.set(self.jac_evals.get() + 1);
        let mut jac = self.jac.borrow_mut();
        self.problem.jacobian_on(self.segment.get(), t, y, &mut jac);
        let n = self.mass.len();
        for j in 0..n {
            // SAFETY: `column(j)` points at column j (n contiguous entries) of the n x n
            // dense SUNMatrix IDA passed to the Jacobian callback.
            let col = unsafe { std::slice::from_raw_parts_mut(column(j), n) };
            for (i, c) in col.iter_mut().enumerate() {
                *c = -jac[(i, j)];
            }
            col[j] += cj * self.mass[j];
        }
    }

    /// Runs a callback body, turning a panic into IDA's "unrecoverable" return value -1.
    fn guarded(&self, body: impl FnOnce() -> c_int) -> c_int {
        if self.panic.borrow().is_some() {
            return -1;
        }
        match catch_unwind(AssertUnwindSafe(body)) {
            Ok(flag) => flag,
            Err(payload) => {
                *self.panic.borrow_mut() = Some(payload);
                -1
            }
        }
    }
}

/// # Safety
/// `v` must be a live serial N_Vector of length `n` not otherwise borrowed mutably.
unsafe fn as_slice<'a>(v: sun::N_Vector, n: usize) -> &'a [f64] {
    // SAFETY: guaranteed by the caller.
    unsafe { std::slice::from_raw_parts(sun::N_VGetArrayPointer(v), n) }
}

/// # Safety
/// `v` must be a live serial N_Vector of length `n` not otherwise borrowed.
unsafe fn as_mut_slice<'a>(v: sun::N_Vector, n: usize) -> &'a mut [f64] {
    // SAFETY: guaranteed by the caller.
    unsafe { std::slice::from_raw_parts_mut(sun::N_VGetArrayPointer(v), n) }
}

/// IDA residual callback.
///
/// # Safety
/// Called by IDA only, with `user_data` the `UserData<P>` registered in [`integrate`] and
/// serial vectors of the problem size.
unsafe extern "C" fn residual<P: DaeProblem + ?Sized>(
    t: f64,
    yy: sun::N_Vector,
    yp: sun::N_Vector,
    rr: sun::N_Vector,
    user_data: *mut c_void,
) -> c_int {
    // SAFETY: see the function's contract; `rr` is distinct from `yy` and `yp`.
    unsafe {
        let ud = &*(user_data as *const UserData<P>);
        let n = ud.mass.len();
        let (y, ypv, r) = (as_slice(yy, n), as_slice(yp, n), as_mut_slice(rr, n));
        ud.guarded(|| ud.residual(t, y, ypv, r))
    }
}

/// IDA root-function callback: the problem's event functions.
///
/// # Safety
/// Called by IDA only, with `user_data` the `UserData<P>` registered in [`integrate`], a
/// serial `yy` of the problem size and `gout` of [`DaeProblem::event_count`] entries.
unsafe extern "C" fn roots<P: DaeProblem + ?Sized>(
    t: f64,
    yy: sun::N_Vector,
    _yp: sun::N_Vector,
    gout: *mut f64,
    user_data: *mut c_void,
) -> c_int {
    // SAFETY: see the function's contract.
    unsafe {
        let ud = &*(user_data as *const UserData<P>);
        let y = as_slice(yy, ud.mass.len());
        let g = std::slice::from_raw_parts_mut(gout, ud.problem.event_count());
        ud.guarded(|| {
            ud.problem.events(t, y, g);
            0
        })
    }
}

/// IDA dense Jacobian callback: `Jac = dF/dy + cj dF/dy' = cj M - J`.
///
/// # Safety
/// Called by IDA only, with `user_data` the `UserData<P>` registered in [`integrate`],
/// serial vectors of the problem size and an n x n dense `Jac`.
#[allow(clippy::too_many_arguments)]
unsafe extern "C" fn jacobian<P: DaeProblem + ?Sized>(
    t: f64,
    cj: f64,
    yy: sun::N_Vector,
    _yp: sun::N_Vector,
    _rr: sun::N_Vector,
    jac: sun::SUNMatrix,
    user_data: *mut c_void,
    _tmp1: sun::N_Vector,
    _tmp2: sun::N_Vector,
    _tmp3: sun::N_Vector,
) -> c_int {
    // SAFETY: see the function's contract.
    unsafe {
        let ud = &*(user_data as *const UserData<P>);
        let y = as_slice(yy, ud.mass.len());
        ud.guarded(|| {
            ud.iteration_matrix(t, cj, y, |j| {
                // j < n, the column count of the dense matrix (inside the unsafe block).
                sun::SUNDenseMatrix_Column(jac, j as sun::sunindextype)
            });
            0
        })
    }
}

/// Owner of the SUNDIALS objects; frees them (IDA memory first, context last) on drop.
struct Ida {
    ctx: sun::SUNContext,
    mem: *mut c_void,
    yy: sun::N_Vector,
    yp: sun::N_Vector,
    id: sun::N_Vector,
    atol: sun::N_Vector,
    matrix: sun::SUNMatrix,
    solver: sun::SUNLinearSolver,
}

impl Drop for Ida {
    fn drop(&mut self) {
        // SAFETY: every pointer is either null or was created by the matching SUNDIALS
        // constructor in `Ida::new` and is freed exactly once here, dependents first.
        unsafe {
            if !self.mem.is_null() {
                sun::IDAFree(&mut self.mem);
            }
            if !self.solver.is_null() {
                sun::SUNLinSolFree(self.solver);
            }
            if !self.matrix.is_null() {
                sun::SUNMatDestroy(self.matrix);
            }
            for v in [self.yy, self.yp, self.id, self.atol] {
                if !v.is_null() {
                    sun::N_VDestroy(v);
                }
            }
            if !self.ctx.is_null() {
                sun::SUNContext_Free(&mut self.ctx);
            }
        }
    }
}

/// A short name for an IDA return flag.
fn flag_name(flag: c_int) -> String {
    let name = match flag {
        sun::IDA_TOO_MUCH_WORK => "IDA_TOO_MUCH_WORK",
        sun::IDA_TOO_MUCH_ACC => "IDA_TOO_MUCH_ACC (tolerances too small)",
        sun::IDA_ERR_FAIL => "IDA_ERR_FAIL (repeated error test failures or minimum step)",
        sun::IDA_CONV_FAIL => "IDA_CONV_FAIL (repeated Newton convergence failures)",
        sun::IDA_LSETUP_FAIL => "IDA_LSETUP_FAIL (singular iteration matrix?)",
        sun::IDA_LSOLVE_FAIL => "IDA_LSOLVE_FAIL",
        sun::IDA_RES_FAIL => "IDA_RES_FAIL",
        sun::IDA_REP_RES_ERR => "IDA_REP_RES_ERR (repeated recoverable residual errors)",
        sun::IDA_FIRST_RES_FAIL => "IDA_FIRST_RES_FAIL",
        sun::IDA_LINESEARCH_FAIL => "IDA_LINESEARCH_FAIL",
        sun::IDA_NO_RECOVERY => "IDA_NO_RECOVERY",
        sun::IDA_ILL_INPUT => "IDA_ILL_INPUT",
        sun::IDA_MEM_FAIL => "IDA_MEM_FAIL",
        sun::IDA_BAD_EWT => "IDA_BAD_EWT (a weight became non-positive)",
        _ => "",
    };
    format!("IDA flag {flag} {name}").trim_end().to_string()
}

impl Ida {
    /// Creates the context, vectors, IDA memory and dense linear solver, and registers the
    /// callbacks and `ud`. `ud` must outlive the returned value.
    fn new<P: DaeProblem + ?Sized>(plan: &Plan<'_>, ud: &UserData<'_, P>) -> Result<Self, String> {
        let n = plan.y0.len();
        let len = n as sun::sunindextype;
        let mut ida = Ida {
            ctx: ptr::null_mut(),
            mem: ptr::null_mut(),
            yy: ptr::null_mut(),
            yp: ptr::null_mut(),
            id: ptr::null_mut(),
            atol: ptr::null_mut(),
            matrix: ptr::null_mut(),
            solver: ptr::null_mut(),
        };
        let check = |flag: c_int, what: &str| {
            if flag < 0 {
                Err(format!("{what} failed: {}", flag_name(flag)))
            } else {
                Ok(())
            }
        };
        // SAFETY: plain SUNDIALS construction calls; each result is checked for null/error
        // before use, and the vectors are serial of length n, filled through their data
        // pointers. `ud` outlives the IDA memory (caller's contract).
        unsafe {
            check(
                sun::SUNContext_Create(sun::comm_no_mpi(), &mut ida.ctx),
                "SUNContext_Create",
            )?;
            // We report errors ourselves; do not print them to stderr.
            check(
                sun::SUNContext_ClearErrHandlers(ida.ctx),
                "SUNContext_ClearErrHandlers",
            )?;
            for v in [&mut ida.yy, &mut ida.yp, &mut ida.id, &mut ida.atol] {
                *v = sun::N_VNew_Serial(len, ida.ctx);
                if v.is_null() {
                    return Err("N_VNew_Serial failed".into());
                }
            }
            as_mut_slice(ida.yy, n).copy_from_slice(&plan.y0);
            as_mut_slice(ida.id, n).copy_from_slice(&plan.mass);
            as_mut_slice(ida.atol, n).copy_from_slice(&plan.atol);
            initial_yp_guess(ud, plan.t0, as_slice(ida.yy, n), as_mut_slice(ida.yp, n));
            ida.mem = sun::IDACreate(ida.ctx);
            if ida.mem.is_null() {
                return Err("IDACreate failed".into());
            }
            check(
                sun::IDAInit(ida.mem, Some(residual::<P>), plan.t0, ida.yy, ida.yp),
                "IDAInit",
            )?;
            check(
                sun::IDASVtolerances(ida.mem, plan.options.rtol, ida.atol),
                "IDASVtolerances",
            )?;
            check(
                sun::IDASetUserData(ida.mem, ud as *const UserData<P> as *mut c_void),
                "IDASetUserData",
            )?;
            ida.matrix = sun::SUNDenseMatrix(len, len, ida.ctx);
            if ida.matrix.is_null() {
                return Err("SUNDenseMatrix failed".into());
            }
            ida.solver = sun::SUNLinSol_Dense(ida.yy, ida.matrix, ida.ctx);
            if ida.solver.is_null() {
                return Err("SUNLinSol_Dense failed".into());
            }
            check(
                sun::IDASetLinearSolver(ida.mem, ida.solver, ida.matrix),
                "IDASetLinearSolver",
            )?;
            check(
                sun::IDASetJacFn(ida.mem, Some(jacobian::<P>)),
                "IDASetJacFn",
            )?;
            check(sun::IDASetId(ida.mem, ida.id), "IDASetId")?;
            // Leave the algebraic components out of the local error test: they are fixed by
            // the differential ones (index 1), and testing them made IDA refactorise at nearly
            // every step on the fracture-reduction DAE (docs/choosing-a-solver.md).
            check(sun::IDASetSuppressAlg(ida.mem, 1), "IDASetSuppressAlg")?;
            if let Some(h) = plan.options.initial_step {
                check(sun::IDASetInitStep(ida.mem, h), "IDASetInitStep")?;
            }
        }
        Ok(ida)
    }

    /// Current internal time (s).
    fn current_time(&self, fallback: f64) -> f64 {
        let mut t = fallback;
        // SAFETY: `mem` is a live IDA memory; `t` is a valid out pointer.
        unsafe { sun::IDAGetCurrentTime(self.mem, &mut t) };
        t
    }

    /// Counters since the last (re)initialisation.
    fn counters(&self) -> SolverStats {
        let get = |f: unsafe extern "C" fn(*mut c_void, *mut c_long) -> c_int| {
            let mut v: c_long = 0;
            // SAFETY: `mem` is a live IDA memory; `v` is a valid out pointer.
            unsafe { f(self.mem, &mut v) };
            usize::try_from(v).unwrap_or(0)
        };
        SolverStats {
            steps: get(sun::IDAGetNumSteps),
            lu_factorizations: get(sun::IDAGetNumLinSolvSetups),
            error_test_failures: get(sun::IDAGetNumErrTestFails),
            nonlinear_failures: get(sun::IDAGetNumNonlinSolvConvFails),
            ..SolverStats::default()
        }
    }
}

/// y' guess: f_i for differential components (M y' = f with m_i = 1), 0 for algebraic.
fn initial_yp_guess<P: DaeProblem + ?Sized>(
    ud: &UserData<'_, P>,
    t: f64,
    y: &[f64],
    yp: &mut [f64],
) {
    ud.rhs_evals.set(ud.rhs_evals.get() + 1);
    ud.problem.rhs_on(ud.segment.get(), t, y, yp);
    for (v, &m) in yp.iter_mut().zip(&ud.mass) {
        *v = if m != 0.0 && v.is_finite() { *v } else { 0.0 };
    }
}

/// Runs IDA over all segments, filling `result` with the outputs, events and counters
/// reached (also when it fails).
pub(crate) fn integrate<P: DaeProblem + ?Sized>(
    problem: &P,
    plan: &Plan<'_>,
    result: &mut BackendOutput,
) -> Result<(), SolverError> {
    let method = Method::Ida;
    let n = plan.y0.len();
    let first_end = plan.segment_ends.first().copied().unwrap_or(plan.t0);
    let ud = UserData {
        problem,
        segment: Cell::new(Segment {
            start: plan.t0,
            end: first_end,
        }),
        mass: plan.mass.clone(),
        jac: RefCell::new(DMatrix::zeros(n, n)),
        rhs_evals: Cell::new(0),
        jac_evals: Cell::new(0),
        non_finite: Cell::new(None),
        panic: RefCell::new(None),
    };
    // Declared after `ud`, so dropped (freeing IDA) before it.
    let ida = Ida::new(plan, &ud).map_err(|cause| SolverError::InitialConditions {
        method,
        time: plan.t0,
        cause,
    })?;
    let reraise = || {
        if let Some(payload) = ud.panic.borrow_mut().take() {
            resume_unwind(payload);
        }
    };
    let BackendOutput {
        states,
        stats,
        events,
    } = result;
    let n_events = problem.event_count();
    let mut rootsfound: Vec<c_int> = vec![0; n_events];
    let mut t_start = plan.t0;
    let n_seg = plan.segment_ends.len();
    for k in 0..n_seg.max(1) {
        // With no segment (only output at t0) IDACalcIC still needs a direction and scale.
        let t_end = plan.segment_ends.get(k).copied().unwrap_or(plan.t0 + 1.0);
        ud.segment.set(Segment {
            start: t_start,
            end: plan.segment_ends.get(k).copied().unwrap_or(plan.t0),
        });
        let last = k + 1 >= n_seg;
        if k > 0 {
            stats.accumulate(&ida.counters());
            // SAFETY: live IDA memory and its own state vectors.
            let flag = unsafe { sun::IDAReInit(ida.mem, t_start, ida.yy, ida.yp) };
            if flag < 0 {
                return Err(SolverError::InitialConditions {
                    method,
                    time: t_start,
                    cause: format!("IDAReInit failed: {}", flag_name(flag)),
                });
            }
        }
        if n_events > 0 {
            // Only decreasing crossings (a margin going from > 0 to <= 0) are events.
            let mut directions: Vec<c_int> = vec![-1; n_events];
            // SAFETY: live IDA memory; `directions` has `n_events` entries, copied by IDA.
            let flag = unsafe {
                let f = sun::IDARootInit(ida.mem, n_events as c_int, Some(roots::<P>));
                if f >= 0 {
                    sun::IDASetRootDirection(ida.mem, directions.as_mut_ptr())
                } else {
                    f
                }
            };
            if flag < 0 {
                return Err(SolverError::InitialConditions {
                    method,
                    time: t_start,
                    cause: format!("IDARootInit failed: {}", flag_name(flag)),
                });
            }
        }
        ud.non_finite.set(None);
        // SAFETY: live IDA memory; then copies the consistent values into its vectors.
        let flag = unsafe {
            let f = sun::IDACalcIC(ida.mem, sun::IDA_YA_YDP_INIT, t_end);
            reraise();
            if f >= 0 {
                sun::IDAGetConsistentIC(ida.mem, ida.yy, ida.yp)
            } else {
                f
            }
        };
        if flag < 0 {
            return Err(match ud.non_finite.get() {
                Some((time, component)) => SolverError::NonFinite {
                    method,
                    time,
                    component,
                },
                None => SolverError::InitialConditions {
                    method,
                    time: t_start,
                    cause: format!("IDACalcIC failed: {}", flag_name(flag)),
                },
            });
        }
        // SAFETY: `yy` is live with length n and not borrowed elsewhere.
        let y_now = unsafe { as_slice(ida.yy, n) };
        while states.len() < plan.output_times.len() && plan.output_times[states.len()] <= t_start {
            states.push(y_now.to_vec());
        }
        if k == 0 && events.check_start(problem, t_start, y_now) {
            break;
        }
        if n_seg == 0 {
            break;
        }
        // SAFETY: live IDA memory.
        unsafe { sun::IDASetStopTime(ida.mem, t_end) };
        loop {
            let next = plan.output_times.get(states.len()).copied();
            let (tout, is_output) = match next {
                Some(t) if t < t_end || (last && t <= t_end) => (t, true),
                _ => (t_end, false),
            };
            let remaining = plan
                .max_steps
                .saturating_sub(stats.steps + ida.counters().steps);
            let time_now = ida.current_time(t_start);
            if remaining == 0 {
                stats.accumulate(&ida.counters());
                return Err(SolverError::TooManySteps {
                    method,
                    time: time_now,
                    max_steps: plan.max_steps,
                });
            }
            let mut tret = time_now;
            // SAFETY: live IDA memory and its own state vectors; `tret` is a valid out
            // pointer. The step cap applies to this call only, so it is set to what is left.
            let flag = unsafe {
                sun::IDASetMaxNumSteps(ida.mem, c_long::try_from(remaining).unwrap_or(c_long::MAX));
                sun::IDASolve(ida.mem, tout, &mut tret, ida.yy, ida.yp, sun::IDA_NORMAL)
            };
            reraise();
            if flag < 0 {
                // The failing segment's work counts too.
                stats.accumulate(&ida.counters());
                let time = ida.current_time(tret);
                // A non-finite rhs makes IDA shrink the step until it gives up, possibly
                // by running out of steps: report the cause.
                return Err(if let Some((time, component)) = ud.non_finite.get() {
                    SolverError::NonFinite {
                        method,
                        time,
                        component,
                    }
                } else if flag == sun::IDA_TOO_MUCH_WORK {
                    SolverError::TooManySteps {
                        method,
                        time,
                        max_steps: plan.max_steps,
                    }
                } else {
                    SolverError::StepFailed {
                        method,
                        time,
                        cause: flag_name(flag),
                    }
                });
            }
            if flag == sun::IDA_ROOT_RETURN {
                // SAFETY: live IDA memory; `rootsfound` has `n_events` entries; `yy` is
                // y(tret), interpolated by IDA.
                let y_root = unsafe {
                    sun::IDAGetRootInfo(ida.mem, rootsfound.as_mut_ptr());
                    as_slice(ida.yy, n)
                };
                let mut stop = false;
                for (i, &r) in rootsfound.iter().enumerate() {
                    if r != 0 {
                        stop = events.record(problem, i, tret, y_root);
                    }
                }
                if stop {
                    break;
                }
                continue;
            }
            if is_output {
                // SAFETY: `yy` is live with length n.
                states.push(unsafe { as_slice(ida.yy, n) }.to_vec());
            }
            if tout >= t_end {
                break;
            }
        }
        if events.stopped {
            break;
        }
        t_start = t_end;
    }
    stats.accumulate(&ida.counters());
    drop(ida);
    stats.rhs_evals = ud.rhs_evals.get();
    stats.jacobian_evals = ud.jac_evals.get();
    Ok(())
}
