//! Inverse dynamics of one pose for the 8-muscle model (target: <= 1 µs, release build; also
//! into a reused workspace, aim 0.5 µs), the
//! same pose with the 13-muscle Rajagopal 2016 model (10 muscles over wrap cylinders; target
//! <= 2 µs), and a whole `paper-table1` run without writing files.

use criterion::{criterion_group, criterion_main, Criterion};
use reductio::config::experiment::load_experiment;
use reductio::runner;
use std::hint::black_box;
use std::path::Path;

fn benches(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/paper-table1.yaml");
    let exp = match load_experiment(&path) {
        Ok(e) => e,
        Err(e) => panic!("cannot load the benchmark experiment: {e}"),
    };
    let mech = runner::mechanism(&exp);
    let state = exp.path.state(0, 3.0);
    c.bench_function("inverse_dynamics_one_pose_8_muscles", |b| {
        b.iter(|| {
            mech.inverse_dynamics(
                3.0,
                black_box(&state.pose),
                black_box(&state.twist),
                black_box(&state.accel),
                &[],
            )
        })
    });
    // The same pose into a workspace kept across poses: no allocation per pose.
    let mut workspace = reductio::mechanics::inverse::InverseDynamics::workspace(&mech);
    c.bench_function("inverse_dynamics_one_pose_8_muscles_workspace", |b| {
        b.iter(|| {
            mech.inverse_dynamics_into(
                3.0,
                black_box(&state.pose),
                black_box(&state.twist),
                black_box(&state.accel),
                &[],
                &mut workspace,
            )
        })
    });
    let mut wrapped = exp.clone();
    let model =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("models/femur-lower-middle-rajagopal.yaml");
    wrapped.model = match reductio::config::model::load_model(&model) {
        Ok(m) => m,
        Err(e) => panic!("cannot load the wrapped model: {e}"),
    };
    let wrapped_mech = runner::mechanism(&wrapped);
    c.bench_function(
        "inverse_dynamics_one_pose_13_muscles_rajagopal_wrapping",
        |b| {
            b.iter(|| {
                wrapped_mech.inverse_dynamics(
                    3.0,
                    black_box(&state.pose),
                    black_box(&state.twist),
                    black_box(&state.accel),
                    &[],
                )
            })
        },
    );
    c.bench_function("leg_kinematics_and_jacobian", |b| {
        b.iter(|| {
            exp.robot
                .stewart()
                .map(|p| p.geometry.kinematics(black_box(&state.pose)))
        })
    });
    c.bench_function("paper_table1_inverse_run_100hz", |b| {
        b.iter(|| runner::run_inverse(black_box(&exp), |_, _| {}))
    });
}

// Criterion's HTML plots need a system font, which a fresh machine lacks: numbers only.
criterion_group! {
    name = group;
    config = Criterion::default().without_plots();
    targets = benches
}
criterion_main!(group);
