//! The cost of design-space exploration and verification.
//!
//! * `sweep/c2-100`: the 100-point c2 sweep of `examples/sweep-c2.toml` (synthesis, certificate,
//!   frozen-vertex figures; without the closed-loop experiments), all cores;
//! * `verify/mc-20runs`: 20 Monte-Carlo runs of the paper-setting design on the nonlinear plant,
//!   13 s at dt = 1e-4 each, all cores; a 1,000-run verification costs 50 times this (the runs are
//!   independent and equal in cost), plus the grid check (`verify/grid-41x41`);
//! * `mc-lanes/one-at-a-time` and `mc-lanes/lanes`: the same 4 runs on one thread, each alone
//!   (`Prepared::run`) and stepped together in lockstep lanes (`Prepared::run_batch`, what
//!   `gimbal verify` does): the ratio of the two is the lanes' gain.
//!
//! `cargo bench -p gimbal --bench verify -- --warm-up-time 1 --measurement-time 10`; figures in
//! docs/performance.md.

use criterion::{Criterion, criterion_group, criterion_main};
use gimbal::config::design::DesignSetup;
use gimbal::config::sweep::load_sweep;
use gimbal::shard::{Shard, par_map_indexed};
use gimbal::sweep::run_sweep;
use gimbal::synthesis::FtbDesign;
use gimbal::verify::grid::{GridSettings, check_point, grid_points};
use gimbal::verify::monte_carlo::LANES;
use gimbal::verify::{McSettings, Prepared};
use std::hint::black_box;
use std::path::Path;

fn benches(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/sweep-c2.toml");
    let mut sweep = load_sweep(&root).expect("examples/sweep-c2.toml");
    sweep.figures.experiments = false;
    let out = std::env::temp_dir().join(format!("gimbal-bench-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&out).unwrap();
    let mut g = c.benchmark_group("sweep");
    g.sample_size(10);
    g.bench_function("c2-100", |b| {
        b.iter(|| black_box(run_sweep(&sweep, Shard::WHOLE, &out, None).unwrap()))
    });
    g.finish();
    let _ = std::fs::remove_dir_all(&out);

    let design = gimbal::synthesis::design(&DesignSetup::paper()).unwrap();
    let target = FtbDesign::from_design(&design).unwrap();
    let prepared = Prepared::new(&target, &McSettings::default()).unwrap();
    let runs: Vec<usize> = (0..20).collect();
    let mut g = c.benchmark_group("verify");
    g.sample_size(10);
    g.bench_function("mc-20runs", |b| {
        b.iter(|| {
            let batches: Vec<Vec<usize>> = runs.chunks(LANES).map(|c| c.to_vec()).collect();
            let idx: Vec<usize> = (0..batches.len()).collect();
            black_box(par_map_indexed(&idx, None, |k| prepared.run_batch(&batches[k])))
        })
    });
    let pts = grid_points(&target, &GridSettings::default());
    let idx: Vec<usize> = (0..pts.len()).collect();
    g.bench_function("grid-41x41", |b| {
        b.iter(|| {
            black_box(par_map_indexed(&idx, None, |k| check_point(&target, &pts[k]).unwrap().lmi_margin))
        })
    });
    g.finish();

    let four: Vec<usize> = (0..LANES).collect();
    let mut g = c.benchmark_group("mc-lanes");
    g.sample_size(10);
    g.bench_function("one-at-a-time", |b| {
        b.iter(|| black_box(four.iter().map(|&k| prepared.run(k).unwrap().max_xrx).sum::<f64>()))
    });
    g.bench_function("lanes", |b| {
        b.iter(|| black_box(prepared.run_batch(&four).into_iter().map(|r| r.unwrap().max_xrx).sum::<f64>()))
    });
    g.finish();
}

criterion_group!(verify, benches);
criterion_main!(verify);
