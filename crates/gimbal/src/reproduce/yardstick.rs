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
pub(crate) struct YardstickRow {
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

/// A compensated controller against `pi-best` (issue #22's targets).
#[derive(Debug, Clone, Serialize)]
pub(crate) struct CompensatedRow {
    /// The controller's name.
    pub controller: String,
    /// What it is, in words (its law and its compensation).
    pub description: String,
    /// IAE (rad) in the four cells, as [`YardstickRow::iae`].
    pub iae: [f64; 4],
    /// `iae / pi-best's`.
    pub of_pi_best: [f64; 4],
    /// The target ratio per cell: [`TRACKING_TARGET`] in the tracking cells, [`COUPLING_TARGET`] in
    /// the coupling cells.
    pub target: [f64; 4],
    /// Every cell within its target.
    pub targets_met: bool,
    /// Peak |torque| (elevation, azimuth) over both runs, N m.
    pub peak_torque: [f64; 2],
    /// The stability check of its linearised loop near zero joint rate.
    pub check: Option<crate::metrics::frequency::compensation::CompensationCheck>,
}

/// Issue #22's target in the tracking cells: at most this times `pi-best`'s IAE.
pub(crate) const TRACKING_TARGET: f64 = 0.67;
/// Issue #22's target in the coupling cells.
pub(crate) const COUPLING_TARGET: f64 = 0.5;

/// Every controller with a compensation, against `pi-best`.
pub(crate) fn compensated_rows(rep: &Reproduction) -> Vec<CompensatedRow> {
    let target = CELLS.map(|(_, r)| if r == Role::Tracking { TRACKING_TARGET } else { COUPLING_TARGET });
    rows(rep)
        .into_iter()
        .filter_map(|row| {
            let (i, c) =
                rep.study.controllers.iter().enumerate().find(|(_, c)| c.setup.name == row.controller)?;
            c.setup.spec.compensation?;
            let peak =
                rep.study.runs.iter().filter(|r| r.controller == i && r.variant == Variant::Paper).fold(
                    [0.0f64; 2],
                    |a, r| {
                        let p = r.run.metrics.peak_torque;
                        [a[0].max(p[0]), a[1].max(p[1])]
                    },
                );
            // a design's file by its name: the study of examples/paper-study.toml and `reproduce`
            // (its files compiled in) say the same
            let description = match &c.setup.design {
                Some((path, _)) => c.description.replace(
                    &path.display().to_string(),
                    &path.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default(),
                ),
                None => c.description.clone(),
            };
            Some(CompensatedRow {
                controller: row.controller,
                description,
                iae: row.iae,
                targets_met: (0..4).all(|k| row.of_pi_best[k] <= target[k]),
                of_pi_best: row.of_pi_best,
                target,
                peak_torque: peak,
                check: c.compensation_check.clone(),
            })
        })
        .collect()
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
pub(crate) fn pi_best(rep: &Reproduction) -> Option<(usize, &PiBest)> {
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
pub(crate) fn rows(rep: &Reproduction) -> Vec<YardstickRow> {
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

/// The report's section on the compensated controllers (nothing without one).
pub(crate) fn compensation_section(r: &mut Report, rep: &Reproduction) {
    let rows = compensated_rows(rep);
    if rows.is_empty() {
        return;
    }
    r.section("Beyond the PI: friction and base-motion feed-forward");
    r.para(Text::plain(format!(
        "A compensated controller adds, at each of its samples and one sample late like its torque, the Coulomb friction \
         of the model with a smooth sign of the joint rate estimated from the gyros and the encoders (Tc_hat tanh(v / \
         v_s_hat)) and the torque the measured base rates put on each axis through the model's coupling terms. Its margins \
         are its feedback's: the feed-forward acts outside the linear loop. Near zero joint rate the friction \
         feed-forward is delayed positive rate feedback of slope Tc_hat / v_s_hat; the loop linearised there, with the \
         plant's own friction slope, is checked at every design point and at rest (spectral radius below 1). That is a \
         local, linear statement: it certifies neither the nonlinear loop nor a plant whose friction is softer than \
         modelled, nor stick-slip friction. Targets (issue #22): at most {TRACKING_TARGET}x `pi-best`'s IAE in the \
         tracking cells and {COUPLING_TARGET}x in the coupling cells."
    )));
    let mut tab = Table::new("Compensated controllers against `pi-best`: IAE ratio per cell").columns(&[
        "controller",
        "pitch tracking",
        "yaw coupling",
        "yaw tracking",
        "pitch coupling",
        "peak torque (N m)",
        "spectral radius at rest",
    ]);
    for row in &rows {
        let mut cells = vec![Cell::text(row.controller.clone())];
        cells.extend((0..4).map(|k| {
            Cell::num_sig(row.of_pi_best[k], 3).mark(if row.of_pi_best[k] <= row.target[k] {
                Mark::Good
            } else {
                Mark::Bad
            })
        }));
        cells.push(Cell::text(format!("{} / {}", sig(row.peak_torque[0], 3), sig(row.peak_torque[1], 3))));
        cells.push(match &row.check {
            Some(c) => Cell::num_sig(c.worst_spectral_radius, 4),
            None => Cell::text("not checked"),
        });
        tab = tab.row(cells);
    }
    r.table(tab.note("Marked good: within the issue's target for the cell."));
    for row in &rows {
        r.para(Text::new().code(row.controller.clone()).push(format!(": {}.", row.description).as_str()));
    }
}

/// The report's section (nothing without a `pi-best` controller).
pub(crate) fn section(r: &mut Report, rep: &Reproduction) {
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
