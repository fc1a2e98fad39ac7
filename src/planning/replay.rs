//! The replay check: every constraint of the case, re-evaluated on the results of a replayed
//! run (`reductio run` of the written experiment), independently of the planners' own cost.
//!
//! It reads only the replayed experiment (as loaded from its YAML) and its run results: poses,
//! leg lengths and forces, Jacobian condition, muscle tensions and their resultant at every
//! sample; the fragment clearance at each sampled pose; the speed and acceleration of the
//! fracture centre from the replayed path's own motion. A run that stopped (leg out of stroke,
//! singular pose) fails the constraint it names.

use super::case::FractureCase;
use super::plan::rotation_between;
use crate::config::experiment::Experiment;
use crate::error::{Error, NumericalError};
use crate::runner::SampleSeries;
use serde::Serialize;

/// One constraint on the replay.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConstraintOutcome {
    /// What is limited.
    pub name: String,
    /// The limit, in `unit`.
    pub limit: f64,
    /// The worst value along the replay, in `unit`.
    pub worst: f64,
    /// Unit of `limit` and `worst`.
    pub unit: &'static str,
    /// Whether it held at every sample.
    pub held: bool,
    /// First time (s) it failed, at a sample.
    pub first_violation_s: Option<f64>,
}

/// What the replay measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReplayReport {
    /// Peak muscle tension (N).
    pub peak_muscle_force_n: f64,
    /// Peak leg force magnitude (N).
    pub peak_rod_force_n: f64,
    /// Least fragment clearance (mm).
    pub min_clearance_mm: f64,
    /// Path length of the fracture centre plus ρ times the rotation angle (mm).
    pub path_length_mm: f64,
    /// Duration (s).
    pub duration_s: f64,
    /// Every constraint.
    pub constraints: Vec<ConstraintOutcome>,
    /// Why the run stopped early, if it did.
    pub run_error: Option<String>,
    /// Whether every constraint held and the run finished at the goal.
    pub all_held: bool,
}

struct Tracker {
    name: String,
    limit: f64,
    unit: &'static str,
    worst: f64,
    first: Option<f64>,
    upper: bool,
}

impl Tracker {
    fn new(name: impl Into<String>, limit: f64, unit: &'static str, upper: bool) -> Self {
        Tracker {
            name: name.into(),
            limit,
            unit,
            worst: if upper {
                f64::NEG_INFINITY
            } else {
                f64::INFINITY
            },
            first: None,
            upper,
        }
    }

    fn see(&mut self, time: f64, value: f64) {
        // A relative tolerance of 1e-9 for round-off in the written file.
        let tol = 1e-9 * self.limit.abs().max(1e-12);
        let bad = if self.upper {
            self.worst = self.worst.max(value);
            value.is_nan() || value > self.limit + tol
        } else {
            self.worst = self.worst.min(value);
            value.is_nan() || value < self.limit - tol
        };
        if bad && self.first.is_none() {
            self.first = Some(time);
        }
    }

    fn outcome(self, scale: f64) -> ConstraintOutcome {
        ConstraintOutcome {
            name: self.name,
            limit: self.limit * scale,
            worst: self.worst * scale,
            unit: self.unit,
            held: self.first.is_none() && self.worst.is_finite(),
            first_violation_s: self.first,
        }
    }
}

/// Check `results` of the replayed experiment `exp` against every constraint of `case`.
pub fn check_replay(
    case: &FractureCase,
    exp: &Experiment,
    results: &Result<SampleSeries, Error>,
) -> ReplayReport {
    let c = &case.constraints;
    let rho = case.planner.rotation_length_m_per_rad;
    let mut clearance = Tracker::new("fragment clearance", c.clearance_m, "mm", false);
    let mut stroke_lo = Tracker::new(
        "leg length >= stroke minimum",
        c.leg_length_m[0],
        "mm",
        false,
    );
    let mut stroke_hi = Tracker::new(
        "leg length <= stroke maximum",
        c.leg_length_m[1],
        "mm",
        true,
    );
    let mut leg_force = Tracker::new("leg force", c.max_leg_force_n, "N", true);
    let mut condition = Tracker::new("Jacobian condition", c.max_jacobian_condition, "", true);
    let mut muscle: Vec<Tracker> = case
        .model
        .muscles
        .iter()
        .zip(&c.max_muscle_force_n)
        .map(|(m, &lim)| Tracker::new(format!("{} force", m.name), lim, "N", true))
        .collect();
    let mut traction = Tracker::new("resultant traction", c.max_traction_n, "N", true);
    let mut speed = Tracker::new(
        "speed of the fracture centre",
        c.max_speed_m_s,
        "mm/s",
        true,
    );
    let mut ang_speed = Tracker::new("angular speed", c.max_speed_rad_s, "deg/s", true);
    let mut accel = Tracker::new(
        "acceleration of the fracture centre",
        c.max_accel_m_s2,
        "mm/s²",
        true,
    );
    let mut ang_accel = Tracker::new("angular acceleration", c.max_accel_rad_s2, "deg/s²", true);
    let mut goal = Tracker::new(
        "final pose at the goal (position + ρ·angle error)",
        1e-6,
        "mm",
        true,
    );

    let (mut peak_muscle, mut peak_rod, mut length) = (0.0f64, 0.0f64, 0.0);
    let run_error = results.as_ref().err().map(|e| e.to_string());
    if let Ok(r) = results {
        for (i, s) in r.samples.iter().enumerate() {
            let t = s.time;
            clearance.see(t, case.geometry.clearance(&s.pose));
            stroke_lo.see(t, s.leg_lengths.min());
            stroke_hi.see(t, s.leg_lengths.max());
            let (fl, _) = s.peak_leg();
            leg_force.see(t, fl);
            peak_rod = peak_rod.max(fl);
            condition.see(t, s.jacobian_condition);
            for (tr, &f) in muscle.iter_mut().zip(&s.muscle_forces) {
                tr.see(t, f);
                peak_muscle = peak_muscle.max(f);
            }
            traction.see(t, s.muscle_wrench.fixed_rows::<3>(0).norm());
            // The replayed path's own motion at the sample (pivot = A's origin).
            let m = exp.path.state(s.action, t);
            speed.see(t, m.twist.linear.norm());
            ang_speed.see(t, m.twist.angular.norm());
            accel.see(t, m.accel.linear.norm());
            ang_accel.see(t, m.accel.angular.norm());
            if i > 0 {
                let p = &r.samples[i - 1].pose;
                length += (s.pose.position - p.position).norm()
                    + rho * rotation_between(p, &s.pose).norm();
            }
        }
        if let Some(last) = r.samples.last() {
            let err = (last.pose.position - case.goal.position).norm()
                + rho * rotation_between(&last.pose, &case.goal).norm();
            goal.see(last.time, err);
        }
    }
    // A stopped run fails the constraint that stopped it.
    if let Err(e) = results {
        match e {
            Error::Numerical(NumericalError::LegOutOfStroke { time, .. }) => {
                stroke_lo.see(*time, f64::NEG_INFINITY);
                stroke_hi.see(*time, f64::INFINITY);
            }
            Error::Numerical(NumericalError::SingularJacobian { time, .. }) => {
                condition.see(*time, f64::INFINITY)
            }
            _ => {}
        }
    }
    let mut constraints = vec![
        clearance.outcome(1e3),
        stroke_lo.outcome(1e3),
        stroke_hi.outcome(1e3),
        leg_force.outcome(1.0),
        condition.outcome(1.0),
    ];
    constraints.extend(muscle.into_iter().map(|m| m.outcome(1.0)));
    constraints.extend([
        traction.outcome(1.0),
        speed.outcome(1e3),
        ang_speed.outcome(1f64.to_degrees()),
        accel.outcome(1e3),
        ang_accel.outcome(1f64.to_degrees()),
        goal.outcome(1e3),
    ]);
    let all_held = run_error.is_none() && constraints.iter().all(|c| c.held);
    let min_clearance_mm = constraints[0].worst;
    ReplayReport {
        peak_muscle_force_n: peak_muscle,
        peak_rod_force_n: peak_rod,
        min_clearance_mm,
        path_length_mm: length * 1e3,
        duration_s: exp.path.duration(),
        constraints,
        run_error,
        all_held,
    }
}
