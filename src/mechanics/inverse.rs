//! Inverse dynamics along a prescribed pose path: Kane's equation (Li et al. 2015, Eq. 3) solved
//! for the actuator efforts,
//!
//! ```text
//!   M(q) du/dt + C(q,u) u = W + G(q) + F_m(q,u),     W the wrench the robot applies
//!   W = M du/dt + C u - G - F_m,     F_m = Σ_k f_k · (-[e_k; (R d_k) × e_k])
//!   Stewart legs (Eq. 9):  W = Jᵀ F_a,  F_a = J⁻ᵀ W  (N)
//!   serial arm:            τ = Jᵀ W                 (N m), J the arm's geometric Jacobian
//! ```
//!
//! The robot enters only through [`Actuators`] ([`super::actuator`]).

use super::actuator::{Actuation, ActuatorKinematics, Actuators};
use super::muscle_path::MusclePathState;
use super::pose::{Acceleration, Pose, Twist};
use super::rigid_body::MassProperties;
use super::serial::ReachFault;
use crate::muscle::excitation::Excitation;
use crate::muscle::{LawError, MuscleInput, MuscleLaw, MuscleOutput, PerState, INLINE_STATES};
use crate::scalar::Scalar;
use nalgebra::{Matrix3, Vector3, Vector6};

/// Everything needed to compute actuator efforts from a motion: robot, body, muscles, gravity.
#[derive(Debug)]
pub struct Mechanism {
    /// The robot's actuators (a Stewart platform or a serial arm).
    pub actuation: Actuation,
    /// Moving body.
    pub body: MassProperties,
    /// Gravitational acceleration in B (m/s²).
    pub gravity: Vector3<f64>,
    /// The muscles: path geometry and law.
    pub muscles: Vec<Muscle>,
}

/// One muscle: its name, path and law.
#[derive(Debug)]
pub struct Muscle {
    /// Name (as in the model file).
    pub name: String,
    /// Geometry of the path across the fracture.
    pub path: super::muscle_path::MusclePath,
    /// Tension law.
    pub law: Box<dyn MuscleLaw>,
    /// Neural excitation `e(t)` passed to the law (zero for a relaxed muscle).
    pub excitation: Excitation,
}

/// Why a pose cannot be evaluated.
#[derive(Debug, Clone, PartialEq)]
pub enum PoseFault {
    /// Muscle `index` has coincident load points.
    DegenerateMuscle(usize),
    /// J is exactly singular (the LU factorisation failed).
    SingularJacobian,
    /// The robot cannot take the pose (a serial arm out of reach).
    Unreachable(ReachFault),
    /// The muscle-state vector has `got` entries, the laws need `expected`.
    StateCount {
        /// Sum of the laws' state counts.
        expected: usize,
        /// Length of the given vector.
        got: usize,
    },
    /// Muscle `index`'s law found no initial states.
    MuscleLaw(usize, LawError),
}

/// Muscle forces and their resultant at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct MuscleLoads<T: Scalar = f64> {
    /// Path kinematics per muscle.
    pub paths: Vec<MusclePathState<T>>,
    /// Law outputs per muscle (tension, fibre length, partials), at the real part.
    pub outputs: Vec<MuscleOutput>,
    /// Resultant muscle wrench `F_m` on A about A's origin (N, N m).
    pub wrench: Vector6<T>,
}

/// Result of inverse dynamics at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct InverseDynamics {
    /// Actuator kinematics (leg lengths or joint angles, J).
    pub legs: ActuatorKinematics,
    /// Actuator efforts: leg forces `F_a` (N), positive pushing the platform along `+n_i`, or
    /// joint torques `τ` (N m), positive about the joint axis `+z_{i-1}`.
    pub leg_forces: Vector6<f64>,
    /// Muscle states and resultant.
    pub muscles: MuscleLoads,
}

impl Mechanism {
    /// Total number of muscle-law states (the length of the `states` vectors below): the
    /// muscles' states concatenated in muscle order.
    pub fn state_count(&self) -> usize {
        self.muscles.iter().map(|m| m.law.states().len()).sum()
    }

    /// Path state and law input of every muscle at time `time` (s), `pose` and `twist`; the law
    /// input holds the real parts.
    pub fn muscle_inputs<T: Scalar>(
        &self,
        time: f64,
        pose: &Pose<T>,
        twist: &Twist<T>,
    ) -> Result<Vec<(MusclePathState<T>, MuscleInput)>, PoseFault> {
        let rotation = pose.rotation.to_rotation_matrix().into_inner();
        (0..self.muscles.len())
            .map(|k| self.muscle_input(k, time, pose, &rotation, twist))
            .collect()
    }

    /// Path state and law input (real parts) of muscle `k`; `rotation` is `pose`'s `R`,
    /// computed once for all muscles.
    fn muscle_input<T: Scalar>(
        &self,
        k: usize,
        time: f64,
        pose: &Pose<T>,
        rotation: &Matrix3<T>,
        twist: &Twist<T>,
    ) -> Result<(MusclePathState<T>, MuscleInput), PoseFault> {
        let muscle = &self.muscles[k];
        let state = muscle
            .path
            .evaluate_rotated(pose, rotation, twist)
            .ok_or(PoseFault::DegenerateMuscle(k))?;
        let input = MuscleInput {
            length: state.length.re(),
            speed: state.speed.re(),
            excitation: muscle.excitation.at(time),
        };
        Ok((state, input))
    }

    /// Consistent initial muscle states at `time`, `pose`, `twist` (concatenated).
    pub fn initial_muscle_states(
        &self,
        time: f64,
        pose: &Pose,
        twist: &Twist,
    ) -> Result<Vec<f64>, PoseFault> {
        let inputs = self.muscle_inputs(time, pose, twist)?;
        let mut states = Vec::with_capacity(self.state_count());
        for (k, (muscle, (_, input))) in self.muscles.iter().zip(&inputs).enumerate() {
            let x = muscle
                .law
                .initial_states(input)
                .map_err(|e| PoseFault::MuscleLaw(k, e))?;
            states.extend(x);
        }
        Ok(states)
    }

    /// Path states, tensions and the resultant wrench `F_m` at `time` (s), `pose` moving with
    /// `twist`, with the muscle-law states `states` (length [`state_count`](Self::state_count)).
    ///
    /// Each law is evaluated at the real parts; its tension is lifted back into `T` with the
    /// law's exact partials (length, speed and states), so dual-number derivatives stay exact.
    pub fn muscle_loads<T: Scalar>(
        &self,
        time: f64,
        pose: &Pose<T>,
        twist: &Twist<T>,
        states: &[T],
    ) -> Result<MuscleLoads<T>, PoseFault> {
        let expected = self.state_count();
        if states.len() != expected {
            return Err(PoseFault::StateCount {
                expected,
                got: states.len(),
            });
        }
        let mut paths = Vec::with_capacity(self.muscles.len());
        let mut outputs = Vec::with_capacity(self.muscles.len());
        let mut wrench = Vector6::zeros();
        let mut offset = 0;
        let rotation = pose.rotation.to_rotation_matrix().into_inner();
        for (k, muscle) in self.muscles.iter().enumerate() {
            let (state, input) = self.muscle_input(k, time, pose, &rotation, twist)?;
            let n = muscle.law.states().len();
            let x = &states[offset..offset + n];
            offset += n;
            let (out, tension) = if n == 0 {
                // A law without states: its partials on the stack.
                let out = muscle.law.evaluate(&input, &[]);
                let partials = [
                    (out.d_tension_d_length, state.length),
                    (out.d_tension_d_speed, state.speed),
                ];
                let tension = T::chain(out.tension, &partials);
                (out, tension)
            } else {
                let x_re: PerState = x.iter().map(|v| v.re()).collect();
                let out = muscle.law.evaluate(&input, &x_re);
                let mut partials: smallvec::SmallVec<[(f64, T); 2 + INLINE_STATES]> = smallvec::smallvec![
                    (out.d_tension_d_length, state.length),
                    (out.d_tension_d_speed, state.speed),
                ];
                partials.extend(
                    out.d_tension_d_states
                        .iter()
                        .copied()
                        .zip(x.iter().copied()),
                );
                let tension = T::chain(out.tension, &partials);
                (out, tension)
            };
            wrench += state.unit_wrench() * tension;
            paths.push(state);
            outputs.push(out);
        }
        Ok(MuscleLoads {
            paths,
            outputs,
            wrench,
        })
    }

    /// The generalized force the legs must supply, `M du/dt + C u - G - F_m` (N, N m).
    pub fn required_wrench<T: Scalar>(
        &self,
        pose: &Pose<T>,
        twist: &Twist<T>,
        accel: &Acceleration<T>,
        muscles: &MuscleLoads<T>,
    ) -> Vector6<T> {
        self.body.dynamics_wrench(pose, twist, accel, &self.gravity) - muscles.wrench
    }

    /// Actuator efforts at one instant `time` (s) of a prescribed motion: leg forces
    /// `F_a = J⁻ᵀ (M du/dt + C u - G - F_m)` or joint torques `τ = Jᵀ (M du/dt + C u - G - F_m)`,
    /// with muscle-law states `states` (empty for stateless laws).
    pub fn inverse_dynamics(
        &self,
        time: f64,
        pose: &Pose,
        twist: &Twist,
        accel: &Acceleration,
        states: &[f64],
    ) -> Result<InverseDynamics, PoseFault> {
        let legs = self
            .actuation
            .kinematics(pose)
            .map_err(PoseFault::Unreachable)?;
        let muscles = self.muscle_loads(time, pose, twist, states)?;
        let rhs = self.required_wrench(pose, twist, accel, &muscles);
        let leg_forces = self
            .actuation
            .efforts(&legs, &rhs)
            .ok_or(PoseFault::SingularJacobian)?;
        Ok(InverseDynamics {
            legs,
            leg_forces,
            muscles,
        })
    }
}
