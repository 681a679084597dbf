//! `gimbal design`: FTB state-feedback synthesis (paper sec. 3), printed and written as JSON.

use gimbal::config::design::{DesignSetup, load_design};
use gimbal::error::Result;
use gimbal::synthesis::design_report;
use gimbal::tune::design_setup;
use std::fmt::Write as _;
use std::io::Write;
use std::path::PathBuf;

/// Design a finite-time bounded (FTB) gain-scheduled state feedback u = K(p) x by LMIs
///
/// Solves the paper's conditions (39)-(45) on the polytopic LPV model (eqs 23-34) and checks the
/// answer twice: the LMI layer's eigenvalue certificate, and an independent rebuild of every
/// condition from K_j = L_j X^-1. Without --config the paper's setting is used: Table 1,
/// c1 = 1, c2 = 165, T = 13 s, d = 1, R = I, omega_ax0 = omega_ay0 = 0.5 rad/s, the paper's LPV
/// form, and this project's documented choices theta = 20 deg, alpha = 0.2 1/s (the paper does not
/// state them). Modes: feasibility (the paper's), max-margin (LMI Lab feasp), min-c2 (ref. [23]:
/// smallest certified c2 with an alpha line search; set gain_bound), analysis (given gains, e.g.
/// the published eq 48). See examples/design-paper.toml and docs/synthesis.md.
///
/// Prints the vertex gains beside the published ones, every condition's margin, LMI Lab's tmin
/// (negative: strictly feasible) and the closed-loop eigenvalues; writes the design JSON (settings,
/// vertices, gains, certificate, solver report, spectra, warnings) if --out is given.
#[derive(clap::Args)]
pub struct Args {
    /// Design file (TOML); default: the paper's setting
    #[arg(long, value_name = "FILE.toml")]
    config: Option<PathBuf>,
    /// Output design JSON (its directory is created if missing; nothing is written on error)
    #[arg(long, value_name = "FILE.json")]
    out: Option<PathBuf>,
}

pub fn run(args: Args) -> Result<()> {
    if let Some(c) = &args.config {
        gimbal::io::note_input(c);
    }
    if let Some(out) = &args.out {
        gimbal::io::prepare_output_file(out)?;
    }
    let setup = match &args.config {
        Some(path) => load_design(path)?,
        None => DesignSetup::paper(),
    };
    if let Some(out) = &args.out {
        // again, now that the gimbal file the config names is read too
        gimbal::io::check_output_file(out)?;
    }
    let d = gimbal::progress::on_this_thread(|| design_setup(&setup))?;
    // One verdict with `gimbal verify`: over a theta range, its grid check must pass too.
    let grid = gimbal::verify::grid::confirm_certificate(&d)?;
    let json = d.to_json()?;
    let mut text = design_report(&setup, &d);
    if let Some(g) = grid {
        let _ = writeln!(
            text,
            "grid check (as `gimbal verify`): Theta(p) < 0 holds at all {} points of the box (worst margin {:.4e})",
            g.points, g.worst.lmi_margin
        );
    }
    if let Some(out) = &args.out {
        gimbal::io::write_atomic(out, json.as_bytes())?;
        let _ = writeln!(text, "wrote {}", out.display());
    }
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
    Ok(())
}
