//! The study's `report.html` (its `summary.json` is [`super::summary`]).

use super::Study;
use crate::control::Channel;
use crate::error::Result;
use crate::report::plot::{Dash, Figure, PALETTE, Panel, Range, Series};
use crate::report::{Cell, Report, Table, num};

fn opt(v: Option<f64>) -> String {
    v.map(num).unwrap_or_else(|| "inf".to_string())
}

fn deg(v: &[f64]) -> Vec<f64> {
    v.iter().map(|x| x.to_degrees()).collect()
}

/// The frequency-domain section: the margins table and one Bode figure per axis, every controller
/// at every design point (also in `reproduce`'s report).
pub(crate) fn frequency_section(r: &mut Report, s: &Study) -> Result<()> {
    r.section("Frequency domain");
    r.para(
        "The loop gain L of each axis, broken at that axis' motor torque with the other loop closed, from the \
         linear design model (derived form) at each design point of each controller: the vertices of a scheduled \
         design, the centre of the study's design box for a fixed-gain controller. Crossover where |L| = 1, phase \
         margin 180 deg + arg L there, gain margin where arg L = -180 deg (inf: never), bandwidth where the \
         closed loop |L/(1+L)| falls below -3 dB. |S| = |1/(1+L)| is the fraction of a torque disturbance \
         (base-motion friction drag, cable, Coulomb) the loop leaves on that axis; negative dB is rejection. \
         A sampled controller is analysed exactly as simulated (sampler, forward-Euler controller, zero-order \
         hold); its row `+1 sample` adds one sample of computation delay.",
    );
    let freqs: Vec<f64> = {
        let mut f: Vec<f64> = s.experiments.iter().flat_map(|e| e.base_frequencies_hz.clone()).collect();
        f.sort_by(f64::total_cmp);
        f.dedup();
        f
    };
    let mut labels: Vec<String> = [
        "controller",
        "point",
        "axis",
        "stable",
        "crossover (Hz)",
        "phase margin (deg)",
        "gain margin (dB)",
        "bandwidth (Hz)",
        "peak |S| (dB)",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    labels.extend(freqs.iter().map(|f| format!("|S| at {} Hz (dB)", num(*f))));
    let label_refs: Vec<&str> = labels.iter().map(String::as_str).collect();
    let mut t = Table::new("Loop margins, bandwidth and disturbance rejection per design point")
        .num_columns(&label_refs)
        .id("tab-frequency");
    for (c, pts) in s.controllers.iter().zip(&s.frequency) {
        for p in pts {
            let mut cases = vec![(p.label.clone(), &p.analysis)];
            if let Some(d) = &p.with_delay {
                cases.push((format!("{} +1 sample", p.label), d));
            }
            for (label, a) in cases {
                for ax in &a.axes {
                    let mut row = vec![
                        Cell::text(c.setup.name.as_str()),
                        Cell::text(label.as_str()),
                        Cell::text(ax.axis.as_str()),
                        Cell::text(if a.stable { "yes" } else { "NO" }),
                        Cell::num_str(opt(ax.crossover_hz)),
                        Cell::num_str(opt(ax.phase_margin_deg)),
                        Cell::num_str(opt(ax.gain_margin_db)),
                        Cell::num_str(opt(ax.bandwidth_hz)),
                        Cell::num(ax.peak_sensitivity_db),
                    ];
                    row.extend(ax.sensitivity.iter().map(|x| Cell::num(x.sensitivity_db)));
                    t = t.row(row);
                }
            }
        }
    }
    r.table(t);
    for ch in [Channel::Pitch, Channel::Yaw] {
        let i = ch as usize;
        let mut mag = Panel::new(
            format!("|L| of the {} loop", ch.as_str()),
            "log10 frequency (Hz): 0 = 1 Hz, 2 = 100 Hz",
            "magnitude (dB)",
        );
        let mut ph = Panel::new(
            format!("arg L of the {} loop", ch.as_str()),
            "log10 frequency (Hz): 0 = 1 Hz, 2 = 100 Hz",
            "phase (deg)",
        );
        let mut sens = Panel::new(
            format!("sensitivity |S| of the {} loop", ch.as_str()),
            "log10 frequency (Hz): 0 = 1 Hz, 2 = 100 Hz",
            "|S| (dB)",
        );
        for (k, (c, pts)) in s.controllers.iter().zip(&s.frequency).enumerate() {
            for (j, p) in pts.iter().enumerate() {
                let b = &p.analysis.axes[i].bode;
                let x: Vec<f64> = b.frequency_hz.iter().map(|f| f.log10()).collect();
                let name = if pts.len() > 1 {
                    format!("{} {}", c.setup.name, p.label)
                } else {
                    c.setup.name.clone()
                };
                let dash = if j == 0 { Dash::Solid } else { Dash::Dashed };
                let col = PALETTE[k % 8];
                mag = mag.series(
                    Series::new(name.as_str(), x.clone(), b.magnitude_db.clone()).color(col).dash(dash),
                );
                ph = ph
                    .series(Series::new(name.as_str(), x.clone(), b.phase_deg.clone()).color(col).dash(dash));
                sens = sens
                    .series(Series::new(name.as_str(), x, b.sensitivity_db.clone()).color(col).dash(dash));
            }
        }
        mag = mag.hline(0.0, "0 dB", crate::report::plot::GREY);
        ph = ph.hline(-180.0, "-180 deg", crate::report::plot::GREY);
        for f in &freqs {
            sens = sens.vline(f.log10(), format!("{} Hz", num(*f)), crate::report::plot::GREY);
        }
        let fig = Figure::stacked("", vec![mag, ph, sens]).share_x().size(960, 280);
        r.figure(
            &fig,
            format!(
                "Bode plot of the {} loop gain and its sensitivity, every controller at every design point \
                 (vertices dashed after the first); vertical lines: the base-motion frequencies",
                ch.as_str()
            ),
            Some(&format!("fig-bode-{}", ch.as_str())),
        )?;
    }

    Ok(())
}

/// The setup's tables: the gimbal, its joints, the experiments and the controllers (also in
/// `reproduce`'s report, whose Setup is the study's with the paper's setting added).
pub(crate) fn setup_tables(r: &mut Report, s: &Study) {
    let g = &s.setup.gimbal_params;
    r.table(
        Table::new("The gimbal (SI units)")
            .num_columns(&["", "J_xx (kg m^2)", "J_yy (kg m^2)", "J_zz (kg m^2)"])
            .row(vec![
                Cell::text("inner (elevation) gimbal E"),
                Cell::num(g.inner.xx),
                Cell::num(g.inner.yy),
                Cell::num(g.inner.zz),
            ])
            .row(vec![
                Cell::text("outer (azimuth) gimbal A"),
                Cell::num(g.outer.xx),
                Cell::num(g.outer.yy),
                Cell::num(g.outer.zz),
            ])
            .id("tab-gimbal"),
    );
    r.table(
        Table::new("The joints")
            .num_columns(&["joint", "viscous (N m s/rad)", "Coulomb (N m)", "cable (N m/rad)"])
            .row(vec![
                Cell::text("elevation"),
                Cell::num(g.elevation.viscous),
                Cell::num(g.elevation.coulomb),
                Cell::num(g.elevation.cable),
            ])
            .row(vec![
                Cell::text("azimuth"),
                Cell::num(g.azimuth.viscous),
                Cell::num(g.azimuth.coulomb),
                Cell::num(g.azimuth.cable),
            ]),
    );
    let mut t = Table::new("The experiments (each on this study's gimbal)").columns(&[
        "experiment",
        "source",
        "duration",
        "command",
        "plant",
        "base-motion frequencies",
    ]);
    for e in &s.experiments {
        let x = &e.experiment;
        t = t.row(vec![
            Cell::text(e.name.as_str()),
            Cell::text(e.source.as_str()),
            Cell::text(crate::report::qty(x.scenario.timing.duration(), "s")),
            Cell::text(x.command.commanded_channel().map(|c| c.as_str()).unwrap_or("none")),
            Cell::text(x.scenario.describe_plant()),
            Cell::text(if e.base_frequencies_hz.is_empty() {
                "still base".to_string()
            } else {
                e.base_frequencies_hz
                    .iter()
                    .map(|f| crate::report::qty(*f, "Hz"))
                    .collect::<Vec<_>>()
                    .join(", ")
            }),
        ]);
    }
    r.table(t.id("tab-experiments"));
    let mut t = Table::new("The controllers").columns(&["controller", "kind", "what", "timing"]);
    for c in &s.controllers {
        t = t.row(vec![
            Cell::text(c.setup.name.as_str()),
            Cell::text(c.setup.kind().name()),
            Cell::text(c.description.as_str()),
            Cell::text(match c.setup.sample_rate_hz() {
                Some(f) => format!("sampled at {}, ZOH", crate::report::qty(f, "Hz")),
                None => "continuous".to_string(),
            }),
        ]);
    }
    r.table(t.id("tab-controllers"));
}

/// The report.
pub(crate) fn build(s: &Study) -> Result<Report> {
    let g = &s.setup.gimbal_params;
    let mut r = Report::new(format!("Study {}: LOS stabilization of the {} gimbal", s.setup.name, g.name));
    r.subtitle(format!(
        "gimbal {} ({}); {} experiment(s): {}; {} controller(s): {}. Written by gimbal {}.",
        g.name,
        s.setup.gimbal,
        s.experiments.len(),
        s.experiments.iter().map(|e| e.name.as_str()).collect::<Vec<_>>().join(", "),
        s.controllers.len(),
        s.controllers.iter().map(|c| c.setup.name.as_str()).collect::<Vec<_>>().join(", "),
        env!("CARGO_PKG_VERSION")
    ));

    r.section("Setup");
    setup_tables(&mut r, s);

    r.section("Time domain");
    r.para(
        "Errors are command minus true line-of-sight rate (eq 56): IAE in rad, ISE in rad^2/s, peaks in deg/s. \
         Every number has 4 significant digits.",
    );
    for (ei, e) in s.experiments.iter().enumerate() {
        let mut t = Table::new(format!("`{}`: error statistics per axis", e.name)).num_columns(&[
            "controller",
            "pitch IAE (rad)",
            "pitch ISE (rad^2/s)",
            "pitch max |e| (deg/s)",
            "yaw IAE (rad)",
            "yaw ISE (rad^2/s)",
            "yaw max |e| (deg/s)",
        ]);
        let mut pitch =
            Panel::new("(a) pitch error e_y", "time (s)", "error (deg/s)").y_range(Range::Symmetric);
        let mut yaw = Panel::new("(b) yaw error e_z", "time (s)", "error (deg/s)").y_range(Range::Symmetric);
        for (k, run) in s.runs.iter().filter(|r| r.experiment == ei).enumerate() {
            let m = &run.run.metrics;
            let name = &s.controllers[run.controller].setup.name;
            t = t.row(vec![
                Cell::text(name.as_str()),
                Cell::num(m.pitch.iae),
                Cell::num(m.pitch.ise),
                Cell::num(m.pitch.max_abs_deg_s()),
                Cell::num(m.yaw.iae),
                Cell::num(m.yaw.ise),
                Cell::num(m.yaw.max_abs_deg_s()),
            ]);
            let tr = &run.run.trajectory;
            let dash = [Dash::Solid, Dash::Dashed, Dash::Dotted][k % 3];
            pitch = pitch.series(
                Series::new(name.as_str(), tr.plant.t.clone(), deg(&tr.e_y)).color(PALETTE[k % 8]).dash(dash),
            );
            yaw = yaw.series(
                Series::new(name.as_str(), tr.plant.t.clone(), deg(&tr.e_z)).color(PALETTE[k % 8]).dash(dash),
            );
        }
        r.table(t.id(format!("tab-run-{}", e.name)));
        let fig = Figure::stacked("", vec![pitch, yaw]).share_x().size(960, 300);
        r.figure(
            &fig,
            format!("`{}`: tracking errors of every controller", e.name),
            Some(&format!("fig-run-{}", e.name)),
        )?;
    }

    frequency_section(&mut r, s)?;

    r.section("Provenance");
    r.para(format!(
        "Study `{}` ({}); gimbal `{}` from {}; experiments: {}; controllers: {}. Files: summary.json (every \
         number above), one CSV per run (EXPERIMENT-CONTROLLER.csv), design-NAME.json per design file.",
        s.setup.name,
        s.setup.file.as_ref().map(|p| p.display().to_string()).unwrap_or_else(|| "no file".into()),
        g.name,
        s.setup.gimbal,
        s.experiments.iter().map(|e| format!("{} ({})", e.name, e.source)).collect::<Vec<_>>().join("; "),
        s.controllers
            .iter()
            .map(|c| format!("{} ({})", c.setup.name, c.description))
            .collect::<Vec<_>>()
            .join("; "),
    ));
    r.footer(format!("gimbal {} study report", env!("CARGO_PKG_VERSION")));
    Ok(r)
}
