//! The scenario file: what to simulate, read from TOML and validated once into a
//! [`crate::sim::Scenario`].
//!
//! ```toml
//! duration = 5.0          # s
//! dt = 1.0e-4             # s, integration step (fixed-step RK4)
//! output_every = 10       # write every Nth step (default 1)
//! gimbal = "paper"        # or a path to a gimbal TOML, relative to this file
//!
//! [initial]               # degrees and deg/s; each defaults to 0
//! psi_deg = 0.0
//! theta_deg = 20.0
//! psi_dot_deg_s = 0.0
//! theta_dot_deg_s = 0.0
//!
//! [base]                  # p, q, r: each a list of sinusoids A sin(2 pi f t + phase); default []
//! p = [{ amplitude_deg_s = 3.0, frequency_hz = 3.0, phase_deg = 0.0 }]
//! q = [{ amplitude_deg_s = 3.0, frequency_hz = 3.0, phase_deg = 90.0 }]
//! r = []
//!
//! [torque]                # motor torques, N m: a constant plus sinusoids; default 0
//! elevation = { constant = 0.0, sines = [{ amplitude = 0.05, frequency_hz = 1.0, phase_deg = 0.0 }] }
//! azimuth = { constant = 0.02, sines = [] }
//!
//! [friction]              # which of the gimbal's friction and restraint terms are on (required)
//! viscous = true
//! coulomb = false
//! cable = false
//! # coulomb_model = { model = "tanh", velocity_scale = 1e-3 }     # default; rad/s
//! # coulomb_model = { model = "karnopp", velocity_window = 1e-3 }  # stick-slip; rad/s
//! ```
//!
//! Required: `duration`, `dt`, `gimbal` and `[friction]` with its three switches. Unknown keys are
//! refused. `phase_deg` defaults to 0.
//!
//! Each section is its own structure with its own validation, so a section is added by adding an
//! optional field to [`ScenarioFile`] and a matching field to the domain type.

use super::{check, in_file};
use crate::control::ControllerSpec;
use crate::error::{Error, Result};
use crate::model::{CoulombModel, Effects, Gimbal, JointState};
use crate::sim::{BUILTIN_EXPERIMENTS, BaseMotion, Experiment, MAX_SINES, Scenario, Signal, Sine, Timing};
use crate::sim::{TorqueProfile, builtin_experiment};
use crate::synthesis::FtbDesign;
use serde::Deserialize;
use std::path::Path;

/// A scenario file as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Length of the run, s.
    pub duration: f64,
    /// Integration step, s.
    pub dt: f64,
    /// Write every Nth step (and the last one).
    #[serde(default = "one")]
    pub output_every: i64,
    /// `"paper"` or the path of a gimbal file, relative to the scenario file.
    pub gimbal: String,
    /// Initial joint state.
    #[serde(default)]
    pub initial: InitialFile,
    /// Base angular motion.
    #[serde(default)]
    pub base: BaseFile,
    /// Motor torques.
    #[serde(default)]
    pub torque: TorqueFile,
    /// Which friction and restraint terms are active.
    pub friction: FrictionFile,
    /// Closed loop: the rate command ([`super::closed_loop`]).
    #[serde(default)]
    pub command: Option<super::closed_loop::CommandFile>,
    /// Closed loop: the controller ([`super::closed_loop`]).
    #[serde(default)]
    pub controller: Option<ControllerSpec>,
    /// Closed loop: sensors and motor limits ([`super::closed_loop`]).
    #[serde(default)]
    pub sensors: Option<super::closed_loop::SensorsFile>,
}

fn one() -> i64 {
    1
}

/// `[initial]`: the joint state at t = 0, in degrees and deg/s.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialFile {
    /// Azimuth angle psi, deg.
    #[serde(default)]
    pub psi_deg: f64,
    /// Elevation angle theta, deg.
    #[serde(default)]
    pub theta_deg: f64,
    /// Azimuth rate, deg/s.
    #[serde(default)]
    pub psi_dot_deg_s: f64,
    /// Elevation rate, deg/s.
    #[serde(default)]
    pub theta_dot_deg_s: f64,
}

/// One sinusoid of a base rate: `amplitude_deg_s * sin(2 pi frequency_hz t + phase_deg)`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaseSineFile {
    /// Amplitude, deg/s.
    pub amplitude_deg_s: f64,
    /// Frequency, Hz.
    pub frequency_hz: f64,
    /// Phase at t = 0, deg.
    #[serde(default)]
    pub phase_deg: f64,
}

/// `[base]`: the base's angular velocity in base coordinates, each component a sum of sinusoids.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaseFile {
    /// Roll rate p.
    #[serde(default)]
    pub p: Vec<BaseSineFile>,
    /// Pitch rate q.
    #[serde(default)]
    pub q: Vec<BaseSineFile>,
    /// Yaw rate r.
    #[serde(default)]
    pub r: Vec<BaseSineFile>,
}

/// One sinusoid of a torque: `amplitude * sin(2 pi frequency_hz t + phase_deg)`, N m.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TorqueSineFile {
    /// Amplitude, N m.
    pub amplitude: f64,
    /// Frequency, Hz.
    pub frequency_hz: f64,
    /// Phase at t = 0, deg.
    #[serde(default)]
    pub phase_deg: f64,
}

/// A torque signal: a constant plus sinusoids, N m.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TorqueSignalFile {
    /// Constant part, N m.
    #[serde(default)]
    pub constant: f64,
    /// Sinusoidal parts.
    #[serde(default)]
    pub sines: Vec<TorqueSineFile>,
}

/// `[torque]`: the motor torques.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TorqueFile {
    /// Elevation motor torque.
    #[serde(default)]
    pub elevation: TorqueSignalFile,
    /// Azimuth motor torque.
    #[serde(default)]
    pub azimuth: TorqueSignalFile,
}

/// `[friction]`: which of the gimbal's friction and restraint terms are on.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionFile {
    /// Viscous friction on both joints.
    pub viscous: bool,
    /// Coulomb friction on both joints.
    pub coulomb: bool,
    /// Cable restraint on both joints.
    pub cable: bool,
    /// The Coulomb friction model (default: tanh with velocity_scale = 1e-3 rad/s).
    #[serde(default)]
    pub coulomb_model: Option<CoulombModel>,
}

/// A scenario's default name: its file's stem.
fn stem(path: &Path) -> String {
    path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()
}

/// Reads, parses and validates a scenario file. Relative gimbal paths are taken from the
/// scenario file's directory; the scenario is named after the file's stem.
pub fn load_scenario(path: &Path) -> Result<Scenario> {
    let f: ScenarioFile = super::read_toml(path)?;
    f.validate(Some(path), &stem(path))
}

impl ScenarioFile {
    /// Validates every field and builds the scenario. `file` is used in messages and to resolve a
    /// relative gimbal path (relative to the working directory if `None`).
    pub fn validate(&self, file: Option<&Path>, name: &str) -> Result<Scenario> {
        let output_every = if self.output_every >= 1 {
            self.output_every as u64
        } else {
            return Err(Error::input(
                file,
                "output_every",
                format!("must be >= 1 (write every Nth step), got {}", self.output_every),
            ));
        };
        let timing = Timing::new(self.duration, self.dt, output_every).map_err(|e| in_file(e, file))?;
        let gimbal = self.load_gimbal(file)?;
        let scenario = Scenario {
            name: name.to_string(),
            timing,
            gimbal: Gimbal::new(gimbal, self.friction.validate(file)?),
            initial: self.initial.validate(file)?,
            base: self.base.validate(file)?,
            torque: self.torque.validate(file)?,
        };
        scenario.check().map_err(|e| in_file(e, file))?;
        Ok(scenario)
    }

    fn load_gimbal(&self, file: Option<&Path>) -> Result<crate::model::GimbalParams> {
        let base_dir = file.map(|f| match f.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => ".".into(),
        });
        if self.gimbal != "paper" {
            let path = match &base_dir {
                Some(dir) if Path::new(&self.gimbal).is_relative() => dir.join(&self.gimbal),
                _ => Path::new(&self.gimbal).to_path_buf(),
            };
            if !path.is_file() {
                let what = if path.exists() { "is not a file" } else { "does not exist" };
                return Err(Error::input(
                    file,
                    "gimbal",
                    format!(
                        "gimbal file {} {what} (give \"paper\" for the paper's gimbal, or the path of a gimbal \
                         TOML file, relative to the scenario file)",
                        path.display()
                    ),
                ));
            }
        }
        super::gimbal::load_gimbal(&self.gimbal, base_dir.as_deref())
    }
}

impl InitialFile {
    fn validate(&self, file: Option<&Path>) -> Result<JointState> {
        let f =
            |field: &str, v: f64| check::finite(file, &format!("initial.{field}"), v).map(f64::to_radians);
        Ok(JointState::new(
            f("psi_deg", self.psi_deg)?,
            f("theta_deg", self.theta_deg)?,
            f("psi_dot_deg_s", self.psi_dot_deg_s)?,
            f("theta_dot_deg_s", self.theta_dot_deg_s)?,
        ))
    }
}

fn check_len(file: Option<&Path>, field: &str, len: usize) -> Result<()> {
    if len > MAX_SINES {
        Err(Error::input(file, field, format!("has {len} sinusoids, more than the limit of {MAX_SINES}")))
    } else {
        Ok(())
    }
}

impl BaseFile {
    fn validate(&self, file: Option<&Path>) -> Result<BaseMotion> {
        let component = |name: &str, list: &[BaseSineFile]| -> Result<Signal> {
            let field = format!("base.{name}");
            check_len(file, &field, list.len())?;
            let sines = list
                .iter()
                .enumerate()
                .map(|(i, s)| {
                    let at = |key: &str| format!("{field}[{i}].{key}");
                    Ok(Sine {
                        amplitude: check::finite(file, &at("amplitude_deg_s"), s.amplitude_deg_s)?
                            .to_radians(),
                        frequency_hz: check::non_negative(file, &at("frequency_hz"), s.frequency_hz)?,
                        phase: check::finite(file, &at("phase_deg"), s.phase_deg)?.to_radians(),
                    })
                })
                .collect::<Result<Vec<_>>>()?;
            Ok(Signal::sines(sines))
        };
        Ok(BaseMotion {
            p: component("p", &self.p)?,
            q: component("q", &self.q)?,
            r: component("r", &self.r)?,
        })
    }
}

impl TorqueSignalFile {
    fn validate(&self, file: Option<&Path>, field: &str) -> Result<Signal> {
        let constant = check::finite(file, &format!("{field}.constant"), self.constant)?;
        let list = format!("{field}.sines");
        check_len(file, &list, self.sines.len())?;
        let sines = self
            .sines
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let at = |key: &str| format!("{list}[{i}].{key}");
                Ok(Sine {
                    amplitude: check::finite(file, &at("amplitude"), s.amplitude)?,
                    frequency_hz: check::non_negative(file, &at("frequency_hz"), s.frequency_hz)?,
                    phase: check::finite(file, &at("phase_deg"), s.phase_deg)?.to_radians(),
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Signal { constant, sines })
    }
}

impl TorqueFile {
    fn validate(&self, file: Option<&Path>) -> Result<TorqueProfile> {
        Ok(TorqueProfile {
            elevation: self.elevation.validate(file, "torque.elevation")?,
            azimuth: self.azimuth.validate(file, "torque.azimuth")?,
        })
    }
}

impl FrictionFile {
    fn validate(&self, file: Option<&Path>) -> Result<Effects> {
        let coulomb_model = self.coulomb_model.unwrap_or_default();
        match coulomb_model {
            CoulombModel::Tanh { velocity_scale } => {
                check::positive(file, "friction.coulomb_model.velocity_scale", velocity_scale)?;
            }
            CoulombModel::Karnopp { velocity_window } => {
                check::positive(file, "friction.coulomb_model.velocity_window", velocity_window)?;
            }
        }
        Ok(Effects { viscous: self.viscous, coulomb: self.coulomb, cable: self.cable, coulomb_model })
    }
}

/// Whether a parsed scenario file describes a closed-loop experiment (has `[command]`,
/// `[controller]` or `[sensors]`).
pub fn is_closed_loop(f: &ScenarioFile) -> bool {
    f.command.is_some() || f.controller.is_some() || f.sensors.is_some()
}

/// Reads a scenario file as a closed-loop experiment: the open-loop sections as for
/// [`load_scenario`], then `[command]` (default: no command), `[sensors]`
/// (default: the paper's 15 deg/h payload gyro drift, everything else ideal) and `[controller]`.
/// The run is measured against the paper's design ([`FtbDesign::paper_eq48`]); `gimbal simulate`
/// replaces it by the design the controller comes from. Returns the experiment and what
/// the file asks of the controller.
pub(crate) fn load_experiment(path: &Path) -> Result<(Experiment, ControllerSpec)> {
    let f: ScenarioFile = super::read_toml(path)?;
    experiment_from(&f, Some(path), &stem(path))
}

/// The closed-loop experiment a `--scenario` argument names: a built-in experiment
/// ([`BUILTIN_EXPERIMENTS`], when no file of that name exists) or a scenario file, read as
/// `load_experiment` does. With `required` false (`gimbal simulate` without `--controller`), a
/// missing path or a file without closed-loop sections gives `None`: an open-loop run, which
/// reports a missing file itself. With `required` true the answer is an experiment or an error.
pub fn experiment_named(scenario: &Path, required: bool) -> Result<Option<(Experiment, ControllerSpec)>> {
    let name = scenario.to_string_lossy();
    if !scenario.exists() {
        if !required && !BUILTIN_EXPERIMENTS.contains(&name.as_ref()) {
            return Ok(None);
        }
        return Ok(Some((builtin_experiment(&name)?, ControllerSpec::default())));
    }
    let f: ScenarioFile = super::read_toml(scenario)?;
    if !required && !is_closed_loop(&f) {
        return Ok(None);
    }
    experiment_from(&f, Some(scenario), &stem(scenario)).map(Some)
}

/// Builds a closed-loop experiment from a parsed scenario file (see `load_experiment`).
pub fn experiment_from(
    f: &ScenarioFile,
    file: Option<&Path>,
    name: &str,
) -> Result<(Experiment, ControllerSpec)> {
    let scenario = f.validate(file, name)?;
    let command = f.command.clone().unwrap_or_default().validate(file)?;
    let hardware = f.sensors.clone().unwrap_or_default().validate(file)?;
    let (sampling, request) =
        super::closed_loop::scenario_controller(&f.controller.clone().unwrap_or_default(), file)?;
    let exp = Experiment {
        scenario,
        command,
        hardware,
        sampling,
        computation_delay_samples: 0,
        certificate: Some(FtbDesign::paper_eq48()),
    };
    exp.check().map_err(|e| in_file(e, file))?;
    Ok((exp, request))
}

/// `timing` on the step `--dt` if given, its rows keeping their spacing
/// (`Timing::with_dt_keeping_rows`); errors name `--dt`.
pub fn with_dt_flag(timing: Timing, dt: Option<f64>) -> Result<Timing> {
    let Some(dt) = dt else { return Ok(timing) };
    timing.with_dt_keeping_rows(dt).map_err(|e| match e {
        Error::Input { reason, .. } => Error::input(None, "--dt", reason),
        other => other,
    })
}

/// An open-loop run has no controller: the flags that configure one (`given`: each flag and
/// whether it was given), or its metrics, do not apply. `scenario` is the `--scenario` argument.
pub fn refuse_closed_loop_flags(scenario: &Path, given: &[(&str, bool)]) -> Result<()> {
    match given.iter().find(|(_, g)| *g) {
        Some((flag, _)) => Err(Error::input(
            None,
            *flag,
            format!(
                "does not apply to an open-loop run ({} has no [command], [controller] or [sensors] and no \
                 --controller was given)",
                scenario.display()
            ),
        )),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const OPEN_LOOP: &str = r#"
        duration = 5.0
        dt = 1.0e-4
        output_every = 10
        gimbal = "paper"
        [initial]
        psi_deg = 0.0
        theta_deg = 20.0
        psi_dot_deg_s = 0.0
        theta_dot_deg_s = 0.0
        [base]
        p = [{ amplitude_deg_s = 3.0, frequency_hz = 3.0, phase_deg = 0.0 }]
        q = [{ amplitude_deg_s = 3.0, frequency_hz = 3.0, phase_deg = 90.0 }]
        r = []
        [torque]
        elevation = { constant = 0.0, sines = [{ amplitude = 0.05, frequency_hz = 1.0, phase_deg = 0.0 }] }
        azimuth = { constant = 0.02, sines = [] }
        [friction]
        viscous = true
        coulomb = false
        cable = false
    "#;

    fn parse(text: &str) -> Result<Scenario> {
        super::super::parse_toml::<ScenarioFile>(text, None)?.validate(None, "test")
    }

    #[test]
    fn example_reads_in_si_units() {
        let s = parse(OPEN_LOOP).unwrap();
        assert_eq!(s.timing.steps(), 50_000);
        assert_eq!(s.timing.rows(), 5_001);
        assert!((s.initial[1] - 20f64.to_radians()).abs() < 1e-15);
        assert!((s.base.q.sines[0].phase - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!((s.base.p.sines[0].amplitude - 3f64.to_radians()).abs() < 1e-15);
        assert_eq!(s.torque.azimuth.constant, 0.02);
        assert!(s.gimbal.effects.viscous && !s.gimbal.effects.coulomb);
        assert_eq!(s.gimbal.effects.coulomb_model, CoulombModel::default());
    }

    #[test]
    fn integers_are_accepted_for_reals() {
        let s = parse(&OPEN_LOOP.replace("duration = 5.0", "duration = 5")).unwrap();
        assert_eq!(s.timing.duration(), 5.0);
    }

    #[test]
    fn karnopp_model_is_read() {
        let text = OPEN_LOOP.replace(
            "cable = false",
            "cable = false\ncoulomb_model = { model = \"karnopp\", velocity_window = 1e-2 }",
        );
        let s = parse(&text).unwrap();
        assert_eq!(s.gimbal.effects.coulomb_model, CoulombModel::Karnopp { velocity_window: 1e-2 });
    }

    #[test]
    fn errors_name_field_and_value() {
        let cases = [
            ("dt = 1.0e-4", "dt = -1.0e-4", "dt"),
            ("duration = 5.0", "duration = nan", "duration"),
            ("output_every = 10", "output_every = 0", "output_every"),
            ("phase_deg = 90.0", "phase_deg = inf", "base.q[0].phase_deg"),
            ("frequency_hz = 1.0", "frequency_hz = -1.0", "torque.elevation.sines[0].frequency_hz"),
            ("constant = 0.02", "constant = -inf", "torque.azimuth.constant"),
            ("theta_deg = 20.0", "theta_deg = nan", "initial.theta_deg"),
            ("psi_dot_deg_s = 0.0", "psi_dot_deg_s = 1e7", "initial.psi_dot_deg_s"),
            ("frequency_hz = 3.0, phase_deg = 0.0", "frequency_hz = 600.0, phase_deg = 0.0", "500 Hz"),
            ("gimbal = \"paper\"", "gimbal = \"no-such-gimbal.toml\"", "no-such-gimbal.toml"),
            (
                "cable = false",
                "cable = false\ncoulomb_model = { model = \"tanh\", velocity_scale = 0 }",
                "> 0",
            ),
        ];
        for (from, to, expect) in cases {
            assert!(OPEN_LOOP.contains(from), "{from}");
            let e = parse(&OPEN_LOOP.replacen(from, to, 1)).unwrap_err().to_string();
            assert!(e.contains(expect), "{to}: {e}");
        }
    }

    #[test]
    fn type_errors_name_the_key() {
        let e = parse(&OPEN_LOOP.replace("dt = 1.0e-4", "dt = \"fast\"")).unwrap_err().to_string();
        assert!(e.contains("field `dt`") && e.contains("line 3"), "{e}");
        let e = parse(&OPEN_LOOP.replace("amplitude = 0.05", "amplitude = true")).unwrap_err().to_string();
        assert!(e.contains("field `torque.elevation.sines[0].amplitude`"), "{e}");
        // A key that serde names already is not repeated.
        let e = parse(&OPEN_LOOP.replace("r = []", "r = []\nyaw = []")).unwrap_err().to_string();
        assert!(e.contains("unknown field `yaw`") && !e.contains("field `r`"), "{e}");
    }

    #[test]
    fn too_many_sines() {
        let many = vec!["{ amplitude_deg_s = 1.0, frequency_hz = 1.0 }"; MAX_SINES + 1].join(", ");
        let e = parse(&OPEN_LOOP.replace("r = []", &format!("r = [{many}]"))).unwrap_err().to_string();
        assert!(e.contains("base.r") && e.contains("65 sinusoids"), "{e}");
    }

    #[test]
    fn stiff_coulomb_is_refused() {
        let text = OPEN_LOOP.replace("coulomb = false", "coulomb = true").replace("dt = 1.0e-4", "dt = 2e-3");
        let e = parse(&text).unwrap_err().to_string();
        assert!(e.contains("friction.coulomb_model.velocity_scale") && e.contains("too fast for RK4"), "{e}");
        let text = text.replace(
            "cable = false",
            "cable = false\ncoulomb_model = { model = \"karnopp\", velocity_window = 1e-4 }",
        );
        let e = parse(&text).unwrap_err().to_string();
        assert!(e.contains("velocity_window") && e.contains("chatter"), "{e}");
    }
}
