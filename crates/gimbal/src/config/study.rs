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
//! ```
//!
//! The study's gimbal is the plant of every experiment: a scenario file's own `gimbal` is replaced
//! by it (its friction switches are kept), and a design made for another gimbal is refused.

use super::{check, read_toml};
use crate::control::Scheduling;
use crate::error::{Error, Result};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// A number for both axes, or `[elevation, azimuth]`.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(untagged)]
pub enum PerAxis {
    /// The same value on both axes.
    Both(f64),
    /// `[elevation, azimuth]`.
    Each([f64; 2]),
}

impl PerAxis {
    /// `[elevation, azimuth]`.
    pub fn pair(self) -> [f64; 2] {
        match self {
            PerAxis::Both(v) => [v, v],
            PerAxis::Each(p) => p,
        }
    }
}

/// One `[[experiment]]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentEntry {
    /// A built-in experiment's name.
    pub builtin: Option<String>,
    /// A scenario file, relative to the study file.
    pub file: Option<String>,
}

/// One `[[controller]]` as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerEntry {
    /// Name in tables, figures and file names (default: the kind).
    pub name: Option<String>,
    /// `pi`, `pi-matched`, `design` or `paper-eq48`.
    pub kind: String,
    /// PI proportional gain(s), N m s/rad.
    pub kp: Option<PerAxis>,
    /// PI zero(s), rad/s.
    pub zero: Option<PerAxis>,
    /// `pi-matched`: the design controller to match.
    pub to: Option<String>,
    /// `design`: a design TOML or JSON, relative to the study file.
    pub design: Option<String>,
    /// Scheduling weights of a design.
    pub weights: Option<Scheduling>,
    /// Sampled-data controller at this rate, Hz.
    pub sample_rate_hz: Option<f64>,
}

/// The study file as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyFile {
    /// Name of the study.
    pub name: Option<String>,
    /// `paper` or a gimbal file.
    pub gimbal: String,
    /// The experiments.
    #[serde(default)]
    pub experiment: Vec<ExperimentEntry>,
    /// The controllers.
    #[serde(default)]
    pub controller: Vec<ControllerEntry>,
}

/// Where an experiment comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum ExperimentSource {
    /// A built-in experiment by name.
    Builtin(String),
    /// A scenario file (absolute or relative to the working directory).
    File(PathBuf),
}

/// What a controller is.
#[derive(Debug, Clone, PartialEq)]
pub enum ControllerSpec {
    /// PI with per-axis gains (elevation, azimuth), N m s/rad and rad/s.
    Pi {
        /// Proportional gains.
        kp: [f64; 2],
        /// Zeros.
        zero: [f64; 2],
    },
    /// A PI matched to the rate gains of the named design controller.
    PiMatched {
        /// The design controller's name.
        to: String,
    },
    /// A design file: TOML (synthesised) or JSON (loaded and re-verified).
    Design {
        /// The file.
        path: PathBuf,
        /// Weight rule (default: the design's own).
        weights: Option<Scheduling>,
    },
    /// The paper's published eq-48 gains (paper's gimbal only).
    PaperEq48 {
        /// Weight rule (default exact).
        weights: Scheduling,
    },
}

/// One controller of a study.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerSetup {
    /// Its name.
    pub name: String,
    /// What it is.
    pub spec: ControllerSpec,
    /// Sample rate, Hz, if sampled.
    pub sample_rate_hz: Option<f64>,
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
}

const KINDS: [&str; 4] = ["pi", "pi-matched", "design", "paper-eq48"];

/// Reads and checks a study file.
pub fn load_study(path: &Path) -> Result<StudySetup> {
    let f: StudyFile = read_toml(path)?;
    let name = f
        .name
        .clone()
        .unwrap_or_else(|| path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default());
    f.resolve(Some(path), &name)
}

impl StudyFile {
    /// Checks the file (`file` names it in errors; relative paths are taken from its directory).
    pub fn resolve(&self, file: Option<&Path>, name: &str) -> Result<StudySetup> {
        let base = file.and_then(|p| p.parent()).map(Path::to_path_buf).unwrap_or_default();
        let err = |field: String, msg: String| Error::input(file, field, msg);
        let gimbal_params = super::gimbal::load_gimbal(&self.gimbal, Some(&base))?;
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
                (None, Some(p)) => {
                    let path = base.join(p);
                    if !path.is_file() {
                        return Err(err(
                            format!("{field}.file"),
                            format!("the scenario file `{}` does not exist", path.display()),
                        ));
                    }
                    ExperimentSource::File(path)
                }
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
            let name = c.name.clone().unwrap_or_else(|| c.kind.clone());
            if name.is_empty() || !name.chars().all(|ch| ch.is_ascii_alphanumeric() || ch == '-' || ch == '_')
            {
                return Err(err(
                    format!("{field}.name"),
                    format!("`{name}` must be non-empty letters, digits, `-` or `_` (it names files)"),
                ));
            }
            if controllers.iter().any(|x| x.name == name) {
                return Err(err(format!("{field}.name"), format!("two controllers are named `{name}`")));
            }
            let unused = |key: &str, present: bool| -> Result<()> {
                if present {
                    Err(err(
                        format!("{field}.{key}"),
                        format!("`{key}` does not apply to kind = \"{}\"", c.kind),
                    ))
                } else {
                    Ok(())
                }
            };
            let spec = match c.kind.as_str() {
                "pi" => {
                    unused("to", c.to.is_some())?;
                    unused("design", c.design.is_some())?;
                    unused("weights", c.weights.is_some())?;
                    let kp = c
                        .kp
                        .ok_or_else(|| {
                            err(
                                format!("{field}.kp"),
                                "a PI needs its proportional gain kp, N m s/rad (one number or [elevation, azimuth]): \
                                 the paper's 18 fits only the paper's gimbal"
                                    .into(),
                            )
                        })?
                        .pair();
                    let zero = c.zero.map(PerAxis::pair).unwrap_or([crate::control::PAPER_ZERO; 2]);
                    for (j, axis) in ["elevation", "azimuth"].iter().enumerate() {
                        check::positive(file, &format!("{field}.kp ({axis})"), kp[j])?;
                        check::non_negative(file, &format!("{field}.zero ({axis})"), zero[j])?;
                    }
                    ControllerSpec::Pi { kp, zero }
                }
                "pi-matched" => {
                    unused("kp", c.kp.is_some())?;
                    unused("design", c.design.is_some())?;
                    let to = c.to.clone().ok_or_else(|| {
                        err(
                            format!("{field}.to"),
                            "name the design controller to match: to = \"NAME\"".into(),
                        )
                    })?;
                    ControllerSpec::PiMatched { to }
                }
                "design" => {
                    unused("kp", c.kp.is_some())?;
                    unused("zero", c.zero.is_some())?;
                    unused("to", c.to.is_some())?;
                    let p = c.design.as_ref().ok_or_else(|| {
                        err(
                            format!("{field}.design"),
                            "give the design file: design = \"FILE.toml|FILE.json\"".into(),
                        )
                    })?;
                    let path = base.join(p);
                    if !path.is_file() {
                        return Err(err(
                            format!("{field}.design"),
                            format!("the design file `{}` does not exist", path.display()),
                        ));
                    }
                    ControllerSpec::Design { path, weights: c.weights }
                }
                "paper-eq48" => {
                    unused("kp", c.kp.is_some())?;
                    unused("zero", c.zero.is_some())?;
                    unused("to", c.to.is_some())?;
                    unused("design", c.design.is_some())?;
                    if gimbal_params != crate::model::GimbalParams::paper() {
                        return Err(err(
                            format!("{field}.kind"),
                            format!(
                                "the paper's eq-48 gains are for the paper's gimbal; this study's gimbal is `{}`",
                                gimbal_params.name
                            ),
                        ));
                    }
                    ControllerSpec::PaperEq48 { weights: c.weights.unwrap_or_default() }
                }
                other => {
                    let hint = super::closest(other, &KINDS)
                        .map(|k| format!("; did you mean `{k}`?"))
                        .unwrap_or_default();
                    return Err(err(
                        format!("{field}.kind"),
                        format!("unknown controller kind `{other}`: one of {}{hint}", KINDS.join(", ")),
                    ));
                }
            };
            if let Some(r) = c.sample_rate_hz {
                check::positive(file, &format!("{field}.sample_rate_hz"), r)?;
            }
            controllers.push(ControllerSetup { name, spec, sample_rate_hz: c.sample_rate_hz });
        }
        for (i, c) in controllers.iter().enumerate() {
            if let ControllerSpec::PiMatched { to } = &c.spec
                && !controllers.iter().any(|d| {
                    &d.name == to
                        && matches!(d.spec, ControllerSpec::Design { .. } | ControllerSpec::PaperEq48 { .. })
                })
            {
                return Err(err(
                    format!("controller[{i}].to"),
                    format!("`{to}` is not the name of a design controller of this study"),
                ));
            }
        }
        let gimbal = if self.gimbal == "paper" {
            "paper".to_string()
        } else {
            base.join(&self.gimbal).display().to_string()
        };
        Ok(StudySetup {
            name: name.to_string(),
            file: file.map(Path::to_path_buf),
            gimbal,
            gimbal_params,
            experiments,
            controllers,
        })
    }
}
