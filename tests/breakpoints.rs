//! Breakpoints that are not exact in binary (issue 10, item 1): ramp times such as 0.1 s put a
//! ramp end at `t_k + t_b`, which rounds; the restarted solver must meet the new piece's
//! acceleration there, on every back-end and drive, and output times within round-off of a
//! breakpoint must not trip a back-end. Before the fix, BDF failed at t = 4.199999999999999 s
//! with a ramp of 0.1 s, and IDA with `IDA_ILL_INPUT` on an output 4e-16 s after a breakpoint.

use reductio::config::experiment::{load_experiment, Experiment, ResolvedDrive};
use reductio::dae::{Method, SolverOptions};
use reductio::path::{PlannedPath, Profile};
use reductio::runner::run_forward;
use std::path::Path;

fn experiment(name: &str) -> Experiment {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("experiments")
        .join(name);
    load_experiment(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// The first `actions` actions of `exp`, at most 5 mm each (keeps the test short), with
/// trapezoidal ramps of `ramp` s and the speeds scaled by `speed_factor`.
fn with_ramps(exp: &Experiment, actions: usize, ramp: f64, speed_factor: f64) -> Experiment {
    let mut exp = exp.clone();
    let mut list = exp.path.actions[..actions].to_vec();
    for a in &mut list {
        a.profile = Profile::Trapezoidal { accel_time_s: ramp };
        a.speed *= speed_factor;
        a.amount = a.amount.min(5e-3);
    }
    exp.path = PlannedPath::new(exp.path.start, exp.path.pivot, list);
    exp.checkpoints.clear();
    exp.checks.clear();
    exp
}

const RAMPS: [f64; 6] = [0.1, 0.2, 0.3, 0.02, 0.005, 1.0 / 3.0];

#[test]
fn ramp_ends_are_pieces_of_their_own() {
    let exp = with_ramps(&experiment("forward-prescribed.yaml"), 2, 0.1, 1.0);
    let path = &exp.path;
    for (i, piece) in path.pieces().iter().enumerate() {
        // The breakpoint is the piece's start, the very float that selects it.
        assert_eq!(path.piece_at(piece.start), i);
        assert!(path.breakpoints().contains(&piece.start));
        // One ulp before its start, a piece still gives its own acceleration.
        let before = piece.start - piece.start.abs().max(1.0) * f64::EPSILON;
        let mid = 0.5 * (piece.start + piece.end);
        let a_own = path.state_in_piece(i, before).accel.linear;
        let a_mid = path.state_in_piece(i, mid).accel.linear;
        assert!((a_own - a_mid).norm() < 1e-12, "piece {i}");
    }
    // Two trapezoids of three pieces each; 0.1 s is not exact in binary, so the second
    // action's first ramp ends an ulp away from 1.1 s + 0.1 s, where the old code took the
    // previous piece.
    assert_eq!(path.pieces().len(), 6);
    assert_ne!(path.pieces()[4].start, 1.2);
}

#[test]
fn non_binary_ramp_times_run_on_every_back_end_and_drive() {
    let prescribed = experiment("forward-prescribed.yaml");
    let servo = experiment("forward-servo.yaml");
    let mut runs = 0;
    for method in Method::ALL.into_iter().filter(|m| m.is_available()) {
        for &ramp in &RAMPS {
            // The Table 1 path's first two actions, and a 10x faster one whose 0.5 s ramps
            // become triangles (the action is too short to reach its speed).
            for (base, speed_factor, ramp) in [
                (&prescribed, 1.0, ramp),
                (&servo, 1.0, ramp),
                (&prescribed, 10.0, 0.5 + ramp),
            ] {
                let mut exp = with_ramps(base, 2, ramp, speed_factor);
                let f = exp.forward.as_mut().expect("forward settings");
                f.solver = SolverOptions {
                    method,
                    rtol: 1e-6,
                    atol: 1e-8,
                    ..Default::default()
                };
                let prescribed_drive = matches!(f.drive, ResolvedDrive::PrescribedLegs { .. });
                let what = format!("{method}, ramp {ramp} s, speed x{speed_factor}");
                let r = run_forward(&exp).unwrap_or_else(|e| panic!("{what}: {e}"));
                let report = r.forward.expect("forward report");
                if prescribed_drive {
                    // The legs follow the path and the forces agree with inverse dynamics.
                    assert!(
                        report.max_leg_length_error_mm < 1e-3,
                        "{what}: {} mm",
                        report.max_leg_length_error_mm
                    );
                    assert!(
                        report.inverse_consistency_rel < 1e-3,
                        "{what}: {:e}",
                        report.inverse_consistency_rel
                    );
                }
                // No step budget was spent fighting a breakpoint.
                let duration = exp.path.duration();
                assert!(
                    (report.stats.steps as f64) < 2000.0 * duration,
                    "{what}: {} steps over {duration} s",
                    report.stats.steps
                );
                runs += 1;
            }
        }
    }
    assert!(runs >= 3 * RAMPS.len() * 3);
}
