//! Synthesis benchmarks: one feasibility solve of (39)-(45) at the paper's size (4 vertices), the
//! same with the independent check, and the whole design process from the setting to the JSON
//! string (polytope, solve, check, closed-loop spectra on the 121-point grid, serialisation); then
//! the performance objectives: one solve with every block, a min-gamma synthesis and a max-decay
//! bisection.
//!
//! Each is measured twice: wall time (criterion's default, group `synthesis`) and the benchmark
//! thread's CPU time from `/proc/thread-self/schedstat` (group `synthesis-cpu`, Linux only), which
//! other processes on a shared machine disturb much less. Everything runs on one thread.
//!
//!   cargo bench -p gimbal --bench synthesis -- --warm-up-time 1 --measurement-time 5

use criterion::measurement::{Measurement, ValueFormatter};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use gimbal::config::design::DesignSetup;
use gimbal::synthesis::scaling::Scaling;
use gimbal::synthesis::solve::{C2, LmiSetup, solve};
use gimbal::synthesis::spec::{Hinf, Mode, PoleRegion, Stability, SynthesisOptions};
use gimbal::synthesis::{design, plant_vertices, synthesize};
use std::hint::black_box;

/// The calling thread's CPU time on Linux, ns (the first field of `/proc/thread-self/schedstat`).
fn thread_cpu_ns() -> Option<u64> {
    std::fs::read_to_string("/proc/thread-self/schedstat").ok()?.split_whitespace().next()?.parse().ok()
}

/// Criterion measurement: CPU time of the benchmark thread.
struct ThreadCpu;

struct NsFormatter;

impl ValueFormatter for NsFormatter {
    fn scale_values(&self, ns: f64, values: &mut [f64]) -> &'static str {
        let (factor, unit) = if ns < 1e3 {
            (1.0, "ns (cpu)")
        } else if ns < 1e6 {
            (1e-3, "µs (cpu)")
        } else if ns < 1e9 {
            (1e-6, "ms (cpu)")
        } else {
            (1e-9, "s (cpu)")
        };
        values.iter_mut().for_each(|v| *v *= factor);
        unit
    }

    fn scale_throughputs(&self, _typical: f64, throughput: &Throughput, values: &mut [f64]) -> &'static str {
        if let Throughput::Elements(n) = throughput {
            values.iter_mut().for_each(|v| *v = *n as f64 * 1e9 / *v);
            "elem/s (cpu)"
        } else {
            "(cpu)"
        }
    }

    fn scale_for_machines(&self, _values: &mut [f64]) -> &'static str {
        "ns"
    }
}

impl Measurement for ThreadCpu {
    type Intermediate = u64;
    type Value = u64;

    fn start(&self) -> u64 {
        thread_cpu_ns().unwrap_or(0)
    }
    fn end(&self, start: u64) -> u64 {
        thread_cpu_ns().unwrap_or(0).saturating_sub(start)
    }
    fn add(&self, a: &u64, b: &u64) -> u64 {
        a + b
    }
    fn zero(&self) -> u64 {
        0
    }
    fn to_f64(&self, v: &u64) -> f64 {
        *v as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        &NsFormatter
    }
}

fn run<M: Measurement>(c: &mut Criterion<M>, group: &str) {
    let setup = DesignSetup::paper();
    let poly = setup.model().polytope(&setup.bounds).unwrap();
    let vertices = plant_vertices(&poly);
    let lmi = LmiSetup {
        vertices: &vertices,
        spec: &setup.spec,
        c2: C2::Fixed(setup.spec.c2),
        scheduling: setup.options.scheduling,
        gain_bound: None,
        stability: None,
        gains: None,
        max_margin: false,
        solver: setup.options.solver,
        scaling: None,
        pole_region: None,
        hinf: None,
    };
    let mut g = c.benchmark_group(group);
    g.bench_function("feasibility_solve_4_vertices", |b| {
        b.iter(|| black_box(solve(black_box(&lmi)).unwrap()))
    });
    g.bench_function("feasibility_solve_and_check_4_vertices", |b| {
        b.iter(|| black_box(synthesize(black_box(&vertices), &setup.spec, &setup.options).unwrap()))
    });
    g.bench_function("design_to_json", |b| {
        b.iter(|| black_box(design(black_box(&setup)).unwrap().to_json().unwrap()))
    });
    // The objectives of issue #10 at the paper's size: one solve with every block (FTB, decay
    // rate, disk, bounded real lemma with gamma minimised, gain bound) in torque-scaled
    // coordinates; then a whole min-gamma synthesis (two solves and checks) and a whole max-decay
    // bisection (docs/performance.md: targets 10 ms for one solve, 300 ms for a search).
    let objectives = SynthesisOptions {
        mode: Mode::MinGamma,
        gain_bound: Some(400.0),
        stability: Some(Stability { decay_rate: 5.0 }),
        pole_region: Some(PoleRegion { sample_rate_hz: Some(1000.0), ..PoleRegion::default() }),
        hinf: Some(Hinf::default()),
        ..SynthesisOptions::default()
    };
    let one = LmiSetup {
        gain_bound: objectives.gain_bound,
        stability: objectives.stability,
        pole_region: objectives.pole_region,
        hinf: objectives.hinf.clone(),
        scaling: objectives.scaling_bandwidth().map(|w0| Scaling::new(&vertices, w0)),
        ..lmi.clone()
    };
    g.bench_function("objective_solve_4_vertices", |b| b.iter(|| black_box(solve(black_box(&one)).unwrap())));
    g.bench_function("min_gamma_synthesis", |b| {
        b.iter(|| black_box(synthesize(black_box(&vertices), &setup.spec, &objectives).unwrap()))
    });
    let max_decay =
        SynthesisOptions { mode: Mode::MaxDecay, gain_bound: Some(400.0), ..SynthesisOptions::default() };
    g.bench_function("max_decay_bisection", |b| {
        b.iter(|| black_box(synthesize(black_box(&vertices), &setup.spec, &max_decay).unwrap()))
    });
    g.finish();
}

fn wall(c: &mut Criterion) {
    run(c, "synthesis");
}

fn cpu(c: &mut Criterion<ThreadCpu>) {
    if thread_cpu_ns().is_some() {
        run(c, "synthesis-cpu");
    }
}

criterion_group!(benches_wall, wall);
criterion_group! {
    name = benches_cpu;
    config = Criterion::default().with_measurement(ThreadCpu);
    targets = cpu
}
criterion_main!(benches_wall, benches_cpu);
