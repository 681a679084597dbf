//! The controller designed to a specification (`[paper] tuned`, `ftb-tuned` of the built-in study:
//! `examples/design-spec.toml`) against the paper's PI and the PI matched to its rate gains: the
//! four Table 2-3 cells, its own certificate against both runs, the guaranteed peak error beside the
//! measured one, how its d^2 was made up, and why the matched PI still wins where it does.

use super::paper_results::{Ctl, Exp, Role};
use super::{Reproduction, Variant, errors};
use crate::format::sig_trim as sig;
use crate::report::html::{Cell, Mark, Report, Table, Text};
use crate::study::StudyRun;
use crate::synthesis::budget::DisturbanceBudget;
use serde::Serialize;

/// The target of issue #10: at most this fraction of the paper's PI IAE in every cell.
pub(crate) const TARGET_OF_PI: f64 = 0.5;
/// The target of issue #21: at most this multiple of `pi-best`'s IAE in every cell (same margin
/// rule, delay and torque limit).
pub(crate) const TARGET_OF_PI_BEST: f64 = 1.1;

/// One Table 2-3 cell.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct TunedCell {
    /// `paper-pitch` or `paper-yaw`.
    pub experiment: &'static str,
    /// `tracking` or `coupling`.
    pub role: &'static str,
    /// The tuned design's IAE, rad.
    pub iae: f64,
    /// The paper's PI's, rad.
    pub pi_iae: f64,
    /// The matched PI's, rad.
    pub matched_iae: Option<f64>,
    /// `iae / pi_iae`.
    pub of_pi: f64,
    /// `iae / matched_iae`.
    pub of_matched: Option<f64>,
    /// `of_pi <= TARGET_OF_PI`.
    pub target_met: bool,
    /// `pi-best`'s IAE, rad (with a `pi-best` controller in the study).
    pub pi_best_iae: Option<f64>,
    /// `iae / pi_best_iae`.
    pub of_pi_best: Option<f64>,
}

/// The tuned design's own certificate against one run.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct TunedCoverage {
    /// The experiment.
    pub experiment: &'static str,
    /// Measured residual `int w'w`, N^2 m^2 s.
    pub residual: f64,
    /// Measured physical `int w'w`.
    pub physical: f64,
    /// The design's d^2.
    pub d2: f64,
    /// Both within d^2 (and x0 within c1).
    pub hypotheses_hold: bool,
    /// `max x'Rx <= c2^2`.
    pub within_c2: bool,
    /// The measured `max x'Rx`.
    pub max_xrx: f64,
    /// Measured peak `|e_y|`, `|e_z|`, deg/s.
    pub peak_deg_s: [f64; 2],
}

/// Everything the reproduction says about the tuned design.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct Tuned {
    /// The controller's name.
    pub controller: String,
    /// The matched PI's name.
    pub matched: Option<String>,
    /// The four cells, pitch tracking, pitch coupling, yaw tracking, yaw coupling.
    pub cells: Vec<TunedCell>,
    /// Both runs against its own certificate.
    pub coverage: Vec<TunedCoverage>,
    /// What the certificate guarantees, `c2 sqrt((R^-1)_ii)`, deg/s.
    pub guaranteed_peak_deg_s: [f64; 2],
    /// The design's d^2 and c2.
    pub d2: f64,
    /// The certified c2.
    pub c2: f64,
    /// How d^2 was made up, when the design has a `[budget]`.
    pub budget: Option<DisturbanceBudget>,
    /// The nominal integral-to-rate gain ratio ki/kp per axis (elevation, azimuth), rad/s: the zero
    /// of the equivalent PI.
    pub integral_zero: [f64; 2],
    /// The matched PI's zeros, rad/s.
    pub matched_zero: Option<[f64; 2]>,
    /// The nominal rate gains (elevation, azimuth), N m s/rad.
    pub rate_gain: [f64; 2],
    /// The peak motor torques over both runs (elevation, azimuth), N m.
    pub peak_torque: [f64; 2],
    /// The invariant-ellipsoid guarantee `|e_y|, |e_z| <=` for the budget's amplitude bounds, deg/s.
    pub peak_bound_deg_s: Option<[f64; 2]>,
    /// The search that made the design to its `[loop]` specification, if it has one.
    pub search: Option<crate::synthesis::loop_spec::LoopSearch>,
    /// Findings for a person: the target, the stretch target, what stops it.
    pub findings: Vec<String>,
}

fn run_of(rep: &Reproduction, exp: Exp, controller: usize) -> Option<&StudyRun> {
    rep.study
        .runs
        .iter()
        .find(|r| r.controller == controller && r.variant == Variant::Paper && rep.exp(r.experiment) == exp)
}

/// The comparison, for a study whose `[paper]` section names a `tuned` design.
pub(crate) fn tuned(rep: &Reproduction) -> Option<Tuned> {
    let (ti, mi) = rep.tuned()?;
    let c = &rep.study.controllers[ti];
    let (_, cert) = c.design.as_ref()?;
    let pi = rep.controller(Ctl::Pi);
    let best = super::yardstick::pi_best(rep).map(|(b, _)| b);
    let mut cells = Vec::new();
    let mut coverage = Vec::new();
    let mut peak_torque = [0.0f64; 2];
    for exp in Exp::ALL {
        let tr = run_of(rep, exp, ti)?;
        let pr = run_of(rep, exp, pi)?;
        let mr = mi.and_then(|m| run_of(rep, exp, m));
        let br = best.and_then(|b| run_of(rep, exp, b));
        for role in Role::ALL {
            let iae = errors(&tr.run.metrics, role).iae;
            let pi_iae = errors(&pr.run.metrics, role).iae;
            let matched_iae = mr.map(|m| errors(&m.run.metrics, role).iae);
            let pi_best_iae = br.map(|b| errors(&b.run.metrics, role).iae);
            let of_pi = iae / pi_iae;
            cells.push(TunedCell {
                experiment: exp.name(),
                role: role.name(),
                iae,
                pi_iae,
                matched_iae,
                of_pi,
                of_matched: matched_iae.map(|m| iae / m),
                target_met: of_pi <= TARGET_OF_PI,
                pi_best_iae,
                of_pi_best: pi_best_iae.map(|b| iae / b),
            });
        }
        let m = &tr.run.metrics;
        peak_torque = [peak_torque[0].max(m.peak_torque[0]), peak_torque[1].max(m.peak_torque[1])];
        let f = m.ftb?;
        coverage.push(TunedCoverage {
            experiment: exp.name(),
            residual: f.w_energy.residual,
            physical: f.w_energy.physical,
            d2: f.w_energy.d2,
            hypotheses_hold: f.hypotheses_hold(),
            within_c2: f.state_within_c2(),
            max_xrx: f.max_xrx,
            peak_deg_s: [m.pitch.max_abs.to_degrees(), m.yaw.max_abs.to_degrees()],
        });
    }
    let k = &cert.gains;
    let nom = |i: usize, j: usize| k.iter().map(|g| -g[(i, j)]).sum::<f64>() / k.len() as f64;
    let rate_gain = [nom(0, 1), nom(1, 3)];
    let integral_zero = [nom(0, 0) / rate_gain[0], nom(1, 2) / rate_gain[1]];
    let matched_zero = mi.and_then(|m| rep.study.pi_gains(m)).map(|g| g.1);
    let g = cert.guaranteed_peak();
    let mut t = Tuned {
        controller: c.setup.name.clone(),
        matched: mi.map(|m| rep.study.controllers[m].setup.name.clone()),
        cells,
        coverage,
        guaranteed_peak_deg_s: [g[0].to_degrees(), g[1].to_degrees()],
        d2: cert.d * cert.d,
        c2: cert.c2,
        budget: c.synthesis.as_ref().and_then(|d| d.budget.clone()),
        integral_zero,
        matched_zero,
        rate_gain,
        peak_torque,
        search: c.synthesis.as_ref().and_then(|d| d.loop_search.clone()),
        peak_bound_deg_s: c
            .synthesis
            .as_ref()
            .and_then(|d| d.peak_bound.as_ref())
            .map(|p| [p.bound[0].to_degrees(), p.bound[1].to_degrees()]),
        findings: Vec::new(),
    };
    t.findings = findings(&t);
    Some(t)
}

fn findings(t: &Tuned) -> Vec<String> {
    let mut v = Vec::new();
    let worst = t.cells.iter().map(|c| c.of_pi).fold(0.0, f64::max);
    let met = t.cells.iter().filter(|c| c.target_met).count();
    v.push(format!(
        "Target (IAE at most {} x the paper's PI in all four cells): {} ({met} of 4 cells; worst {} x).",
        TARGET_OF_PI,
        if met == t.cells.len() { "met" } else { "not met" },
        sig(worst, 3)
    ));
    let of_best: Vec<f64> = t.cells.iter().filter_map(|c| c.of_pi_best).collect();
    if of_best.len() == t.cells.len() {
        let met = of_best.iter().filter(|&&r| r <= TARGET_OF_PI_BEST).count();
        v.push(format!(
            "Against pi-best, the best PI under the same rule, delay and torque limit (target at most {} x in all \
             four cells): {} ({met} of 4 cells; {} x).",
            TARGET_OF_PI_BEST,
            if met == of_best.len() { "met" } else { "not met" },
            of_best.iter().map(|r| sig(*r, 3)).collect::<Vec<_>>().join(", ")
        ));
    }
    if let Some(s) = &t.search {
        let chosen = s.candidates.iter().find(|c| c.verdict.starts_with("chosen"));
        v.push(format!(
            "The search for it ({} Hz, {} sample(s) of delay, PM >= {} deg, GM >= {} dB, {} / {} N m): {} LMI designs \
             (disks {} rad/s), {} finalists, {} LMI solves, {} closed-loop runs, {} margin checks{} (its wall and work \
             times: summary.json tuned.search.seconds, work_s).",
            sig(s.spec.sample_rate_hz, 4),
            s.spec.computation_delay_samples,
            s.spec.phase_margin_deg,
            s.spec.gain_margin_db,
            s.spec.torque_max_nm[0],
            s.spec.torque_max_nm[1],
            s.lmi_designs.len(),
            s.lmi_designs.iter().map(|d| sig(d.0, 3)).collect::<Vec<_>>().join(", "),
            s.candidates.len(),
            s.lmi_solves,
            s.runs,
            s.margin_checks,
            chosen
                .map(|c| format!(
                    "; chosen: disk {} rad/s, gain trims {} / {}, integral trims {} / {}, smallest PM {} / {} deg, GM {} / {} dB",
                    sig(c.disk_rad_s, 3),
                    sig(c.gain_scale[0], 3),
                    sig(c.gain_scale[1], 3),
                    sig(c.integral_scale[0], 3),
                    sig(c.integral_scale[1], 3),
                    sig(c.phase_margin_deg[0], 4),
                    sig(c.phase_margin_deg[1], 4),
                    sig(c.gain_margin_db[0], 3),
                    sig(c.gain_margin_db[1], 3)
                ))
                .unwrap_or_default()
        ));
    }
    let covered = t.coverage.iter().all(|c| c.hypotheses_hold && c.within_c2);
    v.push(format!(
        "Its own certificate covers both runs: {} (residual int w'w {} against d^2 = {}; max x'Rx {} against c2^2 = {}).",
        if covered { "yes" } else { "no" },
        t.coverage.iter().map(|c| sig(c.residual, 3)).collect::<Vec<_>>().join(" and "),
        sig(t.d2, 4),
        t.coverage.iter().map(|c| sig(c.max_xrx, 3)).collect::<Vec<_>>().join(" and "),
        sig(t.c2 * t.c2, 4)
    ));
    let peak =
        t.coverage.iter().fold([0.0f64; 2], |a, c| [a[0].max(c.peak_deg_s[0]), a[1].max(c.peak_deg_s[1])]);
    v.push(format!(
        "Peak errors: measured |e_y| {} and |e_z| {} deg/s; guaranteed {} and {} deg/s. The certificate covers every \
         disturbance of energy d^2, however concentrated in time; the physical ones are amplitude-bounded, hence the factor.",
        sig(peak[0], 3),
        sig(peak[1], 3),
        sig(t.guaranteed_peak_deg_s[0], 4),
        sig(t.guaranteed_peak_deg_s[1], 4)
    ));
    if let Some(pb) = t.peak_bound_deg_s {
        v.push(format!(
            "Peak guarantee for amplitude-bounded disturbances (an invariant ellipsoid of the continuous-time loop \
             with the budget's per-channel amplitudes): |e_y| <= {} and |e_z| <= {} deg/s, {} and {} x the measured \
             peaks (the runs are sampled with one sample of delay, which this certificate does not model).",
            sig(pb[0], 4),
            sig(pb[1], 4),
            sig(pb[0] / peak[0].max(f64::MIN_POSITIVE), 3),
            sig(pb[1] / peak[1].max(f64::MIN_POSITIVE), 3)
        ));
    }
    if let Some(mz) = t.matched_zero {
        let lost: Vec<&TunedCell> =
            t.cells.iter().filter(|c| c.of_matched.is_some_and(|r| r > 1.0)).collect();
        if lost.is_empty() {
            v.push("Stretch target (no worse than the matched PI): met in all four cells.".into());
        } else {
            v.push(format!(
                "Stretch target (no worse than the PI matched to its rate gains {} / {} N m s/rad): lost in {} of 4 cells \
                 (the tuned design's IAE is {} x the matched PI's). Why: integral action. The equivalent PI zero of \
                 the state feedback, ki/kp, is {} / {} rad/s against the matched PI's {} / {} rad/s, so friction and \
                 the 3 Hz base motion are integrated out about {} times more slowly. The objective that closes it is a \
                 decay rate (pole region Re(lambda) <= -25 1/s) together with the peak objective; on these LMIs, with \
                 one common X, raising the decay rate from 5 to 10 and 15 1/s lowered the rate gains (to 58 and 40 N m \
                 s/rad) and loosened the guarantee (162 and 206 deg/s), and 25 1/s ends in a numerical failure \
                 (docs/experiments.md, section \"Designed to a specification\").",
                sig(t.rate_gain[0], 4),
                sig(t.rate_gain[1], 4),
                lost.len(),
                lost.iter().map(|c| sig(c.of_matched.unwrap_or(f64::NAN), 3)).collect::<Vec<_>>().join(", "),
                sig(t.integral_zero[0], 3),
                sig(t.integral_zero[1], 3),
                sig(mz[0], 3),
                sig(mz[1], 3),
                sig(mz[0] / t.integral_zero[0].max(f64::MIN_POSITIVE), 2)
            ));
        }
    }
    v
}

impl Tuned {
    /// For the terminal: the four cells and the findings.
    pub(crate) fn text(&self) -> String {
        let mut o = format!(
            "Designed to a specification (`{}`, examples/design-spec.toml) against the paper's PI{}:\n",
            self.controller,
            self.matched.as_ref().map(|m| format!(" and `{m}`")).unwrap_or_default()
        );
        o += "  experiment   error     IAE tuned    IAE PI     tuned/PI  tuned/matched  tuned/pi-best\n";
        for c in &self.cells {
            o += &format!(
                "  {:<12} {:<8} {:>10} {:>10} {:>10} {:>12} {:>14}\n",
                c.experiment,
                c.role,
                sig(c.iae, 4),
                sig(c.pi_iae, 4),
                sig(c.of_pi, 3),
                c.of_matched.map(|r| sig(r, 3)).unwrap_or_default(),
                c.of_pi_best.map(|r| sig(r, 3)).unwrap_or_default()
            );
        }
        for f in &self.findings {
            o += &format!("  {f}\n");
        }
        o
    }

    /// The report's section.
    pub(crate) fn section(&self, r: &mut Report) {
        r.section("Designed to a specification");
        r.para(Text::new().push("The controller ").code(self.controller.clone()).push(
            " is designed from examples/design-spec.toml, a specification in engineering terms: the loop as it runs (1 kHz, \
             one sample of computation delay, PM >= 45 deg and GM >= 6 dB on each axis at every vertex, 2 N m), the \
             disturbance budget d derived from the physical bounds of these runs (Coulomb level, cable, base rate amplitude \
             and frequency, command, motor torque), R and c2 from a peak-error tolerance. The tool searched the synthesis's \
             knobs (disk, damping cone, decay, c1, alpha, per-axis trims), every candidate's margins measured on the sampled \
             loop with the delay, and certified the lowest-IAE one (FTB conditions and the sampled loop's Lyapunov \
             certificate). It runs sampled at that rate with that delay, on the same plant, Table 1's friction included, \
             beside the paper's PI, a PI matched to its rate gains and pi-best (docs/synthesis.md, section 16).",
        ));
        let mut t =
            Table::new("IAE of the designed controller against the paper's PI and the matched PI (rad)")
                .columns(&[
                    "experiment",
                    "error",
                    "tuned",
                    "PI",
                    "matched PI",
                    "tuned / PI",
                    "tuned / matched",
                    "tuned / pi-best",
                ]);
        for c in &self.cells {
            t = t.row(vec![
                Cell::text(c.experiment),
                Cell::text(c.role),
                Cell::num_sig(c.iae, 4),
                Cell::num_sig(c.pi_iae, 4),
                c.matched_iae.map(|v| Cell::num_sig(v, 4)).unwrap_or_else(Cell::empty),
                Cell::num_sig(c.of_pi, 3).mark(if c.target_met { Mark::Good } else { Mark::Bad }),
                c.of_matched.map(|v| Cell::num_sig(v, 3)).unwrap_or_else(Cell::empty),
                c.of_pi_best
                    .map(|v| {
                        Cell::num_sig(v, 3).mark(if v <= TARGET_OF_PI_BEST { Mark::Good } else { Mark::Bad })
                    })
                    .unwrap_or_else(Cell::empty),
            ]);
        }
        r.table(t.note(format!(
            "Targets: tuned / PI at most {TARGET_OF_PI} in every cell; tuned / pi-best at most {TARGET_OF_PI_BEST}."
        )));
        if let Some(b) = &self.budget {
            let mut t = Table::new(format!(
                "How d\u{b2} = {} was made up: the peak of w per channel, N m (d\u{b2} = T (b_el\u{b2} + b_az\u{b2}))",
                sig(b.d2, 4)
            ))
            .columns(&["cause", "elevation", "azimuth", "T |peak|\u{b2} alone", "what"]);
            for term in &b.terms {
                t = t.row(vec![
                    Cell::text(term.cause.clone()),
                    Cell::num_sig(term.peak[0], 4),
                    Cell::num_sig(term.peak[1], 4),
                    Cell::num_sig(term.energy, 4),
                    Cell::text(term.what.clone()),
                ]);
            }
            r.table(t);
        }
        r.list(self.findings.iter().map(|f| Text::plain(f.clone())));
        if let Some(s) = &self.search {
            r.para(Text::plain(format!(
                "The search took {} s wall, {} s of work (its solves', runs' and margin checks' own times summed), \
                 beside the study's other tasks.",
                sig(s.seconds, 3),
                sig(s.work_s, 3)
            )));
        }
    }
}
