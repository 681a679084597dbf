//! `gimbal reproduce`: the paper's sec. 4 end to end, as one study.
//!
//! `reproduce` runs the study `PAPER_STUDY`, which is `examples/paper-study.toml` compiled in
//! (with the design file it names), through the same code as `gimbal study`: the FTB design
//! synthesised with the paper's setting, then both built-in experiments (`paper-pitch`,
//! `paper-yaw`) with each controller (`pi`: eq 55; `pi-matched`: eq 55 retuned to the FTB design's
//! rate gains; `ftb`: the design, eq 46; `ftb-eq48`: the paper's published gains, eq 48), on
//! worker threads. The FTB runs are measured against their design's certificate (`ftb-eq48`
//! against the paper's settings at theta = 0).
//!
//! The study's `[paper]` section says which controller plays which part; it switches on what is
//! only the paper's: [`Reproduction`] prints Tables 2-3 and the quoted maxima beside the paper's
//! ([`Reproduction::tables_text`]), and writes `summary.json`, `design.json`, one CSV per run and a
//! self-contained `report.html` with the errata and the discussion (`Reproduction::write`). A
//! second, smaller set of runs without Coulomb friction (`no_coulomb`, both experiments) backs the
//! report's discussion of why this project's errors are larger than the paper's. Any other
//! controller of the study is run, written (`design-NAME.json` for a design), summarised and
//! listed with the others.

pub(crate) mod analysis;
pub(crate) mod design;
pub(crate) mod figures;
pub mod paper_results;
pub(crate) mod report;
pub(crate) mod summary;
pub(crate) mod tables;
pub(crate) mod tuned;
pub(crate) mod yardstick;

pub use crate::study::{RunOptions as Options, Variant, WallTimes};

use crate::config::study::StudySetup;
use crate::error::{Error, Result};
use crate::metrics::Metrics;
use crate::sim::Experiment;
use crate::study::{Study, StudyRun, run_study};
use design::DesignView;
use paper_results::{Ctl, Exp, Role};
use std::path::{Path, PathBuf};
use tables::Errors;

/// The study `gimbal reproduce` runs: `examples/paper-study.toml`, compiled in.
pub(crate) const PAPER_STUDY: &str = include_str!("../../../../examples/paper-study.toml");

/// The files [`PAPER_STUDY`] names, compiled in with it: `(name, contents)`.
pub(crate) const PAPER_STUDY_FILES: &[(&str, &str)] = &[
    ("design-paper.toml", include_str!("../../../../examples/design-paper.toml")),
    ("design-spec.toml", include_str!("../../../../examples/design-spec.toml")),
];

/// The name the built-in study goes by in messages.
pub(crate) const PAPER_STUDY_LABEL: &str = "paper-study.toml (built in)";

/// The built-in paper study, checked.
pub fn paper_study() -> Result<StudySetup> {
    crate::config::study::parse_embedded_study(PAPER_STUDY, Path::new(PAPER_STUDY_LABEL), PAPER_STUDY_FILES)
}

/// The PI gains used, N m s/rad and rad/s.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct PiGains {
    /// Proportional gains (elevation, azimuth).
    pub kp: [f64; 2],
    /// Zeros (elevation, azimuth).
    pub zero: [f64; 2],
}

/// Tracking or coupling error statistics of a run.
pub(crate) fn errors(m: &Metrics, role: Role) -> Errors {
    let s = match role {
        Role::Tracking => m.tracking(),
        Role::Coupling => m.coupling(),
    }
    .copied()
    .unwrap_or_default();
    Errors { iae: s.iae, ise: s.ise, max_abs: s.max_abs }
}

/// A study with a `[paper]` section, with what the paper's parts need: the FTB design as the
/// report presents it, the PI gains, and which controller and experiment plays which part.
pub struct Reproduction {
    /// The study as run.
    pub study: Study,
    /// The FTB design (the `[paper]` section's `ftb`).
    pub design: DesignView,
    /// The paper's PI (eq 55).
    pub pi: PiGains,
    /// The matched PI.
    pub pi_matched: PiGains,
    /// The controller index of each part, in [`Ctl::ALL`] order.
    roles: [usize; 4],
    /// The experiment index of each of [`Exp::ALL`].
    exps: [usize; 2],
}

/// Runs the built-in paper study (no files written unless [`Options::csv_dir`] is set).
pub fn reproduce(opts: &Options) -> Result<Reproduction> {
    Reproduction::new(run_study(&paper_study()?, opts)?)
}

fn role_index(ctl: Ctl) -> usize {
    Ctl::ALL.iter().position(|c| *c == ctl).expect("in ALL")
}

impl Reproduction {
    /// The paper's parts of a study that has a `[paper]` section (checked by the config).
    ///
    /// # Errors
    /// [`Error::Input`] for a study without `[paper]`.
    pub(crate) fn new(study: Study) -> Result<Self> {
        let paper = study.setup.paper.clone().ok_or_else(|| {
            Error::input(study.setup.file.as_deref(), "paper", "the study has no [paper] section")
        })?;
        let index = |name: &str| study.setup.controller(name).map(|(i, _)| i).expect("checked by the config");
        let roles = Ctl::ALL.map(|c| {
            index(match c {
                Ctl::Pi => &paper.pi,
                Ctl::PiMatched => &paper.matched,
                Ctl::Ftb => &paper.ftb,
                Ctl::FtbEq48 => &paper.eq48,
            })
        });
        let exps = Exp::ALL.map(|e| {
            study.experiments.iter().position(|x| x.name == e.name()).expect("checked by the config")
        });
        let ftb = &study.controllers[roles[role_index(Ctl::Ftb)]];
        let (Some(d), Some((_, cert))) = (&ftb.synthesis, &ftb.design) else {
            unreachable!("a design controller carries its design")
        };
        let design = design::view(d, cert.clone())?;
        let gains = |c: Ctl| {
            let i = roles[role_index(c)];
            let pi = study.pi_gains(i).expect("checked by the config: a PI");
            PiGains { kp: pi.0, zero: pi.1 }
        };
        let (pi, pi_matched) = (gains(Ctl::Pi), gains(Ctl::PiMatched));
        Ok(Reproduction { study, design, pi, pi_matched, roles, exps })
    }

    /// The `[paper]` section's `tuned` and `tuned_matched` controllers (study indices), if any.
    pub(crate) fn tuned(&self) -> Option<(usize, Option<usize>)> {
        let p = self.study.setup.paper.as_ref()?;
        let index = |n: &String| self.study.setup.controller(n).map(|(i, _)| i);
        Some((index(p.tuned.as_ref()?)?, p.tuned_matched.as_ref().and_then(index)))
    }

    /// The study's controller index of a part.
    pub(crate) fn controller(&self, ctl: Ctl) -> usize {
        self.roles[role_index(ctl)]
    }

    /// The part a controller plays, if any.
    pub(crate) fn role(&self, controller: usize) -> Option<Ctl> {
        Ctl::ALL.into_iter().find(|&c| self.controller(c) == controller)
    }

    /// The name of controller `i` in tables and legends: its part's label, else its name.
    pub(crate) fn label(&self, i: usize) -> String {
        match self.role(i) {
            Some(c) => c.label().to_string(),
            None => self.study.controllers[i].setup.name.clone(),
        }
    }

    /// The experiment as run (the built-in one, on the options' time grid).
    pub fn experiment(&self, exp: Exp) -> &Experiment {
        &self.study.experiments[self.exps[Exp::ALL.iter().position(|e| *e == exp).expect("in ALL")]]
            .experiment
    }

    /// The paper's experiment an index of the study's experiments is.
    pub(crate) fn exp(&self, experiment: usize) -> Exp {
        Exp::ALL[self.exps.iter().position(|&i| i == experiment).expect("a [paper] study runs only these")]
    }

    /// The run of an experiment, part and variant.
    pub fn run(&self, exp: Exp, ctl: Ctl, variant: Variant) -> Option<&StudyRun> {
        let (e, c) =
            (self.exps[Exp::ALL.iter().position(|x| *x == exp).expect("in ALL")], self.controller(ctl));
        self.study.runs.iter().find(|r| r.experiment == e && r.controller == c && r.variant == variant)
    }

    /// The CSV file name of a run.
    pub(crate) fn csv_name(&self, r: &StudyRun) -> String {
        r.csv_name(&self.study)
    }

    /// The error statistics of the main runs, for the tables.
    pub fn errors(&self, exp: Exp, ctl: Ctl, role: Role) -> Option<Errors> {
        self.run(exp, ctl, Variant::Paper).map(|r| errors(&r.run.metrics, role))
    }

    /// The error statistics of a variant's runs.
    pub(crate) fn errors_of(&self, variant: Variant) -> impl Fn(Exp, Ctl, Role) -> Option<Errors> + '_ {
        move |exp, ctl, role| self.run(exp, ctl, variant).map(|r| errors(&r.run.metrics, role))
    }

    /// Wall times.
    pub fn timing(&self) -> &WallTimes {
        &self.study.timing
    }

    /// The study's controllers beyond the paper's parts, with their errors (the tables' extra
    /// columns).
    pub(crate) fn others(&self, variant: Variant) -> Vec<tables::Other<'_>> {
        (0..self.study.controllers.len())
            .filter(|&i| self.role(i).is_none())
            .map(|i| {
                let get = move |exp: Exp, role: Role| {
                    self.study
                        .runs
                        .iter()
                        .find(|r| r.controller == i && r.variant == variant && self.exp(r.experiment) == exp)
                        .map(|r| errors(&r.run.metrics, role))
                };
                (self.label(i), Box::new(get) as Box<dyn Fn(Exp, Role) -> Option<Errors> + '_>)
            })
            .collect()
    }

    /// Tables 2-3 and the maxima as plain text, for the terminal.
    pub fn tables_text(&self) -> String {
        let get = self.errors_of(Variant::Paper);
        let others = self.others(Variant::Paper);
        let mut t = format!(
            "{}\n{}\n{}",
            tables::table2(&get, &others).to_text(),
            tables::table3(&get, &others).to_text(),
            tables::maxima(&get, &others).to_text()
        );
        if let Some(tu) = tuned::tuned(self) {
            t = format!("{t}\n{}", tu.text());
        }
        t
    }

    /// The design files: `design.json` for the FTB design, `design-NAME.json` for every other
    /// design controller, with their JSON.
    pub(crate) fn design_files(&self) -> Vec<(String, &str)> {
        self.study
            .controllers
            .iter()
            .enumerate()
            .filter_map(|(i, c)| {
                Some((crate::study::design_file_name(&self.study.setup, i)?, c.design_json.as_deref()?))
            })
            .collect()
    }

    /// The output files `Reproduction::write` writes into `dir`, in writing order.
    pub fn output_files(&self, dir: &Path) -> Vec<PathBuf> {
        let mut v: Vec<PathBuf> = self.study.runs.iter().map(|r| dir.join(self.csv_name(r))).collect();
        v.extend(self.design_files().into_iter().map(|(f, _)| dir.join(f)));
        v.extend(["summary.json", "report.html"].map(|f| dir.join(f)));
        v
    }

    /// Writes the design files, `summary.json` and `report.html` into `dir` (which must exist),
    /// each atomically, and the runs' CSV files too unless `csv_written` (they were written by
    /// [`run_study`] with [`Options::csv_dir`]). Returns every output path.
    pub(crate) fn write(&mut self, dir: &Path, csv_written: bool) -> Result<Vec<PathBuf>> {
        let csv: Vec<_> =
            self.study.runs.iter().map(|r| (dir.join(self.csv_name(r)), &r.run.trajectory)).collect();
        let designs: Vec<_> = self.design_files().into_iter().map(|(f, json)| (dir.join(f), json)).collect();
        let this = &*self;
        let (mut written, report, report_s) =
            crate::study::write_files_and_build(&csv, &designs, csv_written, || report::build(this))?;
        self.study.timing.report_s = report_s;
        written.extend(crate::study::write_summary_and_report(dir, &summary::summary(self), &report)?);
        Ok(written)
    }
}

/// A study as run, ready to write: with the paper's outputs when its file has a `[paper]`
/// section (what `gimbal reproduce` writes), else the study's own.
pub enum Finished {
    /// A study without `[paper]`.
    Study(Box<Study>),
    /// A study with `[paper]`.
    Paper(Box<Reproduction>),
}

/// Runs a study (`gimbal study` and `gimbal reproduce` alike): see `run_study` and
/// `Reproduction::new`.
pub fn run(setup: &StudySetup, opts: &Options) -> Result<Finished> {
    let study = run_study(setup, opts)?;
    Ok(if setup.paper.is_some() {
        Finished::Paper(Box::new(Reproduction::new(study)?))
    } else {
        Finished::Study(Box::new(study))
    })
}

/// Runs a study into the output directory `out` as one unit (`gimbal study` and `gimbal
/// reproduce`): every output name planned and checked first (`crate::study::output_plan`), the
/// runs' CSV files and the rest written into a staging directory ([`crate::io::OutputDir`]) and
/// moved into place when all are written. Returns the study and the paths written.
pub fn run_into(setup: &StudySetup, opts: &Options, out: &Path) -> Result<(Finished, Vec<PathBuf>)> {
    crate::study::output_plan(setup, opts)?.check(out)?;
    let dir = crate::io::OutputDir::create(out)?;
    let opts = Options { csv_dir: Some(dir.path().to_path_buf()), ..opts.clone() };
    let mut finished = run(setup, &opts)?;
    finished.write(dir.path(), true)?;
    let written = dir.commit()?;
    Ok((finished, written))
}

impl Finished {
    /// The study as run.
    pub fn study(&self) -> &Study {
        match self {
            Finished::Study(s) => s,
            Finished::Paper(r) => &r.study,
        }
    }

    /// The files [`Finished::write`] writes into `dir`.
    pub fn output_files(&self, dir: &Path) -> Vec<PathBuf> {
        match self {
            Finished::Study(s) => s.output_files(dir),
            Finished::Paper(r) => r.output_files(dir),
        }
    }

    /// Writes every output into `dir` (see `Study::write`, `Reproduction::write`).
    pub fn write(&mut self, dir: &Path, csv_written: bool) -> Result<Vec<PathBuf>> {
        match self {
            Finished::Study(s) => s.write(dir, csv_written),
            Finished::Paper(r) => r.write(dir, csv_written),
        }
    }
}

/// The step-size study of docs/performance.md: every metric of every run at several dt against a
/// dt = 1e-5 s reference.
/// `cargo test --release -p gimbal --lib reproduce::convergence -- --ignored --nocapture`
#[cfg(test)]
mod convergence {
    use super::*;

    /// The reported metrics of a run, by name (counts of steps and times of maxima left out: they
    /// are grid quantities, not convergent ones).
    fn metrics(r: &StudyRun) -> Vec<(String, f64)> {
        let m = &r.run.metrics;
        let mut v = Vec::new();
        for (axis, e) in [("pitch", &m.pitch), ("yaw", &m.yaw)] {
            v.push((format!("{axis}.iae"), e.iae));
            v.push((format!("{axis}.ise"), e.ise));
            v.push((format!("{axis}.max_abs"), e.max_abs));
        }
        v.push(("peak_torque.el".into(), m.peak_torque[0]));
        v.push(("peak_torque.az".into(), m.peak_torque[1]));
        if let Some(f) = &m.ftb {
            v.push(("max_xrx".into(), f.max_xrx));
            let w = &f.w_energy;
            for (k, x) in [
                ("w.base", w.base),
                ("w.coulomb", w.coulomb),
                ("w.cable", w.cable),
                ("w.physical", w.physical),
                ("w.residual", w.residual),
            ] {
                v.push((k.into(), x));
            }
        }
        v
    }

    /// `(run name, metric, relative deviation)` of every reported metric of `rep` from `reference`.
    fn deviations(rep: &Reproduction, reference: &Reproduction) -> Vec<(String, String, f64)> {
        let mut v = Vec::new();
        for (r, q) in rep.study.runs.iter().zip(&reference.study.runs) {
            let run = reference.csv_name(q).trim_end_matches(".csv").to_string();
            for ((name, a), (_, b)) in metrics(r).into_iter().zip(metrics(q)) {
                v.push((run.clone(), name, if a == b { 0.0 } else { (a - b).abs() / b.abs() }));
            }
        }
        v
    }

    fn worst<'a>(d: impl Iterator<Item = &'a (String, String, f64)>) -> (f64, String) {
        d.fold((0.0, String::new()), |w, (run, m, x)| if *x > w.0 { (*x, format!("{run} {m}")) } else { w })
    }

    #[test]
    #[ignore]
    fn metrics_against_a_fine_step() {
        let at = |dt: f64| {
            let opts = Options { dt: Some(dt), csv_every: Some(1_000_000), ..Options::default() };
            reproduce(&opts).unwrap()
        };
        let reference = at(1e-5);
        let dts = [1e-3, 5e-4, 4e-4, 2e-4, 1e-4, 5e-5, 2.5e-5];
        let devs: Vec<_> = dts.iter().map(|&dt| deviations(&at(dt), &reference)).collect();
        println!("| dt (s) | worst relative deviation from dt = 1e-5 s | where | median over the metrics |");
        println!("| --- | --- | --- | --- |");
        for (dt, d) in dts.iter().zip(&devs) {
            let mut all: Vec<f64> = d.iter().map(|x| x.2).collect();
            all.sort_by(f64::total_cmp);
            let (w, at) = worst(d.iter());
            println!("| {dt:e} | {w:.2e} | {at} | {:.2e} |", all[all.len() / 2]);
        }
        // Each run at the default step, half and a quarter of it (the dt, dt/2, dt/4).
        let dt = crate::sim::PAPER_DT;
        let pick = |x: f64| &devs[dts.iter().position(|&y| (y - x).abs() < 1e-12).expect("in dts")];
        let cols = [pick(dt), pick(dt / 2.0), pick(dt / 4.0)];
        println!("\n| run | dt = {dt:e} | dt/2 | dt/4 | worst metric at dt |");
        println!("| --- | --- | --- | --- | --- |");
        for q in &reference.study.runs {
            let run = reference.csv_name(q).trim_end_matches(".csv").to_string();
            let w = cols.map(|d| worst(d.iter().filter(|x| x.0 == run)));
            println!(
                "| {run} | {:.2e} | {:.2e} | {:.2e} | {} |",
                w[0].0,
                w[1].0,
                w[2].0,
                w[0].1.trim_start_matches(&run).trim()
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::study::{ExperimentSource, load_study};

    fn examples() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
    }

    /// `reproduce` and `study --config examples/paper-study.toml` cannot diverge: the built-in
    /// study is that file and its design file, and both resolve to the same setup.
    #[test]
    fn the_built_in_study_is_the_shipped_paper_study() {
        assert_eq!(PAPER_STUDY, std::fs::read_to_string(examples().join("paper-study.toml")).unwrap());
        for (name, text) in PAPER_STUDY_FILES {
            assert_eq!(*text, std::fs::read_to_string(examples().join(name)).unwrap(), "{name}");
        }
        let built_in = paper_study().unwrap();
        let shipped = load_study(&examples().join("paper-study.toml")).unwrap();
        assert_eq!(built_in.paper, shipped.paper);
        assert!(built_in.paper.is_some(), "the paper study has a [paper] section");
        assert_eq!(
            (&built_in.name, &built_in.gimbal, &built_in.gimbal_params),
            (&shipped.name, &shipped.gimbal, &shipped.gimbal_params)
        );
        assert_eq!(built_in.experiments, shipped.experiments);
        assert_eq!(
            built_in.experiments,
            ["paper-pitch", "paper-yaw"].map(|n| ExperimentSource::Builtin(n.into())).to_vec()
        );
        assert_eq!(built_in.controllers.len(), shipped.controllers.len());
        for (a, b) in built_in.controllers.iter().zip(&shipped.controllers) {
            assert_eq!((&a.name, &a.spec), (&b.name, &b.spec));
            match (&a.design, &b.design) {
                (Some((pa, Some(t))), Some((pb, None))) => {
                    assert_eq!(pb.file_name(), pa.file_name());
                    assert_eq!(*t, std::fs::read_to_string(pb).unwrap());
                }
                (x, y) => assert_eq!(x, y),
            }
        }
    }

    #[test]
    fn a_study_without_paper_is_not_a_reproduction() {
        let mut setup = paper_study().unwrap();
        setup.paper = None;
        setup.controllers.retain(|c| c.name == "pi");
        let opts = Options { dt: Some(1e-3), csv_every: Some(1000), ..Options::default() };
        let study = crate::study::run_study(&setup, &opts).unwrap();
        let e = Reproduction::new(study).err().expect("refused").to_string();
        assert!(e.contains("[paper]"), "{e}");
    }

    /// Another controller in the paper study is one `[[controller]]` entry: it is run, summarised
    /// under its name, gets a column in every table and a line in the error figures.
    #[test]
    fn another_controller_joins_the_comparison() {
        let text = PAPER_STUDY
            .replace("[paper]", "[[controller]]\nname = \"pi-fast\"\nkind = \"pi\"\nkp = 40.0\n\n[paper]");
        let setup = crate::config::study::parse_embedded_study(&text, Path::new("x.toml"), PAPER_STUDY_FILES)
            .unwrap();
        let opts =
            Options { dt: Some(1e-3), csv_every: Some(1000), sensitivity: false, ..Options::default() };
        let rep = Reproduction::new(run_study(&setup, &opts).unwrap()).unwrap();
        let s = summary::summary(&rep);
        for exp in Exp::ALL {
            assert!(s["experiments"][exp.name()]["pi-fast"]["tracking"]["iae"].is_f64(), "{exp:?}");
        }
        assert_eq!(s["controllers"]["pi-fast"]["kp"][1].as_f64(), Some(40.0));
        let tables = rep.tables_text();
        assert_eq!(tables.matches("pi-fast").count(), 3, "{tables}");
        assert_eq!(rep.role(rep.study.setup.controller("pi-fast").unwrap().0), None);
        let html = report::build(&rep).unwrap().to_html();
        assert!(html.contains("pi-fast"));
        assert!(rep.output_files(Path::new("d")).iter().any(|p| p.ends_with("paper-yaw-pi-fast.csv")));
    }
}
