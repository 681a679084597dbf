//! `gimbal study`: your gimbal, experiments and controllers, into a report directory.

use gimbal::error::Result;
use gimbal::report::qty;
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

/// Run a study: your gimbal, your experiments, your controllers; report, summary, CSVs
///
/// The study file names the gimbal ("paper" or a gimbal file), any number of experiments
/// (built-in names or scenario files) and any number of controllers (PI with per-axis kp and
/// zero, a PI matched to a design, designs by JSON file or by design TOML synthesised on the fly,
/// the paper's eq-48 gains for the paper's gimbal). Runs every experiment with every controller on
/// the study's gimbal and analyses every controller's loop in the frequency domain (crossover,
/// margins, bandwidth, sensitivity at the base-motion frequencies) at each design point. Writes
/// into DIR: report.html (self-contained), summary.json, design-NAME.json per design file, and one
/// CSV per run. A study with a [paper] section writes what `gimbal reproduce` writes
/// (examples/paper-study.toml is the study reproduce runs). See examples/study-custom.toml and
/// docs/report.md.
#[derive(clap::Args)]
pub struct Args {
    /// Study file (TOML)
    #[arg(long, value_name = "STUDY.toml")]
    config: PathBuf,
    /// Output directory (created if missing)
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Threads for the closed-loop runs (default: the available cores, at most 4)
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// RK4 step, s, of every experiment (default: each experiment's own)
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    dt: Option<f64>,
    /// A CSV row every N integration steps (default: every 1 ms when --dt is given, else each
    /// experiment's own); the metrics always use every step
    #[arg(long, value_name = "N")]
    csv_every: Option<u64>,
}

pub fn run(args: Args) -> Result<()> {
    let started = Instant::now();
    let setup = gimbal::config::study::load_study(&args.config)?;
    gimbal::io::check_output_tree(&args.out)?;
    let opts = crate::reproduce::run_options(args.threads, args.dt, args.csv_every)?;
    let (finished, written) = gimbal::reproduce::run_into(&setup, &opts, &args.out)
        .map_err(|e| crate::flag_named(e, &[("dt", "--dt"), ("output_every", "--csv-every")]))?;
    if let gimbal::reproduce::Finished::Paper(rep) = &finished {
        crate::reproduce::print_paper(rep, &written, &args.out, started.elapsed().as_secs_f64());
        return Ok(());
    }
    let study = finished.study();
    let mut so = std::io::stdout().lock();
    let _ = writeln!(
        so,
        "study `{}`: gimbal `{}`, {} experiment(s), {} controller(s), {} runs",
        setup.name,
        setup.gimbal_params.name,
        study.experiments.len(),
        study.controllers.len(),
        study.runs.len()
    );
    for r in &study.runs {
        let m = &r.run.metrics;
        let _ = writeln!(
            so,
            "  {:<20} {:<16} pitch IAE {}, max |e| {}; yaw IAE {}, max |e| {}",
            study.experiments[r.experiment].name,
            study.controllers[r.controller].setup.name,
            qty(m.pitch.iae, "rad"),
            qty(m.pitch.max_abs_deg_s(), "deg/s"),
            qty(m.yaw.iae, "rad"),
            qty(m.yaw.max_abs_deg_s(), "deg/s")
        );
    }
    for (c, pts) in study.controllers.iter().zip(&study.frequency) {
        for p in pts {
            for ax in &p.analysis.axes {
                let _ = writeln!(
                    so,
                    "  {:<16} {:<7} {:<5} crossover {}, phase margin {}, gain margin {}, bandwidth {}{}",
                    c.setup.name,
                    p.label,
                    ax.axis.as_str(),
                    ax.crossover_hz.map(|v| qty(v, "Hz")).unwrap_or("none".into()),
                    ax.phase_margin_deg.map(|v| qty(v, "deg")).unwrap_or("none".into()),
                    ax.gain_margin_db.map(|v| qty(v, "dB")).unwrap_or("inf".into()),
                    ax.bandwidth_hz.map(|v| qty(v, "Hz")).unwrap_or("none".into()),
                    if p.analysis.stable { "" } else { " (UNSTABLE)" }
                );
            }
        }
    }
    let _ = writeln!(
        so,
        "wrote {} files to {} (report: {}) in {}",
        written.len(),
        args.out.display(),
        args.out.join("report.html").display(),
        qty(started.elapsed().as_secs_f64(), "s")
    );
    Ok(())
}
