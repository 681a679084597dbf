//! `gimbal verify`: check a design beyond its vertices and beyond one simulation.

use gimbal::error::Result;
use gimbal::report::qty;
use gimbal::shard::Shard;
use gimbal::synthesis::FtbDesign;
use gimbal::verify::{InitialSet, PlantSet, VerifySettings, run_verify};
use std::io::Write;
use std::path::PathBuf;

/// Verify a design: a dense grid check of its LMIs and Monte-Carlo runs on the nonlinear plant
///
/// (a) Grid check: with the design's own certificate (Q1, Q2, lambdas), the closed-loop FTB
/// condition Theta(p) < 0 and the Hurwitz property at every point of a dense grid of the
/// scheduling box (and the theta range), and (39)-(41) with the claimed c2; the worst point and
/// margin are reported.
///
/// (b) Monte-Carlo: RUNS runs of the full nonlinear plant (base still) under the scheduled
/// controller u = K(p) x, each with an initial state on x'Rx = c1^2 and a disturbance torque of
/// energy exactly d^2 (sine, step, pulse, band-limited noise, worst case of a frozen loop, in
/// turn), seeded from (SEED, run index) only. With --plant covered (the default) the plant has
/// viscous friction only, as the design model; with --plant full it has Coulomb friction and the
/// cable springs too, whose torques are counted in w (such runs are covered only if the total
/// energy stays within d^2).
///
/// Writes grid.csv, runs.csv, manifest.json and, for a whole run, summary.json,
/// ratio-histogram.svg and report.html into --out. Exits 3 when the verdict is fail (a violated
/// grid condition or a covered run with max x'Rx > c2^2). Shards (--shard I/N) write their rows
/// and manifest only; `gimbal merge` combines them.
#[derive(clap::Args)]
pub struct Args {
    /// Design JSON written by `gimbal design`
    #[arg(long, value_name = "FILE.json")]
    design: PathBuf,
    /// Number of Monte-Carlo runs
    #[arg(long, default_value_t = 1000)]
    runs: usize,
    /// Base seed of the runs (run g uses a stream seeded from SEED and g only)
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Run only shard I of N (1-based: 1/4 .. 4/4): grid points and runs with index mod N == I-1
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// Output directory (created if missing)
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// RK4 step of the Monte-Carlo runs, s. The disturbances are drawn on this grid (pulse widths,
    /// the worst-case input, the noise samples), so the step changes the inputs, not only the
    /// integration: 1e-4 stays the default (docs/performance.md, "Step size")
    #[arg(long, default_value_t = 1e-4, allow_hyphen_values = true)]
    dt: f64,
    /// Grid points per side for omega_ax and omega_ay
    #[arg(long, default_value_t = 41)]
    grid: usize,
    /// Grid points along a theta range
    #[arg(long, default_value_t = 21)]
    theta_grid: usize,
    /// Plant effects: covered (viscous only) or full (Coulomb and cable too, counted in w)
    #[arg(long, value_enum, default_value_t = PlantArg::Covered)]
    plant: PlantArg,
    /// Initial states on the ellipsoid x'Rx = c1^2 (surface) or inside it (ball)
    #[arg(long, value_enum, default_value_t = InitialArg::Surface)]
    initial: InitialArg,
    /// Disturbance kinds, cycled by run index (comma separated)
    #[arg(long, default_value = "sine,step,pulse,noise,worst-case", value_delimiter = ',')]
    kinds: Vec<String>,
    /// Worker threads (default: all cores)
    #[arg(long)]
    threads: Option<usize>,
    /// What-if: multiply every vertex gain by this factor before verifying (a broken design)
    #[arg(long, value_name = "FACTOR", allow_hyphen_values = true)]
    scale_gains: Option<f64>,
    /// What-if: verify against this c2 instead of the certified one (a broken claim)
    #[arg(long, value_name = "C2", allow_hyphen_values = true)]
    claim_c2: Option<f64>,
    /// Replay one Monte-Carlo run (its global index, e.g. a violation's) and print its row; writes
    /// nothing. Give the same --seed, --dt, --plant, --initial, --kinds as the original run.
    #[arg(long, value_name = "INDEX")]
    only: Option<usize>,
}

pub fn run(args: Args) -> Result<()> {
    let threads = crate::threads(args.threads)?;
    let shard = match &args.shard {
        Some(s) => Shard::parse(s).map_err(|e| crate::flag_named(e, &[("shard", "--shard")]))?,
        None => Shard::WHOLE,
    };
    let settings = VerifySettings::checked(
        args.runs,
        args.seed,
        args.dt,
        args.grid,
        args.theta_grid,
        match args.plant {
            PlantArg::Covered => PlantSet::Covered,
            PlantArg::Full => PlantSet::Full,
        },
        match args.initial {
            InitialArg::Surface => InitialSet::Surface,
            InitialArg::Ball => InitialSet::Ball,
        },
        &args.kinds,
    )?;
    gimbal::io::note_input(&args.design);
    if args.only.is_none() {
        gimbal::verify::run::output_plan(shard).check(&args.out)?;
        gimbal::io::check_output_tree(&args.out)?;
    }
    let design = gimbal::config::design::read_design_json(&args.design)?;
    let mut target = FtbDesign::from_design(&design)?;
    if let Some(f) = args.scale_gains {
        gimbal::config::check::finite(None, "--scale-gains", f)?;
        target = target.with_gains_scaled(f);
    }
    if let Some(c2) = args.claim_c2 {
        let (lo, hi) = gimbal::synthesis::spec::LEVELS;
        gimbal::config::check::in_range(None, "--claim-c2", c2, lo, hi)?;
        target = target.with_claimed_c2(c2);
    }
    let in_flight =
        if args.only.is_some() { 1 } else { threads.unwrap_or_else(gimbal::limits::available_threads) };
    gimbal::verify::estimate(&target, &settings, shard, in_flight)?.check()?;
    if let Some(g) = args.only {
        let prepared = gimbal::verify::Prepared::new(&target, &settings.mc)?;
        let r = prepared.run(g)?;
        let mut out = std::io::stdout().lock();
        let _ = writeln!(out, "{}", gimbal::verify::run::RUNS_HEADER);
        let _ = writeln!(out, "{}", gimbal::verify::run::run_row(&r, settings.mc.plant.name()));
        return Ok(());
    }
    let started = std::time::Instant::now();
    let out_dir = gimbal::io::OutputDir::create(&args.out)?;
    let work = || run_verify(&target, &settings, shard, out_dir.path(), Some("runs"));
    let output = crate::in_pool(threads, work)?;
    out_dir.commit()?;
    let elapsed = started.elapsed().as_secs_f64();
    let mut out = std::io::stdout().lock();
    match &output.summary {
        Some(s) => {
            let _ = writeln!(out, "{} ({}); wrote {}", s.describe(), qty(elapsed, "s"), args.out.display());
            s.verdict()
        }
        None => {
            let _ = writeln!(
                out,
                "shard {shard}: {} grid points and {} runs ({}); wrote {}; combine all shards with \
                 `gimbal merge`",
                output.grid.rows.len(),
                output.runs.rows.len(),
                qty(elapsed, "s"),
                args.out.display()
            );
            Ok(())
        }
    }
}

/// `--initial`: where the initial states lie.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum InitialArg {
    /// On the ellipsoid x'Rx = c1^2.
    Surface,
    /// Inside it.
    Ball,
}

/// `--plant`: which effects the nonlinear plant has.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum PlantArg {
    /// Viscous friction only (what the design model covers).
    Covered,
    /// Coulomb friction and cable restraint too (counted in w).
    Full,
}
