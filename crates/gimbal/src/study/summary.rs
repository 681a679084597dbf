//! The study's `summary.json` as one type, [`StudySummary`].
//!
//! Layout (SI units; errors in rad/s, IAE in rad, ISE in rad^2/s):
//!
//! ```text
//! format, gimbal_version, study, study_file
//! gimbal:      { name, source, params }
//! experiments: [ { name, source, duration, dt, commanded, plant, base_frequencies_hz } ]
//! controllers: [ { name, kind, description, sample_rate_hz } ]
//! runs:        { EXPERIMENT: { CONTROLLER: { pitch, yaw: {iae, ise, max_abs, max_abs_time},
//!                tracking, coupling, ftb (certificate quantities, if any), csv } } }
//! frequency:   { CONTROLLER: [ { label, point, analysis: { sample_rate_hz, delay_samples, stable,
//!                axes: [ { axis, crossover_hz, phase_margin_deg, phase_crossover_hz,
//!                gain_margin_db (null: infinite), bandwidth_hz, peak_sensitivity_db,
//!                sensitivity: [ {frequency_hz, sensitivity_db} ] } ] }, with_delay } ] }
//! ```
//!
//! A study with `[paper]` (`gimbal reproduce`) has the paper's part instead of the study's first
//! keys: its layout (`crate::reproduce::summary`) keeps the keys it has always had, and adds the
//! same `frequency` section.

use super::{PointAnalysis, Study};
use crate::control::{Channel, ControllerKind};
use crate::metrics::{DisturbanceEnergy, ErrorStats};
use crate::model::GimbalParams;
use serde::Serialize;
use serde_json::Value;
use std::collections::BTreeMap;

/// A study's `summary.json`: the study's part or, for a `[paper]` study, the paper's part, and the
/// frequency-domain analysis of every controller at every design point.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct StudySummary {
    /// The study's layout (a study without `[paper]`).
    #[serde(flatten)]
    pub study: Option<StudyPart>,
    /// The paper's layout (a study with `[paper]`).
    #[serde(flatten)]
    pub paper: Option<PaperPart>,
    /// Controller name to its analysis at each design point.
    pub frequency: BTreeMap<String, Vec<PointAnalysis>>,
}

/// The study's part of its summary.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct StudyPart {
    /// `gimbal-study`.
    pub format: &'static str,
    /// The program's version.
    pub gimbal_version: &'static str,
    /// The study's name.
    pub study: String,
    /// The study file, if read from one.
    pub study_file: Option<String>,
    /// The gimbal.
    pub gimbal: GimbalPart,
    /// The experiments, in file order.
    pub experiments: Vec<ExperimentPart>,
    /// The controllers, in file order.
    pub controllers: Vec<ControllerPart>,
    /// Experiment name to controller name to its run.
    pub runs: BTreeMap<String, BTreeMap<String, RunPart>>,
}

/// The study's gimbal.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct GimbalPart {
    /// Its name.
    pub name: String,
    /// `paper` or its file.
    pub source: String,
    /// Its parameters (SI).
    pub params: GimbalParams,
}

/// One experiment.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct ExperimentPart {
    /// Its name.
    pub name: String,
    /// Where it comes from, in words.
    pub source: String,
    /// Duration, s.
    pub duration: f64,
    /// RK4 step, s.
    pub dt: f64,
    /// The commanded channel, if any.
    pub commanded: Option<Channel>,
    /// The plant, in words.
    pub plant: String,
    /// Base-motion frequencies, Hz.
    pub base_frequencies_hz: Vec<f64>,
}

/// One controller.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct ControllerPart {
    /// Its name.
    pub name: String,
    /// Its kind.
    pub kind: ControllerKind,
    /// What it is, in words.
    pub description: String,
    /// Sample rate, Hz, if sampled.
    pub sample_rate_hz: Option<f64>,
}

/// One run's metrics.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct RunPart {
    /// Pitch error statistics.
    pub pitch: ErrorStats,
    /// Yaw error statistics.
    pub yaw: ErrorStats,
    /// The commanded channel's.
    pub tracking: Option<ErrorStats>,
    /// The other channel's.
    pub coupling: Option<ErrorStats>,
    /// Against the certificate, for a state feedback.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ftb: Option<FtbPart>,
    /// The run's CSV file.
    pub csv: String,
}

/// A run against its design's certificate.
#[derive(Debug, Clone, Serialize)]
pub(crate) struct FtbPart {
    /// Largest x'Rx.
    #[serde(rename = "max_xRx")]
    pub max_xrx: f64,
    /// c2^2 of the certificate.
    pub c2_sq: f64,
    /// The disturbance energies.
    pub w_energy: DisturbanceEnergy,
    /// Whether max x'Rx < c2^2.
    pub within_c2: bool,
    /// Whether the certificate's hypotheses hold.
    pub hypotheses_hold: bool,
}

/// The paper's part of a `[paper]` study's summary (`crate::reproduce::summary` fills it).
#[derive(Debug, Clone, Serialize)]
pub(crate) struct PaperPart {
    /// `gimbal-reproduce-summary`.
    pub format: &'static str,
    /// The layout's version.
    pub version: u32,
    /// The program's version.
    pub gimbal_version: &'static str,
    /// The paper.
    pub paper: &'static str,
    /// The units, in words.
    pub units: &'static str,
    /// The FTB settings.
    pub settings: Value,
    /// The design as the report shows it.
    pub design: Value,
    /// The gains of every PI, by name.
    pub controllers: Value,
    /// Every run, by experiment and controller.
    pub experiments: Value,
    /// The no-Coulomb runs.
    pub sensitivity: Value,
    /// The paper's published values.
    pub published: Value,
    /// Wall times.
    pub timing: super::WallTimes,
    /// The design to a specification against the PI, if the study has one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tuned: Option<Value>,
}

impl StudySummary {
    /// The summary of a study without `[paper]`.
    pub(crate) fn of(s: &Study) -> StudySummary {
        StudySummary { study: Some(study_part(s)), paper: None, frequency: frequency(s) }
    }

    /// The summary of a `[paper]` study: its paper part and the study's frequency section.
    pub(crate) fn with_paper(s: &Study, paper: PaperPart) -> StudySummary {
        StudySummary { study: None, paper: Some(paper), frequency: frequency(s) }
    }

    /// As JSON (keys in sorted order, as written).
    pub(crate) fn to_value(&self) -> Value {
        serde_json::to_value(self).expect("a summary serialises")
    }
}

/// Every controller's analysis at each design point, by name.
pub(crate) fn frequency(s: &Study) -> BTreeMap<String, Vec<PointAnalysis>> {
    s.controllers.iter().zip(&s.frequency).map(|(c, pts)| (c.setup.name.clone(), pts.clone())).collect()
}

fn study_part(s: &Study) -> StudyPart {
    let mut runs: BTreeMap<String, BTreeMap<String, RunPart>> = BTreeMap::new();
    for (ei, e) in s.experiments.iter().enumerate() {
        let per = runs.entry(e.name.clone()).or_default();
        for r in s.runs.iter().filter(|r| r.experiment == ei) {
            let m = &r.run.metrics;
            let ftb = m.ftb.as_ref().map(|f| FtbPart {
                max_xrx: f.max_xrx,
                c2_sq: f.c2_sq,
                w_energy: f.w_energy,
                within_c2: f.state_within_c2(),
                hypotheses_hold: f.hypotheses_hold(),
            });
            per.insert(
                s.controllers[r.controller].setup.name.clone(),
                RunPart {
                    pitch: m.pitch,
                    yaw: m.yaw,
                    tracking: m.tracking().copied(),
                    coupling: m.coupling().copied(),
                    ftb,
                    csv: r.csv_name(s),
                },
            );
        }
    }
    StudyPart {
        format: "gimbal-study",
        gimbal_version: env!("CARGO_PKG_VERSION"),
        study: s.setup.name.clone(),
        study_file: s.setup.file.as_ref().map(|p| p.display().to_string()),
        gimbal: GimbalPart {
            name: s.setup.gimbal_params.name.clone(),
            source: s.setup.gimbal.clone(),
            params: s.setup.gimbal_params.clone(),
        },
        experiments: s
            .experiments
            .iter()
            .map(|e| ExperimentPart {
                name: e.name.clone(),
                source: e.source.clone(),
                duration: e.experiment.scenario.timing.duration(),
                dt: e.experiment.scenario.timing.dt(),
                commanded: e.experiment.command.commanded_channel(),
                plant: e.experiment.scenario.describe_plant(),
                base_frequencies_hz: e.base_frequencies_hz.clone(),
            })
            .collect(),
        controllers: s
            .controllers
            .iter()
            .map(|c| ControllerPart {
                name: c.setup.name.clone(),
                kind: c.setup.kind(),
                description: c.description.clone(),
                sample_rate_hz: c.setup.sample_rate_hz(),
            })
            .collect(),
        runs,
    }
}
