//! Exact local sensitivities of the peaks of a forward run: the derivative of the peak rod
//! force and the peak muscle force, at each checkpoint and in each action, with respect to a
//! parameter, by diffsol's forward sensitivity equations through the DAE solve.
//!
//! The forward DAE ([`crate::system`], Kane's equation with the drive and the muscle-law states)
//! is `M y' = f(t, y; p)` with a constant diagonal 0/1 mass matrix. For a parameter `p_k` (a
//! [`Direction`] `δ` in the experiment's constants) `s_k = ∂y/∂p_k` solves
//!
//! ```text
//!   M s_k' = f_y(t, y) s_k + f_{p_k}(t, y),     s_k(0) = ∂y(0)/∂p_k
//! ```
//!
//! `f_y` is the exact Jacobian the solver already uses (dual numbers through the residual).
//! `f_p` is exact too, for the constants `f` depends on directly (the robot's joints below):
//!
//! ```text
//!   rows of Kane's equation (Eq. 3):  δ(M w + C u - G) - Σ_k (w_k δf_k + f_k δw_k)   w_k unit wrench (Eq. 13)
//!     δ(M w + C u - G): dual numbers in m and r_c (Eqs. 5-8, as for inverse runs)
//!     δf_k = ∂f/∂L_mt δL_mt + ∂f/∂L̇_mt δL̇_mt + ∂f/∂c δc + ∂f/∂θ δθ          (the law's exact partials)
//!   rows of the muscle states (m_j x_j' = g_j):  ∂g/∂L_mt δL_mt + ∂g/∂L̇_mt δL̇_mt + ∂g/∂c δc + ∂g/∂θ δθ
//!   kinematic and drive rows: 0 (the drive does not depend on these constants)
//! ```
//!
//! with `c = [F0, L0, L_ts, α0]` ([`crate::muscle::MuscleLaw::constant_partials`]), `θ` the
//! law's own parameters ([`crate::muscle::MuscleLaw::law_partials`]) and, at the
//! fixed state `y`, `δL_mt`, `δL̇_mt`, `δw_k` the variation of the straight-line path (Eqs. 10-13)
//! with its load points `p_B + ε δp`, `d_A + ε δd` and its fixed length `L_fixed + ε δL_fixed`,
//! by dual numbers (a fixation offset moves every distal point). At t = 0 the pose, twist and
//! acceleration are the path's (independent of `p`); the muscle states start in equilibrium,
//! `g(L_mt, L̇_mt, x0, c, θ) = 0`, so
//! `δx0 = -(∂g/∂x)⁻¹ (∂g/∂L_mt δL_mt + ∂g/∂L̇_mt δL̇_mt + ∂g/∂c δc + ∂g/∂θ δθ)`
//! (implicit-function theorem); diffsol makes the algebraic entries of `s_k(0)` (accelerations,
//! leg forces, algebraic fibre states) consistent with `0 = f_y s_k + f_{p_k}` on the algebraic
//! rows, at the start and at every restart ([`crate::dae::solve_sensitivities`]).
//!
//! **Robot joints.** A direction `δb_i` (base joints, in B) and `δa_i` (platform joints, in A),
//! m per unit of the parameter (a study's `base_joint_*`, `platform_joint_*`, `base_radius`,
//! `platform_radius`), enters only the legs (Eq. 9). At the fixed state `y` (pose `c, R`, twist
//! `u`, acceleration `w = u'`, leg forces `F_a`):
//!
//! ```text
//!   l_i = c + R a_i - b_i,  L_i = |l_i|,  n_i = l_i / L_i,  r_i = R a_i
//!   δl_i = R δa_i - δb_i,  δL_i = n_i · δl_i,  δn_i = (δl_i - n_i δL_i) / L_i,  δr_i = R δa_i
//!   δJ_i = [δn_iᵀ, (δr_i × n_i + r_i × δn_i)ᵀ]
//!   rows of Kane's equation:  -δJᵀ F_a                           (N, N m per unit)
//!   L̇_i = J_i u,  L̈_i = n_i · l̈_i + (|l̇_i|² - (n_i · l̇_i)²) / L_i,
//!     l̇_i = v + ω × r_i,  l̈_i = v' + ω' × r_i + ω × (ω × r_i)      (their δ through δn_i, δr_i, δL_i)
//!   prescribed legs:  δL̈ - δL̈_ref + 2Ω (δL̇ - δL̇_ref) + Ω² (δL - δL_ref)        (m/s² per unit)
//!   servo:            -sat'(command) (K_p (δL_ref - δL) + K_d (δL̇_ref - δL̇))      (N per unit)
//!   given leg forces: 0
//!   kinematic rows, muscle rows: 0 (the muscles' paths do not touch the robot)
//! ```
//!
//! where `L, L̇, L̈` are the legs at the state's pose and `L_ref, L̇_ref, L̈_ref` the same formulas
//! at the planned path's pose, twist and acceleration (the drive's reference): both move with
//! the joints. On the planned path itself (`y`'s pose, twist and acceleration the plan's) the prescribed drive's
//! partials cancel, so there the pose does not move and only the leg forces do (`-δJᵀ F_a` against
//! `J`), as in an inverse run. None of this is written out by hand: the partials are the `ε`
//! parts of the residual itself ([`ForwardSystem::add_joint_partials`]), evaluated with the
//! joints in dual numbers `b_i + ε δb_i`, `a_i + ε δa_i` in the legs and in the reference. At
//! t = 0 nothing differential depends on the joints (the pose and twist are the path's, the
//! muscle states' equilibrium depends on the muscle paths only), so `s_k(0)` is zero there; its
//! algebraic entries (the leg forces, and the accelerations of a servo whose `F_a(0)` is not the
//! planned one) are made consistent by diffsol as above.
//!
//! At each output sample the states' algebraic unknowns are re-solved in the sample's action
//! (the left limit at an action's end, [`ForwardSystem::algebraic_in_action`]) and so are the
//! sensitivities' ([`ForwardSystem::algebraic_sensitivity_in_action`]). The derivative of a leg
//! force is its entry of `s_k`; of a tension, `δf = ∂f/∂L_mt δL_mt + ∂f/∂L̇_mt δL̇_mt + ∂f/∂x δx
//! + ∂f/∂c δc + ∂f/∂θ δθ`, with `δL_mt, δL̇_mt` by dual numbers through the path at the pose `y + ε s_k`.
//!
//! Accuracy: the derivatives are those of the exact DAE solution up to the solver's error; the
//! sensitivities are in diffsol's local error test with the states' tolerances, so both carry
//! an error of the order of `rtol` (relative) plus `atol` (absolute, per unit of the parameter).
//! The peak at a checkpoint is the value at the checkpoint's sample; per action, the largest
//! sampled value (not the continuous maximum between samples), exactly as a forward run reports
//! it. The central-difference column solves whole forward runs at the parameter `± h` at
//! tolerances [`CENTRAL_DIFFERENCE_TOLERANCE_FACTOR`] times the experiment's.
//!
//! A wrapped muscle's fixation offset is its path at the shifted pose, as in an inverse run
//! ([`super`]), with the pose `y + ε s` of the fixed state's own variation.
//!
//! Refused (an [`Error::Usage`], exit 2, naming the parameter): a direction that moves the load
//! points of a wrapped muscle (its path is the point list and the surface, which the study does
//! not move), a law without exact constant or law-parameter partials, a law whose differential
//! states do not start in equilibrium, IDA (its sensitivity module is not wired up; use a diffsol
//! method).

use super::{
    body_wrench, constant_partials, dual, dual3, lift_accel, lift_pose, lift_twist, path_along,
    refuse_wrapped_points, refused, Cell, Direction, Force, Parameter, Peak, PeakSample,
    SampleDerivative, Table, TIE_DERIVATIVE_TOLERANCE, TIE_TOLERANCE,
};
use crate::config::experiment::{Analysis, Experiment};
use crate::config::model::ResolvedMuscle;
use crate::dae::{self, DaeProblem, DaeSensitivities, Method, Segment, SolverOptions};
use crate::error::{Error, NumericalError};
use crate::forward::ForwardProblem;
use crate::muscle::{MuscleInput, StateKind};
use crate::system::{
    decode, muscle_states, ForwardSystem, PieceChoice, ACCELERATION, LEG_FORCE, MUSCLE_STATE,
};
use nalgebra::{DMatrix, DVector, Vector3, Vector6};
use num_dual::Dual64;
use std::fmt::Write as _;

/// Central-difference step of a factor in a forward table (`1 ± 1e-4`): the forward runs carry
/// the solver's error (about `1e-10` relative at the tightened tolerances), which a step of 1e-6
/// would amplify to 1e-4 of the peak; the truncation `h² f‴/6` of a step of 1e-4 stays near 1e-5
/// of the derivative for the stiffest curve (`L_ts`, see [`super::FACTOR_STEP`]).
pub const FORWARD_FACTOR_STEP: f64 = 1e-4;

/// Central-difference step of an offset in a forward table, in its unit (`± 1e-2` mm, deg, N or
/// kg), for the same reason.
pub const FORWARD_OFFSET_STEP: f64 = 1e-2;

/// The central-difference runs solve at the experiment's `rtol` and `atol` times this.
pub const CENTRAL_DIFFERENCE_TOLERANCE_FACTOR: f64 = 1e-2;

/// The forward DAE with the derivative of its constants along `directions` (one parameter
/// each).
struct Sensitive<'s, 'a> {
    system: &'s ForwardSystem<'a>,
    /// The experiment's muscles (their load points).
    muscles: &'s [ResolvedMuscle],
    directions: Vec<&'s Direction>,
    initial: Vec<Vec<f64>>,
}

impl DaeProblem for Sensitive<'_, '_> {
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
}

impl DaeSensitivities for Sensitive<'_, '_> {
    fn parameter_count(&self) -> usize {
        self.directions.len()
    }
    fn initial_sensitivities(&self) -> Vec<Vec<f64>> {
        self.initial.clone()
    }
    fn parameter_jacobian_on(&self, segment: Segment, t: f64, y: &[f64], fp: &mut DMatrix<f64>) {
        let mut col = vec![0.0; y.len()];
        let piece = self.system.piece_on(segment);
        for (k, d) in self.directions.iter().enumerate() {
            parameter_column(self.system, self.muscles, t, y, d, &mut col);
            self.system
                .add_joint_partials(t, piece, y, &d.base, &d.platform, &mut col);
            fp.column_mut(k).copy_from_slice(&col);
        }
    }
}

/// `∂f/∂p` along `dir` at `(t, y)` into `col` (see the module docs); NaN everywhere when the
/// pose is degenerate or a law gives no partials (the solver then stops and says when).
fn parameter_column(
    system: &ForwardSystem<'_>,
    muscles: &[ResolvedMuscle],
    t: f64,
    y: &[f64],
    dir: &Direction,
    col: &mut [f64],
) {
    col.fill(0.0);
    let s = decode(y);
    let mech = system.mechanism;
    let x = muscle_states(y);
    let Ok(loads) = mech.muscle_loads(t, &s.pose, &s.twist, x) else {
        col.fill(f64::NAN);
        return;
    };
    if dir.body_mass != 0.0 || dir.body_com != Vector3::zeros() {
        let body = &mech.body;
        let w = body_wrench(
            dual(body.mass, dir.body_mass),
            &dual3(&body.com, &dir.body_com),
            &body.inertia_com,
            &lift_pose(&s.pose),
            &lift_twist(&s.twist),
            &lift_accel(&s.accel),
            &mech.gravity,
        );
        for (c, wi) in col[ACCELERATION..ACCELERATION + 6].iter_mut().zip(w.iter()) {
            *c += wi.eps;
        }
    }
    let mut offset = 0;
    for (k, (mu, d)) in mech.muscles.iter().zip(&dir.muscles).enumerate() {
        let n = mu.law.states().len();
        let moves_constants = d.constants != [0.0; 4];
        if moves_constants || d.moves_law() || d.fixed_length != 0.0 || d.moves_points() {
            let xk = &x[offset..offset + n];
            let path = &loads.paths[k];
            let out = &loads.outputs[k];
            let input = MuscleInput {
                length: path.length,
                speed: path.speed,
                excitation: mu.excitation.at(t),
            };
            // `δL_mt`, `δL̇_mt` and `δw` at the fixed state (the points' part, Eqs. 10-13).
            let moved = if d.moves_points() {
                match path_along(
                    &muscles[k],
                    &mu.path,
                    d,
                    &lift_pose(&s.pose),
                    &lift_twist(&s.twist),
                ) {
                    Some(m) => m,
                    None => {
                        col.fill(f64::NAN);
                        return;
                    }
                }
            } else {
                (
                    dual(path.length, d.fixed_length),
                    Dual64::from_re(path.speed),
                    path.unit_wrench().map(Dual64::from_re),
                )
            };
            let (d_length, d_speed) = (moved.0.eps, moved.1.eps);
            let partials = if moves_constants {
                match mu.law.constant_partials(&input, xk) {
                    Some(p) => Some(p),
                    None => {
                        col.fill(f64::NAN);
                        return;
                    }
                }
            } else {
                None
            };
            let law = if d.moves_law() {
                match mu.law.law_partials(&input, xk) {
                    Some(p) => Some(p),
                    None => {
                        col.fill(f64::NAN);
                        return;
                    }
                }
            } else {
                None
            };
            let dc = |row: &[f64; 4]| {
                row.iter()
                    .zip(&d.constants)
                    .map(|(a, b)| a * b)
                    .sum::<f64>()
            };
            let df = out.d_tension_d_length * d_length
                + out.d_tension_d_speed * d_speed
                + partials.as_ref().map_or(0.0, |p| dc(&p.tension))
                + law.as_ref().map_or(0.0, |p| d.law_term(&p.tension));
            // δ(w f) = w δf + f δw.
            let w = path.unit_wrench();
            for ((c, wi), dw) in col[ACCELERATION..ACCELERATION + 6]
                .iter_mut()
                .zip(w.iter())
                .zip(moved.2.iter())
            {
                *c -= wi * df + out.tension * dw.eps;
            }
            if n > 0 {
                let jac = mu.law.state_jacobian(&input, xk);
                for i in 0..n {
                    col[MUSCLE_STATE + offset + i] = jac.d_length[i] * d_length
                        + jac.d_speed[i] * d_speed
                        + partials.as_ref().map_or(0.0, |p| dc(&p.residuals[i]))
                        + law.as_ref().map_or(0.0, |p| d.law_term(&p.residuals[i]));
                }
            }
        }
        offset += n;
    }
}

/// Refuse what the forward derivative does not cover, naming `label`; otherwise return
/// `s(0)`: zero but for the muscle states, `δx0` by the implicit-function theorem.
fn initial_sensitivity(
    exp: &Experiment,
    system: &ForwardSystem<'_>,
    dir: &Direction,
    label: &str,
) -> Result<Vec<f64>, Error> {
    let mech = system.mechanism;
    let start = system.path.state(0, 0.0);
    let inputs = mech
        .muscle_inputs(0.0, &start.pose, &start.twist)
        .map_err(|f| crate::runner::pose_fault(exp, 0.0, f))?;
    let x0 = mech
        .initial_muscle_states(0.0, &start.pose, &start.twist)
        .map_err(|f| crate::runner::pose_fault(exp, 0.0, f))?;
    let mut s0 = vec![0.0; system.size()];
    let mut offset = 0;
    for (k, (muscle, (d, (_, input)))) in mech
        .muscles
        .iter()
        .zip(dir.muscles.iter().zip(&inputs))
        .enumerate()
    {
        let info = muscle.law.states();
        let n = info.len();
        let x = &x0[offset..offset + n];
        let resolved = &exp.model.muscles[k];
        // `δL_mt`, `δL̇_mt` of the start (the pose and twist are the path's, independent of p).
        let (d_length, d_speed) = if d.moves_points() {
            refuse_wrapped_points(resolved, d, label)?;
            let (l, v, _) = path_along(
                resolved,
                &muscle.path,
                d,
                &lift_pose(&start.pose),
                &lift_twist(&start.twist),
            )
            .ok_or_else(|| {
                crate::runner::pose_fault(
                    exp,
                    0.0,
                    crate::mechanics::inverse::PoseFault::DegenerateMuscle(k),
                )
            })?;
            (l.eps, v.eps)
        } else {
            (d.fixed_length, 0.0)
        };
        let moves_constants = d.constants != [0.0; 4];
        if !(moves_constants || d.moves_law() || d_length != 0.0 || d_speed != 0.0) {
            offset += n;
            continue;
        }
        let partials = if moves_constants {
            Some(constant_partials(muscle, input, x, label)?)
        } else {
            None
        };
        let law = if d.moves_law() {
            Some(super::law_partials(muscle, input, x, label)?)
        } else {
            None
        };
        if n > 0 {
            let jac = muscle.law.state_jacobian(input, x);
            let mut g = vec![0.0; n];
            muscle.law.state_residuals(input, x, &mut g);
            for (i, st) in info.iter().enumerate() {
                let scale: f64 = (0..n).map(|j| (jac.d_states[i][j] * x[j]).abs()).sum();
                if st.kind == StateKind::Differential && g[i].abs() > 1e-9 * scale {
                    return Err(refused(
                        label,
                        format!(
                            "the differential state '{}' of '{}' does not start in equilibrium \
                             (g = {:e}), so its initial derivative is not known",
                            st.name, muscle.name, g[i]
                        ),
                    ));
                }
            }
            let dc = |row: &[f64; 4]| {
                row.iter()
                    .zip(&d.constants)
                    .map(|(a, b)| a * b)
                    .sum::<f64>()
            };
            let gx = DMatrix::from_fn(n, n, |i, j| jac.d_states[i][j]);
            let b = DVector::from_fn(n, |i, _| {
                -(jac.d_length[i] * d_length
                    + jac.d_speed[i] * d_speed
                    + partials.as_ref().map_or(0.0, |p| dc(&p.residuals[i]))
                    + law.as_ref().map_or(0.0, |p| d.law_term(&p.residuals[i])))
            });
            let dx = gx.lu().solve(&b).ok_or_else(|| {
                Error::Numerical(NumericalError::Other {
                    time: 0.0,
                    reason: format!(
                        "the initial state equations of '{}' are singular (∂g/∂x not \
                         invertible)",
                        muscle.name
                    ),
                })
            })?;
            s0[MUSCLE_STATE + offset..MUSCLE_STATE + offset + n].copy_from_slice(dx.as_slice());
        }
        offset += n;
    }
    Ok(s0)
}

/// Refuse anything but a forward experiment on a diffsol method.
fn require_forward(exp: &Experiment) -> Result<(), Error> {
    if exp.analysis != Analysis::Forward {
        return Err(Error::Usage(format!(
            "'{}' is not a forward experiment",
            exp.name
        )));
    }
    if exp
        .forward
        .as_ref()
        .is_some_and(|f| f.solver.method == Method::Ida)
    {
        return Err(Error::Usage(format!(
            "experiment '{}': forward sensitivities are solved by diffsol's methods (bdf, \
             tr-bdf2, esdirk34); its solver is IDA, whose sensitivity module is not wired up",
            exp.name
        )));
    }
    Ok(())
}

/// The leg forces and tensions at sample `(time, action)` of the consistent state `y`.
fn peak_sample(
    exp: &Experiment,
    system: &ForwardSystem<'_>,
    time: f64,
    action: usize,
    y: &[f64],
) -> Result<PeakSample, Error> {
    let st = decode(y);
    let loads = system
        .mechanism
        .muscle_loads(time, &st.pose, &st.twist, muscle_states(y))
        .map_err(|f| crate::runner::pose_fault(exp, time, f))?;
    Ok(PeakSample {
        time,
        action,
        leg_forces: st.leg_forces,
        muscle_forces: loads.outputs.iter().map(|o| o.tension).collect(),
    })
}

/// A perturbed experiment and the samples of its whole forward run.
type PerturbedRun = (Experiment, Vec<PeakSample>);

/// The samples of a whole forward run of `exp` at the experiment's tolerances times
/// [`CENTRAL_DIFFERENCE_TOLERANCE_FACTOR`] (a central-difference run).
fn tight_run(exp: &Experiment) -> Result<Vec<PeakSample>, Error> {
    let problem = ForwardProblem::from_experiment(exp)?;
    let solution = problem.solve(&tight_options(&problem.solver))?;
    let samples = solution
        .samples()
        .map(|(s, y)| peak_sample(exp, solution.system(), s.time, s.action, &y))
        .collect::<Result<Vec<_>, _>>()?;
    if samples.len() != problem.samples.len() {
        return Err(Error::Numerical(NumericalError::Other {
            time: samples.last().map_or(0.0, |s| s.time),
            reason: "the forward run stopped early".into(),
        }));
    }
    Ok(samples)
}

fn tight_options(solver: &SolverOptions) -> SolverOptions {
    SolverOptions {
        rtol: solver.rtol * CENTRAL_DIFFERENCE_TOLERANCE_FACTOR,
        atol: solver.atol * CENTRAL_DIFFERENCE_TOLERANCE_FACTOR,
        ..solver.clone()
    }
}

/// Leg forces and tensions at sample `(t, action)` with their derivatives along `dir`, from the
/// re-solved state `y` and the solver's sensitivity `s` (its algebraic entries re-solved here);
/// `label` names the parameter in a refusal.
#[allow(clippy::too_many_arguments)]
fn sample_derivative(
    exp: &Experiment,
    system: &ForwardSystem<'_>,
    time: f64,
    action: usize,
    y: &[f64],
    s: &[f64],
    dir: &Direction,
    label: &str,
) -> Result<SampleDerivative, Error> {
    let mut fp = vec![0.0; y.len()];
    parameter_column(system, &exp.model.muscles, time, y, dir, &mut fp);
    let piece = PieceChoice::InAction(action);
    system.add_joint_partials(time, piece, y, &dir.base, &dir.platform, &mut fp);
    let mut s = s.to_vec();
    if !system.algebraic_sensitivity_in_action(action, time, y, &fp, &mut s) {
        return Err(Error::Numerical(NumericalError::Other {
            time,
            reason: "the algebraic sensitivity equations are singular".into(),
        }));
    }
    let yd: Vec<Dual64> = y.iter().zip(&s).map(|(&a, &b)| dual(a, b)).collect();
    let st = decode(&yd);
    let mech = system.mechanism;
    let loads = mech
        .muscle_loads(time, &st.pose, &st.twist, muscle_states(&yd))
        .map_err(|f| crate::runner::pose_fault(exp, time, f))?;
    let x = muscle_states(y);
    let sx = muscle_states(&s);
    let mut offset = 0;
    let mut muscle_forces = Vec::with_capacity(mech.muscles.len());
    for (k, (mu, d)) in mech.muscles.iter().zip(&dir.muscles).enumerate() {
        let n = mu.law.states().len();
        let (path, out) = (&loads.paths[k], &loads.outputs[k]);
        // The whole `δL_mt`, `δL̇_mt`: through the pose `y + ε s`, and the points' own part.
        let (d_length, d_speed) = if d.moves_points() {
            let (l, v, _) = path_along(&exp.model.muscles[k], &mu.path, d, &st.pose, &st.twist)
                .ok_or_else(|| {
                    crate::runner::pose_fault(
                        exp,
                        time,
                        crate::mechanics::inverse::PoseFault::DegenerateMuscle(k),
                    )
                })?;
            (l.eps, v.eps)
        } else {
            (path.length.eps + d.fixed_length, path.speed.eps)
        };
        let mut df = out.d_tension_d_length * d_length
            + out.d_tension_d_speed * d_speed
            + out
                .d_tension_d_states
                .iter()
                .zip(&sx[offset..offset + n])
                .map(|(a, b)| a * b)
                .sum::<f64>();
        let input = MuscleInput {
            length: path.length.re,
            speed: path.speed.re,
            excitation: mu.excitation.at(time),
        };
        if d.constants != [0.0; 4] {
            let p = constant_partials(mu, &input, &x[offset..offset + n], label)?;
            df += p
                .tension
                .iter()
                .zip(&d.constants)
                .map(|(a, b)| a * b)
                .sum::<f64>();
        }
        if d.moves_law() {
            let p = super::law_partials(mu, &input, &x[offset..offset + n], label)?;
            df += d.law_term(&p.tension);
        }
        muscle_forces.push(dual(out.tension, df));
        offset += n;
    }
    Ok(SampleDerivative {
        leg_forces: Vector6::from_fn(|i, _| dual(y[LEG_FORCE + i], s[LEG_FORCE + i])),
        muscle_forces,
    })
}

/// The derivatives of every peak of the forward run of `exp` (every checkpoint, and every
/// action when `actions`) with respect to each parameter, with the central-difference column
/// (whole forward runs at `± step`, see [`CENTRAL_DIFFERENCE_TOLERANCE_FACTOR`]).
///
/// # Errors
/// [`Error::Usage`] for an experiment that is not forward, IDA, or a refused parameter (see
/// the module docs); [`Error::Numerical`] when the nominal solve fails.
pub fn table(exp: &Experiment, parameters: &[Parameter], actions: bool) -> Result<Table, Error> {
    require_forward(exp)?;
    let problem = ForwardProblem::from_experiment(exp)?;
    let system = problem.system();
    let mut initial = Vec::with_capacity(parameters.len());
    for p in parameters {
        initial.push(initial_sensitivity(exp, &system, &p.direction, &p.label)?);
    }
    let sensitive = Sensitive {
        system: &system,
        muscles: &exp.model.muscles,
        directions: parameters.iter().map(|p| &p.direction).collect(),
        initial,
    };
    let solution = dae::solve_sensitivities(&sensitive, &problem.solver, &problem.times)
        .map_err(NumericalError::from)?;
    let index = problem.output_indices();
    let mut samples = Vec::with_capacity(index.len());
    let mut ys = Vec::with_capacity(index.len());
    for (s, &k) in problem.samples.iter().zip(&index) {
        let y = system.algebraic_in_action(s.action, s.time, &solution.states[k]);
        samples.push(peak_sample(exp, &system, s.time, s.action, &y)?);
        ys.push(y);
    }
    let checkpoints = &problem.checkpoint_samples;
    let peaks: Vec<Peak> = super::peaks_of(exp, &samples, checkpoints)
        .into_iter()
        .filter(|p| actions || matches!(p.scope, super::Scope::Checkpoint(_)))
        .collect();
    let mut columns: Vec<Vec<Cell>> = Vec::with_capacity(parameters.len());
    for (j, p) in parameters.iter().enumerate() {
        let mut exact: Vec<(usize, SampleDerivative)> = Vec::new();
        let mut entry = |(i, e): (usize, usize), force: Force| -> Result<f64, Error> {
            let at = match exact.iter().position(|(k, _)| *k == i) {
                Some(at) => at,
                None => {
                    let s = &samples[i];
                    let d = sample_derivative(
                        exp,
                        &system,
                        s.time,
                        s.action,
                        &ys[i],
                        &solution.sensitivities[index[i]][j],
                        &p.direction,
                        &p.label,
                    )?;
                    exact.push((i, d));
                    exact.len() - 1
                }
            };
            let d = &exact[at].1;
            Ok(match force {
                Force::Rod => d.leg_forces[e].eps * d.leg_forces[e].re.signum(),
                Force::Muscle => d.muscle_forces[e].eps,
            })
        };
        let mut cells = Vec::with_capacity(peaks.len());
        for peak in &peaks {
            let resolution = problem.solver.rtol * peak.value.abs();
            let first = entry(peak.at, peak.force)?;
            let mut tie = false;
            for &t in &peak.ties {
                let other = entry(t, peak.force)?;
                let scale = first.abs().max(other.abs());
                if (first - other).abs() > TIE_DERIVATIVE_TOLERANCE * scale + resolution {
                    tie = true;
                }
            }
            cells.push(Cell {
                derivative: (!tie).then_some(first),
                tie,
                central_difference: None,
                resolution,
            });
        }
        columns.push(cells);
    }
    // Central differences: two whole forward runs per parameter.
    use rayon::prelude::*;
    let runs: Vec<[Option<PerturbedRun>; 2]> = parameters
        .par_iter()
        .map(|p| {
            [p.step, -p.step].map(|h| {
                let e = (p.perturbed)(h).ok()?;
                let run = tight_run(&e).ok()?;
                Some((e, run))
            })
        })
        .collect();
    for (cells, (p, run)) in columns.iter_mut().zip(parameters.iter().zip(&runs)) {
        for (cell, peak) in cells.iter_mut().zip(&peaks) {
            if let [Some((ep, rp)), Some((em, rm))] = run {
                let value = |e: &Experiment, r: &[PeakSample]| {
                    super::peaks_of(e, r, checkpoints)
                        .into_iter()
                        .find(|q| q.scope == peak.scope && q.force == peak.force)
                        .map(|q| q.value)
                };
                if let (Some(a), Some(b)) = (value(ep, rp), value(em, rm)) {
                    cell.central_difference = Some((a - b) / (2.0 * p.step));
                }
            }
        }
    }
    let cells = (0..peaks.len())
        .map(|q| columns.iter().map(|c| c[q].clone()).collect())
        .collect();
    let solver = &problem.solver;
    let tight = tight_options(solver);
    let mut header = String::new();
    let _ = write!(
        header,
        "Exact derivatives of the peak forces of the forward run (diffsol's forward sensitivity \
         equations `M s' = f_y s + f_p` through the DAE solve, {} at rtol {:e}, atol {:e}, the \
         sensitivities in the error test; `f_p` exact: Kane's equation, Eqs. 3-13, the legs \
         and the drive with the robot's joints (Eq. 9) and the muscle laws' partials by their \
         constants and parameters) at the nominal parameters. They carry the solver's error, \
         of the order of rtol. The central difference solves two whole forward runs at \
         rtol {:e}, atol {:e}, with a step of {FORWARD_FACTOR_STEP:e} (a factor) or \
         {FORWARD_OFFSET_STEP:e} (an offset, in its unit). A peak is read at the output \
         samples. The elasticity is `d ln peak / d ln p` (factor parameters only). A peak with \
         another entry within a relative {TIE_TOLERANCE:e} of it whose derivative differs (by \
         more than {TIE_DERIVATIVE_TOLERANCE:e} relative plus rtol times the peak, the \
         derivatives' resolution) is a TIE: not differentiable, no derivative given. The \
         relative difference is taken against the larger of the two columns and that \
         resolution.\n\nSolver work with the {} \
         sensitivities: {} steps, {} Jacobians, {} LU factorisations, {:.2} s.\n",
        solver.method,
        solver.rtol,
        solver.atol,
        tight.rtol,
        tight.atol,
        parameters.len(),
        solution.stats.steps,
        solution.stats.jacobian_evals,
        solution.stats.lu_factorizations,
        solution.stats.wall_time_s,
    );
    Ok(Table {
        header,
        peak_names: peaks.iter().map(|p| p.name(exp)).collect(),
        carriers: super::carriers(exp, &peaks, &samples),
        parameters: parameters
            .iter()
            .map(|p| (p.label.clone(), p.what.clone(), p.unit.clone(), p.factor))
            .collect(),
        peaks,
        cells,
    })
}
