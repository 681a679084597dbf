//! Figures in the manner of the paper's Figs. 3-5, plus the FTB state against its bound.
//!
//! Built from recorded time series only (SI units in, degrees out), so they do not depend on how
//! the runs were made.

use super::paper_results::{Ctl, Exp};
use crate::report::plot::{Dash, Figure, GREY, Legend, PALETTE, Panel, Range, Rgb, Series};

/// The recorded signals of one closed-loop run that the figures use (SI units).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Traces<'a> {
    /// Time, s.
    pub t: &'a [f64],
    /// The command on the tracking channel, rad/s.
    pub command: &'a [f64],
    /// The joint angle of the commanded axis (theta in the pitch experiment, psi in the yaw
    /// one), rad.
    pub joint_angle: &'a [f64],
    /// The tracking error (commanded channel), rad/s.
    pub tracking: &'a [f64],
    /// The coupling error (the channel commanded to zero), rad/s.
    pub coupling: &'a [f64],
    /// x'Rx of the true tracking state.
    pub xrx: &'a [f64],
}

/// Colour of each controller, the same in every figure.
pub(crate) fn color(c: Ctl) -> Rgb {
    match c {
        Ctl::Pi => PALETTE[1],
        Ctl::PiMatched => PALETTE[2],
        Ctl::Ftb => PALETTE[0],
        Ctl::FtbEq48 => PALETTE[3],
    }
}

fn dash(c: Ctl) -> Dash {
    match c {
        Ctl::PiMatched => Dash::Dashed,
        _ => Dash::Solid,
    }
}

fn deg(v: &[f64]) -> Vec<f64> {
    v.iter().map(|x| x.to_degrees()).collect()
}

/// The integral of `v` over `t` by the trapezoid rule, starting at zero.
fn cumulative(t: &[f64], v: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(v.len());
    let mut acc = 0.0;
    for i in 0..v.len().min(t.len()) {
        if i > 0 {
            acc += 0.5 * (t[i] - t[i - 1]) * (v[i] + v[i - 1]);
        }
        out.push(acc);
    }
    out
}

/// The largest |integral of the command - joint angle| of a run, rad, and when it occurs, s.
pub(crate) fn angle_lag(tr: &Traces<'_>) -> (f64, f64) {
    let commanded = cumulative(tr.t, tr.command);
    let mut best = (0.0, 0.0);
    for ((c, a), t) in commanded.iter().zip(tr.joint_angle).zip(tr.t) {
        if (c - a).abs() > best.0 {
            best = ((c - a).abs(), *t);
        }
    }
    best
}

/// Fig. 3: the rate command and the corresponding framework angle of one experiment, with the
/// joint angle of the FTB run.
pub(crate) fn command(exp: Exp, ftb: &Traces<'_>) -> Figure {
    let axis = exp.tracking_channel();
    let joint = match exp {
        Exp::Pitch => "theta",
        Exp::Yaw => "psi",
    };
    let rate = Panel::new(format!("(a) commanded {axis} line-of-sight rate"), "time (s)", "rate (deg/s)")
        .series(Series::new("command", ftb.t.to_vec(), deg(ftb.command)).color(PALETTE[6]))
        .y_range(Range::Symmetric)
        .legend(Legend::Hidden);
    let angle = Panel::new(format!("(b) framework angle ({joint})"), "time (s)", "angle (deg)")
        .series(
            Series::new("integral of the command", ftb.t.to_vec(), deg(&cumulative(ftb.t, ftb.command)))
                .color(PALETTE[6]),
        )
        .series(
            Series::new(format!("{joint}, FTB run"), ftb.t.to_vec(), deg(ftb.joint_angle))
                .color(color(Ctl::Ftb))
                .dash(Dash::Dashed),
        );
    Figure::stacked("", vec![rate, angle]).share_x().size(960, 300)
}

/// Figs. 4-5: the tracking and coupling errors of one experiment, every controller (the paper's
/// parts, then `others`, the study's other controllers, dotted), in deg/s.
/// Panel order as in the paper: Fig. 4 has (a) pitch tracking, (b) yaw coupling; Fig. 5 has (a)
/// pitch coupling, (b) yaw tracking.
pub(crate) fn errors(exp: Exp, runs: &[(Ctl, Traces<'_>)], others: &[(String, Traces<'_>)]) -> Figure {
    let panel = |title: String, pick: &dyn Fn(&Traces<'_>) -> Vec<f64>| {
        let mut p = Panel::new(title, "time (s)", "error (deg/s)").y_range(Range::Symmetric);
        // Draw the largest first so the smaller errors stay visible on top.
        for c in [Ctl::Pi, Ctl::FtbEq48, Ctl::PiMatched, Ctl::Ftb] {
            if let Some((_, tr)) = runs.iter().find(|(k, _)| *k == c) {
                p = p.series(Series::new(c.label(), tr.t.to_vec(), pick(tr)).color(color(c)).dash(dash(c)));
            }
        }
        for (k, (name, tr)) in others.iter().enumerate() {
            let c = PALETTE[(4 + k) % PALETTE.len()];
            p = p.series(Series::new(name.as_str(), tr.t.to_vec(), pick(tr)).color(c).dash(Dash::Dotted));
        }
        p
    };
    let tracking = |tr: &Traces<'_>| deg(tr.tracking);
    let coupling = |tr: &Traces<'_>| deg(tr.coupling);
    let panels = match exp {
        Exp::Pitch => vec![
            panel("(a) pitch tracking error".into(), &tracking),
            panel("(b) yaw coupling error".into(), &coupling),
        ],
        Exp::Yaw => vec![
            panel("(a) pitch coupling error".into(), &coupling),
            panel("(b) yaw tracking error".into(), &tracking),
        ],
    };
    Figure::stacked("", panels).share_x().size(960, 320)
}

/// The FTB runs' x'Rx over time on a log scale, against the bound c2^2.
pub(crate) fn state_bound(runs: &[(String, Traces<'_>)], c2: f64) -> Figure {
    let t_end = runs.iter().filter_map(|(_, tr)| tr.t.last().copied()).fold(0.0, f64::max);
    let mut p = Panel::new("", "time (s)", "log10 of x'Rx").x_range(Range::Fixed(0.0, t_end.max(1e-9)));
    for (k, (name, tr)) in runs.iter().enumerate() {
        // log10 of zero (the initial state) is not finite: the plot skips it; say why instead of
        // letting a note about non-finite points surprise the reader.
        let y: Vec<f64> = tr.xrx.iter().map(|v| if *v > 0.0 { v.log10() } else { f64::NAN }).collect();
        let (t, y): (Vec<f64>, Vec<f64>) =
            tr.t.iter().zip(y).filter(|(_, y)| y.is_finite()).map(|(t, y)| (*t, y)).unzip();
        let color = [PALETTE[0], PALETTE[5], PALETTE[3], PALETTE[1]][k % 4];
        p = p.series(Series::new(name.clone(), t, y).color(color));
    }
    let p = p.hline((c2 * c2).log10(), format!("c2\u{b2} = {}", crate::report::sig_trim(c2 * c2, 5)), GREY);
    Figure::stacked("", vec![p]).size(960, 340)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cumulative_integrates() {
        let t = [0.0, 1.0, 2.0];
        assert_eq!(cumulative(&t, &[1.0, 1.0, 3.0]), vec![0.0, 1.0, 3.0]);
    }
}
