//! Rigid-body mechanics of the robot-musculoskeletal system (Li et al. 2015, Sec. 2.2).
//!
//! Frames: B is the inertial base frame (robot base and proximal fragment), A the moving-platform
//! frame (platform, fixing support and distal fragment as one rigid body). A pose is the position
//! `c` of A's origin in B and the rotation `R` (B from A). All moments are taken about A's origin.
//!
//! - [`pose`]: poses, twists and the orientation convention.
//! - [`actuator`]: the robot seen through its actuators (count, names, coordinates, Jacobian,
//!   efforts, limits), one trait for every robot type.
//! - [`stewart`]: leg inverse kinematics and the Jacobian of Eq. 9.
//! - [`serial`]: a 6-axis serial arm by DH parameters: forward and closed-form inverse
//!   kinematics, geometric Jacobian, joint torques `τ = Jᵀ W`.
//! - [`muscle_path`]: muscle paths (straight or wrapped) and the screw-theory muscle wrench
//!   (Eqs. 10-14) with pose-dependent load points.
//! - [`wrap`]: finite wrap cylinders (OpenSim `WrapCylinder`), the exact shortest path over one.
//! - [`rigid_body`]: Kane's mass, velocity and gravity terms (Eqs. 5-8), general centre of mass.
//! - [`inverse`]: inverse dynamics `F_a = J^-T (M du/dt + C u - G - F_m)` (Eq. 3 solved for F_a;
//!   for a serial arm `τ = Jᵀ (M du/dt + C u - G - F_m)`).

pub mod actuator;
pub mod inverse;
pub mod muscle_path;
pub mod pose;
pub mod rigid_body;
pub mod serial;
pub mod stewart;
#[cfg(test)]
mod test_rng;
pub mod wrap;

/// The skew-symmetric cross-product matrix `[v]x`, so that `[v]x w = v x w`.
pub fn skew<T: crate::scalar::Scalar>(v: &nalgebra::Vector3<T>) -> nalgebra::Matrix3<T> {
    let z = T::zero();
    nalgebra::Matrix3::new(z, -v.z, v.y, v.z, z, -v.x, -v.y, v.x, z)
}
