//! The meter of a closed-loop run: the error integrals of eq 56, x'Rx of the true tracking state,
//! the disturbance energies against the certificate's budget (physical torques and the design
//! model's residual), scheduling and saturation counts, measured at every grid instant while the
//! loop integrates.

use super::{ClosedLoopState, ERR_INT, Experiment, Inputs, Point, plant_of};
use crate::control::{RateCommand, Schedule};
use crate::lpv::{LpvForm, SchedulingPoint};
use crate::metrics::{DisturbanceEnergy, EnergyAccumulator, ErrorAccumulator, FtbMetrics, Metrics};
use crate::model::{JointState, PSI_DOT, THETA, THETA_DOT, Torques};
use crate::synthesis::FtbDesign;
use nalgebra::{Matrix4, Matrix4x2, Vector4};

/// Running measurements over the integration steps.
pub(super) struct Meter<'a> {
    exp: &'a Experiment,
    r: Matrix4<f64>,
    pitch: ErrorAccumulator,
    yaw: ErrorAccumulator,
    max_xrx: (f64, f64),
    x0_rx0: Option<f64>,
    w_base: EnergyAccumulator,
    w_coulomb: EnergyAccumulator,
    w_cable: EnergyAccumulator,
    w_physical: EnergyAccumulator,
    w_residual: EnergyAccumulator,
    clamped: u64,
    checked: u64,
    undefined: u64,
    now: f64,
    saturated: u64,
    peak_torque: [f64; 2],
    /// The certificate's design model has valid parameters (checked once).
    model_valid: bool,
    /// The last design theta and its `(sin, cos)` where the design model is defined there.
    design_theta: (f64, Option<(f64, f64, Matrix4x2<f64>)>),
}

/// One recorded instant.
pub(super) struct Sample {
    pub(super) e: [f64; 2],
    pub(super) cmd: RateCommand,
    pub(super) u: Torques,
    pub(super) xrx: f64,
}

impl<'a> Meter<'a> {
    pub(super) fn new(exp: &'a Experiment) -> Self {
        Meter {
            exp,
            r: exp.certificate.as_ref().map(|c| c.r).unwrap_or_else(Matrix4::identity),
            pitch: ErrorAccumulator::default(),
            yaw: ErrorAccumulator::default(),
            max_xrx: (f64::NEG_INFINITY, 0.0),
            x0_rx0: None,
            w_base: EnergyAccumulator::default(),
            w_coulomb: EnergyAccumulator::default(),
            w_cable: EnergyAccumulator::default(),
            w_physical: EnergyAccumulator::default(),
            w_residual: EnergyAccumulator::default(),
            clamped: 0,
            checked: 0,
            undefined: 0,
            now: 0.0,
            saturated: 0,
            peak_torque: [0.0; 2],
            model_valid: exp
                .certificate
                .as_ref()
                .is_some_and(|c| crate::model::check_params(&c.model.params).is_ok()),
            design_theta: (f64::NAN, None),
        }
    }

    /// Measures the grid instant of `inp` with state x, the point's evaluation `pt`, the schedule
    /// the controller used (if any), raw controller torque `raw` and applied motor torque `u`.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn push(
        &mut self,
        inp: &Inputs,
        x: &ClosedLoopState,
        pt: &Point,
        schedule: Option<Schedule>,
        raw: &Torques,
        u: &Torques,
    ) -> Sample {
        let t = inp.t;
        self.now = t;
        let (cmd, cmd_dot) = (inp.cmd, inp.cmd_dot);
        let plant = plant_of(x);
        let w = &pt.w;
        let e = [cmd.omega_ey - w.omega_e.y, cmd.omega_ez - w.omega_e.z];
        self.pitch.push(t, e[0]);
        self.yaw.push(t, e[1]);
        let xt = Vector4::new(x[ERR_INT], -e[0], x[ERR_INT + 1], -e[1]);
        let xrx = (xt.transpose() * self.r * xt)[0];
        if self.x0_rx0.is_none() {
            self.x0_rx0 = Some(xrx);
        }
        if xrx > self.max_xrx.0 {
            self.max_xrx = (xrx, t);
        }
        if let Some(sch) = schedule {
            self.checked += 1;
            if sch.clamped {
                self.clamped += 1;
            }
        }
        if self.exp.hardware.motor_limit.saturated(raw) {
            self.saturated += 1;
        }
        self.peak_torque[0] = self.peak_torque[0].max(u.elevation.abs());
        self.peak_torque[1] = self.peak_torque[1].max(u.azimuth.abs());

        if let Some(cert) = &self.exp.certificate
            && self.disturbance(cert, &plant, inp, pt, u, &xt, &cmd_dot).is_none()
        {
            self.undefined += 1;
            for acc in [&mut self.w_base, &mut self.w_coulomb, &mut self.w_cable, &mut self.w_physical] {
                acc.gap();
            }
            self.w_residual.gap();
        }
        Sample { e, cmd, u: *u, xrx }
    }

    /// `(sin, cos)` of the design model's theta and its B there, remembered: a fixed-theta
    /// design's are constant.
    #[inline]
    fn design_trig(&mut self, cert: &FtbDesign, theta: f64) -> Option<(f64, f64, Matrix4x2<f64>)> {
        if self.design_theta.0.to_bits() != theta.to_bits() {
            let sc = crate::lpv::theta_defined(theta);
            self.design_theta = (theta, sc.map(|(s, c)| (s, c, cert.model.b_sc(s, c))));
        }
        self.design_theta.1
    }

    /// Adds the instant's disturbance to the energies; `None` where the design model is not defined.
    #[allow(clippy::too_many_arguments)]
    fn disturbance(
        &mut self,
        cert: &FtbDesign,
        plant: &JointState,
        inp: &Inputs,
        pt: &Point,
        u: &Torques,
        xt: &Vector4<f64>,
        cmd_dot: &RateCommand,
    ) -> Option<()> {
        if !self.model_valid {
            return None;
        }
        let t = self.now;
        let base = &inp.base;
        let w = &pt.w;
        let ([psi_dd, theta_dd], losses) = pt.acc;
        let (st, ct) = (pt.trig.sin_theta, pt.trig.cos_theta);
        let (sp, cp) = (pt.trig.sin_psi, pt.trig.cos_psi);
        // channel factor of a joint torque in the design model's w: the azimuth joint torque
        // reaches omega_ez as cos(theta)/Jbar, the Paper form's G has 1/Jbar
        let az_gain = match cert.model.form {
            LpvForm::Paper => ct,
            LpvForm::Derived => 1.0,
        };
        // the scheduling point of eqs 53-54 is the frame rates' (omega_ax, omega_ay)
        let spt = SchedulingPoint::new(w.omega_a.x, w.omega_a.y, plant[THETA]);
        let w_ax_dot_base = cp * base.omega_dot.x + sp * base.omega_dot.y;
        // the checks of LpvModel::base_disturbance and ::a, without the error messages; the
        // parameters were checked once (Meter::new)
        let finite = [spt.omega_ax, spt.omega_ay, base.omega.z, w_ax_dot_base].iter().all(|v| v.is_finite());
        if !(finite && plant[THETA].is_finite() && ct >= crate::lpv::MIN_COS_THETA) {
            return None;
        }
        let wb = cert.model.base_disturbance_sc(&spt, st, ct, base.omega.z, w_ax_dot_base);
        let wc = [losses.coulomb[0], az_gain * losses.coulomb[1]];
        let wk = [losses.cable[0], az_gain * losses.cable[1]];

        // residual: x' - A x - B u = G w along the run, with the true tracking state, on the design
        // model at the run's scheduling point clamped onto the design box
        let [ax, ay, th] = cert.polytope.bounds.sides();
        let dp = SchedulingPoint::new(
            spt.omega_ax.clamp(ax.0, ax.1),
            spt.omega_ay.clamp(ay.0, ay.1),
            spt.theta.clamp(th.0, th.1),
        );
        let (ds, dc, b) = self.design_trig(cert, dp.theta)?;
        let a = cert.model.a_sc(&dp, ds, dc);
        let g = b;
        let (w_ax, w_ay, w_az) = (w.omega_a.x, w.omega_a.y, w.omega_a.z);
        let (p_dot, q_dot, r_dot) = (base.omega_dot.x, base.omega_dot.y, base.omega_dot.z);
        let (psi_dot, theta_dot) = (plant[PSI_DOT], plant[THETA_DOT]);
        let w_ax_dot = cp * p_dot + sp * q_dot + psi_dot * w_ay;
        let w_ay_dot = -sp * p_dot + cp * q_dot - psi_dot * w_ax;
        let w_ey_dot = w_ay_dot + theta_dd;
        let w_ez_dot = ct * theta_dot * w_ax + st * w_ax_dot - st * theta_dot * w_az + ct * (r_dot + psi_dd);
        let xdot = Vector4::new(xt[1], w_ey_dot - cmd_dot.omega_ey, xt[3], w_ez_dot - cmd_dot.omega_ez);
        let res = xdot - a * xt - b * nalgebra::Vector2::new(u.elevation, u.azimuth);
        let wr = [res[1] / g[(1, 0)], res[3] / g[(3, 1)]];

        let sq = |a: f64, b: f64| a * a + b * b;
        self.w_base.push(t, sq(wb[0], wb[1]));
        self.w_coulomb.push(t, sq(wc[0], wc[1]));
        self.w_cable.push(t, sq(wk[0], wk[1]));
        self.w_physical.push(t, sq(wb[0] + wc[0] + wk[0], wb[1] + wc[1] + wk[1]));
        self.w_residual.push(t, sq(wr[0], wr[1]));
        Some(())
    }

    pub(super) fn finish(&self, duration: f64) -> Metrics {
        let ftb = self.exp.certificate.as_ref().map(|c| FtbMetrics {
            x0_rx0: self.x0_rx0.unwrap_or(0.0),
            c1_sq: c.c1 * c.c1,
            max_xrx: self.max_xrx.0,
            max_xrx_time: self.max_xrx.1,
            c2_sq: c.c2 * c.c2,
            w_energy: DisturbanceEnergy {
                base: self.w_base.finish(),
                coulomb: self.w_coulomb.finish(),
                cable: self.w_cable.finish(),
                physical: self.w_physical.finish(),
                residual: self.w_residual.finish(),
                d2: c.d * c.d,
                undefined_steps: self.undefined,
            },
        });
        Metrics {
            pitch: self.pitch.finish(),
            yaw: self.yaw.finish(),
            commanded: self.exp.command.commanded_channel(),
            ftb,
            schedule_clamped: self.clamped,
            schedule_checked: self.checked,
            saturated_steps: self.saturated,
            peak_torque: self.peak_torque,
            duration,
        }
    }
}
