//! The lean per-patient path: inverse dynamics of one virtual patient along the whole planned
//! path, with peaks, checks and limits accumulated online.
//!
//! What does not depend on the patient is computed once per study ([`PathTable`]): the path's
//! poses, twists and accelerations, the leg kinematics and the LU factors of `Jᵀ` (unless the
//! study varies the robot's joints: then each patient's kinematics (Eq. 9) and factors are
//! computed per sample from its own joints, [`Patient::robot`]), and, unless the moving body is
//! varied, the rigid-body term `M du/dt + C u - G`. Per patient and sample only the muscles are evaluated (Eqs. 10-14 and
//! the law), then
//!
//! ```text
//!   F_a = (Jᵀ)⁻¹ ((M du/dt + C u - G) - F_m)
//! ```
//!
//! with the same operations in the same order as [`crate::mechanics::inverse::Mechanism`], so a
//! patient with the nominal constants reproduces `reductio run` bit for bit (tested). Nothing is
//! allocated per sample: the muscle forces and band keys go to a reused [`Workspace`].
//!
//! ## The lean path
//! When every muscle of the model is a straight line (decided once per study), the muscles are
//! not built per patient ([`crate::config::model::Model::build_muscles`]) nor evaluated through
//! the general [`crate::mechanics::muscle_path::MusclePath::evaluate_rotated`]: per patient the
//! workspace holds each muscle's load points, constant length and law constants, and per sample
//! the spanning segment `s = c + R d - p` (Eqs. 10-11), `L_mt = L_fixed + |s|`, `e = s/|s|` and
//! the unit wrench `-[e; (R d) × e]` (Eqs. 12-14) are computed inline with the same operations
//! as `evaluate_rotated`. A `zajac-passive` muscle's tension is
//! [`crate::muscle::zajac::tension_with_thickness`] with `h = L0 sin α0` computed once per
//! patient (the law needs no speed, so `dL_mt/dt` is not formed); any other law is called
//! through its trait object with the speed `j · u`. When the study varies the body's mass but
//! not its centre of mass, the mass-independent parts of `M du/dt + C u - G` (the rotated
//! centre of mass, `R I_c Rᵀ`, the parallel-axis matrix, `ω × (ω × r)`) are tabulated per sample
//! and a patient's mass enters with the operations of
//! [`crate::mechanics::rigid_body::MassProperties`]. Every result is bit for bit the general
//! path's (tested on a population), so the lean path changes no output. A model with a wrapped
//! muscle takes the general path. The leg forces come from an unrolled 6 x 6 LU solve with
//! nalgebra's operations in its order (`LuSolve`).

use crate::config::experiment::{Check, Experiment};
use crate::config::model::{build_law, Model};
use crate::mechanics::actuator::{Actuation, Actuators, EffortMap};
use crate::mechanics::inverse::Muscle;
use crate::mechanics::muscle_path::MusclePath;
use crate::mechanics::rigid_body::MassProperties;
use crate::mechanics::skew;
use crate::mechanics::stewart::condition_number;
use crate::mechanics::wrap::Fragment;
use crate::muscle::excitation::Excitation;
use crate::muscle::{MuscleInput, MuscleLaw, MuscleParameters};
use crate::path::{PathState, Sample};
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use super::sketch;
use super::study::{LimitKind, Patient, Study};

/// Actuator kinematics at one sample.
#[derive(Debug, Clone)]
struct LegPoint {
    lengths: Vector6<f64>,
    efforts: EffortMap,
    /// The same solve unrolled (every table but [`PathTable::general`]'s).
    solve: Option<LuSolve>,
    condition: f64,
}

impl LegPoint {
    /// The leg forces `F` with `Jᵀ F = rhs`, `None` when `Jᵀ` is exactly singular.
    #[inline]
    fn efforts(&self, rhs: &Vector6<f64>) -> Option<Vector6<f64>> {
        match &self.solve {
            Some(s) => s.solve(rhs),
            None => self.efforts.apply(rhs),
        }
    }
}

/// `Jᵀ F = W` by the LU factors `P Jᵀ = L U` of `Jᵀ`, with the operations of nalgebra's
/// `LU::solve` in its order (the row swaps, forward substitution with L's unit diagonal as
/// `b_r += (-b_i) L_ri`, back substitution `b_i = b_i / U_ii`, `b_r += (-b_i) U_ri`;
/// nalgebra computes `(-b_i) L_ri + b_r`, the same sum),
/// so bit for bit its result, unrolled for 6 x 6 without its generic views and checks.
#[derive(Debug, Clone)]
struct LuSolve {
    /// Row `i` of `P b` is row `perm[i]` of `b`.
    perm: [usize; 6],
    /// L strictly below the diagonal, U on and above it.
    lu: Matrix6<f64>,
    /// No zero on U's diagonal.
    invertible: bool,
}

impl LuSolve {
    fn new(lu: &nalgebra::LU<f64, nalgebra::U6, nalgebra::U6>) -> Self {
        let mut index = Vector6::from_fn(|i, _| i as f64);
        lu.p().permute_rows(&mut index);
        let (l, u) = (lu.l(), lu.u());
        Self {
            perm: std::array::from_fn(|i| index[i] as usize),
            lu: Matrix6::from_fn(|r, c| if r > c { l[(r, c)] } else { u[(r, c)] }),
            invertible: (0..6).all(|i| u[(i, i)] != 0.0),
        }
    }

    #[inline]
    fn solve(&self, w: &Vector6<f64>) -> Option<Vector6<f64>> {
        if !self.invertible {
            return None;
        }
        let mut b = Vector6::from_fn(|i, _| w[self.perm[i]]);
        for i in 0..5 {
            let coeff = b[i];
            for r in i + 1..6 {
                b[r] += -coeff * self.lu[(r, i)];
            }
        }
        for i in (0..6).rev() {
            let coeff = b[i] / self.lu[(i, i)];
            b[i] = coeff;
            for r in 0..i {
                b[r] += -coeff * self.lu[(r, i)];
            }
        }
        Some(b)
    }
}

/// Everything along the path that is the same for every patient.
#[derive(Debug, Clone)]
pub struct PathTable {
    /// The output samples (as `reductio run`).
    pub plan: Vec<Sample>,
    /// Path state at each sample.
    pub states: Vec<PathState>,
    /// The rotation matrix `R` (B from A) of each sample's pose.
    rotations: Vec<Matrix3<f64>>,
    /// Index of each checkpoint's sample.
    pub checkpoint_samples: Vec<usize>,
    legs: Vec<LegPoint>,
    /// `M du/dt + C u - G` of the nominal body.
    body_terms: Vec<Vector6<f64>>,
    /// Whether patients carry their own moving body.
    body_varies: bool,
    /// The mass-independent parts of the body term, when patients differ only in mass.
    body_points: Option<Vec<BodyPoint>>,
    /// Whether every muscle is a straight line (the lean path, module docs).
    straight: bool,
    /// Whether the leg forces come from the unrolled LU solve (all but [`Self::general`]).
    unrolled: bool,
    gravity: Vector3<f64>,
    /// `(first, last)` sample of each action.
    action_ranges: Vec<(usize, usize)>,
    /// Duration of each action (s).
    action_durations: Vec<f64>,
}

impl PathTable {
    /// Tabulate `study`'s path.
    pub fn new(study: &Study) -> Self {
        let exp = &study.experiment;
        let (plan, checkpoint_samples) = crate::runner::sample_plan(exp);
        let states: Vec<PathState> = plan
            .iter()
            .map(|s| exp.path.state(s.action, s.time))
            .collect();
        let rotations = states
            .iter()
            .map(|st| st.pose.rotation.to_rotation_matrix().into_inner())
            .collect();
        let gravity = Vector3::from(exp.gravity_m_s2);
        let legs = states
            .iter()
            .map(|st| leg_point(&exp.robot.actuation, st, true))
            .collect();
        let body = &exp.robot.body;
        let body_terms = states
            .iter()
            .map(|st| body_term(body, &gravity, st))
            .collect();
        let body_varies = study.parameters.iter().any(|p| {
            matches!(
                p.target,
                super::study::Target::BodyMass | super::study::Target::BodyCom(_)
            )
        });
        let com_varies = study
            .parameters
            .iter()
            .any(|p| matches!(p.target, super::study::Target::BodyCom(_)));
        let body_points = (body_varies && !com_varies)
            .then(|| states.iter().map(|st| BodyPoint::new(body, st)).collect());
        let straight = exp.model.muscles.iter().all(|m| is_straight(&m.path()));
        let n_actions = exp.path.actions.len();
        let mut action_ranges = vec![(usize::MAX, 0); n_actions];
        for (j, s) in plan.iter().enumerate() {
            let r = &mut action_ranges[s.action];
            r.0 = r.0.min(j);
            r.1 = r.1.max(j);
        }
        let action_durations = (0..n_actions)
            .map(|k| {
                let (a, b) = exp.path.action_interval(k);
                b - a
            })
            .collect();
        Self {
            plan,
            states,
            rotations,
            checkpoint_samples,
            legs,
            body_terms,
            body_varies,
            body_points,
            straight,
            unrolled: true,
            gravity,
            action_ranges,
            action_durations,
        }
    }

    /// The table without the lean path (every muscle built per patient and evaluated by
    /// [`MusclePath::evaluate_rotated`] and its boxed law, the body term by
    /// [`MassProperties`]): the reference the lean path is checked against.
    pub fn general(study: &Study) -> Self {
        let mut table = Self::new(study);
        for leg in &mut table.legs {
            leg.solve = None;
        }
        Self {
            body_points: None,
            straight: false,
            unrolled: false,
            ..table
        }
    }

    /// Whether patients take the lean path (every muscle a straight line).
    pub fn is_lean(&self) -> bool {
        self.straight
    }

    /// Number of output samples.
    pub fn len(&self) -> usize {
        self.plan.len()
    }

    /// Whether the path has no samples.
    pub fn is_empty(&self) -> bool {
        self.plan.is_empty()
    }
}

/// The leg kinematics of `actuation` at `st`'s pose: lengths, `Jᵀ`'s factors (also
/// `unrolled` into a [`LuSolve`]) and the condition number. A study's robot is a Stewart
/// platform (checked at load), whose kinematics exist at every pose; where they do not, NaN
/// lengths fail the stroke limit and NaN forces the sample.
fn leg_point(actuation: &Actuation, st: &PathState, unrolled: bool) -> LegPoint {
    match actuation.kinematics(&st.pose) {
        Ok(k) => {
            let efforts = actuation.effort_map(&k);
            LegPoint {
                lengths: k.values,
                condition: condition_number(&k.jacobian),
                solve: match &efforts {
                    EffortMap::SolveTransposed(lu) if unrolled => Some(LuSolve::new(lu)),
                    _ => None,
                },
                efforts,
            }
        }
        Err(_) => LegPoint {
            lengths: Vector6::from_element(f64::NAN),
            condition: f64::NAN,
            solve: None,
            efforts: EffortMap::MultiplyTransposed(nalgebra::Matrix6::from_element(f64::NAN)),
        },
    }
}

/// `M du/dt + C u - G` (N, N m), as in `Mechanism::required_wrench`.
fn body_term(body: &MassProperties, gravity: &Vector3<f64>, st: &PathState) -> Vector6<f64> {
    body.mass_matrix(&st.pose) * st.accel.as_vector() + body.velocity_term(&st.pose, &st.twist)
        - body.gravity_wrench(&st.pose, gravity)
}

/// Whether `path` is one straight segment from a point on B to a point on A.
fn is_straight(path: &MusclePath) -> bool {
    let p = path.points();
    path.wrap().is_none()
        && p.len() == 2
        && p[0].fragment == Fragment::Proximal
        && p[1].fragment == Fragment::Distal
}

/// The parts of `M du/dt + C u - G` at one sample that do not depend on the body's mass
/// (its centre of mass `r_c` and inertia `I_c` fixed), as
/// [`MassProperties::mass_matrix`], [`MassProperties::velocity_term`] and
/// [`MassProperties::gravity_wrench`] compute them.
#[derive(Debug, Clone)]
struct BodyPoint {
    /// `r = R r_c` by the quaternion (as `com_offset`), m.
    r: Vector3<f64>,
    /// `R I_c Rᵀ` (kg m²).
    rotated_inertia: Matrix3<f64>,
    /// `|r|² E - r rᵀ` with `r` by the rotation matrix (as `inertia_about_origin`), m².
    parallel: Matrix3<f64>,
    /// `ω × (ω × r)` (m/s²).
    spin: Vector3<f64>,
}

impl BodyPoint {
    fn new(body: &MassProperties, st: &PathState) -> Self {
        let rot = st.pose.rotation.to_rotation_matrix();
        let rm = rot * body.com;
        let r = body.com_offset(&st.pose);
        let w = st.twist.angular;
        Self {
            r,
            rotated_inertia: rot.matrix() * body.inertia_com * rot.matrix().transpose(),
            parallel: Matrix3::identity() * rm.norm_squared() - rm * rm.transpose(),
            spin: w.cross(&w.cross(&r)),
        }
    }

    /// `M du/dt + C u - G` (N, N m) of a body of `mass` (kg) with the tabulated centre of mass
    /// and inertia: [`body_term`]'s operations, in its order.
    fn term(&self, mass: f64, gravity: &Vector3<f64>, st: &PathState) -> Vector6<f64> {
        let inertia = self.rotated_inertia + self.parallel * mass;
        let rx = skew(&self.r) * mass;
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Matrix3::identity() * mass));
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-rx));
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&rx);
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&inertia);
        let w = st.twist.angular;
        let f = self.spin * mass;
        let t = w.cross(&(inertia * w));
        let velocity = Vector6::new(f.x, f.y, f.z, t.x, t.y, t.z);
        let g = mass * gravity;
        let gt = self.r.cross(&g);
        let weight = Vector6::new(g.x, g.y, g.z, gt.x, gt.y, gt.z);
        m * st.accel.as_vector() + velocity - weight
    }
}

/// A straight muscle of one patient, for the lean path.
#[derive(Debug)]
struct LeanMuscle {
    /// Proximal load point `p`, in B (m).
    proximal: Vector3<f64>,
    /// Distal load point `d`, in A (m).
    distal: Vector3<f64>,
    /// `L_fixed` (m).
    fixed_length: f64,
    law: LeanLaw,
}

/// A muscle's law on the lean path.
#[derive(Debug)]
enum LeanLaw {
    /// `zajac-passive` with its constants and `h = L0 sin α0` (m).
    Zajac(MuscleParameters, f64),
    /// Any other law and its excitation.
    Other(Box<dyn MuscleLaw>, Excitation),
}

impl LeanMuscle {
    fn of(model: &Model) -> impl Iterator<Item = LeanMuscle> + '_ {
        model.muscles.iter().map(|m| LeanMuscle {
            proximal: m.proximal_in_b_m.into(),
            distal: m.distal_in_a_m.into(),
            fixed_length: m.fixed_path_length_m,
            law: if m.law.law.name == crate::muscle::zajac::LAW.name {
                LeanLaw::Zajac(m.parameters, m.parameters.thickness())
            } else {
                LeanLaw::Other(build_law(&m.law, m.parameters), m.excitation.clone())
            },
        })
    }
}

/// Reused per-thread buffers.
#[derive(Debug, Default)]
pub struct Workspace {
    forces: Vec<f64>,
    /// Band keys of the last patient, time-major (6 legs, then the muscles).
    pub keys: Vec<i32>,
    peaks: Vec<(f64, usize, f64, usize)>,
    lean: Vec<LeanMuscle>,
}

/// Receives each sample's index, leg forces (N) and muscle forces (N).
pub type Sink<'a> = dyn FnMut(usize, &Vector6<f64>, &[f64]) + 'a;

/// A value and which leg (0-based) or muscle carries it.
pub type Peak = (f64, usize);

/// What one patient gives.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Per action: the largest |leg force| (N) and its leg.
    pub action_leg: Vec<Peak>,
    /// Per action: the largest muscle force (N) and its muscle.
    pub action_muscle: Vec<Peak>,
    /// Per action: growth of the peak leg force (N/s), as in `summary.json`.
    pub action_leg_growth: Vec<f64>,
    /// Per checkpoint: the largest |leg force| and its leg.
    pub checkpoint_leg: Vec<Peak>,
    /// Per checkpoint: the largest muscle force and its muscle.
    pub checkpoint_muscle: Vec<Peak>,
    /// Per declared check: whether it passed.
    pub checks: Vec<bool>,
    /// Per limit: whether it was crossed.
    pub crossed: Vec<bool>,
    /// The first limit crossed (index into the study's limits) and when (s).
    pub first_limit: Option<(usize, f64)>,
}

/// Inverse dynamics of `patient` along the path. With `keys`, the band keys of every leg and
/// muscle force are left in `ws.keys`. A numerical failure (a degenerate muscle, a law without
/// equilibrium, a singular J, a non-finite force) is returned as its message.
pub fn evaluate(
    study: &Study,
    table: &PathTable,
    patient: &Patient,
    ws: &mut Workspace,
    keys: bool,
) -> Result<Outcome, String> {
    evaluate_with(study, table, patient, ws, keys, &mut |_, _, _| {})
}

/// [`evaluate`], also handing every sample's leg forces and muscle forces to `sink` (with the
/// sample's index).
pub fn evaluate_with(
    study: &Study,
    table: &PathTable,
    patient: &Patient,
    ws: &mut Workspace,
    keys: bool,
    sink: &mut Sink<'_>,
) -> Result<Outcome, String> {
    let exp = &study.experiment;
    // The general path builds the muscles; the lean one keeps their constants in `ws`.
    let muscles: Vec<Muscle> = if table.straight {
        ws.lean.clear();
        ws.lean.extend(LeanMuscle::of(&patient.model));
        Vec::new()
    } else {
        patient.model.build_muscles()
    };
    let n_m = patient.model.muscles.len();
    let nominal_body = patient.body == exp.robot.body;
    // A patient with its own robot joints: its leg kinematics, per sample (the general path).
    let robot = patient.robot.as_ref().map(|g| {
        let mut actuation = exp.robot.actuation.clone();
        if let Actuation::Stewart(p) = &mut actuation {
            p.geometry = g.clone();
        }
        actuation
    });
    let mut own_leg;
    let channels = 6 + n_m;
    ws.forces.resize(n_m, 0.0);
    ws.peaks.resize(table.len(), (0.0, 0, 0.0, 0));
    if keys {
        ws.keys.resize(table.len() * channels, 0);
    }
    let limits = &study.limits;
    let mut crossed = vec![false; limits.len()];
    let mut first_limit = None;
    let n_a = exp.path.actions.len();
    let mut action_leg = vec![(0.0, 0); n_a];
    let mut action_muscle = vec![(0.0, 0); n_a];
    let mut action_max_muscle = vec![(f64::NEG_INFINITY, 0); n_a];

    for (j, (s, st)) in table.plan.iter().zip(&table.states).enumerate() {
        let time = s.time;
        let rotation = &table.rotations[j];
        let wrench = if table.straight {
            lean_wrench(&ws.lean, &mut ws.forces, st, rotation, time).map_err(|(k, e)| {
                let name = &patient.model.muscles[k].name;
                match e {
                    None => format!("muscle '{name}' has zero length at t = {time:.4} s"),
                    Some(e) => format!("muscle '{name}' at t = {time:.4} s: {e}"),
                }
            })?
        } else {
            let mut wrench = Vector6::<f64>::zeros();
            for (k, m) in muscles.iter().enumerate() {
                let path = m
                    .path
                    .evaluate_rotated(&st.pose, rotation, &st.twist)
                    .ok_or_else(|| {
                        format!("muscle '{}' has zero length at t = {time:.4} s", m.name)
                    })?;
                let input = MuscleInput {
                    length: path.length,
                    speed: path.speed,
                    excitation: m.excitation.at(time),
                };
                let tension = law_tension(m.law.as_ref(), &input)
                    .map_err(|e| format!("muscle '{}' at t = {time:.4} s: {e}", m.name))?;
                wrench += path.unit_wrench() * tension;
                ws.forces[k] = tension;
            }
            wrench
        };
        let base = match (&table.body_points, table.body_varies && !nominal_body) {
            (_, false) => table.body_terms[j],
            (Some(points), true) => points[j].term(patient.body.mass, &table.gravity, st),
            (None, true) => body_term(&patient.body, &table.gravity, st),
        };
        let rhs = base - wrench;
        let leg = match &robot {
            None => &table.legs[j],
            Some(actuation) => {
                own_leg = leg_point(actuation, st, table.unrolled);
                &own_leg
            }
        };
        let f = leg
            .efforts(&rhs)
            .ok_or_else(|| format!("singular robot pose at t = {time:.4} s"))?;
        if f.iter().chain(&ws.forces).any(|x| !x.is_finite()) {
            return Err(format!("non-finite leg or muscle force at t = {time:.4} s"));
        }

        // Limits, in declaration order; the first crossing in time (then in order) is kept.
        for (l, limit) in limits.iter().enumerate() {
            let over = match limit.kind {
                LimitKind::LegForce(max) => f.amax() > max,
                LimitKind::MuscleForce(max, Some(k)) => ws.forces[k] > max,
                LimitKind::MuscleForce(max, None) => ws.forces.iter().any(|&x| x > max),
                LimitKind::LegStroke(lo, hi) => {
                    leg.lengths.iter().any(|&x| !(lo..=hi).contains(&x))
                }
                LimitKind::JacobianCondition(max) => leg.condition.is_nan() || leg.condition > max,
            };
            if over && !crossed[l] {
                crossed[l] = true;
                first_limit.get_or_insert((l, time));
            }
        }

        // Peaks as `SampleRecord::peak_leg` / `peak_muscle`.
        let (li, lf) = f.abs().argmax();
        let (mut mf, mut mi) = (f64::NEG_INFINITY, 0);
        for (k, &x) in ws.forces.iter().enumerate() {
            if x > mf {
                (mf, mi) = (x, k);
            }
        }
        ws.peaks[j] = (lf, li, mf, mi);
        let a = s.action;
        if lf > action_leg[a].0 {
            action_leg[a] = (lf, li);
        }
        if mf > action_muscle[a].0 {
            action_muscle[a] = (mf, mi);
        }
        if mf > action_max_muscle[a].0 {
            action_max_muscle[a] = (mf, mi);
        }
        sink(j, &f, &ws.forces);
        if keys {
            let row = &mut ws.keys[j * channels..(j + 1) * channels];
            for (r, &x) in row.iter_mut().zip(f.iter().chain(&ws.forces)) {
                *r = sketch::key(x);
            }
        }
    }

    let action_leg_growth = (0..n_a)
        .map(|a| {
            let (first, last) = table.action_ranges[a];
            let d = table.action_durations[a];
            if first <= last && d > 0.0 {
                (ws.peaks[last].0 - ws.peaks[first].0) / d
            } else {
                0.0
            }
        })
        .collect::<Vec<_>>();
    let checkpoint_leg: Vec<Peak> = table
        .checkpoint_samples
        .iter()
        .map(|&j| (ws.peaks[j].0, ws.peaks[j].1))
        .collect();
    let checkpoint_muscle: Vec<Peak> = table
        .checkpoint_samples
        .iter()
        .map(|&j| (ws.peaks[j].2, ws.peaks[j].3))
        .collect();
    let checks = check_passes(
        exp,
        &checkpoint_leg,
        &checkpoint_muscle,
        &action_max_muscle,
        &action_leg_growth,
    );
    Ok(Outcome {
        action_leg,
        action_muscle,
        action_leg_growth,
        checkpoint_leg,
        checkpoint_muscle,
        checks,
        crossed,
        first_limit,
    })
}

/// A law's tension at `input`, from its equilibrium states if it has any.
fn law_tension(law: &dyn MuscleLaw, input: &MuscleInput) -> Result<f64, String> {
    if law.states().is_empty() {
        Ok(law.tension(input, &[]))
    } else {
        let x = law.initial_states(input).map_err(|e| e.to_string())?;
        Ok(law.tension(input, &x))
    }
}

/// `Σ_k -j_k f_k`, the muscles' wrench on A about A's origin (N, N m), of straight muscles at
/// one sample, with each tension `f_k` (N) left in `forces`: the operations of
/// [`MusclePath::evaluate_rotated`] on a straight path (`s = (c + R d) - p`, `L_mt = L_fixed +
/// |s|`, `e = s/|s|`, `j = 0 + [e; ((c + R d) - c) × e]`) and of the law. On failure, the muscle
/// and the law's message (`None`: a zero-length muscle).
#[inline]
fn lean_wrench(
    muscles: &[LeanMuscle],
    forces: &mut [f64],
    st: &PathState,
    rotation: &Matrix3<f64>,
    time: f64,
) -> Result<Vector6<f64>, (usize, Option<String>)> {
    let c = st.pose.position;
    let mut wrench = Vector6::<f64>::zeros();
    for (k, (m, force)) in muscles.iter().zip(forces.iter_mut()).enumerate() {
        let x2 = c + rotation * m.distal;
        let d = x2 - m.proximal;
        let n = d.norm();
        if n.is_nan() || n <= 1e-12 {
            return Err((k, None));
        }
        let e = d / n;
        let arm = x2 - c;
        let mo = arm.cross(&e);
        let jacobian = Vector6::zeros() + Vector6::new(e.x, e.y, e.z, mo.x, mo.y, mo.z);
        let length = m.fixed_length + n;
        let tension = match &m.law {
            LeanLaw::Zajac(p, h) => crate::muscle::zajac::tension_with_thickness(p, *h, length),
            LeanLaw::Other(law, excitation) => {
                let input = MuscleInput {
                    length,
                    speed: jacobian.dot(&st.twist.as_vector()),
                    excitation: excitation.at(time),
                };
                law_tension(law.as_ref(), &input).map_err(|e| (k, Some(e)))?
            }
        };
        wrench += -jacobian * tension;
        *force = tension;
    }
    Ok(wrench)
}

/// Pass or fail of every declared check, with the rules of `runner::evaluate_checks`
/// (forward-only checks fail: a study runs inverse dynamics).
fn check_passes(
    exp: &Experiment,
    checkpoint_leg: &[Peak],
    checkpoint_muscle: &[Peak],
    action_max_muscle: &[Peak],
    growth: &[f64],
) -> Vec<bool> {
    let within = |value: f64, target: f64, tol: f64| {
        let rel = if target != 0.0 {
            (value - target) / target
        } else {
            value
        };
        rel.abs() <= tol
    };
    exp.checks
        .iter()
        .map(|c| match c {
            Check::PeakLegForce {
                checkpoint,
                target_n,
                rel_tol,
                ..
            } => within(checkpoint_leg[*checkpoint].0, *target_n, *rel_tol),
            Check::PeakMuscleForce {
                checkpoint,
                target_n,
                rel_tol,
                muscle,
                ..
            } => {
                let (f, k) = checkpoint_muscle[*checkpoint];
                within(f, *target_n, *rel_tol)
                    && muscle
                        .as_ref()
                        .is_none_or(|m| exp.model.muscles[k].name == *m)
            }
            Check::DominantMuscle {
                actions, muscle, ..
            } => {
                let mut best = (f64::NEG_INFINITY, 0);
                // In sample order: actions by increasing index.
                for a in (0..action_max_muscle.len()).filter(|a| actions.contains(a)) {
                    if action_max_muscle[a].0 > best.0 {
                        best = action_max_muscle[a];
                    }
                }
                exp.model.muscles[best.1].name == *muscle
            }
            Check::GrowthOrder { order, .. } => order.windows(2).all(|w| {
                w[0].iter()
                    .all(|&fast| w[1].iter().all(|&slow| growth[fast] > growth[slow]))
            }),
            Check::InverseConsistency { .. } | Check::MaxTrackingError { .. } => false,
        })
        .collect()
}
