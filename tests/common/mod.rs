//! Shared fixtures for the integration tests.
#![allow(dead_code)]

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use reductio::mechanics::inverse::{Mechanism, Muscle};
use reductio::mechanics::muscle_path::MusclePath;
use reductio::mechanics::pose::{Pose, Twist};
use reductio::mechanics::rigid_body::MassProperties;
use reductio::mechanics::stewart::StewartGeometry;
use reductio::muscle::zajac::ZajacPassive;
use reductio::muscle::MuscleParameters;

pub mod osim;

/// The first existing `rel` beside the repository or beside one of its parent directories (the
/// reference data, `shared/data/`, ships beside the repository, not in it).
pub fn beside(rel: &str) -> Option<std::path::PathBuf> {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .skip(1)
        .map(|a| a.join(rel))
        .find(|p| p.exists())
}

/// A small deterministic pseudo-random generator (xorshift64*), so tests are reproducible.
pub struct Rng(pub u64);

impl Rng {
    pub fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
    pub fn vector(&mut self, half: f64) -> Vector3<f64> {
        Vector3::new(
            self.range(-half, half),
            self.range(-half, half),
            self.range(-half, half),
        )
    }
    pub fn pose(&mut self) -> Pose {
        Pose {
            position: self.vector(0.03),
            rotation: UnitQuaternion::from_scaled_axis(self.vector(0.3)),
        }
    }
    pub fn twist(&mut self) -> Twist {
        Twist {
            linear: self.vector(0.05),
            angular: self.vector(0.5),
        }
    }
}

/// A Stewart platform with `geometry` and no stroke or force limit (inverse dynamics only
/// reads the joints).
pub fn unlimited(geometry: StewartGeometry) -> reductio::mechanics::actuator::Actuation {
    reductio::mechanics::actuator::Actuation::Stewart(
        reductio::mechanics::actuator::StewartPlatform {
            geometry,
            stroke_m: [0.0, f64::INFINITY],
            max_force_n: f64::INFINITY,
        },
    )
}

/// The default hexapod's geometry (m).
pub fn hexapod() -> StewartGeometry {
    StewartGeometry::from_generator(
        0.15,
        0.13,
        10f64.to_radians(),
        10f64.to_radians(),
        0.1,
        -0.1,
    )
}

pub fn params(f0: f64, l0: f64, lts: f64, alpha0_deg: f64) -> MuscleParameters {
    MuscleParameters {
        max_isometric_force_n: f0,
        optimal_fibre_length_m: l0,
        tendon_slack_length_m: lts,
        pennation_angle_rad: alpha0_deg.to_radians(),
    }
}

/// A mechanism with a centre of mass off A's origin and three taut muscles.
pub fn mechanism(gravity: Vector3<f64>) -> Mechanism {
    let muscle = |name: &str, p: [f64; 3], d: [f64; 3], fixed: f64, prm: MuscleParameters| Muscle {
        name: name.into(),
        path: MusclePath::straight(p.into(), d.into(), fixed),
        law: Box::new(ZajacPassive { params: prm }),
        excitation: Default::default(),
    };
    Mechanism {
        actuation: unlimited(hexapod()),
        body: MassProperties {
            mass: 6.0,
            com: Vector3::new(-0.07, 0.01, 0.02),
            inertia_com: Matrix3::new(
                0.03, 0.002, 0.001, 0.002, 0.025, -0.001, 0.001, -0.001, 0.027,
            ),
        },
        gravity,
        muscles: vec![
            muscle(
                "a",
                [0.2, 0.03, -0.02],
                [-0.2, 0.035, -0.01],
                0.05,
                params(800.0, 0.17, 0.12, 20.0),
            ),
            muscle(
                "b",
                [0.25, -0.04, 0.01],
                [-0.15, -0.03, 0.03],
                0.0,
                params(400.0, 0.2, 0.1, 5.0),
            ),
            muscle(
                "c",
                [0.21, 0.0, 0.05],
                [-0.18, 0.01, 0.04],
                0.02,
                params(600.0, 0.15, 0.16, 0.0),
            ),
        ],
    }
}

/// Every cell of a sensitivity `table` has a derivative `D` and a central difference `C` with
/// `|D - C| <= relative |D| + noise · peak / h` (`h` the parameter's step in `steps`: the
/// truncation of the difference, and the runs' noise over the step); returns the largest
/// relative difference of the table.
pub fn assert_table_agrees(
    table: &reductio::sensitivity::Table,
    steps: &[f64],
    relative: f64,
    noise: f64,
) -> f64 {
    let mut worst = 0.0_f64;
    let mut checked = 0;
    for (q, row) in table.cells.iter().enumerate() {
        let peak = table.peaks[q].value;
        for (p, c) in row.iter().enumerate() {
            let d = c.derivative.expect("no tie on these peaks");
            let fd = c.central_difference.expect("perturbed runs succeed");
            let bound = relative * d.abs() + noise * peak / steps[p];
            assert!(
                (d - fd).abs() <= bound,
                "{} / {}: exact {d}, central {fd}, bound {bound}",
                table.peak_names[q],
                table.parameters[p].0
            );
            worst = worst.max(c.relative_difference().unwrap_or(0.0));
            checked += 1;
        }
    }
    assert!(checked > 0);
    worst
}

/// The forward system of `mech` along `path` with `drive`, starting from the leg forces
/// `initial_leg_forces` (N); `mech` must be a Stewart platform.
pub fn forward_system<'a>(
    mech: &'a Mechanism,
    path: &'a reductio::path::PlannedPath,
    drive: reductio::system::Drive,
    initial_leg_forces: nalgebra::Vector6<f64>,
) -> reductio::system::ForwardSystem<'a> {
    reductio::system::ForwardSystem {
        mechanism: mech,
        legs: &mech
            .actuation
            .stewart()
            .expect("a Stewart platform")
            .geometry,
        path,
        drive,
        initial_leg_forces,
    }
}

/// Prescribed leg lengths with a Baumgarte rate of 50 1/s, the drive of the Jacobian checks.
pub const PRESCRIBED_LEGS: reductio::system::Drive = reductio::system::Drive::PrescribedLegs {
    baumgarte_rate: 50.0,
};

/// Static equilibrium `J^T F_a + G + F_m = 0` of `m` at rest at `pose`, checked with forces and
/// moments rebuilt from the world points about B's origin (the solver works about A's): the
/// residual force below 1e-9 of the largest force, the moment below that times `lever_m`, the
/// largest lever of the case (m). `legs` are the joints the legs act between; every muscle of
/// `m` must be straight.
pub fn assert_static_equilibrium_about_b_origin(
    m: &Mechanism,
    legs: &StewartGeometry,
    pose: &Pose,
    lever_m: f64,
) {
    let id = m
        .inverse_dynamics(0.0, pose, &Twist::zero(), &Twist::zero(), &[])
        .expect("regular pose");
    let mut force = Vector3::zeros();
    let mut moment = Vector3::zeros();
    let mut scale = 0.0f64;
    for i in 0..6 {
        let at = pose.transform_point(&legs.platform[i]);
        let f = id.leg_forces[i] * (at - legs.base[i]).normalize();
        force += f;
        moment += at.cross(&f);
        scale = scale.max(f.norm());
    }
    for (k, muscle) in m.muscles.iter().enumerate() {
        let [proximal, distal] = muscle.path.points() else {
            panic!("a straight path has two points");
        };
        let at = pose.transform_point(&distal.location);
        let f = -id.muscles.outputs[k].tension * (at - proximal.location).normalize();
        force += f;
        moment += at.cross(&f);
        scale = scale.max(f.norm());
    }
    let weight = m.body.mass * m.gravity;
    force += weight;
    moment += pose.transform_point(&m.body.com).cross(&weight);
    assert!(scale > 10.0, "the case must load the legs");
    assert!(
        force.norm() < 1e-9 * scale,
        "force residual {:e}",
        force.norm()
    );
    assert!(
        moment.norm() < 1e-9 * scale * lever_m,
        "moment residual {:e}",
        moment.norm()
    );
}

/// Advance a pose by a constant twist for `h` seconds (exact for constant ω).
pub fn advance(pose: &Pose, twist: &Twist, h: f64) -> Pose {
    Pose {
        position: pose.position + twist.linear * h,
        rotation: UnitQuaternion::from_scaled_axis(twist.angular * h) * pose.rotation,
    }
}

/// The leg Jacobian of `g` (Eq. 9) against central differences of the leg lengths, at 50 random
/// poses and twists drawn from `seed`.
pub fn assert_leg_jacobian_matches_finite_differences(g: &StewartGeometry, seed: u64) {
    let mut rng = Rng(seed);
    for _ in 0..50 {
        let pose = rng.pose();
        let twist = rng.twist();
        let k = g.kinematics(&pose);
        let h = 1e-6;
        let fd = (g.leg_lengths(&advance(&pose, &twist, h))
            - g.leg_lengths(&advance(&pose, &twist, -h)))
            / (2.0 * h);
        let exact = k.jacobian * twist.as_vector();
        let err = (fd - exact).amax();
        assert!(err < 1e-8 * (1.0 + exact.amax()), "dL/dt mismatch {err:e}");
    }
}
