//! Every shipped experiment, study and fracture case loads, and every shipped fitted model and
//! robot is the one its experiment's `calibration:` section declares (the record names that
//! experiment, its base model and each declared parameter within its bounds). `.ci/run` checks
//! the bytes by regenerating them; this checks the bookkeeping on every `cargo test`.
use reductio::prelude::*;
use std::path::{Path, PathBuf};

/// The YAML files of `experiments/` (or of one of its folders), sorted.
fn yaml_files(folder: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join(folder);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{folder}: {e}"))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    files.sort();
    files
}

/// The shipped experiments: `experiments/*.yaml` (studies and fracture cases live in folders).
fn experiments() -> Vec<PathBuf> {
    yaml_files("experiments")
}

#[test]
fn every_shipped_experiment_loads() {
    let files = experiments();
    assert!(files.len() >= 20, "found {}", files.len());
    for f in &files {
        if let Err(e) = Experiment::load(f) {
            panic!("{}: {e}", f.display());
        }
    }
}

#[test]
fn every_calibrated_experiment_runs_on_the_model_its_calibration_wrote() {
    let mut calibrated = 0;
    for f in experiments() {
        let exp = Experiment::load(&f).expect("loads");
        let Some(cal) = &exp.calibration else {
            continue;
        };
        calibrated += 1;
        let name = f.display();
        assert!(
            reductio::files::same_file(&exp.model_file, &cal.writes),
            "{name}: model: is not calibration.writes"
        );
        if let Some(rc) = &cal.robot {
            assert!(
                reductio::files::same_file(&exp.robot_file, &rc.writes),
                "{name}: robot: is not calibration.writes_robot"
            );
            assert!(
                exp.robot.source.contains("fitted by `reductio calibrate"),
                "{name}: the robot file does not say it was fitted"
            );
        }
        let rec = exp
            .model
            .calibration
            .as_ref()
            .unwrap_or_else(|| panic!("{name}: the fitted model has no calibration record"));
        assert!(
            rec.experiment.starts_with(&format!("{} (", exp.name)),
            "{name}: the model was fitted by {}",
            rec.experiment
        );
        assert!(
            rec.reached,
            "{name}: the committed fit did not reach its tolerance"
        );
        assert_eq!(rec.parameters.len(), cal.parameters.len(), "{name}");
        for (fitted, declared) in rec.parameters.iter().zip(&cal.parameters) {
            assert_eq!(fitted.name, declared.name, "{name}");
            assert!(
                (declared.min..=declared.max).contains(&fitted.value),
                "{name}: {} = {} outside [{}, {}]",
                fitted.name,
                fitted.value,
                declared.min,
                declared.max
            );
        }
    }
    assert!(calibrated >= 7, "found {calibrated} calibrated experiments");
}

#[test]
fn every_shipped_study_and_fracture_case_loads() {
    let studies = yaml_files("experiments/studies");
    assert!(!studies.is_empty(), "no study in experiments/studies");
    for f in &studies {
        if let Err(e) = reductio::variability::study::load_study(f) {
            panic!("{}: {e}", f.display());
        }
    }
    let cases = yaml_files("experiments/planning");
    assert_eq!(cases.len(), 10, "the planning benchmark has ten cases");
    for f in &cases {
        if let Err(e) = reductio::planning::case::load_case(f) {
            panic!("{}: {e}", f.display());
        }
    }
}
