//! The robot that holds the distal fragment, seen through its actuators: how many, what they
//! are called, their coordinates and Jacobian at a pose, how a wrench on the fragment maps to
//! their efforts, and their limits. Inverse dynamics ([`super::inverse`]), the run's limits
//! ([`crate::safety`]) and the outputs ([`crate::schema`]) are written against [`Actuators`];
//! the Stewart platform ([`super::stewart`]) and the serial arm ([`super::serial`]) implement
//! it, and [`Actuation`] is the one a robot file declares.
//!
//! ```text
//!                          coordinate        effort           Jacobian                 effort from W
//!   Stewart platform (6)   leg length L (m)  leg force (N)    dL/dt = J u  (Eq. 9)    Jᵀ F = W (solved, LU)
//!   serial arm (6)         joint angle q     torque (N m)     u = J q̇      (geometric) τ = Jᵀ W
//! ```
//!
//! `W = M du/dt + C u - G - F_m` is the wrench the robot must apply to the fragment about A's
//! origin (Eq. 3). Both robots are non-redundant (six actuators for the six degrees of freedom of
//! the fragment), so their Jacobians are square and the efforts of a motion are unique; a
//! redundant arm would need a declared redundancy resolution and is not offered.

use super::pose::Pose;
use super::serial::{ReachFault, SerialArm};
use super::stewart::StewartGeometry;
use nalgebra::{Const, Matrix6, Vector6, LU};

/// What moves an actuator's coordinate: it fixes the units of the coordinate and the effort.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// A prismatic leg: length (m, written in mm), force (N).
    Prismatic,
    /// A revolute joint: angle (rad, written in deg), torque (N m).
    Revolute,
}

impl JointKind {
    /// What one actuator is called in text (`leg`, `joint`).
    pub fn noun(self) -> &'static str {
        match self {
            JointKind::Prismatic => "leg",
            JointKind::Revolute => "joint",
        }
    }

    /// The effort's name in text (`force`, `torque`).
    pub fn effort(self) -> &'static str {
        match self {
            JointKind::Prismatic => "force",
            JointKind::Revolute => "torque",
        }
    }

    /// The effort's unit (`N`, `N m`).
    pub fn effort_unit(self) -> &'static str {
        match self {
            JointKind::Prismatic => "N",
            JointKind::Revolute => "N m",
        }
    }

    /// The coordinate's name in text (`length`, `angle`).
    pub fn coordinate(self) -> &'static str {
        match self {
            JointKind::Prismatic => "length",
            JointKind::Revolute => "angle",
        }
    }

    /// The coordinate's unit at the edge (`mm`, `deg`).
    pub fn coordinate_unit(self) -> &'static str {
        match self {
            JointKind::Prismatic => "mm",
            JointKind::Revolute => "deg",
        }
    }

    /// Factor from SI (m, rad) to the edge unit (mm, deg).
    pub fn coordinate_scale(self) -> f64 {
        match self {
            JointKind::Prismatic => 1e3,
            JointKind::Revolute => 180.0 / std::f64::consts::PI,
        }
    }
}

/// The actuators' coordinates and Jacobian at one pose.
#[derive(Debug, Clone, PartialEq)]
pub struct ActuatorKinematics {
    /// Leg lengths (m) or joint angles (rad).
    pub values: Vector6<f64>,
    /// The robot's Jacobian: rows legs, `dL/dt = J u` (Stewart, Eq. 9); columns joints,
    /// `u = J q̇` (serial arm).
    pub jacobian: Matrix6<f64>,
}

/// The map from the wrench on the fragment to the actuator efforts, factorised once per pose.
#[derive(Debug, Clone)]
pub enum EffortMap {
    /// Solve `Jᵀ F = W` (Stewart legs): the LU factors of `Jᵀ`.
    SolveTransposed(LU<f64, Const<6>, Const<6>>),
    /// Multiply `τ = Jᵀ W` (serial arm): `Jᵀ`.
    MultiplyTransposed(Matrix6<f64>),
}

impl EffortMap {
    /// The efforts (N or N m) that apply `wrench` (N, N m about A's origin) to the fragment;
    /// `None` when the Stewart Jacobian is exactly singular.
    pub fn apply(&self, wrench: &Vector6<f64>) -> Option<Vector6<f64>> {
        match self {
            EffortMap::SolveTransposed(lu) => lu.solve(wrench),
            EffortMap::MultiplyTransposed(jt) => Some(jt * wrench),
        }
    }
}

/// Limits of the actuators, in SI (m or rad, N or N m).
#[derive(Debug, Clone, PartialEq)]
pub struct ActuatorLimits {
    /// `[min, max]` of each actuator's coordinate.
    pub range: [[f64; 2]; 6],
    /// Largest admissible effort magnitude of each actuator, where declared.
    pub max_effort: [Option<f64>; 6],
}

/// A robot seen through its actuators (module docs).
pub trait Actuators {
    /// Number of actuators (6 for both robots here).
    fn count(&self) -> usize;
    /// Prismatic legs or revolute joints.
    fn joint_kind(&self) -> JointKind;
    /// Coordinates, Jacobian and effort map at `pose`.
    ///
    /// # Errors
    /// [`ReachFault`] when the robot cannot take the pose (never for a Stewart platform, whose
    /// leg lengths always exist; its stroke is a limit).
    fn kinematics(&self, pose: &Pose) -> Result<ActuatorKinematics, ReachFault>;
    /// How a wrench on the fragment maps to the efforts at the pose of `kinematics`.
    fn effort_map(&self, kinematics: &ActuatorKinematics) -> EffortMap;
    /// The efforts (N or N m) that apply `wrench` to the fragment at the pose of `kinematics`;
    /// `None` when a Stewart Jacobian is exactly singular.
    fn efforts(
        &self,
        kinematics: &ActuatorKinematics,
        wrench: &Vector6<f64>,
    ) -> Option<Vector6<f64>> {
        self.effort_map(kinematics).apply(wrench)
    }
    /// The actuators' limits.
    fn limits(&self) -> ActuatorLimits;
    /// The name of actuator `i` (0-based) in text: `leg 1`, `joint 1`.
    fn name(&self, i: usize) -> String {
        format!("{} {}", self.joint_kind().noun(), i + 1)
    }
}

/// A Stewart platform with its stroke and force limits.
#[derive(Debug, Clone, PartialEq)]
pub struct StewartPlatform {
    /// Joints in B and A (after any fixing support).
    pub geometry: StewartGeometry,
    /// Shortest and longest leg (m).
    pub stroke_m: [f64; 2],
    /// Leg force limit (N).
    pub max_force_n: f64,
}

impl Actuators for StewartPlatform {
    fn count(&self) -> usize {
        self.geometry.leg_count()
    }

    fn joint_kind(&self) -> JointKind {
        JointKind::Prismatic
    }

    fn kinematics(&self, pose: &Pose) -> Result<ActuatorKinematics, ReachFault> {
        let legs = self.geometry.kinematics(pose);
        Ok(ActuatorKinematics {
            values: legs.lengths,
            jacobian: legs.jacobian,
        })
    }

    fn effort_map(&self, kinematics: &ActuatorKinematics) -> EffortMap {
        EffortMap::SolveTransposed(kinematics.jacobian.transpose().lu())
    }

    fn limits(&self) -> ActuatorLimits {
        ActuatorLimits {
            range: [self.stroke_m; 6],
            max_effort: [Some(self.max_force_n); 6],
        }
    }
}

impl Actuators for SerialArm {
    fn count(&self) -> usize {
        self.links.len()
    }

    fn joint_kind(&self) -> JointKind {
        JointKind::Revolute
    }

    fn kinematics(&self, pose: &Pose) -> Result<ActuatorKinematics, ReachFault> {
        let q = self.inverse(pose)?;
        Ok(ActuatorKinematics {
            values: q,
            jacobian: self.jacobian(&q),
        })
    }

    fn effort_map(&self, kinematics: &ActuatorKinematics) -> EffortMap {
        EffortMap::MultiplyTransposed(kinematics.jacobian.transpose())
    }

    fn limits(&self) -> ActuatorLimits {
        ActuatorLimits {
            range: self.joint_range_rad,
            max_effort: self.max_torque_n_m,
        }
    }
}

/// The robot a robot file declares.
#[derive(Debug, Clone, PartialEq)]
pub enum Actuation {
    /// A 6-6 Stewart platform (the paper's robot).
    Stewart(StewartPlatform),
    /// A 6-axis serial arm.
    Serial(SerialArm),
}

impl Actuation {
    /// The Stewart platform, if this is one (forward dynamics, planning and studies need it).
    pub fn stewart(&self) -> Option<&StewartPlatform> {
        match self {
            Actuation::Stewart(s) => Some(s),
            Actuation::Serial(_) => None,
        }
    }

    /// The serial arm, if this is one.
    pub fn serial(&self) -> Option<&SerialArm> {
        match self {
            Actuation::Serial(s) => Some(s),
            Actuation::Stewart(_) => None,
        }
    }

    fn inner(&self) -> &dyn Actuators {
        match self {
            Actuation::Stewart(s) => s,
            Actuation::Serial(s) => s,
        }
    }
}

impl Actuators for Actuation {
    fn count(&self) -> usize {
        self.inner().count()
    }

    fn joint_kind(&self) -> JointKind {
        self.inner().joint_kind()
    }

    fn kinematics(&self, pose: &Pose) -> Result<ActuatorKinematics, ReachFault> {
        self.inner().kinematics(pose)
    }

    fn effort_map(&self, kinematics: &ActuatorKinematics) -> EffortMap {
        self.inner().effort_map(kinematics)
    }

    fn limits(&self) -> ActuatorLimits {
        self.inner().limits()
    }
}
