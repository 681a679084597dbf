//! Gain-scheduled state feedback u = K(p) x (paper eq 46), in tracking form.

use super::{Controller, ControllerState, Measurement, RateCommand};
use crate::error::{Error, Result};
use crate::lpv::{Polytope, Scheduling, SchedulingPoint, Weights, blend_gains, paper_weights};
use crate::model::Torques;
use crate::synthesis::FtbDesign;
use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

/// One state-feedback gain: 2 torques (elevation, azimuth) by 4 design states
/// `[int e_y, e_y, int e_z, e_z]`, in N m/rad and N m s/rad.
pub type Gain = SMatrix<f64, 2, 4>;

/// Where a measurement puts the controller in its scheduling box.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Schedule {
    /// The point the weights are computed at (after clamping onto the box). A fixed-theta design
    /// does not schedule theta: its theta is the design's.
    pub point: SchedulingPoint,
    /// The measured point, before clamping (theta from the elevation encoder).
    pub measured: SchedulingPoint,
    /// Whether a scheduled coordinate (omega_ax, omega_ay, and theta for a design over a theta
    /// range) lay outside the box and was clamped onto it.
    pub clamped: bool,
}

/// The gain-scheduled state feedback of the finite-time-boundedness design,
/// `u = K(p) x`, `K(p) = sum_j p_j K_j` (eq 46), in tracking form.
///
/// Design state (eq 22 with the command subtracted):
///
/// ```text
/// x = [ int(omega_ey_meas - cmd_ey), omega_ey_meas - cmd_ey, int(omega_ez_meas - cmd_ez), omega_ez_meas - cmd_ez ]
/// ```
///
/// which is the design model's state when the command is zero. Internal state: `xc[0]` and `xc[2]`
/// are the two integrals (rad); `xc[1]`, `xc[3]` stay zero.
///
/// Scheduling: `(omega_ax, omega_ay)` from the base gyro and the azimuth encoder by eqs 53-54
/// ([`SchedulingPoint::from_base`]), theta from the elevation encoder. A point outside the design
/// box is clamped onto it (each coordinate clamped to its side: the nearest point of the box, as
/// [`Polytope::convex_weights_clamped`] does), which [`Controller::schedule`] reports so the closed
/// loop can count it. The weights of [`Scheduling::Exact`] are the polytope's own
/// ([`Polytope::convex_weights_clamped`]); those of [`Scheduling::Paper`] are eqs 49-52
/// ([`paper_weights`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ScheduledStateFeedback {
    name: String,
    gains: Vec<Gain>,
    polytope: Polytope,
    rule: Scheduling,
    /// K(p) as a polynomial in the point's coordinates, for the per-stage evaluation.
    form: GainForm,
}

/// The scheduled gain `K(p) = sum_j p_j K_j` rewritten as a polynomial in the scheduling
/// coordinates, so that a stage evaluates it with a few multiply-adds instead of the weights and
/// the blend of every vertex gain.
///
/// With the exact (multilinear) weights, `p_j` is a product of the factors `l_i` or `1 - l_i` of
/// the box's `k` scheduled sides (`l_i` the point's position along side i, in `[0, 1]`), so
/// `K = sum_S (prod_{i in S} l_i) D_S` over the subsets S of those sides, with the mixed
/// differences `D_S = sum_{T in S} (-1)^{|S - T|} K_T` (K_T the gain of the vertex at the high
/// end of the sides in T, the low end of the others). With the paper's weights (eqs 49-52,
/// additive), `K = D_0 + omega_ax D_1 + omega_ay D_2`. The same gain as the weighted sum up to
/// rounding (a few units in the last place: `form_equals_the_weighted_sum`).
///
/// The continuous-time output (every RK4 stage) uses this form; the sampled-data law
/// ([`Controller::sample`]) and [`ScheduledStateFeedback::gain_at`] keep the weighted sum, the
/// arithmetic an exported controller runs, so that the export stays bit-exact.
#[derive(Debug, Clone, PartialEq)]
struct GainForm {
    /// The coordinates (0 omega_ax, 1 omega_ay, 2 theta) the factors come from, in order.
    coords: [usize; 3],
    /// `(lo, 1 / (hi - lo))` of each factor's side for the exact weights; `(0, 1)` (the clamped
    /// coordinate itself) for the paper's.
    scale: [(f64, f64); 3],
    /// The number of factors k (0 to 3).
    k: usize,
    /// The factors are positions along the sides, clamped to `[0, 1]` (exact weights).
    unit: bool,
    /// D_S for the subsets S of the k factors (bit i: factor i), `2^k` of them.
    terms: [Gain; 8],
}

impl GainForm {
    fn new(gains: &[Gain], polytope: &Polytope, rule: Scheduling) -> Self {
        let mut terms = [Gain::zeros(); 8];
        let mut coords = [0; 3];
        let mut scale = [(0.0, 1.0); 3];
        let k = match rule {
            Scheduling::Exact => {
                let mut k = 0;
                for (i, (lo, hi)) in polytope.bounds.sides().into_iter().enumerate() {
                    if hi > lo {
                        coords[k] = i;
                        scale[k] = (lo, 1.0 / (hi - lo));
                        k += 1;
                    }
                }
                // vertex j has side i (of the k) at its high end where bit i of j is set
                for (s, d) in terms.iter_mut().enumerate().take(1 << k) {
                    for (t, kt) in gains.iter().enumerate().take(1 << k) {
                        if t & !s == 0 {
                            let sign = if (s ^ t).count_ones() % 2 == 0 { 1.0 } else { -1.0 };
                            *d += kt * sign;
                        }
                    }
                }
                k
            }
            Scheduling::Paper => {
                // p = [(1 - ax - ay), (1 - ax + ay), (1 + ax - ay), (1 + ax + ay)] / 4
                let g = |a: f64, b: f64, c: f64, d: f64| {
                    (gains[0] * a + gains[1] * b + gains[2] * c + gains[3] * d) / 4.0
                };
                terms[0] = g(1.0, 1.0, 1.0, 1.0);
                terms[1] = g(-1.0, -1.0, 1.0, 1.0);
                terms[2] = g(-1.0, 1.0, -1.0, 1.0);
                // terms[3] (omega_ax omega_ay) stays zero; the factors are omega_ax, omega_ay
                coords = [0, 1, 2];
                2
            }
        };
        GainForm { coords, scale, k, unit: rule == Scheduling::Exact, terms }
    }

    /// The factors at a point of the box.
    #[inline]
    fn factors(&self, pt: &SchedulingPoint) -> [f64; 3] {
        let v = pt.coords();
        std::array::from_fn(|i| {
            let (lo, inv) = self.scale[i];
            let f = (v[self.coords[i]] - lo) * inv;
            if self.unit { f.clamp(0.0, 1.0) } else { f }
        })
    }

    /// `sum_S (prod_{i in S} f_i) t_S` for terms `t` (gains, or gains times a state).
    #[inline]
    fn combine<T>(&self, f: &[f64; 3], t: impl Fn(usize) -> T) -> T
    where
        T: std::ops::Add<Output = T> + std::ops::Mul<f64, Output = T>,
    {
        let two = |b: usize| t(b) + t(b + 1) * f[0];
        match self.k {
            0 => t(0),
            1 => two(0),
            2 => two(0) + two(2) * f[1],
            _ => (two(0) + two(2) * f[1]) + (two(4) + two(6) * f[1]) * f[2],
        }
    }
}

impl ScheduledStateFeedback {
    /// A design from its vertex gains, one per vertex of `polytope`, in the polytope's vertex order.
    /// The paper's weight rule needs exactly four vertices.
    pub(crate) fn new(
        name: impl Into<String>,
        gains: Vec<Gain>,
        polytope: Polytope,
        rule: Scheduling,
    ) -> Result<Self> {
        if gains.len() != polytope.len() {
            return Err(Error::input(
                None,
                "gains",
                format!("{} gains for a polytope of {} vertices", gains.len(), polytope.len()),
            ));
        }
        for (j, k) in gains.iter().enumerate() {
            if k.iter().any(|v| !v.is_finite()) {
                return Err(Error::input(None, format!("gains[{j}]"), "must be finite"));
            }
        }
        if rule == Scheduling::Paper && polytope.len() != 4 {
            return Err(Error::input(
                None,
                "weights",
                format!(
                    "the paper's weights (eqs 49-52) need 4 vertices, the polytope has {}",
                    polytope.len()
                ),
            ));
        }
        let form = GainForm::new(&gains, &polytope, rule);
        Ok(ScheduledStateFeedback { name: name.into(), gains, polytope, rule, form })
    }

    /// The controller of a design (eq 46), scheduled with the design's own rule.
    pub fn from_design(name: impl Into<String>, d: &FtbDesign) -> Result<Self> {
        ScheduledStateFeedback::new(name, d.gains.clone(), d.polytope.clone(), d.scheduling)
    }

    /// The published gains of eq 48 ([`FtbDesign::paper_eq48`]) with the given weight rule.
    pub fn paper_eq48(rule: Scheduling) -> Self {
        let d = FtbDesign { scheduling: rule, ..FtbDesign::paper_eq48() };
        ScheduledStateFeedback::from_design("ftb", &d).expect("the paper's gains are valid")
    }

    /// The vertex gains K_1..K_N.
    pub fn gains(&self) -> &[Gain] {
        &self.gains
    }

    /// The design polytope.
    pub fn polytope(&self) -> &Polytope {
        &self.polytope
    }

    /// The weight rule in use.
    pub fn rule(&self) -> Scheduling {
        self.rule
    }

    /// The same design with another weight rule (the paper's rule needs four vertices).
    pub(crate) fn with_rule(self, rule: Scheduling) -> Result<Self> {
        ScheduledStateFeedback::new(self.name, self.gains, self.polytope, rule)
    }

    /// The same design under another name.
    pub fn named(mut self, name: impl Into<String>) -> Self {
        self.name = name.into();
        self
    }

    /// The scheduling point of a measurement, clamped onto the box.
    pub(crate) fn schedule_of(&self, m: &Measurement) -> Schedule {
        let (sp, cp) = m.psi.sin_cos();
        self.schedule_of_sc(m, sp, cp)
    }

    /// [`ScheduledStateFeedback::schedule_of`] with `(sp, cp) = m.psi.sin_cos()` already computed.
    #[inline]
    fn schedule_of_sc(&self, m: &Measurement, sp: f64, cp: f64) -> Schedule {
        let (omega_ax, omega_ay) = crate::model::base_rate_projection_sc(sp, cp, &m.base_omega);
        let measured = SchedulingPoint { omega_ax, omega_ay, theta: m.theta };
        let point = self.polytope.bounds.clamp(&measured);
        let th = self.polytope.bounds.theta;
        let clamped = point.omega_ax != measured.omega_ax
            || point.omega_ay != measured.omega_ay
            || (!th.is_fixed() && point.theta != measured.theta);
        Schedule { point, measured, clamped }
    }

    /// The vertex weights p_j at a scheduling point (clamped onto the box first), in vertex order.
    pub fn weights(&self, pt: &SchedulingPoint) -> Result<Weights> {
        self.polytope.scheduled_weights(self.rule, pt)
    }

    /// The scheduled gain K(p) = sum_j p_j K_j at a scheduling point (clamped onto the box first).
    /// Allocation-free with every weight rule.
    pub(crate) fn gain_at(&self, pt: &SchedulingPoint) -> Result<Gain> {
        pt.check_finite()?;
        Ok(self.weighted_gain(pt))
    }

    /// [`ScheduledStateFeedback::gain_at`] without the checks (NaN where a coordinate is NaN): the
    /// weights, then `0 + p_1 K_1 + ... + p_N K_N` element by element, the arithmetic of the
    /// exported law ([`crate::export`]) operation for operation.
    #[inline]
    fn weighted_gain(&self, pt: &SchedulingPoint) -> Gain {
        match self.rule {
            Scheduling::Exact => blend_gains(&self.polytope.multilinear_weights(pt), &self.gains),
            Scheduling::Paper => {
                let c = self.polytope.bounds.clamp(pt);
                blend_gains(&paper_weights(c.omega_ax, c.omega_ay), &self.gains)
            }
        }
    }

    /// K(p) from the polynomial form: the continuous-time output's gain.
    #[cfg(test)]
    fn form_gain(&self, pt: &SchedulingPoint) -> Gain {
        let c = self.polytope.bounds.clamp(pt);
        self.form.combine(&self.form.factors(&c), |s| self.form.terms[s])
    }

    /// The torques and schedule at a measurement, `psi_sc` the sine and cosine of its psi if known.
    #[inline]
    fn output_at(
        &self,
        xc: &ControllerState,
        m: &Measurement,
        cmd: &RateCommand,
        psi_sc: Option<(f64, f64)>,
    ) -> (Torques, Schedule) {
        let (sp, cp) = psi_sc.unwrap_or_else(|| m.psi.sin_cos());
        // A non-finite measurement gives non-finite weights: NaN torques, which the closed loop's
        // state check reports with the time and state.
        let sch = self.schedule_of_sc(m, sp, cp);
        let x = Self::design_state(xc, m, cmd);
        // the terms times the state do not wait for the point: only the last multiply-adds do
        let u = self.form.combine(&self.form.factors(&sch.point), |s| self.form.terms[s] * x);
        (Torques { elevation: u[0], azimuth: u[1] }, sch)
    }

    /// The gain at the centre of the box (omega_ax = omega_ay = 0, theta at the middle of its range).
    pub fn nominal_gain(&self) -> Gain {
        let th = self.polytope.bounds.theta;
        self.gain_at(&SchedulingPoint::new(0.0, 0.0, 0.5 * (th.min + th.max)))
            .expect("the centre is in the box")
    }

    /// The design state x (see [`ScheduledStateFeedback`]) from the internal state, measurement and
    /// command.
    #[inline]
    pub(crate) fn design_state(xc: &ControllerState, m: &Measurement, cmd: &RateCommand) -> SVector<f64, 4> {
        SVector::<f64, 4>::new(xc[0], m.omega_ey - cmd.omega_ey, xc[2], m.omega_ez - cmd.omega_ez)
    }
}

impl Controller for ScheduledStateFeedback {
    fn name(&self) -> &str {
        &self.name
    }

    #[inline]
    fn output(&self, xc: &ControllerState, m: &Measurement, cmd: &RateCommand) -> Torques {
        self.output_scheduled(xc, m, cmd).0
    }

    #[inline]
    fn output_scheduled(
        &self,
        xc: &ControllerState,
        m: &Measurement,
        cmd: &RateCommand,
    ) -> (Torques, Option<Schedule>) {
        self.output_scheduled_sc(xc, m, cmd, None)
    }

    #[inline]
    fn output_scheduled_sc(
        &self,
        xc: &ControllerState,
        m: &Measurement,
        cmd: &RateCommand,
        psi_sc: Option<(f64, f64)>,
    ) -> (Torques, Option<Schedule>) {
        let (u, sch) = self.output_at(xc, m, cmd, psi_sc);
        (u, Some(sch))
    }

    #[inline]
    fn state_derivative(&self, _xc: &ControllerState, m: &Measurement, cmd: &RateCommand) -> ControllerState {
        ControllerState::new(m.omega_ey - cmd.omega_ey, 0.0, m.omega_ez - cmd.omega_ez, 0.0)
    }

    fn schedule(&self, m: &Measurement) -> Option<Schedule> {
        Some(self.schedule_of(m))
    }

    /// The sampled-data law: the weighted sum of the vertex gains (`ScheduledStateFeedback::gain_at`),
    /// so that an exported controller (the same arithmetic in C and Rust) is this one bit for bit.
    #[inline]
    fn sample(
        &self,
        xc: &ControllerState,
        m: &Measurement,
        cmd: &RateCommand,
        ts: f64,
        limit: &super::MotorLimit,
    ) -> (Torques, ControllerState) {
        self.sample_offset(xc, m, cmd, ts, limit, None)
    }

    /// The same with a feed-forward `offset` in the torque the anti-windup sees.
    #[inline]
    fn sample_with(
        &self,
        xc: &ControllerState,
        m: &Measurement,
        cmd: &RateCommand,
        ts: f64,
        limit: &super::MotorLimit,
        offset: &Torques,
    ) -> (Torques, ControllerState) {
        self.sample_offset(xc, m, cmd, ts, limit, Some(offset))
    }

    fn schedule_sc(&self, m: &Measurement, psi_sc: Option<(f64, f64)>) -> Option<Schedule> {
        let (sp, cp) = psi_sc.unwrap_or_else(|| m.psi.sin_cos());
        Some(self.schedule_of_sc(m, sp, cp))
    }
}

impl ScheduledStateFeedback {
    /// [`Controller::sample`], with `offset` added to the torque before the anti-windup (none: the
    /// torque as it always was, bit for bit).
    #[inline]
    fn sample_offset(
        &self,
        xc: &ControllerState,
        m: &Measurement,
        cmd: &RateCommand,
        ts: f64,
        limit: &super::MotorLimit,
        offset: Option<&Torques>,
    ) -> (Torques, ControllerState) {
        let k = self.weighted_gain(&self.schedule_of(m).point);
        let x = Self::design_state(xc, m, cmd);
        let u = k * x;
        let mut u = Torques { elevation: u[0], azimuth: u[1] };
        if let Some(o) = offset {
            u = Torques { elevation: u.elevation + o.elevation, azimuth: u.azimuth + o.azimuth };
        }
        let mut next = xc + self.state_derivative(xc, m, cmd) * ts;
        limit.hold_integrators(&mut next, xc, &u, [k[(0, 0)], k[(1, 2)]], [x[1], x[3]]);
        (u, next)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    /// A measurement whose base rate projects to (omega_ax, omega_ay) at psi = 0.3.
    fn at(omega_ax: f64, omega_ay: f64) -> Measurement {
        let psi: f64 = 0.3;
        let (s, c) = psi.sin_cos();
        // invert eqs 53-54: p = c w_ax - s w_ay, q = s w_ax + c w_ay
        Measurement {
            base_omega: Vector3::new(c * omega_ax - s * omega_ay, s * omega_ax + c * omega_ay, 0.7),
            psi,
            ..Default::default()
        }
    }

    #[test]
    fn scheduled_gain_is_the_vertex_gain_at_each_vertex() {
        let k = ScheduledStateFeedback::paper_eq48(Scheduling::Exact);
        assert_eq!(k.polytope().len(), 4);
        for (j, v) in k.polytope().vertices.iter().enumerate() {
            let s = k.schedule_of(&at(v.point.omega_ax, v.point.omega_ay));
            assert!(!s.clamped, "vertex {j}");
            assert!((s.point.omega_ax - v.point.omega_ax).abs() < 1e-12);
            assert!((s.point.omega_ay - v.point.omega_ay).abs() < 1e-12);
            let kj = k.gain_at(&s.point).unwrap();
            assert!((kj - k.gains()[j]).abs().max() < 1e-12, "vertex {j}: {kj} vs {}", k.gains()[j]);
        }
        // the vertex order is that of eqs 33-34: 1 (-,-), 2 (+,-), 3 (-,+), 4 (+,+)
        let signs: Vec<(f64, f64)> = k
            .polytope()
            .vertices
            .iter()
            .map(|v| (v.point.omega_ax.signum(), v.point.omega_ay.signum()))
            .collect();
        assert_eq!(signs, vec![(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)]);
    }

    #[test]
    fn weights_are_convex_and_reproduce_the_point() {
        for rule in [Scheduling::Exact, Scheduling::Paper] {
            let k = ScheduledStateFeedback::paper_eq48(rule);
            for i in 0..=20 {
                for j in 0..=20 {
                    let (ax, ay) = (-0.6 + 0.06 * i as f64, -0.6 + 0.06 * j as f64);
                    let s = k.schedule_of(&at(ax, ay));
                    let p = k.weights(&s.point).unwrap();
                    assert_eq!(p.len(), 4);
                    assert!(p.iter().all(|&v| v >= -1e-15), "{rule:?} ({ax},{ay}): {p:?}");
                    assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12, "{rule:?}: {p:?}");
                    if rule == Scheduling::Exact {
                        // the exact weights reproduce the (clamped) point from the vertices
                        let v = &k.polytope().vertices;
                        let rx: f64 = p.iter().zip(v).map(|(pj, vj)| pj * vj.point.omega_ax).sum();
                        let ry: f64 = p.iter().zip(v).map(|(pj, vj)| pj * vj.point.omega_ay).sum();
                        assert!(
                            (rx - s.point.omega_ax).abs() < 1e-12 && (ry - s.point.omega_ay).abs() < 1e-12
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn out_of_box_points_are_clamped_and_flagged() {
        let k = ScheduledStateFeedback::paper_eq48(Scheduling::Exact);
        let s = k.schedule_of(&at(0.8, -0.1));
        assert!(s.clamped);
        assert!((s.point.omega_ax - 0.5).abs() < 1e-12 && (s.point.omega_ay + 0.1).abs() < 1e-12);
        assert!((s.measured.omega_ax - 0.8).abs() < 1e-12);
        assert!(!k.schedule_of(&at(0.4, -0.1)).clamped);
        // a fixed-theta design does not schedule theta: another elevation is not "out of the box"
        let mut m = at(0.4, -0.1);
        m.theta = 0.3;
        let s = k.schedule_of(&m);
        assert!(!s.clamped && s.point.theta == 0.0 && s.measured.theta == 0.3);
    }

    #[test]
    fn output_is_gain_times_tracking_state() {
        let k = ScheduledStateFeedback::paper_eq48(Scheduling::Exact);
        let mut m = at(0.1, -0.2);
        m.omega_ey = 0.03;
        m.omega_ez = -0.01;
        let cmd = RateCommand { omega_ey: 0.1, omega_ez: 0.02 };
        let xc = ControllerState::new(0.2, 0.0, -0.4, 0.0);
        let x = SVector::<f64, 4>::new(0.2, 0.03 - 0.1, -0.4, -0.01 - 0.02);
        let u = k.output(&xc, &m, &cmd);
        let expect = k.gain_at(&k.schedule_of(&m).point).unwrap() * x;
        assert!((u.elevation - expect[0]).abs() < 1e-12 && (u.azimuth - expect[1]).abs() < 1e-12);
        let d = k.state_derivative(&xc, &m, &cmd);
        assert_eq!(d, ControllerState::new(0.03 - 0.1, 0.0, -0.01 - 0.02, 0.0));
    }

    #[test]
    fn nominal_gain_is_the_vertex_mean() {
        let k = ScheduledStateFeedback::paper_eq48(Scheduling::Exact);
        let n = k.nominal_gain();
        assert!((n[(0, 1)] + (68.3903 + 28.8318) / 2.0).abs() < 1e-12);
        assert!((n[(1, 3)] + (132.5956 + 35.2223) / 2.0).abs() < 1e-12);
        let paper = k.clone().with_rule(Scheduling::Paper).unwrap().nominal_gain();
        assert!((paper - n).abs().max() < 1e-12);
    }

    /// The polynomial form of K(p) is the weighted sum of the vertex gains up to rounding, for both
    /// rules, on boxes with 1, 2, 4 and 8 vertices, inside and outside the box.
    #[test]
    fn form_equals_the_weighted_sum() {
        use crate::lpv::{LpvForm, LpvModel, SchedulingBox, ThetaRange};
        use crate::model::GimbalParams;
        let mut rng = crate::rng::Rng::from_seed(11);
        let model = LpvModel::new(GimbalParams::paper(), LpvForm::Derived);
        let theta = |lo: f64, hi: f64| ThetaRange { min: lo, max: hi };
        let boxes = [
            SchedulingBox { omega_ax0: 0.5, omega_ay0: 0.5, theta: theta(0.0, 0.0) },
            SchedulingBox { omega_ax0: 0.3, omega_ay0: 0.7, theta: theta(-0.2, 0.6) },
            SchedulingBox { omega_ax0: 0.0, omega_ay0: 0.4, theta: theta(0.1, 0.1) },
            SchedulingBox { omega_ax0: 0.0, omega_ay0: 0.0, theta: theta(0.1, 0.5) },
            SchedulingBox { omega_ax0: 0.0, omega_ay0: 0.0, theta: theta(0.3, 0.3) },
        ];
        for b in boxes {
            let poly = model.polytope(&b).unwrap();
            let gains: Vec<Gain> =
                (0..poly.len()).map(|_| Gain::from_fn(|_, _| rng.uniform_in(-150.0, 150.0))).collect();
            let mut rules = vec![Scheduling::Exact];
            if poly.len() == 4 {
                rules.push(Scheduling::Paper);
            }
            for rule in rules {
                let k = ScheduledStateFeedback::new("k", gains.clone(), poly.clone(), rule).unwrap();
                for _ in 0..500 {
                    let pt = SchedulingPoint::new(
                        rng.uniform_in(-0.9, 0.9),
                        rng.uniform_in(-0.9, 0.9),
                        rng.uniform_in(-0.4, 0.8),
                    );
                    let sum = k.gain_at(&pt).unwrap();
                    assert_eq!(sum, crate::lpv::blend_gains(&k.weights(&pt).unwrap(), &gains));
                    let form = k.form_gain(&pt);
                    assert!(
                        (form - sum).abs().max() <= 1e-13 * 150.0,
                        "{b:?} {rule:?} {pt:?}: {form} vs {sum}"
                    );
                    // the torque the stages use: the terms times the state, combined
                    let m = Measurement {
                        psi: 0.0,
                        base_omega: nalgebra::Vector3::new(pt.omega_ax, pt.omega_ay, 0.0),
                        theta: pt.theta,
                        omega_ey: 0.01,
                        omega_ez: -0.02,
                    };
                    let xc = ControllerState::new(0.03, 0.0, -0.04, 0.0);
                    let cmd = RateCommand { omega_ey: 0.05, omega_ez: 0.0 };
                    let u = k.output(&xc, &m, &cmd);
                    let x = ScheduledStateFeedback::design_state(&xc, &m, &cmd);
                    let expect =
                        crate::lpv::blend_gains(&k.weights(&k.schedule_of(&m).point).unwrap(), &gains) * x;
                    assert!(
                        (u.elevation - expect[0]).abs() <= 1e-13 * 150.0
                            && (u.azimuth - expect[1]).abs() <= 1e-13 * 150.0
                    );
                }
            }
        }
    }

    /// A NaN measurement gives NaN torques (which the closed loop reports), a NaN point an error.
    #[test]
    fn nan_stays_nan() {
        let k = ScheduledStateFeedback::paper_eq48(Scheduling::Exact);
        let m = Measurement { base_omega: nalgebra::Vector3::new(f64::NAN, 0.0, 0.0), ..Default::default() };
        let u = k.output(&ControllerState::new(0.1, 0.0, 0.1, 0.0), &m, &RateCommand::default());
        assert!(u.elevation.is_nan() && u.azimuth.is_nan());
        assert!(k.gain_at(&SchedulingPoint::new(f64::NAN, 0.0, 0.0)).is_err());
    }

    #[test]
    fn gains_must_match_the_polytope() {
        let k = ScheduledStateFeedback::paper_eq48(Scheduling::Exact);
        let e = ScheduledStateFeedback::new(
            "x",
            k.gains()[..3].to_vec(),
            k.polytope().clone(),
            Scheduling::Exact,
        );
        assert!(e.unwrap_err().to_string().contains("3 gains for a polytope of 4"));
    }
}
