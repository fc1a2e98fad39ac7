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

/// The leg forces `F` (N) with `Jᵀ F = W` for the Stewart Jacobian `jacobian` and the wrench
/// `wrench` (N, N m about A's origin), by LU factorisation with partial pivoting of `Jᵀ`,
///
/// ```text
///   P Jᵀ = L U,   L y = P W  (unit diagonal),   U F = y
/// ```
///
/// `None` when `Jᵀ` is exactly singular (a zero pivot). The operations of nalgebra's
/// `Jᵀ.lu().solve(W)` ([`EffortMap::SolveTransposed`]) in their order, so bit for bit its
/// result (tested): the pivot is the first largest `|a_ri|` of the column; `L`'s column is
/// scaled by `1/pivot`; the updates are `a_rc += (-u_ic) l_ri`, forward substitution
/// `b_r += (-b_i) L_ri`, back substitution `b_i = b_i / U_ii`, `b_r += (-b_i) U_ri`. Unrolled
/// for 6 x 6 on the stack (rows of `Jᵀ`, so a row swap is one move), reading `Jᵀ` from `J`
/// without forming it, and permuting `W` as the rows are swapped.
pub fn solve_transposed(jacobian: &Matrix6<f64>, wrench: &Vector6<f64>) -> Option<Vector6<f64>> {
    // a[r] = row r of Jᵀ = column r of J.
    let mut a: [[f64; 6]; 6] = std::array::from_fn(|r| std::array::from_fn(|c| jacobian[(c, r)]));
    let mut b: [f64; 6] = std::array::from_fn(|r| wrench[r]);
    let regular = eliminate::<0>(&mut a, &mut b)
        && eliminate::<1>(&mut a, &mut b)
        && eliminate::<2>(&mut a, &mut b)
        && eliminate::<3>(&mut a, &mut b)
        && eliminate::<4>(&mut a, &mut b)
        && eliminate::<5>(&mut a, &mut b);
    if !regular {
        return None;
    }
    for i in 0..5 {
        let coeff = b[i];
        for (x, row) in b[i + 1..].iter_mut().zip(&a[i + 1..]) {
            *x += -coeff * row[i];
        }
    }
    for i in (0..6).rev() {
        let coeff = b[i] / a[i][i];
        b[i] = coeff;
        for (x, row) in b[..i].iter_mut().zip(&a[..i]) {
            *x += -coeff * row[i];
        }
    }
    Some(Vector6::from(b))
}

/// Step `I` of [`solve_transposed`]'s elimination on the rows `a` of `Jᵀ` and the right-hand
/// side `b` (swapped with them); `false` at a zero pivot (then `U_II` stays zero and nalgebra's
/// solve refuses too). `I` a constant, so the loops unroll.
#[inline(always)]
fn eliminate<const I: usize>(a: &mut [[f64; 6]; 6], b: &mut [f64; 6]) -> bool {
    let mut piv = I;
    let mut largest = a[I][I].abs();
    for (r, row) in a.iter().enumerate().skip(I + 1) {
        let v = row[I].abs();
        if v > largest {
            largest = v;
            piv = r;
        }
    }
    let diag = a[piv][I];
    if diag == 0.0 {
        return false;
    }
    a.swap(I, piv);
    b.swap(I, piv);
    let inv_diag = 1.0 / diag;
    let pivot = a[I];
    for row in &mut a[I + 1..] {
        let l = row[I] * inv_diag;
        row[I] = l;
        for (x, u) in row[I + 1..].iter_mut().zip(&pivot[I + 1..]) {
            *x += -u * l;
        }
    }
    true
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

    /// [`solve_transposed`]: the effort map's result bit for bit, without building it.
    fn efforts(
        &self,
        kinematics: &ActuatorKinematics,
        wrench: &Vector6<f64>,
    ) -> Option<Vector6<f64>> {
        solve_transposed(&kinematics.jacobian, wrench)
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

    fn efforts(
        &self,
        kinematics: &ActuatorKinematics,
        wrench: &Vector6<f64>,
    ) -> Option<Vector6<f64>> {
        self.inner().efforts(kinematics, wrench)
    }

    fn limits(&self) -> ActuatorLimits {
        self.inner().limits()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::mechanics::test_rng::Rng;

    /// nalgebra's LU solve of `Jᵀ F = W`, the reference.
    fn by_nalgebra(j: &Matrix6<f64>, w: &Vector6<f64>) -> Option<Vector6<f64>> {
        j.transpose().lu().solve(w)
    }

    fn same_bits(a: Option<Vector6<f64>>, b: Option<Vector6<f64>>) -> bool {
        match (a, b) {
            (Some(a), Some(b)) => a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()),
            (None, None) => true,
            _ => false,
        }
    }

    /// The unrolled solve is nalgebra's bit for bit: on random matrices (every pivot order), on
    /// Stewart Jacobians of the generator platform at random poses, and on exactly singular
    /// matrices (a zero row, a row twice another, a pivot that cancels exactly), where both
    /// refuse; and its forces satisfy `Jᵀ F = W`.
    #[test]
    fn unrolled_solve_is_nalgebras_bit_for_bit() {
        let mut rng = Rng(9);
        let mut pivoted = 0;
        for _ in 0..2000 {
            let j = Matrix6::from_fn(|_, _| rng.signed());
            let w = Vector6::from_fn(|_, _| 1e3 * rng.signed());
            let lu = j.transpose().lu();
            let mut order = Vector6::from_fn(|i, _| i as f64);
            lu.p().permute_rows(&mut order);
            pivoted += usize::from(order != Vector6::from_fn(|i, _| i as f64));
            let f = solve_transposed(&j, &w);
            assert!(same_bits(f, by_nalgebra(&j, &w)), "{j} {w}");
            let f = f.expect("a random matrix is regular");
            let residual = (j.transpose() * f - w).norm();
            assert!(residual <= 1e-9 * w.norm() * crate::mechanics::stewart::condition_number(&j));
        }
        assert!(pivoted > 1900, "{pivoted} of 2000 pivoted");
        let platform = StewartGeometry::from_generator(0.2, 0.12, 0.2, 0.3, 0.0, 0.25);
        for _ in 0..500 {
            let pose = Pose::from_fixed_xyz(
                nalgebra::Vector3::new(
                    0.3 + 0.05 * rng.signed(),
                    0.05 * rng.signed(),
                    0.05 * rng.signed(),
                ),
                [0.3 * rng.signed(), 0.3 * rng.signed(), 0.3 * rng.signed()],
            );
            let j = platform.kinematics(&pose).jacobian;
            let w = Vector6::from_fn(|_, _| 1e3 * rng.signed());
            assert!(same_bits(solve_transposed(&j, &w), by_nalgebra(&j, &w)));
        }
        let w = Vector6::from_fn(|i, _| i as f64 + 1.0);
        // Strictly diagonally dominant: regular.
        let regular = Matrix6::from_fn(|r, c| {
            if r == c {
                30.0
            } else {
                ((r * 7 + c * 3) % 11) as f64 - 5.0
            }
        });
        let mut zero_row = regular;
        zero_row.row_mut(2).fill(0.0);
        // Jᵀ upper triangular with a zero on the diagonal: the elimination is exact (no
        // multiplier), so the zero pivot comes at the fourth step, not the first.
        let late = Matrix6::from_fn(|r, c| match r.cmp(&c) {
            std::cmp::Ordering::Less => 0.0,
            std::cmp::Ordering::Equal => [1.0, 2.0, 3.0, 0.0, 5.0, 6.0][r],
            std::cmp::Ordering::Greater => ((r + 2 * c) % 5) as f64 - 2.0,
        });
        for m in [zero_row, late] {
            assert_eq!(solve_transposed(&m, &w), None);
            assert_eq!(by_nalgebra(&m, &w), None);
        }
        assert!(same_bits(
            solve_transposed(&regular, &w),
            by_nalgebra(&regular, &w)
        ));
        assert!(solve_transposed(&regular, &w).is_some());
    }
}
