//! The plant's cost: one full-model RK4 step with every effect on, a 13 s open-loop run, and the
//! closed loop against the open loop on the same plant and base motion (`loop/*`: the paper's
//! yaw experiment, 130,000 RK4 steps, every effect on, with and without the certificate's
//! metering).
//!
//! `cargo bench -p gimbal --bench plant -- --warm-up-time 1 --measurement-time 3`; the figures
//! are recorded in docs/performance.md. Throughput is reported in steps per second.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use gimbal::control::{Channel, Pi, ScheduledStateFeedback, Scheduling};
use gimbal::model::{Effects, Gimbal, GimbalParams, JointState};
use gimbal::sim::{
    BaseMotion, Scenario, Signal, Sine, Timing, TorqueProfile, paper_experiment, rk4_step, run_experiment,
    simulate,
};
use std::hint::black_box;

fn sine(amplitude: f64, frequency_hz: f64, phase: f64) -> Sine {
    Sine { amplitude, frequency_hz, phase }
}

/// The paper's base motion (p = q = r = 3 sin(6 pi t) deg/s), torques on both axes, all effects.
fn scenario(duration: f64) -> Scenario {
    let a = 3f64.to_radians();
    Scenario {
        name: "bench".into(),
        timing: Timing::new(duration, 1e-4, 10).unwrap(),
        gimbal: Gimbal::new(GimbalParams::paper(), Effects::all()),
        initial: JointState::new(0.0, 20f64.to_radians(), 0.0, 0.0),
        base: BaseMotion {
            p: Signal::sines(vec![sine(a, 3.0, 0.0)]),
            q: Signal::sines(vec![sine(a, 3.0, 0.0)]),
            r: Signal::sines(vec![sine(a, 3.0, 0.0)]),
        },
        torque: TorqueProfile {
            elevation: Signal { constant: 0.0, sines: vec![sine(0.5, 1.0, 0.0)] },
            azimuth: Signal::constant(0.3),
        },
    }
}

fn plant(c: &mut Criterion) {
    let s = scenario(13.0);
    let dt = s.timing.dt();
    let mut group = c.benchmark_group("plant");
    group.throughput(Throughput::Elements(1));

    // One full-model RK4 step: four evaluations of the model with every effect on, inputs given.
    let (t, x) = (0.37, JointState::new(0.2, 0.4, 0.3, -0.2));
    let (u0, u1, u2) = (s.inputs_at(t), s.inputs_at(t + 0.5 * dt), s.inputs_at(t + dt));
    group.bench_function("rk4_step", |b| {
        b.iter(|| rk4_step(&s.gimbal, black_box(&x), black_box(dt), &u0, &u1, &u2))
    });

    // The 13 s run of the paper's evaluation window, in memory, a row every 10 steps: the stepping
    // loop with input evaluation, range guard and recording.
    group.throughput(Throughput::Elements(s.timing.steps()));
    group.sample_size(20);
    group.bench_function("simulate_13s_dt1e-4", |b| b.iter(|| simulate(black_box(&s)).unwrap()));
    group.finish();
}

/// The ratio the speed target is about: closed-loop CPU per RK4 step over the open loop's, on the
/// paper's yaw experiment (every effect on, the paper's base motion).
fn closed_vs_open(c: &mut Criterion) {
    // Kept on the 1e-4 s grid (130,000 steps) the figures in docs/performance.md were taken on;
    // the built-in experiments step at 2e-4 s now. Steps per second do not depend on it.
    let mut exp = paper_experiment(Channel::Yaw);
    exp.scenario.timing = Timing::new(13.0, 1e-4, 10).unwrap();
    let steps = exp.scenario.timing.steps();
    let mut group = c.benchmark_group("loop");
    group.throughput(Throughput::Elements(steps));
    group.sample_size(10);
    group.bench_function("open_13s", |b| b.iter(|| simulate(black_box(&exp.scenario)).unwrap()));
    let ftb = ScheduledStateFeedback::paper_eq48(Scheduling::Exact);
    group.bench_function("closed_ftb_13s", |b| b.iter(|| run_experiment(black_box(&exp), &ftb).unwrap()));
    let bare = gimbal::sim::Experiment { certificate: None, ..exp.clone() };
    group.bench_function("closed_ftb_13s_no_certificate", |b| {
        b.iter(|| run_experiment(black_box(&bare), &ftb).unwrap())
    });
    let pi = Pi::paper();
    group.bench_function("closed_pi_13s", |b| b.iter(|| run_experiment(black_box(&bare), &pi).unwrap()));
    group.finish();
}

criterion_group!(benches, plant, closed_vs_open);
criterion_main!(benches);
