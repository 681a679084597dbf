//! The yardstick: every controller of the study against `pi-best`, the best PI for the loop as it
//! runs (sampled, one sample of computation delay, PM >= 45 deg, GM >= 6 dB, 2 N m), in the four
//! Table 2-3 cells; and how `pi-best` was found (gains, margins at each design point, the sampled
//! certificate, the search's cost).

use super::paper_results::{Exp, Role};
use super::{Reproduction, Variant, errors};
use crate::control::{ControllerKind, Sampling};
use crate::format::sig_trim as sig;
use crate::report::html::{Cell, Mark, Report, Table, Text};
use crate::study::StudyController;
use crate::tune::PiBest;
use serde::Serialize;

/// One controller's IAE in the four cells against `pi-best`'s.
#[derive(Debug, Clone, Serialize)]
pub struct YardstickRow {
    /// The controller's name.
    pub controller: String,
    /// How it runs, in words (continuous, or the rate and the delay).
    pub runs: String,
    /// IAE (rad), pitch tracking, yaw coupling (paper-pitch), yaw tracking, pitch coupling
    /// (paper-yaw).
    pub iae: [f64; 4],
    /// `iae / pi-best's`, same order.
    pub of_pi_best: [f64; 4],
}

/// The cells in table order: (experiment, role).
const CELLS: [(Exp, Role); 4] = [
    (Exp::Pitch, Role::Tracking),
    (Exp::Pitch, Role::Coupling),
    (Exp::Yaw, Role::Tracking),
    (Exp::Yaw, Role::Coupling),
];

fn runs_as(c: &StudyController) -> String {
    match c.sampling {
        Sampling::Continuous => "continuous".into(),
        Sampling::Sampled { rate_hz } => format!("{} Hz, delay {}", sig(rate_hz, 4), c.delay_samples),
    }
}

/// The `pi-best` controller of the study (the first), with its tuning.
pub fn pi_best(rep: &Reproduction) -> Option<(usize, &PiBest)> {
    rep.study
        .controllers
        .iter()
        .enumerate()
        .find(|(_, c)| c.setup.kind() == ControllerKind::PiBest)
        .and_then(|(i, c)| Some((i, c.tuning.as_ref()?)))
}

fn cell_iae(rep: &Reproduction, controller: usize, exp: Exp, role: Role) -> Option<f64> {
    let e = (0..rep.study.experiments.len()).find(|&e| rep.exp(e) == exp)?;
    let r = rep
        .study
        .runs
        .iter()
        .find(|r| r.experiment == e && r.controller == controller && r.variant == Variant::Paper)?;
    Some(errors(&r.run.metrics, role).iae)
}

/// Every controller's row against `pi-best` (none without a `pi-best` controller).
pub fn rows(rep: &Reproduction) -> Vec<YardstickRow> {
    let Some((b, _)) = pi_best(rep) else { return Vec::new() };
    let best: Vec<Option<f64>> = CELLS.iter().map(|&(e, r)| cell_iae(rep, b, e, r)).collect();
    let mut out = Vec::new();
    for (i, c) in rep.study.controllers.iter().enumerate() {
        let iae: Vec<Option<f64>> = CELLS.iter().map(|&(e, r)| cell_iae(rep, i, e, r)).collect();
        if iae.iter().chain(&best).any(Option::is_none) {
            continue;
        }
        let iae: [f64; 4] = std::array::from_fn(|k| iae[k].expect("checked"));
        let of: [f64; 4] = std::array::from_fn(|k| iae[k] / best[k].expect("checked"));
        out.push(YardstickRow { controller: c.setup.name.clone(), runs: runs_as(c), iae, of_pi_best: of });
    }
    out
}

/// The report's section (nothing without a `pi-best` controller).
pub fn section(r: &mut Report, rep: &Reproduction) {
    let Some((b, t)) = pi_best(rep) else { return };
    let name = rep.study.controllers[b].setup.name.clone();
    r.section("The yardstick: the best PI for the loop as it runs");
    r.para(Text::new().push("The controller ").code(name.clone()).push(format!(
        " is the PI per axis whose kp and zero minimise that axis' IAE summed over both experiments (its tracking and its \
         coupling cell), with phase margin >= {} deg and gain margin >= {} dB on the sampled loop at {} Hz with {} sample(s) \
         of computation delay, at every design point, and a peak torque of at most {} / {} N m in every run; it runs \
         sampled, with that delay (docs/synthesis.md, section 15). Every other controller is compared with it in the same \
         cells; a ratio above 1 means more error than the best PI. The paper's controllers run as the paper states them \
         (continuous time, no delay): a comparison that favours them.",
        t.spec.phase_margin_deg,
        t.spec.gain_margin_db,
        sig(t.spec.sample_rate_hz, 4),
        t.spec.computation_delay_samples,
        t.spec.torque_max_nm[0],
        t.spec.torque_max_nm[1],
    ).as_str()));
    let mut tab = Table::new(format!("IAE (rad) of every controller and its ratio to `{name}`")).columns(&[
        "controller",
        "runs",
        "pitch tracking",
        "yaw coupling",
        "yaw tracking",
        "pitch coupling",
        "/ best: pitch tr.",
        "yaw co.",
        "yaw tr.",
        "pitch co.",
    ]);
    for row in rows(rep) {
        let mut cells = vec![Cell::text(row.controller.clone()), Cell::text(row.runs.clone())];
        cells.extend(row.iae.iter().map(|v| Cell::num_sig(*v, 4)));
        cells.extend(
            row.of_pi_best
                .iter()
                .map(|v| Cell::num_sig(*v, 3).mark(if *v <= 1.1 { Mark::Good } else { Mark::Bad })),
        );
        tab = tab.row(cells);
    }
    r.table(tab.note("Marked good: within 1.1x of the best PI (issue #21's target for a design)."));
    let mut m =
        Table::new(format!("`{name}`: gains, and the loop as it runs at each design point")).columns(&[
            "point",
            "axis",
            "kp (N m s/rad)",
            "zero (rad/s)",
            "crossover (Hz)",
            "PM (deg)",
            "GM (dB)",
        ]);
    for (j, a) in t.analyses.iter().enumerate() {
        for (i, ax) in a.axes.iter().enumerate() {
            m = m.row(vec![
                Cell::text(format!("V{}", j + 1)),
                Cell::text(["pitch", "yaw"][i]),
                Cell::num_sig(t.kp[i], 5),
                Cell::num_sig(t.zero[i], 4),
                ax.crossover_hz.map(|v| Cell::num_sig(v, 4)).unwrap_or_else(Cell::empty),
                ax.phase_margin_deg.map(|v| Cell::num_sig(v, 4)).unwrap_or_else(Cell::empty),
                ax.gain_margin_db.map(|v| Cell::num_sig(v, 4)).unwrap_or_else(Cell::empty),
            ]);
        }
    }
    r.table(m);
    r.para(Text::plain(format!(
        "Found with {} closed-loop runs and {} margin checks in {} s of wall time ({} s of run time). The sampled loop \
         (zero-order hold, the delay line) is certified on the {} design points by one quadratic Lyapunov function: \
         x'Px falls by rho^2 = {} per sample at every vertex (rho = {}, a decay rate of {} 1/s; largest vertex spectral \
         radius {}), re-checked independently (margin {}). Peak torque {} / {} N m.",
        t.runs,
        t.margin_checks,
        sig(t.seconds, 3),
        sig(t.run_seconds, 3),
        t.certificate.vertices,
        sig(t.certificate.rho * t.certificate.rho, 4),
        sig(t.certificate.rho, 4),
        t.certificate.decay_rate.map(|v| sig(v, 4)).unwrap_or_default(),
        sig(t.certificate.spectral_radius, 4),
        sig(t.certificate.margin, 3),
        sig(t.trial.peak_torque[0], 3),
        sig(t.trial.peak_torque[1], 3),
    )));
}
