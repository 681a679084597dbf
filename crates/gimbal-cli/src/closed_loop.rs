//! The closed-loop part of `gimbal simulate`: runs the experiment with the controller that
//! [`gimbal::config::closed_loop::prepare_closed_loop`] built, writes the CSV (and optionally the
//! metrics as JSON) and prints a summary.

pub use gimbal::config::closed_loop::Built;
use gimbal::error::Result;
use gimbal::metrics::Metrics;
use gimbal::report::{num, qty};
use gimbal::sim::{Experiment, run_experiment};
use gimbal::synthesis::FtbDesign;
use std::io::Write;
use std::path::Path;
use std::time::Instant;

/// Runs the experiment, writes the outputs and prints the summary.
pub fn run(
    exp: &Experiment,
    built: &Built,
    out: &Path,
    metrics_out: Option<&Path>,
    plot: Option<&Path>,
) -> Result<()> {
    let c = built.built.controller();
    let started = Instant::now();
    let run = gimbal::progress::on_this_thread(|| run_experiment(exp, c))?;
    let elapsed = started.elapsed().as_secs_f64();
    run.trajectory.write_csv(out)?;
    let plant = &exp.scenario.gimbal.params;
    if let Some(path) = metrics_out {
        let record = built.metrics_record(&run, plant);
        let json = record.to_json_pretty();
        gimbal::io::write_atomic_with(path, |w| writeln!(w, "{json}"))?;
    }
    if let Some(path) = plot {
        let title =
            format!("{} with `{}`: {}", run.experiment, run.controller, exp.scenario.describe_plant());
        gimbal::quicklook::write_svg(&gimbal::quicklook::closed_loop_figure(&run.trajectory, &title), path)?;
    }
    let mut so = std::io::stdout().lock();
    let _ = writeln!(
        so,
        "simulated {} closed loop with `{}` (design: {}): {}, RK4 step {} ({}, {}) in {}; wrote {} rows to {}",
        run.experiment,
        run.controller,
        built.design,
        qty(run.metrics.duration, "s"),
        qty(run.dt, "s"),
        exp.scenario.describe_plant(),
        plant.param_hash(),
        qty(elapsed, "s"),
        run.trajectory.len(),
        out.display()
    );
    if let Some(m) = &built.built.plant_mismatch {
        let _ = writeln!(so, "  plant mismatch (allowed): the design was made for the gimbal {m}");
    }
    if let Some(c) = &built.built.compensated {
        let _ = writeln!(
            so,
            "  compensation: {}, added to the feedback's torque at each sample ({})",
            c.compensation().describe(),
            if c.compensation().observer.is_some() {
                "the observer is inside the loop: the feedback's margins and certificate are not the loop's"
            } else {
                "outside the loop: the margins and the certificate are the feedback's, for the disturbance before \
                 compensation"
            }
        );
    }
    let _ = write!(so, "{}", summary(&run.metrics));
    if let Some(d) = &built.built.design {
        let _ = writeln!(so, "{}", peak_line(d, &run.metrics));
    }
    Ok(())
}

/// The peak errors the design's certificate guarantees (`c2 sqrt((R^-1)_ii)`) beside the measured.
fn peak_line(d: &FtbDesign, m: &Metrics) -> String {
    let g = d.guaranteed_peak();
    format!(
        "  peak errors: measured |e_y| {}, |e_z| {}; the certificate guarantees |e_y| <= {}, |e_z| <= {} \
         (c2 sqrt((R^-1)_ii)) while its hypotheses hold",
        qty(m.pitch.max_abs_deg_s(), "deg/s"),
        qty(m.yaw.max_abs_deg_s(), "deg/s"),
        qty(g[0].to_degrees(), "deg/s"),
        qty(g[1].to_degrees(), "deg/s")
    )
}

/// The metrics for a person, one line each.
pub fn summary(m: &Metrics) -> String {
    let mut s = String::new();
    let line = |label: &str, e: &gimbal::metrics::ErrorStats| {
        format!(
            "  {label:<22} IAE {}  ISE {}  max |e| {} at t = {}\n",
            qty(e.iae, "rad"),
            qty(e.ise, "rad^2/s"),
            qty(e.max_abs_deg_s(), "deg/s"),
            qty(e.max_abs_time, "s")
        )
    };
    let (pl, yl) = match m.commanded {
        Some(gimbal::control::Channel::Pitch) => ("pitch (tracking)", "yaw (coupling)"),
        Some(gimbal::control::Channel::Yaw) => ("pitch (coupling)", "yaw (tracking)"),
        None => ("pitch", "yaw"),
    };
    s += &line(pl, &m.pitch);
    s += &line(yl, &m.yaw);
    if let Some(f) = &m.ftb {
        s += &format!(
            "  FTB check: max x'Rx = {} (c2^2 = {}) {}; x(0)'Rx(0) = {} (c1^2 = {}) (x'Rx in the design state's units)\n",
            num(f.max_xrx),
            num(f.c2_sq),
            if f.state_within_c2() { "within" } else { "EXCEEDED" },
            num(f.x0_rx0),
            num(f.c1_sq)
        );
        let w = &f.w_energy;
        let mark = |v: f64| if v <= w.d2 { "within d^2" } else { "OVER d^2" };
        s += &format!(
            "  disturbance energy int w'w against d^2 = {}: physical torques {} ({}; of it base {}, Coulomb {}, \
             cable {}), residual of the design model {} ({}): {}\n",
            qty(w.d2, "N^2 m^2 s"),
            qty(w.physical, "N^2 m^2 s"),
            mark(w.physical),
            qty(w.base, "N^2 m^2 s"),
            qty(w.coulomb, "N^2 m^2 s"),
            qty(w.cable, "N^2 m^2 s"),
            qty(w.residual, "N^2 m^2 s"),
            mark(w.residual),
            if f.hypotheses_hold() {
                "the certificate's hypotheses hold"
            } else {
                "over budget, so the FTB certificate promises nothing for this run"
            }
        );
        if w.undefined_steps > 0 {
            s += &format!(
                "  the design model was undefined (theta near 90 deg) at {} steps, left out of the energies\n",
                w.undefined_steps
            );
        }
    }
    if m.schedule_checked > 0 {
        s += &format!(
            "  scheduling: {} of {} evaluations outside the design box (clamped)\n",
            m.schedule_clamped, m.schedule_checked
        );
    }
    if m.saturated_steps > 0 {
        s += &format!("  torque limit reached at {} steps\n", m.saturated_steps);
    }
    s
}
