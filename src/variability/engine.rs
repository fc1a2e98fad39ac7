//! The lean per-patient path: inverse dynamics of one virtual patient along the whole planned
//! path, with peaks, checks and limits accumulated online.
//!
//! What does not depend on the patient is computed once per study ([`PathTable`]): the path's
//! poses, twists and accelerations, the leg kinematics and the LU factors of `Jᵀ` (the robot
//! is not varied), and, unless the moving body is varied, the rigid-body term
//! `M du/dt + C u - G`. Per patient and sample only the muscles are evaluated (Eqs. 10-14 and
//! the law), then
//!
//! ```text
//!   F_a = (Jᵀ)⁻¹ ((M du/dt + C u - G) - F_m)
//! ```
//!
//! with the same operations in the same order as [`crate::mechanics::inverse::Mechanism`], so a
//! patient with the nominal constants reproduces `reductio run` bit for bit (tested). Nothing is
//! allocated per sample: the muscle forces and band keys go to a reused [`Workspace`].

use crate::config::experiment::{Check, Experiment};
use crate::mechanics::inverse::Muscle;
use crate::mechanics::rigid_body::MassProperties;
use crate::mechanics::stewart::condition_number;
use crate::muscle::MuscleInput;
use crate::path::{PathState, Sample};
use nalgebra::{Const, Matrix3, Vector3, Vector6, LU};

use super::sketch;
use super::study::{LimitKind, Patient, Study};

/// Leg kinematics at one sample.
#[derive(Debug, Clone)]
struct LegPoint {
    lengths: Vector6<f64>,
    lu: LU<f64, Const<6>, Const<6>>,
    condition: f64,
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
            .map(|st| {
                let k = exp.robot.geometry.kinematics(&st.pose);
                LegPoint {
                    lengths: k.lengths,
                    condition: condition_number(&k.jacobian),
                    lu: k.jacobian.transpose().lu(),
                }
            })
            .collect();
        let body = &exp.robot.body;
        let body_terms = states
            .iter()
            .map(|st| body_term(body, &gravity, st))
            .collect();
        let body_varies = study.parameters.iter().any(|p| {
            !p.target.is_muscle() && !matches!(p.target, super::study::Target::Fixation(_))
        });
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
            gravity,
            action_ranges,
            action_durations,
        }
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

/// `M du/dt + C u - G` (N, N m), as in `Mechanism::required_wrench`.
fn body_term(body: &MassProperties, gravity: &Vector3<f64>, st: &PathState) -> Vector6<f64> {
    body.mass_matrix(&st.pose) * st.accel.as_vector() + body.velocity_term(&st.pose, &st.twist)
        - body.gravity_wrench(&st.pose, gravity)
}

/// Reused per-thread buffers.
#[derive(Debug, Clone, Default)]
pub struct Workspace {
    forces: Vec<f64>,
    /// Band keys of the last patient, time-major (6 legs, then the muscles).
    pub keys: Vec<i32>,
    peaks: Vec<(f64, usize, f64, usize)>,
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
    let muscles: Vec<Muscle> = patient.model.build_muscles();
    let n_m = muscles.len();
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
        let mut wrench = Vector6::<f64>::zeros();
        for (k, m) in muscles.iter().enumerate() {
            let path = m
                .path
                .evaluate_rotated(&st.pose, rotation, &st.twist)
                .ok_or_else(|| format!("muscle '{}' has zero length at t = {time:.4} s", m.name))?;
            let input = MuscleInput {
                length: path.length,
                speed: path.speed,
                excitation: m.excitation.at(time),
            };
            let tension = if m.law.states().is_empty() {
                m.law.tension(&input, &[])
            } else {
                let x = m
                    .law
                    .initial_states(&input)
                    .map_err(|e| format!("muscle '{}' at t = {time:.4} s: {e}", m.name))?;
                m.law.tension(&input, &x)
            };
            wrench += path.unit_wrench() * tension;
            ws.forces[k] = tension;
        }
        let base = if table.body_varies {
            body_term(&patient.body, &table.gravity, st)
        } else {
            table.body_terms[j]
        };
        let rhs = base - wrench;
        let leg = &table.legs[j];
        let f = leg
            .lu
            .solve(&rhs)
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
