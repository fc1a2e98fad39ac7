//! The assembled forward DAE: one residual and one (exact, dual-number) Jacobian evaluation,
//! and one forward solve of the Table 1 path per back-end at rtol 1e-6.

use criterion::{criterion_group, criterion_main, Criterion};
use reductio::config::experiment::load_experiment;
use reductio::dae::{self, DaeProblem, Method};
use reductio::forward::ForwardProblem;
use std::hint::black_box;
use std::path::Path;

fn benches(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/forward-prescribed.yaml");
    let exp = match load_experiment(&path) {
        Ok(e) => e,
        Err(e) => panic!("cannot load the benchmark experiment: {e}"),
    };
    let prepared = match ForwardProblem::from_experiment(&exp) {
        Ok(p) => p,
        Err(e) => panic!("cannot build the forward DAE: {e}"),
    };
    let system = prepared.system();
    let y0 = system.initial_state();
    let n = system.size();
    let mut f = vec![0.0; n];
    let mut jac = nalgebra::DMatrix::zeros(n, n);
    c.bench_function("dae_residual_8_muscles", |b| {
        b.iter(|| system.rhs(black_box(1.0), black_box(&y0), &mut f))
    });
    c.bench_function("dae_jacobian_8_muscles", |b| {
        b.iter(|| system.jacobian(black_box(1.0), black_box(&y0), &mut jac))
    });
    let mut group = c.benchmark_group("forward_solve_table1_rtol1e-6");
    group.sample_size(10);
    for method in Method::ALL.into_iter().filter(|m| m.is_available()) {
        let options = prepared.options(method, 1e-6);
        group.bench_function(method.name(), |b| {
            b.iter(|| dae::solve(&system, black_box(&options), &prepared.times))
        });
    }
    group.finish();
}

// Criterion's HTML plots need a system font, which a fresh machine lacks: numbers only.
criterion_group! {
    name = group;
    config = Criterion::default().without_plots();
    targets = benches
}
criterion_main!(group);
