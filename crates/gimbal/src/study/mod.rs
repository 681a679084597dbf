//! `gimbal study`: your gimbal, your experiments, your controllers, one report.
//!
//! A [`StudySetup`] (from [`crate::config::study`]) names a gimbal, experiments and controllers.
//! [`run_study`] builds every controller (PI with per-axis gains, a PI matched to a design,
//! designs from a JSON file or synthesised from a design TOML, the paper's eq-48 gains), runs every
//! experiment with every controller on the study's gimbal, and analyses every controller in the
//! frequency domain ([`crate::metrics::frequency`]) at each of its linear design points (the
//! vertices of a scheduled design; the centre of the study's design box, or the level gimbal at
//! rest, for an unscheduled one). [`Study::write`] writes `report.html`, `summary.json`, one
//! `design-NAME.json` per design and one CSV per run, each atomically.

pub mod report;

use crate::config::study::{ControllerSetup, ControllerSpec, ExperimentSource, StudySetup};
use crate::control::{Controller, Pi, Sampling, ScheduledStateFeedback};
use crate::error::{Error, Result};
use crate::lpv::{LpvForm, LpvModel, SchedulingPoint};
use crate::metrics::frequency::{LinearLoop, LoopAnalysis, Options as FrequencyOptions};
use crate::sim::{ClosedLoopRun, Experiment, builtin_experiment, run_experiment};
use crate::synthesis::FtbDesign;
use serde::Serialize;
use std::path::{Path, PathBuf};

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
    /// What it is, in words (kind, gains, source file).
    pub description: String,
}

/// One experiment, loaded.
#[derive(Debug, Clone)]
pub struct StudyExperiment {
    /// Name (the built-in's, or the scenario file's stem).
    pub name: String,
    /// Where it comes from, in words.
    pub source: String,
    /// The experiment, on the study's gimbal.
    pub experiment: Experiment,
    /// Base-motion frequencies, Hz (every sinusoid of p, q, r), sorted, unique.
    pub base_frequencies_hz: Vec<f64>,
}

/// The frequency-domain analysis of one controller at one design point.
#[derive(Debug, Clone, Serialize)]
pub struct PointAnalysis {
    /// `V1`, `V2`, ... (vertices) or `centre`.
    pub label: String,
    /// The design point.
    pub point: SchedulingPoint,
    /// The analysis (margins, bandwidth, sensitivity at the base-motion frequencies).
    pub analysis: LoopAnalysis,
    /// For a sampled controller, the same loop with one sample of computation delay.
    pub with_delay: Option<LoopAnalysis>,
}

/// One run.
#[derive(Debug, Clone)]
pub struct StudyRun {
    /// Index into [`Study::experiments`].
    pub experiment: usize,
    /// Index into [`Study::controllers`].
    pub controller: usize,
    /// The run.
    pub run: ClosedLoopRun,
}

impl StudyRun {
    /// `EXPERIMENT-CONTROLLER.csv`.
    pub fn csv_name(&self, s: &Study) -> String {
        format!("{}-{}.csv", s.experiments[self.experiment].name, s.controllers[self.controller].setup.name)
    }
}

/// Everything a study computed.
pub struct Study {
    /// The setup.
    pub setup: StudySetup,
    /// The experiments.
    pub experiments: Vec<StudyExperiment>,
    /// The controllers.
    pub controllers: Vec<StudyController>,
    /// Frequency-domain analysis per controller (same order), per design point.
    pub frequency: Vec<Vec<PointAnalysis>>,
    /// Every experiment with every controller, experiment-major.
    pub runs: Vec<StudyRun>,
}

fn design_controller(
    setup: &StudySetup,
    c: &ControllerSetup,
    path: &Path,
    weights: Option<crate::control::Scheduling>,
) -> Result<(ScheduledStateFeedback, FtbDesign, String)> {
    let is_json = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("json"));
    let d = if is_json {
        crate::config::design::read_design_json(path)?
    } else {
        let ds = crate::config::design::load_design(path)?;
        crate::synthesis::design(&ds)?
    };
    if d.settings.gimbal_params != setup.gimbal_params {
        return Err(Error::input(
            Some(path),
            "gimbal",
            format!(
                "the design is for the gimbal `{}`, the study's gimbal is `{}` (controller `{}`)",
                d.settings.gimbal_params.name, setup.gimbal_params.name, c.name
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
    Ok((k, cert, d.to_json()?))
}

fn base_frequencies(e: &Experiment) -> Vec<f64> {
    let mut f: Vec<f64> = e
        .scenario
        .base
        .components()
        .iter()
        .flat_map(|(_, s)| s.sines.iter().filter(|x| x.amplitude != 0.0).map(|x| x.frequency_hz))
        .filter(|f| *f > 0.0)
        .collect();
    f.sort_by(f64::total_cmp);
    f.dedup();
    f
}

/// Builds the controllers and experiments of a study (designs are synthesised here).
fn build(setup: &StudySetup) -> Result<(Vec<StudyController>, Vec<StudyExperiment>)> {
    let mut controllers: Vec<StudyController> = Vec::new();
    // designs first, so that pi-matched can refer to any of them
    let mut built: Vec<Option<StudyController>> = (0..setup.controllers.len()).map(|_| None).collect();
    for (i, c) in setup.controllers.iter().enumerate() {
        let sc = match &c.spec {
            ControllerSpec::Design { path, weights } => {
                let (k, cert, json) = design_controller(setup, c, path, *weights)?;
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
                    design_json: Some(json),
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
                    description: format!("the paper's published gains, eq 48 ({weights:?} weights)"),
                }
            }
            _ => continue,
        };
        built[i] = Some(sc);
    }
    // the matched PIs need the designs, which the loop below moves out of `built`
    let mut matched: Vec<Option<Pi>> = (0..setup.controllers.len()).map(|_| None).collect();
    for (i, c) in setup.controllers.iter().enumerate() {
        if let ControllerSpec::PiMatched { to } = &c.spec {
            let j = setup.controllers.iter().position(|d| &d.name == to).expect("checked by the config");
            let (k, _) = built[j].as_ref().and_then(|d| d.design.as_ref()).expect("a design");
            let pi = Pi::matched_to(k)?;
            matched[i] = Some(Pi::new(c.name.clone(), pi.kp(), pi.zero())?);
        }
    }
    for (i, c) in setup.controllers.iter().enumerate() {
        let sc = match &c.spec {
            ControllerSpec::Pi { kp, zero } => StudyController {
                setup: c.clone(),
                controller: Box::new(Pi::new(c.name.clone(), *kp, *zero)?),
                design: None,
                design_json: None,
                description: format!(
                    "PI kp (s + z) / s: kp = {} / {} N m s/rad, z = {} / {} rad/s (elevation / azimuth)",
                    crate::report::num(kp[0]),
                    crate::report::num(kp[1]),
                    crate::report::num(zero[0]),
                    crate::report::num(zero[1])
                ),
            },
            ControllerSpec::PiMatched { to } => {
                let pi = matched[i].take().expect("built above");
                let description = format!(
                    "PI matched to `{to}`'s rate gains: kp = {} / {} N m s/rad, z = {} / {} rad/s",
                    crate::report::num(pi.kp()[0]),
                    crate::report::num(pi.kp()[1]),
                    crate::report::num(pi.zero()[0]),
                    crate::report::num(pi.zero()[1])
                );
                StudyController {
                    setup: c.clone(),
                    controller: Box::new(pi),
                    design: None,
                    design_json: None,
                    description,
                }
            }
            _ => built[i].take().expect("built above"),
        };
        controllers.push(sc);
    }
    let mut experiments = Vec::new();
    for src in &setup.experiments {
        let (name, source, mut exp) = match src {
            ExperimentSource::Builtin(n) => (n.clone(), format!("built-in `{n}`"), builtin_experiment(n)?),
            ExperimentSource::File(p) => {
                let (e, _) = crate::config::scenario::load_experiment(p)?;
                let stem = p.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
                (stem, format!("scenario file {}", p.display()), e)
            }
        };
        exp.scenario.gimbal.params = setup.gimbal_params.clone();
        exp.check()?;
        let base_frequencies_hz = base_frequencies(&exp);
        experiments.push(StudyExperiment { name, source, experiment: exp, base_frequencies_hz });
    }
    Ok((controllers, experiments))
}

/// The design points of a controller: a scheduled design's vertices, else the centre of the first
/// design's box of the study (or the level gimbal at rest when there is none).
fn design_points(c: &StudyController, centre: SchedulingPoint) -> Vec<(String, SchedulingPoint)> {
    match &c.design {
        Some((k, _)) => {
            k.polytope().vertices.iter().enumerate().map(|(j, v)| (format!("V{}", j + 1), v.point)).collect()
        }
        None => vec![("centre".to_string(), centre)],
    }
}

/// Runs a study: builds the controllers, runs every experiment with every controller (on `threads`
/// threads), and analyses every controller in the frequency domain.
pub fn run_study(setup: &StudySetup, threads: usize) -> Result<Study> {
    let (controllers, experiments) = build(setup)?;
    let model = LpvModel::new(setup.gimbal_params.clone(), LpvForm::Derived);
    let centre = controllers
        .iter()
        .find_map(|c| c.design.as_ref())
        .map(|(k, _)| {
            let th = k.polytope().bounds.theta;
            SchedulingPoint::new(0.0, 0.0, 0.5 * (th.min + th.max))
        })
        .unwrap_or(SchedulingPoint::new(0.0, 0.0, 0.0));
    let mut disturbance: Vec<f64> = experiments.iter().flat_map(|e| e.base_frequencies_hz.clone()).collect();
    disturbance.sort_by(f64::total_cmp);
    disturbance.dedup();
    let opts = FrequencyOptions::default();
    let mut frequency = Vec::new();
    for c in &controllers {
        let sampling = match c.setup.sample_rate_hz {
            Some(rate_hz) => Sampling::Sampled { rate_hz },
            None => Sampling::Continuous,
        };
        let mut points = Vec::new();
        for (label, pt) in design_points(c, centre) {
            let lp = LinearLoop::at_point(&model, c.controller.as_ref(), &pt, sampling, &opts)?;
            let analysis = lp.analyse(&disturbance, &opts)?;
            let with_delay = match sampling {
                Sampling::Continuous => None,
                Sampling::Sampled { .. } => {
                    let o = FrequencyOptions { delay_samples: 1, ..opts };
                    Some(
                        LinearLoop::at_point(&model, c.controller.as_ref(), &pt, sampling, &o)?
                            .analyse(&disturbance, &o)?,
                    )
                }
            };
            points.push(PointAnalysis { label, point: pt, analysis, with_delay });
        }
        frequency.push(points);
    }

    let jobs: Vec<(usize, usize)> =
        (0..experiments.len()).flat_map(|e| (0..controllers.len()).map(move |c| (e, c))).collect();
    let results: std::sync::Mutex<Vec<Option<Result<ClosedLoopRun>>>> =
        std::sync::Mutex::new((0..jobs.len()).map(|_| None).collect());
    let next = std::sync::atomic::AtomicUsize::new(0);
    std::thread::scope(|s| {
        for _ in 0..threads.clamp(1, jobs.len().max(1)) {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some(&(e, c)) = jobs.get(i) else { break };
                    let ctl = &controllers[c];
                    let mut x = experiments[e].experiment.clone();
                    x.certificate = ctl.design.as_ref().map(|(_, cert)| cert.clone());
                    x.sampling = match ctl.setup.sample_rate_hz {
                        Some(rate_hz) => Sampling::Sampled { rate_hz },
                        None => Sampling::Continuous,
                    };
                    let r = run_experiment(&x, ctl.controller.as_ref()).map_err(|err| match err {
                        Error::Numerical(m) => Error::Numerical(format!(
                            "{} with `{}`: {m}",
                            experiments[e].name, ctl.setup.name
                        )),
                        other => other,
                    });
                    results.lock().expect("no panic while holding the lock")[i] = Some(r);
                }
            });
        }
    });
    let mut runs = Vec::new();
    for (r, &(e, c)) in results.into_inner().expect("threads joined").into_iter().zip(&jobs) {
        runs.push(StudyRun { experiment: e, controller: c, run: r.expect("every job ran")? });
    }
    Ok(Study { setup: setup.clone(), experiments, controllers, frequency, runs })
}

impl Study {
    /// The files [`Study::write`] writes into `dir`.
    pub fn output_files(&self, dir: &Path) -> Vec<PathBuf> {
        let mut v: Vec<PathBuf> = self.runs.iter().map(|r| dir.join(r.csv_name(self))).collect();
        for c in &self.controllers {
            if c.design_json.is_some() {
                v.push(dir.join(format!("design-{}.json", c.setup.name)));
            }
        }
        v.extend(["summary.json", "report.html"].map(|f| dir.join(f)));
        v
    }

    /// Writes every output into `dir` (which must exist), each atomically. Returns the paths.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>> {
        let mut written = Vec::new();
        for r in &self.runs {
            let p = dir.join(r.csv_name(self));
            r.run.trajectory.write_csv(&p)?;
            written.push(p);
        }
        for c in &self.controllers {
            if let Some(json) = &c.design_json {
                let p = dir.join(format!("design-{}.json", c.setup.name));
                crate::io::write_atomic(&p, json.as_bytes())?;
                written.push(p);
            }
        }
        let html = report::build(self)?;
        let p = dir.join("summary.json");
        let json = serde_json::to_string_pretty(&report::summary(self))
            .map_err(|e| Error::Numerical(format!("cannot serialise the summary: {e}")))?;
        crate::io::write_atomic(&p, format!("{json}\n").as_bytes())?;
        written.push(p);
        let p = dir.join("report.html");
        html.write(&p)?;
        written.push(p);
        Ok(written)
    }
}
