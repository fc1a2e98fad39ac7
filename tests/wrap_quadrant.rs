//! The quadrant of a wrap cylinder against OpenSim 4.6. Of the Rajagopal 2016 muscles that cross
//! the fracture only bfsh_r wraps over a cylinder with a quadrant (`BF_at_gastroc_r`, `+y`, on the
//! tibia), and it touches the path at none of the 55 poses of `../shared/data/rajagopal2016/`
//! (knee extended). With the knee flexed it does, from about 73 deg at the neutral pose:
//! `tests/data/bfsh-quadrant/` holds bfsh_r imported at knee 74 and 90 deg and OpenSim's own
//! length at 156 single-axis poses of the fractured model (made by `reductio export-osim` and
//! `models/tools/opensim_quadrant_reference.py`; README in that folder). At knee 74 deg the path
//! wraps at 52 of the 78 poses and not at 26, so both sides of the quadrant's decisions are
//! tested; the wrap flag must agree with OpenSim's path (2 points straight, 4 wrapped).

use std::path::Path;

use nalgebra::Vector3;
use reductio::config::model::load_model;
use reductio::mechanics::pose::{Pose, Twist};

#[test]
fn bfsh_quadrant_wrap_matches_opensim_at_a_flexed_knee() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bfsh-quadrant");
    let paths: Vec<_> = [74, 90]
        .iter()
        .map(|k| {
            let m = load_model(&dir.join(format!("bfsh-knee{k}.yaml"))).unwrap();
            (*k, m.muscles[0].path())
        })
        .collect();
    let mut reader = csv::Reader::from_path(dir.join("opensim-lengths.csv")).unwrap();
    let (mut worst, mut rows, mut wrapped, mut straight) = (0.0f64, 0, 0, 0);
    for row in reader.records() {
        let row = row.unwrap();
        let v = |i: usize| -> f64 { row[i].parse().unwrap() };
        let knee = v(0) as i32;
        let path = &paths.iter().find(|(k, _)| *k == knee).unwrap().1;
        let pose = Pose::from_fixed_xyz(
            Vector3::new(v(1), v(2), v(3)) * 1e-3,
            [v(4), v(5), v(6)].map(f64::to_radians),
        );
        let s = path.evaluate(&pose, &Twist::zero()).unwrap();
        let opensim_wraps = row[8].trim() == "4";
        assert_eq!(s.wrapped, opensim_wraps, "knee {knee}, pose {:?}", &row);
        if opensim_wraps {
            wrapped += 1;
        } else {
            straight += 1;
        }
        worst = worst.max((s.length * 1e3 - v(7)).abs());
        rows += 1;
    }
    println!("{rows} poses ({wrapped} wrapped, {straight} straight): worst |reductio - OpenSim| = {worst:.2e} mm");
    assert_eq!(rows, 156);
    assert!(wrapped > 0 && straight > 0);
    assert!(worst < 1e-3, "{worst} mm");
}
