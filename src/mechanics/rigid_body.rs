//! Kane's generalized inertia, velocity and gravity terms of the moving body (Li et al. 2015,
//! Eqs. 3 and 5-8), for a centre of mass anywhere in A.
//!
//! With `r = R r_c` the centre of mass relative to A's origin (in B) and `I_O` the inertia about
//! A's origin in B, `I_O = R I_c Rᵀ + m (|r|² E - r rᵀ)`, all moments about A's origin:
//!
//! ```text
//!   M(q) = ⎡ m E      -m [r]× ⎤      C(q,u) = ⎡ 0   -m [ω]× [r]× ⎤      G = ⎡ m g     ⎤
//!          ⎣ m [r]×    I_O    ⎦               ⎣ 0    [ω]× I_O     ⎦          ⎣ r × m g ⎦
//!
//!   C u = [ m ω × (ω × r) ;  ω × (I_O ω) ]
//! ```
//!
//! With `r_c = 0` these are exactly the paper's Eq. 5 (`M = diag(m E, R I Rᵀ)`), Eq. 7
//! (`C = diag(0, [ω]× R I Rᵀ)`) and Eq. 8 (gravity; the paper takes g along Z).

use super::pose::{Acceleration, Pose, Twist};
use super::skew;
use crate::scalar::Scalar;
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// Mass properties of platform + fixing support + distal fragment, taken as one rigid body.
#[derive(Debug, Clone, PartialEq)]
pub struct MassProperties {
    /// Mass `m` (kg), > 0.
    pub mass: f64,
    /// Centre of mass `r_c`, in A (m).
    pub com: Vector3<f64>,
    /// Inertia `I_c` about the centre of mass, in A (kg m²), symmetric positive definite.
    pub inertia_com: Matrix3<f64>,
}

impl MassProperties {
    /// Centre of mass relative to A's origin, in B: `r = R r_c` (m).
    pub fn com_offset<T: Scalar>(&self, pose: &Pose<T>) -> Vector3<T> {
        pose.rotation * self.com.map(T::cst)
    }

    /// Inertia about A's origin, in B: `I_O = R I_c Rᵀ + m (|r|² E - r rᵀ)` (kg m²).
    pub fn inertia_about_origin<T: Scalar>(&self, pose: &Pose<T>) -> Matrix3<T> {
        let rot = pose.rotation.to_rotation_matrix();
        let r = rot * self.com.map(T::cst);
        let m = T::cst(self.mass);
        rot.matrix() * self.inertia_com.map(T::cst) * rot.matrix().transpose()
            + (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * m
    }

    /// The generalized mass matrix `M(q)` (6x6, kg and kg m blocks).
    pub fn mass_matrix<T: Scalar>(&self, pose: &Pose<T>) -> Matrix6<T> {
        self.mass_matrix_at(&self.com_offset(pose), &self.inertia_about_origin(pose))
    }

    /// `M(q)` from `r = R r_c` and `I_O` (both in B).
    fn mass_matrix_at<T: Scalar>(&self, r: &Vector3<T>, inertia: &Matrix3<T>) -> Matrix6<T> {
        let mass = T::cst(self.mass);
        let rx = skew(r) * mass;
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Matrix3::identity() * mass));
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-rx));
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&rx);
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(inertia);
        m
    }

    /// The velocity matrix `C(q, u)` of Eq. 7 in its general form.
    pub fn velocity_matrix<T: Scalar>(&self, pose: &Pose<T>, twist: &Twist<T>) -> Matrix6<T> {
        let r = self.com_offset(pose);
        let wx = skew(&twist.angular);
        let mut c = Matrix6::zeros();
        c.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(-(wx * skew(&r)) * T::cst(self.mass)));
        c.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(wx * self.inertia_about_origin(pose)));
        c
    }

    /// The velocity term `C u = [m ω × (ω × r); ω × (I_O ω)]` (N, N m).
    pub fn velocity_term<T: Scalar>(&self, pose: &Pose<T>, twist: &Twist<T>) -> Vector6<T> {
        self.velocity_term_at(
            &self.com_offset(pose),
            &self.inertia_about_origin(pose),
            twist,
        )
    }

    /// `C u` from `r = R r_c` and `I_O` (both in B).
    fn velocity_term_at<T: Scalar>(
        &self,
        r: &Vector3<T>,
        inertia: &Matrix3<T>,
        twist: &Twist<T>,
    ) -> Vector6<T> {
        let w = twist.angular;
        let f = w.cross(&w.cross(r)) * T::cst(self.mass);
        let t = w.cross(&(inertia * w));
        Vector6::new(f.x, f.y, f.z, t.x, t.y, t.z)
    }

    /// The gravity wrench about A's origin, `G = [m g; r × m g]` (Eq. 8 generalised), g in m/s².
    pub fn gravity_wrench<T: Scalar>(&self, pose: &Pose<T>, gravity: &Vector3<f64>) -> Vector6<T> {
        self.gravity_wrench_at(&self.com_offset(pose), gravity)
    }

    /// `G` from `r = R r_c` (in B).
    fn gravity_wrench_at<T: Scalar>(&self, r: &Vector3<T>, gravity: &Vector3<f64>) -> Vector6<T> {
        let f = (self.mass * gravity).map(T::cst);
        let t = r.cross(&f);
        Vector6::new(f.x, f.y, f.z, t.x, t.y, t.z)
    }

    /// `M(q) du/dt + C(q,u) u - G(q)` (N, N m; Eq. 3's body terms), with `r` and `I_O` computed
    /// once: bit for bit [`mass_matrix`](Self::mass_matrix) times `accel`, plus
    /// [`velocity_term`](Self::velocity_term), minus [`gravity_wrench`](Self::gravity_wrench).
    pub fn dynamics_wrench<T: Scalar>(
        &self,
        pose: &Pose<T>,
        twist: &Twist<T>,
        accel: &Acceleration<T>,
        gravity: &Vector3<f64>,
    ) -> Vector6<T> {
        let r = self.com_offset(pose);
        let inertia = self.inertia_about_origin(pose);
        self.mass_matrix_at(&r, &inertia) * accel.as_vector()
            + self.velocity_term_at(&r, &inertia, twist)
            - self.gravity_wrench_at(&r, gravity)
    }

    /// Kinetic energy `T = ½ uᵀ M u` (J).
    pub fn kinetic_energy(&self, pose: &Pose, twist: &Twist) -> f64 {
        let u = twist.as_vector();
        0.5 * u.dot(&(self.mass_matrix(pose) * u))
    }

    /// Velocity of the centre of mass in B, `v + ω × r` (m/s).
    pub fn com_velocity(&self, pose: &Pose, twist: &Twist) -> Vector3<f64> {
        twist.linear + twist.angular.cross(&self.com_offset(pose))
    }
}

/// Stack two 3-vectors into a 6-vector `[a; b]`.
pub fn stack<T: Scalar>(a: &Vector3<T>, b: &Vector3<T>) -> Vector6<T> {
    Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
}
