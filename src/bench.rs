//! Solver-comparison benchmarks: work-precision diagrams, stiffness estimates and cost growth
//! (`reductio bench`).
//!
//! # Work precision
//!
//! For each method and each relative tolerance `rtol` (absolute tolerance
//! `atol = rtol * atol_ratio`, the ratio taken from the experiment's `forward.solver`, 1e-2 by
//! default), the forward DAE of the experiment is solved `repeats` times; the row records the
//! median wall time of [`crate::dae::solve`] (the solve only, not the set-up or the
//! post-processing) and the work counters of the last run.
//!
//! **Error metric.** At every output sample the algebraic unknowns are re-solved from the
//! solver's differential state (as [`crate::runner::run_forward`] does), then
//!
//! ```text
//!   leg_force_error = max_samples max_legs |F - F_ref| / max_samples max_legs |F_ref|
//!   pose_error_mm   = max_samples |c - c_ref| (mm, A's origin in B)
//! ```
//!
//! **Reference.** Two reference solutions are computed at `reference_rtol` (1e-11 by default,
//! at least 10x tighter than the tightest measured tolerance): BDF and ESDIRK34 (two different
//! method families of diffsol). Every method is measured against the reference of a *different*
//! method: BDF against ESDIRK34, all the others against BDF. The distance between the two
//! references is reported; when it is larger than an error the diagram claims to resolve, the
//! diagram is flagged as unresolved ([`WorkPrecision::references_agree`]) and the command fails.
//!
//! # Stiffness
//!
//! [`stiffness`] linearises the DAE at t = 0: for `y_d' = f(y_d, y_a)`, `0 = g(y_d, y_a)` the
//! underlying ODE has the Jacobian `f_d - f_a g_a⁻¹ g_d`, whose eigenvalues give the time scales.
//! The stiffness ratio reported is `max|λ| · T` with T the path duration (the number of fastest
//! time constants in the run), and `max|λ| / min|λ|` over the eigenvalues with `|λ| > 1e-6 max|λ|`.
//!
//! # Cost growth
//!
//! [`synthetic_experiment`] replicates the experiment's muscles `k` times (load points perturbed
//! by up to ±2 mm, forces divided by `k`, so the total muscle load stays the same) and repeats
//! the path out and back (`factor` times as long); [`cost_growth`] times one solve per size.

use crate::config::experiment::Experiment;
use crate::dae::{self, DaeProblem, Method, SolverOptions, SolverStats};
use crate::error::Error;
use crate::forward::ForwardProblem;
use crate::path::{Action, Motion, PlannedPath};
use crate::plots::{line_chart, ChartSpec, Markers, Panel, Scale, Series};
use crate::system::decode;
use nalgebra::{DMatrix, Unit, Vector3};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Options of a work-precision run.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchOptions {
    /// Relative tolerances to measure.
    pub tolerances: Vec<f64>,
    /// Runs per (method, tolerance); the median wall time is reported.
    pub repeats: usize,
    /// Methods to measure (unavailable ones are skipped with a note).
    pub methods: Vec<Method>,
    /// Relative tolerance of the two references; `None`: min(1e-11, tightest / 10).
    pub reference_rtol: Option<f64>,
}

impl BenchOptions {
    /// Refuse options no study can use: zero repeats, a tolerance or reference tolerance that
    /// is not finite and in (0, 1).
    ///
    /// # Errors
    /// [`Error::Usage`] naming the option.
    pub fn validate(&self) -> Result<(), Error> {
        let in_unit = |t: f64| t.is_finite() && t > 0.0 && t < 1.0;
        if self.repeats == 0 {
            return Err(Error::Usage("--repeats must be at least 1".into()));
        }
        if let Some(t) = self.tolerances.iter().find(|t| !in_unit(**t)) {
            return Err(Error::Usage(format!(
                "--tolerances: {t} is not a relative tolerance in (0, 1)"
            )));
        }
        if let Some(t) = self.reference_rtol.filter(|t| !in_unit(*t)) {
            return Err(Error::Usage(format!(
                "--reference-rtol: {t} is not a relative tolerance in (0, 1)"
            )));
        }
        Ok(())
    }
}

impl Default for BenchOptions {
    /// 1e-3 .. 1e-10 in decades, 3 repeats, every method.
    fn default() -> Self {
        Self {
            tolerances: (3..=10).map(|k| 10f64.powi(-k)).collect(),
            repeats: 3,
            methods: Method::ALL.to_vec(),
            reference_rtol: None,
        }
    }
}

/// The trajectory quantities the error metric compares, at the experiment's output samples.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Leg forces (N) per sample, one entry per actuator.
    pub leg_forces: Vec<Vec<f64>>,
    /// Position of A's origin in B (m) per sample.
    pub positions: Vec<Vector3<f64>>,
}

impl Trajectory {
    /// `(leg force error relative to the reference's max leg force, position error in mm)`,
    /// both maxima over the samples (see the module documentation). Infinite when the
    /// trajectories have different lengths.
    pub fn error_against(&self, reference: &Trajectory) -> (f64, f64) {
        if self.leg_forces.len() != reference.leg_forces.len() {
            return (f64::INFINITY, f64::INFINITY);
        }
        let scale = reference
            .leg_forces
            .iter()
            .flatten()
            .fold(0.0_f64, |m, f| m.max(f.abs()));
        let force = self
            .leg_forces
            .iter()
            .zip(&reference.leg_forces)
            .flat_map(|(a, b)| a.iter().zip(b))
            .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
        let pose = self
            .positions
            .iter()
            .zip(&reference.positions)
            .fold(0.0_f64, |m, (a, b)| m.max((a - b).norm()));
        (if scale > 0.0 { force / scale } else { force }, pose * 1e3)
    }
}

/// One solve of `problem` with `options`; the trajectory at the samples (consistent left limits
/// applied, see [`ForwardSolution::samples`](crate::forward::ForwardSolution::samples)) and the
/// solver's statistics.
///
/// # Errors
/// The solver's failure.
pub fn simulate(
    problem: &ForwardProblem,
    options: &SolverOptions,
) -> Result<(Trajectory, SolverStats), Error> {
    let solution = problem.solve(options)?;
    let mut traj = Trajectory {
        leg_forces: Vec::with_capacity(problem.samples.len()),
        positions: Vec::with_capacity(problem.samples.len()),
    };
    for (_, y) in solution.samples() {
        let state = decode(&y);
        traj.leg_forces.push(state.leg_forces.as_slice().to_vec());
        traj.positions.push(state.pose.position);
    }
    Ok((traj, solution.stats().clone()))
}

/// Time scales of the DAE linearised at t = 0 (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stiffness {
    /// Largest |λ| (1/s) of the underlying ODE's Jacobian.
    pub max_abs_eigenvalue: f64,
    /// Smallest |λ| (1/s) above 1e-6 max|λ| (zero modes, e.g. the quaternion norm, left out).
    pub min_abs_eigenvalue: f64,
    /// Path duration T (s).
    pub duration_s: f64,
    /// `max|λ| · T`: fastest time constants per run.
    pub stiffness_index: f64,
    /// `max|λ| / min|λ|`.
    pub eigenvalue_ratio: f64,
}

/// Linearise `problem` at its initial state and estimate its stiffness.
pub fn stiffness<P: DaeProblem + ?Sized>(problem: &P, duration_s: f64) -> Stiffness {
    let n = problem.size();
    let t0 = problem.initial_time();
    let y0 = problem.initial_state();
    let mut jac = DMatrix::zeros(n, n);
    problem.jacobian(t0, &y0, &mut jac);
    let diff: Vec<usize> = (0..n).filter(|&i| problem.is_differential()[i]).collect();
    let alg: Vec<usize> = (0..n).filter(|&i| !problem.is_differential()[i]).collect();
    let sub = |rows: &[usize], cols: &[usize]| {
        DMatrix::from_fn(rows.len(), cols.len(), |i, j| jac[(rows[i], cols[j])])
    };
    let f_d = sub(&diff, &diff);
    let ode = if alg.is_empty() {
        f_d
    } else {
        let (f_a, g_d, g_a) = (sub(&diff, &alg), sub(&alg, &diff), sub(&alg, &alg));
        match g_a.lu().solve(&g_d) {
            Some(x) => f_d - f_a * x,
            None => f_d,
        }
    };
    // Schur iteration with a bound (nalgebra's `complex_eigenvalues` iterates without one and
    // does not return on the defective zero modes of this Jacobian).
    let eigenvalues = match ode.clone().try_schur(1e-12, 100_000) {
        Some(schur) => schur.complex_eigenvalues(),
        None => match ode.try_schur(1e-8, 100_000) {
            Some(schur) => schur.complex_eigenvalues(),
            None => nalgebra::DVector::from_element(1, nalgebra::Complex::new(f64::NAN, 0.0)),
        },
    };
    let mags: Vec<f64> = eigenvalues
        .iter()
        .map(|l| l.norm())
        .filter(|m| m.is_finite())
        .collect();
    let max = mags.iter().fold(0.0_f64, |m, &v| m.max(v));
    let min = mags
        .iter()
        .filter(|&&v| v > 1e-6 * max)
        .fold(f64::INFINITY, |m, &v| m.min(v));
    Stiffness {
        max_abs_eigenvalue: max,
        min_abs_eigenvalue: min,
        duration_s,
        stiffness_index: max * duration_s,
        eigenvalue_ratio: if min.is_finite() { max / min } else { f64::NAN },
    }
}

/// One row of `work-precision.csv`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WorkPrecisionRow {
    /// Experiment name.
    pub problem: String,
    /// Method.
    pub method: String,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Runs timed.
    pub repeats: usize,
    /// Median wall time of the solve (s).
    pub median_wall_s: f64,
    /// Fastest run (s).
    pub min_wall_s: f64,
    /// Accepted steps.
    pub steps: usize,
    /// Right-hand-side (residual) evaluations.
    pub rhs_evals: usize,
    /// Jacobian evaluations.
    pub jacobian_evals: usize,
    /// LU factorisations.
    pub lu_factorizations: usize,
    /// Error-test failures.
    pub error_test_failures: usize,
    /// Newton failures.
    pub nonlinear_failures: usize,
    /// Max leg force error relative to the max leg force.
    pub leg_force_error: f64,
    /// Max position error (mm).
    pub pose_error_mm: f64,
    /// The reference it is measured against (`method@rtol`).
    pub reference: String,
    /// `ok`, or the solver's error.
    pub status: String,
}

/// The result of [`work_precision`].
#[derive(Debug, Clone)]
pub struct WorkPrecision {
    /// Experiment name.
    pub problem: String,
    /// Stiffness at t = 0.
    pub stiffness: Stiffness,
    /// Reference tolerance.
    pub reference_rtol: f64,
    /// Leg force distance between the two references (relative, as the error metric).
    pub reference_distance: f64,
    /// Position distance between the two references (mm).
    pub reference_distance_mm: f64,
    /// Wall time of the BDF and ESDIRK34 references (s).
    pub reference_wall_s: [f64; 2],
    /// The measured rows.
    pub rows: Vec<WorkPrecisionRow>,
    /// Methods skipped (not compiled in).
    pub skipped: Vec<Method>,
}

impl WorkPrecision {
    /// The smallest leg force error among the successful rows.
    pub fn smallest_error(&self) -> f64 {
        self.rows
            .iter()
            .filter(|r| r.status == "ok")
            .fold(f64::INFINITY, |m, r| m.min(r.leg_force_error))
    }

    /// Whether the references agree better than every error measured (the diagram resolves
    /// all its points).
    pub fn references_agree(&self) -> bool {
        self.reference_distance <= self.smallest_error()
    }

    /// Human-readable summary: stiffness, references, one line per row.
    pub fn text(&self) -> String {
        let mut t = String::new();
        let s = &self.stiffness;
        let _ = writeln!(
            t,
            "{}: stiffness at t = 0: max|λ| = {:.3e} 1/s, min|λ| = {:.3e} 1/s, ratio {:.2e}; \
             max|λ|·T = {:.2e} (T = {:.2} s)",
            self.problem,
            s.max_abs_eigenvalue,
            s.min_abs_eigenvalue,
            s.eigenvalue_ratio,
            s.stiffness_index,
            s.duration_s
        );
        let _ = writeln!(
            t,
            "  references bdf@{r:e} vs esdirk34@{r:e} ({:.3} s, {:.3} s): leg force distance \
             {:.2e}, position {:.2e} mm; smallest measured error {:.2e}: {}",
            self.reference_wall_s[0],
            self.reference_wall_s[1],
            self.reference_distance,
            self.reference_distance_mm,
            self.smallest_error(),
            if self.references_agree() {
                "references agree"
            } else {
                "REFERENCES DISAGREE by more than a measured error"
            },
            r = self.reference_rtol,
        );
        for m in &self.skipped {
            let _ = writeln!(t, "  {m}: skipped (not in this build)");
        }
        let _ = writeln!(
            t,
            "  {:<9} {:>7} {:>10} {:>7} {:>7} {:>6} {:>6} {:>10} {:>10}",
            "method", "rtol", "median ms", "steps", "rhs", "jac", "LU", "F err", "pos mm"
        );
        for r in &self.rows {
            if r.status == "ok" {
                let _ = writeln!(
                    t,
                    "  {:<9} {:>7.0e} {:>10.3} {:>7} {:>7} {:>6} {:>6} {:>10.2e} {:>10.2e}",
                    r.method,
                    r.rtol,
                    r.median_wall_s * 1e3,
                    r.steps,
                    r.rhs_evals,
                    r.jacobian_evals,
                    r.lu_factorizations,
                    r.leg_force_error,
                    r.pose_error_mm
                );
            } else {
                let _ = writeln!(t, "  {:<9} {:>7.0e} FAILED: {}", r.method, r.rtol, r.status);
            }
        }
        t
    }
}

/// Median of a non-empty slice (the mean of the middle two for even lengths).
pub fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    match n {
        0 => f64::NAN,
        _ if n % 2 == 1 => v[n / 2],
        _ => 0.5 * (v[n / 2 - 1] + v[n / 2]),
    }
}

/// Runs the work-precision study of a forward experiment. `progress(done, total)` is called
/// after every solve.
///
/// # Errors
/// A non-forward experiment, invalid options, or a failing reference solve. Failures of a
/// measured method at one tolerance are recorded in its row, not returned.
pub fn work_precision(
    exp: &Experiment,
    opts: &BenchOptions,
    mut progress: impl FnMut(usize, usize),
) -> Result<WorkPrecision, Error> {
    if opts.tolerances.is_empty() {
        return Err(Error::Usage(
            "bench needs at least one tolerance (--tolerances)".into(),
        ));
    }
    opts.validate()?;
    let prepared = ForwardProblem::from_experiment(exp)?;
    let path = &exp.path;
    let tightest = opts.tolerances.iter().fold(f64::INFINITY, |m, &t| m.min(t));
    let reference_rtol = opts.reference_rtol.unwrap_or((tightest / 10.0).min(1e-11));
    let (available, skipped): (Vec<Method>, Vec<Method>) =
        opts.methods.iter().partition(|m| m.is_available());
    let total = 2 + available.len() * opts.tolerances.len() * opts.repeats;
    let mut done = 0;
    progress(done, total);

    let mut reference = |method: Method| -> Result<(Trajectory, f64), Error> {
        let (traj, stats) = simulate(&prepared, &prepared.options(method, reference_rtol))?;
        done += 1;
        progress(done, total);
        Ok((traj, stats.wall_time_s))
    };
    let (ref_bdf, bdf_s) = reference(Method::Bdf)?;
    let (ref_esdirk, esdirk_s) = reference(Method::Esdirk34)?;
    let (reference_distance, reference_distance_mm) = ref_bdf.error_against(&ref_esdirk);

    let mut rows = Vec::new();
    for &method in &available {
        let (reference, reference_name) = if method == Method::Bdf {
            (&ref_esdirk, Method::Esdirk34)
        } else {
            (&ref_bdf, Method::Bdf)
        };
        for &rtol in &opts.tolerances {
            let options = prepared.options(method, rtol);
            let mut times = Vec::with_capacity(opts.repeats);
            let mut last = None;
            let mut status = "ok".to_string();
            for _ in 0..opts.repeats {
                match simulate(&prepared, &options) {
                    Ok((traj, stats)) => {
                        times.push(stats.wall_time_s);
                        last = Some((traj, stats));
                    }
                    Err(e) => {
                        status = e.to_string();
                        last = None;
                    }
                }
                done += 1;
                progress(done, total);
                if last.is_none() {
                    done += opts.repeats - times.len() - 1;
                    break;
                }
            }
            let (err, pos, stats) = match &last {
                Some((traj, stats)) => {
                    let (e, p) = traj.error_against(reference);
                    (e, p, stats.clone())
                }
                None => (f64::NAN, f64::NAN, SolverStats::default()),
            };
            rows.push(WorkPrecisionRow {
                problem: exp.name.clone(),
                method: method.to_string(),
                rtol,
                atol: options.atol,
                repeats: times.len(),
                median_wall_s: median(&times),
                min_wall_s: times.iter().fold(f64::NAN, |m, &v| v.min(m)),
                steps: stats.steps,
                rhs_evals: stats.rhs_evals,
                jacobian_evals: stats.jacobian_evals,
                lu_factorizations: stats.lu_factorizations,
                error_test_failures: stats.error_test_failures,
                nonlinear_failures: stats.nonlinear_failures,
                leg_force_error: err,
                pose_error_mm: pos,
                reference: format!("{reference_name}@{reference_rtol:e}"),
                status,
            });
        }
    }
    let system = prepared.system();
    Ok(WorkPrecision {
        problem: exp.name.clone(),
        stiffness: stiffness(&system, path.duration()),
        reference_rtol,
        reference_distance,
        reference_distance_mm,
        reference_wall_s: [bdf_s, esdirk_s],
        rows,
        skipped,
    })
}

/// Serialises rows as CSV (header from the row type's field names).
///
/// # Errors
/// A serialisation failure.
pub fn to_csv<T: Serialize>(rows: &[T]) -> Result<Vec<u8>, Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).map_err(|e| Error::output("csv", e))?;
    }
    w.into_inner().map_err(|e| Error::output("csv", e))
}

/// Writes `work-precision.csv`, `work-precision.svg/png` and `work-precision.txt` into `out`.
///
/// # Errors
/// I/O or plotting failures.
pub fn write_work_precision(wp: &WorkPrecision, out: &Path) -> Result<Vec<PathBuf>, Error> {
    crate::output::ensure_dir(out)?;
    let csv_path = out.join("work-precision.csv");
    crate::output::write_atomic(&csv_path, &to_csv(&wp.rows)?)?;
    let txt_path = out.join("work-precision.txt");
    crate::output::write_atomic(&txt_path, wp.text().as_bytes())?;
    let mut files = vec![csv_path, txt_path];
    let mut methods: Vec<&str> = wp.rows.iter().map(|r| r.method.as_str()).collect();
    methods.dedup();
    let series = |y: fn(&WorkPrecisionRow) -> f64| -> Vec<Series> {
        methods
            .iter()
            .map(|m| {
                let ok: Vec<&WorkPrecisionRow> = wp
                    .rows
                    .iter()
                    .filter(|r| r.method == *m && r.status == "ok")
                    .filter(|r| y(r) > 0.0 && r.median_wall_s > 0.0)
                    .collect();
                Series::new(
                    *m,
                    ok.iter().map(|r| r.median_wall_s).collect(),
                    ok.iter().map(|r| y(r)).collect(),
                )
            })
            .collect()
    };
    let panel = |title: &str, y_label: &str, s: Vec<Series>| Panel {
        x_scale: Scale::Log,
        y_scale: Scale::Log,
        ..Panel::new(title, "median wall time of the solve (s)", y_label, s)
    };
    let spec = ChartSpec {
        title: format!(
            "Work precision: {} (max|λ|·T = {:.1e}; references agree to {:.1e})",
            wp.problem, wp.stiffness.stiffness_index, wp.reference_distance
        ),
        panels: vec![
            panel(
                "leg force error",
                "max |F - F_ref| / max |F_ref|",
                series(|r| r.leg_force_error),
            ),
            panel(
                "position error",
                "max |c - c_ref| (mm)",
                series(|r| r.pose_error_mm),
            ),
        ],
        columns: 2,
        width: 1600,
        height: 700,
        markers: Markers::All,
    };
    files.extend(line_chart(&spec, &out.join("work-precision"))?);
    Ok(files)
}

/// The experiment with its muscles replicated to `muscles` muscles and its path made `factor`
/// times as long.
///
/// Muscle `j` is a copy of muscle `j mod n` (n the experiment's muscle count) with both load
/// points moved by a deterministic offset of up to ±2 mm per coordinate (none for the first
/// copy) and every force scaled by `n / muscles`, so the total load stays close to the
/// original. The path is the original actions followed by their inverses (reverse order,
/// opposite direction), `factor / 2` times out and back, plus one more pass out for odd factors.
pub fn synthetic_experiment(exp: &Experiment, muscles: usize, factor: usize) -> Experiment {
    let mut out = exp.clone();
    let base = &exp.model.muscles;
    if !base.is_empty() && muscles > 0 {
        let scale = base.len() as f64 / muscles as f64;
        out.model.muscles = (0..muscles)
            .map(|j| {
                let mut m = base[j % base.len()].clone();
                let copy = j / base.len();
                if copy > 0 {
                    m.name = format!("{}-{copy}", m.name);
                    for (c, (p, d)) in m
                        .proximal_in_b_m
                        .iter_mut()
                        .zip(m.distal_in_a_m.iter_mut())
                        .enumerate()
                    {
                        *p += 2e-3 * perturbation(j, c);
                        *d += 2e-3 * perturbation(j, c + 3);
                    }
                    // A wrapped path moves fragment by fragment with the same offsets.
                    if let Some(w) = &mut m.wrapped_path {
                        w.shift_fragments(
                            std::array::from_fn(|c| 2e-3 * perturbation(j, c)),
                            std::array::from_fn(|c| 2e-3 * perturbation(j, c + 3)),
                        );
                    }
                }
                m.parameters.max_isometric_force_n *= scale;
                m
            })
            .collect();
    }
    let forward: Vec<Action> = exp.path.actions.clone();
    let back: Vec<Action> = forward
        .iter()
        .rev()
        .map(|a| {
            let mut a = a.clone();
            a.motion = match a.motion {
                Motion::Translate(axis) => {
                    Motion::Translate(Unit::new_unchecked(-axis.into_inner()))
                }
                Motion::Rotate(axis) => Motion::Rotate(Unit::new_unchecked(-axis.into_inner())),
                Motion::Move {
                    translation,
                    rotation,
                } => Motion::Move {
                    translation: -translation,
                    rotation: -rotation,
                },
            };
            a.label = format!("undo: {}", a.label);
            a
        })
        .collect();
    let mut actions = Vec::new();
    for k in 0..factor.max(1) {
        actions.extend(if k % 2 == 0 { &forward } else { &back }.iter().cloned());
    }
    out.path = PlannedPath::new(exp.path.start, exp.path.pivot, actions);
    out.checkpoints.clear();
    out.checks.clear();
    out
}

/// A deterministic pseudo-random number in [-1, 1] for muscle `j`, coordinate `c`.
fn perturbation(j: usize, c: usize) -> f64 {
    let mut x = (j as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (c as u64).wrapping_add(1);
    x ^= x >> 31;
    x = x.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x ^= x >> 29;
    (x % 2_000_001) as f64 / 1_000_000.0 - 1.0
}

/// One row of `cost-growth.csv`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CostRow {
    /// Experiment name.
    pub problem: String,
    /// Method.
    pub method: String,
    /// Muscles.
    pub muscles: usize,
    /// Path length factor.
    pub path_factor: usize,
    /// DAE unknowns.
    pub unknowns: usize,
    /// Path duration (s).
    pub duration_s: f64,
    /// Relative tolerance.
    pub rtol: f64,
    /// Median wall time (s).
    pub median_wall_s: f64,
    /// Accepted steps.
    pub steps: usize,
    /// Residual evaluations.
    pub rhs_evals: usize,
    /// Jacobian evaluations.
    pub jacobian_evals: usize,
    /// LU factorisations.
    pub lu_factorizations: usize,
    /// Median time of one residual evaluation at t = 0 (s).
    pub residual_s: f64,
    /// Median time of one Jacobian evaluation at t = 0 (s).
    pub jacobian_s: f64,
    /// `ok` or the solver's error.
    pub status: String,
}

/// Median time (s) of `f` over `n` calls, each call timed in a batch of `batch`.
fn time_it(n: usize, batch: usize, mut f: impl FnMut()) -> f64 {
    let samples: Vec<f64> = (0..n)
        .map(|_| {
            let start = std::time::Instant::now();
            for _ in 0..batch {
                f();
            }
            start.elapsed().as_secs_f64() / batch as f64
        })
        .collect();
    median(&samples)
}

/// Times one solve per (muscle count, path factor, method) at `rtol`, `repeats` times.
/// `progress(done, total)` is called after every size and method.
///
/// # Errors
/// A non-forward experiment. Solver failures are recorded in the rows.
pub fn cost_growth(
    exp: &Experiment,
    muscle_counts: &[usize],
    factors: &[usize],
    methods: &[Method],
    rtol: f64,
    repeats: usize,
    mut progress: impl FnMut(usize, usize),
) -> Result<Vec<CostRow>, Error> {
    let methods: Vec<Method> = methods
        .iter()
        .copied()
        .filter(|m| m.is_available())
        .collect();
    let total = muscle_counts.len() * factors.len() * methods.len();
    let mut done = 0;
    let mut rows = Vec::new();
    for &n in muscle_counts {
        for &factor in factors {
            let synthetic = synthetic_experiment(exp, n, factor);
            let prepared = ForwardProblem::from_experiment(&synthetic)?;
            let system = prepared.system();
            let y0 = system.initial_state();
            let size = system.size();
            let mut f = vec![0.0; size];
            let mut jac = DMatrix::zeros(size, size);
            let residual_s = time_it(5, 200, || system.rhs(0.0, &y0, &mut f));
            let jacobian_s = time_it(5, 10, || system.jacobian(0.0, &y0, &mut jac));
            for &method in &methods {
                let options = prepared.options(method, rtol);
                let mut times = Vec::new();
                let mut stats = SolverStats::default();
                let mut status = "ok".to_string();
                for _ in 0..repeats.max(1) {
                    match dae::solve(&system, &options, &prepared.times) {
                        Ok(sol) => {
                            times.push(sol.stats.wall_time_s);
                            stats = sol.stats;
                        }
                        Err(e) => {
                            status = e.to_string();
                            break;
                        }
                    }
                }
                rows.push(CostRow {
                    problem: exp.name.clone(),
                    method: method.to_string(),
                    muscles: n,
                    path_factor: factor,
                    unknowns: size,
                    duration_s: synthetic.path.duration(),
                    rtol,
                    median_wall_s: median(&times),
                    steps: stats.steps,
                    rhs_evals: stats.rhs_evals,
                    jacobian_evals: stats.jacobian_evals,
                    lu_factorizations: stats.lu_factorizations,
                    residual_s,
                    jacobian_s,
                    status,
                });
                done += 1;
                progress(done, total);
            }
        }
    }
    Ok(rows)
}

/// Writes `cost-growth.csv` and `cost-growth.svg/png` (time against muscles, one series per
/// method and path factor; and time against path factor) into `out`.
///
/// # Errors
/// I/O or plotting failures.
pub fn write_cost_growth(rows: &[CostRow], out: &Path) -> Result<Vec<PathBuf>, Error> {
    crate::output::ensure_dir(out)?;
    let csv_path = out.join("cost-growth.csv");
    crate::output::write_atomic(&csv_path, &to_csv(rows)?)?;
    let mut files = vec![csv_path];
    let ok: Vec<&CostRow> = rows
        .iter()
        .filter(|r| r.status == "ok" && r.median_wall_s > 0.0)
        .collect();
    let mut methods: Vec<&str> = ok.iter().map(|r| r.method.as_str()).collect();
    methods.sort_unstable();
    methods.dedup();
    let mut factors: Vec<usize> = ok.iter().map(|r| r.path_factor).collect();
    factors.sort_unstable();
    factors.dedup();
    let mut counts: Vec<usize> = ok.iter().map(|r| r.muscles).collect();
    counts.sort_unstable();
    counts.dedup();
    let mut by_muscles = Vec::new();
    for m in &methods {
        for &f in &factors {
            let pts: Vec<&&CostRow> = ok
                .iter()
                .filter(|r| r.method == *m && r.path_factor == f)
                .collect();
            by_muscles.push(Series::new(
                format!("{m}, path x{f}"),
                pts.iter().map(|r| r.muscles as f64).collect(),
                pts.iter().map(|r| r.median_wall_s).collect(),
            ));
        }
    }
    let mut per_eval = Vec::new();
    let first_factor = factors.first().copied().unwrap_or(1);
    let base: Vec<&&CostRow> = ok
        .iter()
        .filter(|r| {
            r.path_factor == first_factor && Some(r.method.as_str()) == methods.first().copied()
        })
        .collect();
    per_eval.push(Series::new(
        "one residual",
        base.iter().map(|r| r.muscles as f64).collect(),
        base.iter().map(|r| r.residual_s).collect(),
    ));
    per_eval.push(Series::new(
        "one Jacobian",
        base.iter().map(|r| r.muscles as f64).collect(),
        base.iter().map(|r| r.jacobian_s).collect(),
    ));
    let panel = |title: &str, y: &str, s: Vec<Series>| Panel {
        x_scale: Scale::Log,
        y_scale: Scale::Log,
        ..Panel::new(title, "muscles", y, s)
    };
    let problem = rows.first().map(|r| r.problem.as_str()).unwrap_or("");
    let spec = ChartSpec {
        title: format!(
            "Cost growth: {problem} (synthetic muscle sets, path repeated out and back)"
        ),
        panels: vec![
            panel("solve time", "median wall time (s)", by_muscles),
            panel("one evaluation at t = 0", "time (s)", per_eval),
        ],
        columns: 2,
        width: 1600,
        height: 800,
        markers: Markers::All,
    };
    files.extend(line_chart(&spec, &out.join("cost-growth"))?);
    Ok(files)
}

/// Human-readable table of cost-growth rows.
pub fn cost_growth_text(rows: &[CostRow]) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "  {:<9} {:>7} {:>5} {:>8} {:>10} {:>7} {:>7} {:>6} {:>6} {:>10} {:>10}",
        "method",
        "muscles",
        "path",
        "T (s)",
        "median ms",
        "steps",
        "rhs",
        "jac",
        "LU",
        "rhs µs",
        "jac µs"
    );
    for r in rows {
        let _ = writeln!(
            t,
            "  {:<9} {:>7} {:>5} {:>8.1} {:>10.3} {:>7} {:>7} {:>6} {:>6} {:>10.2} {:>10.2}{}",
            r.method,
            r.muscles,
            r.path_factor,
            r.duration_s,
            r.median_wall_s * 1e3,
            r.steps,
            r.rhs_evals,
            r.jacobian_evals,
            r.lu_factorizations,
            r.residual_s * 1e6,
            r.jacobian_s * 1e6,
            if r.status == "ok" {
                String::new()
            } else {
                format!("  FAILED: {}", r.status)
            }
        );
    }
    t
}

/// What `reductio bench` does besides the work-precision study.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CostGrowthOptions {
    /// Muscle counts (e.g. 8, 32, 128, 512); empty: no cost-growth study.
    pub muscles: Vec<usize>,
    /// Path length factors (e.g. 1, 4, 16).
    pub path_factors: Vec<usize>,
    /// Relative tolerance of the cost-growth solves.
    pub rtol: f64,
}

/// What `reductio bench` did.
#[derive(Debug)]
pub struct BenchReport {
    /// The work-precision study (`None` when skipped with zero tolerances).
    pub work_precision: Option<WorkPrecision>,
    /// Cost-growth rows (empty when not asked for).
    pub cost_growth: Vec<CostRow>,
    /// Human-readable report.
    pub text: String,
    /// Files written.
    pub files: Vec<PathBuf>,
}

/// `reductio bench`: loads a forward experiment, runs the work-precision study (and the
/// cost-growth study when `growth.muscles` is not empty), writes the CSVs and figures into
/// `out` (default `out/<experiment name>/bench`), with a progress bar on stderr.
///
/// # Errors
/// Invalid input, a failing reference solve, or output failures. The caller decides what a
/// reference disagreement means ([`WorkPrecision::references_agree`]).
pub fn run_bench(
    path: &Path,
    out: Option<&Path>,
    opts: &BenchOptions,
    growth: &CostGrowthOptions,
) -> Result<BenchReport, Error> {
    let exp = Experiment::load(path)?;
    opts.validate()?;
    if !(growth.rtol.is_finite() && growth.rtol > 0.0 && growth.rtol < 1.0) {
        return Err(Error::Usage(format!(
            "--cost-rtol: {} is not a relative tolerance in (0, 1)",
            growth.rtol
        )));
    }
    if exp.forward.is_none() {
        return Err(Error::Usage(format!(
            "{}: bench needs a forward experiment (`analysis: forward` with a `forward:` section)",
            path.display()
        )));
    }
    let out_dir = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("out").join(&exp.name).join("bench"));
    let outputs: Vec<PathBuf> = [
        "work-precision.csv",
        "work-precision.txt",
        "work-precision.svg",
        "work-precision.png",
        "cost-growth.csv",
        "cost-growth.svg",
        "cost-growth.png",
    ]
    .iter()
    .map(|f| out_dir.join(f))
    .collect();
    crate::output::refuse_overwrite(&outputs, &exp.input_files())?;
    let mut text = String::new();
    let mut files = Vec::new();
    let mut work_precision_result = None;
    if !opts.tolerances.is_empty() {
        let bar = crate::progress::progress_bar(0, &format!("{}: work precision", exp.name));
        let wp = work_precision(&exp, opts, |done, total| {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        });
        bar.finish_and_clear();
        let wp = wp?;
        text.push_str(&wp.text());
        files.extend(write_work_precision(&wp, &out_dir)?);
        work_precision_result = Some(wp);
    }
    let mut rows = Vec::new();
    if !growth.muscles.is_empty() {
        let bar = crate::progress::progress_bar(0, &format!("{}: cost growth", exp.name));
        let r = cost_growth(
            &exp,
            &growth.muscles,
            &growth.path_factors,
            &opts.methods,
            growth.rtol,
            opts.repeats,
            |done, total| {
                bar.set_length(total as u64);
                bar.set_position(done as u64);
            },
        );
        bar.finish_and_clear();
        rows = r?;
        let _ = writeln!(text, "{}: cost growth at rtol {:e}", exp.name, growth.rtol);
        text.push_str(&cost_growth_text(&rows));
        files.extend(write_cost_growth(&rows, &out_dir)?);
    }
    for f in &files {
        let _ = writeln!(text, "  wrote {}", f.display());
    }
    Ok(BenchReport {
        work_precision: work_precision_result,
        cost_growth: rows,
        text,
        files,
    })
}
