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

/// Bisection levels of [`FractureGeometry::segment_clearance`]: a segment one sample step
/// (1 mm) long is refined down to about 1 um.
pub const BISECTION_DEPTH: u32 = 10;

/// A convex fragment end: the hull of two regular `sides`-gons, one on the fracture plane and
/// one on the far cut, in its own frame (m).
#[derive(Debug, Clone, PartialEq)]
pub struct FragmentEnd {
    /// Hull vertices (m), in the fragment's frame (B for the proximal, A for the distal end):
    /// `vertices[2k]` on the fracture plane and `vertices[2k + 1]` on the far cut, both at the
    /// polygon angle `φ_k = 2π (k + ½) / sides`.
    pub vertices: Vec<Vector3<f64>>,
    /// Sides of each polygon.
    sides: usize,
    /// Unit normal of the fracture plane.
    plane_normal: Vector3<f64>,
}

impl FragmentEnd {
    /// The index of the vertex with the largest `v · l` (the first such index, as a scan over
    /// [`Self::vertices`] would find).
    ///
    /// On the far polygon `v · l = x ℓ_x + ρ (cos φ ℓ_y + sin φ ℓ_z)` is largest at the polygon
    /// angle nearest `atan2(ℓ_z, ℓ_y)`. On the fracture plane `x = -(n_y y + n_z z) / n_x`, so
    /// `v · l = y (ℓ_y - ℓ_x n_y / n_x) + z (ℓ_z - ℓ_x n_z / n_x)`, largest at the angle nearest
    /// that direction's. The three vertices about each nearest angle are compared exactly, so the
    /// query costs six dot products instead of `2 · sides`.
    fn support_index(&self, l: &Vector3<f64>) -> usize {
        let n = self.sides as i64;
        let step = std::f64::consts::TAU / self.sides as f64;
        let nearest = |ey: f64, ez: f64| (ez.atan2(ey) / step - 0.5).round() as i64;
        let nrm = &self.plane_normal;
        let on_plane = nearest(l.y - l.x * nrm.y / nrm.x, l.z - l.x * nrm.z / nrm.x);
        let far = nearest(l.y, l.z);
        let candidates = (-1..=1)
            .map(|o| 2 * (on_plane + o).rem_euclid(n) as usize)
            .chain((-1..=1).map(|o| 2 * (far + o).rem_euclid(n) as usize + 1));
        let mut best = (usize::MAX, f64::NEG_INFINITY);
        for i in candidates {
            let dot = self.vertices[i].dot(l);
            if dot > best.1 || (dot == best.1 && i < best.0) {
                best = (i, dot);
            }
        }
        best.0
    }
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
    /// How far the distal end's vertices reach from A's origin (m), for the clearance bound
    /// of a segment ([`Self::segment_clearance_bound`]).
    distal_reach: DistalReach,
}

/// The extent of the distal end's vertices (m), in A.
#[derive(Debug, Clone, Copy, PartialEq)]
struct DistalReach {
    /// `r_max = max |v|`.
    full: f64,
    /// `ℓ_x = max |v_x|`, along the bone axis.
    axial: f64,
    /// `ρ = max |v_yz|`, across it (the polygons' vertex radius).
    radial: f64,
}

impl DistalReach {
    fn of(vertices: &[Vector3<f64>]) -> Self {
        let max = |f: &dyn Fn(&Vector3<f64>) -> f64| vertices.iter().map(f).fold(0.0, f64::max);
        DistalReach {
            full: max(&|v| v.norm()),
            axial: max(&|v| v.x.abs()),
            radial: max(&|v| v.y.hypot(v.z)),
        }
    }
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
        let distal_reach = DistalReach::of(&distal);
        FractureGeometry {
            radius,
            distal_reach,
            end_length,
            plane_normal: n,
            proximal: FragmentEnd {
                vertices: proximal,
                sides,
                plane_normal: n,
            },
            distal: FragmentEnd {
                vertices: distal,
                sides,
                plane_normal: n,
            },
        }
    }

    /// The largest distance (m) of a distal vertex from A's origin: no point of the distal end
    /// moves farther than `|Δp| + r_max |θ|` along the geodesic between two poses.
    pub fn distal_reach(&self) -> f64 {
        self.distal_reach.full
    }

    /// An upper bound (m) of the distance of every distal point from the line through A's
    /// origin along the unit vector `axis` (in A). A point `v = (x, v_yz)` of the end has
    /// `|x| <= ℓ_x` (the largest `|x|` of its vertices) and `|v_yz| <= ρ` (the vertex radius), so
    ///
    /// ```text
    ///   |axis × v| <= |x| |axis × e_x| + |axis × v_yz| <= ℓ_x sin β + ρ,   sin β = |axis × e_x|
    /// ```
    ///
    /// and `|axis × v| <= |v| <= r_max` ([`Self::distal_reach`]); the smaller of the two is
    /// returned. For a rotation about the bone axis (β = 0) this is the shaft's radius instead
    /// of the reach of its far corners.
    pub fn distal_reach_from_axis(&self, axis: &Vector3<f64>) -> f64 {
        let sin_beta = axis.cross(&Vector3::x()).norm().min(1.0);
        let r = &self.distal_reach;
        (r.axial * sin_beta + r.radial).min(r.full)
    }

    /// A lower bound (m) of the clearance all along the geodesic from `a` to `b`, from the
    /// clearances `da`, `db` at its ends. Along the geodesic (position linear, rotation
    /// `exp(s θ) R_a`, `s` in [0, 1]) a distal point `v` (in A) sits at `p(s) + exp(s θ) R_a v`
    /// in B and moves at most
    ///
    /// ```text
    ///   δ = |Δp| + |θ| max_v |θ̂ × R_a v| = |Δp| + |θ| max_v |(R_aᵀ θ̂) × v|
    /// ```
    ///
    /// (a rotation about `θ̂` keeps every point's distance from that axis), bounded by
    /// [`Self::distal_reach_from_axis`] of `R_aᵀ θ̂`. The clearance is 1-Lipschitz in the largest
    /// point displacement, so `min d >= (d_a + d_b - δ) / 2`.
    pub fn segment_clearance_bound(&self, a: &Pose, b: &Pose, da: f64, db: f64) -> f64 {
        let theta = (b.rotation * a.rotation.inverse()).scaled_axis();
        let angle = theta.norm();
        let reach = if angle > 0.0 {
            self.distal_reach_from_axis(&(a.rotation.inverse() * (theta / angle)))
        } else {
            0.0
        };
        let delta = (b.position - a.position).norm() + reach * angle;
        (0.5 * (da + db - delta)).min(da).min(db)
    }

    /// A lower bound (m) of the clearance along the geodesic between the poses of `a` and `b`
    /// (each a pose and its clearance), refined by bisection (at most [`BISECTION_DEPTH`]
    /// levels) wherever [`Self::segment_clearance_bound`] falls below `required` while the
    /// sampled clearances do not: conservative advancement, so a segment that starts close to
    /// the limit can still be shown clear.
    ///
    /// `hint` is a separating direction near the segment's, for the clearances of the
    /// bisection points ([`Self::clearance_near`]); it is updated.
    pub fn segment_clearance(
        &self,
        a: (&Pose, f64),
        b: (&Pose, f64),
        required: f64,
        hint: &mut Vector3<f64>,
    ) -> f64 {
        self.bisect(a, b, required, BISECTION_DEPTH, hint)
    }

    fn bisect(
        &self,
        (a, da): (&Pose, f64),
        (b, db): (&Pose, f64),
        required: f64,
        depth: u32,
        hint: &mut Vector3<f64>,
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
        let dm = self.clearance_near(&mid, hint);
        self.bisect((a, da), (&mid, dm), required, depth - 1, hint)
            .min(self.bisect((&mid, dm), (b, db), required, depth - 1, hint))
    }

    /// Distance (m) between the proximal end (fixed in B) and the distal end at `pose` (A in B);
    /// 0 when they touch or overlap.
    pub fn clearance(&self, pose: &Pose) -> f64 {
        self.clearance_near(pose, &mut Vector3::zeros())
    }

    /// [`Self::clearance`], with the GJK search started from `hint`, the separating direction
    /// of a nearby pose (zero: none), which it then replaces with this pose's. Along a path, the
    /// closest features change little from one sample to the next, so the search starts next
    /// to its answer and takes fewer iterations; the distance is the same to the stopping
    /// tolerance of [`convex_distance`] (1e-12 relative), not to the last bit.
    pub fn clearance_near(&self, pose: &Pose, hint: &mut Vector3<f64>) -> f64 {
        let rot = pose.rotation.to_rotation_matrix().into_inner();
        let (distance, separation) = convex_distance(
            &self.proximal,
            &Matrix3::identity(),
            &Vector3::zeros(),
            &self.distal,
            &rot,
            &pose.position,
            hint,
        );
        *hint = separation;
        distance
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
    pos + rot * body.vertices[body.support_index(&local)]
}

/// A simplex of the GJK iteration: 1 to 4 points of the Minkowski difference, kept on the
/// stack (the query runs millions of times per plan).
#[derive(Debug, Clone, Copy)]
struct Simplex {
    points: [Vector3<f64>; 4],
    len: usize,
}

impl Simplex {
    fn point(p: Vector3<f64>) -> Self {
        Simplex {
            points: [p; 4],
            len: 1,
        }
    }

    fn push(&mut self, p: Vector3<f64>) {
        self.points[self.len] = p;
        self.len += 1;
    }

    fn contains(&self, w: &Vector3<f64>) -> bool {
        self.points[..self.len]
            .iter()
            .any(|p| (p - w).norm_squared() < 1e-26)
    }
}

/// The point of `simplex` closest to the origin, and the sub-simplex of the points whose face
/// contains it. Only the faces that contain the newest point (the last) are tried, at most 8
/// for a tetrahedron: the rest of the simplex is the previous one, whose closest point `v`
/// the newest point `w` improves on (`v · w < |v|²`), so the new closest point lies on a face
/// with `w`; when it does not improve, [`convex_distance`] stops at `v` either way.
fn closest_on_simplex(simplex: &Simplex) -> (Vector3<f64>, Simplex) {
    let n = simplex.len;
    let newest = 1u32 << (n - 1);
    let mut best: Option<(f64, Vector3<f64>, Simplex)> = None;
    for mask in (1u32..(1 << n)).filter(|m| m & newest != 0) {
        let mut face = Simplex::point(simplex.points[0]);
        face.len = 0;
        for i in (0..n).filter(|i| mask & (1 << i) != 0) {
            face.push(simplex.points[i]);
        }
        let Some((x, all_positive)) = affine_closest(&face) else {
            continue;
        };
        if !all_positive && face.len > 1 {
            continue;
        }
        let d2 = x.norm_squared();
        if best.as_ref().is_none_or(|(b, _, _)| d2 < *b) {
            best = Some((d2, x, face));
        }
    }
    match best {
        Some((_, x, face)) => (x, face),
        // Unreachable: every single point is a valid face.
        None => (simplex.points[0], Simplex::point(simplex.points[0])),
    }
}

/// Closest point to the origin on the affine hull of `face`, and whether its barycentric
/// coordinates are all positive (the point lies inside the face); `None` if the points are
/// affinely dependent. The Gram system `G μ = -Dᵀ p0` (`D` the edges from `p0`) is solved in a
/// fixed-size matrix of its own order.
fn affine_closest(face: &Simplex) -> Option<(Vector3<f64>, bool)> {
    let p0 = face.points[0];
    let m = face.len - 1;
    let d = [
        face.points[1] - p0,
        face.points[2] - p0,
        face.points[3] - p0,
    ];
    macro_rules! solve {
        ($order:literal) => {{
            let g = nalgebra::SMatrix::<f64, $order, $order>::from_fn(|i, j| d[i].dot(&d[j]));
            let rhs = nalgebra::SVector::<f64, $order>::from_fn(|i, _| -d[i].dot(&p0));
            let scale = (0..$order).map(|i| g[(i, i)]).fold(0.0, f64::max);
            let det = g.determinant();
            if det.is_nan() || det.abs() <= 1e-12 * scale.powi($order) {
                return None;
            }
            let mu = g.lu().solve(&rhs)?;
            let mut x = p0;
            for i in 0..$order {
                x += d[i] * mu[i];
            }
            let all_positive = 1.0 - mu.sum() > 0.0 && mu.iter().all(|&l| l > 0.0);
            Some((x, all_positive))
        }};
    }
    match m {
        0 => Some((p0, true)),
        1 => solve!(1),
        2 => solve!(2),
        _ => solve!(3),
    }
}

/// Distance (m) between two convex bodies (vertex sets placed at `rot_a`, `pos_a` and `rot_b`,
/// `pos_b`), by GJK on the Minkowski difference `A - B`; 0 when they intersect. Also returns
/// the point `v` of `A - B` closest to the origin (zero when they intersect): `-v` points from
/// A towards B.
///
/// The search starts from the support point along `-hint` (a previous `v`, near this one), or,
/// when `hint` is zero, along `pos_a - pos_b`.
pub fn convex_distance(
    a: &FragmentEnd,
    rot_a: &Matrix3<f64>,
    pos_a: &Vector3<f64>,
    b: &FragmentEnd,
    rot_b: &Matrix3<f64>,
    pos_b: &Vector3<f64>,
    hint: &Vector3<f64>,
) -> (f64, Vector3<f64>) {
    let minkowski = |d: &Vector3<f64>| support(a, rot_a, pos_a, d) - support(b, rot_b, pos_b, &-d);
    let start = if hint.norm_squared() > 0.0 {
        -hint
    } else {
        pos_b - pos_a + Vector3::new(1e-9, 0.0, 0.0)
    };
    let mut simplex = Simplex::point(minkowski(&start));
    let mut v = simplex.points[0];
    let touching = (0.0, Vector3::zeros());
    for _ in 0..100 {
        let v2 = v.norm_squared();
        if v2 < 1e-24 {
            return touching;
        }
        let w = minkowski(&-v);
        // Progress test: the support point along -v gets no closer than |v| (to 1e-12 relative).
        if v2 - v.dot(&w) <= 1e-12 * v2 || simplex.contains(&w) {
            return (v2.sqrt(), v);
        }
        simplex.push(w);
        let (closest, kept) = closest_on_simplex(&simplex);
        if kept.len == 4 {
            return touching;
        }
        simplex = kept;
        if closest.norm_squared() >= v2 {
            // No progress (numerical limit): v is the answer.
            return (v2.sqrt(), v);
        }
        v = closest;
    }
    (v.norm(), v)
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
    fn support_index_equals_a_scan_of_every_vertex() {
        let g = FractureGeometry::new(R, L, 60f64.to_radians(), 0.7, 64);
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut uniform = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for end in [&g.proximal, &g.distal] {
            for _ in 0..2000 {
                let l = Vector3::new(uniform(), uniform(), uniform());
                let scan = (0..end.vertices.len()).fold(0, |b, i| {
                    if end.vertices[i].dot(&l) > end.vertices[b].dot(&l) {
                        i
                    } else {
                        b
                    }
                });
                assert_eq!(end.support_index(&l), scan, "{l:?}");
            }
        }
    }

    #[test]
    fn far_apart_is_point_to_face() {
        // Distal 100 mm distal of the proximal far end's plane region: distance between the two
        // fracture faces, coaxial.
        let g = transverse();
        let d = g.clearance(&pose(-0.1, 0.0, 0.0, UnitQuaternion::identity()));
        assert!((d - 0.1).abs() < 1e-10);
    }

    #[test]
    fn a_search_started_from_the_previous_pose_finds_the_same_distance() {
        // Along a path that slides an oblique fragment past the other, rotating, from 5 mm
        // apart into contact: the hinted query (hint carried from sample to sample) agrees with
        // the cold one to the stopping tolerance, and a contact returns a zero hint.
        let g = FractureGeometry::new(R, L, 50f64.to_radians(), 0.7, 64);
        let mut hint = Vector3::zeros();
        let mut touched = false;
        for k in 0..=400 {
            let s = k as f64 / 400.0;
            let rot = UnitQuaternion::from_scaled_axis(Vector3::new(0.2, -0.1, 0.3) * s);
            let p = pose(-0.005 + 0.006 * s, 0.012 * s - 0.004, 0.003 * s, rot);
            let cold = g.clearance(&p);
            let warm = g.clearance_near(&p, &mut hint);
            assert!(
                (warm - cold).abs() <= 1e-11 * cold.max(1e-3),
                "{k}: {warm} vs {cold}"
            );
            if cold == 0.0 {
                touched = true;
                assert_eq!(hint, Vector3::zeros());
            } else {
                assert!((hint.norm() - cold).abs() <= 1e-11 * cold.max(1e-3));
            }
        }
        assert!(touched, "the path must reach contact");
    }

    #[test]
    fn the_segment_bound_holds_along_dense_samples_and_is_tighter_about_the_bone_axis() {
        // Segments from near-contact poses, rotating about assorted axes: the bound never
        // exceeds the clearance at 200 points along the geodesic, and about the bone axis it
        // uses the shaft's radius, not the far corners' reach.
        let g = FractureGeometry::new(R, L, 35f64.to_radians(), 1.1, 64);
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut checked = 0;
        for _ in 0..60 {
            let a = pose(
                -0.004 + 0.002 * next(),
                0.003 * next(),
                0.003 * next(),
                UnitQuaternion::from_scaled_axis(Vector3::new(next(), next(), next()) * 0.05),
            );
            let step = Vector3::new(next(), next(), next()) * 0.001;
            let turn = Vector3::new(next() * 2.0, next() * 0.3, next() * 0.3) * 0.04;
            let b = Pose {
                position: a.position + step,
                rotation: UnitQuaternion::from_scaled_axis(turn) * a.rotation,
            };
            let (da, db) = (g.clearance(&a), g.clearance(&b));
            let bound = g.segment_clearance_bound(&a, &b, da, db);
            let mut lowest = f64::INFINITY;
            for k in 0..=200 {
                let s = k as f64 / 200.0;
                let p = Pose {
                    position: a.position + step * s,
                    rotation: UnitQuaternion::from_scaled_axis(turn * s) * a.rotation,
                };
                lowest = lowest.min(g.clearance(&p));
            }
            assert!(bound <= lowest + 1e-12, "{bound} > {lowest}");
            checked += 1;
        }
        assert_eq!(checked, 60);
        // About the bone axis at the reduced orientation: the radial reach only.
        let id = UnitQuaternion::identity();
        let a = pose(-0.003, 0.0, 0.0, id);
        let b = pose(
            -0.003,
            0.0,
            0.0,
            UnitQuaternion::from_scaled_axis(Vector3::x() * 0.1),
        );
        let (da, db) = (g.clearance(&a), g.clearance(&b));
        let bound = g.segment_clearance_bound(&a, &b, da, db);
        let rho = R / (std::f64::consts::PI / 64.0).cos();
        let expected = (0.5 * (da + db - rho * 0.1)).min(da).min(db);
        assert!((bound - expected).abs() < 1e-15, "{bound} vs {expected}");
        assert!(
            g.distal_reach() > 2.0 * rho,
            "the far corners reach farther"
        );
    }

    #[test]
    fn the_segment_check_never_accepts_a_segment_that_dips_below_the_limit() {
        // Segments through the neighbourhood of contact (oblique ends, mixed translation and
        // rotation about assorted axes), checked against a 1 mm limit: wherever 400 dense samples
        // of the geodesic find less than the limit, the check answers below it; the answer never
        // exceeds the least dense sample. Both answers occur, and some accepted segments needed
        // refinement (their one-piece bound was below the limit), so the test can fail either
        // way.
        let g = FractureGeometry::new(R, L, 60f64.to_radians(), 0.3, 64);
        let required = 0.001;
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let (mut accepted, mut refined, mut rejected) = (0, 0, 0);
        for _ in 0..300 {
            let a = pose(
                -0.0025 + 0.0015 * next(),
                0.002 * next(),
                0.002 * next(),
                UnitQuaternion::from_scaled_axis(Vector3::new(next(), next(), next()) * 0.03),
            );
            let step = Vector3::new(next(), next(), next()) * 0.0007;
            let turn = Vector3::new(next(), next(), next()) * 0.015;
            let b = Pose {
                position: a.position + step,
                rotation: UnitQuaternion::from_scaled_axis(turn) * a.rotation,
            };
            let (da, db) = (g.clearance(&a), g.clearance(&b));
            let answer = g.segment_clearance((&a, da), (&b, db), required, &mut Vector3::zeros());
            let lowest = (0..=400)
                .map(|k| {
                    let s = k as f64 / 400.0;
                    g.clearance(&Pose {
                        position: a.position + step * s,
                        rotation: UnitQuaternion::from_scaled_axis(turn * s) * a.rotation,
                    })
                })
                .fold(f64::INFINITY, f64::min);
            assert!(answer <= lowest + 1e-12, "{answer} > {lowest}");
            if lowest < required {
                assert!(answer < required, "accepted a segment down to {lowest}");
            }
            if answer >= required {
                accepted += 1;
                if g.segment_clearance_bound(&a, &b, da, db) < required {
                    refined += 1;
                }
            } else {
                rejected += 1;
            }
        }
        assert!(accepted > 20 && rejected > 20, "{accepted} / {rejected}");
        assert!(refined > 5, "{refined} refined");
    }
}
