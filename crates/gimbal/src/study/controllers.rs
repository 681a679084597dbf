//! Building a study's controllers, one at a time, so that [`super::run_study`] can start the runs
//! of a controller as soon as it exists (a PI or eq 48 at once, a design when its synthesis ends,
//! a matched PI right after the design it matches).

use crate::config::study::{ControllerSetup, ControllerSpec, StudySetup};
use crate::control::{Controller, Pi, ScheduledStateFeedback};
use crate::error::{Error, Result};
use crate::synthesis::{Design, FtbDesign};
use std::path::Path;

/// One controller, built.
pub struct StudyController {
    /// Its setup.
    pub setup: ControllerSetup,
    /// The controller.
    pub controller: Box<dyn Controller>,
    /// The design behind it (designs and eq 48), with the certificate its runs are measured against.
    pub design: Option<(ScheduledStateFeedback, FtbDesign)>,
    /// The design JSON (written as `design-NAME.json`), for designs from files.
    pub design_json: Option<String>,
    /// The design itself (settings, certificate, spectra, solver report), for designs from files.
    pub synthesis: Option<Design>,
    /// A PI's gains (kp, zero), elevation and azimuth, N m s/rad and rad/s.
    pub pi_gains: Option<([f64; 2], [f64; 2])>,
    /// What it is, in words (kind, gains, source file).
    pub description: String,
}

/// What controller `i` of a study waits for before it can be built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Needs {
    /// Nothing: a PI or the paper's eq 48, built at once.
    Nothing,
    /// Its own synthesis or design file: a design.
    Design,
    /// The design controller of this index: a matched PI.
    Controller(usize),
}

/// What controller `i` of `setup` waits for.
pub(crate) fn needs(setup: &StudySetup, i: usize) -> Needs {
    match &setup.controllers[i].spec {
        ControllerSpec::Pi { .. } | ControllerSpec::PaperEq48 { .. } => Needs::Nothing,
        ControllerSpec::Design { .. } => Needs::Design,
        ControllerSpec::PiMatched { to } => Needs::Controller(
            setup.controllers.iter().position(|d| &d.name == to).expect("checked by the config"),
        ),
    }
}

/// The order in which the controllers were built before they were built concurrently (designs and
/// eq 48, then the matched PIs, then the PIs): of two failures, the one earlier in this order is
/// reported, as it was.
pub(crate) fn error_rank(setup: &StudySetup, i: usize) -> (u8, usize) {
    let phase = match &setup.controllers[i].spec {
        ControllerSpec::Design { .. } | ControllerSpec::PaperEq48 { .. } => 0,
        ControllerSpec::PiMatched { .. } => 1,
        ControllerSpec::Pi { .. } => 2,
    };
    (phase, i)
}

/// Builds controller `i` of `setup` (a design is synthesised or loaded here); `matched` is the
/// design controller a matched PI takes its rate gains from ([`needs`] says which).
pub(crate) fn build(
    setup: &StudySetup,
    i: usize,
    matched: Option<&StudyController>,
) -> Result<StudyController> {
    let c = &setup.controllers[i];
    Ok(match &c.spec {
        ControllerSpec::Design { path, text, weights } => {
            let (k, cert, d) = design_controller(setup, c, path, *text, *weights)?;
            let description = format!(
                "gain-scheduled state feedback from {} ({} vertices, {:?} weights)",
                path.display(),
                k.gains().len(),
                k.rule()
            );
            StudyController {
                setup: c.clone(),
                controller: Box::new(k.clone()),
                design: Some((k, cert)),
                design_json: Some(d.to_json()?),
                synthesis: Some(d),
                pi_gains: None,
                description,
            }
        }
        ControllerSpec::PaperEq48 { weights } => {
            let k = ScheduledStateFeedback::paper_eq48(*weights).named(c.name.clone());
            StudyController {
                setup: c.clone(),
                controller: Box::new(k.clone()),
                design: Some((k, FtbDesign::paper_eq48())),
                design_json: None,
                synthesis: None,
                pi_gains: None,
                description: format!("the paper's published gains, eq 48 ({weights:?} weights)"),
            }
        }
        ControllerSpec::Pi { kp, zero } => StudyController {
            setup: c.clone(),
            controller: Box::new(Pi::new(c.name.clone(), *kp, *zero)?),
            design: None,
            design_json: None,
            synthesis: None,
            pi_gains: Some((*kp, *zero)),
            description: format!(
                "PI kp (s + z) / s: kp = {} / {} N m s/rad, z = {} / {} rad/s (elevation / azimuth)",
                crate::report::num(kp[0]),
                crate::report::num(kp[1]),
                crate::report::num(zero[0]),
                crate::report::num(zero[1])
            ),
        },
        ControllerSpec::PiMatched { to } => {
            let (k, _) = matched.and_then(|d| d.design.as_ref()).expect("built after the design it matches");
            let m = Pi::matched_to(k)?;
            let pi = Pi::new(c.name.clone(), m.kp(), m.zero())?;
            let description = format!(
                "PI matched to `{to}`'s rate gains: kp = {} / {} N m s/rad, z = {} / {} rad/s",
                crate::report::num(pi.kp()[0]),
                crate::report::num(pi.kp()[1]),
                crate::report::num(pi.zero()[0]),
                crate::report::num(pi.zero()[1])
            );
            StudyController {
                setup: c.clone(),
                pi_gains: Some((pi.kp(), pi.zero())),
                controller: Box::new(pi),
                design: None,
                design_json: None,
                synthesis: None,
                description,
            }
        }
    })
}

/// A design controller: the design synthesised from a design TOML (refused unless certified) or
/// loaded from a design JSON, for the study's gimbal only, with its controller and certificate.
fn design_controller(
    setup: &StudySetup,
    c: &ControllerSetup,
    path: &Path,
    text: Option<&str>,
    weights: Option<crate::control::Scheduling>,
) -> Result<(ScheduledStateFeedback, FtbDesign, Design)> {
    let is_json = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("json"));
    let d = match (is_json, text) {
        (true, None) => crate::config::design::read_design_json(path)?,
        (true, Some(t)) => crate::config::design::parse_design_json(t, Some(path))?,
        (false, None) => crate::synthesis::design(&crate::config::design::load_design(path)?)?,
        (false, Some(t)) => {
            crate::synthesis::design(&crate::config::design::parse_design(t, Some(path), None)?)?
        }
    };
    if !d.settings.gimbal_params.same_plant(&setup.gimbal_params) {
        return Err(Error::input(
            Some(path),
            "gimbal",
            format!(
                "the design is for the gimbal {}, the study's gimbal is {} (controller `{}`): they differ in {}",
                d.settings.gimbal_params.identity(),
                setup.gimbal_params.identity(),
                c.name,
                d.settings.gimbal_params.differences(&setup.gimbal_params).join(", ")
            ),
        ));
    }
    if !is_json && !d.certificate.certified {
        return Err(Error::Numerical(format!(
            "the design `{}` for controller `{}` is not certified: its LMIs failed the independent check",
            path.display(),
            c.name
        )));
    }
    let cert = FtbDesign::from_design(&d)?;
    let mut k = ScheduledStateFeedback::from_design(c.name.clone(), &cert)?;
    if let Some(w) = weights {
        k = k.with_rule(w)?;
    }
    Ok((k, cert, d))
}
