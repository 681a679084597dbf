//! `gimbal export`: a design as a C99 module and a no_std Rust crate, with golden vectors.

use gimbal::config::scenario::experiment_named;
use gimbal::control::ControllerSpec;
use gimbal::error::Result;
use gimbal::export::{ExportOptions, Precision, export};
use std::io::Write;
use std::path::PathBuf;

/// Export a certified design as deployable code: a C99 module and a no_std Rust crate
///
/// Writes DIR/c/gimbal_controller.{h,c} (C99, no dynamic memory, no library calls), DIR/rust/ (a
/// #![no_std] crate without alloc, whose tests replay the golden vectors) and DIR/vectors.csv
/// (inputs and outputs of the controller at every sample of a sampled-data closed-loop run, as
/// `gimbal simulate --sample-rate-hz` runs it). In f64 the exported code is the simulator's
/// controller bit for bit. The control law, op counts and sizes are in the header comment and in
/// docs/export.md. A new DIR appears complete or not at all.
#[derive(clap::Args)]
pub struct Args {
    /// Design file (JSON, as `gimbal design --out` writes it; its certificate is re-verified)
    #[arg(long, value_name = "FILE.json")]
    design: PathBuf,
    /// Controller sample rate, Hz (one step call per sample)
    #[arg(long, value_name = "HZ", allow_hyphen_values = true)]
    sample_rate_hz: f64,
    /// Output directory (created; an existing directory gets its files replaced)
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Arithmetic of the exported code
    #[arg(long, value_name = "P", default_value = "f64", value_parser = ["f64", "f32"])]
    precision: String,
    /// Which controller: the design's gain-scheduled state feedback (`ftb`, the default unless the
    /// scenario's [controller] gives a kind), a PI (`pi`: the scenario's kp and zero, else the
    /// paper's eq 55) or a PI matched to the design
    #[arg(long, value_name = "KIND", value_parser = crate::controller_kinds())]
    controller: Option<String>,
    /// The closed-loop run the golden vectors come from: a built-in experiment (paper-pitch,
    /// paper-yaw) or a scenario file, whose [controller] (kind, kp, zero, weights) is the one
    /// exported unless --controller says otherwise
    #[arg(long, value_name = "NAME|FILE.toml", default_value = "paper-pitch")]
    scenario: PathBuf,
    /// Torque limit, N m: one value for both axes or EL,AZ. Saturation with anti-windup
    /// (conditional integration). Default: the design's budget.torque_max_nm, else none
    #[arg(long, value_name = "NM[,NM]", value_delimiter = ',', num_args = 1..=2)]
    torque_max: Option<Vec<f64>>,
    /// Gyro range, deg/s: a reading beyond it (or NaN, inf) is a fault (zero torque, state held)
    #[arg(long, value_name = "DEG_S", default_value_t = 2000.0)]
    gyro_range_deg_s: f64,
}

pub fn run(args: Args) -> Result<()> {
    gimbal::io::check_output_tree(&args.out)?;
    let design = gimbal::config::design::read_design_json(&args.design)?;
    let Some((mut experiment, file_spec)) = experiment_named(&args.scenario, true)? else {
        unreachable!("a required experiment is given or refused")
    };
    let spec = match args.controller.as_deref().map(crate::controller_kind).transpose()? {
        Some(kind) => file_spec.as_kind(kind),
        None => file_spec,
    };
    let controller_name = spec.kind.unwrap_or(gimbal::control::ControllerKind::Ftb).name();
    if !args.scenario.exists() {
        // a built-in experiment runs on the design's own gimbal (as in a study)
        experiment.scenario.gimbal.params = design.settings.gimbal_params.clone();
        experiment.check()?;
    }
    let opts = ExportOptions {
        sample_rate_hz: args.sample_rate_hz,
        precision: Precision::parse(&args.precision)
            .map_err(|e| crate::flag_named(e, &[("precision", "--precision")]))?,
        controller: ControllerSpec { sample_rate_hz: None, ..spec },
        design_file: Some(args.design.clone()),
        torque_max: args.torque_max.as_ref().map(|v| [v[0], *v.last().unwrap_or(&v[0])]),
        gyro_max: Some(args.gyro_range_deg_s.to_radians()),
    };
    let e = export(&design, &experiment, &opts)
        .map_err(|e| crate::flag_named(e, &[("sample_rate_hz", "--sample-rate-hz")]))?;
    e.write(&args.out)?;
    let s = &e.summary;
    let mut so = std::io::stdout().lock();
    let _ = writeln!(
        so,
        "exported `{}` ({}, {} Hz) to {}: {} golden vectors from {}; per step {} mul, {} add, {} div, {} cmp; \
         state {} B, constants {} B",
        controller_name,
        args.precision,
        args.sample_rate_hz,
        args.out.display(),
        s.rows,
        s.experiment,
        s.ops.mul,
        s.ops.add,
        s.ops.div,
        s.ops.cmp,
        s.state_bytes,
        s.constant_bytes
    );
    let rho = s.vertices.iter().map(|v| v.spectral_radius).fold(0.0, f64::max);
    let _ = writeln!(
        so,
        "  sampled closed loop of the design model: spectral radius {rho:.6} at the worst of {} vertices; lowest \
         allowed rate {:.2} Hz",
        s.vertices.len(),
        s.min_rate_hz
    );
    let limit = match &s.torque_limit {
        Some((t, from)) => format!("torque limit {} / {} N m ({from}), conditional integration", t[0], t[1]),
        None => "no torque limit".to_string(),
    };
    let c = &s.corners;
    let _ = writeln!(
        so,
        "  {limit}; gyro range {} rad/s; vectors: {} rows of the run, {} corner rows ({} saturated, {} clamped, {} \
         faults, {} resets)",
        gimbal::report::sig(s.gyro_max, 6),
        s.run_rows,
        s.rows - s.run_rows,
        c.saturated,
        c.clamped,
        c.faults,
        c.resets
    );
    if let (Some((dev, peak)), Some(change)) = (s.f32_deviation, s.f32_metrics_change) {
        let _ = writeln!(
            so,
            "  f32: max |u_f32 - u_f64| = {dev:.3e} N m (peak |u| {peak:.4} N m); closed-loop metrics change by \
             {change:.3e} (relative)"
        );
    }
    Ok(())
}
