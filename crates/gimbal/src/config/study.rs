//! Study files (`gimbal study --config STUDY.toml`): a gimbal, experiments and controllers.
//!
//! ```toml
//! name = "small seeker"            # optional; default: the file's stem
//! gimbal = "gimbal-custom.toml"    # "paper" (Table 1) or a gimbal file, relative to this file
//!
//! [[experiment]]                   # any number, at least one
//! builtin = "paper-pitch"          # a built-in experiment (paper-pitch, paper-yaw) ...
//! [[experiment]]
//! file = "custom-gimbal.toml"      # ... or a scenario file (open- or closed-loop sections)
//!
//! [[controller]]                   # any number, at least one; names must differ
//! name = "pi"
//! kind = "pi"                      # PI, G_c(s) = kp (s + zero) / s per axis
//! kp = [0.05, 0.08]                # N m s/rad, [elevation, azimuth] (or one number for both)
//! zero = [25.0, 25.0]              # rad/s (or one number); default 25 (the paper's)
//! [[controller]]
//! name = "ftb"
//! kind = "design"
//! design = "design-small.toml"     # a design TOML (synthesised now) or a design JSON (re-verified)
//! weights = "exact"                # or "paper" (eqs 49-52)
//! sample_rate_hz = 2000            # any controller: sampled with ZOH; absent = continuous time
//! [[controller]]
//! name = "pi-matched"
//! kind = "pi-matched"
//! to = "ftb"                       # the design controller whose rate gains it takes
//! [[controller]]
//! kind = "paper-eq48"              # the paper's published gains: the paper's gimbal only
//!
//! [paper]                          # optional: the paper's sec. 4 (what `gimbal reproduce` runs)
//! pi = "pi"                        # the controller that stands for the paper's PI (eq 55)
//! ftb = "ftb"                      # this project's FTB design (written as design.json)
//! eq48 = "ftb-eq48"                # the paper's own FTB, the gains of eq 48
//! matched = "pi-matched"           # the PI matched to `ftb`
//! no_coulomb = ["pi", "ftb-eq48"]  # rerun without Coulomb friction (the no-Coulomb check)
//! ```
//!
//! A `[paper]` section switches on the paper-only parts: the paper's values beside this project's,
//! the errata, the certificate against the runs, the no-Coulomb check. It needs the paper's gimbal
//! and exactly the experiments `paper-pitch` and `paper-yaw`; every key defaults to the value
//! shown. Other controllers of such a study are run, written and listed like the named ones.
//!
//! The study's gimbal is the plant of every experiment: a scenario file's own `gimbal` is replaced
//! by it (its friction switches are kept), and a design made for another gimbal is refused.

use super::read_toml;
use crate::control::{Against, ControllerKind, ControllerSpec};
use crate::error::{Error, Result};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// One `[[experiment]]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ExperimentEntry {
    /// A built-in experiment's name.
    pub builtin: Option<String>,
    /// A scenario file, relative to the study file.
    pub file: Option<String>,
}

/// The study file as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct StudyFile {
    /// Name of the study.
    pub name: Option<String>,
    /// `paper` or a gimbal file.
    pub gimbal: String,
    /// The experiments.
    #[serde(default)]
    pub experiment: Vec<ExperimentEntry>,
    /// The controllers.
    #[serde(default)]
    pub controller: Vec<ControllerSpec>,
    /// The paper-only parts.
    pub paper: Option<PaperEntry>,
}

/// The `[paper]` section as written: which controller plays which part of the paper's sec. 4.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PaperEntry {
    /// The paper's PI, eq 55 (default `pi`).
    pub pi: Option<String>,
    /// This project's FTB design (default `ftb`).
    pub ftb: Option<String>,
    /// The paper's eq-48 gains (default `ftb-eq48`).
    pub eq48: Option<String>,
    /// The PI matched to the FTB design (default `pi-matched`).
    pub matched: Option<String>,
    /// Controllers also run without Coulomb friction (default `["pi", "ftb-eq48"]`).
    pub no_coulomb: Option<Vec<String>>,
    /// A design to a specification compared with the PI (optional; written as design-tuned.json).
    pub tuned: Option<String>,
    /// The PI matched to `tuned` (optional, needs `tuned`).
    pub tuned_matched: Option<String>,
}

/// The checked `[paper]` section: controller names, each present and of the right kind.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperSetup {
    /// The paper's PI (kind `pi`).
    pub pi: String,
    /// This project's FTB design (kind `design`).
    pub ftb: String,
    /// The eq-48 gains (kind `paper-eq48`).
    pub eq48: String,
    /// The PI matched to `ftb` (kind `pi-matched`).
    pub matched: String,
    /// Controllers also run without Coulomb friction.
    pub no_coulomb: Vec<String>,
    /// A design to a specification (kind `design`), compared with the PI and the matched PI.
    pub tuned: Option<String>,
    /// The PI matched to `tuned` (kind `pi-matched`, to = `tuned`).
    pub tuned_matched: Option<String>,
}

/// Where the files a study names are read from.
#[derive(Debug, Clone, Copy)]
pub(crate) enum StudyFiles<'a> {
    /// On disk, relative names taken from this directory (the study file's).
    Dir(&'a Path),
    /// Built in: `(name, contents)` pairs, for a study compiled into the program
    /// (`gimbal reproduce`). Only these names can be referred to.
    Embedded(&'a [(&'static str, &'static str)]),
}

/// Where an experiment comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum ExperimentSource {
    /// A built-in experiment by name.
    Builtin(String),
    /// A scenario file (absolute or relative to the working directory).
    File(PathBuf),
}

impl ExperimentSource {
    /// The experiment's name: the built-in's, or the scenario file's stem.
    pub(crate) fn name(&self) -> String {
        match self {
            ExperimentSource::Builtin(n) => n.clone(),
            ExperimentSource::File(p) => {
                p.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()
            }
        }
    }

    /// Where it comes from, in words.
    pub(crate) fn describe(&self) -> String {
        match self {
            ExperimentSource::Builtin(n) => format!("built-in `{n}`"),
            ExperimentSource::File(p) => format!("scenario file {}", p.display()),
        }
    }
}

/// One controller of a study.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerSetup {
    /// Its name.
    pub name: String,
    /// What it is: the entry as written, checked (its kind always given).
    pub spec: ControllerSpec,
    /// The file of its `design`: where it is (for a built-in study, its name) and, for a built-in
    /// study's embedded file, its contents.
    pub design: Option<(PathBuf, Option<&'static str>)>,
}

impl ControllerSetup {
    /// Its kind.
    pub(crate) fn kind(&self) -> ControllerKind {
        self.spec.kind.expect("a study's controllers have a kind")
    }

    /// Its sample rate, Hz, if sampled.
    pub(crate) fn sample_rate_hz(&self) -> Option<f64> {
        self.spec.sample_rate_hz
    }
}

/// A checked study file: paths resolved, names unique, every referenced file present.
#[derive(Debug, Clone, PartialEq)]
pub struct StudySetup {
    /// Name of the study.
    pub name: String,
    /// The study file, if read from one.
    pub file: Option<PathBuf>,
    /// `paper` or the gimbal file's path.
    pub gimbal: String,
    /// The gimbal.
    pub gimbal_params: crate::model::GimbalParams,
    /// The experiments, in file order.
    pub experiments: Vec<ExperimentSource>,
    /// The controllers, in file order.
    pub controllers: Vec<ControllerSetup>,
    /// The paper-only parts, if the file has a `[paper]` section.
    pub paper: Option<PaperSetup>,
}

impl StudySetup {
    /// The controller of this name, with its index.
    pub(crate) fn controller(&self, name: &str) -> Option<(usize, &ControllerSetup)> {
        self.controllers.iter().enumerate().find(|(_, c)| c.name == name)
    }
}

/// Reads and checks a study file.
pub fn load_study(path: &Path) -> Result<StudySetup> {
    let f: StudyFile = read_toml(path)?;
    let name = f
        .name
        .clone()
        .unwrap_or_else(|| path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default());
    f.resolve(Some(path), &name)
}

/// Parses and checks a study compiled into the program: `text` is the study file, `label` names
/// it in errors, and the files it names must be among `files`.
pub(crate) fn parse_embedded_study(
    text: &str,
    label: &Path,
    files: &'static [(&'static str, &'static str)],
) -> Result<StudySetup> {
    let f: StudyFile = super::parse_toml(text, Some(label))?;
    let name = f
        .name
        .clone()
        .unwrap_or_else(|| label.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default());
    f.resolve_in(Some(label), &name, StudyFiles::Embedded(files))
}

impl StudyFile {
    /// Checks the file (`file` names it in errors; relative paths are taken from its directory).
    pub(crate) fn resolve(&self, file: Option<&Path>, name: &str) -> Result<StudySetup> {
        let base = file.and_then(|p| p.parent()).map(Path::to_path_buf).unwrap_or_default();
        self.resolve_in(file, name, StudyFiles::Dir(&base))
    }

    /// Checks the file, reading the files it names from `files`.
    pub(crate) fn resolve_in(
        &self,
        file: Option<&Path>,
        name: &str,
        files: StudyFiles<'_>,
    ) -> Result<StudySetup> {
        let err = |field: String, msg: String| Error::input(file, field, msg);
        // a named file: (the path to read or to name, the embedded text)
        let locate = |field: String, what: &str, p: &str| -> Result<(PathBuf, Option<&'static str>)> {
            match files {
                StudyFiles::Dir(base) => {
                    let path = base.join(p);
                    if path.is_file() {
                        Ok((path, None))
                    } else {
                        Err(err(field, format!("the {what} file `{}` does not exist", path.display())))
                    }
                }
                StudyFiles::Embedded(list) => match list.iter().find(|(n, _)| *n == p) {
                    Some((n, text)) => Ok((PathBuf::from(n), Some(*text))),
                    None => Err(err(
                        field,
                        format!(
                            "`{p}` is not built in: a built-in study can name only {}",
                            list.iter().map(|(n, _)| format!("`{n}`")).collect::<Vec<_>>().join(", ")
                        ),
                    )),
                },
            }
        };
        let gimbal_params = match files {
            StudyFiles::Dir(base) => super::gimbal::load_gimbal(&self.gimbal, Some(base))?,
            StudyFiles::Embedded(_) if self.gimbal == "paper" => crate::model::GimbalParams::paper(),
            StudyFiles::Embedded(_) => {
                return Err(err(
                    "gimbal".into(),
                    "a built-in study uses the built-in gimbal \"paper\"".into(),
                ));
            }
        };
        if self.experiment.is_empty() {
            return Err(err("experiment".into(), "a study needs at least one [[experiment]]".into()));
        }
        if self.controller.is_empty() {
            return Err(err("controller".into(), "a study needs at least one [[controller]]".into()));
        }
        let mut experiments = Vec::new();
        for (i, e) in self.experiment.iter().enumerate() {
            let field = format!("experiment[{i}]");
            experiments.push(match (&e.builtin, &e.file) {
                (Some(b), None) => {
                    if !crate::sim::BUILTIN_EXPERIMENTS.contains(&b.as_str()) {
                        return Err(err(
                            format!("{field}.builtin"),
                            format!(
                                "`{b}` is not a built-in experiment ({})",
                                crate::sim::BUILTIN_EXPERIMENTS.join(", ")
                            ),
                        ));
                    }
                    ExperimentSource::Builtin(b.clone())
                }
                (None, Some(p)) => match locate(format!("{field}.file"), "scenario", p)? {
                    (path, None) => ExperimentSource::File(path),
                    (_, Some(_)) => {
                        return Err(err(
                            format!("{field}.file"),
                            "a built-in study runs built-in experiments only".into(),
                        ));
                    }
                },
                _ => {
                    return Err(err(
                        field,
                        "give exactly one of `builtin = \"NAME\"` or `file = \"PATH\"`".into(),
                    ));
                }
            });
        }
        let mut controllers: Vec<ControllerSetup> = Vec::new();
        for (i, c) in self.controller.iter().enumerate() {
            let field = format!("controller[{i}]");
            let kind = c.kind.ok_or_else(|| {
                err(
                    format!("{field}.kind"),
                    format!("give the controller's kind: one of {}", ControllerKind::names().join(", ")),
                )
            })?;
            let name = c.name.clone().unwrap_or_else(|| kind.name().to_string());
            if name.is_empty() || !name.chars().all(|ch| ch.is_ascii_alphanumeric() || ch == '-' || ch == '_')
            {
                return Err(err(
                    format!("{field}.name"),
                    format!("`{name}` must be non-empty letters, digits, `-` or `_` (it names files)"),
                ));
            }
            crate::limits::check_name(file, &format!("{field}.name"), &name)?;
            if controllers.iter().any(|x| x.name == name) {
                return Err(err(format!("{field}.name"), format!("two controllers are named `{name}`")));
            }
            let with = Against { at: &field, file, ..Against::plant(&gimbal_params) };
            c.check(&with)?;
            // A study's matched PI takes the gains of another of its controllers, by name, with
            // that controller's design and weights.
            if kind == ControllerKind::PiMatched {
                for (key, given) in [("design", c.design.is_some()), ("weights", c.weights.is_some())] {
                    if given {
                        return Err(err(
                            format!("{field}.{key}"),
                            format!(
                                "`{key}` does not apply to kind = \"pi-matched\" in a study: it is `to`'s"
                            ),
                        ));
                    }
                }
                if c.to.is_none() {
                    return Err(err(
                        format!("{field}.to"),
                        "name the design controller to match: to = \"NAME\"".into(),
                    ));
                }
            }
            let design = match &c.design {
                Some(p) => Some(locate(format!("{field}.design"), "design", &p.to_string_lossy())?),
                None => None,
            };
            // What needs no design file is built now, so that a bad value stops the study before
            // it starts (the paper's gains or PI gain on another gimbal).
            // (`pi-best` is tuned over the study's experiments when the study runs.)
            if design.is_none() && !matches!(kind, ControllerKind::PiMatched | ControllerKind::PiBest) {
                c.build(&name, &with)?;
            }
            controllers.push(ControllerSetup { name, spec: c.clone(), design });
        }
        for (i, c) in controllers.iter().enumerate() {
            if let Some(to) = &c.spec.to
                && !controllers.iter().any(|d| &d.name == to && d.kind().is_state_feedback())
            {
                return Err(err(
                    format!("controller[{i}].to"),
                    format!("`{to}` is not the name of a design controller of this study"),
                ));
            }
        }
        let gimbal = match files {
            StudyFiles::Dir(base) if self.gimbal != "paper" => base.join(&self.gimbal).display().to_string(),
            _ => "paper".to_string(),
        };
        let paper = match &self.paper {
            Some(p) => Some(p.resolve(file, &gimbal_params, &experiments, &controllers)?),
            None => None,
        };
        Ok(StudySetup {
            name: name.to_string(),
            file: file.map(Path::to_path_buf),
            gimbal,
            gimbal_params,
            experiments,
            controllers,
            paper,
        })
    }
}

impl PaperEntry {
    fn resolve(
        &self,
        file: Option<&Path>,
        gimbal: &crate::model::GimbalParams,
        experiments: &[ExperimentSource],
        controllers: &[ControllerSetup],
    ) -> Result<PaperSetup> {
        let err = |field: &str, msg: String| Error::input(file, format!("paper.{field}"), msg);
        if *gimbal != crate::model::GimbalParams::paper() {
            return Err(Error::input(
                file,
                "paper",
                format!("[paper] needs the paper's gimbal (gimbal = \"paper\"), not `{}`", gimbal.name),
            ));
        }
        let builtins: Vec<&str> = experiments
            .iter()
            .map(|e| match e {
                ExperimentSource::Builtin(n) => n.as_str(),
                ExperimentSource::File(_) => "",
            })
            .collect();
        let mut sorted = builtins.clone();
        sorted.sort_unstable();
        if sorted != ["paper-pitch", "paper-yaw"] {
            return Err(Error::input(
                file,
                "experiment",
                "a study with [paper] runs exactly the paper's experiments: builtin = \"paper-pitch\" and \"paper-yaw\"",
            ));
        }
        let pick =
            |field: &str, given: &Option<String>, default: &str, kind: ControllerKind| -> Result<String> {
                let name = given.clone().unwrap_or_else(|| default.to_string());
                match controllers.iter().find(|c| c.name == name) {
                    None => Err(err(field, format!("no controller of this study is named `{name}`"))),
                    Some(c) if c.kind() != kind => Err(err(
                        field,
                        format!(
                            "`{name}` is of kind `{}`; the paper's part `{field}` needs kind = \"{}\"",
                            c.kind().name(),
                            kind.name()
                        ),
                    )),
                    Some(_) => Ok(name),
                }
            };
        let pi = pick("pi", &self.pi, "pi", ControllerKind::Pi)?;
        let ftb = pick("ftb", &self.ftb, "ftb", ControllerKind::Design)?;
        let eq48 = pick("eq48", &self.eq48, "ftb-eq48", ControllerKind::PaperEq48)?;
        let matched = pick("matched", &self.matched, "pi-matched", ControllerKind::PiMatched)?;
        if let Some(c) = controllers.iter().find(|c| c.name == matched)
            && c.spec.to.as_ref() != Some(&ftb)
        {
            return Err(err(
                "matched",
                format!("`{matched}` must be matched to the FTB design `{ftb}`: to = \"{ftb}\""),
            ));
        }
        let no_coulomb = self.no_coulomb.clone().unwrap_or_else(|| vec![pi.clone(), eq48.clone()]);
        for (i, n) in no_coulomb.iter().enumerate() {
            if !controllers.iter().any(|c| &c.name == n) {
                return Err(err(
                    &format!("no_coulomb[{i}]"),
                    format!("no controller of this study is named `{n}`"),
                ));
            }
        }
        let tuned = match &self.tuned {
            None => None,
            Some(_) => Some(pick("tuned", &self.tuned, "", ControllerKind::Design)?),
        };
        let tuned_matched = match (&self.tuned_matched, &tuned) {
            (None, _) => None,
            (Some(_), None) => {
                return Err(err("tuned_matched", "needs `tuned`, the design it is matched to".into()));
            }
            (Some(_), Some(t)) => {
                let m = pick("tuned_matched", &self.tuned_matched, "", ControllerKind::PiMatched)?;
                if let Some(c) = controllers.iter().find(|c| c.name == m)
                    && c.spec.to.as_ref() != Some(t)
                {
                    return Err(err(
                        "tuned_matched",
                        format!("`{m}` must be matched to `{t}`: to = \"{t}\""),
                    ));
                }
                Some(m)
            }
        };
        Ok(PaperSetup { pi, ftb, eq48, matched, no_coulomb, tuned, tuned_matched })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const PAPER: &str = "gimbal = \"paper\"\n\
        [[experiment]]\nbuiltin = \"paper-pitch\"\n[[experiment]]\nbuiltin = \"paper-yaw\"\n\
        [[controller]]\nname = \"pi\"\nkind = \"pi\"\nkp = 18.0\n\
        [[controller]]\nname = \"ftb\"\nkind = \"design\"\ndesign = \"design-paper.toml\"\n\
        [[controller]]\nname = \"pi-matched\"\nkind = \"pi-matched\"\nto = \"ftb\"\n\
        [[controller]]\nname = \"ftb-eq48\"\nkind = \"paper-eq48\"\n";
    const FILES: &[(&str, &str)] = &[("design-paper.toml", "")];

    fn parse(text: &str) -> Result<StudySetup> {
        parse_embedded_study(text, Path::new("study.toml"), FILES)
    }

    fn refused(text: &str, field: &str, words: &str) {
        let e = parse(text).err().unwrap_or_else(|| panic!("accepted:\n{text}")).to_string();
        assert!(e.contains("study.toml") && e.contains(field) && e.contains(words), "{e}");
    }

    #[test]
    fn a_paper_section_names_the_parts_with_defaults() {
        let s = parse(&format!("{PAPER}[paper]\n")).unwrap();
        let p = s.paper.unwrap();
        assert_eq!(
            (p.pi.as_str(), p.ftb.as_str(), p.eq48.as_str(), p.matched.as_str()),
            ("pi", "ftb", "ftb-eq48", "pi-matched")
        );
        assert_eq!(p.no_coulomb, ["pi", "ftb-eq48"]);
        assert!(parse(PAPER).unwrap().paper.is_none());
        // another controller beside the paper's parts is fine
        let extra = format!(
            "{PAPER}[[controller]]\nname = \"pi-2\"\nkind = \"pi\"\nkp = 9.0\n[paper]\nno_coulomb = [\"pi-2\"]\n"
        );
        assert_eq!(parse(&extra).unwrap().paper.unwrap().no_coulomb, ["pi-2"]);
    }

    #[test]
    fn a_bad_paper_section_is_refused_naming_the_key() {
        refused(
            &format!("{PAPER}[paper]\npi = \"pid\"\n"),
            "paper.pi",
            "no controller of this study is named `pid`",
        );
        refused(&format!("{PAPER}[paper]\npi = \"ftb\"\n"), "paper.pi", "needs kind = \"pi\"");
        refused(&format!("{PAPER}[paper]\neq48 = \"ftb\"\n"), "paper.eq48", "paper-eq48");
        refused(
            &format!("{PAPER}[paper]\nno_coulomb = [\"pi\", \"nope\"]\n"),
            "paper.no_coulomb[1]",
            "`nope`",
        );
        refused(&format!("{PAPER}[paper]\nftb_tuned = \"x\"\n"), "ftb_tuned", "unknown field");
        let one_exp = PAPER.replace("[[experiment]]\nbuiltin = \"paper-yaw\"\n", "");
        refused(&format!("{one_exp}[paper]\n"), "experiment", "exactly the paper's experiments");
        let matched_to_eq48 = PAPER.replace("to = \"ftb\"", "to = \"ftb-eq48\"");
        refused(&format!("{matched_to_eq48}[paper]\n"), "paper.matched", "to = \"ftb\"");
    }

    #[test]
    fn a_built_in_study_names_only_built_in_files() {
        let other = PAPER.replace("design-paper.toml", "design-spec.toml");
        refused(&other, "controller[1].design", "`design-spec.toml` is not built in");
        refused(
            &PAPER.replace("gimbal = \"paper\"", "gimbal = \"gimbal-custom.toml\""),
            "gimbal",
            "built-in gimbal",
        );
        refused(
            &PAPER.replace("builtin = \"paper-yaw\"", "file = \"design-paper.toml\""),
            "experiment[1].file",
            "built-in experiments only",
        );
    }
}
