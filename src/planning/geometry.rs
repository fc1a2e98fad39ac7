//! Fragment-end geometry and the distance query between the two fragment ends.
//!
//! Each fragment end is the shaft near the fracture: a solid cylinder of radius `r` about the
//! bone axis (X), cut by the fracture plane through the origin of its own frame and closed at
//! `end_length` from the fracture by a transverse plane:
//!
//! ```text
//!   proximal (in B):  { p : |p_yz| <= r,  n·p >= 0,  p_x <= ℓ }
//!   distal   (in A):  { p : |p_yz| <= r,  n·p <= 0,  p_x >= -ℓ }
//!   n = (cos γ, sin γ cos ψ, sin γ sin ψ)     γ = obliquity (0: transverse), ψ = its direction
//! ```
//!
//! At the reduced pose (A = B) the two ends meet along the fracture plane. Both bodies are
//! convex; each is represented by the convex hull of two regular N-gons (one on the fracture
//! plane, one on the far cut) *circumscribed* about the circle of radius `r` (vertex radius
//! `r / cos(π/N)`, edges at half-step angles so the flats face ±Y and ±Z). The polytope contains
//! the cylinder, so the distance it gives is never larger than the true one (conservative for a
//! clearance constraint) and smaller by at most `r (1/cos(π/N) - 1)` (0.016 mm for r = 13.5 mm,
//! N = 64).
//!
//! The distance between the two convex polytopes is found by the Gilbert-Johnson-Keerthi (GJK)
//! algorithm on their Minkowski difference, with the closest point of each simplex found by
//! enumerating its faces (at most 15 for a tetrahedron: simple and robust). Written here rather
//! than taken from parry3d: parry3d 0.31 is f32 by default, built on a second linear-algebra
//! stack (glam) next to nalgebra, and the one query needed (distance of two small convex
//! polytopes) is about 150 lines, tested below against hand-computed cases.

use crate::mechanics::pose::Pose;
use nalgebra::{Matrix3, Vector3};

/// A convex fragment end: its vertices in its own frame (m).
#[derive(Debug, Clone, PartialEq)]
pub struct FragmentEnd {
    /// Hull vertices (m), in the fragment's frame (B for the proximal, A for the distal end).
    pub vertices: Vec<Vector3<f64>>,
}

/// The shape of both fragment ends.
#[derive(Debug, Clone, PartialEq)]
pub struct FractureGeometry {
    /// Shaft radius `r` (m).
    pub radius: f64,
    /// Length of each modelled end from the fracture centre (m).
    pub end_length: f64,
    /// Unit normal `n` of the fracture plane (pointing into the proximal fragment).
    pub plane_normal: Vector3<f64>,
    /// Proximal end (in B).
    pub proximal: FragmentEnd,
    /// Distal end (in A).
    pub distal: FragmentEnd,
}

impl FractureGeometry {
    /// Both ends of a shaft of `radius` (m) with a fracture plane of obliquity `obliquity`
    /// (rad, 0 transverse, < 90°) tilted towards direction `direction` (rad, in the YZ plane
    /// from +Y towards +Z), each end `end_length` (m) long, with `sides`-gons.
    pub fn new(radius: f64, end_length: f64, obliquity: f64, direction: f64, sides: usize) -> Self {
        let n = Vector3::new(
            obliquity.cos(),
            obliquity.sin() * direction.cos(),
            obliquity.sin() * direction.sin(),
        );
        let vertex_radius = radius / (std::f64::consts::PI / sides as f64).cos();
        let mut proximal = Vec::with_capacity(2 * sides);
        let mut distal = Vec::with_capacity(2 * sides);
        for k in 0..sides {
            let phi = 2.0 * std::f64::consts::PI * (k as f64 + 0.5) / sides as f64;
            let (y, z) = (vertex_radius * phi.cos(), vertex_radius * phi.sin());
            // On the fracture plane: n_x x + n_y y + n_z z = 0.
            let x_plane = -(n.y * y + n.z * z) / n.x;
            let on_plane = Vector3::new(x_plane, y, z);
            proximal.push(on_plane);
            proximal.push(Vector3::new(end_length, y, z));
            distal.push(on_plane);
            distal.push(Vector3::new(-end_length, y, z));
        }
        FractureGeometry {
            radius,
            end_length,
            plane_normal: n,
            proximal: FragmentEnd { vertices: proximal },
            distal: FragmentEnd { vertices: distal },
        }
    }

    /// The largest distance (m) of a distal vertex from A's origin: no point of the distal end
    /// moves farther than `|Δp| + r_max |θ|` along the geodesic between two poses.
    pub fn distal_reach(&self) -> f64 {
        self.distal
            .vertices
            .iter()
            .map(|v| v.norm())
            .fold(0.0, f64::max)
    }

    /// A lower bound (m) of the clearance all along the geodesic from `a` to `b`, from the
    /// clearances `da`, `db` at its ends: the clearance is 1-Lipschitz in the largest point
    /// displacement, at most `δ = |Δp| + r_max |θ|` along the segment, so
    /// `min d >= (d_a + d_b - δ) / 2`.
    pub fn segment_clearance_bound(&self, a: &Pose, b: &Pose, da: f64, db: f64) -> f64 {
        let theta = (b.rotation * a.rotation.inverse()).angle();
        let delta = (b.position - a.position).norm() + self.distal_reach() * theta;
        (0.5 * (da + db - delta)).min(da).min(db)
    }

    /// A lower bound (m) of the clearance along the geodesic from `a` to `b`, refined by
    /// bisection (at most `depth` levels) wherever [`Self::segment_clearance_bound`] falls
    /// below `required` while the sampled clearances do not: conservative advancement, so a
    /// segment that starts close to the limit can still be shown clear.
    pub fn segment_clearance(
        &self,
        a: &Pose,
        b: &Pose,
        da: f64,
        db: f64,
        required: f64,
        depth: u32,
    ) -> f64 {
        let bound = self.segment_clearance_bound(a, b, da, db);
        if bound >= required || depth == 0 || da.min(db) < required {
            return bound;
        }
        let theta = (b.rotation * a.rotation.inverse()).scaled_axis();
        let mid = Pose {
            position: (a.position + b.position) * 0.5,
            rotation: nalgebra::UnitQuaternion::from_scaled_axis(theta * 0.5) * a.rotation,
        };
        let dm = self.clearance(&mid);
        self.segment_clearance(a, &mid, da, dm, required, depth - 1)
            .min(self.segment_clearance(&mid, b, dm, db, required, depth - 1))
    }

    /// Distance (m) between the proximal end (fixed in B) and the distal end at `pose` (A in B);
    /// 0 when they touch or overlap.
    pub fn clearance(&self, pose: &Pose) -> f64 {
        let rot = pose.rotation.to_rotation_matrix().into_inner();
        convex_distance(
            &self.proximal,
            &Matrix3::identity(),
            &Vector3::zeros(),
            &self.distal,
            &rot,
            &pose.position,
        )
    }
}

/// The support point of a body at rotation `rot` and position `pos`, along `d` (in B).
fn support(
    body: &FragmentEnd,
    rot: &Matrix3<f64>,
    pos: &Vector3<f64>,
    d: &Vector3<f64>,
) -> Vector3<f64> {
    let local = rot.transpose() * d;
    let mut best = &body.vertices[0];
    let mut best_dot = best.dot(&local);
    for v in &body.vertices[1..] {
        let dot = v.dot(&local);
        if dot > best_dot {
            best_dot = dot;
            best = v;
        }
    }
    pos + rot * best
}

/// The point of the simplex `points` (1 to 4 points) closest to the origin, and the indices of
/// the points whose face contains it (the reduced simplex).
fn closest_on_simplex(points: &[Vector3<f64>]) -> (Vector3<f64>, Vec<usize>) {
    let n = points.len();
    let mut best: Option<(f64, Vector3<f64>, Vec<usize>)> = None;
    for mask in 1u32..(1 << n) {
        let idx: Vec<usize> = (0..n).filter(|i| mask & (1 << i) != 0).collect();
        let Some((x, lambda)) = affine_closest(points, &idx) else {
            continue;
        };
        if lambda.iter().any(|&l| l <= 0.0) && idx.len() > 1 {
            continue;
        }
        let d2 = x.norm_squared();
        if best.as_ref().is_none_or(|(b, _, _)| d2 < *b) {
            best = Some((d2, x, idx));
        }
    }
    match best {
        Some((_, x, idx)) => (x, idx),
        // Unreachable: every single point is a valid face.
        None => (points[0], vec![0]),
    }
}

/// Closest point to the origin on the affine hull of `points[idx]`, with its barycentric
/// coordinates; `None` if the points are affinely dependent.
fn affine_closest(points: &[Vector3<f64>], idx: &[usize]) -> Option<(Vector3<f64>, Vec<f64>)> {
    let p0 = points[idx[0]];
    let m = idx.len() - 1;
    if m == 0 {
        return Some((p0, vec![1.0]));
    }
    let d: Vec<Vector3<f64>> = idx[1..].iter().map(|&i| points[i] - p0).collect();
    // Gram system G μ = -Dᵀ p0.
    let mut g = nalgebra::DMatrix::<f64>::zeros(m, m);
    let mut rhs = nalgebra::DVector::<f64>::zeros(m);
    for i in 0..m {
        for j in 0..m {
            g[(i, j)] = d[i].dot(&d[j]);
        }
        rhs[i] = -d[i].dot(&p0);
    }
    let scale = (0..m).map(|i| g[(i, i)]).fold(0.0, f64::max);
    let det = g.determinant();
    if det.is_nan() || det.abs() <= 1e-12 * scale.powi(m as i32) {
        return None;
    }
    let mu = g.lu().solve(&rhs)?;
    let mut x = p0;
    for (i, di) in d.iter().enumerate() {
        x += di * mu[i];
    }
    let mut lambda = vec![1.0 - mu.sum()];
    lambda.extend(mu.iter());
    Some((x, lambda))
}

/// Distance (m) between two convex bodies (vertex sets placed at `rot_a`, `pos_a` and `rot_b`,
/// `pos_b`), by GJK on the Minkowski difference `A - B`; 0 when they intersect.
pub fn convex_distance(
    a: &FragmentEnd,
    rot_a: &Matrix3<f64>,
    pos_a: &Vector3<f64>,
    b: &FragmentEnd,
    rot_b: &Matrix3<f64>,
    pos_b: &Vector3<f64>,
) -> f64 {
    let minkowski = |d: &Vector3<f64>| support(a, rot_a, pos_a, d) - support(b, rot_b, pos_b, &-d);
    let mut simplex = vec![minkowski(&(pos_b - pos_a + Vector3::new(1e-9, 0.0, 0.0)))];
    let mut v = simplex[0];
    for _ in 0..100 {
        let v2 = v.norm_squared();
        if v2 < 1e-24 {
            return 0.0;
        }
        let w = minkowski(&-v);
        // Progress test: the support point along -v gets no closer than |v| (to 1e-12 relative).
        if v2 - v.dot(&w) <= 1e-12 * v2 || simplex.iter().any(|p| (p - w).norm_squared() < 1e-26) {
            return v2.sqrt();
        }
        simplex.push(w);
        let (closest, kept) = closest_on_simplex(&simplex);
        if kept.len() == 4 {
            return 0.0;
        }
        simplex = kept.iter().map(|&i| simplex[i]).collect();
        if closest.norm_squared() >= v2 {
            // No progress (numerical limit): v is the answer.
            return v2.sqrt();
        }
        v = closest;
    }
    v.norm()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::UnitQuaternion;

    const R: f64 = 0.0135;
    const L: f64 = 0.06;

    fn transverse() -> FractureGeometry {
        FractureGeometry::new(R, L, 0.0, 0.0, 64)
    }

    fn pose(x: f64, y: f64, z: f64, rot: UnitQuaternion<f64>) -> Pose {
        Pose {
            position: Vector3::new(x, y, z),
            rotation: rot,
        }
    }

    #[test]
    fn touching_ends_and_axial_gap() {
        let g = transverse();
        let id = UnitQuaternion::identity();
        assert!(g.clearance(&pose(0.0, 0.0, 0.0, id)) < 1e-12);
        // Coaxial, distal end 3 mm distal (-X): the faces are 3 mm apart.
        assert!((g.clearance(&pose(-0.003, 0.0, 0.0, id)) - 0.003).abs() < 1e-10);
        // Overlapping (shortened by 5 mm, coaxial): in collision.
        assert_eq!(g.clearance(&pose(0.005, 0.0, 0.0, id)), 0.0);
        // Oblique 30°: an axial gap g separates the planes by g cos 30°.
        let o = FractureGeometry::new(R, L, 30f64.to_radians(), 0.0, 64);
        let d = o.clearance(&pose(-0.004, 0.0, 0.0, id));
        assert!((d - 0.004 * 30f64.to_radians().cos()).abs() < 1e-10, "{d}");
    }

    #[test]
    fn parallel_cylinders_side_by_side() {
        let g = transverse();
        let id = UnitQuaternion::identity();
        // Overlapping 20 mm along the axis, axes 30 mm apart along Y and then along Z: the shafts
        // are 30 - 2 r = 3 mm apart (flats of the circumscribed polygon face ±Y and ±Z).
        for (y, z) in [(0.030, 0.0), (0.0, -0.030)] {
            let d = g.clearance(&pose(0.020, y, z, id));
            assert!((d - (0.030 - 2.0 * R)).abs() < 1e-10, "{d}");
        }
        // At 45° the polygon's corner-to-corner distance is within the declared bound of the
        // true 3 mm.
        let s = 0.030 / 2f64.sqrt();
        let d = g.clearance(&pose(0.020, s, s, id));
        let bound = 2.0 * R * (1.0 / (std::f64::consts::PI / 64.0).cos() - 1.0);
        assert!(d <= 0.003 + 1e-12 && d >= 0.003 - bound, "{d}");
    }

    #[test]
    fn crossed_cylinders() {
        let g = transverse();
        // Distal rotated 90° about Z: its shaft runs along -Y from the fracture centre. Placed
        // 20 mm proximal, 30 mm lateral and 35 mm anterior, it crosses above the proximal shaft
        // (axes 35 mm apart along Z): clearance 35 - 2 r.
        let rot = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2);
        let d = g.clearance(&pose(0.020, 0.030, 0.035, rot));
        assert!((d - (0.035 - 2.0 * R)).abs() < 1e-10, "{d}");
        // Lowered to 20 mm: the shafts interpenetrate.
        assert_eq!(g.clearance(&pose(0.020, 0.030, 0.020, rot)), 0.0);
    }

    #[test]
    fn far_apart_is_point_to_face() {
        // Distal 100 mm distal of the proximal far end's plane region: distance between the two
        // fracture faces, coaxial.
        let g = transverse();
        let d = g.clearance(&pose(-0.1, 0.0, 0.0, UnitQuaternion::identity()));
        assert!((d - 0.1).abs() < 1e-10);
    }
}
