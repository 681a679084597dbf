//! The HTML report of a reproduction: setup, design and certificate, Tables 2-3 and the maxima,
//! figures in the manner of Figs. 3-5, the certificate against the runs, the no-Coulomb check,
//! and a discussion of where and why this project's numbers differ from the paper's.
//!
//! It is the study's report with the paper's sections: the study's setup tables
//! ([`crate::study::report`]'s `setup_tables`) and frequency-domain section, around the paper's
//! Tables 2-3, certificate, no-Coulomb check and discussion.
//!
//! Every number in the text is computed from the runs; statements that depend on the numbers
//! (a claim confirmed or not, assumptions met or not) are chosen by them.

use super::analysis::{Findings, max_abs, nominal, nominal_of, ratio, sensitivity_range};
use super::figures::{self, Traces};
use super::paper_results::{Ctl, Exp, Role, published};
use super::tables;
use super::{Reproduction, Variant};
use crate::error::Result;
use crate::report::html::{Cell, Mark, NoteKind, Report, Table, Text};
use crate::report::{sig, sig_trim};
use crate::sim::Signal;
use crate::study::StudyRun;

fn traces(exp: Exp, r: &StudyRun) -> Traces<'_> {
    let tr = &r.run.trajectory;
    let (command, joint_angle, tracking, coupling) = match exp {
        Exp::Pitch => (&tr.cmd_y, &tr.plant.theta, &tr.e_y, &tr.e_z),
        Exp::Yaw => (&tr.cmd_z, &tr.plant.psi, &tr.e_z, &tr.e_y),
    };
    Traces { t: &tr.plant.t, command, joint_angle, tracking, coupling, xrx: &tr.xrx }
}

/// A signal in deg/s, e.g. `3 sin(2 pi 3 t)`.
fn describe_signal(s: &Signal) -> String {
    let mut parts = Vec::new();
    if s.constant != 0.0 {
        parts.push(sig_trim(s.constant.to_degrees(), 4));
    }
    for w in &s.sines {
        let ph = if w.phase == 0.0 { String::new() } else { format!(" + {}", sig_trim(w.phase, 3)) };
        parts.push(format!(
            "{} sin(2\u{3c0} \u{b7} {} t{ph})",
            sig_trim(w.amplitude.to_degrees(), 4),
            sig_trim(w.frequency_hz, 4)
        ));
    }
    if parts.is_empty() { "0".into() } else { parts.join(" + ") }
}

/// Builds the report.
pub(crate) fn build(rep: &Reproduction) -> Result<Report> {
    let mut r = Report::new(
        "Reproduction of Chen et al., sec. 4: FTB gain-scheduled state feedback against a PI compensator",
    );
    r.subtitle(format!(
        "Two-axis gimbal line-of-sight stabilization. Produced by gimbal {} (`gimbal reproduce`, the study {}): the FTB \
         design, both experiments of the paper's sec. 4 with {} controllers, T = {} s.",
        env!("CARGO_PKG_VERSION"),
        rep.study.setup.file.as_ref().map(|p| p.display().to_string()).unwrap_or_else(|| rep.study.setup.name.clone()),
        rep.study.controllers.len(),
        sig_trim(rep.design.ftb.t, 4)
    ));
    let get = rep.errors_of(Variant::Paper);
    let findings = Findings::of(rep);

    // ------------------------------------------------------------------------------------------
    summary_section(&mut r, rep, &findings);
    setup_section(&mut r, rep);
    design_section(&mut r, rep);
    results_section(&mut r, rep, &get, &findings)?;
    certificate_section(&mut r, rep, &findings)?;
    if rep.study.runs.iter().any(|x| x.variant == Variant::NoCoulomb) {
        sensitivity_section(&mut r, rep);
    }
    if let Some(t) = super::tuned::tuned(rep) {
        t.section(&mut r);
    }
    super::yardstick::section(&mut r, rep);
    super::yardstick::compensation_section(&mut r, rep);
    crate::study::report::frequency_section(&mut r, &rep.study)?;
    discussion_section(&mut r, rep, &findings);
    files_section(&mut r, rep);
    r.footer(format!(
        "gimbal {}. Design {:.3} s, {} closed-loop runs {:.3} s on {} thread(s) ({:.3} s of run time in all).",
        env!("CARGO_PKG_VERSION"),
        rep.timing().design_s,
        rep.study.runs.len(),
        rep.timing().simulation_s,
        rep.timing().threads,
        rep.timing().simulation_sequential_s
    ));
    Ok(r)
}

fn ftb_metrics(rep: &Reproduction, exp: Exp, ctl: Ctl) -> Option<crate::metrics::FtbMetrics> {
    rep.run(exp, ctl, Variant::Paper).and_then(|r| r.run.metrics.ftb)
}

fn verdict(a: f64, b: f64) -> &'static str {
    match (a < 1.0, b < 1.0) {
        (true, true) => "confirmed",
        (false, false) => "not confirmed",
        _ => "confirmed in one experiment only",
    }
}

fn summary_section(r: &mut Report, rep: &Reproduction, f: &Findings) {
    r.section("Summary");
    let mut items: Vec<Text> = Vec::new();
    items.push(Text::new().strong("Controllers: ").push(&format!(
        "the paper's PI (eq 55); FTB, this project's design, synthesised from the paper's LMIs with its settings and \
         {}; FTB (eq 48), the gains the paper publishes; and a PI matched to the FTB design's rate gains{}. The \
         paper's FTB results are those of eq 48.",
        match rep.design.certified {
            Some(true) => "certified",
            Some(false) => "NOT certified",
            None => "not checked",
        },
        others_phrase(rep)
    )));

    let (cp, cy) = f.ftb_coupling;
    let (qp, qy) = f.eq48_coupling;
    items.push(Text::new().strong("Coupling (Table 3): ").push(&format!(
        "the claim that FTB suppresses the coupling better than the PI is {} for this project's design (FTB/PI coupling IAE \
         {} in the pitch experiment, {} in the yaw experiment) and {} for the eq-48 gains ({} and {}). The paper has {} \
         (pitch experiment) and no FTB value in the yaw experiment; its quoted maxima give {}.",
        verdict(cp, cy),
        sig(cp, 3),
        sig(cy, 3),
        verdict(qp, qy),
        sig(qp, 3),
        sig(qy, 3),
        sig(f.paper_coupling.0, 3),
        sig(f.paper_coupling.1, 3)
    )));

    let (tp, ty) = f.ftb_tracking;
    let (sp, sy) = f.eq48_tracking;
    items.push(Text::new().strong("Tracking (Table 2): ").push(&format!(
        "the claim that FTB tracks better is {} for this project's design (FTB/PI tracking IAE {} pitch, {} yaw) and {} \
         for the eq-48 gains ({} and {}); the paper has {} and {}.",
        verdict(tp, ty),
        sig(tp, 3),
        sig(ty, 3),
        verdict(sp, sy),
        sig(sp, 3),
        sig(sy, 3),
        sig(f.paper_tracking.0, 3),
        sig(f.paper_tracking.1, 3)
    )));

    let (k48, k) = (&f.k48, &f.k);
    items.push(Text::new().strong("Gains: ").push(&format!(
        "the paper's PI has kp = {} N m s/rad on both axes. The eq-48 rate gains are {} (pitch) and {} (yaw) at the centre \
         of the box, {} and {} times the PI's: the paper compares its FTB with a PI of {} bandwidth. This project's \
         design has rate gains of {} and {} and integral gains of {} and {}. The PI matched to it has {} the FTB's coupling \
         IAE in the pitch experiment and {} in the yaw experiment.",
        pi_kp(rep),
        sig(k48[0][1].abs(), 4),
        sig(k48[1][3].abs(), 4),
        sig(f.eq48_over_pi.0, 2),
        sig(f.eq48_over_pi.1, 2),
        if f.eq48_over_pi.0 > 2.0 && f.eq48_over_pi.1 > 2.0 { "far lower" } else { "comparable" },
        sig(k[0][1].abs(), 4),
        sig(k[1][3].abs(), 4),
        sig(k[0][0].abs(), 3),
        sig(k[1][2].abs(), 3),
        times(f.matched_over_ftb_coupling.0),
        times(f.matched_over_ftb_coupling.1)
    )));

    items.push(Text::new().strong("Magnitudes: ").push(&format!(
        "with the Coulomb friction of Table 1 ({}) the maximum errors of the paper's two controllers (PI, \
         eq 48) are {} to {} times the ones the paper quotes{}.",
        coulomb_level(f),
        sig(f.magnitude_range.0, 2),
        sig(f.magnitude_range.1, 2),
        sensitivity_phrase(f)
    )));

    let mut cert = Text::new().strong("Certificate: ");
    match (ftb_metrics(rep, Exp::Pitch, Ctl::Ftb), ftb_metrics(rep, Exp::Yaw, Ctl::Ftb)) {
        (Some(a), Some(b)) => {
            let within = a.state_within_c2() && b.state_within_c2();
            let hyp = a.hypotheses_hold() && b.hypotheses_hold();
            let eq48_hyp: Vec<bool> = Exp::ALL
                .iter()
                .filter_map(|&x| ftb_metrics(rep, x, Ctl::FtbEq48))
                .map(|m| m.hypotheses_hold())
                .collect();
            let eq48 = if eq48_hyp.iter().all(|h| *h == hyp) {
                " The same holds for the eq-48 runs."
            } else {
                " The eq-48 runs differ: see \u{201c}The certificate against the runs\u{201d}."
            };
            cert = cert.push(&format!(
                "this project's design is {}. Its runs keep max x'Rx at {} and {}, {} c2\u{b2} = {}; but the disturbance energy \
                 \u{222b}w'w is {} and {} against d\u{b2} = {}: {}{eq48}",
                match rep.design.certified {
                    Some(true) => "certified (checked independently)",
                    Some(false) => "NOT certified",
                    None => "not checked",
                },
                sig(a.max_xrx, 3),
                sig(b.max_xrx, 3),
                if within { "far below" } else { "not all below" },
                sig_trim(a.c2_sq, 6),
                sig(a.w_energy.physical, 3),
                sig(b.w_energy.physical, 3),
                sig_trim(a.w_energy.d2, 4),
                if hyp {
                    "within the budget, so the certificate applies."
                } else {
                    "over the budget, so these runs lie outside the design's assumptions and the certificate promises \
                     nothing for them."
                }
            ));
        }
        _ => cert = cert.push("no FTB run to check."),
    }
    items.push(cert);
    r.list(items);
}

/// The study's controllers beyond the paper's four, in words (empty when there are none).
fn others_phrase(rep: &Reproduction) -> String {
    let others: Vec<String> = (0..rep.study.controllers.len())
        .filter(|&i| rep.role(i).is_none())
        .map(|i| format!("`{}`", rep.study.controllers[i].setup.name))
        .collect();
    if others.is_empty() { String::new() } else { format!("; and, from the study, {}", others.join(", ")) }
}

/// The paper's PI gain in words: one value on both axes, or one per axis.
fn pi_kp(rep: &Reproduction) -> String {
    let kp = rep.pi.kp;
    if kp[0] == kp[1] {
        sig_trim(kp[0], 3)
    } else {
        format!("{} / {}", sig_trim(kp[0], 3), sig_trim(kp[1], 3))
    }
}

fn less_or_more(less: bool) -> &'static str {
    if less { "less" } else { "more" }
}

fn times(q: f64) -> String {
    if q < 1.0 { format!("{} times", sig(q, 2)) } else { format!("{} times", sig(q, 3)) }
}

/// The Coulomb level of Table 1 in words: "0.75 N m per joint" (or one value per joint).
fn coulomb_level(f: &Findings) -> String {
    let [el, az] = f.coulomb;
    if el == az {
        format!("{} N m per joint", sig_trim(el, 3))
    } else {
        format!("{} N m (elevation) and {} N m (azimuth)", sig_trim(el, 3), sig_trim(az, 3))
    }
}

/// What the Coulomb friction alone can put into the disturbance budget over the horizon.
fn coulomb_phrase(rep: &Reproduction, f: &Findings) -> String {
    let t = rep.design.ftb.t;
    let [el, az] = f.coulomb;
    let sum = if el == az {
        format!("2 \u{b7} {}\u{b2} \u{b7} {}", sig_trim(el, 3), sig_trim(t, 3))
    } else {
        format!("({}\u{b2} + {}\u{b2}) \u{b7} {}", sig_trim(el, 3), sig_trim(az, 3), sig_trim(t, 3))
    };
    format!(
        "{} of Coulomb friction over T = {} s alone can reach {sum} = {} against d\u{b2} = {}.",
        coulomb_level(f),
        sig_trim(t, 3),
        sig(f.coulomb_energy, 3),
        sig_trim(rep.design.ftb.d * rep.design.ftb.d, 4)
    )
}

fn sensitivity_phrase(f: &Findings) -> String {
    match f.no_coulomb_range {
        Some((lo, hi)) => format!(
            "; without it (viscous friction and cable kept) they are {} to {} times the paper's (see \u{201c}Without Coulomb friction\u{201d})",
            sig(lo, 2),
            sig(hi, 2)
        ),
        None => String::new(),
    }
}

fn setup_section(r: &mut Report, rep: &Reproduction) {
    r.section("Setup");
    let x = rep.experiment(Exp::Pitch);
    r.para(
        "The plant is this project's full nonlinear model of the two-axis gimbal (Newton-Euler in joint \
         coordinates, `docs/model.md`), not the paper's reduced equations: the errata of the paper's sec. 2 (`docs/paper-errata.md`) \
         do not enter the simulation. The gimbal is the paper's Table 1.",
    );
    crate::study::report::setup_tables(r, &rep.study);
    r.para(
        "The gimbal is the paper's Table 1 in SI units. The joint friction is that of the elevation joint (between \
         the gimbals) and of the azimuth joint (between base and outer gimbal). Table 1 prints the friction and \
         restraint units as \u{201c}kg m/rad/s\u{201d} and \u{201c}kg m/rad\u{201d}; they are read as N m s/rad and N m/rad \
         (erratum E14). The inertias violate the rigid-body triangle inequality (E15); only their combinations \
         enter, so the model stays well posed.",
    );
    let base = &x.scenario.base;
    let cmd_pts: Vec<String> = x
        .command
        .pitch
        .points()
        .iter()
        .map(|(t, v)| format!("({}, {})", sig_trim(*t, 4), sig_trim(v.to_degrees(), 4)))
        .collect();
    let hw = &x.hardware;
    let drift = hw.payload_gyros.pitch.drift.to_degrees() * 3600.0;
    let timing = &x.scenario.timing;
    r.subsection("Experiments");
    r.definitions([
        (
            Text::from("Base motion"),
            Text::from(format!(
                "p = {}, q = {}, r = {} (deg/s), in base coordinates. The paper prints \u{201c}{}\u{201d}: read as {}.",
                describe_signal(&base.p),
                describe_signal(&base.q),
                describe_signal(&base.r),
                crate::paper::BASE_MOTION_AS_PRINTED,
                base_reading(rep),
            )),
        ),
        (
            Text::from("Command"),
            Text::from(format!(
                "a trapezoidal rate on the tracking channel, piecewise linear through (t in s, rate in deg/s) {}; the other channel \
                 is commanded to zero. paper-pitch commands the pitch rate omega_ey, paper-yaw the yaw rate omega_ez (Fig. 1 below).",
                cmd_pts.join(", ")
            )),
        ),
        (
            Text::from("Initial state"),
            Text::from(format!(
                "psi = {} deg, theta = {} deg, joint rates {} and {} rad/s, all controller states zero.",
                sig_trim(x.scenario.initial[crate::model::PSI].to_degrees(), 3),
                sig_trim(x.scenario.initial[crate::model::THETA].to_degrees(), 3),
                sig_trim(x.scenario.initial[crate::model::PSI_DOT], 3),
                sig_trim(x.scenario.initial[crate::model::THETA_DOT], 3)
            )),
        ),
        (
            Text::from("Plant effects"),
            Text::from(format!(
                "{} (the Coulomb friction smoothed as T_c tanh(v / v_s)).",
                x.scenario.describe_plant()
            )),
        ),
        (
            Text::from("Sensors"),
            Text::from(format!(
                "payload rate gyros with a constant drift of {} deg/h (the paper's sec. 4), no noise, ideal bandwidth; ideal base gyro and \
                 encoders; no torque limit; continuous-time controllers.",
                sig_trim(drift, 3)
            )),
        ),
        (
            Text::from("Integration"),
            Text::from(format!(
                "fixed-step RK4, dt = {} s, {} s; error integrals by the trapezoid rule over every step; a CSV row every {} steps.",
                sig_trim(timing.dt(), 3),
                sig_trim(timing.duration(), 4),
                timing.output_every()
            )),
        ),
        (
            Text::from("Errors"),
            Text::from(format!(
                "e = commanded rate \u{2212} true line-of-sight rate (omega_ey for pitch, omega_ez for yaw), in rad/s; the tracking \
                 error is the commanded channel's, the coupling error the other channel's. IAE = \u{222b}|e| dt, ISE = \u{222b}e\u{b2} dt \
                 over [0, {} s] (eq 56).",
                sig_trim(timing.duration(), 4)
            )),
        ),
        (
            Text::from("Controllers"),
            Text::from(format!(
                "PI: eq 55, {} (s + {})/s on each axis. PI matched: kp = {} (pitch) and {} N m s/rad (yaw), zero {} rad/s: the \
                 FTB design's rate gains at the centre of its box. FTB: u = K(p) x, eq 46, with this project's design below; FTB (eq \
                 48): the same law with the paper's published gains.",
                pi_kp(rep),
                sig_trim(rep.pi.zero[0], 3),
                sig(rep.pi_matched.kp[0], 4),
                sig(rep.pi_matched.kp[1], 4),
                sig_trim(rep.pi_matched.zero[0], 3)
            )),
        ),
    ]);
    r.note(
        NoteKind::Info,
        "Choices the paper leaves open, made explicit",
        vec![
            Text::from(format!(
                "Fig. 3 is not available as numbers: the trapezoid above (peak {} deg/s, as the text says) is this project's \
                 choice. So are the design elevation ({}), R ({}), the reading of the base motion, the smoothing of the \
                 Coulomb friction (under Plant effects), and the exact scheduling weights in place of eqs 49-52.",
                sig_trim(max_abs(&x.command.pitch.points().iter().map(|p| p.1).collect::<Vec<_>>()).to_degrees(), 3),
                design_theta(rep),
                if rep.design.ftb.r == nalgebra::Matrix4::identity() { "= I" } else { "see design.json" }
            )),
            Text::from(
                "The paper does not say what its Coulomb friction was in simulation, nor its integration method or step. \
                 Table 1 is used in full here; \u{201c}Without Coulomb friction\u{201d} shows what removing the Coulomb friction changes.",
            ),
        ],
    );
}

fn gain_table(rep: &Reproduction) -> Table {
    let paper = super::design::paper_gains();
    let same = rep.design.ftb.gains.len() == paper.len()
        && rep
            .design
            .gain_rows()
            .iter()
            .zip(&paper)
            .all(|(a, b)| (0..2).all(|i| (0..4).all(|j| a[i][j] == b[(i, j)])));
    let mut t = Table::new(if same {
        "The FTB vertex gains K_j: the paper's eq 48, used as printed (N m/rad for the integral states, N m s/rad for the rates)."
            .to_string()
    } else {
        "The FTB vertex gains K_j of this design beside eq 48 (N m/rad for the integral states, N m s/rad for the rates)."
            .to_string()
    })
    .header({
        let mut h = vec![Cell::head("vertex").rows(2), Cell::head("torque").rows(2)];
        if !same {
            h.push(Cell::head("").rows(2));
        }
        h.push(Cell::head("gain on the state x").span(4));
        h
    })
    .header(vec![
        Cell::head_num("\u{222b}e_y"),
        Cell::head_num("e_y"),
        Cell::head_num("\u{222b}e_z"),
        Cell::head_num("e_z"),
    ]);
    let fmt = |v: f64, muted: bool| {
        let c = Cell::num_str(if same || muted { sig_trim(v, 7) } else { sig(v, 5) });
        if muted { c.mark(Mark::Muted) } else { c }
    };
    for (j, g) in rep.design.gain_rows().iter().enumerate() {
        let nrows = if same { 2 } else { 4 };
        for (i, name) in ["T_el", "T_az"].iter().enumerate() {
            let mut row = Vec::new();
            if i == 0 {
                row.push(Cell::head(format!("K_{}", j + 1)).rows(nrows));
            }
            row.push(Cell::head(*name).rows(if same { 1 } else { 2 }));
            if !same {
                row.push(Cell::head("this design"));
            }
            row.extend((0..4).map(|c| fmt(g[i][c], false)));
            t = t.row(row);
            if !same && let Some(p) = paper.get(j) {
                let mut row = vec![Cell::head("eq 48").mark(Mark::Muted)];
                row.extend((0..4).map(|c| fmt(p[(i, c)], true)));
                t = t.row(row);
            }
        }
    }
    t.note(
        "Vertex order of eqs 33-34 as corrected (erratum E12): K_1 at (\u{2212}omega_ax0, \u{2212}omega_ay0), K_2 at (+, \u{2212}), \
         K_3 at (\u{2212}, +), K_4 at (+, +). The state is the tracking form of eq 22: integrals of the rate errors and the rate errors.",
    )
}

fn design_section(r: &mut Report, rep: &Reproduction) {
    r.section("Design and certificate");
    let d = &rep.design;
    r.para(format!("The FTB design (the paper's sec. 3, eqs 39-47): {}.", d.origin));
    r.definitions(
        d.settings
            .iter()
            .map(|s| (Text::from(s.name.clone()), Text::from(format!("{} ({})", s.value, s.source)))),
    );
    r.table(gain_table(rep));
    for (name, k) in [
        ("this design", nominal(rep)),
        (
            "eq 48",
            nominal_of(&super::design::paper_gains().iter().map(super::design::rows).collect::<Vec<_>>()),
        ),
    ] {
        let (tp, ty) = (ratio(k[0][1].abs(), k[0][0].abs()), ratio(k[1][3].abs(), k[1][2].abs()));
        let integral = if tp > 2.0 * d.ftb.t && ty > 2.0 * d.ftb.t {
            format!(
                "far beyond T = {} s: in effect P control of the rates, with no integral action to speak of",
                sig_trim(d.ftb.t, 3)
            )
        } else {
            format!("within T = {} s: real integral action", sig_trim(d.ftb.t, 3))
        };
        r.para(format!(
            "At the centre of the box the gain of {name} is K = [{}; {}]: rate feedback of {} (pitch) and {} N m s/rad (yaw), \
             integral gains of {} and {} N m/rad, with time constants |K_rate / K_int| of {} s and {} s, {integral}.",
            k[0].iter().map(|v| sig(*v, 4)).collect::<Vec<_>>().join(", "),
            k[1].iter().map(|v| sig(*v, 4)).collect::<Vec<_>>().join(", "),
            sig(k[0][1], 4),
            sig(k[1][3], 4),
            sig(k[0][0], 3),
            sig(k[1][2], 3),
            sig(tp, 3),
            sig(ty, 3),
        ));
    }
    r.para(
        "A feasibility problem has many solutions: the solver returns one of them, not the paper's. Only this project's \
         design carries a certificate checked here; the eq-48 gains are used as printed.",
    );
    r.subsection("Certificate");
    match d.certified {
        Some(true) => r.note(
            NoteKind::Info,
            "The certificate was checked independently",
            d.certificate.iter().map(Text::from).collect(),
        ),
        Some(false) => r.note(
            NoteKind::Danger,
            "The certificate did not pass its independent check",
            d.certificate.iter().map(Text::from).collect(),
        ),
        None => r.note(NoteKind::Warning, "No certificate", d.certificate.iter().map(Text::from).collect()),
    };
    for w in &d.warnings {
        r.note(NoteKind::Warning, "Design warning", vec![Text::from(w.clone())]);
    }
    if !d.spectra.is_empty() {
        let mut t =
            Table::new("Closed-loop eigenvalues of the design model at each vertex, A_j + B_j K_j (rad/s).")
                .num_columns(&["vertex", "eigenvalues", "slowest", "fastest"]);
        for (j, s) in d.spectra.iter().enumerate() {
            let mut ev = s.clone();
            ev.sort_by(|a, b| b.0.partial_cmp(&a.0).unwrap_or(std::cmp::Ordering::Equal));
            let txt: Vec<String> = ev
                .iter()
                .filter(|z| z.1 >= 0.0)
                .map(|z| {
                    if z.1 == 0.0 { sig(z.0, 4) } else { format!("{} \u{b1} {}j", sig(z.0, 4), sig(z.1, 4)) }
                })
                .collect();
            let slow = ev.first().map(|z| z.0).unwrap_or(f64::NAN);
            let fast = ev.last().map(|z| z.0).unwrap_or(f64::NAN);
            t = t.row(vec![
                Cell::head(format!("K_{}", j + 1)),
                Cell::num_str(txt.join(", ")),
                Cell::num(slow).mark(if slow < 0.0 { Mark::None } else { Mark::Bad }),
                Cell::num(fast),
            ]);
        }
        r.table(t.note(
            "Stable where every real part is negative. The slowest eigenvalue belongs to the integral states; its time \
             constant (1/|Re|) is what the integral action needs to act.",
        ));
    }
}

fn results_section(
    r: &mut Report,
    rep: &Reproduction,
    get: &dyn Fn(Exp, Ctl, Role) -> Option<tables::Errors>,
    f: &Findings,
) -> Result<()> {
    r.section("Results: Tables 2 and 3, the quoted maxima");
    let (mean, peak) = f.paper_mean_error;
    r.para(format!(
        "Each table lays the numbers out as the paper does, with this project's values under the paper's. IAE and ISE are of \
         the error in rad/s, as the paper's values are (a mean |e| of {} deg/s for Table 2's PI pitch IAE, {} \
         with its {} deg/s peak; in deg/s it would be {} deg/s).",
        sig(mean, 2),
        if mean <= peak { "consistent" } else { "inconsistent" },
        sig_trim(peak, 3),
        sig(mean.to_radians(), 2)
    ));
    let others = rep.others(Variant::Paper);
    r.table(tables::table2(get, &others));
    r.table(tables::table3(get, &others));
    r.table(tables::maxima(get, &others));
    r.subsection("Figures");
    let ftb_pitch = rep.run(Exp::Pitch, Ctl::Ftb, Variant::Paper).expect("main run");
    let tr = traces(Exp::Pitch, ftb_pitch);
    let (lag, lag_t) = figures::angle_lag(&tr);
    r.figure(
        &figures::command(Exp::Pitch, &tr),
        format!(
            "Command of the pitch experiment, in the manner of the paper's Fig. 3: (a) the commanded pitch line-of-sight rate, \
             (b) its integral (the framework angle the command implies) and the elevation joint angle theta of the FTB run, which \
             lags it by up to {} deg (at t = {} s): the FTB's rate error, integrated. The yaw experiment commands the same \
             profile on the yaw channel.",
            sig(lag.to_degrees(), 2),
            sig_trim(lag_t, 3)
        ),
        Some("fig-command"),
    )?;
    for (exp, fig) in [(Exp::Pitch, 4), (Exp::Yaw, 5)] {
        let runs: Vec<(Ctl, Traces<'_>)> = Ctl::ALL
            .iter()
            .filter_map(|&c| rep.run(exp, c, Variant::Paper).map(|x| (c, traces(exp, x))))
            .collect();
        let max_of = |c: Ctl, role: Role| {
            get(exp, c, role).map(|x| sig(x.max_abs.to_degrees(), 3)).unwrap_or_default()
        };
        let pp = |c: Ctl, role: Role| {
            published(exp, role, c).map(|p| sig_trim(p.max_deg_s, 3)).unwrap_or_default()
        };
        let caption = format!(
            "{}: tracking and coupling errors with the PI, the matched PI, this project's FTB design and the eq-48 gains, in \
             the manner of the paper's Fig. {fig}. Peaks here (deg/s): tracking {} (PI), {} (FTB), {} (eq 48); coupling {} (PI), \
             {} (FTB), {} (eq 48). The paper quotes tracking {} (PI) and {} (FTB), coupling {} and {}.",
            match exp {
                Exp::Pitch => "Pitch experiment (paper-pitch)",
                Exp::Yaw => "Yaw experiment (paper-yaw)",
            },
            max_of(Ctl::Pi, Role::Tracking),
            max_of(Ctl::Ftb, Role::Tracking),
            max_of(Ctl::FtbEq48, Role::Tracking),
            max_of(Ctl::Pi, Role::Coupling),
            max_of(Ctl::Ftb, Role::Coupling),
            max_of(Ctl::FtbEq48, Role::Coupling),
            pp(Ctl::Pi, Role::Tracking),
            pp(Ctl::Ftb, Role::Tracking),
            pp(Ctl::Pi, Role::Coupling),
            pp(Ctl::Ftb, Role::Coupling),
        );
        let more: Vec<(String, Traces<'_>)> = rep
            .study
            .runs
            .iter()
            .filter(|x| {
                x.variant == Variant::Paper
                    && rep.exp(x.experiment) == exp
                    && rep.role(x.controller).is_none()
            })
            .map(|x| (rep.label(x.controller), traces(exp, x)))
            .collect();
        r.figure(&figures::errors(exp, &runs, &more), caption, Some(&format!("fig-{}", exp.name())))?;
    }
    Ok(())
}

fn certificate_section(r: &mut Report, rep: &Reproduction, findings: &Findings) -> Result<()> {
    r.section("The certificate against the runs");
    r.para(
        "The FTB certificate (eq 37) promises x'Rx \u{2264} c2\u{b2} on [0, T] for every run that starts with x(0)'Rx(0) \u{2264} c1\u{b2} \
         and whose exogenous input w has \u{222b}w'w dt \u{2264} d\u{b2}. x is the true tracking state [\u{222b}e_y, e_y, \u{222b}e_z, e_z] (with \
         the sign of the design state). w is measured in the design model's torque channels: the physical part (the \
         base-motion torque of eq 27, the Coulomb friction of eq 28, the cable restraint that Table 1 lists but no equation \
         has), and the residual that makes the design model exact along the run (which also holds the command's own \
         dynamics, the neglected D(x) and the linearisation error).",
    );
    let eq48_theta = crate::synthesis::FtbDesign::paper_eq48().polytope.bounds.theta;
    let mut t = Table::new(format!(
        "The certificate's quantities in the FTB runs: this project's design (FTB) against its own settings, the eq-48 \
         gains against the paper's (theta = {} deg), with Table 1 in full and without Coulomb friction.",
        sig_trim(eq48_theta.max.to_degrees(), 3)
    ))
    .header(vec![
        Cell::head("experiment").rows(2),
        Cell::head("controller").rows(2),
        Cell::head("max x'Rx").rows(2),
        Cell::head("\u{222b}w'w dt (N\u{b2} m\u{b2} s)").span(4),
        Cell::head("verdict").rows(2),
    ])
    .header(vec![
        Cell::head_num("physical"),
        Cell::head_num("Coulomb"),
        Cell::head_num("base"),
        Cell::head_num("residual"),
    ]);
    let mut outside = Vec::new();
    let mut bounds = None;
    let mut x0_max = 0.0f64;
    let mut cable_max = 0.0f64;
    for exp in Exp::ALL {
        let rows: Vec<(Ctl, Variant, crate::metrics::FtbMetrics)> =
            [(Ctl::Ftb, Variant::Paper), (Ctl::FtbEq48, Variant::Paper), (Ctl::FtbEq48, Variant::NoCoulomb)]
                .into_iter()
                .filter_map(|(c, v)| rep.run(exp, c, v).and_then(|x| x.run.metrics.ftb).map(|f| (c, v, f)))
                .collect();
        for (k, (ctl, variant, f)) in rows.iter().enumerate() {
            bounds = Some((f.c1_sq, f.c2_sq, f.w_energy.d2));
            x0_max = x0_max.max(f.x0_rx0);
            cable_max = cable_max.max(f.w_energy.cable);
            let w = &f.w_energy;
            let over = |v: f64| if v > w.d2 { Mark::Bad } else { Mark::None };
            let mut row = Vec::new();
            if k == 0 {
                row.push(Cell::head(exp.name()).rows(rows.len() as u32));
            }
            row.extend([
                Cell::head(format!(
                    "{}{}",
                    if *ctl == Ctl::FtbEq48 { "eq 48" } else { ctl.label() },
                    match variant {
                        Variant::Paper => "",
                        Variant::NoCoulomb => ", no Coulomb",
                    }
                )),
                Cell::num(f.max_xrx).mark(if f.state_within_c2() { Mark::None } else { Mark::Bad }),
                Cell::num(w.physical).mark(over(w.physical)),
                Cell::num(w.coulomb),
                Cell::num(w.base),
                Cell::num(w.residual).mark(over(w.residual)),
                if f.hypotheses_hold() {
                    Cell::text("hold").mark(Mark::Good)
                } else {
                    Cell::text("fail").mark(Mark::Bad)
                },
            ]);
            t = t.row(row);
            if *variant == Variant::Paper && !f.hypotheses_hold() {
                outside.push((exp, *ctl, *f));
            }
        }
    }
    if let Some((c1s, c2s, d2)) = bounds {
        t = t.note(format!(
            "Bounds: c2\u{b2} = {} for x'Rx, d\u{b2} = {} for \u{222b}w'w; x(0)'Rx(0) {} against c1\u{b2} = {}. Red: over the bound. The \
             cable restraint's share is at most {} in every run. The energies of the causes do not add up to the physical \
             total, which is the energy of their sum. Verdict: whether the certificate's hypotheses hold.",
            sig_trim(c2s, 6),
            sig_trim(d2, 4),
            if x0_max == 0.0 { "= 0 in every run (they start at rest)".to_string() } else { format!("is at most {}", sig(x0_max, 3)) },
            sig_trim(c1s, 4),
            sig(cable_max, 2)
        ));
    }
    r.table(t);
    if !outside.is_empty() {
        let body: Vec<Text> = outside
            .iter()
            .map(|(exp, ctl, f)| {
                Text::from(format!(
                    "{} with {}: \u{222b}w'w = {} (physical; {} of it Coulomb friction) and {} (residual) against d\u{b2} = {}.",
                    exp.name(),
                    ctl.label(),
                    sig(f.w_energy.physical, 4),
                    sig(f.w_energy.coulomb, 4),
                    sig(f.w_energy.residual, 4),
                    sig_trim(f.w_energy.d2, 4)
                ))
            })
            .chain(std::iter::once(Text::from(format!(
                "These runs lie outside the design's assumptions: the certificate promises nothing for them, whatever max x'Rx \
                 turned out to be. {}",
                coulomb_phrase(rep, findings)
            ))))
            .collect();
        r.note(NoteKind::Danger, "Outside the design's assumptions", body);
    }
    let inside: Vec<Exp> = Exp::ALL
        .iter()
        .copied()
        .filter(|&e| {
            rep.run(e, Ctl::FtbEq48, Variant::NoCoulomb)
                .and_then(|x| x.run.metrics.ftb)
                .is_some_and(|f| f.hypotheses_hold() && f.state_within_c2())
        })
        .collect();
    if !inside.is_empty() {
        r.para(format!(
            "Without Coulomb friction the eq-48 runs stay within the budget in {}, and within the bound: there the paper's \
             certificate would apply (if its gains satisfied the LMIs, which is not checked here), and is met with a wide margin.",
            inside.iter().map(|e| e.name()).collect::<Vec<_>>().join(" and ")
        ));
    }
    let ftb: Vec<(String, Traces<'_>)> = [Ctl::Ftb, Ctl::FtbEq48]
        .iter()
        .flat_map(|&c| Exp::ALL.iter().map(move |&e| (c, e)))
        .filter_map(|(c, e)| {
            rep.run(e, c, Variant::Paper).map(|x| (format!("{}, {}", c.label(), e.name()), traces(e, x)))
        })
        .collect();
    let fmax: f64 = ftb.iter().map(|(_, t)| max_abs(t.xrx)).fold(0.0, f64::max);
    r.figure(
        &figures::state_bound(&ftb, rep.design.ftb.c2),
        format!(
            "x'Rx of the FTB runs on a logarithmic scale, against c2\u{b2}: the largest value, {}, is {} decades below the bound. \
             With R {} and c2 = {} (in rad and rad/s) the bound says nothing useful about errors of a few hundredths of a rad/s.",
            sig(fmax, 3),
            sig((rep.design.ftb.c2 * rep.design.ftb.c2 / fmax).log10(), 2),
            if rep.design.ftb.r == nalgebra::Matrix4::identity() { "= I" } else { "as in design.json" },
            sig_trim(rep.design.ftb.c2, 6)
        ),
        Some("fig-xrx"),
    )?;
    Ok(())
}

fn sensitivity_section(r: &mut Report, rep: &Reproduction) {
    r.section("Without Coulomb friction");
    r.para(
        "The same experiments with the Coulomb friction switched off (viscous friction and cable restraint kept), for the \
         paper's two controllers, the PI and the eq-48 gains: a check of what the paper's simulation may have used, not a \
         setting of this reproduction.",
    );
    let get = rep.errors_of(Variant::NoCoulomb);
    let mut t =
        Table::new("Without Coulomb friction: IAE (rad) and max |e| (deg/s) against the paper's values.")
            .header(vec![
                Cell::head("experiment").rows(2),
                Cell::head("error").rows(2),
                Cell::head("PI").span(4),
                Cell::head("FTB (eq 48)").span(4),
            ])
            .header(vec![
                Cell::head_num("IAE"),
                Cell::head_num("paper"),
                Cell::head_num("max"),
                Cell::head_num("paper"),
                Cell::head_num("IAE"),
                Cell::head_num("paper"),
                Cell::head_num("max"),
                Cell::head_num("paper"),
            ]);
    for exp in Exp::ALL {
        for role in Role::ALL {
            let mut row = Vec::new();
            if role == Role::Tracking {
                row.push(Cell::head(exp.name()).rows(2));
            }
            row.push(Cell::text(match role {
                Role::Tracking => format!("{} tracking", exp.tracking_channel()),
                Role::Coupling => format!("{} coupling", exp.coupling_channel()),
            }));
            for ctl in [Ctl::Pi, Ctl::FtbEq48] {
                let p = published(exp, role, ctl);
                let x = get(exp, ctl, role);
                row.push(x.map(|x| Cell::num(x.iae)).unwrap_or_else(Cell::empty));
                row.push(match p.and_then(|p| p.iae) {
                    Some(v) => Cell::num_str(sig_trim(v, 4)).mark(Mark::Muted),
                    None => Cell::num_str("\u{2014}").mark(Mark::Muted),
                });
                row.push(x.map(|x| Cell::num_sig(x.max_abs.to_degrees(), 3)).unwrap_or_else(Cell::empty));
                row.push(
                    p.map(|p| Cell::num_str(sig_trim(p.max_deg_s, 3)).mark(Mark::Muted))
                        .unwrap_or_else(Cell::empty),
                );
            }
            t = t.row(row);
        }
    }
    r.table(t.note("Grey: the paper's values (Tables 2-3 as read, and the maxima of the paper's sec. 4)."));
    let mut lines = Vec::new();
    for exp in Exp::ALL {
        if let Some(f) = rep.run(exp, Ctl::FtbEq48, Variant::NoCoulomb).and_then(|x| x.run.metrics.ftb) {
            lines.push(format!(
                "{}: \u{222b}w'w = {} (physical) and {} (residual) against d\u{b2} = {}, {}",
                exp.name(),
                sig(f.w_energy.physical, 3),
                sig(f.w_energy.residual, 3),
                sig_trim(f.w_energy.d2, 4),
                if f.hypotheses_hold() { "within the budget" } else { "over the budget" }
            ));
        }
    }
    if !lines.is_empty() {
        let range = sensitivity_range(rep)
            .map(|(lo, hi)| format!(" The maxima are {} to {} times the paper's.", sig(lo, 2), sig(hi, 2)))
            .unwrap_or_default();
        r.para(format!(
            "Without Coulomb friction, the eq-48 runs' disturbance budget: {}.{range}",
            lines.join("; ")
        ));
    }
}

fn discussion_section(r: &mut Report, rep: &Reproduction, f: &Findings) {
    r.section("Discussion");
    r.subsection("Why this project's numbers differ from the paper's");
    let k = &f.k48;
    let [tc, tca] = f.coulomb;
    let (h0, h1) = f.hold;
    let list = vec![
        Text::new().strong("Coulomb friction and the missing integral action of eq 48. ").push(&format!(
            "Table 1's Coulomb level, {}, dominates. The eq-48 gains are in effect proportional rate feedback \
             (their integral gains act over hundreds of seconds), so while the command holds a rate the friction leaves a steady \
             error of about T_c / |K_rate| = {} / {} = {} rad/s on pitch and {} / {} = {} rad/s on yaw. Measured over the hold \
             t = {}-{} s: {} and {} rad/s. The PI's integrator removes it, which is why the eq-48 tracking IAE {} the PI's. \
             This project's design has integral action within T but lower rate gains: its mean error over the same \
             hold is {} and {} rad/s.",
            coulomb_level(f),
            sig_trim(tc, 3),
            sig(k[0][1].abs(), 4),
            sig(f.eq48_friction_error.0, 3),
            sig_trim(tca, 3),
            sig(k[1][3].abs(), 4),
            sig(f.eq48_friction_error.1, 3),
            sig_trim(h0, 3),
            sig_trim(h1, 3),
            sig(f.eq48_hold_error.0, 3),
            sig(f.eq48_hold_error.1, 3),
            if f.eq48_tracks_worse { "exceeds" } else { "does not exceed" },
            sig(f.ftb_hold_error.0, 3),
            sig(f.ftb_hold_error.1, 3)
        )),
        Text::new().strong("The paper's simulation cannot have had this friction. ").push(&format!(
            "With Table 1 in full, every maximum is {} to {} times the paper's{}. Table 1 prints the Coulomb level in \
             \u{201c}kg m/rad/s\u{201d}, the unit of neither a torque nor a viscous coefficient: the paper's simulation probably \
             used another value or model. This is a finding, not a setting: the main runs keep Table 1.",
            sig(f.magnitude_range.0, 2),
            sig(f.magnitude_range.1, 2),
            match f.no_coulomb_range {
                Some((lo, hi)) => format!(
                    "; without the Coulomb friction {} to {} times (see \u{201c}Without Coulomb friction\u{201d})",
                    sig(lo, 2),
                    sig(hi, 2)
                ),
                None => String::new(),
            }
        )),
        Text::new().strong("Bandwidth, not the design method. ").push(&format!(
            "The eq-48 rate gains are {}x (pitch) and {}x (yaw) the PI's {} N m s/rad, and the eq-48 controller couples {} \
             than the PI in {} (coupling IAE ratios {} and {}). The coupling a rate loop leaves is set mostly by \
             its gain: this project's design, with rate gains of {} and {} N m s/rad, couples {} than the PI (ratios {} and \
             {}), and the PI matched to it couples less than it in {} of the two experiments. The paper compares its design \
             with a PI of {} bandwidth.",
            sig(f.eq48_over_pi.0, 2),
            sig(f.eq48_over_pi.1, 2),
            pi_kp(rep),
            less_or_more(f.eq48_coupling.0 < 1.0),
            if (f.eq48_coupling.0 < 1.0) == (f.eq48_coupling.1 < 1.0) { "both experiments" } else { "the pitch experiment" },
            sig(f.eq48_coupling.0, 3),
            sig(f.eq48_coupling.1, 3),
            sig(f.k[0][1].abs(), 3),
            sig(f.k[1][3].abs(), 3),
            less_or_more(f.ftb_coupling.0 < 1.0),
            sig(f.ftb_coupling.0, 3),
            sig(f.ftb_coupling.1, 3),
            f.matched_couples_less,
            if f.eq48_over_pi.0 > 2.0 && f.eq48_over_pi.1 > 2.0 { "far lower" } else { "comparable" },
        )),
        Text::new().strong("Settings the paper does not state. ").push(
            "The command's shape (Fig. 3 is not given as numbers), the design elevation, R, the reading of the base motion \
             \u{201c}3 sin(6\u{3c0})\u{201d}, the integration, and how the Coulomb friction was modelled. Each is stated under \u{201c}Setup\u{201d}; the \
             coupling depends on the command through theta (the base's omega_ax projects onto the yaw line of sight as \
             sin(theta) omega_ax), so a different Fig. 3 gives different coupling numbers.",
        ),
        Text::new().strong("Scheduling is immaterial here. ").push(&format!(
            "The base rates keep |omega_ax| \u{2264} {} and |omega_ay| \u{2264} {} rad/s, inside the box of {} and {} rad/s, where the \
             scheduled gain stays near its centre value; {} of {} scheduling evaluations were clamped onto the box.",
            sig(f.max_base_rates.0, 2),
            sig(f.max_base_rates.1, 2),
            sig_trim(rep.design.ftb.polytope.bounds.omega_ax0, 3),
            sig_trim(rep.design.ftb.polytope.bounds.omega_ay0, 3),
            f.schedule.0,
            f.schedule.1
        )),
        Text::new().strong("Table 3 is garbled. ").push(&format!(
            "It prints three values per row under four headings. The reading used here follows from the maxima quoted in the \
             text (IAE \u{2264} max|e| T); the FTB pitch coupling has no printed value. The PI pitch coupling, {}, is within {} % \
             of Table 2's PI pitch tracking IAE, {}, and may be a copying error.",
            sig_trim(published(Exp::Yaw, Role::Coupling, Ctl::Pi).and_then(|p| p.iae).unwrap_or(f64::NAN), 4),
            sig(f.table3_copy.abs() * 100.0, 1),
            sig_trim(published(Exp::Pitch, Role::Tracking, Ctl::Pi).and_then(|p| p.iae).unwrap_or(f64::NAN), 4)
        )),
    ];
    r.list(list);
    r.subsection("The paper's errata and what they do here");
    r.para(
        "`docs/paper-errata.md` lists the errata of sections 2-3 and Table 1, each with a test. They matter to this \
         reproduction as follows:",
    );
    let st = &rep.design.ftb.polytope.bounds.theta;
    let design_theta = design_theta(rep);
    let agree = if st.min == 0.0 && st.max == 0.0 {
        "where both agree".to_string()
    } else {
        format!(
            "where the paper's model already overstates the azimuth authority by {} %",
            sig((1.0 / st.max.abs().max(st.min.abs()).cos() - 1.0) * 100.0, 2)
        )
    };
    r.list([
        format!(
            "Eq 25 (E10): the azimuth input matrix lacks cos(theta). The paper's design model overstates the azimuth authority by \
             1/cos(theta). The design here is on the {:?} model at {design_theta}, {agree}; the pitch experiment moves theta \
             up to {} deg, where the azimuth loop has cos({} deg) = {} of the gain at theta = 0.",
            rep.design.ftb.polytope.form,
            sig(f.max_theta.to_degrees(), 3),
            sig(f.max_theta.to_degrees(), 3),
            sig(f.max_theta.cos(), 2)
        ),
        "Eqs 49-52 (E13): the printed scheduling weights reproduce a swapped, halved point; the runs use the exact weights \
         (the printed ones change the metrics by under 2 % in these experiments, `docs/experiments.md`)."
            .to_string(),
        "Eq 34 (E12): g_z2 is defined twice; the vertex order used is the one the gains of eq 48 fit.".to_string(),
        "Eqs 10, 13, 16, 17, 27, 28 (E3-E9, E11): sign, index and argument typos in the reduced equations and the disturbance \
         terms. They do not reach the simulation, which uses the full model, nor the design, which uses A of eq 23 (confirmed)."
            .to_string(),
        "Table 1 (E14-E16): units read as SI torque units; the inertias violate the triangle inequality (harmless here); the \
         cable restraint appears in no equation (it is in the plant and counted in w here)."
            .to_string(),
        format!(
            "Sec. 4: the base rates \u{201c}{}\u{201d} lack the time variable and units (read as {}).",
            crate::paper::BASE_MOTION_AS_PRINTED,
            base_reading(rep)
        ),
    ]);
}

/// The design's elevation in words: "theta = 20 deg" or a range.
fn design_theta(rep: &Reproduction) -> String {
    let st = &rep.design.ftb.polytope.bounds.theta;
    if st.min == st.max {
        format!("theta = {} deg", sig_trim(st.min.to_degrees(), 3))
    } else {
        format!("theta in [{}, {}] deg", sig_trim(st.min.to_degrees(), 3), sig_trim(st.max.to_degrees(), 3))
    }
}

/// The reading of the paper's base motion, from the experiment: "3 deg/s at 3 Hz".
fn base_reading(rep: &Reproduction) -> String {
    let p = &rep.experiment(Exp::Pitch).scenario.base.p;
    match p.sines.first() {
        Some(w) => format!(
            "{} deg/s at {} Hz on each of p, q, r",
            sig_trim(w.amplitude.to_degrees(), 3),
            sig_trim(w.frequency_hz, 3)
        ),
        None => "no base motion".to_string(),
    }
}

fn files_section(r: &mut Report, rep: &Reproduction) {
    r.section("Files and how to reproduce");
    r.pre("cargo run --release -p gimbal-cli -- reproduce --out out/");
    let mut files = vec![
        Text::new().link("report.html", "report.html").push(": this report (self-contained: open it from anywhere)."),
        Text::new().link("summary.json", "summary.json").push(
            ": every metric of every run (SI units; errors in rad/s), the design, the settings, the paper's values, versions \
             and timing.",
        ),
        Text::new().link("design.json", "design.json").push(": the FTB design."),
    ];
    for (f, _) in rep.design_files().into_iter().filter(|(f, _)| f != "design.json") {
        files.push(Text::new().link(f.clone(), f.clone()).push(": a design of the study."));
    }
    r.list(files);
    let row_dt = rep.experiment(Exp::Pitch).scenario.timing.dt()
        * rep.experiment(Exp::Pitch).scenario.timing.output_every() as f64;
    let controllers = &rep.study.controllers;
    let mut t = Table::new(format!(
        "The time series, one CSV file per run, a row every {} s: t, psi, theta, psi_dot, theta_dot, w_ex, w_ey, w_ez, w_ax, \
         w_ay, w_az (s, rad, rad/s), then e_y, e_z, cmd_y, cmd_z (rad/s), u_el, u_az (N m) and xRx.",
        sig_trim(row_dt, 3)
    ))
    .header({
        let mut h = vec![Cell::head("experiment"), Cell::head("plant")];
        h.extend((0..controllers.len()).map(|i| Cell::head(rep.label(i))));
        h
    });
    for variant in [Variant::Paper, Variant::NoCoulomb] {
        for exp in Exp::ALL {
            let runs: Vec<Option<&StudyRun>> = (0..controllers.len())
                .map(|i| {
                    rep.study
                        .runs
                        .iter()
                        .find(|x| x.controller == i && x.variant == variant && rep.exp(x.experiment) == exp)
                })
                .collect();
            if runs.iter().all(Option::is_none) {
                continue;
            }
            let mut row = vec![
                Cell::head(exp.name()),
                Cell::head(match variant {
                    Variant::Paper => "Table 1",
                    Variant::NoCoulomb => "no Coulomb",
                }),
            ];
            for run in runs {
                row.push(match run {
                    Some(run) => Cell::text(Text::new().link(rep.csv_name(run), rep.csv_name(run))),
                    None => Cell::text("\u{2014}").mark(Mark::Muted),
                });
            }
            t = t.row(row);
        }
    }
    r.table(t);
}
