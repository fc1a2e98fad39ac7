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

impl Muscle {
    /// The law's input at `time` (s) on the path `state`: its length and speed (real parts) and
    /// the excitation.
    fn law_input<T: Scalar>(&self, time: f64, state: &MusclePathState<T>) -> MuscleInput {
        MuscleInput {
            length: state.length.re(),
            speed: state.speed.re(),
            excitation: self.excitation.at(time),
        }
    }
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
        let input = muscle.law_input(time, &state);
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
        let mut loads = MuscleLoads::with_capacity(self.muscles.len());
        self.muscle_loads_into(time, pose, twist, states, &mut loads)?;
        Ok(loads)
    }

    /// [`muscle_loads`](Self::muscle_loads) into `loads`, reusing its storage: no allocation
    /// once `loads` has held this mechanism's muscles (a workspace kept across poses). Bit for
    /// bit the same result; on an error `loads` holds the muscles before the failing one.
    pub fn muscle_loads_into<T: Scalar>(
        &self,
        time: f64,
        pose: &Pose<T>,
        twist: &Twist<T>,
        states: &[T],
        loads: &mut MuscleLoads<T>,
    ) -> Result<(), PoseFault> {
        // The state count is checked in the one pass over the muscles; a wrong count is the
        // error whatever else fails, as if it were checked first.
        let count_or = |fault: PoseFault| {
            let expected = self.state_count();
            if states.len() != expected {
                PoseFault::StateCount {
                    expected,
                    got: states.len(),
                }
            } else {
                fault
            }
        };
        loads.paths.clear();
        loads.outputs.clear();
        let mut wrench = Vector6::zeros();
        let mut offset = 0;
        let rotation = pose.rotation.to_rotation_matrix().into_inner();
        for (k, muscle) in self.muscles.iter().enumerate() {
            let Some(state) = muscle.path.evaluate_rotated(pose, &rotation, twist) else {
                return Err(count_or(PoseFault::DegenerateMuscle(k)));
            };
            // The path state and the law's output are stored at once and read in place: no
            // copies of them but the one into `loads`.
            loads.paths.push(state);
            let state = &loads.paths[k];
            let input = muscle.law_input(time, state);
            let n = muscle.law.states().len();
            let Some(x) = states.get(offset..offset + n) else {
                return Err(PoseFault::StateCount {
                    expected: self.state_count(),
                    got: states.len(),
                });
            };
            offset += n;
            let tension = if n == 0 {
                // A law without states: its partials on the stack.
                loads.outputs.push(muscle.law.evaluate(&input, &[]));
                let out = &loads.outputs[k];
                let partials = [
                    (out.d_tension_d_length, state.length),
                    (out.d_tension_d_speed, state.speed),
                ];
                T::chain(out.tension, &partials)
            } else {
                let x_re: PerState = x.iter().map(|v| v.re()).collect();
                loads.outputs.push(muscle.law.evaluate(&input, &x_re));
                let out = &loads.outputs[k];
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
                T::chain(out.tension, &partials)
            };
            wrench += state.unit_wrench() * tension;
        }
        if offset != states.len() {
            return Err(PoseFault::StateCount {
                expected: offset,
                got: states.len(),
            });
        }
        loads.wrench = wrench;
        Ok(())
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
        let leg_forces = self.efforts(&legs, pose, twist, accel, &muscles)?;
        Ok(InverseDynamics {
            legs,
            leg_forces,
            muscles,
        })
    }

    /// [`inverse_dynamics`](Self::inverse_dynamics) into `out`, reusing its storage: no
    /// allocation once `out` has held this mechanism's muscles (make one with
    /// [`InverseDynamics::workspace`] and keep it across poses). Bit for bit the same result; on
    /// an error `out` holds partial results.
    pub fn inverse_dynamics_into(
        &self,
        time: f64,
        pose: &Pose,
        twist: &Twist,
        accel: &Acceleration,
        states: &[f64],
        out: &mut InverseDynamics,
    ) -> Result<(), PoseFault> {
        out.legs = self
            .actuation
            .kinematics(pose)
            .map_err(PoseFault::Unreachable)?;
        self.muscle_loads_into(time, pose, twist, states, &mut out.muscles)?;
        out.leg_forces = self.efforts(&out.legs, pose, twist, accel, &out.muscles)?;
        Ok(())
    }

    /// The efforts for the motion and the muscle loads at the pose of `legs`.
    fn efforts(
        &self,
        legs: &ActuatorKinematics,
        pose: &Pose,
        twist: &Twist,
        accel: &Acceleration,
        muscles: &MuscleLoads,
    ) -> Result<Vector6<f64>, PoseFault> {
        let rhs = self.required_wrench(pose, twist, accel, muscles);
        self.actuation
            .efforts(legs, &rhs)
            .ok_or(PoseFault::SingularJacobian)
    }
}

impl<T: Scalar> MuscleLoads<T> {
    /// No muscles, with room for `muscles` of them: the storage [`Mechanism::muscle_loads_into`]
    /// fills.
    pub fn with_capacity(muscles: usize) -> Self {
        MuscleLoads {
            paths: Vec::with_capacity(muscles),
            outputs: Vec::with_capacity(muscles),
            wrench: Vector6::zeros(),
        }
    }
}

impl InverseDynamics {
    /// A workspace for [`Mechanism::inverse_dynamics_into`] with room for `mechanism`'s
    /// muscles (zero kinematics and efforts until filled).
    pub fn workspace(mechanism: &Mechanism) -> Self {
        InverseDynamics {
            legs: ActuatorKinematics {
                values: Vector6::zeros(),
                jacobian: nalgebra::Matrix6::zeros(),
            },
            leg_forces: Vector6::zeros(),
            muscles: MuscleLoads::with_capacity(mechanism.muscles.len()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::experiment::load_experiment;
    use crate::mechanics::muscle_path::MusclePath;

    fn experiment(name: &str) -> crate::config::experiment::Experiment {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(name);
        load_experiment(&path).unwrap_or_else(|e| panic!("{e}"))
    }

    /// One workspace kept along the paper's path gives `inverse_dynamics`'s result bit for bit
    /// at every sample, without growing its storage: with 8 straight muscles, 13 wrapping ones,
    /// laws with states (`elastic-tendon`) and a serial arm.
    #[test]
    fn a_reused_workspace_gives_the_allocating_result_bit_for_bit() {
        for name in [
            "experiments/paper-table1.yaml",
            "experiments/paper-table1-wrapped-13.yaml",
            "experiments/muscle-laws-elastic-tendon.yaml",
            "experiments/serial-arm-table1.yaml",
        ] {
            let exp = experiment(name);
            let mech = crate::runner::mechanism(&exp);
            let mut workspace = InverseDynamics::workspace(&mech);
            let capacity = workspace.muscles.paths.capacity();
            let (samples, _) = crate::runner::sample_plan(&exp);
            assert!(samples.len() > 100, "{name}: {} samples", samples.len());
            for s in &samples {
                let st = exp.path.state(s.action, s.time);
                let x = mech
                    .initial_muscle_states(s.time, &st.pose, &st.twist)
                    .unwrap_or_else(|e| panic!("{e:?}"));
                let id = mech
                    .inverse_dynamics(s.time, &st.pose, &st.twist, &st.accel, &x)
                    .unwrap_or_else(|e| panic!("{e:?}"));
                mech.inverse_dynamics_into(
                    s.time,
                    &st.pose,
                    &st.twist,
                    &st.accel,
                    &x,
                    &mut workspace,
                )
                .unwrap_or_else(|e| panic!("{e:?}"));
                // `==` on floats would let -0 pass for +0: compare the bits.
                let bits = |v: &InverseDynamics| {
                    let m = &v.muscles;
                    let mut all: Vec<f64> = v.leg_forces.iter().copied().collect();
                    all.extend(
                        v.legs
                            .values
                            .iter()
                            .chain(&v.legs.jacobian)
                            .chain(&m.wrench),
                    );
                    for (p, o) in m.paths.iter().zip(&m.outputs) {
                        all.extend([p.length, p.speed, o.tension, o.fibre_length]);
                        all.extend(p.length_jacobian.iter());
                    }
                    all.into_iter().map(f64::to_bits).collect::<Vec<_>>()
                };
                assert_eq!(bits(&id), bits(&workspace), "{name} at t = {}", s.time);
                assert_eq!(id, workspace);
            }
            assert_eq!(workspace.muscles.paths.capacity(), capacity);
        }
    }

    /// A wrong number of muscle states is the error even at a pose where a muscle is
    /// degenerate (as when the count was checked before the muscles), and a right count at
    /// that pose names the muscle.
    #[test]
    fn a_wrong_state_count_is_reported_before_a_degenerate_muscle() {
        let exp = experiment("experiments/paper-table1.yaml");
        let mut mech = crate::runner::mechanism(&exp);
        // Muscle 1's points coincide at the identity pose.
        let at = nalgebra::Vector3::new(0.01, 0.02, 0.03);
        mech.muscles[1].path = MusclePath::straight(at, at, 0.1);
        let (pose, still) = (Pose::identity(), Twist::zero());
        for states in [&[1.0][..], &[1.0, 2.0]] {
            assert_eq!(
                mech.muscle_loads(0.0, &pose, &still, states),
                Err(PoseFault::StateCount {
                    expected: 0,
                    got: states.len()
                })
            );
        }
        assert_eq!(
            mech.muscle_loads(0.0, &pose, &still, &[]),
            Err(PoseFault::DegenerateMuscle(1))
        );
    }
}
