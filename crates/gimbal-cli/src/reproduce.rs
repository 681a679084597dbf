//! `gimbal reproduce`: the paper's sec. 4 end to end, into a directory.

use gimbal::error::Result;
use gimbal::report::{num, qty};
use gimbal::reproduce::paper_results::{Ctl, Exp};
use gimbal::reproduce::{Finished, Options, Variant, paper_study};
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

/// Reproduce the paper's sec. 4: design, both experiments, Tables 2-3, figures, report
///
/// Runs the paper study (examples/paper-study.toml, built in: `gimbal study --config
/// examples/paper-study.toml` does the same): the FTB design with the paper's settings (c1 = 1,
/// c2 = 165, T = 13 s, d = 1), then the built-in experiments paper-pitch and paper-yaw with the
/// paper's PI (eq 55), a PI matched to the FTB design's rate gains, the FTB controller and the
/// paper's eq-48 gains, and a no-Coulomb-friction check. Prints the paper's Tables 2 and 3 and the
/// maximum errors quoted in sec. 4 beside this project's, and writes into DIR: summary.json (every
/// metric), design.json, one CSV per run, and report.html (a self-contained technical note with the
/// tables and figures). Each file is written atomically; DIR is checked before any work starts.
#[derive(clap::Args)]
pub struct Args {
    /// Output directory (created if missing)
    #[arg(long, value_name = "DIR", default_value = "out")]
    out: PathBuf,
    /// Threads for the closed-loop runs (default: the available cores, at most 4)
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// Skip the runs without Coulomb friction (and their section of the report)
    #[arg(long)]
    no_sensitivity: bool,
    /// RK4 step, s (default 2e-4, the built-in experiments' own: every reported metric within 1e-4
    /// relative of a 1e-5 s step; docs/performance.md has the convergence study)
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    dt: Option<f64>,
    /// A CSV row every N integration steps (default: every 1 ms, 5 steps at dt = 2e-4 s); the
    /// metrics always use every step
    #[arg(long, value_name = "N")]
    csv_every: Option<u64>,
}

pub fn run(args: Args) -> Result<()> {
    let started = Instant::now();
    let mut opts = run_options(args.threads, args.dt, args.csv_every)?;
    gimbal::io::check_output_tree(&args.out)?;
    opts.sensitivity = !args.no_sensitivity;
    let (finished, written) = gimbal::reproduce::run_into(&paper_study()?, &opts, &args.out)
        .map_err(|e| crate::flag_named(e, &[("dt", "--dt"), ("output_every", "--csv-every")]))?;
    let Finished::Paper(rep) = &finished else { unreachable!("the paper study has [paper]") };
    print_paper(rep, &written, &args.out, started.elapsed().as_secs_f64());
    Ok(())
}

/// The run options `reproduce` and `study` share: threads (capped), the RK4 step and CSV stride,
/// and a progress bar (the caller sets where each run's CSV goes as it finishes).
pub fn run_options(threads: Option<usize>, dt: Option<f64>, csv_every: Option<u64>) -> Result<Options> {
    let mut opts = Options::default();
    if let Some(n) = crate::threads(threads)? {
        opts.threads = n;
    }
    opts.dt = dt;
    opts.csv_every = csv_every;
    opts.progress = true;
    Ok(opts)
}

/// What `reproduce` (and `study` of a `[paper]` study) prints.
pub fn print_paper(
    rep: &gimbal::reproduce::Reproduction,
    written: &[PathBuf],
    out: &std::path::Path,
    total: f64,
) {
    let mut so = std::io::stdout().lock();
    let _ = writeln!(
        so,
        "reproduced Chen et al. sec. 4: FTB design ({}), {} closed-loop runs of {} on {} thread(s)\n",
        rep.design.origin,
        rep.study.runs.len(),
        qty(rep.experiment(Exp::Pitch).scenario.timing.duration(), "s"),
        rep.timing().threads
    );
    let _ = write!(so, "{}", rep.tables_text());
    for exp in Exp::ALL {
        if let Some(f) = rep.run(exp, Ctl::Ftb, Variant::Paper).and_then(|r| r.run.metrics.ftb) {
            let _ = writeln!(
                so,
                "\n{} with FTB: max x'Rx = {} (c2^2 = {}), int w'w = {} (residual {}) against d^2 = {}: {}",
                exp.name(),
                num(f.max_xrx),
                num(f.c2_sq),
                qty(f.w_energy.physical, "N^2 m^2 s"),
                qty(f.w_energy.residual, "N^2 m^2 s"),
                qty(f.w_energy.d2, "N^2 m^2 s"),
                if f.hypotheses_hold() {
                    "the certificate's hypotheses hold"
                } else {
                    "outside the design's assumptions, the certificate promises nothing"
                }
            );
        }
    }
    let t = rep.timing();
    let _ = writeln!(
        so,
        "\nwrote {} files to {} (report: {}) in {}: design {}, runs {}, report {}",
        written.len(),
        out.display(),
        out.join("report.html").display(),
        qty(total, "s"),
        qty(t.design_s, "s"),
        qty(t.simulation_s, "s"),
        qty(t.report_s, "s")
    );
}
