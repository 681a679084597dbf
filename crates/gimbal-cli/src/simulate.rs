//! `gimbal simulate`: an open-loop run of the full nonlinear model, written as CSV.

use crate::closed_loop;
use gimbal::config::closed_loop::prepare_closed_loop;
use gimbal::config::scenario::{experiment_named, load_scenario, refuse_closed_loop_flags, with_dt_flag};
use gimbal::control::{ControllerSpec, Scheduling};
use gimbal::error::{Error, Result};
use gimbal::report::qty;
use gimbal::sim::Experiment;
use gimbal::sim::{Trajectory, simulate};
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

/// Simulate the nonlinear gimbal open loop and write the trajectory as CSV
///
/// Integrates the full nonlinear model with fixed-step RK4 under given motor torques and base
/// motion. The scenario file sets the duration, the RK4 step dt, the gimbal ("paper" or a gimbal file),
/// the initial state, the base rates p, q, r and the motor torques (sums of sinusoids), and which
/// friction and restraint terms are on. See examples/open-loop.toml.
///
/// The CSV has a header and the columns t, psi, theta, psi_dot, theta_dot, w_ex, w_ey, w_ez, w_ax,
/// w_ay, w_az in s, rad and rad/s: joint angles and rates, then the inner gimbal's (line of sight)
/// and outer gimbal's inertial angular velocities in their own frames.
#[derive(clap::Args)]
pub struct Args {
    /// Scenario file (TOML), or a built-in closed-loop experiment: paper-pitch, paper-yaw
    #[arg(long, value_name = "FILE.toml|NAME")]
    scenario: PathBuf,
    /// Output CSV file (its directory is created if missing; nothing is written on error)
    #[arg(long, value_name = "FILE.csv")]
    out: PathBuf,
    /// Close the loop with this controller (one of the kinds below). Closed-loop runs add the columns e_y, e_z,
    /// cmd_y, cmd_z, u_el, u_az, xRx (errors cmd - true rate in rad/s, commands in rad/s, motor
    /// torques in N m, x'Rx of the tracking state). A scenario file with [command], [controller] or
    /// [sensors] is closed-loop too.
    #[arg(long, value_name = "KIND", value_parser = crate::controller_kinds())]
    controller: Option<String>,
    /// Design file of the FTB controller (default: the paper's published eq-48 gains)
    #[arg(long, value_name = "FILE.json")]
    design: Option<PathBuf>,
    /// Scheduling weights of the FTB controller: exact convex weights, or the paper's eqs 49-52
    #[arg(long, value_name = "RULE", value_enum)]
    weights: Option<WeightsArg>,
    /// Run the controller sampled at this rate with zero-order hold (default: continuous time)
    #[arg(long, value_name = "HZ", allow_hyphen_values = true)]
    sample_rate_hz: Option<f64>,
    /// Run a design on a plant other than the one it was made for (`allow`, e.g. a robustness study
    /// on a perturbed gimbal; the outputs record it). Default: refuse.
    #[arg(long, value_name = "POLICY", value_parser = ["refuse", "allow"])]
    plant_mismatch: Option<String>,
    /// Also draw the run as an SVG figure: LOS rates and joint angles (open loop), or commands and
    /// rates, tracking errors and motor torques (closed loop)
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
    /// Also write the closed-loop metrics (IAE, ISE, max |e|, x'Rx, disturbance energy) as JSON
    #[arg(long, value_name = "FILE.json")]
    metrics: Option<PathBuf>,
    /// RK4 step, s, instead of the scenario's dt (the built-in experiments': 2e-4); rows keep
    /// their spacing in time
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    dt: Option<f64>,
}

pub fn run(args: Args) -> Result<()> {
    // Inputs first, so that no output can land on one of them (gimbal::io's rule).
    gimbal::io::note_input(&args.scenario);
    if let Some(d) = &args.design {
        gimbal::io::note_input(d);
    }
    let mut outputs = vec![("--out", args.out.as_path())];
    if let Some(m) = &args.metrics {
        outputs.push(("--metrics", m.as_path()));
    }
    if let Some(p) = &args.plot {
        outputs.push(("--plot", p.as_path()));
    }
    gimbal::io::check_distinct(&outputs)?;
    if let Some(p) = &args.plot
        && !p.extension().is_some_and(|e| e.eq_ignore_ascii_case("svg"))
    {
        return Err(Error::input(
            None,
            "--plot",
            format!("{}: the figure is written as SVG: name it FILE.svg", p.display()),
        ));
    }
    if let Some(mut experiment) = experiment_named(&args.scenario, args.controller.is_some())? {
        experiment.0.scenario.timing = with_dt_flag(experiment.0.scenario.timing, args.dt)?;
        return run_closed_loop(&args, experiment);
    }
    let mut scenario = load_scenario(&args.scenario)?;
    scenario.timing = with_dt_flag(scenario.timing, args.dt)?;
    refuse_closed_loop_flags(&args.scenario, &closed_loop_flags(&args))?;
    // the columns, and the figure's copies of four series and their times
    let row_bytes = 8.0 * gimbal::sim::COLUMNS.len() as f64 + if args.plot.is_some() { 64.0 } else { 0.0 };
    gimbal::sim::estimate_rows(&scenario.timing, row_bytes, "the rows of duration / (dt x output_every)")
        .check()?;
    gimbal::io::prepare_output_file(&args.out)?;
    if let Some(p) = &args.plot {
        gimbal::io::prepare_output_file(p)?;
    }
    let started = Instant::now();
    let traj = gimbal::progress::on_this_thread(|| simulate(&scenario))?;
    let elapsed = started.elapsed().as_secs_f64();
    traj.write_csv(&args.out)?;
    if let Some(p) = &args.plot {
        let title = format!("{} (open loop): {}", scenario.name, scenario.describe_plant());
        gimbal::quicklook::write_svg(&gimbal::quicklook::open_loop_figure(&traj, &title), p)?;
    }
    let t = &scenario.timing;
    let _ = writeln!(
        std::io::stdout().lock(),
        "simulated {}: {}, {} RK4 steps of {}, {} ({}); peak |w_ey| = {}, |w_ez| = {}; wrote {} rows to {}",
        scenario.name,
        qty(t.end_time(), "s"),
        t.steps(),
        qty(t.dt(), "s"),
        scenario.describe_plant(),
        qty(elapsed, "s"),
        qty(Trajectory::peak_abs(&traj.w_ey), "rad/s"),
        qty(Trajectory::peak_abs(&traj.w_ez), "rad/s"),
        traj.len(),
        args.out.display()
    );
    Ok(())
}

/// The closed-loop flags given, for [`refuse_closed_loop_flags`].
fn closed_loop_flags(args: &Args) -> [(&'static str, bool); 5] {
    [
        ("--metrics", args.metrics.is_some()),
        ("--design", args.design.is_some()),
        ("--weights", args.weights.is_some()),
        ("--sample-rate-hz", args.sample_rate_hz.is_some()),
        ("--plant-mismatch", args.plant_mismatch.is_some()),
    ]
}

fn run_closed_loop(args: &Args, (exp, request): (Experiment, ControllerSpec)) -> Result<()> {
    let flags = ControllerSpec {
        kind: args.controller.as_deref().map(crate::controller_kind).transpose()?,
        design: args.design.clone(),
        weights: args.weights.map(|w| match w {
            WeightsArg::Exact => Scheduling::Exact,
            WeightsArg::Paper => Scheduling::Paper,
        }),
        sample_rate_hz: args.sample_rate_hz,
        ..ControllerSpec::default()
    };
    let allow_mismatch = args.plant_mismatch.as_deref() == Some("allow");
    let (exp, built) = prepare_closed_loop(exp, &request, &flags, allow_mismatch, None)?;
    // the columns, and the figure's copies of eight series and their times
    let row_bytes =
        8.0 * gimbal::sim::CLOSED_LOOP_COLUMNS.len() as f64 + if args.plot.is_some() { 128.0 } else { 0.0 };
    gimbal::sim::estimate_rows(&exp.scenario.timing, row_bytes, "the rows of duration / (dt x output_every)")
        .check()?;
    // Every input is read now (scenario, gimbal file, design): the outputs may be checked.
    gimbal::io::prepare_output_file(&args.out)?;
    if let Some(m) = &args.metrics {
        gimbal::io::prepare_output_file(m)?;
    }
    if let Some(p) = &args.plot {
        gimbal::io::prepare_output_file(p)?;
    }
    closed_loop::run(&exp, &built, &args.out, args.metrics.as_deref(), args.plot.as_deref())
}

/// `--weights`: the scheduling rule of the FTB controller.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum WeightsArg {
    /// The polytope's exact convex weights.
    Exact,
    /// The paper's eqs 49-52 as printed.
    Paper,
}
