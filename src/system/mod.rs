//! The assembled robot-musculoskeletal system as one semi-explicit DAE (Kane's equation, Eq. 3),
//! for forward dynamics. Solvers see it only through [`crate::dae::DaeProblem`].
//!
//! Unknowns (n = 25 + the muscle-law states, [`DaeProblem::size`]):
//!
//! ```text
//!   y = [ c (3) | q (4) | v (3) | ω (3) | w = du/dt (6) | F_a (6) | x (muscle states) ]
//!         diff.   diff.   diff.   diff.   algebraic        algebraic  per law
//!
//!   c' = v
//!   q' = ½ (0, ω) ⊗ q                       unit quaternion of R (B from A), ω in B
//!   u' = w                                   u = [v; ω]
//!   0  = M(q) w + C(q,u) u - Jᵀ(q) F_a - G(q) - F_m(q,u)      Kane, Eq. 3
//!   0  = drive(t, q, u, w, F_a)              one of the drive modes below
//!   m_j x_j' = g_j(L_mt, L_mt', x, e(t))      the laws' states, m_j = 1 or 0 per `StateKind`
//! ```
//!
//! The muscle states are the laws' states concatenated in muscle order
//! ([`Mechanism::state_count`]); `F_m` depends on them through the tensions.
//!
//! Drive modes ([`Drive`]):
//! - prescribed leg lengths: the constraint `L(q) = L_ref(t)` at acceleration level with
//!   Baumgarte stabilisation, `L'' - L_ref'' + 2Ω (L' - L_ref') + Ω² (L - L_ref) = 0`, so the
//!   system is index 1 (the block `[[M, -Jᵀ], [J, 0]]` is regular while J is);
//! - a leg servo: `F_a = sat(K_p (L_ref - L) + K_d (L_ref' - L'))`, saturated at the leg force
//!   limit, as a robot's position controller;
//! - given leg forces: `F_a = F(t)` from a table (for example an inverse-dynamics timeseries.csv).
//!
//! The Jacobian is exact: the residual is generic over the scalar and evaluated in forward-mode
//! dual numbers, one column at a time (see [`crate::scalar`]).

use crate::dae::{DaeProblem, Segment};
use crate::mechanics::inverse::Mechanism;
use crate::mechanics::pose::{Pose, Twist};
use crate::mechanics::stewart::{leg_kinematics, LegKinematics, StewartGeometry};
use crate::muscle::{MuscleInput, PerState, StateKind, INLINE_STATES};
use crate::path::PlannedPath;
use crate::scalar::Scalar;
use nalgebra::{DMatrix, Quaternion, UnitQuaternion, Vector3, Vector6};
use num_dual::Dual64;

pub use crate::input::LegForceTable;

/// Index of `c` in y.
pub const POSITION: usize = 0;
/// Index of the quaternion `(w, x, y, z)` in y.
pub const QUATERNION: usize = 3;
/// Index of `v` in y.
pub const VELOCITY: usize = 7;
/// Index of `ω` in y.
pub const ANGULAR_VELOCITY: usize = 10;
/// Index of `w = du/dt` in y.
pub const ACCELERATION: usize = 13;
/// Index of the leg forces in y.
pub const LEG_FORCE: usize = 19;
/// Index of the first muscle-law state in y (the number of unknowns without muscle states).
pub const MUSCLE_STATE: usize = 25;

/// How the legs are driven.
#[derive(Debug, Clone, PartialEq)]
pub enum Drive {
    /// Leg lengths follow the inverse kinematics of the planned path; leg forces are unknowns.
    PrescribedLegs {
        /// Baumgarte rate Ω (rad/s), > 0: constraint errors decay like exp(-Ω t).
        baumgarte_rate: f64,
    },
    /// PD control of each leg's length with force saturation.
    Servo {
        /// Proportional gain (N/m).
        kp: f64,
        /// Derivative gain (N s/m).
        kd: f64,
        /// Saturation (N).
        max_force: f64,
    },
    /// Leg forces given as a function of time.
    LegForces(LegForceTable),
}

/// Fraction of the force limit up to which the servo's saturation is exactly linear.
pub const SATURATION_KNEE: f64 = 0.9;

/// The servo's saturation: exactly `x` for `|x| <= 0.9 F`, then a C¹ exponential approach to
/// `±F` (N):
///
/// ```text
///   sat(x) = x                                         |x| <= a,  a = 0.9 F
///   sat(x) = sign(x) (F - (F - a) exp(-(|x| - a) / (F - a)))   otherwise
/// ```
///
/// A hard clamp would put a kink in the residual that stalls a stiff solver (seen here: 9694
/// error-test failures with the clamp); this keeps the first derivative continuous.
pub fn soft_saturation<T: Scalar>(x: T, limit: f64) -> T {
    let a = T::cst(SATURATION_KNEE * limit);
    let span = T::cst((1.0 - SATURATION_KNEE) * limit);
    let mag = x.abs();
    if mag <= a {
        x
    } else {
        let y = T::cst(limit) - span * (-(mag - a) / span).exp();
        if x.re() < 0.0 {
            -y
        } else {
            y
        }
    }
}

/// The forward-dynamics DAE of an experiment.
#[derive(Debug)]
pub struct ForwardSystem<'a> {
    /// Robot, body, muscles, gravity.
    pub mechanism: &'a Mechanism,
    /// The Stewart platform's joints: forward dynamics drives legs (a serial arm is refused
    /// when the experiment is loaded).
    pub legs: &'a StewartGeometry,
    /// The planned path (the reference of the prescribed and servo drives, and the start).
    pub path: &'a PlannedPath,
    /// The drive mode.
    pub drive: Drive,
    /// Initial guess of the leg forces (N), for example from inverse dynamics at t = 0.
    pub initial_leg_forces: Vector6<f64>,
}

/// Which smooth piece of the planned path the drive's reference is taken on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PieceChoice {
    /// The piece that contains t ([`PlannedPath::state_at`]: the later one at a breakpoint).
    At,
    /// The piece of this action that contains t ([`PlannedPath::state`]: at the action's
    /// end, its last piece, the left limit).
    InAction(usize),
    /// This piece (an index into [`PlannedPath::pieces`]), whatever t.
    Piece(usize),
}

/// The reference motion of the legs at one time: the inverse kinematics of the planned path's
/// pose, twist and acceleration (m, m/s, m/s²).
#[derive(Debug, Clone, Copy)]
struct LegReference<T: Scalar> {
    length: Vector6<T>,
    rate: Vector6<T>,
    accel: Vector6<T>,
}

/// The legs' joints (Eq. 9) in the residual's scalar: the geometry's constants, or dual numbers
/// `b_i + ε δb_i`, `a_i + ε δa_i` along a joint direction (the forward sensitivities' `f_p`,
/// [`ForwardSystem::add_joint_partials`]).
#[derive(Debug, Clone, Copy)]
struct Joints<T: Scalar> {
    /// `b_i`, in B (m).
    base: [Vector3<T>; 6],
    /// `a_i`, in A (m).
    platform: [Vector3<T>; 6],
}

impl<T: Scalar> Joints<T> {
    /// Lengths, unit vectors and the Jacobian of Eq. 9 at `pose`, with these joints
    /// ([`leg_kinematics`]; with the geometry's constants, the values of
    /// [`StewartGeometry::kinematics`] bit for bit).
    fn kinematics(&self, pose: &Pose<T>) -> LegKinematics<T> {
        leg_kinematics(|i| self.base[i], |i| self.platform[i], pose)
    }
}

/// What the residual takes from the robot at one time, in its scalar: the joints and the
/// drive's reference (on the piece of the path the caller chose).
#[derive(Debug, Clone, Copy)]
struct Frame<T: Scalar> {
    joints: Joints<T>,
    reference: LegReference<T>,
}

impl Frame<f64> {
    /// The frame as constants of `T` (no derivative parts).
    fn lift<T: Scalar>(&self) -> Frame<T> {
        let r = &self.reference;
        Frame {
            joints: Joints {
                base: self.joints.base.each_ref().map(constant3),
                platform: self.joints.platform.each_ref().map(constant3),
            },
            reference: LegReference {
                length: r.length.map(T::cst),
                rate: r.rate.map(T::cst),
                accel: r.accel.map(T::cst),
            },
        }
    }
}

/// `v` as a constant of `T`.
fn constant3<T: Scalar>(v: &Vector3<f64>) -> Vector3<T> {
    v.map(T::cst)
}

/// The state decoded from y.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecodedState<T: Scalar = f64> {
    /// Pose (quaternion normalised).
    pub pose: Pose<T>,
    /// Generalized speeds.
    pub twist: Twist<T>,
    /// Their time derivative.
    pub accel: Twist<T>,
    /// Leg forces (N).
    pub leg_forces: Vector6<T>,
}

/// Decode y into pose, twist, acceleration and leg forces.
pub fn decode<T: Scalar>(y: &[T]) -> DecodedState<T> {
    let v3 = |i: usize| Vector3::new(y[i], y[i + 1], y[i + 2]);
    let q = Quaternion::new(
        y[QUATERNION],
        y[QUATERNION + 1],
        y[QUATERNION + 2],
        y[QUATERNION + 3],
    );
    DecodedState {
        pose: Pose {
            position: v3(POSITION),
            rotation: UnitQuaternion::new_normalize(q),
        },
        twist: Twist {
            linear: v3(VELOCITY),
            angular: v3(ANGULAR_VELOCITY),
        },
        accel: Twist {
            linear: v3(ACCELERATION),
            angular: v3(ACCELERATION + 3),
        },
        leg_forces: Vector6::from_fn(|i, _| y[LEG_FORCE + i]),
    }
}

/// The muscle-law states of y (everything after the leg forces).
pub fn muscle_states<T>(y: &[T]) -> &[T] {
    &y[MUSCLE_STATE.min(y.len())..]
}

/// Encode a state without muscle states into y (length [`MUSCLE_STATE`]).
pub fn encode(pose: &Pose, twist: &Twist, accel: &Twist, leg_forces: &Vector6<f64>) -> Vec<f64> {
    encode_with_states(pose, twist, accel, leg_forces, &[])
}

/// Encode a state into y (length [`MUSCLE_STATE`] + `muscle_states.len()`).
pub fn encode_with_states(
    pose: &Pose,
    twist: &Twist,
    accel: &Twist,
    leg_forces: &Vector6<f64>,
    muscle_states: &[f64],
) -> Vec<f64> {
    let q = pose.rotation.quaternion();
    let mut y = vec![0.0; MUSCLE_STATE + muscle_states.len()];
    y[POSITION..POSITION + 3].copy_from_slice(pose.position.as_slice());
    y[QUATERNION..QUATERNION + 4].copy_from_slice(&[q.w, q.i, q.j, q.k]);
    y[VELOCITY..VELOCITY + 3].copy_from_slice(twist.linear.as_slice());
    y[ANGULAR_VELOCITY..ANGULAR_VELOCITY + 3].copy_from_slice(twist.angular.as_slice());
    y[ACCELERATION..ACCELERATION + 3].copy_from_slice(accel.linear.as_slice());
    y[ACCELERATION + 3..ACCELERATION + 6].copy_from_slice(accel.angular.as_slice());
    y[LEG_FORCE..LEG_FORCE + 6].copy_from_slice(leg_forces.as_slice());
    y[MUSCLE_STATE..].copy_from_slice(muscle_states);
    y
}

impl ForwardSystem<'_> {
    /// The geometry's joints.
    fn joints(&self) -> Joints<f64> {
        Joints {
            base: self.legs.base,
            platform: self.legs.platform,
        }
    }

    /// The piece of the path that holds `segment`'s midpoint (see [`DaeProblem::rhs_on`]).
    pub fn piece_on(&self, segment: Segment) -> PieceChoice {
        PieceChoice::Piece(self.path.piece_at(segment.midpoint()))
    }

    /// The planned leg motion at `t` on the piece `choice` with `joints`: the planned pose,
    /// twist and acceleration are constants, the joints may carry derivative parts.
    fn reference<T: Scalar>(
        &self,
        t: f64,
        choice: PieceChoice,
        joints: &Joints<T>,
    ) -> LegReference<T> {
        let s = match choice {
            PieceChoice::At => self.path.state_at(t),
            PieceChoice::InAction(k) => self.path.state(k, t),
            PieceChoice::Piece(p) => self.path.state_in_piece(p, t),
        };
        let pose = Pose {
            position: constant3(&s.pose.position),
            rotation: UnitQuaternion::new_unchecked(Quaternion::from(
                s.pose.rotation.coords.map(T::cst),
            )),
        };
        let twist = Twist {
            linear: constant3(&s.twist.linear),
            angular: constant3(&s.twist.angular),
        };
        let accel = Twist {
            linear: constant3(&s.accel.linear),
            angular: constant3(&s.accel.angular),
        };
        let legs = joints.kinematics(&pose);
        LegReference {
            length: legs.lengths,
            rate: legs.jacobian * twist.as_vector(),
            accel: legs.length_accelerations(&twist, &accel),
        }
    }

    /// The frame of the geometry's joints at `t` on `choice`, as constants of `T` (the
    /// reference evaluated once in `f64`).
    fn frame<T: Scalar>(&self, t: f64, choice: PieceChoice) -> Frame<T> {
        let joints = self.joints();
        Frame {
            reference: self.reference(t, choice, &joints),
            joints,
        }
        .lift()
    }

    /// The servo's unsaturated force command (N) at a state.
    pub fn servo_command(&self, t: f64, y: &[f64]) -> Option<Vector6<f64>> {
        match self.drive {
            Drive::Servo { kp, kd, .. } => {
                let s = decode(y);
                let legs = self.legs.kinematics(&s.pose);
                let r = self.reference(t, PieceChoice::At, &self.joints());
                let rate = legs.jacobian * s.twist.as_vector();
                Some((r.length - legs.lengths) * kp + (r.rate - rate) * kd)
            }
            _ => None,
        }
    }

    /// Total mechanical energy (J): kinetic + gravitational + elastic energy of the muscles.
    pub fn energy(&self, y: &[f64]) -> f64 {
        let s = decode(y);
        let m = self.mechanism;
        let kinetic = m.body.kinetic_energy(&s.pose, &s.twist);
        let com = s.pose.transform_point(&m.body.com);
        let gravitational = -m.body.mass * m.gravity.dot(&com);
        let x = muscle_states(y);
        let mut offset = 0;
        let mut elastic = 0.0;
        for mu in &m.muscles {
            let n = mu.law.states().len();
            if let Some(p) = mu.path.evaluate(&s.pose, &s.twist) {
                let input = MuscleInput {
                    length: p.length,
                    speed: p.speed,
                    excitation: mu.excitation.at(0.0),
                };
                elastic += mu.law.elastic_energy(&input, &x[offset..offset + n]);
            }
            offset += n;
        }
        kinetic + gravitational + elastic
    }

    /// The residual f(t, y).
    fn residual(&self, t: f64, y: &[f64], f: &mut [f64]) {
        self.residual_in(t, &self.frame(t, PieceChoice::At), y, f);
    }

    /// The exact Jacobian of [`Self::residual_in`], one dual-number column at a time.
    fn jacobian_in(&self, t: f64, choice: PieceChoice, y: &[f64], jac: &mut DMatrix<f64>) {
        let frame = self.frame(t, choice);
        let mut yd: Vec<Dual64> = y.iter().map(|&v| Dual64::from_re(v)).collect();
        let n = y.len();
        let mut fd = vec![Dual64::from_re(0.0); n];
        for j in 0..n {
            yd[j].eps = 1.0;
            self.residual_in(t, &frame, &yd, &mut fd);
            for (i, v) in fd.iter().enumerate() {
                jac[(i, j)] = v.eps;
            }
            yd[j].eps = 0.0;
        }
    }

    /// The residual in any scalar (f64 for values, dual numbers in `y` for the Jacobian, in the
    /// joints for their partials) with the joints and the drive's reference of `frame`.
    fn residual_in<T: Scalar>(&self, t: f64, frame: &Frame<T>, y: &[T], f: &mut [T]) {
        let s = decode(y);
        let half = T::cst(0.5);
        let (w, qv) = (
            y[QUATERNION],
            Vector3::new(y[QUATERNION + 1], y[QUATERNION + 2], y[QUATERNION + 3]),
        );
        let omega = s.twist.angular;
        let qv_dot = (omega * w + omega.cross(&qv)) * half;
        f[POSITION..POSITION + 3].copy_from_slice(s.twist.linear.as_slice());
        f[QUATERNION] = -omega.dot(&qv) * half;
        f[QUATERNION + 1..QUATERNION + 4].copy_from_slice(qv_dot.as_slice());
        f[VELOCITY..VELOCITY + 3].copy_from_slice(s.accel.linear.as_slice());
        f[ANGULAR_VELOCITY..ANGULAR_VELOCITY + 3].copy_from_slice(s.accel.angular.as_slice());

        let mech = self.mechanism;
        let legs = frame.joints.kinematics(&s.pose);
        let x = muscle_states(y);
        let muscles = match mech.muscle_loads(t, &s.pose, &s.twist, x) {
            Ok(m) => m,
            Err(_) => {
                // A degenerate muscle: no defined line of action. NaN makes the solver stop
                // and report the time.
                f[ACCELERATION..].fill(T::cst(f64::NAN));
                return;
            }
        };
        let dynamics = mech.required_wrench(&s.pose, &s.twist, &s.accel, &muscles)
            - legs.jacobian.transpose() * s.leg_forces;
        f[ACCELERATION..ACCELERATION + 6].copy_from_slice(dynamics.as_slice());

        let drive: Vector6<T> = match &self.drive {
            Drive::PrescribedLegs { baumgarte_rate } => {
                let r = &frame.reference;
                let omega_b = T::cst(*baumgarte_rate);
                let rate = legs.jacobian * s.twist.as_vector();
                let accel = legs.length_accelerations(&s.twist, &s.accel);
                accel - r.accel
                    + (rate - r.rate) * (omega_b + omega_b)
                    + (legs.lengths - r.length) * (omega_b * omega_b)
            }
            Drive::Servo { kp, kd, max_force } => {
                let r = &frame.reference;
                let rate = legs.jacobian * s.twist.as_vector();
                let command =
                    (r.length - legs.lengths) * T::cst(*kp) + (r.rate - rate) * T::cst(*kd);
                s.leg_forces - command.map(|c| soft_saturation(c, *max_force))
            }
            Drive::LegForces(table) => {
                let mut given = Vector6::zeros();
                table.forces_at(t, given.as_mut_slice());
                s.leg_forces - given.map(T::cst)
            }
        };
        f[LEG_FORCE..LEG_FORCE + 6].copy_from_slice(drive.as_slice());

        // Muscle-law states: g evaluated at the real parts, lifted with its exact partials.
        let mut offset = 0;
        for (mu, path) in mech.muscles.iter().zip(&muscles.paths) {
            let n = mu.law.states().len();
            if n == 0 {
                continue;
            }
            let xk = &x[offset..offset + n];
            let x_re: PerState = xk.iter().map(|v| v.re()).collect();
            let input = MuscleInput {
                length: path.length.re(),
                speed: path.speed.re(),
                excitation: mu.excitation.at(t),
            };
            let mut g: PerState = smallvec::smallvec![0.0; n];
            mu.law.state_residuals(&input, &x_re, &mut g);
            let jac = mu.law.state_jacobian(&input, &x_re);
            for i in 0..n {
                let mut partials: smallvec::SmallVec<[(f64, T); 2 + INLINE_STATES]> = smallvec::smallvec![
                    (jac.d_length[i], path.length),
                    (jac.d_speed[i], path.speed)
                ];
                partials.extend(jac.d_states[i].iter().copied().zip(xk.iter().copied()));
                f[MUSCLE_STATE + offset + i] = T::chain(g[i], &partials);
            }
            offset += n;
        }
    }
}

impl ForwardSystem<'_> {
    /// Re-solve the algebraic unknowns (accelerations, leg forces and the algebraic muscle
    /// states) of `y` for the drive's reference in `action` at `t`: at the end of an action,
    /// where the planned acceleration jumps, this gives the left limit, while the solver's
    /// output there is the right limit. Newton's method with the exact Jacobian: the mechanical
    /// equations are linear in their unknowns for every drive, the fibre equilibria are not
    /// (a few steps from the solver's output converge; at most eight are taken).
    pub fn algebraic_in_action(&self, action: usize, t: f64, y: &[f64]) -> Vec<f64> {
        let mut y = y.to_vec();
        let differential = self.is_differential();
        let unknowns: Vec<usize> = (ACCELERATION..y.len())
            .filter(|&i| !differential.get(i).copied().unwrap_or(true))
            .collect();
        let n_alg = unknowns.len();
        let mut f = vec![0.0; y.len()];
        let choice = PieceChoice::InAction(action);
        let frame: Frame<f64> = self.frame(t, choice);
        let frame_d: Frame<Dual64> = frame.lift();
        for _ in 0..8 {
            self.residual_in(t, &frame, &y, &mut f);
            let g = nalgebra::DVector::from_iterator(n_alg, unknowns.iter().map(|&i| f[i]));
            let size = g.amax();
            if size < 1e-12 || size.is_nan() {
                // Converged, or NaN (a degenerate pose: leave y for the caller to report).
                break;
            }
            let mut jac = DMatrix::zeros(n_alg, n_alg);
            let mut yd: Vec<Dual64> = y.iter().map(|&v| Dual64::from_re(v)).collect();
            let mut fd = vec![Dual64::from_re(0.0); y.len()];
            for (j, &col) in unknowns.iter().enumerate() {
                yd[col].eps = 1.0;
                self.residual_in(t, &frame_d, &yd, &mut fd);
                for (i, &row) in unknowns.iter().enumerate() {
                    jac[(i, j)] = fd[row].eps;
                }
                yd[col].eps = 0.0;
            }
            let Some(step) = jac.lu().solve(&g) else {
                break;
            };
            let mut largest = 0.0f64;
            for (j, &col) in unknowns.iter().enumerate() {
                y[col] -= step[j];
                largest = largest.max(step[j].abs() / (1.0 + y[col].abs()));
            }
            if largest < 1e-15 {
                break;
            }
        }
        y
    }
}

impl ForwardSystem<'_> {
    /// Re-solve the algebraic entries of a sensitivity `s = ∂y/∂p` in `action` at `t`, as
    /// [`Self::algebraic_in_action`] does for `y` (whose re-solved value `y` must be): the
    /// algebraic rows of the sensitivity equation `M s' = f_y s + f_p` read
    /// `0 = f_y s + f_p`, linear in the algebraic entries `s_a` for the differential ones `s_d`:
    ///
    /// ```text
    ///   f_{y,aa} s_a = -(f_{y,ad} s_d + f_{p,a})
    /// ```
    ///
    /// with `f_y` on the action's piece of the path and `fp = f_p(t, y)`. Returns `false`
    /// (leaving `s`) when `f_{y,aa}` is singular.
    pub fn algebraic_sensitivity_in_action(
        &self,
        action: usize,
        t: f64,
        y: &[f64],
        fp: &[f64],
        s: &mut [f64],
    ) -> bool {
        let n = y.len();
        let differential = self.is_differential();
        let mut jac = DMatrix::zeros(n, n);
        self.jacobian_in(t, PieceChoice::InAction(action), y, &mut jac);
        let alg: Vec<usize> = (0..n).filter(|&i| !differential[i]).collect();
        let a = DMatrix::from_fn(alg.len(), alg.len(), |i, j| jac[(alg[i], alg[j])]);
        let b = nalgebra::DVector::from_fn(alg.len(), |i, _| {
            let row = alg[i];
            let known: f64 = (0..n)
                .filter(|&j| differential[j])
                .map(|j| jac[(row, j)] * s[j])
                .sum();
            -(known + fp[row])
        });
        let Some(sa) = a.lu().solve(&b) else {
            return false;
        };
        for (i, &row) in alg.iter().enumerate() {
            s[row] = sa[i];
        }
        true
    }
}

impl ForwardSystem<'_> {
    /// Add to `col` the partials `∂f/∂p` of the residual at the fixed state `y` (on the piece
    /// `choice`) along a direction of the joints, `δb_i` (`base`, in B) and `δa_i`
    /// (`platform`, in A), in m per unit of the parameter: the residual itself with the joints
    /// in dual numbers, both in the legs at the state's pose (Kane's `Jᵀ F_a`, the drive's
    /// actual lengths and rates) and in the reference (the drive's inverse kinematics of the
    /// planned path). Only Kane's rows and the drive's rows depend on the joints
    /// ([`crate::sensitivity::forward`] has the equations).
    pub fn add_joint_partials(
        &self,
        t: f64,
        choice: PieceChoice,
        y: &[f64],
        base: &[Vector3<f64>; 6],
        platform: &[Vector3<f64>; 6],
        col: &mut [f64],
    ) {
        let zero = Vector3::zeros();
        if base.iter().chain(platform).all(|v| *v == zero) {
            return;
        }
        let nominal = self.joints();
        let dual = |a: &[Vector3<f64>; 6], d: &[Vector3<f64>; 6]| -> [Vector3<Dual64>; 6] {
            std::array::from_fn(|i| Vector3::from_fn(|k, _| Dual64::new(a[i][k], d[i][k])))
        };
        let joints = Joints {
            base: dual(&nominal.base, base),
            platform: dual(&nominal.platform, platform),
        };
        let frame = Frame {
            reference: self.reference(t, choice, &joints),
            joints,
        };
        let yd: Vec<Dual64> = y.iter().map(|&v| Dual64::from_re(v)).collect();
        let mut fd = vec![Dual64::from_re(0.0); y.len()];
        self.residual_in(t, &frame, &yd, &mut fd);
        for (c, v) in col.iter_mut().zip(&fd) {
            *c += v.eps;
        }
    }
}

impl DaeProblem for ForwardSystem<'_> {
    /// 25 plus the muscle-law states.
    fn size(&self) -> usize {
        MUSCLE_STATE + self.mechanism.state_count()
    }

    fn is_differential(&self) -> Vec<bool> {
        let muscles = self.mechanism.muscles.iter().flat_map(|m| m.law.states());
        (0..MUSCLE_STATE)
            .map(|i| i < ACCELERATION)
            .chain(muscles.map(|s| s.kind == StateKind::Differential))
            .collect()
    }

    fn initial_time(&self) -> f64 {
        0.0
    }

    /// The planned path's state at t = 0 with the accelerations of the path and the leg forces
    /// of inverse dynamics, and the muscle states in equilibrium at the start
    /// ([`Mechanism::initial_muscle_states`] at t = 0): exactly consistent for the prescribed
    /// drive. If no equilibrium exists the muscle states are NaN (the solver then fails at
    /// t = 0; [`crate::runner::run_forward`] checks first and reports the muscle).
    fn initial_state(&self) -> Vec<f64> {
        let s = self.path.state(0, 0.0);
        let x = self
            .mechanism
            .initial_muscle_states(0.0, &s.pose, &s.twist)
            .unwrap_or_else(|_| vec![f64::NAN; self.mechanism.state_count()]);
        encode_with_states(&s.pose, &s.twist, &s.accel, &self.initial_leg_forces, &x)
    }

    fn rhs(&self, t: f64, y: &[f64], f: &mut [f64]) {
        self.residual(t, y, f);
    }

    fn jacobian(&self, t: f64, y: &[f64], jac: &mut DMatrix<f64>) {
        self.jacobian_in(t, PieceChoice::At, y, jac);
    }

    /// The reference is taken on the path piece that holds the segment's midpoint: the
    /// segments are the path's pieces (split further by excitation corners), so this is the
    /// piece the segment lies in, decided away from the round-off of its ends. A restart at a
    /// ramp end therefore sees the new piece's acceleration even when `t` is an ulp short.
    fn rhs_on(&self, segment: Segment, t: f64, y: &[f64], f: &mut [f64]) {
        let choice = self.piece_on(segment);
        self.residual_in(t, &self.frame(t, choice), y, f);
    }

    fn jacobian_on(&self, segment: Segment, t: f64, y: &[f64], jac: &mut DMatrix<f64>) {
        self.jacobian_in(t, self.piece_on(segment), y, jac);
    }

    /// Path segment boundaries and the corners of the excitation series.
    fn breakpoints(&self) -> Vec<f64> {
        let mut b = self.path.breakpoints();
        for m in &self.mechanism.muscles {
            b.extend(m.excitation.breakpoints());
        }
        b.sort_by(f64::total_cmp);
        b.dedup();
        b
    }

    /// The algebraic unknowns get 1000x the absolute tolerance of the differential ones: leg
    /// forces are hundreds of newtons, and the accelerations are fixed by the differential
    /// states, so asking them for the positions' absolute accuracy only makes the Newton
    /// iteration chase round-off (measured on the Table 1 path at rtol 1e-6: 13011 steps with
    /// 7830 Newton failures at scale 1, 664 steps with 2 failures at scale 1000).
    ///
    /// A muscle state is scaled by its unit ([`muscle_state_scale`]).
    fn abs_tolerance_scale(&self) -> Vec<f64> {
        let muscles = self.mechanism.muscles.iter().flat_map(|m| m.law.states());
        (0..MUSCLE_STATE)
            .map(|i| if i >= ACCELERATION { 1e3 } else { 1.0 })
            .chain(muscles.map(|s| muscle_state_scale(s.unit)))
            .collect()
    }
}

/// Typical magnitude of a muscle-law state by its unit: fibre lengths (`m`, tens of mm) and
/// activations (`1`, in [0, 1]) both get 1.0, the differential states' scale.
pub fn muscle_state_scale(unit: &str) -> f64 {
    match unit {
        "m" | "1" => 1.0,
        _ => 1.0,
    }
}
