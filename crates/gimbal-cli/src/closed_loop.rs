//! The closed-loop part of `gimbal simulate`: builds the experiment and the controller, runs it,
//! writes the CSV (and optionally the metrics as JSON) and prints a summary.

use gimbal::config::closed_loop::{ControllerKind, ControllerRequest};
use gimbal::control::{Controller, Pi, ScheduledStateFeedback, Scheduling};
use gimbal::error::{Error, Result};
use gimbal::metrics::Metrics;
use gimbal::report::{num, qty};
use gimbal::sim::{Experiment, run_experiment};
use gimbal::synthesis::FtbDesign;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What the command line says about the controller (each overrides the scenario file).
pub struct ControllerFlags {
    pub kind: Option<ControllerKind>,
    pub design: Option<PathBuf>,
    pub weights: Option<Scheduling>,
}

/// Builds the controller: the flags first, then the file's `[controller]`. Also returns the FTB
/// design in play (the design file's, else the paper's eq 48), whose settings the run is measured
/// against, whichever controller runs.
pub fn build_controller(
    flags: &ControllerFlags,
    file: &ControllerRequest,
) -> Result<(Box<dyn Controller>, FtbDesign)> {
    let kind = flags.kind.or(file.kind).ok_or_else(|| {
        Error::input(None, "controller", "no controller given: use --controller pi|pi-matched|ftb")
    })?;
    let design = match flags.design.as_ref().or(file.design.as_ref()) {
        // A design file is loaded with its certificate re-verified against its own vertices.
        Some(d) => FtbDesign::from_design(&gimbal::config::design::read_design_json(d)?)?,
        None => FtbDesign::paper_eq48(),
    };
    let ftb = ScheduledStateFeedback::from_design("ftb", &design)?;
    let ftb = match flags.weights.or(file.weights) {
        Some(rule) => ftb.with_rule(rule)?,
        None => ftb,
    };
    let controller: Box<dyn Controller> = match kind {
        ControllerKind::Pi => match (file.kp, file.zero) {
            (None, None) => Box::new(Pi::paper()),
            (kp, zero) => Box::new(Pi::new(
                "pi",
                [kp.unwrap_or(gimbal::control::PAPER_KP); 2],
                [zero.unwrap_or(gimbal::control::PAPER_ZERO); 2],
            )?),
        },
        ControllerKind::PiMatched => Box::new(Pi::matched_to(&ftb)?),
        ControllerKind::Ftb => Box::new(ftb),
    };
    Ok((controller, design))
}

/// Runs the experiment, writes the outputs and prints the summary.
pub fn run(
    exp: &Experiment,
    c: &dyn Controller,
    out: &Path,
    metrics_out: Option<&Path>,
    plot: Option<&Path>,
) -> Result<()> {
    let started = Instant::now();
    let run = run_experiment(exp, c)?;
    let elapsed = started.elapsed().as_secs_f64();
    run.trajectory.write_csv(out)?;
    if let Some(path) = metrics_out {
        let json = run.metrics.to_json_pretty();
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
        "simulated {} closed loop with `{}`: {}, RK4 step {} ({}) in {}; wrote {} rows to {}",
        run.experiment,
        run.controller,
        qty(run.metrics.duration, "s"),
        qty(run.dt, "s"),
        exp.scenario.describe_plant(),
        qty(elapsed, "s"),
        run.trajectory.len(),
        out.display()
    );
    let _ = write!(so, "{}", summary(&run.metrics));
    Ok(())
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
        s += &format!(
            "  disturbance energy int w'w: {} (base {}, Coulomb {}, cable {}; residual of the \
             design model {}) against d^2 = {}: {}\n",
            qty(w.physical, "N^2 m^2 s"),
            qty(w.base, "N^2 m^2 s"),
            qty(w.coulomb, "N^2 m^2 s"),
            qty(w.cable, "N^2 m^2 s"),
            qty(w.residual, "N^2 m^2 s"),
            qty(w.d2, "N^2 m^2 s"),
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
