//! `gimbal sweep`: explore the design space.

use gimbal::config::sweep::load_sweep;
use gimbal::error::Result;
use gimbal::report::{num, qty};
use gimbal::shard::Shard;
use gimbal::sweep::run_sweep;
use std::io::Write;
use std::path::PathBuf;

/// Sweep the design space: synthesis, certificate and closed-loop figures over a grid of settings
///
/// The sweep file (see examples/sweep-c2.toml) gives base design settings and a grid (Cartesian
/// product of lists or lin/log ranges) or a list of points over c1, c2, alpha, T, d, omega_ax0,
/// omega_ay0, theta_deg or theta_range_deg, and mode. Every point is designed (feasible,
/// infeasible, numerical failure), and for a feasible one the frozen-vertex figures are computed:
/// rate bandwidth (-3 dB of command to rate), disturbance-torque-to-rate gain at the rejection
/// frequency (3 Hz), smallest damping ratio, 2 % settling time; optionally the paper's two
/// closed-loop experiments (IAE, ISE, coupling).
///
/// Writes points.csv (one row a point, global index order) and manifest.json into --out and, for
/// a whole sweep, summary.json and the plots c2-bandwidth.svg, c2-gain.svg, c2-coupling.svg (with
/// experiments) and feasibility-alpha-c2.svg (when alpha and c2 vary). Shards (--shard I/N) write
/// their rows and manifest only; `gimbal merge` combines them.
#[derive(clap::Args)]
pub struct Args {
    /// Sweep file (TOML)
    #[arg(long, value_name = "SWEEP.toml")]
    config: PathBuf,
    /// Output directory (created if missing)
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Run only shard I of N (1-based: 1/4 .. 4/4): the points with index mod N == I-1
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// Worker threads (default: all cores)
    #[arg(long)]
    threads: Option<usize>,
}

pub fn run(args: Args) -> Result<()> {
    let threads = crate::threads(args.threads)?;
    let shard = match &args.shard {
        Some(s) => Shard::parse(s).map_err(|e| crate::flag_named(e, &[("shard", "--shard")]))?,
        None => Shard::WHOLE,
    };
    gimbal::io::note_input(&args.config);
    gimbal::io::check_output_tree(&args.out)?;
    let sweep = load_sweep(&args.config)?;
    gimbal::sweep::run::output_plan(shard).check(&args.out)?;
    let started = std::time::Instant::now();
    let out_dir = gimbal::io::OutputDir::create(&args.out)?;
    let work = || run_sweep(&sweep, shard, out_dir.path(), Some("points"));
    let output = crate::in_pool(threads, work)?;
    out_dir.commit()?;
    let elapsed = started.elapsed().as_secs_f64();
    let mut out = std::io::stdout().lock();
    match &output.summary {
        Some(s) => {
            let _ = writeln!(
                out,
                "sweep {}: {} points ({}) in {}; wrote {}",
                sweep.name,
                s.points,
                s.status.iter().map(|(k, v)| format!("{v} {k}")).collect::<Vec<_>>().join(", "),
                qty(elapsed, "s"),
                args.out.display()
            );
            for g in &s.groups {
                let _ = writeln!(
                    out,
                    "  {}: smallest feasible c2 = {}, pitch/yaw bandwidth {}/{} Hz there, {}/{} Hz at the largest \
                     c2; trade-off (smaller c2: larger gain, higher bandwidth) {}",
                    g.group,
                    num(g.c2_min_feasible),
                    num(g.bandwidth_at_min_c2[0]),
                    num(g.bandwidth_at_min_c2[1]),
                    num(g.bandwidth_at_max_c2[0]),
                    num(g.bandwidth_at_max_c2[1]),
                    if g.monotone_gain && g.monotone_bandwidth {
                        "holds on every feasible point".to_string()
                    } else {
                        format!("holds up to c2 = {} and breaks above it", num(g.first_break_c2))
                    }
                );
            }
        }
        None => {
            let _ = writeln!(
                out,
                "shard {shard}: {} points in {}; wrote {}; combine all shards with `gimbal merge`",
                output.points.rows.len(),
                qty(elapsed, "s"),
                args.out.display()
            );
        }
    }
    Ok(())
}
