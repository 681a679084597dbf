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
}

impl ScheduledStateFeedback {
    /// A design from its vertex gains, one per vertex of `polytope`, in the polytope's vertex order.
    /// The paper's weight rule needs exactly four vertices.
    pub fn new(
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
        Ok(ScheduledStateFeedback { name: name.into(), gains, polytope, rule })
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
    pub fn with_rule(self, rule: Scheduling) -> Result<Self> {
        ScheduledStateFeedback::new(self.name, self.gains, self.polytope, rule)
    }

    /// The same design under another name.
    pub fn named(mut self, name: impl Into<String>) -> Self {
        self.name = name.into();
        self
    }

    /// The scheduling point of a measurement, clamped onto the box.
    pub(crate) fn schedule_of(&self, m: &Measurement) -> Schedule {
        let measured = SchedulingPoint::from_base(m.psi, m.theta, &m.base_omega);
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
    pub fn gain_at(&self, pt: &SchedulingPoint) -> Result<Gain> {
        Ok(match self.rule {
            Scheduling::Exact => blend_gains(&self.polytope.convex_weights_clamped(pt)?, &self.gains),
            Scheduling::Paper => {
                let c = self.polytope.bounds.clamp(pt);
                blend_gains(&paper_weights(c.omega_ax, c.omega_ay), &self.gains)
            }
        })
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
        // A non-finite measurement gives non-finite weights or an error: both become NaN torques,
        // which the closed loop's state check reports with the time and state.
        let sch = self.schedule_of(m);
        let k = self.gain_at(&sch.point).unwrap_or_else(|_| Gain::from_element(f64::NAN));
        let u = k * Self::design_state(xc, m, cmd);
        (Torques { elevation: u[0], azimuth: u[1] }, Some(sch))
    }

    #[inline]
    fn state_derivative(&self, _xc: &ControllerState, m: &Measurement, cmd: &RateCommand) -> ControllerState {
        ControllerState::new(m.omega_ey - cmd.omega_ey, 0.0, m.omega_ez - cmd.omega_ez, 0.0)
    }

    fn schedule(&self, m: &Measurement) -> Option<Schedule> {
        Some(self.schedule_of(m))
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
