//! The forward-dynamics problem of an experiment, set up once: the drive mapping, the output
//! times, the initial values and the solver tolerances ([`ForwardProblem::from_experiment`]), and
//! its solution read back at the output samples with the consistent left limits applied
//! ([`ForwardSolution::samples`]).
//!
//! [`crate::runner::run_forward`] and the work-precision benchmark ([`crate::bench`]) both solve
//! through this module, so they see the same problem and the same samples.

use crate::config::experiment::{Experiment, ResolvedDrive};
use crate::dae::{self, DaeSolution, EventHit, Method, SolverError, SolverOptions, SolverStats};
use crate::error::{Error, NumericalError};
use crate::mechanics::inverse::Mechanism;
use crate::mechanics::stewart::StewartGeometry;
use crate::path::{PlannedPath, Sample};
use crate::runner;
use crate::safety::{Monitored, SafetyLimits};
use crate::system::{Drive, ForwardSystem};
use nalgebra::Vector6;

/// Two output times closer than this (s) are one time (an action boundary appears in the
/// sample plan as the end of one action and the start of the next).
const SAME_TIME_S: f64 = 1e-12;

/// The forward DAE of an experiment with everything it needs to be solved.
///
/// ```
/// use reductio::dae::DaeProblem;
/// use reductio::prelude::*;
///
/// let exp = Experiment::load("experiments/forward-prescribed.yaml")?;
/// let problem = ForwardProblem::from_experiment(&exp)?;
/// let solution = problem.solve(&problem.solver)?;
/// let (sample, y) = solution.samples().next().expect("a sample");
/// assert_eq!(sample.time, 0.0);
/// assert_eq!(y.len(), solution.system().size());
/// # Ok::<(), reductio::Error>(())
/// ```
#[derive(Debug)]
pub struct ForwardProblem<'e> {
    /// The planned path (the reference of the prescribed and servo drives, and the start).
    pub path: &'e PlannedPath,
    /// Robot, body, muscles, gravity.
    pub mechanism: Mechanism,
    /// The Stewart platform's joints (forward dynamics drives legs).
    pub legs: StewartGeometry,
    /// The drive, mapped from the experiment's `forward.drive`.
    pub drive: Drive,
    /// The drive's name as written (`prescribed-legs`, `servo`, `leg-forces`).
    pub drive_name: &'static str,
    /// Muscle-law states in equilibrium at the start pose.
    pub initial_muscle_states: Vec<f64>,
    /// Inverse-dynamics leg forces at t = 0 (N), with those muscle states: the initial value of
    /// the leg-force unknowns.
    pub initial_leg_forces: Vector6<f64>,
    /// Output samples (time and action) in path order; an action boundary appears twice, as
    /// the end of one action and the start of the next.
    pub samples: Vec<Sample>,
    /// Index into `samples` of each checkpoint, in declaration order.
    pub checkpoint_samples: Vec<usize>,
    /// Output times (s) handed to the solver: the sample times, strictly increasing.
    pub times: Vec<f64>,
    /// The experiment's solver options (`forward.solver`).
    pub solver: SolverOptions,
}

impl<'e> ForwardProblem<'e> {
    /// Set up the forward problem of `exp`.
    ///
    /// # Errors
    /// [`Error::Usage`] when `exp` has no forward settings (`analysis: forward` with a
    /// `forward:` section); a numerical error when inverse dynamics or the muscle equilibrium
    /// fails at t = 0.
    pub fn from_experiment(exp: &'e Experiment) -> Result<Self, Error> {
        let settings = exp.forward.as_ref().ok_or_else(|| {
            Error::Usage(format!(
                "experiment '{}' is not a forward experiment (`analysis: forward` with a \
                 `forward:` section)",
                exp.name
            ))
        })?;
        let Some(platform) = exp.robot.stewart() else {
            return Err(Error::Usage(format!(
                "experiment '{}': forward dynamics needs a Stewart platform; robot '{}' is a \
                 serial arm (inverse analysis only)",
                exp.name, exp.robot.name
            )));
        };
        let legs = platform.geometry.clone();
        let max_force = platform.max_force_n;
        let mechanism = runner::mechanism(exp);
        let (samples, checkpoint_samples) = runner::sample_plan(exp);
        let start = exp.path.state(0, 0.0);
        let initial_muscle_states = mechanism
            .initial_muscle_states(0.0, &start.pose, &start.twist)
            .map_err(|f| runner::pose_fault(exp, 0.0, f))?;
        // No robot-limit check here: a start outside the limits is the run's first safety
        // event ([`ForwardProblem::solve_monitored`]), with the outputs it leaves.
        let initial_leg_forces = runner::inverse_sample(
            exp,
            &mechanism,
            &Sample {
                time: 0.0,
                action: 0,
            },
            Some(&initial_muscle_states),
        )?
        .leg_forces;
        let (drive, drive_name) = drive(&settings.drive, max_force);
        let times = output_times(&samples);
        Ok(Self {
            path: &exp.path,
            mechanism,
            legs,
            drive,
            drive_name,
            initial_muscle_states,
            initial_leg_forces,
            samples,
            checkpoint_samples,
            times,
            solver: settings.solver.clone(),
        })
    }

    /// For each sample, the index into [`Self::times`] of its output time (an action boundary's
    /// two samples share one output; [`ForwardSolution::samples`] reads the same one).
    pub fn output_indices(&self) -> Vec<usize> {
        let mut k = 0;
        self.samples
            .iter()
            .map(|s| {
                while k + 1 < self.times.len() && self.times[k] < s.time - SAME_TIME_S {
                    k += 1;
                }
                k
            })
            .collect()
    }

    /// The DAE.
    pub fn system(&self) -> ForwardSystem<'_> {
        ForwardSystem {
            mechanism: &self.mechanism,
            legs: &self.legs,
            path: self.path,
            drive: self.drive.clone(),
            initial_leg_forces: self.initial_leg_forces,
        }
    }

    /// Solver options for `method` at `rtol`, with the experiment's ratio atol / rtol.
    pub fn options(&self, method: Method, rtol: f64) -> SolverOptions {
        SolverOptions {
            method,
            rtol,
            atol: rtol * self.solver.atol / self.solver.rtol,
            max_steps: Some(2_000_000),
            ..SolverOptions::default()
        }
    }

    /// Solve the DAE at the output times with `options`.
    ///
    /// # Errors
    /// The solver's failure.
    pub fn solve(&self, options: &SolverOptions) -> Result<ForwardSolution<'_>, NumericalError> {
        let system = self.system();
        let solution = dae::solve(&system, options, &self.times)?;
        Ok(ForwardSolution {
            system,
            samples: &self.samples,
            solution,
        })
    }

    /// Solve the DAE with the margins of `limits` as event functions
    /// ([`crate::safety::Monitored`]): the solver stops at the first crossing of a limit that
    /// ends the run, and records the first crossing of every other one
    /// ([`ForwardSolution::events`]). A solver failure does not discard the solution: it holds
    /// the states up to the failure, and [`ForwardSolution::failure`] says what failed.
    ///
    /// # Errors
    /// Only a failure before the integration (invalid options, a back-end not built in).
    pub fn solve_monitored(
        &self,
        options: &SolverOptions,
        limits: &SafetyLimits,
    ) -> Result<ForwardSolution<'_>, NumericalError> {
        self.solve_monitored_with_progress(options, limits, None)
    }

    /// [`ForwardProblem::solve_monitored`], calling `progress` with the simulated time (s) the
    /// integration has reached, at every step (see [`Monitored`]).
    ///
    /// # Errors
    /// As [`ForwardProblem::solve_monitored`].
    pub fn solve_monitored_with_progress(
        &self,
        options: &SolverOptions,
        limits: &SafetyLimits,
        progress: Option<&dyn Fn(f64)>,
    ) -> Result<ForwardSolution<'_>, NumericalError> {
        let system = self.system();
        let monitored = Monitored {
            system: &system,
            limits,
            progress,
        };
        let solution = dae::solve_until_failure(&monitored, options, &self.times)?;
        Ok(ForwardSolution {
            system,
            samples: &self.samples,
            solution,
        })
    }
}

/// The drive of the experiment's `forward.drive`, and its name.
/// The drive of `spec`, with the servo saturated at `max_force` (N).
fn drive(spec: &ResolvedDrive, max_force: f64) -> (Drive, &'static str) {
    match spec {
        ResolvedDrive::PrescribedLegs {
            baumgarte_rate_rad_s,
        } => (
            Drive::PrescribedLegs {
                baumgarte_rate: *baumgarte_rate_rad_s,
            },
            "prescribed-legs",
        ),
        ResolvedDrive::Servo {
            kp_n_per_m,
            kd_n_s_per_m,
        } => (
            Drive::Servo {
                kp: *kp_n_per_m,
                kd: *kd_n_s_per_m,
                max_force,
            },
            "servo",
        ),
        ResolvedDrive::LegForces { table, .. } => (Drive::LegForces(table.clone()), "leg-forces"),
    }
}

/// The sample times, strictly increasing: action boundaries appear once.
fn output_times(samples: &[Sample]) -> Vec<f64> {
    let mut times: Vec<f64> = samples.iter().map(|s| s.time).collect();
    times.dedup_by(|a, b| (*a - *b).abs() < SAME_TIME_S);
    times
}

/// A solved [`ForwardProblem`].
#[derive(Debug)]
pub struct ForwardSolution<'p> {
    system: ForwardSystem<'p>,
    samples: &'p [Sample],
    solution: DaeSolution,
}

impl ForwardSolution<'_> {
    /// The DAE that was solved.
    pub fn system(&self) -> &ForwardSystem<'_> {
        &self.system
    }

    /// The solver's statistics.
    pub fn stats(&self) -> &SolverStats {
        &self.solution.stats
    }

    /// The method that solved it.
    pub fn method(&self) -> Method {
        self.solution.method
    }

    /// The events (first crossings of the event functions), in time order; empty unless
    /// solved by [`ForwardProblem::solve_monitored`].
    pub fn events(&self) -> &[EventHit] {
        &self.solution.events
    }

    /// The solver failure that ended the integration early, if any (only from
    /// [`ForwardProblem::solve_monitored`]).
    pub fn failure(&self) -> Option<&SolverError> {
        self.solution.failure.as_ref()
    }

    /// Every output sample the solver reached, with its state `y` (all of them unless the
    /// integration stopped early at an event or a failure).
    ///
    /// The algebraic unknowns (accelerations, leg forces) of `y` are re-solved from the
    /// solver's differential state in the sample's own action
    /// ([`ForwardSystem::algebraic_in_action`]): diffsol's SDIRK interpolants are only ~3e-4
    /// accurate in algebraic components just after a restart, and at the end of an action the
    /// sample needs the left limit (the solver holds the right limit there).
    pub fn samples(&self) -> impl Iterator<Item = (Sample, Vec<f64>)> + '_ {
        let times = &self.solution.times;
        let reached = times.last().copied().unwrap_or(f64::NEG_INFINITY);
        let mut k = 0;
        let within = move |s: &&Sample| s.time <= reached + SAME_TIME_S;
        self.samples.iter().take_while(within).map(move |s| {
            while k + 1 < times.len() && times[k] < s.time - SAME_TIME_S {
                k += 1;
            }
            let y = self
                .system
                .algebraic_in_action(s.action, s.time, &self.solution.states[k]);
            (*s, y)
        })
    }
}
