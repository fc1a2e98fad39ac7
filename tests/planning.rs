//! Reduction-path planning: case errors, a planned path replayed (inverse and forward), and the
//! replay catching a constraint the planner was made to break.

use reductio::config::experiment::load_experiment;
use reductio::planning::baseline::{baseline_path, plan_baseline_sampled};
use reductio::planning::case::load_case;
use reductio::planning::plan::{experiment_yaml, ReplayAnalysis};
use reductio::planning::replay::check_replay;
use reductio::planning::{plan_case, PlannerKind};
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A case file in `dir` with the given displacement, fracture, goal and extra sections.
fn write_case(
    dir: &Path,
    name: &str,
    displacement: &str,
    fracture: &str,
    goal_gap_mm: f64,
    extra: &str,
) -> PathBuf {
    let r = root();
    let text = format!(
        "name: {name}\n\
         robot: {}\n\
         model: {}\n\
         gravity_m_s2: [0, 0, -9.81]\n\
         displacement: {displacement}\n\
         fragments:\n  shaft_radius_mm: 13.5\n  end_length_mm: 60\n  fracture: {fracture}\n\
         goal: {{gap_mm: {goal_gap_mm}}}\n{extra}",
        r.join("models/hexapod-default.yaml").display(),
        r.join("models/femur-lower-middle-8b-calibrated.yaml")
            .display(),
    );
    let path = dir.join(format!("{name}.yaml"));
    std::fs::write(&path, text).expect("write case");
    path
}

const OBLIQUE: &str = "{oblique: {angle_deg: 60, direction_deg: 0}}";
const SLID: &str =
    "{shortening_mm: 10, translation_mm: 12, translation_direction_deg: 180, rotation_deg: 10}";

#[test]
fn start_in_collision_is_located() {
    let dir = tempfile::tempdir().expect("tmp");
    // Transverse ends overlapping 10 mm with only 5 mm of translation: the shafts interpenetrate.
    let p = write_case(
        dir.path(),
        "c",
        "{shortening_mm: 10, translation_mm: 5}",
        "transverse",
        2.0,
        "",
    );
    let e = load_case(&p).expect_err("must refuse");
    assert_eq!(e.field, "displacement");
    assert_eq!(e.location.as_ref().map(|l| l.line), Some(5));
    assert!(e.message.contains("already in collision"), "{}", e.message);
}

#[test]
fn contradictory_limits_are_located() {
    let dir = tempfile::tempdir().expect("tmp");
    // A 3 mm clearance cannot hold at a goal whose ends are only 2 mm apart.
    let p = write_case(
        dir.path(),
        "c",
        SLID,
        OBLIQUE,
        2.0,
        "constraints:\n  clearance_mm: 3\n",
    );
    let e = load_case(&p).expect_err("must refuse");
    assert_eq!(e.field, "constraints.clearance_mm");
    assert_eq!(e.location.as_ref().map(|l| l.line), Some(12));
    assert!(e.message.contains("contradictory"), "{}", e.message);
}

#[test]
fn unreachable_goal_exits_2_with_file_and_line() {
    let dir = tempfile::tempdir().expect("tmp");
    // 150 mm of distraction takes the legs past their 310 mm stroke.
    let p = write_case(dir.path(), "c", SLID, OBLIQUE, 150.0, "");
    let out = dir.path().join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_reductio"))
        .args([
            "plan",
            p.to_str().expect("utf8"),
            "--out",
            out.to_str().expect("utf8"),
        ])
        .output()
        .expect("run");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains(&format!("{}:10:", p.display())), "{stderr}");
    assert!(
        stderr.contains("unreachable goal") && stderr.contains("stroke"),
        "{stderr}"
    );
    assert!(!out.exists(), "no output for bad input");
}

#[test]
fn baseline_is_planned_and_replayed_inverse_and_forward() {
    let dir = tempfile::tempdir().expect("tmp");
    let p = write_case(
        dir.path(),
        "slid",
        SLID,
        OBLIQUE,
        3.0,
        "constraints: {max_traction_n: 1000}\n",
    );
    let case = load_case(&p).expect("case");
    let out = dir.path().join("out");
    let report = plan_case(&case, &[PlannerKind::Baseline], &out, |_, _, _| {}).expect("plan");
    let b = &report.planners[0];
    let replay = b.replay.as_ref().expect("replayed");
    assert!(replay.all_held, "{:?}", replay.constraints);
    // The least stretch that clears: never below the 1 mm clearance on the replay's dense
    // samples, and near it (the planner's Lipschitz bound between its 1 mm samples costs at
    // most about r_max x 1 mm / ρ / 2 of slack).
    assert!(
        replay.min_clearance_mm >= 1.0 - 1e-9 && replay.min_clearance_mm < 2.0,
        "{}",
        replay.min_clearance_mm
    );
    for f in [
        "comparison.md",
        "plan.json",
        "forces-along-path.png",
        "clearance-along-path.png",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    // The forward replay: prescribed legs reproduce the inverse-dynamics leg forces.
    let inv = load_experiment(&b.experiments[0]).expect("inverse experiment");
    let fwd = load_experiment(&b.experiments[1]).expect("forward experiment");
    let ri = reductio::runner::run_inverse(&inv, |_, _| {}).expect("inverse run");
    let rf = reductio::runner::run_forward(&fwd).expect("forward run");
    assert_eq!(ri.samples.len(), rf.samples.len());
    let scale = ri
        .samples
        .iter()
        .map(|s| s.peak_leg().0)
        .fold(0.0, f64::max);
    let worst = ri
        .samples
        .iter()
        .zip(&rf.samples)
        .map(|(a, b)| (a.leg_forces - b.leg_forces).amax())
        .fold(0.0, f64::max);
    assert!(
        worst < 1e-4 * scale,
        "forward vs inverse {worst} N of {scale} N"
    );
    let forward_check = check_replay(&case, &fwd, &Ok(rf));
    assert!(forward_check.all_held, "{:?}", forward_check.constraints);
}

#[test]
fn replay_catches_a_planner_that_breaks_a_constraint() {
    let dir = tempfile::tempdir().expect("tmp");
    let p = write_case(dir.path(), "slid", SLID, OBLIQUE, 3.0, "");
    let case = load_case(&p).expect("case");
    // A planner made to fail on purpose: the clinical sequence with no stretch beyond the
    // goal's gap turns the oblique ends into each other.
    let broken = baseline_path(&case, 0.0);
    let yaml = experiment_yaml(
        "broken",
        "no stretch",
        &root()
            .join("models/hexapod-default.yaml")
            .display()
            .to_string(),
        &root()
            .join("models/femur-lower-middle-8b-calibrated.yaml")
            .display()
            .to_string(),
        case.gravity_m_s2,
        &broken,
        &case.constraints,
        ReplayAnalysis::Inverse,
    );
    let file = dir.path().join("broken.yaml");
    std::fs::write(&file, yaml).expect("write");
    let exp = load_experiment(&file).expect("experiment");
    let results = reductio::runner::run_inverse(&exp, |_, _| {});
    let report = check_replay(&case, &exp, &results);
    assert!(!report.all_held);
    let clearance = &report.constraints[0];
    assert_eq!(clearance.name, "fragment clearance");
    assert!(!clearance.held && clearance.worst == 0.0, "{clearance:?}");
    // The first violation is reported at a sample where the ends really are closer than the
    // declared clearance.
    let t = clearance.first_violation_s.expect("a time");
    let r = results.as_ref().expect("run");
    let s = r.samples.iter().find(|s| s.time == t).expect("sample");
    assert!(case.geometry.clearance(&s.pose) < case.constraints.clearance_m);
    assert!(t > 0.0 && t <= exp.path.duration());
}

#[test]
fn optimiser_without_muscles_finds_the_straight_geodesic() {
    use reductio::planning::optimize::plan_optimized;
    use reductio::planning::plan::rotation_between;
    let dir = tempfile::tempdir().expect("tmp");
    // Side by side 30 mm apart (3 mm clear); the goal 25 mm distracted, so the straight path
    // keeps the 1 mm clearance with room for the planner's Lipschitz margin between samples; objective: path length only (a duration weight would
    // reward merging a via pose into an end, which removes a stop). (With a rotation as
    // well the baseline has two corners, 12 parameters, and 3000 Nelder-Mead iterations got
    // within 1.8% of the geodesic length only: not asserted here.)
    let p = write_case(
        dir.path(),
        "free",
        "{translation_mm: 30}",
        "transverse",
        25.0,
        "constraints: {max_traction_n: 5000}\nobjectives: {path_length_per_mm: 1}\nplanner: {max_iterations: 3000}\n",
    );
    let mut case = load_case(&p).expect("case");
    case.model.muscles.clear();
    case.constraints.max_muscle_force_n.clear();
    let (initial, _) = reductio::planning::baseline::plan_baseline(&case).expect("baseline");
    let (plan, _) = plan_optimized(&case, &initial).expect("optimised");
    let (s, g) = (case.start, case.goal);
    let rho = case.planner.rotation_length_m_per_rad;
    let geodesic = (g.position - s.position).norm() + rho * rotation_between(&s, &g).norm();
    let length = plan.length(rho);
    assert!(
        (length - geodesic).abs() < 2e-3 * geodesic,
        "length {length} vs geodesic {geodesic}"
    );
    // Every via pose on the straight line of the fracture centre (the baseline's corner was
    // 19 mm off it; Nelder-Mead's slow convergence across this flat valley, where an offset e
    // costs only about e²/ℓ of length, left 0.3 mm in 3000 iterations, hence 1 mm here), the
    // rotation monotone about one axis (its angles add up to the start-to-goal angle).
    let dir_line = (g.position - s.position).normalize();
    for w in &plan.waypoints {
        let r = w.position - s.position;
        let off = (r - dir_line * r.dot(&dir_line)).norm();
        assert!(off < 1e-3, "via pose {off} m off the line");
    }
    let angles: f64 = plan
        .waypoints
        .windows(2)
        .map(|w| rotation_between(&w[0], &w[1]).norm())
        .sum();
    assert!(
        (angles - rotation_between(&s, &g).norm()).abs() < 0.05f64.to_radians(),
        "{angles}"
    );
    // The baseline's corner path was longer: the optimiser moved.
    assert!(initial.length(rho) > geodesic * 1.1);
    // Every sample holds the planning margin and every segment the limit: no excess left.
    let e = reductio::planning::evaluate::PoseEvaluator::new(&case).evaluate_path(&plan);
    assert_eq!(e.excess, 0.0);
    assert!(e.min_clearance >= case.constraints.clearance_m);
}

#[test]
fn the_planning_margin_is_declared_and_spares_the_ends() {
    let dir = tempfile::tempdir().expect("tmp");
    // Default: 0.3 mm above the declared 1 mm.
    let p = write_case(dir.path(), "m", SLID, OBLIQUE, 3.0, "");
    let case = load_case(&p).expect("case");
    assert!((case.planning_clearance() - 1.3e-3).abs() < 1e-15);
    // A margin the goal cannot hold is no contradiction: the 60 deg oblique planes 3 mm apart
    // along the axis are 1.5 mm apart, below the 2 mm planning clearance, and the start and
    // the goal are held to the declared limit only. The baseline holds the margin between them.
    let p = write_case(
        dir.path(),
        "wide",
        SLID,
        OBLIQUE,
        3.0,
        "planner: {clearance_margin_mm: 1}\n",
    );
    let case = load_case(&p).expect("case");
    assert!((case.planning_clearance() - 2e-3).abs() < 1e-15);
    let goal = case.geometry.clearance(&case.goal);
    assert!((goal - 1.5e-3).abs() < 1e-6, "{goal}");
    let (declared, d0) = plan_baseline_sampled(&case, case.constraints.clearance_m).expect("plan");
    let (held, d1) = plan_baseline_sampled(&case, case.planning_clearance()).expect("plan");
    assert!(d1 > d0, "the margin stretches more: {d1} vs {d0}");
    let s = &case.planner;
    for (plan, least) in [(&declared, 1e-3), (&held, 2e-3)] {
        let poses = plan.sample_poses(s.sample_step_m, s.rotation_length_m_per_rad);
        for p in &poses[1..poses.len() - 1] {
            assert!(case.geometry.clearance(p) >= least);
        }
    }
    // A negative margin is refused with its field and line.
    let p = write_case(
        dir.path(),
        "neg",
        SLID,
        OBLIQUE,
        3.0,
        "planner: {clearance_margin_mm: -0.1}\n",
    );
    let e = load_case(&p).expect_err("must refuse");
    assert_eq!(e.field, "planner.clearance_margin_mm");
    assert_eq!(e.location.as_ref().map(|l| l.line), Some(11));
}

#[test]
fn benchmark_refuses_two_cases_of_one_name_before_writing() {
    let dir = tempfile::tempdir().expect("tmp");
    let a = write_case(dir.path(), "same", SLID, OBLIQUE, 3.0, "");
    let sub = dir.path().join("sub");
    std::fs::create_dir(&sub).expect("mkdir");
    let b = write_case(&sub, "same", SLID, OBLIQUE, 3.0, "");
    let out = dir.path().join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_reductio"))
        .args(["plan", "--planner", "baseline", "--out"])
        .arg(&out)
        .args([&a, &b])
        .output()
        .expect("run");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains(&b.display().to_string()) && stderr.contains("must differ"),
        "{stderr}"
    );
    assert!(!out.exists(), "nothing written");
}
