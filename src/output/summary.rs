//! `summary.json` (peaks, checkpoints, checks, limits) and `resolved.json` (the resolved inputs).

use crate::config::experiment::Experiment;
use crate::mechanics::actuator::Actuators;
use crate::path::{Motion, Profile};
use crate::runner::{progress_unit, ActionSummary, CheckOutcome, SampleSeries};
use serde::Serialize;
use std::collections::BTreeMap;

/// Values at one checkpoint.
#[derive(Debug, Clone, Serialize)]
pub struct CheckpointValues {
    /// Name.
    pub name: String,
    /// 1-based action.
    pub action: usize,
    /// Progress (mm or deg).
    pub progress: f64,
    /// Unit of progress.
    pub unit: &'static str,
    /// Time (s).
    pub time_s: f64,
    /// Leg forces (N).
    pub leg_forces_n: Vec<f64>,
    /// Largest leg force magnitude (N).
    pub peak_leg_force_n: f64,
    /// Which leg (1-based).
    pub peak_leg: usize,
    /// Muscle forces (N) by name.
    pub muscle_forces_n: BTreeMap<String, f64>,
    /// Largest muscle force (N).
    pub peak_muscle_force_n: f64,
    /// Which muscle.
    pub peak_muscle: String,
}

/// Robot limits over the whole run: a Stewart platform's legs or a serial arm's joints.
#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
pub enum LimitsReport {
    /// Stewart platform.
    Legs(LegLimits),
    /// Serial arm.
    Joints(JointLimits),
}

impl LimitsReport {
    /// Largest Jacobian condition number reached.
    pub fn max_jacobian_condition(&self) -> f64 {
        match self {
            LimitsReport::Legs(l) => l.max_jacobian_condition,
            LimitsReport::Joints(j) => j.max_jacobian_condition,
        }
    }
}

/// A serial arm's limits over the whole run.
#[derive(Debug, Clone, Serialize)]
pub struct JointLimits {
    /// Largest joint torque magnitude over the run (N m).
    pub max_joint_torque_n_m: f64,
    /// Largest torque magnitude per joint over the run (N m).
    pub peak_joint_torques_n_m: Vec<f64>,
    /// The declared torque limit per joint (N m), `null` where the robot file declares none.
    pub joint_torque_limits_n_m: Vec<Option<f64>>,
    /// Whether a declared limit was exceeded somewhere.
    pub joint_torque_limit_exceeded: bool,
    /// Smallest and largest angle reached per joint (deg).
    pub joint_angle_range_deg: Vec<[f64; 2]>,
    /// The joint ranges (deg).
    pub joint_limits_deg: Vec<[f64; 2]>,
    /// Largest Jacobian condition number reached.
    pub max_jacobian_condition: f64,
}

/// A Stewart platform's limits over the whole run.
#[derive(Debug, Clone, Serialize)]
pub struct LegLimits {
    /// Largest leg force magnitude over the run (N).
    pub max_leg_force_n: f64,
    /// The robot's leg force limit (N).
    pub leg_force_limit_n: f64,
    /// Whether the limit was exceeded somewhere.
    pub leg_force_limit_exceeded: bool,
    /// Shortest and longest leg length reached (mm).
    pub leg_length_range_mm: [f64; 2],
    /// The stroke (mm).
    pub stroke_mm: [f64; 2],
    /// Largest Jacobian condition number reached.
    pub max_jacobian_condition: f64,
}

/// The whole `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Experiment name.
    pub experiment: String,
    /// Analysis kind.
    pub analysis: String,
    /// Number of samples.
    pub samples: usize,
    /// Per action.
    pub actions: Vec<ActionSummary>,
    /// Per checkpoint.
    pub checkpoints: Vec<CheckpointValues>,
    /// Per declared check.
    pub checks: Vec<CheckOutcome>,
    /// Whether every check passed.
    pub all_checks_passed: bool,
    /// Robot limits.
    pub limits: LimitsReport,
    /// Analysis-specific extras (forward dynamics: tracking errors and solver statistics).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub forward: Option<serde_json::Value>,
    /// How the run ended: `reason` (`completed`, `stop-on-limit`, `limit-crossed`,
    /// `solver-failure`, `numerical-failure`), `failed`, `time_s` and `message`.
    pub stop: StopSummary,
    /// The first crossing of each safety limit: kind, leg, bound, time and pose
    /// ([`crate::safety::SafetyEvent`]).
    pub safety_events: Vec<crate::safety::SafetyEvent>,
}

/// `summary.json`'s `stop`: see [`crate::runner::RunStop`].
#[derive(Debug, Clone, Serialize)]
pub struct StopSummary {
    /// Why the run ended.
    pub reason: crate::runner::StopKind,
    /// Whether it failed (exit code 3): nothing after `time_s` was computed.
    pub failed: bool,
    /// When it ended (s).
    pub time_s: f64,
    /// What happened.
    pub message: String,
}

/// The robot limits over the samples of a run.
fn limits_report(exp: &Experiment, results: &SampleSeries) -> LimitsReport {
    let max_jacobian_condition = results
        .samples
        .iter()
        .map(|s| s.jacobian_condition)
        .fold(0.0, f64::max);
    let declared = exp.robot.actuation.limits();
    let Some(platform) = exp.robot.stewart() else {
        let n = exp.robot.actuator_count();
        let mut peaks = vec![0.0f64; n];
        let mut range = vec![[f64::INFINITY, f64::NEG_INFINITY]; n];
        for s in &results.samples {
            for i in 0..n {
                peaks[i] = peaks[i].max(s.leg_forces[i].abs());
                let q = s.leg_lengths[i].to_degrees();
                range[i] = [range[i][0].min(q), range[i][1].max(q)];
            }
        }
        let limits = declared.max_effort.to_vec();
        return LimitsReport::Joints(JointLimits {
            max_joint_torque_n_m: peaks.iter().copied().fold(0.0, f64::max),
            joint_torque_limit_exceeded: peaks
                .iter()
                .zip(&limits)
                .any(|(p, l)| l.is_some_and(|l| *p > l)),
            peak_joint_torques_n_m: peaks,
            joint_torque_limits_n_m: limits,
            joint_angle_range_deg: range,
            joint_limits_deg: declared
                .range
                .iter()
                .map(|r| r.map(f64::to_degrees))
                .collect(),
            max_jacobian_condition,
        });
    };
    let max_leg = results
        .samples
        .iter()
        .map(|s| s.peak_leg().0)
        .fold(0.0, f64::max);
    let (mut lmin, mut lmax) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in &results.samples {
        lmin = lmin.min(s.leg_lengths.min());
        lmax = lmax.max(s.leg_lengths.max());
    }
    LimitsReport::Legs(LegLimits {
        max_leg_force_n: max_leg,
        leg_force_limit_n: platform.max_force_n,
        leg_force_limit_exceeded: max_leg > platform.max_force_n,
        leg_length_range_mm: [lmin * 1e3, lmax * 1e3],
        stroke_mm: [platform.stroke_m[0] * 1e3, platform.stroke_m[1] * 1e3],
        max_jacobian_condition,
    })
}

/// The keys of `summary.json` that name a leg force, and their names for a serial arm's joint
/// torques (N m): `summary.json` of an arm is written with these ([`Summary::to_json`]).
const JOINT_KEYS: [(&str, &str); 5] = [
    ("leg_forces_n", "joint_torques_n_m"),
    ("peak_leg_force_n", "peak_joint_torque_n_m"),
    ("peak_leg", "peak_joint"),
    ("leg_force_growth_n_per_s", "joint_torque_growth_n_m_per_s"),
    ("leg_force_change_n_per_s", "joint_torque_change_n_m_per_s"),
];

fn rename_keys(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(map) => {
            let entries: Vec<(String, serde_json::Value)> =
                std::mem::take(map).into_iter().collect();
            for (k, mut x) in entries {
                rename_keys(&mut x);
                let key = JOINT_KEYS
                    .iter()
                    .find(|(leg, _)| *leg == k)
                    .map_or(k, |(_, joint)| (*joint).to_string());
                map.insert(key, x);
            }
        }
        serde_json::Value::Array(items) => items.iter_mut().for_each(rename_keys),
        _ => {}
    }
}

impl Summary {
    /// `summary.json`'s bytes (pretty JSON). A serial arm's summary names its efforts as joint
    /// torques in N m (`peak_joint_torque_n_m`, `joint_torques_n_m`, ...) instead of leg
    /// forces in N; its keys are then in alphabetical order.
    ///
    /// # Errors
    /// A serialisation error.
    pub fn to_json(
        &self,
        kind: crate::mechanics::actuator::JointKind,
    ) -> serde_json::Result<Vec<u8>> {
        match kind {
            crate::mechanics::actuator::JointKind::Prismatic => serde_json::to_vec_pretty(self),
            crate::mechanics::actuator::JointKind::Revolute => {
                let mut v = serde_json::to_value(self)?;
                rename_keys(&mut v);
                serde_json::to_vec_pretty(&v)
            }
        }
    }
}

/// Build the summary of a run.
pub fn summarize(
    exp: &Experiment,
    results: &SampleSeries,
    actions: Vec<ActionSummary>,
    checks: Vec<CheckOutcome>,
) -> Summary {
    let names: Vec<String> = exp.model.muscles.iter().map(|m| m.name.clone()).collect();
    // A run that stopped early has no sample for the checkpoints after the stop.
    let checkpoints = exp
        .checkpoints
        .iter()
        .zip(&results.checkpoint_samples)
        .filter(|&(_, &i)| i < results.samples.len())
        .map(|(cp, &i)| {
            let s = &results.samples[i];
            let (_, unit, scale) = progress_unit(&exp.path.actions[cp.action].motion);
            let (fl, leg) = s.peak_leg();
            let (fm, k) = s.peak_muscle();
            CheckpointValues {
                name: cp.name.clone(),
                action: cp.action + 1,
                progress: cp.progress * scale,
                unit,
                time_s: s.time,
                leg_forces_n: s.leg_forces.iter().copied().collect(),
                peak_leg_force_n: fl,
                peak_leg: leg + 1,
                muscle_forces_n: names
                    .iter()
                    .cloned()
                    .zip(s.muscle_forces.iter().copied())
                    .collect(),
                peak_muscle_force_n: fm,
                peak_muscle: names[k].clone(),
            }
        })
        .collect();
    let limits = limits_report(exp, results);
    Summary {
        experiment: exp.name.clone(),
        analysis: format!("{:?}", exp.analysis).to_lowercase(),
        samples: results.samples.len(),
        all_checks_passed: results.stop.reason == crate::runner::StopKind::Completed
            && checks.iter().all(|c| c.passed),
        actions,
        checkpoints,
        checks,
        limits,
        forward: None,
        stop: StopSummary {
            reason: results.stop.reason,
            failed: results.stop.failed,
            time_s: results.stop.time_s,
            message: results.stop.message.clone(),
        },
        safety_events: results.events.clone(),
    }
}

/// One action of the resolved path, SI.
#[derive(Debug, Clone, Serialize)]
pub struct ResolvedAction {
    /// Label.
    pub label: String,
    /// `translate`, `rotate` or `move`.
    pub kind: &'static str,
    /// Unit axis in B (zero for a move).
    pub axis: [f64; 3],
    /// A move's pivot displacement `Δ` and rotation vector `θ` in B (m, rad); its amount is 1.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub move_translation_and_rotation: Option<[[f64; 3]; 2]>,
    /// Amount (m or rad).
    pub amount_si: f64,
    /// Cruise speed (m/s or rad/s).
    pub speed_si: f64,
    /// Profile.
    pub profile: Profile,
    /// Start and end time (s).
    pub interval_s: [f64; 2],
}

/// The whole `resolved.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Resolved<'a> {
    /// Units used throughout.
    pub units: &'static str,
    /// Orientation convention of every angle.
    pub orientation_convention: &'static str,
    /// Sign conventions.
    pub sign_conventions: &'static str,
    /// The experiment, robot and model.
    pub experiment: &'a Experiment,
    /// Start pose: position (m) and fixed-axis X-Y-Z angles (rad).
    pub start_pose: ([f64; 3], [f64; 3]),
    /// Pivot of rotations in A (m).
    pub pivot_in_a_m: [f64; 3],
    /// The actions.
    pub actions: Vec<ResolvedAction>,
    /// Times where the motion is not smooth (s).
    pub breakpoints_s: Vec<f64>,
}

/// Build `resolved.json`'s content.
pub fn resolved(exp: &Experiment) -> Resolved<'_> {
    let p = &exp.path;
    Resolved {
        units: "SI: m, s, kg, N, rad",
        orientation_convention:
            "R (B from A) = Rz(rz) Ry(ry) Rx(rx): fixed-axis X-Y-Z angles about B's axes",
        sign_conventions: match exp.robot.joint_kind() {
            crate::mechanics::actuator::JointKind::Prismatic => {
                "leg force > 0 pushes the platform along +n_i (from base joint to platform joint); \
                           muscle tension >= 0 pulls the distal point towards the proximal point; \
                           all moments about A's origin"
            }
            crate::mechanics::actuator::JointKind::Revolute => {
                "joint torque (N m) > 0 turns the distal link about +z_(i-1) of its DH frame, \
                     tau = J^T W with W the wrench the arm applies to the fragment; muscle \
                     tension >= 0 pulls the distal point towards the proximal point; all moments \
                     about A's origin"
            }
        },
        experiment: exp,
        start_pose: (p.start.position.into(), p.start.fixed_xyz_angles()),
        pivot_in_a_m: p.pivot.into(),
        actions: p
            .actions
            .iter()
            .enumerate()
            .map(|(k, a)| {
                let (kind, axis, combined) = match a.motion {
                    Motion::Translate(d) => ("translate", d.into_inner().into(), None),
                    Motion::Rotate(d) => ("rotate", d.into_inner().into(), None),
                    Motion::Move {
                        translation,
                        rotation,
                    } => (
                        "move",
                        [0.0; 3],
                        Some([translation.into(), rotation.into()]),
                    ),
                };
                let (t0, t1) = p.action_interval(k);
                ResolvedAction {
                    label: a.label.clone(),
                    kind,
                    axis,
                    move_translation_and_rotation: combined,
                    amount_si: a.amount,
                    speed_si: a.speed,
                    profile: a.profile,
                    interval_s: [t0, t1],
                }
            })
            .collect(),
        breakpoints_s: p.breakpoints(),
    }
}
