//! A specification in engineering terms: the disturbance budget `d^2` derived from physical bounds,
//! and the state weight `R` and `c2` derived from a peak-error tolerance (issue #10, item 1).
//!
//! **Budget.** The design model lumps into `w` everything that `x_dot = A(p) x + B u` does not
//! explain along a run: Coulomb friction, the cable restraint, the base motion's torque, the
//! command's own dynamics, and the model's residual (the neglected `D(x)`, the elevation and
//! scheduling point differing from the design box, the azimuth torque reaching `omega_ez` through
//! `cos(theta)/Jbar(theta)` rather than the design model's `B`). The simulation measures exactly
//! that `w` (`w_energy.residual` of a run). [`derive_budget`] bounds its peak per channel over
//! every state the [`PhysicalBounds`] allow, `|w_i(t)| <= b_i`, so that `int_0^T w'w dt <=
//! T (b_el^2 + b_az^2) = d^2` for every run within the bounds.
//!
//! How the peak is bounded, per elevation theta on a grid of the run's elevation range
//! (`docs/synthesis.md`, section "A specification in engineering terms"):
//!
//! * the terms affine and separable in one bounded variable (the Coulomb and cable torques, the
//!   motor torques, the base accelerations, the command accelerations) add `|coefficient| x bound`
//!   exactly;
//! * the rest is a polynomial of degree two in the base rates, the commands and the LOS-rate
//!   errors; its largest magnitude is taken over the 3^7 points {-bound, 0, +bound} of those seven
//!   variables (exact for the multi-affine part; the tests check random interior points against it).
//!
//! The LOS-rate errors are bounded by the peak-error tolerance: while the certificate holds,
//! `x'Rx <= c2^2` keeps `|e_i| <= tolerance_i`, so the bound on w holds, so the certificate holds
//! (a continuity argument on the first time the tolerance would be reached).
//!
//! **Tolerance.** `R = c2^2 diag(1/I_y^2, 1/E_y^2, 1/I_z^2, 1/E_z^2)` with `c2 = 1`: then
//! `x'Rx <= c2^2` gives `|e_y| <= c2 sqrt((R^-1)_22) = E_y` (and the same for z, and the integral
//! states within `I_y`, `I_z`). [`guaranteed_peak`] gives this bound for any certificate.

use crate::error::{Error, Result};
use crate::lpv::{LpvModel, SchedulingBox, SchedulingPoint};
use crate::model::{BaseSample, Effects, Gimbal, JointState, Torques};
use nalgebra::{DMatrix, Vector3, Vector4};
use serde::{Deserialize, Serialize};

/// The physical bounds a disturbance budget is derived from (SI units).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhysicalBounds {
    /// Coulomb friction level per joint (elevation, azimuth), N m.
    pub coulomb: [f64; 2],
    /// Cable restraint stiffness per joint (elevation, azimuth), N m/rad (torque `-k angle`).
    pub cable: [f64; 2],
    /// The elevation joint angles the runs stay within, `[min, max]`, rad.
    pub elevation: [f64; 2],
    /// The azimuth joint angles the runs stay within, `[min, max]`, rad.
    pub azimuth: [f64; 2],
    /// Amplitude bound of each base rate `(p, q, r)`, rad/s.
    pub base_rate: [f64; 3],
    /// The highest frequency in the base motion, Hz: with Bernstein's inequality the base
    /// accelerations are at most `2 pi f` times the rate bounds.
    pub base_frequency: f64,
    /// Bound on the LOS rate commands `(|cmd_ey|, |cmd_ez|)`, rad/s.
    pub command_rate: [f64; 2],
    /// Bound on their derivatives, rad/s^2.
    pub command_accel: [f64; 2],
    /// The motors' peak torques (elevation, azimuth), N m.
    pub torque_max: [f64; 2],
}

impl PhysicalBounds {
    /// Checks every value; errors name the design file's `budget.` fields.
    pub(crate) fn validate(&self) -> Result<()> {
        let nonneg = |f: &str, v: &[f64]| -> Result<()> {
            match v.iter().find(|x| !(x.is_finite() && **x >= 0.0)) {
                Some(x) => Err(Error::input(
                    None,
                    f,
                    format!("every entry must be a finite number >= 0, got {}", as_written(f, *x)),
                )),
                None => Ok(()),
            }
        };
        nonneg("budget.coulomb_nm", &self.coulomb)?;
        nonneg("budget.cable_nm_per_rad", &self.cable)?;
        nonneg("budget.base_rate_deg_s", &self.base_rate)?;
        nonneg("budget.base_frequency_hz", &[self.base_frequency])?;
        nonneg("budget.command_rate_deg_s", &self.command_rate)?;
        nonneg("budget.command_accel_deg_s2", &self.command_accel)?;
        nonneg("budget.torque_max_nm", &self.torque_max)?;
        for (f, r) in [("budget.elevation_deg", self.elevation), ("budget.azimuth_deg", self.azimuth)] {
            if !(r[0].is_finite() && r[1].is_finite() && r[0] <= r[1]) {
                return Err(Error::input(
                    None,
                    f,
                    format!(
                        "must be [min, max] with min <= max, got [{}, {}]",
                        as_written(f, r[0]),
                        as_written(f, r[1])
                    ),
                ));
            }
        }
        if self.elevation[0].cos() < crate::lpv::MIN_COS_THETA
            || self.elevation[1].cos() < crate::lpv::MIN_COS_THETA
            || self.elevation[0].abs() >= std::f64::consts::FRAC_PI_2
            || self.elevation[1].abs() >= std::f64::consts::FRAC_PI_2
        {
            return Err(Error::input(
                None,
                "budget.elevation_deg",
                "must lie strictly inside (-90, 90) deg: the design model divides by cos(theta)",
            ));
        }
        Ok(())
    }
}

/// A value of field `f` as the design file wrote it, for messages: the `_deg` fields (held in rad
/// here) back in degrees, the file's unit, with enough digits to read as typed.
fn as_written(f: &str, x: f64) -> String {
    let shown = if f.contains("_deg") { x.to_degrees() } else { x };
    if shown.is_finite() { crate::format::sig_trim(shown, 10) } else { format!("{shown}") }
}

/// A peak-error tolerance per channel (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tolerance {
    /// The largest LOS-rate error allowed, `(|e_y|, |e_z|)`, rad/s.
    pub peak_error: [f64; 2],
    /// The largest integral of the error allowed, rad.
    pub integral: [f64; 2],
}

impl Tolerance {
    /// The `c2` a tolerance design uses: the ellipsoid `x'Rx <= 1`.
    pub(crate) const C2: f64 = 1.0;

    /// `R = c2^2 diag(1/I_y^2, 1/E_y^2, 1/I_z^2, 1/E_z^2)` with `c2 = `[`Tolerance::C2`].
    pub(crate) fn weight(&self) -> DMatrix<f64> {
        let c2 = Self::C2;
        let [ey, ez] = self.peak_error;
        let [iy, iz] = self.integral;
        DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![
            (c2 / iy).powi(2),
            (c2 / ey).powi(2),
            (c2 / iz).powi(2),
            (c2 / ez).powi(2),
        ]))
    }

    /// Checks every value; errors name the design file's `tolerance.` fields.
    pub(crate) fn validate(&self) -> Result<()> {
        for (f, v) in
            [("tolerance.peak_error_deg_s", self.peak_error), ("tolerance.integral_deg", self.integral)]
        {
            if let Some(x) = v.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
                return Err(Error::input(
                    None,
                    f,
                    format!("every entry must be a finite number > 0, got {}", as_written(f, *x)),
                ));
            }
        }
        Ok(())
    }
}

/// The peak LOS-rate errors `(|e_y|, |e_z|)` (rad/s) that `x'Rx <= c2^2` guarantees:
/// `c2 sqrt((R^-1)_22)` and `c2 sqrt((R^-1)_44)` (the largest `|x_2|`, `|x_4|` on the ellipsoid).
pub(crate) fn guaranteed_peak(r: &DMatrix<f64>, c2: f64) -> [f64; 2] {
    match r.clone().try_inverse() {
        Some(ri) => [c2 * ri[(1, 1)].max(0.0).sqrt(), c2 * ri[(3, 3)].max(0.0).sqrt()],
        None => [f64::INFINITY; 2],
    }
}

impl super::FtbDesign {
    /// The peak LOS-rate errors `(|e_y|, |e_z|)`, rad/s, that this design's certificate guarantees
    /// while its hypotheses hold (`guaranteed_peak` with its R and c2).
    pub fn guaranteed_peak(&self) -> [f64; 2] {
        guaranteed_peak(&DMatrix::from_fn(4, 4, |i, j| self.r[(i, j)]), self.c2)
    }
}

/// One cause's share of the budget.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BudgetTerm {
    /// `coulomb`, `cable`, `base`, `command` or `model`.
    pub cause: String,
    /// Its share of the peak bound per channel (elevation, azimuth), N m.
    pub peak: [f64; 2],
    /// `T |peak|^2`: the energy it alone could put into w, N^2 m^2 s.
    pub energy: f64,
    /// What it holds.
    pub what: String,
}

/// A disturbance budget: how `d^2` was made up.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DisturbanceBudget {
    /// The physical bounds it was derived from.
    pub bounds: PhysicalBounds,
    /// The horizon T, s.
    #[serde(rename = "T")]
    pub t: f64,
    /// The LOS-rate error bound used for the residual, rad/s (the tolerance).
    pub error_bound: [f64; 2],
    /// The shares, in the order coulomb, cable, base, command, model.
    pub terms: Vec<BudgetTerm>,
    /// The peak bound per channel, the sum of the shares, N m.
    pub peak: [f64; 2],
    /// `T (peak_el^2 + peak_az^2)`, N^2 m^2 s.
    pub d2: f64,
    /// `sqrt(d2)`.
    pub d: f64,
    /// The channels of w: the design model's G (torques at the joints, G = B).
    pub g: String,
}

/// Number of elevation grid points of [`derive_budget`] (plus the design elevations).
const THETA_GRID: usize = 61;

/// Evaluates the design model's residual w (both channels, N m), as the simulation measures it
/// (`sim::closed_loop`), at one instant: joint azimuth 0 (the frame where `omega_ax = p`,
/// `omega_ay = q`), elevation `theta`, base rates `wb`, accelerations `wb_dot`, LOS-rate errors
/// `x = (x2, x4)`, commands `cmd` and their derivatives `cmd_dot`, motor torques `u`; no Coulomb
/// friction and no cable (their shares are added apart).
#[allow(clippy::too_many_arguments)]
pub(crate) fn residual_at(
    gimbal: &Gimbal,
    model: &LpvModel,
    design_box: &SchedulingBox,
    theta: f64,
    wb: [f64; 3],
    wb_dot: [f64; 3],
    x: [f64; 2],
    cmd: [f64; 2],
    cmd_dot: [f64; 2],
    u: [f64; 2],
) -> [f64; 2] {
    let (s, c) = theta.sin_cos();
    let (w_ax, w_ay, r) = (wb[0], wb[1], wb[2]);
    let (w_ey, w_ez) = (x[0] + cmd[0], x[1] + cmd[1]);
    let theta_dot = w_ey - w_ay;
    let w_az = (w_ez - s * w_ax) / c;
    let psi_dot = w_az - r;
    let js = JointState::new(0.0, theta, psi_dot, theta_dot);
    let base = BaseSample { omega: Vector3::from(wb), omega_dot: Vector3::from(wb_dot) };
    let torques = Torques { elevation: u[0], azimuth: u[1] };
    let ([psi_dd, theta_dd], _) = gimbal.accelerations(&js, &base, &torques);
    let w_ax_dot = wb_dot[0] + psi_dot * w_ay;
    let w_ay_dot = wb_dot[1] - psi_dot * w_ax;
    let w_ey_dot = w_ay_dot + theta_dd;
    let w_ez_dot = c * theta_dot * w_ax + s * w_ax_dot - s * theta_dot * w_az + c * (wb_dot[2] + psi_dd);
    let [ax, ay, th] = design_box.sides();
    let dp = SchedulingPoint::new(w_ax.clamp(ax.0, ax.1), w_ay.clamp(ay.0, ay.1), theta.clamp(th.0, th.1));
    let (ds, dc) = dp.theta.sin_cos();
    let a = model.a_sc(&dp, ds, dc);
    let b = model.b_sc(ds, dc);
    let xt = Vector4::new(0.0, x[0], 0.0, x[1]);
    let xdot = Vector4::new(x[0], w_ey_dot - cmd_dot[0], x[1], w_ez_dot - cmd_dot[1]);
    let res = xdot - a * xt - b * nalgebra::Vector2::new(u[0], u[1]);
    [res[1] / b[(1, 0)], res[3] / b[(3, 1)]]
}

/// The coefficients with which a joint torque (Coulomb, cable) on (elevation, azimuth) reaches the
/// residual's channels at elevation theta: 1 on elevation, `cos(theta) / (Jbar(theta) B_az)` on
/// azimuth (the motor torque reaches omega_ez the same way; B at the design elevation).
fn joint_torque_gain(model: &LpvModel, design_box: &SchedulingBox, theta: f64) -> [f64; 2] {
    let p = &model.params;
    let th = design_box.theta;
    let td = theta.clamp(th.min, th.max);
    let (ds, dc) = td.sin_cos();
    let b = model.b_sc(ds, dc);
    let (s, c) = theta.sin_cos();
    [1.0 / (p.inner.yy * b[(1, 0)]), c / (p.jbar_az_sc(s, c) * b[(3, 1)])]
}

/// Derives the disturbance budget (see the module documentation). `error_bound` bounds the
/// LOS-rate errors `(|e_y|, |e_z|)`, rad/s (the tolerance, or what the specification's c2 and R
/// guarantee); `t` is the horizon, s.
pub(crate) fn derive_budget(
    model: &LpvModel,
    design_box: &SchedulingBox,
    bounds: &PhysicalBounds,
    t: f64,
    error_bound: [f64; 2],
) -> Result<DisturbanceBudget> {
    bounds.validate()?;
    crate::model::check_params(&model.params)?;
    if let Some(e) = error_bound.iter().find(|e| !(e.is_finite() && **e >= 0.0)) {
        return Err(Error::input(
            None,
            "tolerance.peak_error_deg_s",
            format!("the LOS-rate error bound must be finite and >= 0, got {e} rad/s"),
        ));
    }
    let gimbal =
        Gimbal::new(model.params.clone(), Effects { coulomb: false, cable: false, ..Effects::all() });
    let b = bounds;
    // omega_ax, omega_ay are (p, q) rotated by psi: both within the norm of (p, q).
    let wa = b.base_rate[0].hypot(b.base_rate[1]);
    let wr = b.base_rate[2];
    let tau = std::f64::consts::TAU * b.base_frequency;
    let (acc_a, acc_r) = (tau * wa, tau * wr);
    let mut thetas: Vec<f64> = (0..THETA_GRID)
        .map(|k| b.elevation[0] + (b.elevation[1] - b.elevation[0]) * k as f64 / (THETA_GRID - 1) as f64)
        .collect();
    let th = design_box.theta;
    thetas.extend([th.min, th.max].into_iter().filter(|v| (b.elevation[0]..=b.elevation[1]).contains(v)));

    let levels = |v: f64| [-v, 0.0, v];
    let (mut base_max, mut cmd_max, mut full_max) = ([0.0f64; 2], [0.0f64; 2], [0.0f64; 2]);
    let (mut coul, mut cable) = ([0.0f64; 2], [0.0f64; 2]);
    let angle_max =
        [b.elevation[0].abs().max(b.elevation[1].abs()), b.azimuth[0].abs().max(b.azimuth[1].abs())];
    for &theta in &thetas {
        let f = |wb: [f64; 3], wbd: [f64; 3], x: [f64; 2], cmd: [f64; 2], cmdd: [f64; 2], u: [f64; 2]| {
            residual_at(&gimbal, model, design_box, theta, wb, wbd, x, cmd, cmdd, u)
        };
        let z2 = [0.0; 2];
        let z3 = [0.0; 3];
        let f0 = f(z3, z3, z2, z2, z2, z2);
        // separable affine terms: |coefficient| x bound, the coefficient by a unit difference
        let sep = |g: &dyn Fn(f64) -> [f64; 2], bound: f64| -> [f64; 2] {
            if bound == 0.0 {
                return [0.0; 2];
            }
            let v = g(1.0);
            [(v[0] - f0[0]).abs() * bound, (v[1] - f0[1]).abs() * bound]
        };
        let add = |a: [f64; 2], c: [f64; 2]| [a[0] + c[0], a[1] + c[1]];
        let acc_base = [
            sep(&|s| f(z3, [s, 0.0, 0.0], z2, z2, z2, z2), acc_a),
            sep(&|s| f(z3, [0.0, s, 0.0], z2, z2, z2, z2), acc_a),
            sep(&|s| f(z3, [0.0, 0.0, s], z2, z2, z2, z2), acc_r),
        ]
        .into_iter()
        .fold([0.0; 2], add);
        let acc_cmd = add(
            sep(&|s| f(z3, z3, z2, z2, [s, 0.0], z2), b.command_accel[0]),
            sep(&|s| f(z3, z3, z2, z2, [0.0, s], z2), b.command_accel[1]),
        );
        let torque = add(
            sep(&|s| f(z3, z3, z2, z2, z2, [s, 0.0]), b.torque_max[0]),
            sep(&|s| f(z3, z3, z2, z2, z2, [0.0, s]), b.torque_max[1]),
        );
        // the polynomial part over {-v, 0, v}^7, three nested sets of variables
        let (mut pb, mut pc, mut pf) = ([0.0f64; 2], [0.0f64; 2], [0.0f64; 2]);
        for p in levels(wa) {
            for q in levels(wa) {
                for r in levels(wr) {
                    for cy in levels(b.command_rate[0]) {
                        for cz in levels(b.command_rate[1]) {
                            for ey in levels(error_bound[0]) {
                                for ez in levels(error_bound[1]) {
                                    let v = f([p, q, r], z3, [ey, ez], [cy, cz], z2, z2);
                                    let m = [v[0].abs(), v[1].abs()];
                                    let is_base = cy == 0.0 && cz == 0.0 && ey == 0.0 && ez == 0.0;
                                    let is_cmd = ey == 0.0 && ez == 0.0;
                                    for i in 0..2 {
                                        if is_base {
                                            pb[i] = pb[i].max(m[i]);
                                        }
                                        if is_cmd {
                                            pc[i] = pc[i].max(m[i]);
                                        }
                                        pf[i] = pf[i].max(m[i]);
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
        let g = joint_torque_gain(model, design_box, theta);
        for i in 0..2 {
            base_max[i] = base_max[i].max(pb[i] + acc_base[i]);
            cmd_max[i] = cmd_max[i].max(pc[i] + acc_base[i] + acc_cmd[i]);
            full_max[i] = full_max[i].max(pf[i] + acc_base[i] + acc_cmd[i] + torque[i]);
            coul[i] = coul[i].max(g[i].abs() * b.coulomb[i]);
            cable[i] = cable[i].max(g[i].abs() * b.cable[i] * angle_max[i]);
        }
    }
    let energy = |p: [f64; 2]| t * (p[0] * p[0] + p[1] * p[1]);
    let term = |cause: &str, peak: [f64; 2], what: &str| BudgetTerm {
        cause: cause.into(),
        peak,
        energy: energy(peak),
        what: what.into(),
    };
    let diff = |a: [f64; 2], c: [f64; 2]| [(a[0] - c[0]).max(0.0), (a[1] - c[1]).max(0.0)];
    let terms = vec![
        term("coulomb", coul, "Coulomb friction at its level on each joint"),
        term("cable", cable, "cable restraint: stiffness x the largest joint angle"),
        term(
            "base",
            base_max,
            "base motion: the rates' torques (viscous, gyroscopic) and the accelerations' (2 pi f x rate)",
        ),
        term(
            "command",
            diff(cmd_max, base_max),
            "the command's own dynamics: J cmd_dot, viscous and coupling terms of cmd",
        ),
        term(
            "model",
            diff(full_max, cmd_max),
            "model residual: D(x) and the LOS-rate errors up to the tolerance, elevation off the design box, \
             the motor torque up to its peak through cos(theta)/Jbar(theta) instead of B",
        ),
    ];
    let peak = terms.iter().fold([0.0; 2], |a, t| [a[0] + t.peak[0], a[1] + t.peak[1]]);
    let d2 = energy(peak);
    Ok(DisturbanceBudget {
        bounds: bounds.clone(),
        t,
        error_bound,
        terms,
        peak,
        d2,
        d: d2.sqrt(),
        g: format!("the design model's G = B ({:?} form): w are torques at the joints, N m", model.form),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lpv::LpvForm;
    use crate::model::GimbalParams;

    fn paper_bounds() -> PhysicalBounds {
        let deg = 1f64.to_radians();
        PhysicalBounds {
            coulomb: [0.75, 0.75],
            cable: [0.1, 0.1],
            elevation: [-5.0 * deg, 35.0 * deg],
            azimuth: [-5.0 * deg, 35.0 * deg],
            base_rate: [3.0 * deg; 3],
            base_frequency: 3.0,
            command_rate: [6.0 * deg; 2],
            command_accel: [6.0 * deg; 2],
            torque_max: [2.0, 2.0],
        }
    }

    #[test]
    fn budget_bounds_the_residual_at_random_points_within_the_bounds() {
        let model = LpvModel::new(GimbalParams::paper(), LpvForm::Paper);
        let bx = SchedulingBox::fixed_theta(0.5, 0.5, 20f64.to_radians());
        let b = paper_bounds();
        let tol = [40f64.to_radians(), 40f64.to_radians()];
        let budget = derive_budget(&model, &bx, &b, 13.0, tol).unwrap();
        let coul_cable = [
            budget.terms[0].peak[0] + budget.terms[1].peak[0],
            budget.terms[0].peak[1] + budget.terms[1].peak[1],
        ];
        let mut rng = crate::rng::Rng::from_seed(7);
        let mut u = |v: f64| rng.uniform_in(-v, v);
        let wa = b.base_rate[0].hypot(b.base_rate[1]) / std::f64::consts::SQRT_2;
        let acc = std::f64::consts::TAU * b.base_frequency;
        let mut worst = [0.0f64; 2];
        for _ in 0..20_000 {
            let theta = b.elevation[0] + (u(0.5) + 0.5) * (b.elevation[1] - b.elevation[0]);
            let psi = b.azimuth[0] + (u(0.5) + 0.5) * (b.azimuth[1] - b.azimuth[0]);
            // base rates as (p, q, r) of the base, turned into the psi = 0 frame as derive_budget does
            let (p, q, r) = (u(wa), u(wa), u(b.base_rate[2]));
            let (sp, cp) = psi.sin_cos();
            let wb = [p * cp + q * sp, -p * sp + q * cp, r];
            let wbd = [u(acc * wa), u(acc * wa), u(acc * b.base_rate[2])];
            let x = [u(tol[0]), u(tol[1])];
            let cmd = [u(b.command_rate[0]), u(b.command_rate[1])];
            let cmdd = [u(b.command_accel[0]), u(b.command_accel[1])];
            let tq = [u(b.torque_max[0]), u(b.torque_max[1])];
            let w = residual_at(
                &Gimbal::new(
                    model.params.clone(),
                    Effects { coulomb: false, cable: false, ..Effects::all() },
                ),
                &model,
                &bx,
                theta,
                wb,
                wbd,
                x,
                cmd,
                cmdd,
                tq,
            );
            for i in 0..2 {
                worst[i] = worst[i].max(w[i].abs() / (budget.peak[i] - coul_cable[i]));
            }
        }
        assert!(worst[0] <= 1.0 && worst[1] <= 1.0, "residual above its bound: {worst:?} of it");
        // Coulomb is the largest share at Table 1's level; d^2 lies above what the paper's runs measure (8-16)
        assert!(budget.terms[0].energy > 13.0 && budget.d2 > 16.0 && budget.d2 < 80.0, "{budget:?}");
        assert!(budget.terms.iter().all(|t| t.peak.iter().all(|v| *v >= 0.0)));
    }

    #[test]
    fn tolerance_weight_guarantees_the_peak() {
        let tol = Tolerance { peak_error: [0.01, 0.02], integral: [0.1, 0.2] };
        let r = tol.weight();
        let g = guaranteed_peak(&r, Tolerance::C2);
        assert!((g[0] - 0.01).abs() < 1e-15 && (g[1] - 0.02).abs() < 1e-15, "{g:?}");
        assert_eq!(guaranteed_peak(&DMatrix::identity(4, 4), 165.0), [165.0, 165.0]);
    }
}
