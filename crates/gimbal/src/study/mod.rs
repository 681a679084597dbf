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

pub(crate) mod controllers;
pub(crate) mod report;
pub(crate) mod summary;

pub(crate) use controllers::StudyController;
pub(crate) use summary::StudySummary;

use crate::config::study::{ExperimentSource, StudySetup};
use crate::control::Sampling;
use crate::error::{Error, Result};
use crate::lpv::{LpvForm, LpvModel, SchedulingPoint};
use crate::metrics::frequency::{LinearLoop, LoopAnalysis, Options as FrequencyOptions};
use crate::sim::{ClosedLoopRun, Experiment, builtin_experiment, run_experiment};
use controllers::Needs;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, OnceLock};
use std::time::Instant;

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
    pub(crate) fn suffix(self) -> &'static str {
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
    pub(crate) fn csv_name(&self, s: &Study) -> String {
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

/// The design file controller `i` writes, if it has a design file: `design.json` for a `[paper]`
/// study's FTB design, `design-tuned.json` for its tuned design, `design-NAME.json` for any other.
pub(crate) fn design_file_name(setup: &StudySetup, i: usize) -> Option<String> {
    let c = setup.controllers.get(i)?;
    c.design.as_ref()?;
    Some(match &setup.paper {
        Some(p) if p.ftb == c.name => "design.json".to_string(),
        Some(p) if p.tuned.as_deref() == Some(c.name.as_str()) => "design-tuned.json".to_string(),
        _ => format!("design-{}.json", c.name),
    })
}

/// Every file a study writes into its output directory, known before any work (see
/// [`crate::io::OutputPlan`]): one CSV a run, the design files, `summary.json` and `report.html`.
///
/// # Errors
/// [`Error::Input`] when two of them have one name (two file experiments with one stem, an
/// experiment named like a built-in, a controller named like a run of the no-Coulomb check, the
/// same experiment twice, ...), naming both, or a name that is not a valid file name.
pub(crate) fn output_plan(setup: &StudySetup, opts: &RunOptions) -> Result<crate::io::OutputPlan> {
    let file = setup.file.as_deref();
    let in_file = |e: Error| match e {
        Error::Input { field, reason, .. } => Error::input(file, field, reason),
        other => other,
    };
    let mut plan = crate::io::OutputPlan::new();
    for (e, c, variant) in jobs(setup, opts, setup.experiments.len()) {
        let exp = &setup.experiments[e];
        let name = csv_name(&exp.name(), variant, &setup.controllers[c].name);
        let source = format!(
            "the run of experiment[{e}] ({}){} with controller `{}`",
            exp.describe(),
            if variant == Variant::NoCoulomb { " without Coulomb friction" } else { "" },
            setup.controllers[c].name
        );
        plan.add(&name, source).map_err(in_file)?;
    }
    for i in 0..setup.controllers.len() {
        if let Some(name) = design_file_name(setup, i) {
            plan.add(&name, format!("the design of controller `{}`", setup.controllers[i].name))
                .map_err(in_file)?;
        }
    }
    for name in ["summary.json", "report.html"] {
        plan.add(name, format!("the study's {name}")).map_err(in_file)?;
    }
    Ok(plan)
}

/// Memory of one trajectory row of a study's run at the peak (18 columns of 8 bytes, with slack),
/// bytes.
const ROW_BYTES: f64 = 160.0;

/// Wall times of a study's parts, s.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct WallTimes {
    /// Building the controllers (the design step): from the start until the last one is built.
    /// The runs that need no design overlap it.
    pub design_s: f64,
    /// All closed-loop runs, in parallel (with their CSV files when [`RunOptions::csv_dir`] is set),
    /// from the moment the first can start: this includes the design step they overlap.
    pub simulation_s: f64,
    /// Sum of the runs' own wall times, CSV files not included (what they would take one after
    /// another).
    pub simulation_sequential_s: f64,
    /// Threads used for the runs.
    pub threads: usize,
    /// Building the figures and the report (set when the report is written).
    pub report_s: f64,
}

/// How `run_study` runs.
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
    /// [`Error::Input`] naming `dt` or `output_every` for a grid [`crate::sim::Timing`] refuses.
    pub(crate) fn regrid(&self, mut e: Experiment) -> Result<Experiment> {
        if self.dt.is_none() && self.csv_every.is_none() {
            return Ok(e);
        }
        let t = e.scenario.timing;
        let dt = self.dt.unwrap_or(t.dt());
        let every = self.csv_every.unwrap_or_else(|| ((1e-3 / dt).round() as u64).max(1));
        crate::check::positive(None, "dt", dt)?;
        e.scenario.timing = crate::sim::Timing::new(t.duration(), dt, every).map_err(|err| match err {
            Error::Input { field, reason, .. } => {
                Error::input(None, if field == "output_every" { "output_every" } else { "dt" }, reason)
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
    pub timing: WallTimes,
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
        let (name, source) = (src.name(), src.describe());
        let mut exp = match src {
            ExperimentSource::Builtin(n) => builtin_experiment(n)?,
            ExperimentSource::File(p) => {
                let (exp, spec) = crate::config::scenario::load_experiment(p)?;
                // a study's controllers are its [[controller]] entries: a scenario's own would be
                // silently dropped
                let given: Vec<&str> = spec
                    .given()
                    .iter()
                    .filter(|(_, g)| *g)
                    .map(|(k, _)| *k)
                    .chain(spec.kind.map(|_| "kind"))
                    .chain(spec.sample_rate_hz.map(|_| "sample_rate_hz"))
                    .collect();
                if !given.is_empty() {
                    return Err(Error::input(
                        Some(p),
                        "controller",
                        format!(
                            "sets {} of a controller, which a study does not use (its controllers are the \
                             study file's [[controller]] entries, each with its own sample_rate_hz): remove the \
                             [controller] section, or give these keys to a [[controller]] of the study",
                            given.iter().map(|k| format!("`{k}`")).collect::<Vec<_>>().join(", ")
                        ),
                    ));
                }
                exp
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

/// The design points of a controller: a scheduled design's vertices, else the centre of the first
/// design's box of the study (or the level gimbal at rest when there is none).
fn design_points(c: &StudyController, centre: SchedulingPoint) -> Vec<(String, SchedulingPoint)> {
    match (&c.design, &c.tuning) {
        (Some((k, _)), _) => {
            k.polytope().vertices.iter().enumerate().map(|(j, v)| (format!("V{}", j + 1), v.point)).collect()
        }
        (None, Some(t)) if t.points.len() > 1 => {
            t.points.iter().enumerate().map(|(j, p)| (format!("V{}", j + 1), *p)).collect()
        }
        _ => vec![("centre".to_string(), centre)],
    }
}

/// Runs a study: builds the controllers, runs every experiment with every controller (and, for a
/// `[paper]` study, the no-Coulomb check) on `opts.threads` threads, and analyses every controller
/// in the frequency domain. The experiments' time grid is checked before any work.
///
/// The work is one pool of tasks: each design is synthesised (or loaded) in a task of its own, and
/// a run starts as soon as its controller exists, so the runs of the PIs and of eq 48 fill the
/// other threads while the designs solve, and a matched PI's runs follow its design. The runs are
/// started longest first (see `run_cost`). The results do not depend on the order: every run is
/// independent and comes back in job order. The CSV files are written by `opts.threads` writer
/// threads beside the workers, and none before every controller is built and analysed: a study
/// whose design fails writes nothing.
pub(crate) fn run_study(setup: &StudySetup, opts: &RunOptions) -> Result<Study> {
    let started = Instant::now();
    let experiments = build_experiments(setup, opts)?;
    let jobs = jobs(setup, opts, experiments.len());
    estimate(&experiments, &jobs, opts)?.check()?;
    let threads = opts.threads.clamp(1, jobs.len().max(1));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Numerical(format!("cannot start {threads} worker threads: {e}")))?;
    let n = setup.controllers.len();
    let designs: Vec<usize> = (0..n).filter(|&i| controllers::needs(setup, i) == Needs::Design).collect();
    let mut order: Vec<usize> = (0..jobs.len()).collect();
    // longest first (stable: equal costs keep the job order)
    order.sort_by(|&a, &b| {
        run_cost(setup, &experiments, jobs[b]).total_cmp(&run_cost(setup, &experiments, jobs[a]))
    });
    let tune_model = LpvModel::new(setup.gimbal_params.clone(), LpvForm::Derived);
    let tune_experiments: Vec<Experiment> = experiments.iter().map(|e| e.experiment.clone()).collect();
    let tune = controllers::TuneOn {
        model: &tune_model,
        points: controllers::tuning_points(setup, &tune_model),
        experiments: &tune_experiments,
    };
    let work = Work {
        setup,
        opts,
        tune,
        experiments: &experiments,
        order,
        started,
        controllers: (0..n).map(|_| OnceLock::new()).collect(),
        runs: (0..jobs.len()).map(|_| OnceLock::new()).collect(),
        frequency: OnceLock::new(),
        design_s: OnceLock::new(),
        gate: Mutex::new(Gate { designs_left: designs.len(), released: false, pending: Vec::new() }),
        failed: AtomicBool::new(false),
        errors: Mutex::new(Vec::new()),
        bar: crate::progress::bar(jobs.len() as u64, opts.progress.then_some("closed-loop runs")),
        jobs,
        writes: Mutex::new(None),
    };
    let sim_started = Instant::now();
    // The CSV files are written by threads of their own as the runs hand them over: a file's
    // fsync then blocks a writer, not a worker (which would leave a core idle for each file).
    let (to_writers, queue) = std::sync::mpsc::channel::<usize>();
    let queue = Mutex::new(queue);
    std::thread::scope(|ts| {
        if opts.csv_dir.is_some() {
            *work.writes.lock().unwrap_or_else(|p| p.into_inner()) = Some(to_writers);
            for _ in 0..threads {
                ts.spawn(|| {
                    loop {
                        // the lock is let go before the file is written (not held by a `while let`)
                        let next = queue.lock().unwrap_or_else(|p| p.into_inner()).recv();
                        let Ok(j) = next else { break };
                        work.write(j);
                    }
                });
            }
        }
        // the last sender goes when the runs end, or unwind: the writers empty the queue and end
        // (were it kept through a panic, the scope would wait for them forever)
        let _close = CloseQueue(&work.writes);
        pool.scope_fifo(|s| {
            let w = &work;
            // the PIs and eq 48 (and the PIs matched to eq 48) take no time to build: all of them
            // are built before any design task, then their runs queue behind the designs
            let mut ready = Vec::new();
            for i in (0..n).filter(|&i| controllers::needs(setup, i) == Needs::Nothing) {
                ready.extend(w.build(i));
            }
            for &i in &designs {
                s.spawn_fifo(move |s| w.design(s, i));
            }
            w.spawn_runs(s, &ready);
            if designs.is_empty() {
                w.release();
            }
        });
    });
    let simulation_s = sim_started.elapsed().as_secs_f64();
    let Work { controllers, runs, frequency, design_s, errors, bar, .. } = work;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let mut errors = errors.into_inner().unwrap_or_else(|e| e.into_inner());
    errors.sort_by_key(|(rank, _)| *rank);
    if let Some((_, e)) = errors.into_iter().next() {
        return Err(e);
    }
    let controllers: Vec<StudyController> =
        controllers.into_iter().map(|c| c.into_inner().expect("built: no error")).collect();
    let runs: Vec<StudyRun> = runs.into_iter().map(|r| r.into_inner().expect("run: no error")).collect();
    let timing = WallTimes {
        design_s: design_s.into_inner().expect("set when the last design ended"),
        simulation_s,
        simulation_sequential_s: runs.iter().map(|r| r.seconds).sum(),
        threads,
        report_s: 0.0,
    };
    let frequency = frequency.into_inner().expect("set when the last design ended");
    Ok(Study { setup: setup.clone(), experiments, controllers, frequency, runs, timing })
}

/// The resource estimate of a study (see [`crate::limits::Estimate`]): every run's trajectory is
/// kept until the report is built, one row every `output_every` steps.
fn estimate(
    experiments: &[StudyExperiment],
    jobs: &[Job],
    opts: &RunOptions,
) -> Result<crate::limits::Estimate> {
    let rows: f64 =
        jobs.iter().map(|&(e, _, _)| experiments[e].experiment.scenario.timing.rows() as f64).sum();
    let (most, e) = experiments
        .iter()
        .enumerate()
        .map(|(i, x)| (x.experiment.scenario.timing.rows(), i))
        .max()
        .unwrap_or((0, 0));
    let x = &experiments[e.min(experiments.len().saturating_sub(1))];
    let t = x.experiment.scenario.timing;
    let flags = match (opts.dt, opts.csv_every) {
        (None, None) => format!(
            "{} runs x the rows of `{}` ({most} rows: duration / (dt x output_every))",
            jobs.len(),
            x.name
        ),
        _ => format!(
            "--dt {} with --csv-every {} over {} runs",
            crate::float::fmt_f64(t.dt()),
            t.output_every(),
            jobs.len()
        ),
    };
    let scale = rows * ROW_BYTES / crate::limits::MAX_MEMORY_BYTES;
    Ok(crate::limits::Estimate::new().part(
        "trajectory rows",
        flags,
        rows,
        (f64::INFINITY, "MAX_MEMORY_BYTES"),
        ROW_BYTES,
        format!("--csv-every {} fits", (t.output_every() as f64 * scale).ceil().max(1.0)),
    ))
}

/// One closed-loop run: experiment, controller, plant variant.
type Job = (usize, usize, Variant);

/// Every experiment with every controller, experiment-major, then the no-Coulomb runs.
fn jobs(setup: &StudySetup, opts: &RunOptions, experiments: usize) -> Vec<Job> {
    let mut jobs: Vec<Job> = Vec::new();
    for e in 0..experiments {
        jobs.extend((0..setup.controllers.len()).map(|c| (e, c, Variant::Paper)));
    }
    if let Some(p) = setup.paper.as_ref().filter(|_| opts.sensitivity) {
        for e in 0..experiments {
            jobs.extend(
                p.no_coulomb
                    .iter()
                    .filter_map(|n| setup.controller(n))
                    .map(|(c, _)| (e, c, Variant::NoCoulomb)),
            );
        }
    }
    jobs
}

/// A run's cost, for the order the runs start in (longest first, so that no thread is left alone
/// with a long run at the end): its RK4 steps, a third more for the state feedback measured
/// against its certificate (the x'Rx and disturbance-energy metering), a tenth less without
/// Coulomb friction.
fn run_cost(setup: &StudySetup, experiments: &[StudyExperiment], (e, c, variant): Job) -> f64 {
    let t = experiments[e].experiment.scenario.timing;
    let steps = t.duration() / t.dt();
    let state_feedback = setup.controllers[c].kind().is_state_feedback();
    steps * if state_feedback { 1.3 } else { 1.0 } * if variant == Variant::NoCoulomb { 0.9 } else { 1.0 }
}

/// The shared state of [`run_study`]'s tasks.
struct Work<'a> {
    setup: &'a StudySetup,
    opts: &'a RunOptions,
    experiments: &'a [StudyExperiment],
    /// What `pi-best` is tuned on.
    tune: controllers::TuneOn<'a>,
    jobs: Vec<Job>,
    /// Job indices, longest first.
    order: Vec<usize>,
    started: Instant,
    controllers: Vec<OnceLock<StudyController>>,
    /// Each job's run, in job order.
    runs: Vec<OnceLock<StudyRun>>,
    frequency: OnceLock<Vec<Vec<PointAnalysis>>>,
    /// When the last controller was built (from the start of [`run_study`]), s.
    design_s: OnceLock<f64>,
    gate: Mutex<Gate>,
    /// Set by the first error: the runs not started yet are skipped, no more CSV files written.
    failed: AtomicBool,
    /// Every error with its rank: the smallest is reported (controllers in the order they were
    /// built before, then the frequency view, then the runs in job order).
    errors: Mutex<Vec<(Rank, Error)>>,
    bar: Option<indicatif::ProgressBar>,
    /// Hands a finished run's CSV file to the writer threads (set while they run).
    writes: Mutex<Option<std::sync::mpsc::Sender<usize>>>,
}

/// Drops the writers' sender (see [`run_study`]).
struct CloseQueue<'a>(&'a Mutex<Option<std::sync::mpsc::Sender<usize>>>);

impl Drop for CloseQueue<'_> {
    fn drop(&mut self) {
        self.0.lock().unwrap_or_else(|p| p.into_inner()).take();
    }
}

/// Which of several errors [`run_study`] reports: the smallest.
type Rank = (u8, u8, usize);

/// Holds back the CSV files of the runs that end before every controller is built.
struct Gate {
    designs_left: usize,
    released: bool,
    /// Runs done, their CSV file not written yet.
    pending: Vec<usize>,
}

impl<'a> Work<'a> {
    fn fail(&self, rank: Rank, e: Error) {
        self.failed.store(true, Ordering::SeqCst);
        self.errors.lock().unwrap_or_else(|p| p.into_inner()).push((rank, e));
    }

    fn failed(&self) -> bool {
        self.failed.load(Ordering::SeqCst)
    }

    /// Builds controller `i`, then the matched PIs that wait for it; returns those built.
    fn build(&self, i: usize) -> Vec<usize> {
        let matched = match controllers::needs(self.setup, i) {
            Needs::Controller(j) => self.controllers[j].get(),
            _ => None,
        };
        match controllers::build(self.setup, i, matched, &self.tune) {
            Ok(c) => {
                let _ = self.controllers[i].set(c);
            }
            Err(e) => {
                let (phase, i) = controllers::error_rank(self.setup, i);
                self.fail((0, phase, i), e);
                return Vec::new();
            }
        }
        let mut built = vec![i];
        for k in 0..self.setup.controllers.len() {
            if controllers::needs(self.setup, k) == Needs::Controller(i) {
                built.extend(self.build(k));
            }
        }
        built
    }

    /// Starts the runs of these controllers, longest first.
    fn spawn_runs<'s>(&'s self, s: &rayon::ScopeFifo<'s>, controllers: &[usize]) {
        for &j in self.order.iter().filter(|&&j| controllers.contains(&self.jobs[j].1)) {
            s.spawn_fifo(move |_| self.run(j));
        }
    }

    /// Builds design controller `i` (and its matched PIs), starts their runs; the last design to
    /// end releases the CSV files.
    fn design<'s>(&'s self, s: &rayon::ScopeFifo<'s>, i: usize) {
        let built = self.build(i);
        self.spawn_runs(s, &built);
        let last = {
            let mut g = self.gate.lock().unwrap_or_else(|p| p.into_inner());
            g.designs_left -= 1;
            g.designs_left == 0
        };
        if last {
            self.release();
        }
    }

    /// Every controller is built (or has failed): analyses them, then hands the CSV files held
    /// back to the writers and lets the runs still going hand over theirs.
    fn release(&self) {
        let _ = self.design_s.set(self.started.elapsed().as_secs_f64());
        if !self.failed() {
            let all: Vec<&StudyController> =
                self.controllers.iter().map(|c| c.get().expect("built: no error")).collect();
            match frequency_view(self.setup, &all, self.experiments) {
                Ok(f) => {
                    let _ = self.frequency.set(f);
                }
                Err(e) => self.fail((1, 0, 0), e),
            }
        }
        let pending = {
            let mut g = self.gate.lock().unwrap_or_else(|p| p.into_inner());
            g.released = true;
            std::mem::take(&mut g.pending)
        };
        for j in pending {
            self.queue_write(j);
        }
    }

    /// Job `j`: the run, then its CSV file to the writers (now, or when the controllers are all
    /// built).
    fn run(&self, j: usize) {
        if self.failed() {
            return;
        }
        let (e, c, variant) = self.jobs[j];
        let ctl = self.controllers[c].get().expect("runs start once their controller is built");
        let mut x = self.experiments[e].experiment.clone();
        if variant == Variant::NoCoulomb {
            x.scenario.gimbal.effects.coulomb = false;
            x.scenario.name.push_str(Variant::NoCoulomb.suffix());
        }
        // The certificate's quantities (x'Rx, the disturbance energy by cause) are measured in the
        // state-feedback runs only, each against its own design: they cost as much as the rest of
        // the run.
        x.certificate = ctl.design.as_ref().map(|(_, cert)| cert.clone());
        x.sampling = ctl.sampling;
        x.computation_delay_samples = ctl.delay_samples;
        let t0 = Instant::now();
        match run_experiment(&x, ctl.controller.as_ref()) {
            Ok(run) => {
                let seconds = t0.elapsed().as_secs_f64();
                let _ = self.runs[j].set(StudyRun { experiment: e, controller: c, variant, run, seconds });
                if self.opts.csv_dir.is_some() {
                    let now = {
                        let mut g = self.gate.lock().unwrap_or_else(|p| p.into_inner());
                        if !g.released {
                            g.pending.push(j);
                        }
                        g.released
                    };
                    if now {
                        self.queue_write(j);
                    }
                }
            }
            Err(err) => self.fail((2, 0, j), self.context(j, err)),
        }
        if let Some(b) = &self.bar {
            b.inc(1);
        }
    }

    /// Hands job `j`'s CSV file to the writer threads.
    fn queue_write(&self, j: usize) {
        if let Some(tx) = self.writes.lock().unwrap_or_else(|p| p.into_inner()).as_ref() {
            let _ = tx.send(j);
        }
    }

    /// Writes job `j`'s CSV file into [`RunOptions::csv_dir`] (unless a task has failed).
    fn write(&self, j: usize) {
        let (Some(dir), Some(r)) = (&self.opts.csv_dir, self.runs[j].get()) else { return };
        if self.failed() {
            return;
        }
        let (e, c, variant) = self.jobs[j];
        let name = csv_name(&self.experiments[e].name, variant, &self.setup.controllers[c].name);
        if let Err(err) = r.run.trajectory.write_csv(&dir.join(name)) {
            self.fail((2, 0, j), self.context(j, err));
        }
    }

    /// A numerical error of job `j`, saying which run it was.
    fn context(&self, j: usize, err: Error) -> Error {
        let (e, c, variant) = self.jobs[j];
        match err {
            Error::Numerical(m) => Error::Numerical(format!(
                "{}{} with `{}`: {m}",
                self.experiments[e].name,
                variant.suffix(),
                self.setup.controllers[c].name
            )),
            other => other,
        }
    }
}

/// The frequency-domain analysis of every controller at each of its design points, with the
/// sensitivity at every base-motion frequency of the study's experiments.
fn frequency_view(
    setup: &StudySetup,
    controllers: &[&StudyController],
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
        let sampling = c.sampling;
        // `analysis`: the loop as it runs (its own delay); `with_delay`: with at least one sample
        let own = FrequencyOptions { delay_samples: c.delay_samples, ..opts };
        let mut points = Vec::new();
        for (label, pt) in design_points(c, centre) {
            let lp = LinearLoop::at_point(&model, c.controller.as_ref(), &pt, sampling, &own)?;
            let analysis = lp.analyse(&disturbance, &own)?;
            let with_delay = match sampling {
                Sampling::Continuous => None,
                Sampling::Sampled { .. } => {
                    let o = FrequencyOptions { delay_samples: c.delay_samples.max(1), ..opts };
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
    pub(crate) fn pi_gains(&self, i: usize) -> Option<([f64; 2], [f64; 2])> {
        self.controllers.get(i).and_then(|c| c.pi_gains)
    }

    /// The files [`Study::write`] writes into `dir`.
    pub fn output_files(&self, dir: &Path) -> Vec<PathBuf> {
        let mut v: Vec<PathBuf> = self.runs.iter().map(|r| dir.join(r.csv_name(self))).collect();
        for i in 0..self.controllers.len() {
            if let Some(name) = design_file_name(&self.setup, i) {
                v.push(dir.join(name));
            }
        }
        v.extend(["summary.json", "report.html"].map(|f| dir.join(f)));
        v
    }

    /// Writes every output into `dir` (which must exist), each atomically, the runs' CSV files too
    /// unless `csv_written` (they were written by [`run_study`] with [`RunOptions::csv_dir`]).
    /// Returns the paths.
    pub(crate) fn write(&mut self, dir: &Path, csv_written: bool) -> Result<Vec<PathBuf>> {
        let csv: Vec<_> = self.runs.iter().map(|r| (dir.join(r.csv_name(self)), &r.run.trajectory)).collect();
        let designs: Vec<_> = self
            .controllers
            .iter()
            .enumerate()
            .filter_map(|(i, c)| {
                Some((dir.join(design_file_name(&self.setup, i)?), c.design_json.as_deref()?))
            })
            .collect();
        let this = &*self;
        let (mut written, html, report_s) =
            write_files_and_build(&csv, &designs, csv_written, || report::build(this))?;
        self.timing.report_s = report_s;
        written.extend(write_summary_and_report(dir, &StudySummary::of(self).to_value(), &html)?);
        Ok(written)
    }
}

/// The first half of writing a study's outputs into `dir` ([`Study::write`], and the paper's
/// [`crate::reproduce::Reproduction::write`]): the runs' CSV files (unless `csv_written`) and the
/// design files are written, each atomically, while `build` makes the report. Returns the paths
/// written (CSV files, then design files, in the order given), the report and its build time, s.
pub(crate) fn write_files_and_build<R: Send>(
    csv: &[(PathBuf, &crate::sim::closed_loop::ClosedLoopTrajectory)],
    designs: &[(PathBuf, &str)],
    csv_written: bool,
    build: impl FnOnce() -> Result<R> + Send,
) -> Result<(Vec<PathBuf>, R, f64)> {
    use rayon::prelude::*;
    let (files, report) = rayon::join(
        || -> Result<()> {
            if !csv_written {
                csv.par_iter().try_for_each(|(p, tr)| tr.write_csv(p))?;
            }
            designs.par_iter().try_for_each(|(p, json)| crate::io::write_atomic(p, json.as_bytes()))
        },
        || {
            let t0 = Instant::now();
            build().map(|r| (r, t0.elapsed().as_secs_f64()))
        },
    );
    files?;
    let (report, report_s) = report?;
    let written = csv.iter().map(|(p, _)| p.clone()).chain(designs.iter().map(|(p, _)| p.clone())).collect();
    Ok((written, report, report_s))
}

/// The second half: `summary.json` and `report.html` into `dir`, at once, each atomically.
pub(crate) fn write_summary_and_report(
    dir: &Path,
    summary: &serde_json::Value,
    report: &crate::report::html::Report,
) -> Result<[PathBuf; 2]> {
    let (s, r) = (dir.join("summary.json"), dir.join("report.html"));
    let (a, b) = rayon::join(
        || {
            let json = serde_json::to_string_pretty(summary)
                .map_err(|e| Error::Numerical(format!("cannot serialise the summary: {e}")))?;
            crate::io::write_atomic(&s, format!("{json}\n").as_bytes())
        },
        || report.write(&r),
    );
    a.and(b)?;
    Ok([s, r])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::scratch;

    /// The runs start in cost order on any number of threads, the designs concurrently with them:
    /// what comes back (runs in job order, controllers, frequency view) and the CSV files written
    /// are the same on one thread as on three.
    #[test]
    fn results_do_not_depend_on_the_thread_count() {
        let setup = crate::reproduce::paper_study().unwrap();
        let at = |threads: usize| {
            let dir = scratch(&format!("threads{threads}"));
            let opts = RunOptions {
                threads,
                dt: Some(1e-3),
                csv_every: Some(10),
                csv_dir: Some(dir.clone()),
                ..RunOptions::default()
            };
            (run_study(&setup, &opts).unwrap(), dir)
        };
        let ((one, d1), (three, d3)) = (at(1), at(3));
        assert_eq!((one.timing.threads, three.timing.threads), (1, 3));
        assert_eq!(one.runs.len(), 22);
        for (a, b) in one.runs.iter().zip(&three.runs) {
            assert_eq!((a.experiment, a.controller, a.variant), (b.experiment, b.controller, b.variant));
            assert_eq!(a.run, b.run, "{}", a.csv_name(&one));
            let name = a.csv_name(&one);
            assert_eq!(
                std::fs::read(d1.join(&name)).unwrap(),
                std::fs::read(d3.join(&name)).unwrap(),
                "{name}"
            );
        }
        for (a, b) in one.controllers.iter().zip(&three.controllers) {
            assert_eq!((&a.setup, &a.description, a.pi_gains), (&b.setup, &b.description, b.pi_gains));
        }
        assert_eq!(format!("{:?}", one.frequency), format!("{:?}", three.frequency));
        assert_eq!(std::fs::read_dir(&d1).unwrap().count(), 22, "one CSV per run, no temporary left");
        let _ = (std::fs::remove_dir_all(d1), std::fs::remove_dir_all(d3));
    }

    /// The PI's runs start while the design is built; when the design fails, their CSV files,
    /// held back until every controller exists, are not written.
    #[test]
    fn a_failing_design_leaves_no_csv_of_the_runs_that_went_ahead() {
        let dir = scratch("failing-design");
        let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples").canonicalize().unwrap();
        let cfg = dir.join("study.toml");
        std::fs::write(
            &cfg,
            format!(
                "gimbal = \"paper\"\n[[experiment]]\nbuiltin = \"paper-pitch\"\n[[controller]]\nname = \"pi\"\n\
                 kind = \"pi\"\nkp = 18.0\n[[controller]]\nname = \"d\"\nkind = \"design\"\n\
                 design = \"{}\"\n",
                examples.join("design-small-seeker.toml").display()
            ),
        )
        .unwrap();
        let setup = crate::config::study::load_study(&cfg).unwrap();
        let out = dir.join("out");
        std::fs::create_dir_all(&out).unwrap();
        let opts = RunOptions {
            threads: 2,
            dt: Some(1e-3),
            csv_every: Some(10),
            csv_dir: Some(out.clone()),
            ..RunOptions::default()
        };
        let e = run_study(&setup, &opts).err().expect("refused").to_string();
        assert!(e.contains("small-seeker"), "{e}");
        assert_eq!(std::fs::read_dir(&out).unwrap().count(), 0, "nothing written");
        let _ = std::fs::remove_dir_all(dir);
    }
}
