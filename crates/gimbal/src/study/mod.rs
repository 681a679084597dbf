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
use crate::synthesis::{Design, FtbDesign};
use rayon::prelude::*;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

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

/// Which plant a run uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Variant {
    /// The experiment as it is.
    Paper,
    /// The same without Coulomb friction (viscous and cable kept): the `[paper]` check.
    NoCoulomb,
}

impl Variant {
    /// A suffix for names and files: empty, or `-no-coulomb`.
    pub fn suffix(self) -> &'static str {
        match self {
            Variant::Paper => "",
            Variant::NoCoulomb => "-no-coulomb",
        }
    }
}

/// One run.
#[derive(Debug, Clone)]
pub struct StudyRun {
    /// Index into [`Study::experiments`].
    pub experiment: usize,
    /// Index into [`Study::controllers`].
    pub controller: usize,
    /// The plant variant.
    pub variant: Variant,
    /// The run.
    pub run: ClosedLoopRun,
    /// Wall time of this run, s.
    pub seconds: f64,
}

impl StudyRun {
    /// `EXPERIMENT-CONTROLLER.csv` (`EXPERIMENT-no-coulomb-CONTROLLER.csv` for that variant).
    pub fn csv_name(&self, s: &Study) -> String {
        csv_name(
            &s.experiments[self.experiment].name,
            self.variant,
            &s.controllers[self.controller].setup.name,
        )
    }
}

fn csv_name(experiment: &str, variant: Variant, controller: &str) -> String {
    format!("{experiment}{}-{controller}.csv", variant.suffix())
}

/// Wall times of a study's parts, s.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct Timing {
    /// Building the controllers (the design step).
    pub design_s: f64,
    /// All closed-loop runs, in parallel (with their CSV files when [`RunOptions::csv_dir`] is set).
    pub simulation_s: f64,
    /// Sum of the runs' own wall times, CSV files not included (what they would take one after
    /// another).
    pub simulation_sequential_s: f64,
    /// Threads used for the runs.
    pub threads: usize,
    /// Building the figures and the report (set when the report is written).
    pub report_s: f64,
}

/// How [`run_study`] runs.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Threads for the closed-loop runs (at least 1).
    pub threads: usize,
    /// Run the `[paper]` section's no-Coulomb check (if the study has one).
    pub sensitivity: bool,
    /// Write each run's CSV into this directory as soon as the run finishes (on the worker
    /// thread, overlapping the other runs). The directory must exist.
    pub csv_dir: Option<PathBuf>,
    /// The RK4 step, s (`None`: each experiment's own).
    pub dt: Option<f64>,
    /// A CSV row every this many steps (`None`: every 1 ms of simulated time when `dt` is given,
    /// else each experiment's own).
    pub csv_every: Option<u64>,
    /// A progress bar over the runs on stderr (only when stderr is a terminal).
    pub progress: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            threads: std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1).min(4),
            sensitivity: true,
            csv_dir: None,
            dt: None,
            csv_every: None,
            progress: false,
        }
    }
}

impl RunOptions {
    /// `e` on this time grid.
    ///
    /// # Errors
    /// [`Error::Input`] naming `--dt` or `--csv-every` for a grid [`crate::sim::Timing`] refuses.
    pub fn regrid(&self, mut e: Experiment) -> Result<Experiment> {
        if self.dt.is_none() && self.csv_every.is_none() {
            return Ok(e);
        }
        let t = e.scenario.timing;
        let dt = self.dt.unwrap_or(t.dt());
        let every = self.csv_every.unwrap_or_else(|| ((1e-3 / dt).round() as u64).max(1));
        crate::check::positive(None, "--dt", dt)?;
        e.scenario.timing = crate::sim::Timing::new(t.duration(), dt, every).map_err(|err| match err {
            Error::Input { field, reason, .. } => {
                Error::input(None, if field == "output_every" { "--csv-every" } else { "--dt" }, reason)
            }
            other => other,
        })?;
        e.check()?;
        Ok(e)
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
    /// Every experiment with every controller, experiment-major, then the no-Coulomb runs.
    pub runs: Vec<StudyRun>,
    /// Wall times.
    pub timing: Timing,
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
    Ok((k, cert, d))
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

/// Loads the experiments of a study, on the study's gimbal and the options' time grid.
fn build_experiments(setup: &StudySetup, opts: &RunOptions) -> Result<Vec<StudyExperiment>> {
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
        let exp = opts.regrid(exp)?;
        let base_frequencies_hz = base_frequencies(&exp);
        experiments.push(StudyExperiment { name, source, experiment: exp, base_frequencies_hz });
    }
    Ok(experiments)
}

/// Builds the controllers of a study (designs are synthesised here).
fn build_controllers(setup: &StudySetup) -> Result<Vec<StudyController>> {
    let mut controllers: Vec<StudyController> = Vec::new();
    // designs first, so that pi-matched can refer to any of them
    let mut built: Vec<Option<StudyController>> = (0..setup.controllers.len()).map(|_| None).collect();
    for (i, c) in setup.controllers.iter().enumerate() {
        let sc = match &c.spec {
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
                    pi_gains: Some((pi.kp(), pi.zero())),
                    controller: Box::new(pi),
                    design: None,
                    design_json: None,
                    synthesis: None,
                    description,
                }
            }
            _ => built[i].take().expect("built above"),
        };
        controllers.push(sc);
    }
    Ok(controllers)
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

/// Runs a study: builds the controllers, runs every experiment with every controller (and, for a
/// `[paper]` study, the no-Coulomb check) on `opts.threads` threads, and analyses every controller
/// in the frequency domain. The experiments' time grid is checked before any work.
pub fn run_study(setup: &StudySetup, opts: &RunOptions) -> Result<Study> {
    let started = Instant::now();
    let experiments = build_experiments(setup, opts)?;
    let controllers = build_controllers(setup)?;
    let design_s = started.elapsed().as_secs_f64();
    let frequency = frequency_view(setup, &controllers, &experiments)?;

    let mut jobs: Vec<(usize, usize, Variant)> = Vec::new();
    for e in 0..experiments.len() {
        jobs.extend((0..controllers.len()).map(|c| (e, c, Variant::Paper)));
    }
    if let Some(p) = setup.paper.as_ref().filter(|_| opts.sensitivity) {
        for e in 0..experiments.len() {
            jobs.extend(
                p.no_coulomb
                    .iter()
                    .filter_map(|n| setup.controller(n))
                    .map(|(c, _)| (e, c, Variant::NoCoulomb)),
            );
        }
    }
    let sim_started = Instant::now();
    let threads = opts.threads.clamp(1, jobs.len().max(1));
    let bar = crate::progress::bar(jobs.len() as u64, opts.progress.then_some("closed-loop runs"));
    let run_job = |&(e, c, variant): &(usize, usize, Variant)| -> Result<StudyRun> {
        let ctl = &controllers[c];
        let mut x = experiments[e].experiment.clone();
        if variant == Variant::NoCoulomb {
            x.scenario.gimbal.effects.coulomb = false;
            x.scenario.name.push_str(Variant::NoCoulomb.suffix());
        }
        // The certificate's quantities (x'Rx, the disturbance energy by cause) are measured in the
        // state-feedback runs only, each against its own design: they cost as much as the rest of
        // the run.
        x.certificate = ctl.design.as_ref().map(|(_, cert)| cert.clone());
        x.sampling = match ctl.setup.sample_rate_hz {
            Some(rate_hz) => Sampling::Sampled { rate_hz },
            None => Sampling::Continuous,
        };
        let t0 = Instant::now();
        let r = run_experiment(&x, ctl.controller.as_ref())
            .map(|run| StudyRun {
                experiment: e,
                controller: c,
                variant,
                run,
                seconds: t0.elapsed().as_secs_f64(),
            })
            .and_then(|run| {
                if let Some(dir) = &opts.csv_dir {
                    let name = csv_name(&experiments[e].name, variant, &ctl.setup.name);
                    run.run.trajectory.write_csv(&dir.join(name))?;
                }
                Ok(run)
            })
            .map_err(|err| match err {
                Error::Numerical(m) => Error::Numerical(format!(
                    "{}{} with `{}`: {m}",
                    experiments[e].name,
                    variant.suffix(),
                    ctl.setup.name
                )),
                other => other,
            });
        if let Some(b) = &bar {
            b.inc(1);
        }
        r
    };
    // Each run is independent; results come back in job order whatever the thread count.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Numerical(format!("cannot start {threads} worker threads: {e}")))?;
    let runs: Vec<StudyRun> = pool.install(|| jobs.par_iter().map(run_job).collect::<Result<_>>())?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let timing = Timing {
        design_s,
        simulation_s: sim_started.elapsed().as_secs_f64(),
        simulation_sequential_s: runs.iter().map(|r| r.seconds).sum(),
        threads,
        report_s: 0.0,
    };
    Ok(Study { setup: setup.clone(), experiments, controllers, frequency, runs, timing })
}

/// The frequency-domain analysis of every controller at each of its design points, with the
/// sensitivity at every base-motion frequency of the study's experiments.
fn frequency_view(
    setup: &StudySetup,
    controllers: &[StudyController],
    experiments: &[StudyExperiment],
) -> Result<Vec<Vec<PointAnalysis>>> {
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
    for c in controllers {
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
    Ok(frequency)
}

impl Study {
    /// The gains (kp, zero) of controller `i`, if it is a PI.
    pub fn pi_gains(&self, i: usize) -> Option<([f64; 2], [f64; 2])> {
        self.controllers.get(i).and_then(|c| c.pi_gains)
    }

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

    /// Writes every output into `dir` (which must exist), each atomically, the runs' CSV files too
    /// unless `csv_written` (they were written by [`run_study`] with [`RunOptions::csv_dir`]).
    /// Returns the paths.
    pub fn write(&mut self, dir: &Path, csv_written: bool) -> Result<Vec<PathBuf>> {
        let mut written = Vec::new();
        for r in &self.runs {
            let p = dir.join(r.csv_name(self));
            if !csv_written {
                r.run.trajectory.write_csv(&p)?;
            }
            written.push(p);
        }
        for c in &self.controllers {
            if let Some(json) = &c.design_json {
                let p = dir.join(format!("design-{}.json", c.setup.name));
                crate::io::write_atomic(&p, json.as_bytes())?;
                written.push(p);
            }
        }
        let t0 = Instant::now();
        let html = report::build(self)?;
        self.timing.report_s = t0.elapsed().as_secs_f64();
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
