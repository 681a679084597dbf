//! One controller specification: every kind of controller, its parameters and its sampling, as a
//! file (a scenario's `[controller]`, a study's `[[controller]]`) or the command line states it,
//! with one [`ControllerSpec::build`] against a plant and a design.
//!
//! Each kind is defined once, in [`KINDS`]: its name, what it is (the text of `--help`), the keys
//! it takes and where its design comes from. `gimbal simulate`, `study`, `reproduce`, `export` and
//! the designer all build their controllers here; the command line's value lists are
//! [`ControllerKind::ALL`]. One plant rule for all of them ([`check_plant`]): a design runs only on
//! the gimbal it was made for (parameters *and* name), unless the caller allows a mismatch; the
//! paper's eq-48 gains only on the paper's gimbal. One set of defaults: a PI's `kp` defaults to the
//! paper's 18 N m s/rad on the paper's gimbal only, its `zero` to the paper's 25 rad/s.
//!
//! ```
//! use gimbal::control::{Against, ControllerKind, ControllerSpec};
//! use gimbal::GimbalParams;
//! let spec = ControllerSpec { kind: Some(ControllerKind::Pi), ..ControllerSpec::default() };
//! let plant = GimbalParams::paper();
//! let pi = spec.build("pi", &Against::plant(&plant))?;
//! assert_eq!(pi.pi_gains(), Some(([18.0; 2], [25.0; 2])));
//! // the same PI on another gimbal needs its gain: 18 fits only the paper's
//! let other = GimbalParams { name: "small".into(), ..GimbalParams::paper() };
//! assert!(spec.build("pi", &Against::plant(&other)).is_err());
//! # Ok::<(), gimbal::Error>(())
//! ```
//!
//! Errors name the spec's own keys (`kp`, `design`, `kind`, ...) after the caller's prefix
//! ([`Against::at`]: `controller[2]` in a study, `controller` in a scenario, nothing for the command
//! line, which turns a key into its flag).

use super::compensation::{Compensated, Compensation, CompensationSpec};
use super::{Controller, Pi, Sampling, ScheduledStateFeedback, Scheduling};
use crate::error::{Error, Result};
use crate::model::GimbalParams;
use crate::synthesis::FtbDesign;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Which controller: see [`KINDS`] for each one's definition.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ControllerKind {
    /// The paper's PI, eq 55, or a PI with the given gains.
    Pi,
    /// A PI matched to a state feedback's rate gains (`Pi::matched`).
    PiMatched,
    /// The best PI for the loop as it runs, tuned by a study over its experiments
    /// ([`crate::tune::tune_pi`]).
    PiBest,
    /// The gain-scheduled state feedback of a design (the paper's eq 48 without one).
    Ftb,
    /// The gain-scheduled state feedback of a design file (a study's name for `ftb` with a design).
    Design,
    /// The paper's published gains, eq 48 (the paper's gimbal only).
    PaperEq48,
}

/// Where a kind's design comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DesignUse {
    /// No design (a PI with its own gains).
    None,
    /// A design file, or else the paper's eq 48 on the paper's gimbal.
    Optional,
    /// A design file, required.
    Required,
    /// Always the paper's eq 48.
    Eq48,
}

/// The keys of a [`ControllerSpec`] beside `name`, `kind` and `sample_rate_hz`, which every kind
/// takes.
pub const KEYS: [&str; 6] = ["kp", "zero", "to", "design", "weights", "compensation"];

/// One kind, defined once.
#[derive(Debug, Clone, Copy)]
pub struct KindDef {
    /// The kind.
    pub kind: ControllerKind,
    /// As written in files and on the command line.
    pub name: &'static str,
    /// What it is, for `--help` and reports.
    pub about: &'static str,
    /// Which of [`KEYS`] it takes.
    pub keys: &'static [&'static str],
    /// Where its design comes from.
    pub design: DesignUse,
    /// Whether it runs a design's state feedback (whose runs are measured against the design's
    /// certificate); otherwise a PI.
    pub state_feedback: bool,
}

/// Every kind: its name, what it is, its keys and its design.
pub const KINDS: [KindDef; 6] = [
    KindDef {
        kind: ControllerKind::Pi,
        name: "pi",
        about: "PI kp (s + zero) / s per axis (the paper's eq 55: kp = 18, zero = 25)",
        keys: &["kp", "zero", "compensation"],
        design: DesignUse::None,
        state_feedback: false,
    },
    KindDef {
        kind: ControllerKind::PiMatched,
        name: "pi-matched",
        about: "a PI matched to the FTB design's rate gains",
        keys: &["to", "design", "weights", "compensation"],
        design: DesignUse::Optional,
        state_feedback: false,
    },
    KindDef {
        kind: ControllerKind::PiBest,
        name: "pi-best",
        about: "the best PI per axis for the study's experiments under PM >= 45 deg, GM >= 6 dB with the \
                computation delay, and 2 N m (tuned by simulation; default 1 kHz, one sample of delay)",
        keys: &["compensation"],
        design: DesignUse::None,
        state_feedback: false,
    },
    KindDef {
        kind: ControllerKind::Ftb,
        name: "ftb",
        about: "the gain-scheduled FTB state feedback of a design (default: the paper's eq-48 gains)",
        keys: &["design", "weights", "compensation"],
        design: DesignUse::Optional,
        state_feedback: true,
    },
    KindDef {
        kind: ControllerKind::Design,
        name: "design",
        about: "the gain-scheduled state feedback of a design file (TOML, synthesised; or JSON)",
        keys: &["design", "weights", "compensation"],
        design: DesignUse::Required,
        state_feedback: true,
    },
    KindDef {
        kind: ControllerKind::PaperEq48,
        name: "paper-eq48",
        about: "the paper's published gains, eq 48 (the paper's gimbal only)",
        keys: &["weights", "compensation"],
        design: DesignUse::Eq48,
        state_feedback: true,
    },
];

impl ControllerKind {
    /// Every kind, in [`KINDS`] order.
    pub const ALL: [ControllerKind; 6] = {
        let mut all = [ControllerKind::Pi; 6];
        let mut i = 0;
        while i < KINDS.len() {
            all[i] = KINDS[i].kind;
            i += 1;
        }
        all
    };

    /// Its definition.
    pub(crate) fn def(self) -> &'static KindDef {
        KINDS.iter().find(|d| d.kind == self).expect("every kind is in KINDS")
    }

    /// The name as written: `pi`, `pi-matched`, `ftb`, `design`, `paper-eq48`.
    pub fn name(self) -> &'static str {
        self.def().name
    }

    /// Every kind's name, in [`KINDS`] order.
    pub(crate) fn names() -> [&'static str; KINDS.len()] {
        KINDS.map(|d| d.name)
    }

    /// Whether it runs the design's state feedback (measured against its certificate).
    pub(crate) fn is_state_feedback(self) -> bool {
        self.def().state_feedback
    }

    /// Parses a name; the error lists the kinds and the closest one.
    pub fn parse(s: &str) -> std::result::Result<Self, String> {
        match KINDS.iter().find(|d| d.name == s) {
            Some(d) => Ok(d.kind),
            None => {
                let names = Self::names();
                let hint = crate::check::closest(s, &names)
                    .map(|k| format!("; did you mean `{k}`?"))
                    .unwrap_or_default();
                Err(format!("unknown controller kind `{s}`: one of {}{hint}", names.join(", ")))
            }
        }
    }
}

impl Serialize for ControllerKind {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for ControllerKind {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        ControllerKind::parse(&s).map_err(serde::de::Error::custom)
    }
}

/// A number for both axes, or `[elevation, azimuth]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PerAxis {
    /// The same value on both axes.
    Both(f64),
    /// `[elevation, azimuth]`.
    Each([f64; 2]),
}

impl PerAxis {
    /// `[elevation, azimuth]`.
    pub(crate) fn pair(self) -> [f64; 2] {
        match self {
            PerAxis::Both(v) => [v, v],
            PerAxis::Each(p) => p,
        }
    }
}

/// One controller, as written: a scenario's `[controller]`, a study's `[[controller]]`, or the
/// command line's flags. Every key is optional here; `ControllerSpec::check` says which a kind
/// needs and which it does not take.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    /// Name in tables, figures and file names (a study's; default: the kind).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Which controller.
    pub kind: Option<ControllerKind>,
    /// PI proportional gain(s), N m s/rad.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kp: Option<PerAxis>,
    /// PI zero(s), rad/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub zero: Option<PerAxis>,
    /// `pi-matched` in a study: the state-feedback controller whose rate gains it takes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub to: Option<String>,
    /// A design file (JSON, or a design TOML in a study), relative to the file that names it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub design: Option<PathBuf>,
    /// Scheduling weights of a state feedback (default: the design's own).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub weights: Option<Scheduling>,
    /// Sampled-data controller with zero-order hold at this rate, Hz; absent = continuous time
    /// (`pi-best`: 1000).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sample_rate_hz: Option<f64>,
    /// Whole samples of computation delay of a sampled controller (the torque computed at sample
    /// `k` applied from `k + d`); absent = 0 (`pi-best`: 1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub computation_delay_samples: Option<u32>,
    /// Friction and base-motion feed-forward added to the law at each sample
    /// ([`super::compensation`]); absent = none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub compensation: Option<CompensationSpec>,
}

/// Whether a design may run on a plant it was not made for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlantPolicy<'a> {
    /// Refused; the text (may be empty) tells the user how to allow it.
    Refuse(&'a str),
    /// Allowed (a robustness study on a perturbed plant); the build records it.
    Allow,
}

/// What a controller is built against.
#[derive(Debug, Clone, Copy)]
pub struct Against<'a> {
    /// The plant it will run on.
    pub plant: &'a GimbalParams,
    /// The design of its `design` key, loaded by the caller, with the words that name it
    /// (a file's path); `None` where the kind takes none or none was given.
    pub design: Option<(&'a FtbDesign, &'a str)>,
    /// A `pi-matched` of a study: the state feedback it is matched to, already built.
    pub matched_to: Option<&'a ScheduledStateFeedback>,
    /// A design made for another gimbal: refused or allowed.
    pub mismatch: PlantPolicy<'a>,
    /// The prefix of the keys errors name (`controller[1]`, `controller`, or empty).
    pub at: &'a str,
    /// The file errors name.
    pub file: Option<&'a Path>,
}

impl<'a> Against<'a> {
    /// Against `plant` alone: no design, mismatches refused, errors naming the bare keys.
    pub fn plant(plant: &'a GimbalParams) -> Self {
        Against {
            plant,
            design: None,
            matched_to: None,
            mismatch: PlantPolicy::Refuse(""),
            at: "",
            file: None,
        }
    }

    /// The key `key` under the prefix.
    pub(crate) fn field(&self, key: &str) -> String {
        if self.at.is_empty() { key.to_string() } else { format!("{}.{key}", self.at) }
    }

    fn error(&self, key: &str, why: impl Into<String>) -> Error {
        Error::input(self.file, self.field(key), why)
    }
}

/// The law of a built controller.
#[derive(Debug, Clone)]
pub enum Law {
    /// A decoupled PI.
    Pi(Pi),
    /// A gain-scheduled state feedback.
    StateFeedback(Box<ScheduledStateFeedback>),
}

/// A controller, built from its spec.
#[derive(Debug, Clone)]
pub struct BuiltController {
    /// Its kind.
    pub kind: ControllerKind,
    /// The law.
    pub law: Law,
    /// The design it comes from (a matched PI's too), with the certificate a state feedback's runs
    /// are measured against.
    pub design: Option<FtbDesign>,
    /// The design's gimbal, when it is not the plant (only under [`PlantPolicy::Allow`]).
    pub plant_mismatch: Option<String>,
    /// What it is, in words (kind, gains, source).
    pub description: String,
    /// The law with its compensation, when the spec has one: what the simulator runs.
    pub compensated: Option<Compensated>,
}

impl BuiltController {
    /// The controller the simulator runs.
    pub fn controller(&self) -> &dyn Controller {
        if let Some(c) = &self.compensated {
            return c;
        }
        self.feedback()
    }

    /// The feedback law alone (without any compensation): what the margins are of.
    pub(crate) fn feedback(&self) -> &dyn Controller {
        match &self.law {
            Law::Pi(p) => p,
            Law::StateFeedback(k) => k.as_ref(),
        }
    }

    /// The same, boxed.
    pub(crate) fn boxed(&self) -> Box<dyn Controller> {
        match &self.compensated {
            Some(c) => Box::new(c.clone()),
            None => self.law_boxed(),
        }
    }

    /// The law alone, boxed.
    fn law_boxed(&self) -> Box<dyn Controller> {
        match &self.law {
            Law::Pi(p) => Box::new(p.clone()),
            Law::StateFeedback(k) => Box::new(k.as_ref().clone()),
        }
    }

    /// The state feedback and the design whose certificate its runs are measured against; `None`
    /// for a PI.
    pub(crate) fn state_feedback(&self) -> Option<(&ScheduledStateFeedback, &FtbDesign)> {
        match (&self.law, &self.design) {
            (Law::StateFeedback(k), Some(d)) => Some((k.as_ref(), d)),
            _ => None,
        }
    }

    /// A PI's gains (kp, zero), elevation and azimuth, N m s/rad and rad/s.
    pub fn pi_gains(&self) -> Option<([f64; 2], [f64; 2])> {
        match &self.law {
            Law::Pi(p) => Some((p.kp(), p.zero())),
            Law::StateFeedback(_) => None,
        }
    }
}

/// The one plant rule: a design runs only on the gimbal it was made for, compared by parameters
/// and name; `label` names the design. Returns the design's gimbal when a mismatch is allowed.
pub(crate) fn check_plant(design: &FtbDesign, label: &str, with: &Against<'_>) -> Result<Option<String>> {
    let made_for = &design.model.params;
    if made_for == with.plant {
        return Ok(None);
    }
    match with.mismatch {
        PlantPolicy::Allow => Ok(Some(made_for.identity())),
        PlantPolicy::Refuse(how) => Err(with.error(
            "design",
            format!(
                "{label} was made for the gimbal {}, but this run's plant is the gimbal {} ({}): a design is \
                 certified for its own plant only{}",
                made_for.identity(),
                with.plant.identity(),
                match made_for.differences(with.plant) {
                    d if d.is_empty() => "the same parameters under another name".to_string(),
                    d => format!("they differ in {}", d.join(", ")),
                },
                if how.is_empty() { String::new() } else { format!(" ({how})") }
            ),
        )),
    }
}

impl ControllerSpec {
    /// A spec of this kind and nothing else.
    pub fn of(kind: ControllerKind) -> Self {
        ControllerSpec { kind: Some(kind), ..ControllerSpec::default() }
    }

    /// `self`, with every key that `over` gives replaced by it (the command line over a file).
    pub(crate) fn overridden_by(&self, over: &ControllerSpec) -> ControllerSpec {
        ControllerSpec {
            name: over.name.clone().or_else(|| self.name.clone()),
            kind: over.kind.or(self.kind),
            kp: over.kp.or(self.kp),
            zero: over.zero.or(self.zero),
            to: over.to.clone().or_else(|| self.to.clone()),
            design: over.design.clone().or_else(|| self.design.clone()),
            weights: over.weights.or(self.weights),
            sample_rate_hz: over.sample_rate_hz.or(self.sample_rate_hz),
            computation_delay_samples: over.computation_delay_samples.or(self.computation_delay_samples),
            compensation: over.compensation.or(self.compensation),
        }
    }

    /// The same controller file read as another kind (the command line's `--controller` over a
    /// file's `kind`): the keys of the file's kind that `kind` does not take are left out, since
    /// they describe the file's controller, not this one.
    pub fn as_kind(&self, kind: ControllerKind) -> ControllerSpec {
        let mut s = ControllerSpec { kind: Some(kind), ..self.clone() };
        if self.kind.is_none() || self.kind == Some(kind) {
            return s;
        }
        let takes = |k: &str| kind.def().keys.contains(&k);
        if !takes("kp") {
            s.kp = None;
        }
        if !takes("zero") {
            s.zero = None;
        }
        if !takes("to") {
            s.to = None;
        }
        if !takes("design") {
            s.design = None;
        }
        if !takes("weights") {
            s.weights = None;
        }
        if !takes("compensation") {
            s.compensation = None;
        }
        s
    }

    /// The keys of [`KEYS`] this spec gives.
    pub(crate) fn given(&self) -> [(&'static str, bool); 6] {
        [
            ("kp", self.kp.is_some()),
            ("zero", self.zero.is_some()),
            ("to", self.to.is_some()),
            ("design", self.design.is_some()),
            ("weights", self.weights.is_some()),
            ("compensation", self.compensation.is_some()),
        ]
    }

    /// The compensation it asks for on the plant of `with` (checked; see
    /// [`Compensation::resolve`]): only a sampled controller carries one.
    pub(crate) fn compensation(&self, with: &Against<'_>) -> Result<Option<Compensation>> {
        let Some(spec) = &self.compensation else { return Ok(None) };
        let field = with.field("compensation");
        let c = Compensation::resolve(spec, with.plant, &field, with.file)?;
        let sampling = self.sampling(with)?;
        if sampling == Sampling::Continuous {
            return Err(with.error(
                "compensation",
                "the feed-forward runs with the controller's samples: give sample_rate_hz (a continuous-time \
                 controller cannot carry it)",
            ));
        }
        if let (Some(o), Sampling::Sampled { rate_hz }) = (&c.observer, sampling)
            && o.bandwidth_rad_s > 0.5 * rate_hz
        {
            return Err(with.error(
                "compensation.observer_bandwidth_rad_s",
                format!(
                    "must be at most half the sample rate in rad/s ({} rad/s at {} Hz), got {}: the observer's \
                     forward-Euler filter pole 1 - w_q Ts must stay in [0.5, 1)",
                    crate::format::num(0.5 * rate_hz),
                    crate::format::num(rate_hz),
                    crate::format::num(o.bandwidth_rad_s)
                ),
            ));
        }
        Ok(Some(c))
    }

    /// The sampling it asks for: a rate within [`crate::limits::SAMPLE_RATE_HZ`], or continuous
    /// (`pi-best` runs sampled, at 1 kHz unless given).
    pub(crate) fn sampling(&self, with: &Against<'_>) -> Result<Sampling> {
        let default = (self.kind == Some(ControllerKind::PiBest))
            .then_some(crate::synthesis::loop_spec::DEFAULT_SAMPLE_RATE_HZ);
        Ok(match self.sample_rate_hz.or(default) {
            None => Sampling::Continuous,
            Some(r) => {
                let (lo, hi) = crate::limits::SAMPLE_RATE_HZ;
                Sampling::Sampled {
                    rate_hz: crate::check::in_range(with.file, &with.field("sample_rate_hz"), r, lo, hi)?,
                }
            }
        })
    }

    /// The computation delay it asks for, samples (checked: at most
    /// [`crate::limits::MAX_DELAY_SAMPLES`], and only for a sampled controller).
    pub(crate) fn delay_samples(&self, with: &Against<'_>) -> Result<u32> {
        let default = if self.kind == Some(ControllerKind::PiBest) {
            crate::synthesis::loop_spec::DEFAULT_DELAY_SAMPLES
        } else {
            0
        };
        let d = self.computation_delay_samples.unwrap_or(default);
        let key = "computation_delay_samples";
        if d > crate::limits::MAX_DELAY_SAMPLES {
            return Err(
                with.error(key, format!("must be at most {}, got {d}", crate::limits::MAX_DELAY_SAMPLES))
            );
        }
        if d > 0 && self.sampling(with)? == Sampling::Continuous {
            return Err(
                with.error(key, "a computation delay needs a sampled controller: give sample_rate_hz")
            );
        }
        Ok(d)
    }

    /// The loop `pi-best` is tuned for: its sampling and delay, the default margins and torque.
    pub(crate) fn loop_spec(&self, with: &Against<'_>) -> Result<crate::synthesis::loop_spec::LoopSpec> {
        let mut spec = crate::synthesis::loop_spec::LoopSpec::default();
        if let Sampling::Sampled { rate_hz } = self.sampling(with)? {
            spec.sample_rate_hz = rate_hz;
        }
        spec.computation_delay_samples = self.delay_samples(with)?;
        Ok(spec)
    }

    /// Checks the values and that every key given applies to the kind (no key is silently
    /// ignored). Without a kind only the values are checked.
    pub(crate) fn check(&self, with: &Against<'_>) -> Result<()> {
        self.sampling(with)?;
        self.delay_samples(with)?;
        self.compensation(with)?;
        for (j, axis) in ["elevation", "azimuth"].iter().enumerate() {
            if let Some(kp) = self.kp {
                crate::check::positive(with.file, &format!("{} ({axis})", with.field("kp")), kp.pair()[j])?;
            }
            if let Some(z) = self.zero {
                crate::check::non_negative(
                    with.file,
                    &format!("{} ({axis})", with.field("zero")),
                    z.pair()[j],
                )?;
            }
        }
        let Some(kind) = self.kind else { return Ok(()) };
        let def = kind.def();
        for (key, present) in self.given() {
            if present && !def.keys.contains(&key) {
                return Err(with.error(key, format!("`{key}` does not apply to kind = \"{}\"", def.name)));
            }
        }
        if def.design == DesignUse::Required && self.design.is_none() {
            return Err(with.error("design", "give the design file: design = \"FILE.toml|FILE.json\""));
        }
        Ok(())
    }

    /// Builds the controller named `name` against a plant and a design ([`Against`]): checks the
    /// spec (`ControllerSpec::check`), the plant rule (`check_plant`) and the defaults.
    ///
    /// # Errors
    /// [`Error::Input`] for a bad value, a key the kind does not take, a missing kind or design, a
    /// design on another gimbal, the paper's gains or the paper's PI gain on another gimbal.
    pub fn build(&self, name: &str, with: &Against<'_>) -> Result<BuiltController> {
        let mut built = self.build_law(name, with)?;
        if let Some(c) = self.compensation(with)? {
            built.description = format!("{}, with {}", built.description, c.describe());
            built.compensated = Some(Compensated::new(std::sync::Arc::from(built.law_boxed()), c));
        }
        Ok(built)
    }

    /// [`ControllerSpec::build`] without the compensation.
    fn build_law(&self, name: &str, with: &Against<'_>) -> Result<BuiltController> {
        self.check(with)?;
        let kind = self.kind.ok_or_else(|| {
            with.error(
                "kind",
                format!("no controller kind given: one of {}", ControllerKind::names().join(", ")),
            )
        })?;
        let paper = GimbalParams::paper();
        if kind == ControllerKind::PiBest {
            return Err(with.error(
                "kind",
                "`pi-best` is tuned over a study's experiments: use it in a study (`gimbal study`, `gimbal reproduce`)",
            ));
        }
        if kind == ControllerKind::Pi {
            let kp = match self.kp {
                Some(kp) => kp.pair(),
                None if *with.plant == paper => [super::PAPER_KP; 2],
                None => {
                    return Err(with.error(
                        "kp",
                        "a PI needs its proportional gain kp, N m s/rad (one number or [elevation, azimuth]): \
                         the paper's 18 fits only the paper's gimbal",
                    ));
                }
            };
            let zero = self.zero.map(PerAxis::pair).unwrap_or([super::PAPER_ZERO; 2]);
            let pi = Pi::new(name, kp, zero)?;
            let description = format!(
                "PI kp (s + z) / s: kp = {} / {} N m s/rad, z = {} / {} rad/s (elevation / azimuth)",
                crate::format::num(kp[0]),
                crate::format::num(kp[1]),
                crate::format::num(zero[0]),
                crate::format::num(zero[1])
            );
            return Ok(BuiltController {
                kind,
                law: Law::Pi(pi),
                design: None,
                plant_mismatch: None,
                description,
                compensated: None,
            });
        }
        // The state feedback: of the design given, or the paper's eq 48 on the paper's gimbal.
        let (design, label, plant_mismatch) = match (kind.def().design, with.design) {
            (DesignUse::Eq48, _) | (DesignUse::Optional, None) => {
                if *with.plant != paper {
                    let (key, why) = if kind == ControllerKind::PaperEq48 {
                        (
                            "kind",
                            format!(
                                "the paper's eq-48 gains are for the paper's gimbal; this plant is the gimbal `{}`",
                                with.plant.name
                            ),
                        )
                    } else {
                        (
                            "design",
                            format!(
                                "kind `{}` without a design uses the paper's eq-48 gains, made for the paper's gimbal \
                             (Table 1), not for the gimbal {}: design one for it (a design file with its \
                             `gimbal`) and give it as its design",
                                kind.name(),
                                with.plant.identity()
                            ),
                        )
                    };
                    return Err(with.error(key, why));
                }
                (FtbDesign::paper_eq48(), "paper eq 48", None)
            }
            (_, Some((d, label))) => (d.clone(), label, check_plant(d, label, with)?),
            (DesignUse::Required, None) | (DesignUse::None, _) => {
                return Err(with.error("design", "give the design file: design = \"FILE.toml|FILE.json\""));
            }
        };
        if kind == ControllerKind::PiMatched {
            let own;
            let k = match with.matched_to {
                Some(k) => k,
                None => {
                    own = self.state_feedback(name, &design)?;
                    &own
                }
            };
            let m = Pi::matched_to(k)?;
            let pi = Pi::new(name, m.kp(), m.zero())?;
            let description = format!(
                "PI matched to `{}`'s rate gains: kp = {} / {} N m s/rad, z = {} / {} rad/s",
                self.to.as_deref().unwrap_or(label),
                crate::format::num(pi.kp()[0]),
                crate::format::num(pi.kp()[1]),
                crate::format::num(pi.zero()[0]),
                crate::format::num(pi.zero()[1])
            );
            return Ok(BuiltController {
                kind,
                law: Law::Pi(pi),
                design: Some(design),
                plant_mismatch,
                description,
                compensated: None,
            });
        }
        let k = self.state_feedback(name, &design)?;
        let description = match kind {
            ControllerKind::PaperEq48 => {
                format!("the paper's published gains, eq 48 ({:?} weights)", k.rule())
            }
            _ => format!(
                "gain-scheduled state feedback from {label} ({} vertices, {:?} weights)",
                k.gains().len(),
                k.rule()
            ),
        };
        Ok(BuiltController {
            kind,
            law: Law::StateFeedback(Box::new(k)),
            design: Some(design),
            plant_mismatch,
            description,
            compensated: None,
        })
    }

    /// The design's state feedback under this spec's weights (default: the design's own).
    fn state_feedback(&self, name: &str, design: &FtbDesign) -> Result<ScheduledStateFeedback> {
        let k = ScheduledStateFeedback::from_design(name, design)?;
        match self.weights {
            Some(rule) => k.with_rule(rule),
            None => Ok(k),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_is_defined_once_and_parses_back() {
        for k in ControllerKind::ALL {
            assert_eq!(ControllerKind::parse(k.name()), Ok(k));
            assert_eq!(KINDS.iter().filter(|d| d.kind == k).count(), 1);
        }
        let e = ControllerKind::parse("pid").unwrap_err();
        assert!(e.contains("unknown controller kind `pid`") && e.contains("did you mean `pi`?"), "{e}");
    }

    #[test]
    fn keys_a_kind_does_not_take_are_refused() {
        let plant = GimbalParams::paper();
        let with = Against { at: "controller[1]", ..Against::plant(&plant) };
        let spec = ControllerSpec { kp: Some(PerAxis::Both(2.0)), ..ControllerSpec::of(ControllerKind::Ftb) };
        let e = spec.build("x", &with).unwrap_err().to_string();
        assert!(e.contains("controller[1].kp") && e.contains("does not apply to kind = \"ftb\""), "{e}");
    }

    #[test]
    fn eq48_and_the_paper_pi_only_on_the_paper_gimbal() {
        let plant = GimbalParams::paper();
        let eq48 = ControllerSpec::of(ControllerKind::PaperEq48).build("e", &Against::plant(&plant)).unwrap();
        let (k, d) = eq48.state_feedback().unwrap();
        assert_eq!(k.gains(), FtbDesign::paper_eq48().gains.as_slice());
        assert_eq!(d.c2, FtbDesign::paper_eq48().c2);
        let other = GimbalParams { name: "other".into(), ..GimbalParams::paper() };
        for kind in
            [ControllerKind::PaperEq48, ControllerKind::Ftb, ControllerKind::PiMatched, ControllerKind::Pi]
        {
            assert!(ControllerSpec::of(kind).build("x", &Against::plant(&other)).is_err(), "{kind:?}");
        }
        // a design made for the paper's gimbal, on a gimbal of the same parameters but another name
        let d = FtbDesign::paper_eq48();
        let with = Against { design: Some((&d, "d.json")), ..Against::plant(&other) };
        let e = ControllerSpec::of(ControllerKind::Ftb).build("x", &with).unwrap_err().to_string();
        assert!(e.contains("d.json was made for the gimbal paper"), "{e}");
        let allowed = Against { mismatch: PlantPolicy::Allow, ..with };
        let b = ControllerSpec::of(ControllerKind::Ftb).build("x", &allowed).unwrap();
        assert!(b.plant_mismatch.unwrap().starts_with("paper (sha256:"));
    }
}
