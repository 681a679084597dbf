//! One test per entry of `docs/paper-errata.md`: each shows numerically what the paper prints,
//! what the derivation (the full model) gives, and that the difference is the documented amount.

use crate::support::*;
use gimbal::lpv::{LpvForm, LpvModel, SchedulingBox, SchedulingPoint};
use gimbal::model::{
    BaseSample, CoulombModel, Effects, Gimbal, GimbalParams, JointState, PSI_DOT, THETA, THETA_DOT, Torques,
    frame_rates, rk4_step,
};
use gimbal::paper::{self, PaperInputs, ReducedState};
use nalgebra::{Matrix3, Vector3};

/// A random configuration: state, base motion (rates and accelerations) and motor torques.
struct Case {
    psi: f64,
    theta: f64,
    y: f64,
    z: f64,
    base: BaseSample,
    u: Torques,
}

fn random_case(rng: &mut Rng, base_moving: bool) -> Case {
    let k = if base_moving { 1.0 } else { 0.0 };
    Case {
        psi: rng.range(-3.0, 3.0),
        theta: rng.range(-1.2, 1.2),
        y: rng.range(-1.0, 1.0),
        z: rng.range(-1.0, 1.0),
        base: BaseSample {
            omega: Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)) * k,
            omega_dot: Vector3::new(rng.range(-3.0, 3.0), rng.range(-3.0, 3.0), rng.range(-3.0, 3.0)) * k,
        },
        u: Torques { elevation: rng.range(-1.0, 1.0), azimuth: rng.range(-1.0, 1.0) },
    }
}

impl Case {
    fn joint_state(&self) -> JointState {
        state_from_los(self.psi, self.theta, self.y, self.z, &self.base.omega)
    }
    fn reduced(&self) -> ReducedState {
        ReducedState { psi: self.psi, theta: self.theta, omega_ey: self.y, omega_ez: self.z }
    }
    /// The full model's LOS rate derivatives, and the paper's inputs with the nonlinear friction
    /// the full model applied (so Coulomb friction is compared too).
    fn full(&self, g: &Gimbal) -> ([f64; 2], PaperInputs) {
        let x = self.joint_state();
        let (_, losses) = g.accelerations(&x, &self.base, &self.u);
        let inputs = PaperInputs {
            t_el_motor: self.u.elevation,
            t_az_motor: self.u.azimuth,
            t_efric: -losses.coulomb[0],
            t_afric: -losses.coulomb[1],
        };
        (los_rates_dot(g, &x, &self.base, &self.u), inputs)
    }
    fn omega_ax_ay(&self) -> (f64, f64) {
        gimbal::model::base_rate_projection(self.psi, &self.base.omega)
    }
}

fn friction_effects() -> Effects {
    Effects {
        viscous: true,
        coulomb: true,
        cable: false,
        coulomb_model: CoulombModel::Tanh { velocity_scale: 0.05 },
    }
}

fn jbar(theta: f64) -> f64 {
    GimbalParams::paper().jbar_az(theta)
}

// ---------------------------------------------------------------------------------------------
// Kinematics and the Euler equation (eqs 5, 7), along a full-model trajectory on a moving base.

fn moving_base(t: f64) -> BaseSample {
    let w = 2.0 * std::f64::consts::PI * 1.5;
    BaseSample {
        omega: Vector3::new(0.4 * (w * t).sin(), 0.3 * (0.7 * w * t).cos(), 0.5 * (1.3 * w * t).sin()),
        omega_dot: Vector3::new(
            0.4 * w * (w * t).cos(),
            -0.3 * 0.7 * w * (0.7 * w * t).sin(),
            0.5 * 1.3 * w * (1.3 * w * t).cos(),
        ),
    }
}

/// A trajectory sampled every `dt`: joint states and the elevation motor torque used.
fn trajectory(g: &Gimbal, t_el: f64, steps: usize, dt: f64) -> Vec<JointState> {
    let u = Torques { elevation: t_el, azimuth: -0.2 };
    let mut f = |t: f64, x: &JointState| g.derivative(x, &moving_base(t), &u);
    let mut x = JointState::new(0.3, 0.5, 0.7, -0.4);
    let mut out = vec![x];
    for k in 0..steps {
        x = rk4_step(&mut f, k as f64 * dt, &x, dt);
        out.push(x);
    }
    out
}

fn r_y(theta: f64) -> Matrix3<f64> {
    let (s, c) = theta.sin_cos();
    Matrix3::new(c, 0.0, -s, 0.0, 1.0, 0.0, s, 0.0, c)
}

fn dr_y(theta: f64) -> Matrix3<f64> {
    let (s, c) = theta.sin_cos();
    Matrix3::new(-s, 0.0, -c, 0.0, 0.0, 0.0, c, 0.0, -s)
}

/// Eq 7 prints `J_E omega_E double-dot`; the Euler equation has the first derivative. Along a
/// trajectory, the y component of `J_E omega_E_dot + omega_E x J_E omega_E` equals the elevation
/// joint torque (motor minus viscous friction) to finite-difference accuracy; with the second
/// derivative it does not.
#[test]
fn erratum_eq7_euler_equation_has_the_first_derivative_of_omega_e() {
    let g = paper_gimbal(viscous_only());
    let dt = 1e-4;
    let t_el = 0.3;
    let xs = trajectory(&g, t_el, 20_000, dt);
    let je = g.params.inner;
    let jm = Matrix3::from_diagonal(&Vector3::new(je.xx, je.yy, je.zz));
    let (mut worst_first, mut worst_second, mut scale) = (0.0f64, f64::INFINITY, 0.0f64);
    for k in (1000..19_000).step_by(997) {
        let we = |i: usize| frame_rates(&xs[i], &moving_base(i as f64 * dt).omega).omega_e;
        let w = we(k);
        let w_dot = (we(k + 1) - we(k - 1)) / (2.0 * dt);
        let w_ddot = (we(k + 1) - 2.0 * w + we(k - 1)) / (dt * dt);
        let torque_y = t_el - g.params.elevation.viscous * xs[k][THETA_DOT];
        let gyro = w.cross(&(jm * w));
        let first = (jm * w_dot + gyro)[1] - torque_y;
        let second = (jm * w_ddot + gyro)[1] - torque_y;
        worst_first = worst_first.max(first.abs());
        worst_second = worst_second.min(second.abs());
        scale = scale.max((jm * w_dot)[1].abs());
    }
    assert!(worst_first < 1e-6 * scale.max(1.0), "first-derivative residual {worst_first}");
    assert!(worst_second > 1e-3, "second-derivative residual {worst_second} should be large");
}

/// Eq 5 prints `R_dot omega_A [0 theta_dot 0]'`, a product of two column vectors. The derivative
/// of eq 4 is `R omega_A_dot + theta_dot (dR/dtheta) omega_A + [0 theta_ddot 0]'` (dR/dtheta as
/// printed is right). Checked against finite differences of omega_E along a trajectory.
#[test]
fn erratum_eq5_derivative_of_eq4_is_theta_dot_times_dr_dtheta_omega_a() {
    let g = paper_gimbal(viscous_only());
    let dt = 1e-4;
    let xs = trajectory(&g, 0.3, 20_000, dt);
    let (mut worst, mut worst_without) = (0.0f64, f64::INFINITY);
    for k in (1000..19_000).step_by(1009) {
        let fr = |i: usize| frame_rates(&xs[i], &moving_base(i as f64 * dt).omega);
        let we_dot = (fr(k + 1).omega_e - fr(k - 1).omega_e) / (2.0 * dt);
        let wa_dot = (fr(k + 1).omega_a - fr(k - 1).omega_a) / (2.0 * dt);
        let theta = xs[k][THETA];
        let theta_dot = xs[k][THETA_DOT];
        let theta_ddot = (xs[k + 1][THETA_DOT] - xs[k - 1][THETA_DOT]) / (2.0 * dt);
        let wa = fr(k).omega_a;
        let rest = r_y(theta) * wa_dot + Vector3::new(0.0, theta_ddot, 0.0);
        worst = worst.max((rest + dr_y(theta) * wa * theta_dot - we_dot).norm());
        worst_without = worst_without.min((rest + dr_y(theta) * wa - we_dot).norm());
    }
    assert!(worst < 1e-6, "residual {worst}");
    assert!(worst_without > 1e-3, "without theta_dot the residual {worst_without} should be large");
}

// ---------------------------------------------------------------------------------------------
// Friction (eq 11) and the reduced elevation equation (eqs 10, 27).

/// Eq 11 prints `T_af = K_af theta_dot + T_afric`; the azimuth joint's friction acts on its own
/// rate psi_dot. With the base still and viscous friction only, the full model's energy decays at
/// `K_ef theta_dot^2 + K_af psi_dot^2`; with eq 11's torque the power would be
/// `K_ef theta_dot^2 + K_af theta_dot psi_dot`, which does not match (and can be negative).
#[test]
fn erratum_eq11_azimuth_friction_acts_on_psi_dot() {
    let g = paper_gimbal(viscous_only());
    let still = BaseSample::default();
    let dt = 1e-4;
    let mut f = |_t: f64, x: &JointState| g.derivative(x, &still, &Torques::default());
    let mut x = JointState::new(0.0, 0.4, 1.2, -0.5);
    let (ke, ka) = (g.params.elevation.viscous, g.params.azimuth.viscous);
    let mut prev = x;
    let mut worst_psi: f64 = 0.0;
    let mut worst_theta: f64 = 0.0;
    for k in 0..3000 {
        let next = rk4_step(&mut f, k as f64 * dt, &x, dt);
        if k > 0 {
            let de =
                (g.kinetic_energy(&next, &still.omega) - g.kinetic_energy(&prev, &still.omega)) / (2.0 * dt);
            let (tdot, pdot) = (x[THETA_DOT], x[PSI_DOT]);
            worst_psi = worst_psi.max((de + ke * tdot * tdot + ka * pdot * pdot).abs());
            worst_theta = worst_theta.max((de + ke * tdot * tdot + ka * tdot * pdot).abs());
        }
        prev = x;
        x = next;
    }
    assert!(worst_psi < 1e-6, "dE/dt residual with psi_dot {worst_psi}");
    assert!(worst_theta > 0.1, "with theta_dot the residual {worst_theta} should be large");
}

/// Eq 10 (and eq 27's elevation row) prints `K_ef (q cos theta - p sin theta)`; the derivation
/// gives `K_ef (q cos psi - p sin psi) = K_ef omega_ay`. Everything else in eq 10 is exact, for any
/// base motion: the difference is `K_ef [(q cos theta - p sin theta) - omega_ay] / J_eyy`, zero
/// when psi = theta or the base is still.
#[test]
fn erratum_eq10_base_rate_term_uses_psi_not_theta() {
    let g = paper_gimbal(friction_effects());
    let params = &g.params;
    let mut rng = Rng::new(101);
    let mut largest: f64 = 0.0;
    for i in 0..300 {
        let mut c = random_case(&mut rng, i % 3 != 0);
        if i % 5 == 0 {
            c.psi = c.theta;
        }
        let ([full_y, _], inputs) = c.full(&g);
        let eq10 = paper::eq10_omega_ey_dot(params, &c.reduced(), &c.base, &inputs).unwrap();
        let (p, q) = (c.base.omega.x, c.base.omega.y);
        let (_, w_ay) = c.omega_ax_ay();
        let printed = p * -c.theta.sin() + q * c.theta.cos();
        let documented = params.elevation.viscous * (printed - w_ay) / params.inner.yy;
        assert!(
            close(eq10 - full_y, documented, 1e-9, 1e-11),
            "eq 10 - full = {} vs {documented}",
            eq10 - full_y
        );
        if i % 5 == 0 || i % 3 == 0 {
            assert!(close(eq10, full_y, 1e-12, 1e-12), "psi = theta or base still must agree");
        }
        largest = largest.max(documented.abs());
        let [row2, _] = paper::eq27_t_obase(params, &c.reduced(), &c.base).unwrap();
        assert!((row2 - params.elevation.viscous * printed).abs() < 1e-15);
    }
    assert!(largest > 0.1, "the erratum should matter: {largest}");
}

// ---------------------------------------------------------------------------------------------
// The reduced azimuth equation (eqs 13, 16-20).

/// Eq 13's theta_dot term prints `J_az omega_ez`; the derivation gives `J_az omega_ex`. Its
/// viscous friction `K_af theta_dot` should be `K_af psi_dot` (eq 11). The two differences,
/// `[J_azz (omega_ez - omega_ex) theta_dot + cos theta K_af (psi_dot - theta_dot)] / Jbar_az`, are
/// the whole discrepancy, for any base motion (with eq 13's omega_ax_dot taken from eq 53).
#[test]
fn erratum_eq13_theta_dot_term_has_omega_ex_and_friction_psi_dot() {
    let g = paper_gimbal(friction_effects());
    let params = &g.params;
    let mut rng = Rng::new(202);
    let (mut largest_ex, mut largest_fric): (f64, f64) = (0.0, 0.0);
    for i in 0..300 {
        let c = random_case(&mut rng, i % 2 == 0);
        let ([_, full_z], inputs) = c.full(&g);
        let eq13 = paper::eq13_omega_ez_dot(params, &c.reduced(), &c.base, &inputs).unwrap();
        let r = paper::reduced_rates(&c.reduced(), &c.base).unwrap();
        let jb = jbar(c.theta);
        let term_ex = params.outer.zz * (c.z - r.omega_ex) * r.theta_dot / jb;
        let term_fric = c.theta.cos() * params.azimuth.viscous * (r.psi_dot - r.theta_dot) / jb;
        assert!(
            close(eq13 - full_z, term_ex + term_fric, 1e-9, 1e-11),
            "eq 13 - full = {} vs {}",
            eq13 - full_z,
            term_ex + term_fric
        );
        largest_ex = largest_ex.max(term_ex.abs());
        largest_fric = largest_fric.max(term_fric.abs());
    }
    assert!(largest_ex > 0.05 && largest_fric > 0.05, "{largest_ex} {largest_fric}");
    // Where theta_dot = 0 and K_af = 0 eq 13 is exact.
    let mut params0 = GimbalParams::paper();
    params0.azimuth.viscous = 0.0;
    params0.elevation.viscous = 0.0;
    let g0 = Gimbal::new(params0.clone(), Effects::NONE);
    for _ in 0..50 {
        let mut c = random_case(&mut rng, true);
        c.y = c.omega_ax_ay().1; // theta_dot = omega_ey - omega_ay = 0
        let ([_, full_z], inputs) = c.full(&g0);
        let eq13 = paper::eq13_omega_ez_dot(&params0, &c.reduced(), &c.base, &inputs).unwrap();
        assert!(close(eq13, full_z, 1e-10, 1e-12), "{eq13} vs {full_z}");
    }
}

/// Eq 16 prints `g_y omega_ax omega_ey`, but g_y (eq 18) already holds omega_ax; eq 17's viscous
/// term `K_af cos theta (sin theta omega_ax + r)` should be `K_af (sin theta omega_ax + cos theta r)`.
/// With those two fixed, eq 16 (with g_z, g_yz and the rest of T_obase as printed, base
/// accelerations included) is the full model exactly: the discrepancy is
/// `[g_y (omega_ax - 1) omega_ey + K_af sin theta (cos theta - 1) omega_ax] / Jbar_az`
/// (omega_ax in rad/s; the printed term is not even dimensionally consistent).
#[test]
fn erratum_eq16_g_y_has_one_omega_ax_too_many_and_eq17_viscous_term() {
    let g = paper_gimbal(friction_effects());
    let params = &g.params;
    let mut rng = Rng::new(303);
    let (mut largest_gy, mut largest_visc): (f64, f64) = (0.0, 0.0);
    for i in 0..300 {
        let c = random_case(&mut rng, i % 4 != 0);
        let ([_, full_z], inputs) = c.full(&g);
        let eq16 = paper::eq16_omega_ez_dot(params, &c.reduced(), &c.base, &inputs).unwrap();
        let (w_ax, _) = c.omega_ax_ay();
        let (s, co) = c.theta.sin_cos();
        let jb = jbar(c.theta);
        let gy = paper::g_y(params, c.theta, w_ax).unwrap();
        let term_gy = gy * (w_ax - 1.0) * c.y / jb;
        let term_visc = params.azimuth.viscous * s * (co - 1.0) * w_ax / jb;
        assert!(
            close(eq16 - full_z, term_gy + term_visc, 1e-9, 1e-11),
            "eq 16 - full = {} vs {}",
            eq16 - full_z,
            term_gy + term_visc
        );
        if i % 4 == 0 {
            assert!(close(eq16, full_z, 1e-12, 1e-12), "base still: eq 16 must agree");
        }
        largest_gy = largest_gy.max(term_gy.abs());
        largest_visc = largest_visc.max(term_visc.abs());
    }
    assert!(largest_gy > 0.05 && largest_visc > 0.01, "{largest_gy} {largest_visc}");
}

/// The `T_af` inside eqs 13 and 16 must be the nonlinear part `T_afric` only. Read with eq 11's
/// definition (`K_af theta_dot + T_afric`) eq 16 would subtract a viscous torque a second time
/// (g_z and T_obase already hold all of it): an extra `-cos theta K_af theta_dot / Jbar_az`.
#[test]
fn erratum_eq16_t_af_is_the_nonlinear_friction_only() {
    let g = paper_gimbal(friction_effects());
    let params = &g.params;
    let mut rng = Rng::new(404);
    for _ in 0..100 {
        let c = random_case(&mut rng, false);
        let ([_, full_z], inputs) = c.full(&g);
        let adopted = paper::eq16_omega_ez_dot(params, &c.reduced(), &c.base, &inputs).unwrap();
        assert!(close(adopted, full_z, 1e-12, 1e-12));
        let r = paper::reduced_rates(&c.reduced(), &c.base).unwrap();
        let literal_inputs =
            PaperInputs { t_afric: inputs.t_afric + params.azimuth.viscous * r.theta_dot, ..inputs };
        let literal = paper::eq16_omega_ez_dot(params, &c.reduced(), &c.base, &literal_inputs).unwrap();
        let documented = -c.theta.cos() * params.azimuth.viscous * r.theta_dot / jbar(c.theta);
        assert!(close(literal - full_z, documented, 1e-10, 1e-12));
    }
}

/// Eq 28 prints the azimuth row of T_nonlinear as `-cos theta T_efric`; the azimuth joint's own
/// Coulomb friction T_afric enters there (as `cos theta T_afric / Jbar_az` in omega_ez_dot).
#[test]
fn erratum_eq28_azimuth_row_uses_the_azimuth_friction() {
    let mut params = GimbalParams::paper();
    params.elevation.coulomb = 0.75;
    params.azimuth.coulomb = 0.2;
    let with = Gimbal::new(params.clone(), Effects { viscous: false, ..friction_effects() });
    let without = Gimbal::new(params.clone(), Effects::NONE);
    let mut rng = Rng::new(505);
    for _ in 0..100 {
        let c = random_case(&mut rng, true);
        let x = c.joint_state();
        let (_, losses) = with.accelerations(&x, &c.base, &c.u);
        let dz = los_rates_dot(&with, &x, &c.base, &c.u)[1] - los_rates_dot(&without, &x, &c.base, &c.u)[1];
        let (t_efric, t_afric) = (-losses.coulomb[0], -losses.coulomb[1]);
        let jb = params.jbar_az(c.theta);
        let derived = -c.theta.cos() * t_afric / jb;
        assert!(close(dz, derived, 1e-10, 1e-13), "{dz} vs {derived}");
        let [_, printed_row] =
            paper::eq28_t_nonlinear(c.theta, &PaperInputs { t_efric, t_afric, ..Default::default() })
                .unwrap();
        if (t_efric - t_afric).abs() > 0.1 {
            assert!((printed_row / jb - dz).abs() > 1e-2, "eq 28 as printed should be off");
        }
    }
}

/// Eqs 25-26 and 31 put `B = J^-1 = diag(.., 1/Jbar_az)` on the azimuth motor torque; eq 16 (and
/// the full model) say the azimuth torque reaches omega_ez_dot as `cos theta / Jbar_az`.
#[test]
fn erratum_eq25_azimuth_input_carries_cos_theta() {
    let g = paper_gimbal(viscous_only());
    let lpv = LpvModel::new(GimbalParams::paper(), LpvForm::Paper);
    for deg in [0.0f64, 20.0, 45.0, 60.0, 80.0] {
        let theta = deg.to_radians();
        let x = state_from_los(0.4, theta, 0.1, -0.2, &Vector3::new(0.1, 0.2, 0.3));
        let base = BaseSample { omega: Vector3::new(0.1, 0.2, 0.3), omega_dot: Vector3::zeros() };
        let f = |t: f64| los_rates_dot(&g, &x, &base, &Torques { elevation: 0.0, azimuth: t })[1];
        let gain = (f(1.0) - f(-1.0)) / 2.0;
        let printed = lpv.b(theta).unwrap()[(3, 1)];
        assert!((gain - theta.cos() * printed).abs() < 1e-12, "{deg} deg: {gain} vs cos * {printed}");
        if deg > 0.0 {
            assert!((gain - printed).abs() > 1e-3);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The polytope (eq 34) and Table 1.

/// Eq 34 prints `g_z1 = g_z2` (with -omega_ay0) and `g_z2 = g_z4` (with +omega_ay0): g_z2 gets two
/// different values. A2 shares -omega_ay0 with A1 (as the published gains K1, K2 share their
/// diagonal), so the second line must be `g_z3 = g_z4`; the other reading (`g_z1 = g_z3`) would
/// make A3 identical to A1 and the polytope would not cover the box.
#[test]
fn erratum_eq34_second_g_z_line_is_g_z3_equals_g_z4() {
    let params = GimbalParams::paper();
    let th = 30f64.to_radians();
    let (ax0, ay0) = (0.5, 0.5);
    let gz_minus = paper::g_z(&params, th, -ay0).unwrap();
    let gz_plus = paper::g_z(&params, th, ay0).unwrap();
    assert!((gz_minus - gz_plus).abs() > 0.1, "the two printed values of g_z2 differ");
    let poly = LpvModel::new(params.clone(), LpvForm::Paper)
        .polytope(&SchedulingBox::fixed_theta(ax0, ay0, th))
        .unwrap();
    let jb = params.jbar_az(th);
    let gz: Vec<f64> = poly.vertices.iter().map(|v| v.a[(3, 3)] * jb).collect();
    for (got, want) in gz.iter().zip([gz_minus, gz_minus, gz_plus, gz_plus]) {
        assert!((got - want).abs() < 1e-12);
    }
    // The alternative reading g_z1 = g_z3 (with A3's printed -omega_ax0) duplicates A1.
    let a1 = poly.vertices[0].a;
    let mut a3_alt = poly.vertices[2].a;
    a3_alt[(3, 3)] = gz_minus / jb;
    assert_eq!(a3_alt, a1);
    let corners: Vec<_> = poly.vertices.iter().map(|v| (v.point.omega_ax, v.point.omega_ay)).collect();
    assert_eq!(corners, vec![(-ax0, -ay0), (ax0, -ay0), (-ax0, ay0), (ax0, ay0)]);
}

/// Table 1's inertias violate the rigid-body triangle inequality (J_xx + J_zz >= J_yy for the
/// inner, J_xx + J_yy >= J_zz for the outer gimbal). Accepted: the model stays well posed (its mass
/// matrix diag(Jbar_az, J_eyy) is positive for every theta and the kinetic energy positive
/// definite); `tests/plant_energy.rs` shows the dynamics conserve energy with these values.
#[test]
fn erratum_table1_inertias_violate_the_triangle_inequality() {
    let p = GimbalParams::paper();
    assert!(p.inner.xx + p.inner.zz < p.inner.yy, "0.05 + 0.2 < 0.325");
    assert!(p.outer.xx + p.outer.yy < p.outer.zz, "0.1 + 0.4 < 0.6");
    for k in 0..=360 {
        let th = (k as f64).to_radians();
        assert!(p.jbar_az(th) >= p.outer.zz + p.inner.xx.min(p.inner.zz) - 1e-15);
    }
}

/// Table 1 gives viscous and Coulomb friction both in "kg m/rad/s" and the cable restraint in
/// "kg m/rad". Read as N m s/rad, N m and N m/rad: with these units the viscous power balance
/// (erratum_eq11) and the spring energy (plant_energy) close exactly; the values are 0.56, 0.75
/// and 0.1.
#[test]
fn erratum_table1_units_are_read_as_si_torque_units() {
    let p = GimbalParams::paper();
    for j in [p.elevation, p.azimuth] {
        assert_eq!((j.viscous, j.coulomb, j.cable), (0.56, 0.75, 0.1));
    }
    // The Coulomb level is a torque: a joint sliding at any speed feels 0.75 N m (Karnopp, outside
    // the stick window), whatever the rate.
    let mut params = p.clone();
    params.elevation.viscous = 0.0;
    let g = Gimbal::new(
        params,
        Effects {
            viscous: false,
            coulomb: true,
            cable: false,
            coulomb_model: CoulombModel::Karnopp { velocity_window: 1e-4 },
        },
    );
    for rate in [0.01, 0.1, 1.0, 10.0] {
        let x = JointState::new(0.0, 0.2, 0.0, rate);
        let (_, losses) = g.accelerations(&x, &BaseSample::default(), &Torques::default());
        assert_eq!(losses.coulomb[0], -0.75);
    }
}

/// Eqs 23 and 24 need no correction: the derivation reproduces A (g_y, g_z of eqs 18-19) and the
/// neglected quadratic terms D(x) exactly (see also plant_lpv's Jacobian test).
#[test]
fn eq23_and_eq24_are_confirmed() {
    let params = GimbalParams::paper();
    let paper_form = LpvModel::new(params.clone(), LpvForm::Paper);
    let g = paper_gimbal(viscous_only());
    let mut rng = Rng::new(606);
    for _ in 0..100 {
        let (psi, theta) = (rng.range(-3.0, 3.0), rng.range(-1.2, 1.2));
        let omega_b = Vector3::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), rng.range(-0.5, 0.5));
        let base = BaseSample { omega: omega_b, omega_dot: Vector3::zeros() };
        let pt = SchedulingPoint::from_base(psi, theta, &omega_b);
        let (y, z) = (rng.range(-0.5, 0.5), rng.range(-0.5, 0.5));
        let f = |y: f64, z: f64| {
            los_rates_dot(&g, &state_from_los(psi, theta, y, z, &omega_b), &base, &Torques::default())
        };
        // Second differences isolate the quadratic terms: d2/dz2 of row 2 and d2/dydz of row 4.
        let h = 0.1;
        let d2z = (f(y, z + h)[0] - 2.0 * f(y, z)[0] + f(y, z - h)[0]) / (h * h);
        let dyz = (f(y + h, z + h)[1] - f(y + h, z - h)[1] - f(y - h, z + h)[1] + f(y - h, z - h)[1])
            / (4.0 * h * h);
        let d = paper_form.d(&pt, &nalgebra::Vector4::new(0.0, 1.0, 0.0, 1.0)).unwrap();
        assert!(close(d2z, 2.0 * d[1], 1e-8, 1e-9), "{d2z} vs {}", 2.0 * d[1]);
        assert!(close(dyz, d[3], 1e-8, 1e-9), "{dyz} vs {}", d[3]);
    }
}
