//! `summary.json`: every metric, the design, the settings, the paper's values, versions, timing.
//!
//! Layout (SI units; errors in rad/s as in eq 56, so IAE in rad and ISE in rad^2/s):
//!
//! ```text
//! format, version, gimbal_version, paper
//! settings:    { c1, c2, t, d, items: [ {name, value, source} ] }
//! design:      the design as the report shows it (origin, gains, certificate, spectra, warnings)
//! controllers: { pi: {kp, zero}, pi-matched: {kp, zero} }
//! experiments: { paper-pitch | paper-yaw: {
//!                  name, commanded, plant, duration, dt,
//!                  pi | pi-matched | ftb: {
//!                    tracking: {iae, ise, max_abs, max_abs_time, max_abs_deg_s},
//!                    coupling: { same },
//!                    max_xRx, c2_sq, x0_Rx0, c1_sq, w_energy: {...}, within_c2, hypotheses_hold,
//!                    csv, seconds, metrics: <every metric of the run> } } }
//! sensitivity: { no-coulomb: { paper-pitch | paper-yaw: { pi | ftb: { same as above } } } }
//! published:   { paper-pitch | paper-yaw: { tracking | coupling: { pi | ftb: {iae, ise, max_deg_s, source} } } }
//! timing:      { design_s, simulation_s, simulation_sequential_s, threads, report_s }
//! frequency:   the study's section ([`crate::study::summary`]): { CONTROLLER: [ { label, point,
//!                analysis, with_delay } ] }
//! tuned:       with `[paper] tuned`: { controller, matched, cells: [ {experiment, role, iae, pi_iae,
//!                matched_iae, of_pi, of_matched, target_met, pi_best_iae, of_pi_best} ], coverage:
//!                [ {experiment, residual, physical, d2, hypotheses_hold, within_c2, peak_deg_s} ],
//!                guaranteed_peak_deg_s, d2, c2, budget, integral_zero, matched_zero, rate_gain,
//!                peak_torque, search (the design's `loop_search`, with a `[loop]`), findings }
//! pi_best:     with a `pi-best` controller: { tuning: {kp, zero, trial, points, analyses, certificate,
//!                spec, runs, margin_checks, seconds, run_seconds}, yardstick: [ {controller, runs, iae,
//!                of_pi_best} ] } (cells: pitch tracking, yaw coupling, yaw tracking, pitch coupling)
//! compensation: with a compensated controller: [ {controller, description, iae, of_pi_best, target,
//!                targets_met, peak_torque, check: {plant, points: [ {point, spectral_radius,
//!                spectral_radius_without, feed_forward_slope, plant_slope} ], worst_spectral_radius,
//!                stable}} ]
//! ```

use super::design::DesignView;
use super::paper_results::{Ctl, Exp, Role, published};
use super::{Reproduction, Variant};
use crate::study::StudyRun;
use crate::study::summary::{PaperPart, StudySummary};
use serde_json::{Map, Value, json};

fn stats(s: Option<&crate::metrics::ErrorStats>) -> Value {
    match s {
        Some(s) => json!({
            "iae": s.iae,
            "ise": s.ise,
            "max_abs": s.max_abs,
            "max_abs_time": s.max_abs_time,
            "max_abs_deg_s": s.max_abs.to_degrees(),
        }),
        None => Value::Null,
    }
}

fn run_json(rep: &Reproduction, r: &StudyRun) -> Value {
    let m = &r.run.metrics;
    let mut o = Map::new();
    o.insert("tracking".into(), stats(m.tracking()));
    o.insert("coupling".into(), stats(m.coupling()));
    if let Some(f) = &m.ftb {
        o.insert("max_xRx".into(), json!(f.max_xrx));
        o.insert("max_xRx_time".into(), json!(f.max_xrx_time));
        o.insert("c2_sq".into(), json!(f.c2_sq));
        o.insert("x0_Rx0".into(), json!(f.x0_rx0));
        o.insert("c1_sq".into(), json!(f.c1_sq));
        o.insert("w_energy".into(), serde_json::to_value(f.w_energy).unwrap_or(Value::Null));
        o.insert("within_c2".into(), json!(f.state_within_c2()));
        o.insert("hypotheses_hold".into(), json!(f.hypotheses_hold()));
    }
    if let Some(p) =
        rep.study.controllers[r.controller].synthesis.as_ref().and_then(|d| d.peak_bound.as_ref())
    {
        o.insert("peak_bound".into(), json!(p.bound));
    }
    o.insert("csv".into(), json!(rep.csv_name(r)));
    o.insert("seconds".into(), json!(r.seconds));
    o.insert("metrics".into(), serde_json::to_value(m).unwrap_or(Value::Null));
    Value::Object(o)
}

/// Every run of a variant, by experiment and controller name (every controller of the study, the
/// paper's parts and any other).
fn experiments(rep: &Reproduction, variant: Variant) -> Value {
    let mut exps = Map::new();
    for exp in Exp::ALL {
        let mut e = Map::new();
        if variant == Variant::Paper {
            let x = rep.experiment(exp);
            e.insert("name".into(), json!(x.scenario.name));
            e.insert("plant".into(), json!(x.scenario.describe_plant()));
            e.insert("duration".into(), json!(x.scenario.timing.duration()));
            e.insert("dt".into(), json!(x.scenario.timing.dt()));
            e.insert("commanded".into(), json!(exp.tracking_channel()));
        }
        let mut any = false;
        for r in rep.study.runs.iter().filter(|r| r.variant == variant && rep.exp(r.experiment) == exp) {
            e.insert(rep.study.controllers[r.controller].setup.name.clone(), run_json(rep, r));
            any = true;
        }
        if any {
            exps.insert(exp.name().into(), Value::Object(e));
        }
    }
    Value::Object(exps)
}

fn paper() -> Value {
    let mut out = Map::new();
    for exp in Exp::ALL {
        let mut e = Map::new();
        for role in Role::ALL {
            let mut r = Map::new();
            for ctl in [Ctl::Pi, Ctl::Ftb] {
                if let Some(p) = published(exp, role, ctl) {
                    r.insert(ctl.name().into(), serde_json::to_value(p).unwrap_or(Value::Null));
                }
            }
            e.insert(role.name().into(), Value::Object(r));
        }
        out.insert(exp.name().into(), Value::Object(e));
    }
    Value::Object(out)
}

/// The design as the report shows it, with its FTB settings and gains.
fn design_json(d: &DesignView) -> Value {
    let mut v = serde_json::to_value(d).expect("the view serialises");
    v["c1"] = json!(d.ftb.c1);
    v["c2"] = json!(d.ftb.c2);
    v["t"] = json!(d.ftb.t);
    v["d"] = json!(d.ftb.d);
    v["gains"] = json!(d.gain_rows());
    v
}

/// The gains of every PI of the study, by name.
fn pi_gains(rep: &Reproduction) -> Value {
    let mut o = Map::new();
    for (i, c) in rep.study.controllers.iter().enumerate() {
        if let Some((kp, zero)) = rep.study.pi_gains(i) {
            o.insert(c.setup.name.clone(), json!(super::PiGains { kp, zero }));
        }
    }
    Value::Object(o)
}

/// The whole summary.
pub(crate) fn summary(rep: &Reproduction) -> Value {
    let d = &rep.design;
    let mut sens = Map::new();
    let nc = experiments(rep, Variant::NoCoulomb);
    if nc.as_object().is_some_and(|o| !o.is_empty()) {
        sens.insert("no-coulomb".into(), nc);
    }
    let paper = PaperPart {
        format: "gimbal-reproduce-summary",
        version: 1,
        gimbal_version: env!("CARGO_PKG_VERSION"),
        paper: "Chen, Chu, Sun, Guo, Zhang: Two-axis gimbal platform controller design in finite time application occasions: LMI approach",
        units: "SI; errors in rad/s (eq 56): iae in rad, ise in rad^2/s, max_abs in rad/s (max_abs_deg_s in deg/s); w_energy in N^2 m^2 s",
        settings: json!({
            "c1": d.ftb.c1,
            "c2": d.ftb.c2,
            "t": d.ftb.t,
            "d": d.ftb.d,
            "items": d.settings,
        }),
        design: design_json(d),
        controllers: pi_gains(rep),
        experiments: experiments(rep, Variant::Paper),
        sensitivity: Value::Object(sens),
        published: paper(),
        timing: *rep.timing(),
        tuned: super::tuned::tuned(rep).map(|t| serde_json::to_value(t).unwrap_or(Value::Null)),
    };
    let mut v = StudySummary::with_paper(&rep.study, paper).to_value();
    if let Some((_, t)) = super::yardstick::pi_best(rep) {
        v["pi_best"] = json!({
            "tuning": t,
            "yardstick": super::yardstick::rows(rep),
        });
    }
    let comp = super::yardstick::compensated_rows(rep);
    if !comp.is_empty() {
        v["compensation"] = serde_json::to_value(comp).unwrap_or(Value::Null);
    }
    v
}
