//! Runs an experiment: samples the planned path, solves inverse dynamics at every sample, checks
//! robot limits, and evaluates the declared checks. Writes nothing: see [`crate::output`].

use crate::accuracy::{Diagnostics, ErrorEstimate};
use crate::config::experiment::{Check, EstimateMode, Experiment};
use crate::error::{Error, NumericalError};
use crate::forward::ForwardProblem;
use crate::mechanics::actuator::{ActuatorKinematics, Actuators, JointKind};
use crate::mechanics::inverse::{Mechanism, PoseFault};
use crate::mechanics::pose::Pose;
use crate::mechanics::stewart::condition_number;
use crate::path::{Motion, PathState, Sample};
use crate::safety::{LimitInputs, LimitKind, SafetyEvent, SafetyLimits};
use nalgebra::{Vector3, Vector6};
use serde::Serialize;

/// Everything computed at one output sample.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleRecord {
    /// Time (s).
    pub time: f64,
    /// 0-based action index.
    pub action: usize,
    /// Progress within the action (m or rad).
    pub progress: f64,
    /// Pose of A in B.
    pub pose: Pose,
    /// Actuator coordinates: leg lengths (m) of a Stewart platform, joint angles (rad) of a
    /// serial arm.
    pub leg_lengths: Vector6<f64>,
    /// Actuator efforts: leg forces (N), positive pushing the platform away from the base, or
    /// joint torques (N m), positive about the joint axis.
    pub leg_forces: Vector6<f64>,
    /// Condition number of the robot's Jacobian.
    pub jacobian_condition: f64,
    /// Musculotendon lengths (m), per muscle.
    pub muscle_lengths: Vec<f64>,
    /// Fibre lengths (m), per muscle.
    pub fibre_lengths: Vec<f64>,
    /// Tensions (N), per muscle.
    pub muscle_forces: Vec<f64>,
    /// Wrench of all muscles on the moving body, `[force (N); moment about A's origin (N m)]`
    /// in B (Eq. 13).
    pub muscle_wrench: Vector6<f64>,
}

impl SampleRecord {
    /// The largest actuator effort magnitude (N or N m) and its 0-based actuator.
    pub fn peak_leg(&self) -> (f64, usize) {
        let (i, f) = self.leg_forces.abs().argmax();
        (f, i)
    }

    /// The largest muscle force (N) and its 0-based muscle.
    pub fn peak_muscle(&self) -> (f64, usize) {
        self.muscle_forces.iter().copied().enumerate().fold(
            (f64::NEG_INFINITY, 0),
            |(best, bi), (i, f)| {
                if f > best {
                    (f, i)
                } else {
                    (best, bi)
                }
            },
        )
    }
}

/// The samples of a run, in time order (the study-level result with the summary is
/// [`crate::study::RunResults`]).
#[derive(Debug, Clone)]
pub struct SampleSeries {
    /// One record per sample.
    pub samples: Vec<SampleRecord>,
    /// Index into `samples` of each checkpoint, in declaration order.
    pub checkpoint_samples: Vec<usize>,
    /// Forward dynamics only: tracking, consistency and solver statistics.
    pub forward: Option<ForwardReport>,
    /// The first crossing of each safety limit, in time order ([`crate::safety`]).
    pub events: Vec<SafetyEvent>,
    /// How the run ended.
    pub stop: RunStop,
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StopKind {
    /// The whole path was run.
    Completed,
    /// A limit listed in the experiment's `stop_on` was crossed (exit code 5).
    StopOnLimit,
    /// The stroke or condition limit was crossed (not in `stop_on`): a numerical failure.
    LimitCrossed,
    /// The DAE solver failed.
    SolverFailure,
    /// Another numerical failure (a degenerate muscle, a muscle law without equilibrium).
    NumericalFailure,
}

impl StopKind {
    /// The name written to `summary.json` (`completed`, `stop-on-limit`, ...).
    pub fn name(self) -> &'static str {
        match self {
            StopKind::Completed => "completed",
            StopKind::StopOnLimit => "stop-on-limit",
            StopKind::LimitCrossed => "limit-crossed",
            StopKind::SolverFailure => "solver-failure",
            StopKind::NumericalFailure => "numerical-failure",
        }
    }
}

/// How a run ended, as written to `summary.json` (`stop`).
#[derive(Debug, Clone, Serialize)]
pub struct RunStop {
    /// Why.
    pub reason: StopKind,
    /// Whether the run failed (the results end before the path does, and nothing after
    /// `time_s` was computed; exit code 3).
    pub failed: bool,
    /// Time (s) the run ended: the path's end, the crossing, or the failure.
    pub time_s: f64,
    /// What happened, in words.
    pub message: String,
    /// The failure, for callers that want an error.
    #[serde(skip)]
    pub error: Option<NumericalError>,
}

impl RunStop {
    /// A run that reached the end of the path at `time_s`.
    pub fn completed(time_s: f64) -> Self {
        RunStop {
            reason: StopKind::Completed,
            failed: false,
            time_s,
            message: "reached the end of the path".into(),
            error: None,
        }
    }

    /// A run that failed with `error` at `time_s`.
    pub fn failure(reason: StopKind, time_s: f64, error: NumericalError) -> Self {
        RunStop {
            reason,
            failed: true,
            time_s,
            message: error.to_string(),
            error: Some(error),
        }
    }

    /// How a run ends at `event` (which stops it): exit 5 if its kind is in `stop_on`, else
    /// the stroke or condition failure it is.
    pub fn at_event(exp: &Experiment, event: &SafetyEvent) -> Self {
        let noun = exp.robot.joint_kind().noun();
        let what = match event.actuator() {
            Some(k) => format!(
                "{} of {noun} {k} ({} {} {})",
                event.limit.name(),
                event.side,
                event.bound,
                event.unit
            ),
            None => format!("{} ({} {})", event.limit.name(), event.side, event.bound),
        };
        if exp.stop_on.contains(&event.limit) {
            return RunStop {
                reason: StopKind::StopOnLimit,
                failed: false,
                time_s: event.time_s,
                message: format!(
                    "stopped on the declared limit {what} at t = {:.9} s",
                    event.time_s
                ),
                error: None,
            };
        }
        let error = match event.limit {
            LimitKind::LegStroke | LimitKind::JointRange => {
                let k = event.actuator().unwrap_or(1).max(1);
                let range = exp.robot.actuation.limits().range[k - 1];
                range_error(exp, event.time_s, k - 1, event.value, range)
            }
            LimitKind::JacobianCondition | LimitKind::LegForce | LimitKind::JointTorque => {
                singular_error(exp, event.time_s, event.value)
            }
        };
        RunStop::failure(StopKind::LimitCrossed, event.time_s, error)
    }

    /// The exit code of a run that ended this way, given whether its checks passed: 3 if it
    /// failed, 5 if it stopped on a declared limit, else 0 or 1.
    pub fn exit_code(&self, all_checks_passed: bool) -> i32 {
        use crate::error::{EXIT_CHECK_FAILED, EXIT_NUMERICAL, EXIT_OK, EXIT_STOPPED_ON_LIMIT};
        if self.failed {
            EXIT_NUMERICAL
        } else if self.reason == StopKind::StopOnLimit {
            EXIT_STOPPED_ON_LIMIT
        } else if all_checks_passed {
            EXIT_OK
        } else {
            EXIT_CHECK_FAILED
        }
    }
}

impl SampleSeries {
    /// `Err` with the failure if the run failed, else the samples.
    ///
    /// # Errors
    /// The run's [`RunStop::error`] when it failed.
    pub fn into_result(mut self) -> Result<SampleSeries, NumericalError> {
        match self.stop.error.take() {
            Some(e) if self.stop.failed => Err(e),
            _ => Ok(self),
        }
    }

    /// Whether the run reached the end of the path.
    pub fn completed(&self) -> bool {
        self.stop.reason == StopKind::Completed
    }

    /// Whether every checkpoint has its sample (false when the run stopped before one).
    pub fn has_all_checkpoints(&self) -> bool {
        self.checkpoint_samples
            .iter()
            .all(|&i| i < self.samples.len())
    }
}

/// What a forward-dynamics run adds to its samples.
#[derive(Debug, Clone, Serialize)]
pub struct ForwardReport {
    /// Drive mode.
    pub drive: &'static str,
    /// Solver method.
    pub method: String,
    /// Solver options.
    pub solver: crate::dae::SolverOptions,
    /// Solver statistics.
    pub stats: crate::dae::SolverStats,
    /// Largest distance of A's origin from the planned path (mm).
    pub max_position_error_mm: f64,
    /// Largest rotation angle between the simulated and the planned orientation (deg).
    pub max_orientation_error_deg: f64,
    /// Largest leg length error against the planned path's inverse kinematics (mm).
    pub max_leg_length_error_mm: f64,
    /// max|F_forward - F_inverse| / max|F_inverse| over the samples, both on the same times.
    pub inverse_consistency_rel: f64,
    /// Servo only: samples where the command entered the saturation (above 90% of the leg force
    /// limit, where [`crate::system::soft_saturation`] stops being linear).
    pub saturated_samples: usize,
    /// Servo only: first time (s) the command saturated.
    pub first_saturation_s: Option<f64>,
    /// The accuracy diagnostics over every output sample, each with the time of its largest
    /// value ([`crate::accuracy`]).
    pub diagnostics: Diagnostics,
    /// The automatic error estimate (a second solve at rtol/10), for a run that reached the end
    /// of the path: what was done and what it found ([`crate::accuracy::estimate`]).
    pub error_estimate: Option<ErrorEstimate>,
}

/// Result of one declared check.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CheckOutcome {
    /// The check's name.
    pub name: String,
    /// Its kind.
    pub kind: &'static str,
    /// What was expected, in words and numbers.
    pub expected: String,
    /// What the run gave.
    pub measured: String,
    /// Target value, where the check has one.
    pub target: Option<f64>,
    /// Relative tolerance, where the check has one.
    pub tolerance: Option<f64>,
    /// Measured value, where the check has one.
    pub value: Option<f64>,
    /// Relative error `(value - target) / target`, where defined.
    pub relative_error: Option<f64>,
    /// Whether it holds.
    pub passed: bool,
}

/// Build the mechanics of an experiment.
pub fn mechanism(exp: &Experiment) -> Mechanism {
    Mechanism {
        actuation: exp.robot.actuation.clone(),
        body: exp.robot.body.clone(),
        gravity: Vector3::from(exp.gravity_m_s2),
        muscles: exp.model.build_muscles(),
    }
}

/// The output samples: the path's regular samples, plus one at every checkpoint.
pub fn sample_plan(exp: &Experiment) -> (Vec<Sample>, Vec<usize>) {
    let mut samples = exp.path.samples(exp.sample_rate_hz);
    for cp in &exp.checkpoints {
        let exists = samples
            .iter()
            .any(|s| s.action == cp.action && (s.time - cp.time_s).abs() < 1e-12);
        if !exists {
            samples.push(Sample {
                time: cp.time_s,
                action: cp.action,
            });
        }
    }
    samples.sort_by(|a, b| a.action.cmp(&b.action).then(a.time.total_cmp(&b.time)));
    let indices = exp
        .checkpoints
        .iter()
        .map(|cp| {
            samples
                .iter()
                .position(|s| s.action == cp.action && (s.time - cp.time_s).abs() < 1e-12)
                .unwrap_or(0)
        })
        .collect();
    (samples, indices)
}

/// The error for actuator `i` (0-based) at `value` (output units: mm or deg) outside `range`
/// (SI) at `time`: a leg out of stroke or a joint out of range.
fn range_error(
    exp: &Experiment,
    time: f64,
    i: usize,
    value: f64,
    range: [f64; 2],
) -> NumericalError {
    let kind = exp.robot.joint_kind();
    let scale = kind.coordinate_scale();
    match kind {
        JointKind::Prismatic => NumericalError::LegOutOfStroke {
            time,
            leg: i + 1,
            length_mm: value,
            min_mm: range[0] * scale,
            max_mm: range[1] * scale,
        },
        JointKind::Revolute => NumericalError::JointOutOfRange {
            time,
            joint: i + 1,
            angle_deg: value,
            min_deg: range[0] * scale,
            max_deg: range[1] * scale,
        },
    }
}

/// The error for a Jacobian condition `condition` above the robot's limit at `time`.
fn singular_error(exp: &Experiment, time: f64, condition: f64) -> NumericalError {
    let limit = exp.robot.max_jacobian_condition;
    match exp.robot.joint_kind() {
        JointKind::Prismatic => NumericalError::SingularJacobian {
            time,
            condition,
            limit,
        },
        JointKind::Revolute => NumericalError::SingularArm {
            time,
            condition,
            limit,
        },
    }
}

/// Check one sample's actuator coordinates (leg lengths in m or joint angles in rad) and
/// Jacobian against the robot's limits.
pub fn check_robot_limits(
    exp: &Experiment,
    time: f64,
    leg_lengths: &Vector6<f64>,
    condition: f64,
) -> Result<(), NumericalError> {
    let limits = exp.robot.actuation.limits();
    let scale = exp.robot.joint_kind().coordinate_scale();
    for (i, (&l, &[lo, hi])) in leg_lengths.iter().zip(&limits.range).enumerate() {
        if !l.is_finite() || l < lo || l > hi {
            return Err(range_error(exp, time, i, l * scale, [lo, hi]));
        }
    }
    if condition.is_nan() || condition > exp.robot.max_jacobian_condition {
        return Err(singular_error(exp, time, condition));
    }
    Ok(())
}

/// The robot's kinematics at the planned pose of `time`, or the error of an unreachable pose.
fn kinematics_at(
    mech: &Mechanism,
    time: f64,
    pose: &Pose,
) -> Result<ActuatorKinematics, NumericalError> {
    mech.actuation
        .kinematics(pose)
        .map_err(|f| NumericalError::Unreachable {
            time,
            reason: f.to_string(),
        })
}

/// The limited quantities at one instant from the robot's kinematics (NaN where the pose is
/// unreachable) and the efforts.
fn limit_inputs(kinematics: Option<ActuatorKinematics>, efforts: Vector6<f64>) -> LimitInputs {
    match kinematics {
        Some(k) => LimitInputs {
            leg_lengths: k.values,
            leg_forces: efforts,
            jacobian_condition: condition_number(&k.jacobian),
        },
        None => LimitInputs {
            leg_lengths: Vector6::from_element(f64::NAN),
            leg_forces: efforts,
            jacobian_condition: f64::NAN,
        },
    }
}

/// Map a pose fault to a numerical error at `time`.
pub fn pose_fault(exp: &Experiment, time: f64, fault: PoseFault) -> NumericalError {
    match fault {
        PoseFault::DegenerateMuscle(k) => NumericalError::DegenerateMuscle {
            time,
            muscle: exp.model.muscles[k].name.clone(),
        },
        PoseFault::SingularJacobian => singular_error(exp, time, f64::INFINITY),
        PoseFault::Unreachable(f) => NumericalError::Unreachable {
            time,
            reason: f.to_string(),
        },
        PoseFault::StateCount { expected, got } => NumericalError::Other {
            time,
            reason: format!("{got} muscle states given, the laws need {expected}"),
        },
        PoseFault::MuscleLaw(k, e) => NumericalError::MuscleLaw {
            time,
            muscle: exp.model.muscles[k].name.clone(),
            source: e,
        },
    }
}

/// Inverse dynamics at one sample of the planned path, with the robot-limit checks; muscle-law
/// states in equilibrium at the sample.
pub fn solve_sample(
    exp: &Experiment,
    mech: &Mechanism,
    s: &Sample,
) -> Result<SampleRecord, NumericalError> {
    solve_sample_with_states(exp, mech, s, None)
}

/// [`solve_sample`] with given muscle-law states (`None`: their equilibrium at the sample, see
/// [`Mechanism::initial_muscle_states`]).
pub fn solve_sample_with_states(
    exp: &Experiment,
    mech: &Mechanism,
    s: &Sample,
    states: Option<&[f64]>,
) -> Result<SampleRecord, NumericalError> {
    let state = exp.path.state(s.action, s.time);
    let legs = kinematics_at(mech, s.time, &state.pose)?;
    let condition = condition_number(&legs.jacobian);
    check_robot_limits(exp, s.time, &legs.values, condition)?;
    inverse_at(exp, mech, s, &state, condition, states)
}

/// Inverse dynamics at one sample of the planned path without the robot-limit checks (the
/// safety events of a run check them, [`run_inverse_until_stop`]).
pub fn inverse_sample(
    exp: &Experiment,
    mech: &Mechanism,
    s: &Sample,
    states: Option<&[f64]>,
) -> Result<SampleRecord, NumericalError> {
    let state = exp.path.state(s.action, s.time);
    let legs = kinematics_at(mech, s.time, &state.pose)?;
    inverse_at(
        exp,
        mech,
        s,
        &state,
        condition_number(&legs.jacobian),
        states,
    )
}

/// [`inverse_sample`] at the planned `state` of sample `s`, whose Jacobian condition number
/// (computed once by the caller) is `condition`.
fn inverse_at(
    exp: &Experiment,
    mech: &Mechanism,
    s: &Sample,
    state: &PathState,
    condition: f64,
    states: Option<&[f64]>,
) -> Result<SampleRecord, NumericalError> {
    let x = match states {
        Some(x) => x.to_vec(),
        None => mech
            .initial_muscle_states(s.time, &state.pose, &state.twist)
            .map_err(|f| pose_fault(exp, s.time, f))?,
    };
    let id = mech
        .inverse_dynamics(s.time, &state.pose, &state.twist, &state.accel, &x)
        .map_err(|f| pose_fault(exp, s.time, f))?;
    if id.leg_forces.iter().any(|f| !f.is_finite()) {
        return Err(NumericalError::NonFinite {
            time: s.time,
            what: format!(
                "{} {}",
                exp.robot.joint_kind().noun(),
                exp.robot.joint_kind().effort()
            ),
        });
    }
    Ok(SampleRecord {
        time: s.time,
        action: s.action,
        progress: state.progress,
        pose: state.pose,
        leg_lengths: id.legs.values,
        leg_forces: id.leg_forces,
        jacobian_condition: condition,
        muscle_lengths: id.muscles.paths.iter().map(|p| p.length).collect(),
        fibre_lengths: id.muscles.outputs.iter().map(|o| o.fibre_length).collect(),
        muscle_forces: id.muscles.outputs.iter().map(|o| o.tension).collect(),
        muscle_wrench: id.muscles.wrench,
    })
}

/// Inverse dynamics along the planned path (`analysis: inverse`).
///
/// Laws whose states are all algebraic (`elastic-tendon`) are put in equilibrium at every
/// sample. Differential muscle states (damped fibres, activation) must be integrated along the
/// path, which inverse analysis does not do: such a model is refused with [`Error::Usage`].
/// `progress` is called with (done, total) samples.
///
/// # Errors
/// Any numerical failure, including a crossing of the stroke or condition limit (see
/// [`run_inverse_until_stop`] for the results up to it).
pub fn run_inverse(
    exp: &Experiment,
    progress: impl FnMut(usize, usize),
) -> Result<SampleSeries, Error> {
    Ok(run_inverse_until_stop(exp, progress)?.into_result()?)
}

/// [`run_inverse`], returning the samples up to a failure or a stop with
/// [`SampleSeries::stop`] saying why, and the first crossing of every safety limit in
/// [`SampleSeries::events`]: where a margin changes sign between two samples, the crossing is
/// located by bisection on the planned path (to round-off; inverse dynamics at each trial
/// time, for the force limits).
///
/// # Errors
/// Only what stops the run before its first sample (a law with differential states).
pub fn run_inverse_until_stop(
    exp: &Experiment,
    mut progress: impl FnMut(usize, usize),
) -> Result<SampleSeries, Error> {
    let mech = mechanism(exp);
    if let Some(m) = mech.muscles.iter().find(|m| {
        m.law
            .states()
            .iter()
            .any(|s| s.kind == crate::muscle::StateKind::Differential)
    }) {
        return Err(Error::Usage(format!(
            "muscle '{}': law '{}' has differential states, which inverse analysis cannot \
             integrate (use `analysis: forward`)",
            m.name,
            m.law.kind()
        )));
    }
    let (plan, checkpoint_samples) = sample_plan(exp);
    let limits = SafetyLimits::for_robot(&exp.robot, exp.stop_on.clone());
    let mut samples = Vec::with_capacity(plan.len());
    let mut events = Vec::new();
    let mut fired = vec![false; limits.len()];
    let mut stop = RunStop::completed(exp.path.duration());
    // The limited quantities on the planned path at `t` in `action`.
    let inputs_at = |action: usize, t: f64| {
        let s = Sample { time: t, action };
        let state = exp.path.state(action, t);
        let forces = inverse_sample(exp, &mech, &s, None)
            .map(|r| r.leg_forces)
            .unwrap_or_else(|_| Vector6::from_element(f64::NAN));
        let inputs = limit_inputs(mech.actuation.kinematics(&state.pose).ok(), forces);
        (state.pose, inputs)
    };
    let mut g_prev = vec![0.0; limits.len()];
    let mut g = vec![0.0; limits.len()];
    let mut prev: Option<f64> = None;
    'samples: for (n, s) in plan.iter().enumerate() {
        // Inverse dynamics once per sample: its leg forces are the force margins' input.
        let record = inverse_sample(exp, &mech, s, None);
        let state = exp.path.state(s.action, s.time);
        let kinematics = mech.actuation.kinematics(&state.pose).ok();
        let reachable = kinematics.is_some();
        let inputs = limit_inputs(
            kinematics,
            record
                .as_ref()
                .map_or_else(|_| Vector6::from_element(f64::NAN), |r| r.leg_forces),
        );
        limits.margins(&inputs, &mut g);
        let mut crossings: Vec<(f64, usize)> = Vec::new();
        for i in 0..limits.len() {
            // Without inverse dynamics at the sample the effort margins are unknown, not
            // crossed, and at a pose the robot cannot reach every margin is: the failure
            // itself ends the run below.
            let unknown = (record.is_err() && limits.limits[i].kind.is_effort()) || !reachable;
            if fired[i] || g[i] > 0.0 || unknown {
                continue;
            }
            let t = match prev {
                Some(t_prev) if g_prev[i] > 0.0 => crate::dae::bisect_crossing(
                    t_prev.max(exp.path.action_interval(s.action).0),
                    s.time,
                    |t| {
                        let mut gt = vec![0.0; limits.len()];
                        limits.margins(&inputs_at(s.action, t).1, &mut gt);
                        gt[i]
                    },
                ),
                _ => s.time,
            };
            crossings.push((t, i));
        }
        crossings.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (t, i) in crossings {
            fired[i] = true;
            let (pose, at) = inputs_at(s.action, t);
            let stops = limits.stops(i);
            let event = limits.event(i, t, &pose, &at, "bisection", stops);
            if stops {
                stop = RunStop::at_event(exp, &event);
                events.push(event);
                break 'samples;
            }
            events.push(event);
        }
        match record {
            Ok(r) => samples.push(r),
            Err(e) => {
                stop = RunStop::failure(StopKind::NumericalFailure, s.time, e);
                break;
            }
        }
        std::mem::swap(&mut g_prev, &mut g);
        prev = Some(s.time);
        progress(n + 1, plan.len());
    }
    Ok(SampleSeries {
        samples,
        checkpoint_samples,
        forward: None,
        events,
        stop,
    })
}

/// Tracking and consistency of a forward run, accumulated sample by sample.
#[derive(Debug, Default)]
struct ForwardErrors {
    /// The diagnostics over every sample so far.
    diagnostics: Diagnostics,
    /// Largest inverse-dynamics leg force (N).
    force_scale: f64,
    /// Samples with the servo command in the saturation.
    saturated_samples: usize,
    /// First saturated time (s).
    first_saturation_s: Option<f64>,
}

/// Forward dynamics of the full Kane equation along the experiment's drive (`analysis: forward`).
///
/// The DAE ([`ForwardProblem`]) is solved at the sample times; its leg forces are compared with
/// inverse dynamics on the planned path at the same times, and its pose with the planned pose.
/// The muscle-law states are part of the DAE (initially in equilibrium at the start pose); the
/// inverse reference at a sample uses the forward solution's muscle states at that time, so laws
/// with differential states (which inverse analysis alone refuses) can be run forward.
///
/// # Errors
/// Any numerical failure, including a crossing of the stroke or condition limit (see
/// [`run_forward_until_stop`] for the results up to it).
pub fn run_forward(exp: &Experiment) -> Result<SampleSeries, Error> {
    Ok(run_forward_until_stop(exp)?.into_result()?)
}

/// [`run_forward`], returning the samples up to a failure or a stop with
/// [`SampleSeries::stop`] saying why (and the solver statistics up to it), and the first
/// crossing of every safety limit in [`SampleSeries::events`], located by the solver on its
/// interpolant ([`crate::safety::Monitored`]).
///
/// # Errors
/// Only what stops the run before the solve: no forward settings ([`Error::Usage`]), no
/// muscle equilibrium or no inverse dynamics at t = 0, invalid solver options.
pub fn run_forward_until_stop(exp: &Experiment) -> Result<SampleSeries, Error> {
    run_forward_until_stop_with_progress(exp, |_, _| {})
}

/// [`run_forward_until_stop`], calling `progress` with (samples the solver has passed, total
/// samples) as the integration advances, and once more with (total, total) when the solve is
/// over (a later error estimate solves again without reporting).
///
/// # Errors
/// As [`run_forward_until_stop`].
pub fn run_forward_until_stop_with_progress(
    exp: &Experiment,
    progress: impl FnMut(usize, usize),
) -> Result<SampleSeries, Error> {
    use crate::system::{decode, muscle_states};
    let problem = ForwardProblem::from_experiment(exp)?;
    let mech = &problem.mechanism;
    let limits = SafetyLimits::for_robot(&exp.robot, exp.stop_on.clone());
    let total = problem.samples.len();
    let progress = std::cell::RefCell::new(progress);
    let reached = std::cell::Cell::new(0usize);
    let report = |t: f64| {
        // Samples at or before t are passed; the count only grows.
        let done = problem
            .samples
            .partition_point(|s| s.time <= t)
            .max(reached.get());
        if done > reached.get() {
            reached.set(done);
            if let Ok(mut f) = progress.try_borrow_mut() {
                (*f)(done, total);
            }
        }
    };
    let solution =
        problem.solve_monitored_with_progress(&problem.solver, &limits, Some(&report))?;
    if let Ok(mut f) = progress.try_borrow_mut() {
        (*f)(total, total);
    }
    // The safety events, with the algebraic unknowns re-solved at the crossing.
    let mut events = Vec::with_capacity(solution.events().len());
    let mut stop = RunStop::completed(exp.path.duration());
    for hit in solution.events() {
        let action = exp.path.pieces()[exp.path.piece_at(hit.time)].action;
        let y = solution
            .system()
            .algebraic_in_action(action, hit.time, &hit.state);
        let (pose, inputs) = crate::safety::forward_inputs(solution.system(), &y);
        let stops = limits.stops(hit.index);
        let event = limits.event(
            hit.index,
            hit.time,
            &pose,
            &inputs,
            "solver-root-finding",
            stops,
        );
        if stops {
            stop = RunStop::at_event(exp, &event);
        }
        events.push(event);
    }
    if let Some(e) = solution.failure() {
        let time = e.time().unwrap_or(0.0);
        stop = RunStop::failure(StopKind::SolverFailure, time, e.clone().into());
    }
    let mut samples = Vec::with_capacity(problem.samples.len());
    let mut e = ForwardErrors::default();
    // Samples up to the last state computed (all of them unless the run stopped).
    for (s, y) in solution.samples() {
        let state = decode(&y);
        let x = muscle_states(&y);
        let legs = match kinematics_at(mech, s.time, &state.pose) {
            Ok(k) => k,
            Err(err) => {
                stop = RunStop::failure(StopKind::NumericalFailure, s.time, err);
                break;
            }
        };
        let condition = condition_number(&legs.jacobian);
        let loads = match mech.muscle_loads(s.time, &state.pose, &state.twist, x) {
            Ok(loads) => loads,
            Err(f) => {
                let err = pose_fault(exp, s.time, f);
                stop = RunStop::failure(StopKind::NumericalFailure, s.time, err);
                break;
            }
        };
        let reference = exp.path.state(s.action, s.time);
        let planned = &match inverse_sample(exp, mech, &s, Some(x)) {
            Ok(p) => p,
            Err(err) => {
                stop = RunStop::failure(StopKind::NumericalFailure, s.time, err);
                break;
            }
        };
        let d = &mut e.diagnostics;
        d.samples += 1;
        d.position_error_mm.see(
            s.time,
            (state.pose.position - reference.pose.position).norm() * 1e3,
        );
        d.orientation_error_deg.see(
            s.time,
            state
                .pose
                .rotation
                .angle_to(&reference.pose.rotation)
                .to_degrees(),
        );
        d.leg_length_error_mm
            .see(s.time, (legs.values - planned.leg_lengths).amax() * 1e3);
        d.leg_force_difference_n
            .see(s.time, (state.leg_forces - planned.leg_forces).amax());
        e.force_scale = e.force_scale.max(planned.leg_forces.amax());
        if let Some(command) = solution.system().servo_command(s.time, &y) {
            let limit = exp.robot.stewart().map_or(f64::INFINITY, |p| p.max_force_n);
            if command.amax() > crate::system::SATURATION_KNEE * limit {
                e.saturated_samples += 1;
                e.first_saturation_s.get_or_insert(s.time);
            }
        }
        samples.push(SampleRecord {
            time: s.time,
            action: s.action,
            progress: reference.progress,
            pose: state.pose,
            leg_lengths: legs.values,
            leg_forces: state.leg_forces,
            jacobian_condition: condition,
            muscle_lengths: loads.paths.iter().map(|p| p.length).collect(),
            fibre_lengths: loads.outputs.iter().map(|o| o.fibre_length).collect(),
            muscle_forces: loads.outputs.iter().map(|o| o.tension).collect(),
            muscle_wrench: loads.wrench,
        });
    }
    let settings = exp.forward.as_ref();
    let error_estimate = (stop.reason == StopKind::Completed).then(|| {
        crate::accuracy::estimate(
            &problem,
            settings.map_or(EstimateMode::Auto, |f| f.error_estimate),
            settings.and_then(|f| f.max_error),
            solution.stats().steps,
            &samples,
        )
    });
    let d = e.diagnostics;
    let force_diff = d.leg_force_difference_n.max;
    Ok(SampleSeries {
        samples,
        checkpoint_samples: problem.checkpoint_samples.clone(),
        forward: Some(ForwardReport {
            drive: problem.drive_name,
            method: solution.method().to_string(),
            solver: problem.solver.clone(),
            stats: solution.stats().clone(),
            max_position_error_mm: d.position_error_mm.max,
            max_orientation_error_deg: d.orientation_error_deg.max,
            max_leg_length_error_mm: d.leg_length_error_mm.max,
            inverse_consistency_rel: if e.force_scale > 0.0 {
                force_diff / e.force_scale
            } else {
                force_diff
            },
            saturated_samples: e.saturated_samples,
            first_saturation_s: e.first_saturation_s,
            diagnostics: d,
            error_estimate,
        }),
        events,
        stop,
    })
}

/// Inverse dynamics at the checkpoints only (one sample each, in declaration order): enough for
/// the checkpoint value checks, and what each calibration evaluation runs.
pub fn run_checkpoints(exp: &Experiment) -> Result<SampleSeries, NumericalError> {
    let mech = mechanism(exp);
    let samples = exp
        .checkpoints
        .iter()
        .map(|cp| {
            solve_sample(
                exp,
                &mech,
                &Sample {
                    time: cp.time_s,
                    action: cp.action,
                },
            )
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(SampleSeries {
        checkpoint_samples: (0..samples.len()).collect(),
        samples,
        forward: None,
        events: Vec::new(),
        stop: RunStop::completed(exp.checkpoints.last().map_or(0.0, |c| c.time_s)),
    })
}

/// The measured value (N) of a `peak-leg-force` or `peak-muscle-force` check, with the leg
/// (1-based, as text) or muscle that carries it; `None` for the other kinds.
pub fn measure_value_check(
    exp: &Experiment,
    results: &SampleSeries,
    check: &Check,
) -> Option<(f64, String)> {
    match check {
        Check::PeakLegForce { checkpoint, .. } => {
            let s = &results.samples[results.checkpoint_samples[*checkpoint]];
            let (f, leg) = s.peak_leg();
            Some((f, format!("leg {}", leg + 1)))
        }
        Check::PeakMuscleForce { checkpoint, .. } => {
            let s = &results.samples[results.checkpoint_samples[*checkpoint]];
            let (f, k) = s.peak_muscle();
            Some((f, exp.model.muscles[k].name.clone()))
        }
        Check::DominantMuscle { .. }
        | Check::GrowthOrder { .. }
        | Check::InverseConsistency { .. }
        | Check::MaxTrackingError { .. } => None,
    }
}

/// Per-action statistics.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ActionSummary {
    /// 1-based action number.
    pub action: usize,
    /// Label.
    pub label: String,
    /// `translate` or `rotate`.
    pub kind: &'static str,
    /// Amount (mm or deg).
    pub amount: f64,
    /// Unit of amount and progress: `mm` or `deg`.
    pub unit: &'static str,
    /// Start and end time (s).
    pub start_time_s: f64,
    /// End time (s).
    pub end_time_s: f64,
    /// Largest leg force magnitude during the action (N).
    pub peak_leg_force_n: f64,
    /// Which leg (1-based).
    pub peak_leg: usize,
    /// Largest muscle force during the action (N).
    pub peak_muscle_force_n: f64,
    /// Which muscle.
    pub peak_muscle: String,
    /// Growth of the peak leg force over the action per second,
    /// (max|F_a| at end - max|F_a| at start) / duration (N/s).
    pub leg_force_growth_n_per_s: f64,
    /// Growth of the peak muscle force over the action per second (N/s).
    pub muscle_force_growth_n_per_s: f64,
    /// How fast the peak leg force varies over the action, the measure the paper's words imply
    /// ("the variations of the forces are the most obvious / the slowest"): the magnitude of its
    /// change, (max_t - min_t of max_i |F_a,i|) / duration (N/s). The growth-order check uses it.
    pub leg_force_change_n_per_s: f64,
}

/// Unit name and scale from SI for an action's progress.
pub fn progress_unit(motion: &Motion) -> (&'static str, &'static str, f64) {
    let (unit, scale) = match motion {
        Motion::Translate(_) => ("mm", 1e3),
        Motion::Rotate(_) => ("deg", 1f64.to_degrees()),
        Motion::Move { .. } => ("%", 100.0),
    };
    (motion.kind().as_str(), unit, scale)
}

/// Statistics per action.
pub fn summarize_actions(exp: &Experiment, results: &SampleSeries) -> Vec<ActionSummary> {
    exp.path
        .actions
        .iter()
        .enumerate()
        .map(|(k, action)| {
            let in_action: Vec<&SampleRecord> =
                results.samples.iter().filter(|s| s.action == k).collect();
            let (kind, unit, scale) = progress_unit(&action.motion);
            let (start_time_s, end_time_s) = exp.path.action_interval(k);
            let mut peak_leg = (0.0, 0);
            let mut peak_muscle = (0.0, 0);
            for s in &in_action {
                let l = s.peak_leg();
                if l.0 > peak_leg.0 {
                    peak_leg = l;
                }
                let m = s.peak_muscle();
                if m.0 > peak_muscle.0 {
                    peak_muscle = m;
                }
            }
            let duration = end_time_s - start_time_s;
            let growth =
                |f: &dyn Fn(&SampleRecord) -> f64| match (in_action.first(), in_action.last()) {
                    (Some(a), Some(b)) if duration > 0.0 => (f(b) - f(a)) / duration,
                    _ => 0.0,
                };
            ActionSummary {
                action: k + 1,
                label: action.label.clone(),
                kind,
                amount: action.amount * scale,
                unit,
                start_time_s,
                end_time_s,
                peak_leg_force_n: peak_leg.0,
                peak_leg: peak_leg.1 + 1,
                peak_muscle_force_n: peak_muscle.0,
                peak_muscle: exp.model.muscles[peak_muscle.1].name.clone(),
                leg_force_growth_n_per_s: growth(&|s| s.peak_leg().0),
                muscle_force_growth_n_per_s: growth(&|s| s.peak_muscle().0),
                leg_force_change_n_per_s: {
                    let (lo, hi) = in_action
                        .iter()
                        .map(|s| s.peak_leg().0)
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), f| {
                            (lo.min(f), hi.max(f))
                        });
                    if duration > 0.0 && hi >= lo {
                        (hi - lo) / duration
                    } else {
                        0.0
                    }
                },
            }
        })
        .collect()
}

fn value_outcome(
    name: &str,
    kind: &'static str,
    what: &str,
    target: f64,
    tol: f64,
    value: f64,
    extra: Option<(bool, String)>,
) -> CheckOutcome {
    let rel = if target != 0.0 {
        (value - target) / target
    } else {
        value
    };
    let within = rel.abs() <= tol;
    let (extra_ok, extra_text) = extra.unwrap_or((true, String::new()));
    CheckOutcome {
        name: name.to_string(),
        kind,
        expected: format!("{what} {target} N within {:.0}%{extra_text}", tol * 100.0),
        measured: format!("{value:.1} N ({:+.1}%)", rel * 100.0),
        target: Some(target),
        tolerance: Some(tol),
        value: Some(value),
        relative_error: Some(rel),
        passed: within && extra_ok,
    }
}

/// Evaluate every declared check.
pub fn evaluate_checks(
    exp: &Experiment,
    results: &SampleSeries,
    actions: &[ActionSummary],
) -> Vec<CheckOutcome> {
    exp.checks
        .iter()
        .map(|check| match check {
            Check::PeakLegForce {
                name,
                checkpoint,
                target_n,
                rel_tol,
            } => peak_leg_force_outcome(exp, results, name, *checkpoint, *target_n, *rel_tol),
            Check::PeakMuscleForce {
                name,
                checkpoint,
                target_n,
                rel_tol,
                muscle,
            } => peak_muscle_force_outcome(
                exp,
                results,
                name,
                *checkpoint,
                *target_n,
                *rel_tol,
                muscle.as_deref(),
            ),
            Check::DominantMuscle {
                name,
                actions: which,
                muscle,
            } => dominant_muscle_outcome(exp, results, name, which, muscle),
            Check::InverseConsistency { name, rel_tol } => {
                inverse_consistency_outcome(results, name, *rel_tol)
            }
            Check::MaxTrackingError { name, max_m } => {
                max_tracking_error_outcome(results, name, *max_m)
            }
            Check::GrowthOrder { name, order } => growth_order_outcome(actions, name, order),
        })
        .chain(max_error_check(exp, results))
        .collect()
}

/// `peak-leg-force`: the largest |leg force| at the checkpoint's sample against its target, and
/// the leg that carries it.
fn peak_leg_force_outcome(
    exp: &Experiment,
    results: &SampleSeries,
    name: &str,
    checkpoint: usize,
    target_n: f64,
    rel_tol: f64,
) -> CheckOutcome {
    let s = &results.samples[results.checkpoint_samples[checkpoint]];
    let (f, leg) = s.peak_leg();
    let mut o = value_outcome(
        name,
        "peak-leg-force",
        &format!("peak leg force at '{}':", exp.checkpoints[checkpoint].name),
        target_n,
        rel_tol,
        f,
        None,
    );
    o.measured = format!("{} on leg {}", o.measured, leg + 1);
    o
}

/// `peak-muscle-force`: the largest muscle tension at the checkpoint's sample against its
/// target, and, when the check names a muscle, whether that muscle carries it.
fn peak_muscle_force_outcome(
    exp: &Experiment,
    results: &SampleSeries,
    name: &str,
    checkpoint: usize,
    target_n: f64,
    rel_tol: f64,
    muscle: Option<&str>,
) -> CheckOutcome {
    let s = &results.samples[results.checkpoint_samples[checkpoint]];
    let (f, k) = s.peak_muscle();
    let carrier = exp.model.muscles[k].name.clone();
    let extra = muscle.map(|m| (carrier == m, format!(", carried by {m}")));
    let mut o = value_outcome(
        name,
        "peak-muscle-force",
        &format!(
            "peak muscle force at '{}':",
            exp.checkpoints[checkpoint].name
        ),
        target_n,
        rel_tol,
        f,
        extra,
    );
    o.measured = format!("{}, carried by {carrier}", o.measured);
    o
}

/// `dominant-muscle`: whether `muscle` carries the largest tension over the samples of the
/// actions `which` (0-based).
fn dominant_muscle_outcome(
    exp: &Experiment,
    results: &SampleSeries,
    name: &str,
    which: &[usize],
    muscle: &str,
) -> CheckOutcome {
    let mut best = (f64::NEG_INFINITY, 0);
    for s in results.samples.iter().filter(|s| which.contains(&s.action)) {
        let m = s.peak_muscle();
        if m.0 > best.0 {
            best = m;
        }
    }
    let got = exp.model.muscles[best.1].name.clone();
    let list = which
        .iter()
        .map(|a| (a + 1).to_string())
        .collect::<Vec<_>>()
        .join(", ");
    CheckOutcome {
        name: name.to_string(),
        kind: "dominant-muscle",
        expected: format!("{muscle} carries the largest force during actions {list}"),
        measured: format!("{got} ({:.1} N)", best.0),
        target: None,
        tolerance: None,
        value: Some(best.0),
        relative_error: None,
        passed: got == muscle,
    }
}

/// `inverse-consistency`: the forward run's leg forces against inverse dynamics on its poses,
/// `max|F_forward - F_inverse| / max|F_inverse| <= rel_tol` (infinite without a forward run).
fn inverse_consistency_outcome(results: &SampleSeries, name: &str, rel_tol: f64) -> CheckOutcome {
    let value = results
        .forward
        .as_ref()
        .map_or(f64::INFINITY, |f| f.inverse_consistency_rel);
    CheckOutcome {
        name: name.to_string(),
        kind: "inverse-consistency",
        expected: format!("max|F_forward - F_inverse| / max|F_inverse| <= {rel_tol:e}"),
        measured: format!("{value:.3e}"),
        target: Some(0.0),
        tolerance: Some(rel_tol),
        value: Some(value),
        relative_error: None,
        passed: value <= rel_tol,
    }
}

/// `max-tracking-error`: the forward run's largest distance from the planned path (mm) against
/// `max_m` (m; infinite without a forward run).
fn max_tracking_error_outcome(results: &SampleSeries, name: &str, max_m: f64) -> CheckOutcome {
    let value = results
        .forward
        .as_ref()
        .map_or(f64::INFINITY, |f| f.max_position_error_mm);
    CheckOutcome {
        name: name.to_string(),
        kind: "max-tracking-error",
        expected: format!("position error <= {:.3} mm", max_m * 1e3),
        measured: format!("{value:.4} mm"),
        target: Some(0.0),
        tolerance: Some(max_m * 1e3),
        value: Some(value),
        relative_error: None,
        passed: value <= max_m * 1e3,
    }
}

/// `growth-order`: whether the actions' rates of change of the peak leg force are ordered as
/// declared (every action of a group faster than every action of the next group).
fn growth_order_outcome(
    actions: &[ActionSummary],
    name: &str,
    order: &[Vec<usize>],
) -> CheckOutcome {
    let rate = |a: usize| actions[a].leg_force_change_n_per_s;
    let passed = order.windows(2).all(|w| {
        w[0].iter()
            .all(|&fast| w[1].iter().all(|&slow| rate(fast) > rate(slow)))
    });
    let describe = |groups: &[Vec<usize>]| {
        groups
            .iter()
            .map(|g| {
                g.iter()
                    .map(|a| (a + 1).to_string())
                    .collect::<Vec<_>>()
                    .join(" ~ ")
            })
            .collect::<Vec<_>>()
            .join(" > ")
    };
    let measured = actions
        .iter()
        .map(|a| format!("action {}: {:.1} N/s", a.action, a.leg_force_change_n_per_s))
        .collect::<Vec<_>>()
        .join("; ");
    CheckOutcome {
        name: name.to_string(),
        kind: "growth-order",
        expected: format!(
            "rate of change of the peak leg force (max - min over the action, per second) ordered {}",
            describe(order)
        ),
        measured,
        target: None,
        tolerance: None,
        value: None,
        relative_error: None,
        passed,
    }
}

/// The declared `forward.max_error` as a check on the automatic error estimate: fails when the
/// estimate exceeds it, and when no estimate could be made (the reference solve failed).
fn max_error_check(exp: &Experiment, results: &SampleSeries) -> Option<CheckOutcome> {
    let max = exp.forward.as_ref()?.max_error?;
    let estimate = results.forward.as_ref()?.error_estimate.as_ref();
    let value = estimate
        .and_then(|e| e.estimated_error_rel)
        .unwrap_or(f64::INFINITY);
    Some(CheckOutcome {
        name: "estimated solver error within forward.max_error".into(),
        kind: "max-error",
        expected: format!(
            "max relative leg/muscle force difference from a rerun at rtol/10 <= {max:e}"
        ),
        measured: match estimate {
            Some(e) if e.estimated_error_rel.is_some() => format!("{value:.3e}"),
            Some(e) => format!("no estimate: {}", e.reason),
            None => "no estimate".into(),
        },
        target: Some(0.0),
        tolerance: Some(max),
        value: Some(value),
        relative_error: None,
        passed: value <= max,
    })
}
