//! The closed-loop sections of a scenario file: `[command]`, `[controller]`, `[sensors]`.
//!
//! A scenario file with these sections (any of them) describes a closed-loop experiment; the
//! open-loop sections keep their meaning, and `[torque]` becomes an extra disturbance torque at the
//! motors.
//!
//! ```toml
//! [command]               # commanded LOS rates; each channel defaults to zero
//! pitch = { kind = "trapezoid", peak_deg_s = 6.0, ramp_s = 1.0, hold_s = 4.0, delay_s = 0.0 }
//! yaw = { kind = "zero" }
//! # or a piecewise-linear profile: { kind = "piecewise-linear", t_s = [0, 1, 5], deg_s = [0, 6, 6] }
//!
//! [controller]            # all optional; the command line's --controller etc. take precedence
//! kind = "ftb"            # any kind of crate::control::KINDS: "pi" (eq 55), "pi-matched", "ftb" (eq 48), ...
//! weights = "exact"       # ftb scheduling weights: "exact" or "paper" (eqs 49-52)
//! sample_rate_hz = 20000  # sampled-data controller with zero-order hold; absent = continuous
//! # kp = 18.0            # pi only: proportional gain, N m s/rad (both axes)
//! # zero = 25.0          # pi only: zero, rad/s
//!
//! [sensors]               # all optional
//! payload_gyro_drift_deg_h = 15.0      # constant drift of both payload gyros (default 15, the paper's)
//! payload_gyro_noise_deg_s_rthz = 0.0  # white-noise density, (deg/s)/sqrt(Hz)
//! # payload_gyro_bandwidth_hz = 200.0  # first-order bandwidth; absent = ideal
//! base_gyro_drift_deg_h = 0.0
//! base_gyro_noise_deg_s_rthz = 0.0
//! # base_gyro_bandwidth_hz = 200.0
//! encoder_resolution_deg = 0.0         # 0 = ideal
//! # motor_limit_elevation = 2.0        # N m; absent = unlimited
//! # motor_limit_azimuth = 2.0
//! noise_seed = 1
//! ```

use super::check;
use crate::control::{
    Against, BuiltController, CommandProfile, ControllerKind, ControllerSpec, GyroModel, Hardware,
    MotorLimit, PayloadGyros, PlantPolicy, RateProfile, Sampling,
};
use crate::error::{Error, Result};
use crate::metrics::MetricsRecord;
use crate::model::GimbalParams;
use crate::sim::{ClosedLoopRun, Experiment};
use crate::synthesis::FtbDesign;
use serde::Deserialize;
use std::path::Path;

/// One channel of `[command]`.
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum RateProfileFile {
    /// Zero at all times.
    #[default]
    Zero,
    /// One period of a trapezoidal wave (see `RateProfile::trapezoid_wave`).
    Trapezoid {
        /// Peak rate, deg/s.
        peak_deg_s: f64,
        /// Ramp time 0 -> peak, s.
        ramp_s: f64,
        /// Hold time at each peak, s.
        hold_s: f64,
        /// Start time, s.
        #[serde(default)]
        delay_s: f64,
    },
    /// Through the breakpoints `(t_s[i], deg_s[i])`, held constant outside.
    PiecewiseLinear {
        /// Breakpoint times, s, strictly increasing.
        t_s: Vec<f64>,
        /// Rates at the breakpoints, deg/s.
        deg_s: Vec<f64>,
    },
}

/// `[command]`.
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct CommandFile {
    /// Commanded pitch rate omega_ey.
    #[serde(default)]
    pub pitch: RateProfileFile,
    /// Commanded yaw rate omega_ez.
    #[serde(default)]
    pub yaw: RateProfileFile,
}

/// `[sensors]`.
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct SensorsFile {
    /// Payload gyro drift, deg/h (default 15).
    pub payload_gyro_drift_deg_h: Option<f64>,
    /// Payload gyro noise density, (deg/s)/sqrt(Hz).
    #[serde(default)]
    pub payload_gyro_noise_deg_s_rthz: f64,
    /// Payload gyro bandwidth, Hz.
    pub payload_gyro_bandwidth_hz: Option<f64>,
    /// Base gyro drift, deg/h.
    #[serde(default)]
    pub base_gyro_drift_deg_h: f64,
    /// Base gyro noise density, (deg/s)/sqrt(Hz).
    #[serde(default)]
    pub base_gyro_noise_deg_s_rthz: f64,
    /// Base gyro bandwidth, Hz.
    pub base_gyro_bandwidth_hz: Option<f64>,
    /// Encoder resolution, deg.
    #[serde(default)]
    pub encoder_resolution_deg: f64,
    /// Elevation motor torque limit, N m.
    pub motor_limit_elevation: Option<f64>,
    /// Azimuth motor torque limit, N m.
    pub motor_limit_azimuth: Option<f64>,
    /// Noise seed.
    #[serde(default)]
    pub noise_seed: u64,
}

fn deg_per_h(v: f64) -> f64 {
    (v / 3600.0).to_radians()
}

impl RateProfileFile {
    fn validate(&self, file: Option<&Path>, field: &str) -> Result<RateProfile> {
        let r = match self {
            RateProfileFile::Zero => Ok(RateProfile::zero()),
            RateProfileFile::Trapezoid { peak_deg_s, ramp_s, hold_s, delay_s } => {
                let peak = check::finite(file, &format!("{field}.peak_deg_s"), *peak_deg_s)?.to_radians();
                RateProfile::trapezoid_wave(field, peak, *ramp_s, *hold_s, *delay_s)
            }
            RateProfileFile::PiecewiseLinear { t_s, deg_s } => {
                if t_s.len() != deg_s.len() {
                    return Err(Error::input(
                        file,
                        format!("{field}.deg_s"),
                        format!("has {} values for {} times", deg_s.len(), t_s.len()),
                    ));
                }
                let pts = t_s.iter().zip(deg_s).map(|(&t, &v)| (t, v.to_radians())).collect();
                RateProfile::piecewise_linear(field, pts)
            }
        };
        r.map_err(|e| super::in_file(e, file))
    }
}

impl CommandFile {
    /// The command profile.
    pub(crate) fn validate(&self, file: Option<&Path>) -> Result<CommandProfile> {
        Ok(CommandProfile {
            pitch: self.pitch.validate(file, "command.pitch")?,
            yaw: self.yaw.validate(file, "command.yaw")?,
        })
    }
}

impl SensorsFile {
    /// The hardware.
    pub(crate) fn validate(&self, file: Option<&Path>) -> Result<Hardware> {
        let f = |field: &str, v: f64| check::finite(file, &format!("sensors.{field}"), v);
        let nn = |field: &str, v: f64| check::non_negative(file, &format!("sensors.{field}"), v);
        let pos = |field: &str, v: Option<f64>| -> Result<Option<f64>> {
            v.map(|v| check::positive(file, &format!("sensors.{field}"), v)).transpose()
        };
        let payload = GyroModel {
            drift: deg_per_h(f("payload_gyro_drift_deg_h", self.payload_gyro_drift_deg_h.unwrap_or(15.0))?),
            noise_density: nn("payload_gyro_noise_deg_s_rthz", self.payload_gyro_noise_deg_s_rthz)?
                .to_radians(),
            bandwidth_hz: pos("payload_gyro_bandwidth_hz", self.payload_gyro_bandwidth_hz)?,
        };
        let base = GyroModel {
            drift: deg_per_h(f("base_gyro_drift_deg_h", self.base_gyro_drift_deg_h)?),
            noise_density: nn("base_gyro_noise_deg_s_rthz", self.base_gyro_noise_deg_s_rthz)?.to_radians(),
            bandwidth_hz: pos("base_gyro_bandwidth_hz", self.base_gyro_bandwidth_hz)?,
        };
        let h = Hardware {
            payload_gyros: PayloadGyros { pitch: payload, yaw: payload },
            base_gyro: base,
            encoders: crate::control::Encoders {
                resolution: nn("encoder_resolution_deg", self.encoder_resolution_deg)?.to_radians(),
            },
            motor_limit: MotorLimit {
                elevation: pos("motor_limit_elevation", self.motor_limit_elevation)?,
                azimuth: pos("motor_limit_azimuth", self.motor_limit_azimuth)?,
            },
            noise_seed: self.noise_seed,
        };
        h.validate().map_err(|e| super::in_file(e, file))?;
        Ok(h)
    }
}

/// A scenario's `[controller]`: the values checked, its design file taken from the scenario
/// file's directory. A scenario has one controller: `name` and `to` (a study's) do not apply.
pub(crate) fn scenario_controller(
    spec: &ControllerSpec,
    file: Option<&Path>,
) -> Result<(Sampling, ControllerSpec)> {
    let plant = crate::model::GimbalParams::paper();
    let with = Against { at: "controller", file, ..Against::plant(&plant) };
    for (key, given) in [("name", spec.name.is_some()), ("to", spec.to.is_some())] {
        if given {
            return Err(Error::input(
                file,
                format!("controller.{key}"),
                "does not apply to a scenario's [controller] (a scenario has one controller; `to` names another \
                 controller of a study)",
            ));
        }
    }
    spec.check(&with)?;
    let mut spec = spec.clone();
    spec.design = spec.design.map(|p| match file.and_then(Path::parent) {
        Some(dir) if p.is_relative() && !dir.as_os_str().is_empty() => dir.join(p),
        _ => p,
    });
    Ok((spec.sampling(&with)?, spec))
}

/// The flag that gives each key of a controller spec.
const FLAGS: [(&str, &str); 4] = [
    ("kind", "--controller"),
    ("design", "--design"),
    ("weights", "--weights"),
    ("sample_rate_hz", "--sample-rate-hz"),
];

/// The controller of a closed-loop run and where its design came from.
pub struct Built {
    /// The controller.
    pub built: BuiltController,
    /// The design file, `paper eq 48`, or `none`.
    pub design: String,
}

/// Builds the controller of the flags (`gimbal simulate`'s, or a host's arguments) over the file's
/// `[controller]` (the flags take precedence; a flag's kind over another kind of the file leaves
/// out the file's keys of its kind). A design is refused on a plant it was not made for, unless
/// `allow_mismatch`. `in_memory` is a design already loaded (the Python package's `Design`) and
/// how outputs name it: it stands for `--design`.
pub(crate) fn build_controller(
    flags: &ControllerSpec,
    file: &ControllerSpec,
    plant: &GimbalParams,
    allow_mismatch: bool,
    in_memory: Option<(FtbDesign, String)>,
) -> Result<Built> {
    // an in-memory design counts as `--design` in messages
    let in_design = in_memory.as_ref().map(|(_, label)| std::path::PathBuf::from(label));
    let kind = flags.kind.or(file.kind).ok_or_else(|| {
        Error::input(
            None,
            "controller",
            format!("no controller given: use --controller {}", ControllerKind::names().join("|")),
        )
    })?;
    let spec = file.as_kind(kind).overridden_by(flags);
    if kind == ControllerKind::Pi {
        // The paper's PI has no design and no scheduling: these flags would be silently ignored.
        if flags.design.is_some() || in_memory.is_some() {
            return Err(Error::input(
                None,
                "--design",
                "does not apply to --controller pi (the PI of eq 55 uses no design; use pi-matched or ftb)",
            ));
        }
        if flags.weights.is_some() {
            return Err(Error::input(None, "--weights", "does not apply to --controller pi (no scheduling)"));
        }
    }
    // A design file is loaded with its certificate re-verified against its own vertices.
    let loaded = match (in_memory, &spec.design) {
        (Some(given), _) => Some(given),
        (None, Some(d)) => {
            Some((FtbDesign::from_design(&super::design::read_design_json(d)?)?, d.display().to_string()))
        }
        (None, None) => None,
    };
    let how = "use --plant-mismatch allow for a study on a perturbed plant; the outputs then record it";
    let with = Against {
        design: loaded.as_ref().map(|(d, label)| (d, label.as_str())),
        mismatch: if allow_mismatch { PlantPolicy::Allow } else { PlantPolicy::Refuse(how) },
        ..Against::plant(plant)
    };
    let flags_given = ControllerSpec { design: flags.design.clone().or(in_design), ..flags.clone() };
    let built = spec.build(kind.name(), &with).map_err(|e| flag_field(e, &flags_given, file))?;
    let design = match (&built.design, &loaded) {
        (_, Some((_, label))) => label.clone(),
        (Some(_), None) => "paper eq 48".to_string(),
        (None, None) => "none".to_string(),
    };
    Ok(Built { built, design })
}

/// A spec key in an error as the user gave it: `controller.KEY` when the scenario file gave it,
/// else its flag (which is also how to give a missing one).
fn flag_field(e: Error, flags: &ControllerSpec, file: &ControllerSpec) -> Error {
    match e {
        Error::Input { file: None, field, reason } => {
            let from_file = |key: &str| {
                let f = file.given().iter().any(|(k, g)| *k == key && *g);
                let o = flags.given().iter().any(|(k, g)| *k == key && *g);
                f && !o
            };
            let field = match FLAGS.iter().find(|(k, _)| *k == field) {
                Some((k, flag)) if !from_file(k) => flag.to_string(),
                _ => format!("controller.{field}"),
            };
            Error::input(None, field, reason)
        }
        other => other,
    }
}

impl Built {
    /// The metrics record of `run`, a run of this controller on `plant` (what `gimbal simulate
    /// --metrics` writes): the run, the gimbal, the controller, the design and any plant mismatch.
    pub fn metrics_record<'a>(
        &'a self,
        run: &'a ClosedLoopRun,
        plant: &'a GimbalParams,
    ) -> MetricsRecord<'a> {
        MetricsRecord {
            scenario: &run.experiment,
            gimbal: &plant.name,
            gimbal_hash: plant.param_hash(),
            controller: &run.controller,
            design: &self.design,
            plant_mismatch: self.built.plant_mismatch.as_deref(),
            metrics: &run.metrics,
        }
    }
}

/// The closed-loop run `gimbal simulate` makes of an experiment: the sample rate
/// (`--sample-rate-hz`, checked against `crate::limits::SAMPLE_RATE_HZ`), the controller
/// (`build_controller`) and the design its run is judged against: a state feedback's run is
/// judged against the FTB settings of the design it runs (its own c1, c2, R, d); the certificate
/// speaks of the state feedback only, so a PI run has none.
pub fn prepare_closed_loop(
    mut exp: Experiment,
    file: &ControllerSpec,
    flags: &ControllerSpec,
    allow_mismatch: bool,
    in_memory: Option<(FtbDesign, String)>,
) -> Result<(Experiment, Built)> {
    if let Some(rate) = flags.sample_rate_hz {
        let (lo, hi) = crate::limits::SAMPLE_RATE_HZ;
        check::in_range(None, "--sample-rate-hz", rate, lo, hi)?;
        exp.sampling = Sampling::Sampled { rate_hz: rate };
    }
    let built = build_controller(flags, file, &exp.scenario.gimbal.params, allow_mismatch, in_memory)?;
    exp.certificate = built.built.state_feedback().map(|(_, d)| d.clone());
    Ok((exp, built))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::scenario::experiment_from;
    use crate::control::{Channel, ControllerKind, Scheduling};
    use crate::sim::Experiment;

    const FILE: &str = r#"
        duration = 13.0
        dt = 2.0e-4
        output_every = 5
        gimbal = "paper"
        [base]
        p = [{ amplitude_deg_s = 3.0, frequency_hz = 3.0 }]
        q = [{ amplitude_deg_s = 3.0, frequency_hz = 3.0 }]
        r = [{ amplitude_deg_s = 3.0, frequency_hz = 3.0 }]
        [friction]
        viscous = true
        coulomb = true
        cable = true
        [command]
        pitch = { kind = "trapezoid", peak_deg_s = 6.0, ramp_s = 1.0, hold_s = 4.0 }
        [controller]
        kind = "ftb"
        weights = "paper"
        [sensors]
    "#;

    fn parse(text: &str) -> Result<(Experiment, ControllerSpec)> {
        let f: super::super::scenario::ScenarioFile = super::super::parse_toml(text, None)?;
        experiment_from(&f, None, "t")
    }

    #[test]
    fn paper_experiment_as_a_file_equals_the_builtin() {
        let (e, req) = parse(FILE).unwrap();
        let mut b = crate::sim::paper_experiment(Channel::Pitch);
        b.scenario.name = "t".into();
        assert_eq!(e, b);
        assert_eq!(req.kind, Some(ControllerKind::Ftb));
        assert_eq!(req.weights, Some(Scheduling::Paper));
    }

    #[test]
    fn bad_values_name_the_field() {
        let e = parse(&FILE.replace("[sensors]", "[sensors]\nmotor_limit_azimuth = -1.0")).unwrap_err();
        assert!(e.to_string().contains("sensors.motor_limit_azimuth"), "{e}");
        let e = parse(&FILE.replace("ramp_s = 1.0", "ramp_s = 0.0")).unwrap_err();
        assert!(e.to_string().contains("command.pitch.ramp_s"), "{e}");
        let e = parse(&FILE.replace("kind = \"ftb\"", "kind = \"lqr\"")).unwrap_err();
        assert!(e.to_string().contains("lqr"), "{e}");
        let e = parse(&FILE.replace("[controller]", "[controller]\nsample_rate_hz = 0.0")).unwrap_err();
        assert!(e.to_string().contains("controller.sample_rate_hz"), "{e}");
        // A file's rate has the same bounds as --sample-rate-hz, said in short numbers.
        let e = parse(&FILE.replace("[controller]", "[controller]\nsample_rate_hz = 1e300")).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("controller.sample_rate_hz") && msg.contains("must be in") && msg.len() < 300,
            "{msg}"
        );
        let e =
            parse(&FILE.replace("[sensors]", "[sensors]\npayload_gyro_bandwidth_hz = 1.0e5")).unwrap_err();
        assert!(e.to_string().contains("payload_gyro") && e.to_string().contains("dt <="), "{e}");
        let bad = FILE.replace(
            "pitch = { kind = \"trapezoid\", peak_deg_s = 6.0, ramp_s = 1.0, hold_s = 4.0 }",
            "pitch = { kind = \"piecewise-linear\", t_s = [0.0, 1.0], deg_s = [0.0] }",
        );
        let e = parse(&bad).unwrap_err();
        assert!(e.to_string().contains("command.pitch.deg_s"), "{e}");
    }
}
