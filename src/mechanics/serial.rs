//! A 6-axis serial arm given by Denavit-Hartenberg parameters: forward kinematics, the geometric
//! Jacobian of the fragment frame A, closed-form inverse kinematics (spherical wrist) and the
//! joint torques that apply a wrench to the fragment.
//!
//! ## Convention: standard (distal) DH
//!
//! ```text
//!   ⁱ⁻¹Tᵢ = Rz(θᵢ) · Tz(dᵢ) · Tx(aᵢ) · Rx(αᵢ),     θᵢ = qᵢ + offsetᵢ
//!
//!   B_T_A(q) = B_T_0 · ⁰T₁(q₁) ⋯ ⁵T₆(q₆) · ⁶T_A
//!              base     the six links         tool (flange F = DH frame 6 to the fragment frame A)
//! ```
//!
//! Joint i turns about the z axis of DH frame i-1 (`z_{i-1}`, through its origin `o_{i-1}`).
//! `B_T_0` (the base transform) places the robot's base frame 0 in B (the proximal fragment,
//! fixed to the table); `⁶T_A` (the tool transform) is the fixation: flange, fixing support and
//! Schanz screws, ending in the distal fragment's frame A.
//!
//! ## Jacobian and torques
//!
//! The twist of A is Kane's `u = [v; ω]` (v of A's origin, ω, both in B), and
//!
//! ```text
//!   u = J(q) q̇,      column i of J:  [ z_{i-1} × (c - o_{i-1}) ;  z_{i-1} ]      (c: A's origin in B)
//!   τ = Jᵀ W                          (N m per joint; W = [f (N); m about A's origin (N m)])
//! ```
//!
//! `W` is the wrench the arm applies to the fragment (the one the Stewart legs supply through
//! Eq. 9, `M du/dt + C u - G - F_m`). The torque is what the joint motor applies to its distal
//! link, positive about `+z_{i-1}`. By virtual work `τ · δq = W · (J δq)`, so the power the
//! joints deliver, `Σ τᵢ q̇ᵢ`, is the power `W · u` delivered to the fragment (tested). The
//! arm's own link masses are not modelled: the torques are the share the fragment load adds
//! (what the robot's gravity compensation does not already carry).
//!
//! ## Inverse kinematics: closed form
//!
//! The arms reductio accepts have a spherical wrist and no lateral shoulder offset (checked at
//! load, [`SerialArm::closed_form_structure`]): `α₁ = ±90°`, `α₂ = 0`, `α₃ = ±90°`, `α₄ = ±90°`,
//! `α₅ = -α₄`, `α₆ = 0`, `d₂ = d₃ = d₅ = 0`, `a₄ = a₅ = a₆ = 0`: the KUKA KR, Stäubli RX and ABB
//! IRB families. Then
//!
//! ```text
//!   p_w = o₆ - d₆ z₆                       wrist centre (o₄ = o₅), a function of q₁..q₃ only
//!   θ₁  = atan2(p_w,y, p_w,x)  (+π for the `back` shoulder)
//!   in the arm plane (frame 1): p_w = a₂ e(θ₂) + L₃ e(θ₂ + θ₃ + φ₃),
//!       L₃ e(φ₃) = (a₃, -d₄ sin α₃),  cos(θ₃ + φ₃) = (|p_w|² - a₂² - L₃²) / (2 a₂ L₃)
//!   ³R₆ = Rz(θ₄) Ry(-sin α₄ · θ₅) Rz(θ₆)   (a Z-Y-Z decomposition)
//! ```
//!
//! A closed form rather than a numerical root solve: it needs no warm start, so a pose at any
//! time (a bisection of a limit crossing, a sample of a population) has one answer, and every
//! branch is explicit. The branch is declared in the robot file ([`Configuration`]): the
//! shoulder (`front`: the wrist centre on the side of axis 1 that link 1 points to, or `back`),
//! the elbow (`up`: the elbow above the shoulder-wrist line, or `down`) and the wrist (the sign
//! of θ₅). Each solution is checked by forward kinematics (to 1e-9 m and 1e-9 rad); a pose the
//! arm cannot reach is refused ([`ReachFault`]). Joint values are reported in the window
//! `(mid - 180°, mid + 180°]` about the middle of each joint's range (so a joint whose range
//! spans more than a turn, such as axis 4 or 6, does not jump inside its range except at that
//! window's edge); the range itself is a safety limit ([`crate::safety`]).

use super::pose::Pose;
use nalgebra::{Isometry3, Matrix6, Translation3, UnitQuaternion, Vector3, Vector6};
use serde::Serialize;
use std::f64::consts::PI;

/// One link in the standard DH convention, `ⁱ⁻¹Tᵢ = Rz(qᵢ + θ_offset) Tz(d) Tx(a) Rx(α)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DhLink {
    /// Link length `a` (m).
    pub a_m: f64,
    /// Link twist `α` (rad).
    pub alpha_rad: f64,
    /// Link offset `d` (m).
    pub d_m: f64,
    /// Joint angle offset: `θ = q + offset` (rad).
    pub theta_offset_rad: f64,
}

impl DhLink {
    /// `Rz(θ) Tz(d) Tx(a) Rx(α)` at the DH angle `theta` (rad).
    pub fn transform(&self, theta: f64) -> Isometry3<f64> {
        let rz = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), theta);
        let rx = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), self.alpha_rad);
        let (s, c) = theta.sin_cos();
        let t = Vector3::new(self.a_m * c, self.a_m * s, self.d_m);
        Isometry3::from_parts(Translation3::from(t), rz * rx)
    }
}

/// Side of axis 1 the wrist centre is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Shoulder {
    /// On the side link 1 points to at `θ₁ = atan2(p_w,y, p_w,x)`.
    Front,
    /// Turned half a turn: `θ₁ + π`.
    Back,
}

/// Side of the shoulder-wrist line the elbow is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Elbow {
    /// The elbow (origin of DH frame 2) above the line from the shoulder (frame 1) to the wrist
    /// centre, along the base's +z (outward from axis 1 when that line is vertical).
    Up,
    /// Below it.
    Down,
}

/// Sign of the wrist's middle joint angle `θ₅` (the DH angle, with its offset).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Wrist {
    /// `θ₅ > 0`.
    Positive,
    /// `θ₅ < 0`.
    Negative,
}

/// The inverse-kinematics branch: one of the eight solutions of a spherical-wrist arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Configuration {
    /// Shoulder branch.
    pub shoulder: Shoulder,
    /// Elbow branch.
    pub elbow: Elbow,
    /// Wrist branch.
    pub wrist: Wrist,
}

/// Why the arm cannot take a pose.
#[derive(Debug, Clone, PartialEq)]
pub enum ReachFault {
    /// The wrist centre is outside the annulus the upper arm and forearm can span.
    OutOfReach {
        /// Distance from the shoulder (DH frame 1) to the wrist centre (m).
        distance_m: f64,
        /// Shortest and longest reachable distance (m).
        reach_m: [f64; 2],
    },
    /// The wrist centre is on axis 1 (a shoulder singularity: θ₁ is undefined).
    OnAxisOne,
    /// The closed form did not reproduce the pose (a numerical breakdown near a singularity).
    NotReproduced {
        /// Position error of forward(inverse(pose)) (m).
        position_error_m: f64,
        /// Orientation error (rad).
        rotation_error_rad: f64,
    },
}

impl std::fmt::Display for ReachFault {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ReachFault::OutOfReach {
                distance_m,
                reach_m,
            } => write!(
                f,
                "pose out of the arm's reach: wrist centre {:.1} mm from the shoulder, reachable \
                 {:.1}-{:.1} mm",
                distance_m * 1e3,
                reach_m[0] * 1e3,
                reach_m[1] * 1e3
            ),
            ReachFault::OnAxisOne => write!(
                f,
                "wrist centre on axis 1 (shoulder singularity, joint 1 undefined)"
            ),
            ReachFault::NotReproduced {
                position_error_m,
                rotation_error_rad,
            } => write!(
                f,
                "inverse kinematics breaks down (forward kinematics misses the pose by {:.3e} m, \
                 {:.3e} rad), near a singular configuration",
                position_error_m, rotation_error_rad
            ),
        }
    }
}

/// A 6-axis serial arm holding the distal fragment (see the module docs for every symbol).
#[derive(Debug, Clone, PartialEq)]
pub struct SerialArm {
    /// The six links, base to flange.
    pub links: [DhLink; 6],
    /// Pose of the robot's base frame 0 in B, `B_T_0`.
    pub base: Isometry3<f64>,
    /// Pose of the fragment frame A in the flange frame F (DH frame 6), `⁶T_A`.
    pub tool: Isometry3<f64>,
    /// Joint ranges `[min, max]` (rad), per joint.
    pub joint_range_rad: [[f64; 2]; 6],
    /// Largest admissible torque magnitude per joint (N m), where declared.
    pub max_torque_n_m: [Option<f64>; 6],
    /// The inverse-kinematics branch.
    pub configuration: Configuration,
}

/// Tolerance of the forward-kinematics check of an inverse solution (m and rad).
const IK_CHECK: f64 = 1e-9;

impl SerialArm {
    /// Whether the links have the structure the closed form needs (module docs); `Err` names
    /// the first parameter that breaks it, as `(link index 0-based, parameter, why)`.
    pub fn closed_form_structure(links: &[DhLink; 6]) -> Result<(), (usize, &'static str, String)> {
        let quarter = |x: f64| (x.abs() - PI / 2.0).abs() < 1e-9;
        let zero = |x: f64| x.abs() < 1e-12;
        let twist = |i: usize, ok: bool, want: &str| {
            if ok {
                Ok(())
            } else {
                Err((
                    i,
                    "alpha_deg",
                    format!("expected {want} for a spherical wrist with no shoulder offset"),
                ))
            }
        };
        twist(0, quarter(links[0].alpha_rad), "±90")?;
        twist(1, zero(links[1].alpha_rad), "0")?;
        twist(2, quarter(links[2].alpha_rad), "±90")?;
        twist(3, quarter(links[3].alpha_rad), "±90")?;
        twist(
            4,
            quarter(links[4].alpha_rad) && zero(links[4].alpha_rad + links[3].alpha_rad),
            "minus link 4's",
        )?;
        twist(5, zero(links[5].alpha_rad), "0")?;
        for (i, field, v) in [
            (1, "d_mm", links[1].d_m),
            (2, "d_mm", links[2].d_m),
            (4, "d_mm", links[4].d_m),
            (3, "a_mm", links[3].a_m),
            (4, "a_mm", links[4].a_m),
            (5, "a_mm", links[5].a_m),
        ] {
            if !zero(v) {
                return Err((
                    i,
                    field,
                    "expected 0 for a spherical wrist with no shoulder offset (the closed-form \
                     inverse kinematics needs it)"
                        .into(),
                ));
            }
        }
        if zero(links[1].a_m) {
            return Err((1, "a_mm", "expected an upper arm of non-zero length".into()));
        }
        if zero(links[2].a_m) && zero(links[3].d_m) {
            return Err((3, "d_mm", "expected a forearm of non-zero length".into()));
        }
        Ok(())
    }

    /// Poses in B of DH frames 0..6 at joint values `q` (rad): `frames[i] = B_T_i`.
    pub fn frames(&self, q: &Vector6<f64>) -> [Isometry3<f64>; 7] {
        let mut out = [self.base; 7];
        for i in 0..6 {
            let link = &self.links[i];
            out[i + 1] = out[i] * link.transform(q[i] + link.theta_offset_rad);
        }
        out
    }

    /// Pose of A in B at joint values `q` (forward kinematics).
    pub fn forward(&self, q: &Vector6<f64>) -> Pose {
        let t = self.frames(q)[6] * self.tool;
        Pose {
            position: t.translation.vector,
            rotation: t.rotation,
        }
    }

    /// The geometric Jacobian of A's origin at `q`: `u = J q̇` (module docs).
    pub fn jacobian(&self, q: &Vector6<f64>) -> Matrix6<f64> {
        let frames = self.frames(q);
        let c = (frames[6] * self.tool).translation.vector;
        let mut j = Matrix6::zeros();
        for (i, frame) in frames.iter().take(6).enumerate() {
            let z = frame.rotation * Vector3::z();
            let v = z.cross(&(c - frame.translation.vector));
            j.fixed_view_mut::<3, 1>(0, i).copy_from(&v);
            j.fixed_view_mut::<3, 1>(3, i).copy_from(&z);
        }
        j
    }

    /// Joint torques (N m) that apply the wrench `wrench` (`[f (N); m about A's origin (N m)]`,
    /// in B) to the fragment at `q`: `τ = Jᵀ W`.
    pub fn torques(&self, q: &Vector6<f64>, wrench: &Vector6<f64>) -> Vector6<f64> {
        self.jacobian(q).transpose() * wrench
    }

    /// Joint values (rad) that put A at `pose`, on the declared branch (closed form, module
    /// docs), each in the window of width 2π centred on the middle of its range.
    ///
    /// # Errors
    /// [`ReachFault`]: the pose is out of reach, on axis 1, or not reproduced.
    pub fn inverse(&self, pose: &Pose) -> Result<Vector6<f64>, ReachFault> {
        let l = &self.links;
        let target = Isometry3::from_parts(Translation3::from(pose.position), pose.rotation);
        // Flange (DH frame 6) in the base frame 0.
        let flange = self.base.inverse() * target * self.tool.inverse();
        let z6 = flange.rotation * Vector3::z();
        let wrist = flange.translation.vector - z6 * l[5].d_m;
        if wrist.x.hypot(wrist.y) < 1e-12 {
            return Err(ReachFault::OnAxisOne);
        }
        let theta1 = wrist.y.atan2(wrist.x)
            + match self.configuration.shoulder {
                Shoulder::Front => 0.0,
                Shoulder::Back => PI,
            };
        let frame1 = l[0].transform(theta1);
        // The wrist centre in frame 1: in its x-y plane, the plane of joints 2 and 3.
        let r = frame1.inverse_transform_point(&wrist.into()).coords;
        let (w_x, w_y) = (l[2].a_m, -l[3].d_m * l[2].alpha_rad.sin());
        let forearm = w_x.hypot(w_y);
        let phi3 = w_y.atan2(w_x);
        let upper = l[1].a_m;
        let distance = r.x.hypot(r.y);
        let cos_beta =
            (distance * distance - upper * upper - forearm * forearm) / (2.0 * upper * forearm);
        if !(-1.0..=1.0).contains(&cos_beta) {
            return Err(ReachFault::OutOfReach {
                distance_m: distance,
                reach_m: [(upper - forearm).abs(), upper + forearm],
            });
        }
        let planar = |beta: f64| {
            let theta2 =
                r.y.atan2(r.x) - (forearm * beta.sin()).atan2(upper + forearm * beta.cos());
            (theta2, beta - phi3)
        };
        // The elbow's side of the shoulder-wrist chord, along the base's +z made normal to it.
        let elbow_side = |theta2: f64| {
            let elbow =
                frame1 * nalgebra::Point3::new(upper * theta2.cos(), upper * theta2.sin(), 0.0);
            let shoulder = frame1.translation.vector;
            let chord = (wrist - shoulder).normalize();
            let mut up = Vector3::z() - chord * chord.z;
            if up.norm() < 1e-9 {
                up = Vector3::new(theta1.cos(), theta1.sin(), 0.0);
            }
            (elbow.coords - shoulder).dot(&up)
        };
        let beta = cos_beta.acos();
        let (mut theta2, mut theta3) = planar(beta);
        let want_up = self.configuration.elbow == Elbow::Up;
        if (elbow_side(theta2) > 0.0) != want_up {
            (theta2, theta3) = planar(-beta);
        }
        let r03 = (frame1 * l[1].transform(theta2) * l[2].transform(theta3)).rotation;
        let r36 = (r03.inverse() * flange.rotation).to_rotation_matrix();
        let m = r36.matrix();
        // Z-Y-Z: ³R₆ = Rz(a) Ry(b) Rz(c), b = -sin α₄ θ₅.
        let s4 = l[3].alpha_rad.sin().signum();
        let theta5_positive = self.configuration.wrist == Wrist::Positive;
        let b_positive = theta5_positive == (s4 < 0.0);
        let sb = m[(0, 2)].hypot(m[(1, 2)]);
        let (a, b, c) = if b_positive {
            (
                m[(1, 2)].atan2(m[(0, 2)]),
                sb.atan2(m[(2, 2)]),
                m[(2, 1)].atan2(-m[(2, 0)]),
            )
        } else {
            (
                (-m[(1, 2)]).atan2(-m[(0, 2)]),
                -sb.atan2(m[(2, 2)]),
                (-m[(2, 1)]).atan2(m[(2, 0)]),
            )
        };
        let theta = [theta1, theta2, theta3, a, -s4 * b, c];
        let q = Vector6::from_fn(|i, _| {
            let [lo, hi] = self.joint_range_rad[i];
            let mid = 0.5 * (lo + hi);
            let x = theta[i] - l[i].theta_offset_rad;
            // Into (mid - π, mid + π].
            x - 2.0 * PI * ((x - mid - PI) / (2.0 * PI)).ceil()
        });
        let back = self.forward(&q);
        let position_error_m = (back.position - pose.position).norm();
        let rotation_error_rad = back.rotation.angle_to(&pose.rotation);
        if !(position_error_m <= IK_CHECK && rotation_error_rad <= IK_CHECK) {
            return Err(ReachFault::NotReproduced {
                position_error_m,
                rotation_error_rad,
            });
        }
        Ok(q)
    }
}
