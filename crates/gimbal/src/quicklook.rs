//! A quick look at one run (`gimbal simulate --plot FILE.svg`): the trajectory's main signals in
//! stacked panels, with a title naming the scenario, the gimbal and the controller.
//!
//! Open loop: the LOS rates omega_ey, omega_ez (deg/s), then the joint angles psi, theta (deg).
//! Closed loop: the commands and LOS rates (deg/s), the tracking errors e_y, e_z (deg/s), the
//! motor torques (N m).

use crate::error::{Error, Result};
use crate::report::plot::{Dash, Figure, PALETTE, Panel, Series};
use crate::sim::{ClosedLoopTrajectory, Trajectory};
use std::path::Path;

fn deg(v: &[f64]) -> Vec<f64> {
    v.iter().map(|x| x.to_degrees()).collect()
}

fn render(fig: &Figure) -> Result<String> {
    fig.to_svg().map(|s| s.markup).map_err(|e| Error::Numerical(format!("cannot draw the figure: {}", e.0)))
}

/// The figure of an open-loop trajectory. `title` names the run (scenario, gimbal).
pub fn open_loop_figure(tr: &Trajectory, title: &str) -> Figure {
    let t = tr.t.clone();
    let rates = Panel::new("line-of-sight rates", "time (s)", "rate (deg/s)")
        .series(Series::new("omega_ey (pitch)", t.clone(), deg(&tr.w_ey)).color(PALETTE[0]))
        .series(Series::new("omega_ez (yaw)", t.clone(), deg(&tr.w_ez)).color(PALETTE[1]).dash(Dash::Dashed));
    let angles = Panel::new("joint angles", "time (s)", "angle (deg)")
        .series(Series::new("psi (azimuth)", t.clone(), deg(&tr.psi)).color(PALETTE[2]))
        .series(Series::new("theta (elevation)", t, deg(&tr.theta)).color(PALETTE[3]).dash(Dash::Dashed));
    Figure::stacked(title, vec![rates, angles]).share_x().size(960, 300)
}

/// The figure of a closed-loop trajectory. `title` names the run (scenario, gimbal, controller).
pub fn closed_loop_figure(tr: &ClosedLoopTrajectory, title: &str) -> Figure {
    let p = &tr.plant;
    let t = p.t.clone();
    let rates = Panel::new("commands and line-of-sight rates", "time (s)", "rate (deg/s)")
        .series(Series::new("cmd pitch", t.clone(), deg(&tr.cmd_y)).color(PALETTE[6]).dash(Dash::Dotted))
        .series(Series::new("omega_ey (pitch)", t.clone(), deg(&p.w_ey)).color(PALETTE[0]))
        .series(Series::new("cmd yaw", t.clone(), deg(&tr.cmd_z)).color(PALETTE[4]).dash(Dash::Dotted))
        .series(Series::new("omega_ez (yaw)", t.clone(), deg(&p.w_ez)).color(PALETTE[1]).dash(Dash::Dashed));
    let errors = Panel::new("tracking errors (command - true rate)", "time (s)", "error (deg/s)")
        .series(Series::new("e_y (pitch)", t.clone(), deg(&tr.e_y)).color(PALETTE[0]))
        .series(Series::new("e_z (yaw)", t.clone(), deg(&tr.e_z)).color(PALETTE[1]).dash(Dash::Dashed));
    let torques = Panel::new("motor torques", "time (s)", "torque (N m)")
        .series(Series::new("T_el", t.clone(), tr.u_el.clone()).color(PALETTE[2]))
        .series(Series::new("T_az", t, tr.u_az.clone()).color(PALETTE[3]).dash(Dash::Dashed));
    Figure::stacked(title, vec![rates, errors, torques]).share_x().size(960, 260)
}

/// Renders `fig` and writes it to `path` atomically.
pub fn write_svg(fig: &Figure, path: &Path) -> Result<()> {
    let svg = render(fig)?;
    crate::io::write_atomic(path, svg.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Effects, Gimbal, GimbalParams, JointState};
    use crate::sim::{BaseMotion, Scenario, Timing, TorqueProfile, simulate};

    #[test]
    fn open_loop_figure_draws_both_panels() {
        let s = Scenario {
            name: "t".into(),
            timing: Timing::new(0.1, 1e-3, 1).unwrap(),
            gimbal: Gimbal::new(GimbalParams::paper(), Effects::all()),
            initial: JointState::new(0.0, 0.1, 0.0, 0.0),
            base: BaseMotion::still(),
            torque: TorqueProfile::zero(),
        };
        let tr = simulate(&s).unwrap();
        let svg = render(&open_loop_figure(&tr, "t: paper gimbal")).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("joint angles") && svg.contains("t: paper gimbal"));
    }
}
