//! Stewart-platform inverse kinematics and the leg Jacobian (Li et al. 2015, Eq. 9).
//!
//! ```text
//!   l_i = c + R a_i - b_i          leg vector, base joint b_i (in B) to platform joint a_i (in A)
//!   L_i = |l_i|,  n_i = l_i / L_i  leg length (m) and unit vector
//!   J_i = [ n_iᵀ , ((R a_i) × n_i)ᵀ ]   row i of J, so that dL/dt = J u,  u = [v; ω]
//! ```
//!
//! A positive leg force `F_a,i` pushes the platform along `+n_i` (the leg is in compression); its
//! wrench about A's origin is `F_a,i [n_i; (R a_i) × n_i]`, so the six legs together apply `Jᵀ F_a`.

use super::pose::{Acceleration, Pose, Twist};
use crate::scalar::Scalar;
use nalgebra::{Matrix6, Vector3, Vector6};

/// Joint positions of a 6-6 Stewart platform: leg i joins `base[i]` to `platform[i]`.
#[derive(Debug, Clone, PartialEq)]
pub struct StewartGeometry {
    /// Base joints `b_i`, in B (m).
    pub base: [Vector3<f64>; 6],
    /// Platform joints `a_i`, in A (m).
    pub platform: [Vector3<f64>; 6],
}

/// Leg kinematics at one pose.
#[derive(Debug, Clone, PartialEq)]
pub struct LegKinematics<T: Scalar = f64> {
    /// Leg lengths `L_i` (m).
    pub lengths: Vector6<T>,
    /// Unit leg vectors `n_i`, in B.
    pub directions: [Vector3<T>; 6],
    /// Platform joints in B relative to A's origin, `R a_i` (m).
    pub arms: [Vector3<T>; 6],
    /// The Jacobian of Eq. 9 (rows: legs; columns: v then ω).
    pub jacobian: Matrix6<T>,
}

impl<T: Scalar> LegKinematics<T> {
    /// Leg length accelerations `d²L_i/dt²` (m/s²) for the body moving with `twist` and
    /// accelerating with `accel`:
    ///
    /// ```text
    ///   dl/dt = v + ω × R a,   d²l/dt² = dv/dt + dω/dt × R a + ω × (ω × R a)
    ///   d²L/dt² = n · d²l/dt² + (|dl/dt|² - (n · dl/dt)²) / L
    /// ```
    pub fn length_accelerations(&self, twist: &Twist<T>, accel: &Acceleration<T>) -> Vector6<T> {
        Vector6::from_fn(|i, _| {
            let arm = self.arms[i];
            let n = self.directions[i];
            let rate = twist.linear + twist.angular.cross(&arm);
            let acc = accel.linear
                + accel.angular.cross(&arm)
                + twist.angular.cross(&twist.angular.cross(&arm));
            let along = n.dot(&rate);
            n.dot(&acc) + (rate.norm_squared() - along * along) / self.lengths[i]
        })
    }
}

impl StewartGeometry {
    /// Number of legs (actuators): 6.
    pub fn leg_count(&self) -> usize {
        self.base.len()
    }

    /// The classic generator: joints on two circles in planes normal to X, in pairs.
    ///
    /// Base joints sit on a circle of radius `base_radius` in the plane `x = base_axial` of B, in
    /// pairs centred at 0°, 120° and 240° (measured from +Y towards +Z) and `±base_half_angle`
    /// apart; platform joints sit on a circle of radius `platform_radius` in the plane
    /// `x = platform_axial` of A, in pairs centred at 60°, 180°, 300°. Leg i joins base joint i to
    /// platform joint i so that neighbouring legs cross over (the usual zig-zag). Lengths in m,
    /// angles in rad.
    pub fn from_generator(
        base_radius: f64,
        platform_radius: f64,
        base_half_angle: f64,
        platform_half_angle: f64,
        base_axial: f64,
        platform_axial: f64,
    ) -> Self {
        let third = 2.0 * std::f64::consts::PI / 3.0;
        let mut base = [Vector3::zeros(); 6];
        let mut platform = [Vector3::zeros(); 6];
        for k in 0..3 {
            let centre_b = third * k as f64;
            // Legs 2k and 2k+1 share the base pair at 120k degrees.
            for (j, sign) in [(2 * k, -1.0), (2 * k + 1, 1.0)] {
                let th = centre_b + sign * base_half_angle;
                base[j] = Vector3::new(base_axial, base_radius * th.cos(), base_radius * th.sin());
            }
            // Legs 2k+1 and 2k+2 share the platform pair at 120k + 60 degrees.
            let centre_p = centre_b + third / 2.0;
            for (j, sign) in [(2 * k + 1, -1.0), ((2 * k + 2) % 6, 1.0)] {
                let th = centre_p + sign * platform_half_angle;
                platform[j] = Vector3::new(
                    platform_axial,
                    platform_radius * th.cos(),
                    platform_radius * th.sin(),
                );
            }
        }
        StewartGeometry { base, platform }
    }

    /// Leg lengths `L_i` (m) at `pose` (inverse kinematics).
    pub fn leg_lengths(&self, pose: &Pose) -> Vector6<f64> {
        Vector6::from_fn(|i, _| (pose.transform_point(&self.platform[i]) - self.base[i]).norm())
    }

    /// Lengths, unit vectors and the Jacobian of Eq. 9 at `pose` ([`leg_kinematics`] with
    /// this geometry's joints).
    ///
    /// A zero-length leg (platform joint on its base joint) gives non-finite directions; callers
    /// check lengths against the stroke first.
    #[inline]
    pub fn kinematics<T: Scalar>(&self, pose: &Pose<T>) -> LegKinematics<T> {
        leg_kinematics(
            |i| self.base[i].map(T::cst),
            |i| self.platform[i].map(T::cst),
            pose,
        )
    }
}

/// Lengths, unit vectors and the Jacobian of Eq. 9 at `pose`, with the base joints `b_i` (in B,
/// m) and the platform joints `a_i` (in A, m) given leg by leg in the scalar `T` (constants of
/// a geometry, or dual numbers when a study moves them):
///
/// ```text
///   l_i = c + R a_i - b_i,   L_i = |l_i|,   n_i = l_i / L_i,   J_i = [n_iᵀ, ((R a_i) × n_i)ᵀ]
/// ```
#[inline]
pub fn leg_kinematics<T: Scalar>(
    base: impl Fn(usize) -> Vector3<T>,
    platform: impl Fn(usize) -> Vector3<T>,
    pose: &Pose<T>,
) -> LegKinematics<T> {
    let mut lengths = Vector6::zeros();
    let mut directions = [Vector3::zeros(); 6];
    let mut arms = [Vector3::zeros(); 6];
    let mut jacobian = Matrix6::zeros();
    for i in 0..6 {
        let arm = pose.rotation * platform(i);
        let leg = pose.position + arm - base(i);
        let length = leg.norm();
        let n = leg / length;
        let moment = arm.cross(&n);
        lengths[i] = length;
        directions[i] = n;
        arms[i] = arm;
        for k in 0..3 {
            jacobian[(i, k)] = n[k];
            jacobian[(i, k + 3)] = moment[k];
        }
    }
    LegKinematics {
        lengths,
        directions,
        arms,
        jacobian,
    }
}

/// 2-norm condition number `σ_max / σ_min` of a 6x6 matrix (infinite when singular).
pub fn condition_number(m: &Matrix6<f64>) -> f64 {
    let sv = m.singular_values();
    let max = sv.max();
    let min = sv.min();
    if min <= 0.0 || !min.is_finite() {
        f64::INFINITY
    } else {
        max / min
    }
}
