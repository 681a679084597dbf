//! Building a study's controllers, one at a time, so that [`super::run_study`] can start the runs
//! of a controller as soon as it exists (a PI or eq 48 at once, a design when its synthesis ends,
//! a matched PI right after the design it matches).

use crate::config::study::{ControllerSetup, StudySetup};
use crate::control::compensation::{Compensated, Compensation};
use crate::control::{Against, Controller, ControllerKind, Sampling, ScheduledStateFeedback};
use crate::error::{Error, Result};
use crate::metrics::frequency::compensation::{CompensationCheck, PlantFriction};
use crate::model::CoulombModel;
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
    /// How it runs: continuous or sampled.
    pub sampling: Sampling,
    /// Its computation delay, samples.
    pub delay_samples: u32,
    /// For `pi-best`: the tuning (the rule, the loop at each design point, the sampled certificate,
    /// the search's cost).
    pub tuning: Option<crate::tune::PiBest>,
    /// With a compensation: the stability check of its linearised loop near zero joint rate at
    /// the study's design points (`None` without one, or on a plant whose Coulomb friction has no
    /// tanh slope, where nothing is checked).
    pub compensation_check: Option<CompensationCheck>,
}

/// The check of a compensated controller (`feedback` with `comp`) on the study's design points,
/// against the Coulomb friction of the study's first experiment (when it is tanh): refused when
/// the linearised loop is unstable at any point.
fn compensation_check(
    c: &ControllerSetup,
    with: &Against<'_>,
    feedback: &dyn Controller,
    comp: Option<&Compensation>,
    tune: &TuneOn<'_>,
) -> Result<Option<CompensationCheck>> {
    let Some(comp) = comp else { return Ok(None) };
    let Some(exp) = tune.experiments.first() else { return Ok(None) };
    let g = &exp.scenario.gimbal;
    let CoulombModel::Tanh { velocity_scale } = g.effects.coulomb_model else { return Ok(None) };
    if !g.effects.coulomb {
        return Ok(None);
    }
    let plant =
        PlantFriction { coulomb_nm: [g.params.elevation.coulomb, g.params.azimuth.coulomb], velocity_scale };
    let spec = c.spec.loop_spec(with)?;
    let points = if tune.points.is_empty() {
        vec![crate::lpv::SchedulingPoint::new(0.0, 0.0, 0.0)]
    } else {
        tune.points.clone()
    };
    let check =
        crate::metrics::frequency::compensation::check(tune.model, feedback, comp, plant, &points, &spec)?;
    if !check.stable {
        let worst = check
            .points
            .iter()
            .max_by(|a, b| a.spectral_radius.total_cmp(&b.spectral_radius))
            .expect("at least one point");
        return Err(Error::input(
            with.file,
            with.field("compensation"),
            format!(
                "the friction feed-forward makes the linearised loop of `{}` unstable near zero joint rate: spectral \
                 radius {:.4} >= 1 at omega_ax = {}, omega_ay = {} rad/s, theta = {} rad (feed-forward slope {:.1} / {:.1} \
                 N m s/rad against the plant friction's {:.1} / {:.1}, Coulomb tanh scale {} rad/s): raise velocity_scale \
                 or lower coulomb_nm",
                c.name,
                worst.spectral_radius,
                worst.point.omega_ax,
                worst.point.omega_ay,
                worst.point.theta,
                worst.feed_forward_slope[0],
                worst.feed_forward_slope[1],
                worst.plant_slope[0],
                worst.plant_slope[1],
                velocity_scale
            ),
        ));
    }
    Ok(Some(check))
}

/// What controller `i` of a study waits for before it can be built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Needs {
    /// Nothing: a PI or the paper's eq 48, built at once.
    Nothing,
    /// Its own synthesis or design file: a design.
    Design,
    /// The design controller of this index: a matched PI, or a design of the same file (which
    /// takes that synthesis).
    Controller(usize),
}

/// What controller `i` of `setup` waits for.
pub(crate) fn needs(setup: &StudySetup, i: usize) -> Needs {
    let c = &setup.controllers[i];
    if c.kind() == ControllerKind::PiBest {
        // tuned by simulation: a task of its own, like a synthesis
        return Needs::Design;
    }
    match (&c.spec.to, &c.design) {
        (Some(to), _) => Needs::Controller(
            setup.controllers.iter().position(|d| &d.name == to).expect("checked by the config"),
        ),
        (None, Some(_)) => match same_design(setup, i) {
            Some(j) => Needs::Controller(j),
            None => Needs::Design,
        },
        (None, None) => Needs::Nothing,
    }
}

/// The earlier controller whose design file controller `i` names too (the same file, the same
/// contents): `i` takes that synthesis instead of running it again (`ftb-comp` is `ftb-tuned`'s
/// design with a compensation).
fn same_design(setup: &StudySetup, i: usize) -> Option<usize> {
    let d = setup.controllers[i].design.as_ref()?;
    setup.controllers[..i].iter().position(|e| {
        e.spec.to.is_none() && e.kind() != ControllerKind::PiBest && e.design.as_ref() == Some(d)
    })
}

/// The order in which the controllers were built before they were built concurrently (designs and
/// eq 48, then the matched PIs, then the PIs): of two failures, the one earlier in this order is
/// reported, as it was.
pub(crate) fn error_rank(setup: &StudySetup, i: usize) -> (u8, usize) {
    let c = &setup.controllers[i];
    let phase = match (c.kind().is_state_feedback(), c.spec.to.is_some()) {
        (true, _) => 0,
        (false, true) => 1,
        (false, false) => 2,
    };
    (phase, i)
}

/// Builds controller `i` of `setup` (a design is synthesised or loaded here); `matched` is the
/// design controller a matched PI takes its rate gains from ([`needs`] says which).
pub(crate) fn build(
    setup: &StudySetup,
    i: usize,
    matched: Option<&StudyController>,
    tune: &TuneOn<'_>,
) -> Result<StudyController> {
    let c = &setup.controllers[i];
    let field = format!("controller[{i}]");
    let with = Against { at: &field, file: setup.file.as_deref(), ..Against::plant(&setup.gimbal_params) };
    let (mut sampling, mut delay_samples) = (c.spec.sampling(&with)?, c.spec.delay_samples(&with)?);
    let compensation = c.spec.compensation(&with)?;
    if c.kind() == ControllerKind::PiBest {
        let spec = c.spec.loop_spec(&with)?;
        // The compensation is added to the best PI, not tuned with it: tuned with the feed-forward
        // in the loop (`tune::tune_pi_with`) the PI drops most of its integral action and loses to
        // the plain PI under a 50 % Coulomb error (docs/experiments.md).
        let best = crate::tune::tune_pi(tune.model, &tune.points, tune.experiments, &spec)?;
        let pi = best.pi(&c.name)?;
        let check = compensation_check(c, &with, &pi, compensation.as_ref(), tune)?;
        let mut description = format!(
            "the best PI for the study's experiments at {} Hz with {} sample(s) of delay, PM >= {} deg, GM >= {} dB, \
             peak torque <= {} / {} N m: kp = {} / {} N m s/rad, z = {} / {} rad/s (found with {} closed-loop runs)",
            crate::format::num(spec.sample_rate_hz),
            spec.computation_delay_samples,
            spec.phase_margin_deg,
            spec.gain_margin_db,
            spec.torque_max_nm[0],
            spec.torque_max_nm[1],
            crate::format::num(pi.kp()[0]),
            crate::format::num(pi.kp()[1]),
            crate::format::num(pi.zero()[0]),
            crate::format::num(pi.zero()[1]),
            best.runs
        );
        let pi_gains = Some((pi.kp(), pi.zero()));
        let controller: Box<dyn Controller> = match compensation {
            Some(comp) => {
                description = format!("{description}; its gains with {}", comp.describe());
                Box::new(Compensated::new(std::sync::Arc::new(pi), comp))
            }
            None => Box::new(pi),
        };
        return Ok(StudyController {
            setup: c.clone(),
            pi_gains,
            controller,
            compensation_check: check,
            design: None,
            design_json: None,
            synthesis: None,
            description,
            sampling,
            delay_samples,
            tuning: Some(best),
        });
    }
    let (built, synthesis) = match &c.design {
        Some((path, text)) => {
            let d = match matched.and_then(|m| m.synthesis.as_ref().filter(|_| m.setup.design == c.design)) {
                Some(d) => d.clone(),
                None => load_design(path, *text, tune.experiments)?,
            };
            // a design to a loop runs as its loop says, unless the controller says otherwise
            if let Some(lp) = d.settings.loop_spec
                && c.spec.sample_rate_hz.is_none()
            {
                sampling = Sampling::Sampled { rate_hz: lp.sample_rate_hz };
                if c.spec.computation_delay_samples.is_none() {
                    delay_samples = lp.computation_delay_samples;
                }
            }
            let cert = FtbDesign::from_design(&d)?;
            let label = path.display().to_string();
            let built = c.spec.build(&c.name, &Against { design: Some((&cert, &label)), ..with })?;
            if !is_json(path) && !d.certificate.certified {
                return Err(Error::Numerical(format!(
                    "the design `{}` for controller `{}` is not certified: its LMIs failed the independent check",
                    path.display(),
                    c.name
                )));
            }
            (built, Some(d))
        }
        None => {
            let to = matched.and_then(|d| d.design.as_ref());
            let with = match to {
                Some((k, cert)) => Against { design: Some((cert, "")), matched_to: Some(k), ..with },
                None => with,
            };
            (c.spec.build(&c.name, &with)?, None)
        }
    };
    let check = compensation_check(c, &with, built.feedback(), compensation.as_ref(), tune)?;
    Ok(StudyController {
        setup: c.clone(),
        compensation_check: check,
        controller: built.boxed(),
        design: built.state_feedback().map(|(k, d)| (k.clone(), d.clone())),
        design_json: synthesis.as_ref().map(Design::to_json).transpose()?,
        synthesis,
        pi_gains: built.pi_gains(),
        description: built.description,
        sampling,
        delay_samples,
        tuning: None,
    })
}

/// What `pi-best` is tuned on: the study's design model, its design points (the vertices of the
/// first design's box of the study, else the level gimbal at rest) and its experiments.
pub(crate) struct TuneOn<'a> {
    pub model: &'a crate::lpv::LpvModel,
    pub points: Vec<crate::lpv::SchedulingPoint>,
    pub experiments: &'a [crate::sim::Experiment],
}

/// The vertices of the scheduling box of the study's first design controller (its design TOML or
/// JSON read again, no synthesis), or the level gimbal at rest.
pub(crate) fn tuning_points(
    setup: &StudySetup,
    model: &crate::lpv::LpvModel,
) -> Vec<crate::lpv::SchedulingPoint> {
    let first = setup.controllers.iter().find_map(|c| c.design.as_ref());
    let bounds = first.and_then(|(path, text)| {
        if is_json(path) {
            let d = match text {
                Some(t) => crate::config::design::parse_design_json(t, Some(path)).ok()?,
                None => crate::config::design::read_design_json(path).ok()?,
            };
            FtbDesign::from_design(&d).ok().map(|f| f.polytope.bounds)
        } else {
            let s = match text {
                Some(t) => crate::config::design::parse_design(t, Some(path), None).ok()?,
                None => crate::config::design::load_design(path).ok()?,
            };
            Some(s.bounds)
        }
    });
    match bounds.and_then(|b| model.polytope(&b).ok()) {
        Some(p) => p.vertices.iter().map(|v| v.point).collect(),
        None => vec![crate::lpv::SchedulingPoint::new(0.0, 0.0, 0.0)],
    }
}

fn is_json(path: &Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("json"))
}

/// A design file: synthesised from a design TOML (a design to a `[loop]` searched on the study's
/// `experiments`) or loaded from a design JSON (re-verified).
fn load_design(path: &Path, text: Option<&str>, experiments: &[crate::sim::Experiment]) -> Result<Design> {
    let toml = |setup: crate::config::design::DesignSetup| {
        if setup.loop_spec.is_some() {
            crate::tune::design_to_loop(&setup, experiments)
        } else {
            crate::synthesis::design(&setup)
        }
    };
    Ok(match (is_json(path), text) {
        (true, None) => crate::config::design::read_design_json(path)?,
        (true, Some(t)) => crate::config::design::parse_design_json(t, Some(path))?,
        (false, None) => toml(crate::config::design::load_design(path)?)?,
        (false, Some(t)) => toml(crate::config::design::parse_design(t, Some(path), None)?)?,
    })
}
