//! Exact local sensitivities of the peak forces of a run: the derivative of the peak rod force
//! and the peak muscle force, at each checkpoint and in each action, with respect to a
//! parameter, at its nominal value. No finite differences: for an inverse run forward-mode
//! automatic differentiation (dual numbers) through inverse dynamics (this module); for a
//! forward run diffsol's forward sensitivity equations through the DAE solve ([`forward`],
//! where the equations are).
//!
//! A parameter is a [`Direction`] in the space of the experiment's constants (every muscle's
//! `F0, L0, L_ts, α0`, its law's parameters `θ`, path length and load points, the moving body's
//! mass and centre of mass, the robot's joints): the derivative is the directional derivative
//! along it. At one sample of
//! the prescribed path (pose `q`, twist `u`, acceleration `du/dt`, all independent of the
//! parameters) inverse dynamics (Eq. 3) is evaluated with every constant a dual number
//! `p + ε δp`:
//!
//! ```text
//!   F_a = J⁻ᵀ (M du/dt + C u - G - Σ_k f_k w_k)          Eqs. 3-9, 13
//!   J_i = [n_iᵀ, ((R a_i) × n_i)ᵀ],  l_i = c + R a_i - b_i      joints a_i, b_i dual (Eq. 9)
//!   L_mt,k = L_fixed + |c + R d_k - p_k|,  w_k = -[e_k; (R d_k) × e_k]     (Eqs. 10-14)
//!   δf_k = ∂f/∂L_mt δL_mt + ∂f/∂L̇_mt δL̇_mt + ∂f/∂x δx + ∂f/∂c δc + ∂f/∂θ δθ   (the law's exact partials)
//!   δx   = -(∂g/∂x)⁻¹ (∂g/∂L_mt δL_mt + ∂g/∂L̇_mt δL̇_mt + ∂g/∂c δc + ∂g/∂θ δθ)   (algebraic states, 0 = g)
//! ```
//!
//! `c = [F0, L0, L_ts, α0]`, `θ` the law's own parameters (its registry keys, `law.KEY` in a
//! study: `damping_n_s_per_m`, `tendon_strain_at_f0`, `fibre_damping`, ...); the law gives
//! `∂f/∂c`, `∂g/∂c` ([`crate::muscle::MuscleLaw::constant_partials`]) and `∂f/∂θ`, `∂g/∂θ`
//! ([`crate::muscle::MuscleLaw::law_partials`]) itself, by dual numbers through its formulas,
//! and the implicit-function theorem carries the derivative through an algebraic fibre
//! equilibrium (`elastic-tendon`). The `ε` parts of `F_a` and `f_k` are the exact derivatives.
//!
//! A peak is a maximum over legs (`|F_a,i|`) or muscles and, per action, over the action's
//! samples; its derivative is that of the arg-max entry. When another entry is within a relative
//! [`TIE_TOLERANCE`] of the maximum the peak is not differentiable (its one-sided derivatives may
//! differ): it is reported as a tie, with no derivative.
//!
//! A study's robot-joint parameters (`base_joint_*`, `platform_joint_*`, the radii) are
//! directions in `b_i`, `a_i`, and its law parameters (`law.KEY`) directions in `θ` of each
//! muscle listed ([`study_parameters`]), for inverse and forward runs alike.
//!
//! A fixation offset `δ` (in A) moves everything fixed to the distal fragment: a straight
//! muscle's `d_k` (`d_k + ε δ` above), and a wrapped muscle's points and cylinder centre in A,
//! which is the same as evaluating its path (Eqs. 10-14, through the wrap cylinder) at the
//! shifted pose `c + R δ ε` and taking the unit wrench's moment back to A's origin
//! (`wrapped_path_along` has the derivation).
//!
//! Refused for an inverse run (an [`Error::Usage`], exit 2, naming the parameter): a law without
//! exact constant or law-parameter partials, or a direction that moves the load points `p`, `d`
//! of a wrapped muscle (the study and report perturb the straight-line load points; a wrapped
//! path's own points are not differentiated here, except all of its A side at once by a
//! fixation). [`forward`] lists what a forward run refuses.

pub mod forward;

use crate::config::experiment::{Analysis, Experiment};
use crate::error::Error;
use crate::mechanics::inverse::Mechanism;
use crate::mechanics::pose::{Acceleration, Pose, Twist};
use crate::mechanics::rigid_body::stack;
use crate::mechanics::stewart::leg_kinematics;
use crate::muscle::{MuscleInput, PerParameter, StateKind};
use crate::path::Sample;
use crate::runner::{self, SampleSeries};
use crate::variability::study::{Mode, Study, Target};
use nalgebra::{Matrix3, Vector3, Vector6};
use num_dual::Dual64;
use std::fmt::Write as _;

/// Relative distance below which two entries of a maximum tie (the peak is not differentiable).
pub const TIE_TOLERANCE: f64 = 1e-9;

/// A direction in one muscle's constants (SI units per unit of the parameter).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MuscleDirection {
    /// `δ[F0, L0, L_ts, α0]` (N, m, m, rad).
    pub constants: [f64; 4],
    /// `δθ`, the muscle's law parameters, one entry per parameter of its law in registry order
    /// ([`crate::muscle::registry::LawEntry::parameters`], registry units), or empty (none
    /// moves).
    pub law: PerParameter,
    /// `δL_fixed` (m).
    pub fixed_length: f64,
    /// `δp`, the proximal load point in B (m).
    pub proximal: Vector3<f64>,
    /// `δd`, the distal load point in A (m).
    pub distal: Vector3<f64>,
    /// `δ`, a fixation offset in A (m): everything fixed to the distal fragment moves by it (a
    /// straight muscle's distal load point; a wrapped path's points and cylinder centre in A).
    pub fixation: Vector3<f64>,
}

impl MuscleDirection {
    /// Whether it moves the load points or the fixation.
    fn moves_points(&self) -> bool {
        self.moves_load_points() || self.fixation != Vector3::zeros()
    }

    /// Whether it moves the load points `p`, `d` themselves (not through a fixation).
    fn moves_load_points(&self) -> bool {
        self.proximal != Vector3::zeros() || self.distal != Vector3::zeros()
    }

    /// Whether it moves a law parameter (the law's [`crate::muscle::LawPartials`] are needed).
    fn moves_law(&self) -> bool {
        self.law.iter().any(|&v| v != 0.0)
    }

    /// `Σ_j row_j δθ_j`: a row of law partials (`∂f/∂θ` or `∂g_i/∂θ`) along the direction.
    fn law_term(&self, row: &[f64]) -> f64 {
        row.iter().zip(&self.law).map(|(a, b)| a * b).sum()
    }
}

/// A direction in the experiment's constants: the derivative of the constants with respect to
/// one parameter (SI units per unit of the parameter).
#[derive(Debug, Clone, PartialEq)]
pub struct Direction {
    /// Per muscle, in model order.
    pub muscles: Vec<MuscleDirection>,
    /// `δm` (kg).
    pub body_mass: f64,
    /// `δr_c`, the centre of mass in A (m).
    pub body_com: Vector3<f64>,
    /// `δb_i`, the base joints in B (m).
    pub base: [Vector3<f64>; 6],
    /// `δa_i`, the platform joints in A (m).
    pub platform: [Vector3<f64>; 6],
}

impl Direction {
    /// The zero direction of `exp` (nothing moves).
    pub fn zero(exp: &Experiment) -> Self {
        Direction {
            muscles: vec![MuscleDirection::default(); exp.model.muscles.len()],
            body_mass: 0.0,
            body_com: Vector3::zeros(),
            base: [Vector3::zeros(); 6],
            platform: [Vector3::zeros(); 6],
        }
    }
}

/// Leg forces and muscle tensions at one sample with their derivatives along a [`Direction`].
#[derive(Debug, Clone, PartialEq)]
pub struct SampleDerivative {
    /// `F_a` (N) and `δF_a` (N per unit of the parameter).
    pub leg_forces: Vector6<Dual64>,
    /// `f_k` (N) and `δf_k`, per muscle.
    pub muscle_forces: Vec<Dual64>,
}

fn dual(value: f64, eps: f64) -> Dual64 {
    Dual64::new(value, eps)
}

fn dual3(value: &Vector3<f64>, eps: &Vector3<f64>) -> Vector3<Dual64> {
    Vector3::from_fn(|i, _| dual(value[i], eps[i]))
}

fn lift3(v: &Vector3<f64>) -> Vector3<Dual64> {
    v.map(Dual64::from_re)
}

/// `pose` in dual numbers with no variation.
fn lift_pose(pose: &Pose<f64>) -> Pose<Dual64> {
    Pose {
        position: lift3(&pose.position),
        rotation: nalgebra::UnitQuaternion::new_unchecked(nalgebra::Quaternion::from(
            pose.rotation.coords.map(Dual64::from_re),
        )),
    }
}

/// `twist` in dual numbers with no variation.
fn lift_twist(twist: &Twist<f64>) -> Twist<Dual64> {
    Twist {
        linear: lift3(&twist.linear),
        angular: lift3(&twist.angular),
    }
}

/// `accel` in dual numbers with no variation.
fn lift_accel(accel: &Acceleration<f64>) -> Acceleration<Dual64> {
    Acceleration {
        linear: lift3(&accel.linear),
        angular: lift3(&accel.angular),
    }
}

/// Length, speed and unit wrench of the straight-line path of `muscle` (Eqs. 10-13) with its
/// load points moved along `d` and its fixed length along `d.fixed_length`, at a pose and twist
/// that may carry their own variation (the dual parts add):
///
/// ```text
///   l = c + R (d_A + ε (δd + δ)) - (p_B + ε δp),   L_mt = |l| + L_fixed + ε δL_fixed,   e = l / |l|
///   dL_mt/dt = J·u,   J = [eᵀ, ((R d_A) × e)ᵀ],   w = -J
/// ```
///
/// (`δ` a fixation offset). `None` when the path has zero length. A wrapped muscle's path is not
/// this one ([`wrapped_path_along`]).
fn straight_path_along(
    muscle: &crate::config::model::ResolvedMuscle,
    d: &MuscleDirection,
    pose: &Pose<Dual64>,
    twist: &Twist<Dual64>,
) -> Option<(Dual64, Dual64, Vector6<Dual64>)> {
    let p = dual3(&muscle.proximal_in_b_m.into(), &d.proximal);
    let arm = pose.rotation * dual3(&muscle.distal_in_a_m.into(), &(d.distal + d.fixation));
    let span = pose.position + arm - p;
    let n = span.norm();
    if n.re <= 1e-12 {
        return None;
    }
    let e = span / n;
    let j = stack(&e, &arm.cross(&e));
    let length = n + dual(muscle.fixed_path_length_m, d.fixed_length);
    Some((length, j.dot(&twist.as_vector()), -j))
}

/// Path length, speed and unit wrench (about A's origin, in B) of a wrapped muscle's `path`, in
/// dual numbers, with everything fixed to A (its points and cylinder centre in A) moved by a
/// fixation offset `ε δ` (in A), and its fixed length by `ε δL_fixed`. A point `x` of A moved by
/// `εδ` is at `c + R (x + εδ) = c' + R x` with `c' = c + r`, `r = R δ ε`: the moved path at pose
/// `(c, R)` is the unmoved one at the shifted pose `(c', R)`, where A's point at `c'` has the
/// velocity `v' = v + ω × r` and the wrench's moment is about `c'`. So
///
/// ```text
///   (L_mt, dL_mt/dt, [f; m']) = path at (c + r, R) with twist (v + ω × r, ω)     (Eqs. 10-14)
///   w = [f; m' + r × f]                                  (the moment taken back to A's origin)
/// ```
///
/// and the `ε` parts are the exact `δL_mt`, `δL̇_mt` and `δw` (the path's own generic
/// evaluation, [`crate::mechanics::muscle_path::MusclePath::evaluate`], in [`Dual64`]). Points
/// and a cylinder on B do not move: that is what a fixation is. `None` when a spanning piece has
/// zero length.
fn wrapped_path_along(
    path: &crate::mechanics::muscle_path::MusclePath,
    d: &MuscleDirection,
    pose: &Pose<Dual64>,
    twist: &Twist<Dual64>,
) -> Option<(Dual64, Dual64, Vector6<Dual64>)> {
    let r = pose.rotation * d.fixation.map(|x| dual(0.0, x));
    let shifted = Pose {
        position: pose.position + r,
        rotation: pose.rotation,
    };
    let moved = Twist {
        linear: twist.linear + twist.angular.cross(&r),
        angular: twist.angular,
    };
    let st = path.evaluate(&shifted, &moved)?;
    let w = st.unit_wrench();
    let force: Vector3<Dual64> = w.fixed_rows::<3>(0).into_owned();
    let moment = w.fixed_rows::<3>(3) + r.cross(&force);
    Some((
        st.length + dual(0.0, d.fixed_length),
        st.speed,
        stack(&force, &moment),
    ))
}

/// The path of `muscle` (`path`, built from it) along `d`: [`wrapped_path_along`] for a wrapped
/// muscle (which moves only through its fixation and fixed length: its load points are refused,
/// [`refuse_wrapped_points`]), else [`straight_path_along`].
fn path_along(
    muscle: &crate::config::model::ResolvedMuscle,
    path: &crate::mechanics::muscle_path::MusclePath,
    d: &MuscleDirection,
    pose: &Pose<Dual64>,
    twist: &Twist<Dual64>,
) -> Option<(Dual64, Dual64, Vector6<Dual64>)> {
    if muscle.wrapped_path.is_some() {
        wrapped_path_along(path, d, pose, twist)
    } else {
        straight_path_along(muscle, d, pose, twist)
    }
}

/// `M du/dt + C u - G` (Eqs. 5-8, general centre of mass; the formulas of
/// [`crate::mechanics::rigid_body::MassProperties`]) with the mass and the centre of mass `r_c`
/// (in A) in dual numbers:
///
/// ```text
///   r = R r_c,   I_O = R I_c Rᵀ + m (|r|² E - r rᵀ)
///   [ m (dv/dt - r × dω/dt + ω × (ω × r) - g) ;  m r × (dv/dt - g) + I_O dω/dt + ω × (I_O ω) ]
/// ```
fn body_wrench(
    mass: Dual64,
    com: &Vector3<Dual64>,
    inertia_com: &Matrix3<f64>,
    pose: &Pose<Dual64>,
    twist: &Twist<Dual64>,
    accel: &Acceleration<Dual64>,
    gravity: &Vector3<f64>,
) -> Vector6<Dual64> {
    let rot = pose.rotation.to_rotation_matrix().into_inner();
    let r = rot * com;
    let io = rot * inertia_com.map(Dual64::from_re) * rot.transpose()
        + (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * mass;
    let g = lift3(gravity);
    let w = twist.angular;
    let linear = (accel.linear - r.cross(&accel.angular) + w.cross(&w.cross(&r)) - g) * mass;
    let angular = r.cross(&(accel.linear - g)) * mass + io * accel.angular + w.cross(&(io * w));
    stack(&linear, &angular)
}

/// Refuse moving the load points of a wrapped muscle (its path is the whole point list and the
/// surface, not the two points [`straight_path_along`] moves); a fixation offset moves its A
/// side ([`wrapped_path_along`]).
fn refuse_wrapped_points(
    muscle: &crate::config::model::ResolvedMuscle,
    d: &MuscleDirection,
    parameter: &str,
) -> Result<(), Error> {
    if muscle.wrapped_path.is_some() && d.moves_load_points() {
        return Err(refused(
            parameter,
            format!(
                "it moves the load points of '{}', whose path wraps (exact derivatives of a \
                 wrapped path with respect to its points are not implemented)",
                muscle.name
            ),
        ));
    }
    Ok(())
}

/// `muscle`'s constant partials at `(input, states)`, or the refusal of `parameter` when its law
/// gives none.
fn constant_partials(
    muscle: &crate::mechanics::inverse::Muscle,
    input: &MuscleInput,
    states: &[f64],
    parameter: &str,
) -> Result<crate::muscle::ConstantPartials, Error> {
    muscle.law.constant_partials(input, states).ok_or_else(|| {
        refused(
            parameter,
            format!(
                "the law '{}' of '{}' gives no exact partials with respect to its constants",
                muscle.law.kind(),
                muscle.name
            ),
        )
    })
}

/// `muscle`'s law partials at `(input, states)`, or the refusal of `parameter` when its law gives
/// none.
fn law_partials(
    muscle: &crate::mechanics::inverse::Muscle,
    input: &MuscleInput,
    states: &[f64],
    parameter: &str,
) -> Result<crate::muscle::LawPartials, Error> {
    muscle.law.law_partials(input, states).ok_or_else(|| {
        refused(
            parameter,
            format!(
                "the law '{}' of '{}' gives no exact partials with respect to its parameters",
                muscle.law.kind(),
                muscle.name
            ),
        )
    })
}

fn refused(parameter: &str, reason: String) -> Error {
    Error::Usage(format!(
        "no exact local sensitivity for parameter '{parameter}': {reason}"
    ))
}

/// Leg forces and muscle tensions at sample `s` of the planned path of `exp` (inverse dynamics,
/// algebraic muscle states in equilibrium, as [`runner::solve_sample`]) with their exact
/// derivatives along `dir`. `parameter` names the direction in a refusal.
///
/// # Errors
/// [`Error::Usage`] for a law without constant partials or with differential states, or load
/// points of a wrapped muscle that move; [`Error::Numerical`] where the sample itself fails.
pub fn sample_derivative(
    exp: &Experiment,
    mech: &Mechanism,
    s: &Sample,
    dir: &Direction,
    parameter: &str,
) -> Result<SampleDerivative, Error> {
    let state = exp.path.state(s.action, s.time);
    let pose = lift_pose(&state.pose);
    let twist = lift_twist(&state.twist);
    let accel = lift_accel(&state.accel);
    let Some(platform) = mech.actuation.stewart() else {
        return Err(Error::Numerical(crate::error::NumericalError::Other {
            time: s.time,
            reason: "local sensitivities are of Stewart leg forces; the robot is a serial arm"
                .into(),
        }));
    };
    let geo = &platform.geometry;
    let jacobian = leg_kinematics(
        |i| dual3(&geo.base[i], &dir.base[i]),
        |i| dual3(&geo.platform[i], &dir.platform[i]),
        &pose,
    )
    .jacobian;
    let body = &mech.body;
    let mut rhs = body_wrench(
        dual(body.mass, dir.body_mass),
        &dual3(&body.com, &dir.body_com),
        &body.inertia_com,
        &pose,
        &twist,
        &accel,
        &mech.gravity,
    );
    let states = mech
        .initial_muscle_states(s.time, &state.pose, &state.twist)
        .map_err(|f| runner::pose_fault(exp, s.time, f))?;
    let mut offset = 0;
    let mut muscle_forces = Vec::with_capacity(mech.muscles.len());
    for (k, (muscle, d)) in mech.muscles.iter().zip(&dir.muscles).enumerate() {
        let resolved = &exp.model.muscles[k];
        let degenerate = || {
            runner::pose_fault(
                exp,
                s.time,
                crate::mechanics::inverse::PoseFault::DegenerateMuscle(k),
            )
        };
        // Path length, speed and unit wrench, with the load points in dual numbers.
        let (length, speed, wrench) = if d.moves_points() {
            refuse_wrapped_points(resolved, d, parameter)?;
            path_along(resolved, &muscle.path, d, &pose, &twist).ok_or_else(degenerate)?
        } else {
            let st = muscle.path.evaluate(&pose, &twist).ok_or_else(degenerate)?;
            (
                st.length + dual(0.0, d.fixed_length),
                st.speed,
                st.unit_wrench(),
            )
        };
        let info = muscle.law.states();
        let n = info.len();
        let x = &states[offset..offset + n];
        offset += n;
        if let Some(st) = info.iter().find(|i| i.kind == StateKind::Differential) {
            return Err(refused(
                parameter,
                format!(
                    "the law '{}' of '{}' has the differential state '{}' (inverse runs refuse it)",
                    muscle.law.kind(),
                    muscle.name,
                    st.name
                ),
            ));
        }
        let input = MuscleInput {
            length: length.re,
            speed: speed.re,
            excitation: muscle.excitation.at(s.time),
        };
        let out = muscle.law.evaluate(&input, x);
        let moves_constants = d.constants != [0.0; 4];
        let partials = if moves_constants {
            Some(constant_partials(muscle, &input, x, parameter)?)
        } else {
            None
        };
        let law = if d.moves_law() {
            Some(law_partials(muscle, &input, x, parameter)?)
        } else {
            None
        };
        let dc = |row: &[f64; 4]| {
            row.iter()
                .zip(&d.constants)
                .map(|(a, b)| a * b)
                .sum::<f64>()
        };
        // Algebraic states: δx from the implicit-function theorem, ∂g/∂x δx = -(...).
        let dx: Vec<f64> = if n == 0 {
            Vec::new()
        } else {
            let jac = muscle.law.state_jacobian(&input, x);
            let gx = nalgebra::DMatrix::from_fn(n, n, |i, j| jac.d_states[i][j]);
            let b = nalgebra::DVector::from_fn(n, |i, _| {
                -(jac.d_length[i] * length.eps
                    + jac.d_speed[i] * speed.eps
                    + partials.as_ref().map_or(0.0, |p| dc(&p.residuals[i]))
                    + law.as_ref().map_or(0.0, |p| d.law_term(&p.residuals[i])))
            });
            let solved = gx.lu().solve(&b).ok_or_else(|| {
                Error::Numerical(crate::error::NumericalError::Other {
                    time: s.time,
                    reason: format!(
                        "the fibre equilibrium of '{}' is singular (∂g/∂x not invertible)",
                        muscle.name
                    ),
                })
            })?;
            solved.iter().copied().collect()
        };
        let d_tension = out.d_tension_d_length * length.eps
            + out.d_tension_d_speed * speed.eps
            + out
                .d_tension_d_states
                .iter()
                .zip(&dx)
                .map(|(a, b)| a * b)
                .sum::<f64>()
            + partials.as_ref().map_or(0.0, |p| dc(&p.tension))
            + law.as_ref().map_or(0.0, |p| d.law_term(&p.tension));
        let tension = dual(out.tension, d_tension);
        rhs -= wrench * tension;
        muscle_forces.push(tension);
    }
    let leg_forces = jacobian.transpose().lu().solve(&rhs).ok_or_else(|| {
        runner::pose_fault(
            exp,
            s.time,
            crate::mechanics::inverse::PoseFault::SingularJacobian,
        )
    })?;
    Ok(SampleDerivative {
        leg_forces,
        muscle_forces,
    })
}

/// Which maximum a peak is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scope {
    /// At checkpoint `k` (0-based, declaration order).
    Checkpoint(usize),
    /// Over action `k` (0-based).
    Action(usize),
}

/// Rod (largest `|F_a,i|`) or muscle (largest `f_k`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Force {
    /// The largest leg force magnitude.
    Rod,
    /// The largest muscle tension.
    Muscle,
}

/// A peak of a run: its value, where it is, and the entries that tie with it.
#[derive(Debug, Clone, PartialEq)]
pub struct Peak {
    /// Which maximum.
    pub scope: Scope,
    /// Of which force.
    pub force: Force,
    /// Its value (N).
    pub value: f64,
    /// The arg-max: index into the run's samples, and the leg or muscle (0-based).
    pub at: (usize, usize),
    /// The other entries within [`TIE_TOLERANCE`] of the maximum (sample, leg or muscle). The
    /// peak is differentiable along a direction only if every one of them has the arg-max's
    /// derivative (a maximum of functions with equal values has one-sided derivatives
    /// `max dᵢ` and `min dᵢ`): the same leg at a repeated pose, for example.
    pub ties: Vec<(usize, usize)>,
}

/// What a peak is taken over at one sample: its time, action, leg forces and tensions.
#[derive(Debug, Clone, PartialEq)]
pub struct PeakSample {
    /// Time (s).
    pub time: f64,
    /// 0-based action.
    pub action: usize,
    /// Leg forces (N).
    pub leg_forces: Vector6<f64>,
    /// Tensions (N), per muscle.
    pub muscle_forces: Vec<f64>,
}

/// The peak samples of an inverse run.
fn peak_samples(series: &SampleSeries) -> Vec<PeakSample> {
    series
        .samples
        .iter()
        .map(|r| PeakSample {
            time: r.time,
            action: r.action,
            leg_forces: r.leg_forces,
            muscle_forces: r.muscle_forces.clone(),
        })
        .collect()
}

/// The peak of `force` over `which` (indices into `samples`).
fn peak_of(samples: &[PeakSample], which: &[usize], force: Force, scope: Scope) -> Option<Peak> {
    let entries: Vec<(usize, usize, f64)> = which
        .iter()
        .flat_map(|&i| {
            let s = &samples[i];
            let values: Vec<f64> = match force {
                Force::Rod => s.leg_forces.iter().map(|f| f.abs()).collect(),
                Force::Muscle => s.muscle_forces.clone(),
            };
            values.into_iter().enumerate().map(move |(j, v)| (i, j, v))
        })
        .collect();
    let mut best: Option<(usize, usize, f64)> = None;
    for &(i, j, v) in &entries {
        if best.is_none_or(|b| v > b.2) {
            best = Some((i, j, v));
        }
    }
    let (bi, bj, bv) = best?;
    let ties = entries
        .iter()
        .filter(|&&(i, j, v)| (i, j) != (bi, bj) && (v - bv).abs() <= TIE_TOLERANCE * bv.abs())
        .map(|&(i, j, _)| (i, j))
        .collect();
    Some(Peak {
        scope,
        force,
        value: bv,
        at: (bi, bj),
        ties,
    })
}

/// Every peak of a run: rod then muscle at each checkpoint, then in each action.
pub fn peaks(exp: &Experiment, series: &SampleSeries) -> Vec<Peak> {
    peaks_of(exp, &peak_samples(series), &series.checkpoint_samples)
}

/// [`peaks`] over `samples`, with the checkpoints at `checkpoints` (indices into `samples`).
pub fn peaks_of(exp: &Experiment, samples: &[PeakSample], checkpoints: &[usize]) -> Vec<Peak> {
    let mut out = Vec::new();
    let mut scopes: Vec<(Scope, Vec<usize>)> = checkpoints
        .iter()
        .enumerate()
        .map(|(k, &i)| (Scope::Checkpoint(k), vec![i]))
        .collect();
    for k in 0..exp.path.actions.len() {
        let idx = (0..samples.len())
            .filter(|&i| samples[i].action == k)
            .collect();
        scopes.push((Scope::Action(k), idx));
    }
    for (scope, idx) in scopes {
        for force in [Force::Rod, Force::Muscle] {
            out.extend(peak_of(samples, &idx, force, scope));
        }
    }
    out
}

/// The carrier of each peak and the entries that tie with it (`leg 5 at t = 4.5 s`,
/// `;`-separated), for [`Table::carriers`].
fn carriers(exp: &Experiment, peaks: &[Peak], samples: &[PeakSample]) -> Vec<(String, String)> {
    peaks
        .iter()
        .map(|p| {
            let ties: Vec<String> = p
                .ties
                .iter()
                .map(|&(i, j)| format!("{} at t = {} s", p.carrier(exp, j), samples[i].time))
                .collect();
            (p.carrier(exp, p.at.1), ties.join("; "))
        })
        .collect()
}

impl Peak {
    /// `peak rod force at stretch-20mm`, `peak muscle force in action 2 (translate Y)`.
    pub fn name(&self, exp: &Experiment) -> String {
        let force = match self.force {
            Force::Rod => "peak rod force",
            Force::Muscle => "peak muscle force",
        };
        match self.scope {
            Scope::Checkpoint(k) => format!("{force} at {}", exp.checkpoints[k].name),
            Scope::Action(k) => format!(
                "{force} in action {} ({})",
                k + 1,
                exp.path.actions[k].label
            ),
        }
    }

    /// The leg (`leg 5`) or muscle carrying an entry.
    fn carrier(&self, exp: &Experiment, entry: usize) -> String {
        match self.force {
            Force::Rod => format!("leg {}", entry + 1),
            Force::Muscle => exp.model.muscles[entry].name.clone(),
        }
    }

    /// The value of the same peak in another run of the same path (for a finite difference).
    fn value_in(&self, exp: &Experiment, series: &SampleSeries) -> Option<f64> {
        peaks(exp, series)
            .into_iter()
            .find(|p| p.scope == self.scope && p.force == self.force)
            .map(|p| p.value)
    }
}

/// A parameter of a sensitivity table: its derivative direction and how to perturb it.
pub struct Parameter<'a> {
    /// Label (`lts[bifemsh_r]`, `F0`).
    pub label: String,
    /// What it is, for the table.
    pub what: String,
    /// Unit of the parameter (`1` for a factor, `mm`, `deg`, `kg`, `N`).
    pub unit: String,
    /// Nominal value (1 for a factor, 0 for an offset).
    pub nominal: f64,
    /// Whether it is a factor on positive quantities, so that the elasticity
    /// `d ln peak / d ln p = (1 / peak) d peak / d v` at `v = 1` is defined.
    pub factor: bool,
    /// The derivative of the constants with respect to it.
    pub direction: Direction,
    /// Central-difference step `h` in the parameter's unit ([`FACTOR_STEP`], [`OFFSET_STEP`]).
    pub step: f64,
    /// The experiment at the value `nominal + delta`, for the finite-difference column.
    pub perturbed: Box<dyn Fn(f64) -> Result<Experiment, String> + Sync + 'a>,
}

/// Central-difference step of a factor (`1 ± 1e-6`). The truncation error `h² f‴/6` relative
/// to `f′` is about `(h/ε)² 120/6` for a tenth-power curve whose argument moves `1/ε` times
/// faster than the factor (`L_ts` against the fibre stretch `L_mt - L_ts`, `ε ≈ 1/20`): 1e-8;
/// the round-off `~1e-15 peak / h` stays near 1e-9 of a typical derivative.
pub const FACTOR_STEP: f64 = 1e-6;

/// Central-difference step of an offset, in its unit (`± 1e-4` mm, deg, N or kg): a step of
/// 1e-4 mm against curvature lengths of tens of mm keeps the truncation near 1e-9; 1e-6 mm made
/// the round-off 3e-6 of a 0.05 N/mm derivative (measured).
pub const OFFSET_STEP: f64 = 1e-4;

/// Relative difference above which the derivatives of two tied entries differ (the peak is
/// then not differentiable along the direction). Tied entries at one pose have equal
/// derivatives to round-off, about 1e-12 relative.
pub const TIE_DERIVATIVE_TOLERANCE: f64 = 1e-6;

/// One cell of a table: a peak's derivative with respect to one parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// The exact derivative (N per unit of the parameter); `None` for a tie.
    pub derivative: Option<f64>,
    /// Whether the peak ties with an entry of another derivative: not differentiable along this
    /// parameter (its one-sided derivatives differ), so no derivative is given.
    pub tie: bool,
    /// The central difference `(peak(v + h) - peak(v - h)) / 2h`, `h` = [`Parameter::step`]; `None`
    /// when a perturbed run failed.
    pub central_difference: Option<f64>,
    /// The level (N per unit of the parameter) below which two derivatives of the peak cannot
    /// be told apart: 0 for an inverse run (round-off only), `rtol · peak` for a forward one
    /// (its derivatives carry the solver's error).
    pub resolution: f64,
}

/// The derivatives of every peak of a run with respect to every parameter.
#[derive(Debug, Clone)]
pub struct Table {
    /// How the derivatives and the central differences were computed (the Markdown's first
    /// paragraph).
    pub header: String,
    /// `peak rod force at stretch-20mm`, ...
    pub peak_names: Vec<String>,
    /// The peaks.
    pub peaks: Vec<Peak>,
    /// The carrier of each peak (`leg 5`, `bifemsh_r`) and the entries that tie with it
    /// (`leg 5 at t = 4.5 s`, `;`-separated; empty when none).
    pub carriers: Vec<(String, String)>,
    /// Label, what, unit, factor, per parameter.
    pub parameters: Vec<(String, String, String, bool)>,
    /// `cells[peak][parameter]`.
    pub cells: Vec<Vec<Cell>>,
}

/// Refuse anything but an inverse experiment for [`table`] (and the report's table, which
/// scales parameter groups by dual numbers through inverse dynamics); a forward experiment's
/// derivatives are [`forward::table`]'s (`reductio sensitivity STUDY.yaml`).
pub fn require_inverse(exp: &Experiment) -> Result<(), Error> {
    if exp.analysis != Analysis::Inverse {
        return Err(Error::Usage(format!(
            "'{}' is a forward experiment: this table is computed through inverse dynamics; \
             `reductio sensitivity STUDY.yaml` computes a forward experiment's derivatives \
             through the DAE solve (forward sensitivity equations)",
            exp.name
        )));
    }
    Ok(())
}

/// The derivatives of every peak of the inverse run of `exp` (every checkpoint, and every
/// action when `actions`) with respect to each parameter, with the central-difference column.
///
/// # Errors
/// [`Error::Usage`] for a forward experiment or a refused parameter (see the module docs);
/// [`Error::Numerical`] when the nominal run fails.
pub fn table(exp: &Experiment, parameters: &[Parameter], actions: bool) -> Result<Table, Error> {
    require_inverse(exp)?;
    let series = if actions {
        runner::run_inverse(exp, |_, _| {})?
    } else {
        runner::run_checkpoints(exp)?
    };
    let peaks: Vec<Peak> = peaks(exp, &series)
        .into_iter()
        .filter(|p| actions || matches!(p.scope, Scope::Checkpoint(_)))
        .collect();
    let mech = runner::mechanism(exp);
    let sample_of = |i: usize| {
        let r = &series.samples[i];
        Sample {
            time: r.time,
            action: r.action,
        }
    };
    use rayon::prelude::*;
    let columns: Vec<Vec<Cell>> = parameters
        .par_iter()
        .map(|p| -> Result<Vec<Cell>, Error> {
            let mut exact: Vec<(usize, SampleDerivative)> = Vec::new();
            let fd_runs: Vec<Option<(Experiment, SampleSeries)>> = [p.step, -p.step]
                .iter()
                .map(|&h| {
                    let e = (p.perturbed)(h).ok()?;
                    let run = if actions {
                        runner::run_inverse(&e, |_, _| {}).ok()?
                    } else {
                        runner::run_checkpoints(&e).ok()?
                    };
                    Some((e, run))
                })
                .collect();
            let mut cells = Vec::with_capacity(peaks.len());
            for peak in &peaks {
                let mut entry = |(i, j): (usize, usize)| -> Result<f64, Error> {
                    let at = match exact.iter().position(|(k, _)| *k == i) {
                        Some(at) => at,
                        None => {
                            let d = sample_derivative(
                                exp,
                                &mech,
                                &sample_of(i),
                                &p.direction,
                                &p.label,
                            )?;
                            exact.push((i, d));
                            exact.len() - 1
                        }
                    };
                    let d = &exact[at].1;
                    Ok(match peak.force {
                        Force::Rod => {
                            let f = d.leg_forces[j];
                            f.eps * f.re.signum()
                        }
                        Force::Muscle => d.muscle_forces[j].eps,
                    })
                };
                let first = entry(peak.at)?;
                let mut tie = false;
                for &t in &peak.ties {
                    let other = entry(t)?;
                    let scale = first.abs().max(other.abs());
                    if (first - other).abs() > TIE_DERIVATIVE_TOLERANCE * scale {
                        tie = true;
                    }
                }
                let derivative = (!tie).then_some(first);
                let central_difference = match (&fd_runs[0], &fd_runs[1]) {
                    (Some((ep, rp)), Some((em, rm))) => {
                        match (peak.value_in(ep, rp), peak.value_in(em, rm)) {
                            (Some(a), Some(b)) => Some((a - b) / (2.0 * p.step)),
                            _ => None,
                        }
                    }
                    _ => None,
                };
                cells.push(Cell {
                    derivative,
                    tie,
                    central_difference,
                    resolution: 0.0,
                });
            }
            Ok(cells)
        })
        .collect::<Result<_, _>>()?;
    let cells = (0..peaks.len())
        .map(|q| columns.iter().map(|c| c[q].clone()).collect())
        .collect();
    Ok(Table {
        header: format!(
            "Exact derivatives of the peak forces (forward-mode dual numbers through inverse \
             dynamics, Eqs. 3-14, and the muscle laws; algebraic fibre states by the \
             implicit-function theorem) at the nominal parameters, against central differences \
             with a step of {FACTOR_STEP:e} (a factor) or {OFFSET_STEP:e} (an offset, in its \
             unit). The elasticity is `d ln peak / d ln p` (factor parameters only; an offset of \
             a coordinate has no scale). A peak with another entry within a relative \
             {TIE_TOLERANCE:e} of it whose derivative differs is a TIE: not differentiable, no \
             derivative given.\n"
        ),
        peak_names: peaks.iter().map(|p| p.name(exp)).collect(),
        carriers: carriers(exp, &peaks, &peak_samples(&series)),
        parameters: parameters
            .iter()
            .map(|p| (p.label.clone(), p.what.clone(), p.unit.clone(), p.factor))
            .collect(),
        peaks,
        cells,
    })
}

/// Shortest round-trip text of an optional number (empty when absent).
fn num(x: Option<f64>) -> String {
    x.map_or(String::new(), |v| format!("{v}"))
}

impl Table {
    /// The elasticity `d ln peak / d ln p` of a cell (factor parameters, non-zero peak).
    pub fn elasticity(&self, peak: usize, parameter: usize, of: Option<f64>) -> Option<f64> {
        let value = self.peaks[peak].value;
        (self.parameters[parameter].3 && value != 0.0)
            .then_some(of?)
            .map(|d| d / value)
    }

    /// The table as CSV, one row per peak and parameter (numbers in shortest round-trip form):
    /// `peak,carrier,tie,peak_n,parameter,unit,derivative_n_per_unit,elasticity,
    /// central_difference_n_per_unit,central_difference_elasticity,relative_difference`.
    pub fn csv(&self) -> String {
        let mut out = String::from(
            "peak,carrier,tie_with,peak_n,parameter,unit,status,derivative_n_per_unit,elasticity,\
             central_difference_n_per_unit,central_difference_elasticity,relative_difference\n",
        );
        for (q, name) in self.peak_names.iter().enumerate() {
            let (carrier, tie) = &self.carriers[q];
            for (p, (label, _, unit, _)) in self.parameters.iter().enumerate() {
                let c = &self.cells[q][p];
                let _ = writeln!(
                    out,
                    "{name},{carrier},{tie},{},{label},{unit},{},{},{},{},{},{}",
                    self.peaks[q].value,
                    if c.tie { "tie" } else { "exact" },
                    num(c.derivative),
                    num(self.elasticity(q, p, c.derivative)),
                    num(c.central_difference),
                    num(self.elasticity(q, p, c.central_difference)),
                    num(c.relative_difference()),
                );
            }
        }
        out
    }
}

impl Cell {
    /// `|exact - central| / max(|exact|, |central|, resolution)` (0 when all are 0).
    pub fn relative_difference(&self) -> Option<f64> {
        let (a, b) = (self.derivative?, self.central_difference?);
        let scale = a.abs().max(b.abs()).max(self.resolution);
        Some(if scale == 0.0 {
            0.0
        } else {
            (a - b).abs() / scale
        })
    }
}

/// The parameters of a study file, one per scalar draw (a shared parameter is one, a per-muscle
/// parameter one per muscle), at their nominal values (factor 1, offset 0), in the unit the file
/// writes them in (a factor: `1`; an offset: N, mm, deg or kg). The finite-difference column
/// perturbs them through [`Study::patient`], as a Monte Carlo draw would, independently of the
/// direction built here. A law parameter (`law.KEY`) is a direction in `δθ` of each muscle it
/// lists ([`MuscleDirection::law`]), in its registry unit; the central difference of its offset
/// steps by [`FACTOR_STEP`] (forward: [`forward::FORWARD_FACTOR_STEP`]) times the largest
/// nominal value it moves, since the registry units (`N s/m`, a strain of 0.04) have no common
/// scale.
///
/// # Errors
/// [`Error::Usage`] (exit 2), naming the parameter, for a law parameter that a listed muscle's
/// law does not have (a study built without [`crate::variability::study`]'s checks).
pub fn study_parameters(study: &Study) -> Result<Vec<Parameter<'_>>, Error> {
    let exp = &study.experiment;
    let forward = exp.analysis == Analysis::Forward;
    let nominal = study.nominal_values();
    study
        .scalars
        .iter()
        .enumerate()
        .map(|(index, scalar)| {
            let p = &study.parameters[scalar.parameter];
            let factor = p.mode == Mode::Factor;
            // d(constant)/d(value): the nominal constant for a factor, the unit for an offset.
            let scale = p.target.offset_scale();
            let slope = |x: f64| if factor { x } else { scale };
            let mut dir = Direction::zero(exp);
            // The largest nominal value of a law parameter it moves (for its offset's step).
            let mut law_scale = 0.0f64;
            match p.target {
                Target::Law(key) => {
                    for &k in &scalar.muscles {
                        let m = &exp.model.muscles[k];
                        let law = &m.law;
                        let Some(i) = law.law.parameters.iter().position(|q| q.key == key) else {
                            return Err(refused(
                                &scalar.label,
                                format!(
                                    "the law '{}' of '{}' has no parameter '{key}'",
                                    law.law.name, m.name
                                ),
                            ));
                        };
                        let d = &mut dir.muscles[k].law;
                        d.resize(law.values.len(), 0.0);
                        d[i] = slope(law.values[i]);
                        law_scale = law_scale.max(law.values[i].abs());
                    }
                }
                Target::BodyMass => dir.body_mass = slope(exp.robot.body.mass),
                Target::BodyCom(a) => dir.body_com[a] = slope(exp.robot.body.com[a]),
                Target::Fixation(a) => {
                    for d in &mut dir.muscles {
                        d.fixation[a] = scale;
                    }
                }
                t if t.is_joint() => {
                    // A study's robot is a Stewart platform (checked at load).
                    if let Some(g) = exp.robot.stewart().map(|p| &p.geometry) {
                        for &i in &scalar.joints {
                            match t {
                                Target::BaseJoint(a) => dir.base[i][a] = slope(g.base[i][a]),
                                Target::PlatformJoint(a) => {
                                    dir.platform[i][a] = slope(g.platform[i][a])
                                }
                                Target::BaseRadius => {
                                    dir.base[i] = Vector3::new(0.0, g.base[i].y, g.base[i].z)
                                }
                                _ => {
                                    dir.platform[i] =
                                        Vector3::new(0.0, g.platform[i].y, g.platform[i].z)
                                }
                            }
                        }
                    }
                }
                t => {
                    for &k in &scalar.muscles {
                        let m = &exp.model.muscles[k];
                        let d = &mut dir.muscles[k];
                        let c = &m.parameters;
                        match t {
                            Target::MaxIsometricForce => {
                                d.constants[0] = slope(c.max_isometric_force_n)
                            }
                            Target::OptimalFibreLength => {
                                d.constants[1] = slope(c.optimal_fibre_length_m)
                            }
                            Target::TendonSlackLength => {
                                d.constants[2] = slope(c.tendon_slack_length_m)
                            }
                            Target::PennationAngle => d.constants[3] = slope(c.pennation_angle_rad),
                            Target::FixedPathLength => {
                                d.fixed_length = slope(m.fixed_path_length_m)
                            }
                            Target::Proximal(a) => d.proximal[a] = slope(m.proximal_in_b_m[a]),
                            Target::Distal(a) => d.distal[a] = slope(m.distal_in_a_m[a]),
                            _ => {}
                        }
                    }
                }
            }
            let unit = match (factor, p.target) {
                (true, _) => "1",
                (false, Target::Law(key)) => crate::muscle::registry::LAWS
                    .iter()
                    .flat_map(|l| l.parameters)
                    .find(|q| q.key == key)
                    .map_or("1", |q| q.unit),
                (false, Target::MaxIsometricForce) => "N",
                (false, Target::BodyMass) => "kg",
                (false, Target::PennationAngle) => "deg",
                (false, _) => "mm",
            };
            let nominal_values = nominal.clone();
            Ok(Parameter {
                label: scalar.label.clone(),
                what: format!(
                    "{} {}",
                    if factor { "factor on" } else { "offset of" },
                    p.target.catalogue_name()
                ),
                unit: unit.into(),
                nominal: nominal[index],
                factor,
                step: match (forward, factor) {
                    (false, true) => FACTOR_STEP,
                    (false, false) if law_scale > 0.0 => FACTOR_STEP * law_scale,
                    (false, false) => OFFSET_STEP,
                    (true, true) => forward::FORWARD_FACTOR_STEP,
                    (true, false) if law_scale > 0.0 => forward::FORWARD_FACTOR_STEP * law_scale,
                    (true, false) => forward::FORWARD_OFFSET_STEP,
                },
                direction: dir,
                perturbed: Box::new(move |h| {
                    let mut values = nominal_values.clone();
                    values[index] += h;
                    let patient = study.patient(&values)?;
                    let mut e = study.experiment.clone();
                    e.model = patient.model;
                    e.robot.body = patient.body;
                    if let (Some(g), Some(p)) = (patient.robot, e.robot.stewart_mut()) {
                        p.geometry = g;
                    }
                    Ok(e)
                }),
            })
        })
        .collect()
}

impl Table {
    /// The table as Markdown: per peak, its value and carrier (or the tie), then one row per
    /// parameter with the exact derivative, the elasticity and the central difference.
    pub fn markdown(&self, title: &str, command: &str) -> String {
        let mut md = format!(
            "# {title}\n\nGENERATED by `{command}`; do not edit by hand.\n\n{}",
            self.header
        );
        for (q, name) in self.peak_names.iter().enumerate() {
            let (carrier, tie) = &self.carriers[q];
            let _ = writeln!(
                md,
                "\n## {name}: {:.3} N ({carrier})\n",
                self.peaks[q].value
            );
            if !tie.is_empty() {
                let _ = writeln!(
                    md,
                    "Entries within {TIE_TOLERANCE:e} of the peak: {tie}. Where their derivatives \
                     differ the peak is not differentiable: TIE, no derivative (the central \
                     difference is then between the one-sided ones).\n"
                );
            }
            let _ = writeln!(
                md,
                "| parameter | unit | d peak / d p (N per unit) | elasticity | central difference | elasticity (central) | relative difference |\n|---|---|---|---|---|---|---|"
            );
            for (p, (label, _, unit, _)) in self.parameters.iter().enumerate() {
                let c = &self.cells[q][p];
                let g = |x: Option<f64>| x.map_or("-".into(), |v| format!("{v:.6e}"));
                let exact = if c.tie {
                    "TIE".to_string()
                } else {
                    g(c.derivative)
                };
                let _ = writeln!(
                    md,
                    "| {label} | {unit} | {exact} | {} | {} | {} | {} |",
                    g(self.elasticity(q, p, c.derivative)),
                    g(c.central_difference),
                    g(self.elasticity(q, p, c.central_difference)),
                    c.relative_difference()
                        .map_or("-".into(), |v| format!("{v:.1e}"))
                );
            }
        }
        md
    }
}

/// What `reductio sensitivity` wrote.
#[derive(Debug)]
pub struct Written {
    /// The files (`sensitivity.csv`, `sensitivity.md`).
    pub files: Vec<std::path::PathBuf>,
    /// The table.
    pub table: Table,
}

/// `reductio sensitivity STUDY.yaml --out DIR`: the exact derivatives of every checkpoint and
/// per-action peak of the study's nominal experiment with respect to every declared parameter
/// (one per scalar draw), written as `DIR/sensitivity.csv` and `DIR/sensitivity.md`.
///
/// # Errors
/// [`Error::Input`] for a bad study file or an output over an input; [`Error::Usage`] for a
/// parameter without an exact derivative (named); [`Error::Numerical`] when the nominal run
/// fails; [`Error::Output`] when a file cannot be written.
pub fn run_study(
    study_file: &std::path::Path,
    out_dir: &std::path::Path,
    command: &str,
) -> Result<Written, Error> {
    let study = crate::variability::study::load_sensitivity_study(study_file)?;
    let outputs = vec![
        out_dir.join("sensitivity.csv"),
        out_dir.join("sensitivity.md"),
    ];
    let mut inputs = study.experiment.input_files();
    inputs.push(&study.file);
    crate::output::refuse_overwrite(&outputs, &inputs)?;
    let parameters = study_parameters(&study)?;
    let table = match study.experiment.analysis {
        Analysis::Forward => forward::table(&study.experiment, &parameters, true)?,
        Analysis::Inverse => table(&study.experiment, &parameters, true)?,
    };
    crate::output::ensure_dir(out_dir)?;
    crate::output::write_atomic(&outputs[0], table.csv().as_bytes())?;
    let title = format!(
        "Exact local sensitivities of `{}` (study `{}`)",
        study.experiment.name, study.name
    );
    crate::output::write_atomic(&outputs[1], table.markdown(&title, command).as_bytes())?;
    Ok(Written {
        files: outputs,
        table,
    })
}
