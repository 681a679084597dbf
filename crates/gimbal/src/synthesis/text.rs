//! The text report of a design, as `gimbal design` prints it.

use super::result::Design;
use super::spec::{DesignSetup, Mode};
use crate::format::sig_trim as sig;
use crate::paper::eq48_gains;
use std::fmt::Write as _;

fn is_identity(r: &[Vec<f64>]) -> bool {
    r.iter()
        .enumerate()
        .all(|(i, row)| row.iter().enumerate().all(|(j, v)| *v == if i == j { 1.0 } else { 0.0 }))
}

fn row(v: &[f64]) -> String {
    v.iter().map(|x| format!("{:>11}", sig(*x, 7))).collect::<Vec<_>>().join(" ")
}

/// The report printed for a person.
/// The design as a person reads it (what `gimbal design` prints): the setting, the vertex gains
/// beside the published ones, every condition's margin, LMI Lab's tmin, the certified c2 and the
/// closed-loop spectra, then the warnings.
pub fn design_report(setup: &DesignSetup, d: &Design) -> String {
    let s = &d.settings;
    let mut o = String::new();
    let source =
        setup.source.as_ref().map(|p| p.display().to_string()).unwrap_or("built-in paper setting".into());
    let theta = if s.theta_min == s.theta_max {
        format!("theta = {} deg", sig(s.theta_min.to_degrees(), 6))
    } else {
        format!("theta in [{}, {}] deg", sig(s.theta_min.to_degrees(), 6), sig(s.theta_max.to_degrees(), 6))
    };
    let _ = writeln!(
        o,
        "FTB design ({}, {} mode, {} scheduling, {:?} LPV form, gimbal {}): {} vertices, omega_ax0 = {}, \
         omega_ay0 = {} rad/s, {theta}",
        source,
        s.mode.name(),
        s.scheduling.name(),
        s.form,
        s.gimbal,
        d.vertices.len(),
        s.omega_ax0,
        s.omega_ay0
    );
    let _ = writeln!(
        o,
        "c1 = {}, c2 = {}, T = {} s, d = {}, alpha = {} 1/s (cap ln(c2^2/c1^2)/T = {}), R {}",
        s.c1,
        s.c2,
        s.t,
        s.d,
        sig(s.alpha, 6),
        sig(s.alpha_cap, 6),
        if is_identity(&s.r) { "= I".to_string() } else { format!("= {:?}", s.r) }
    );
    if let Some(k) = s.gain_bound {
        let _ = writeln!(o, "gain bound ||K_j||_2 <= {k} N m s/rad");
    }
    let c = &d.certificate;
    if let Some(pr) = &c.pole_region {
        let part = |v: Option<f64>, f: &dyn Fn(f64) -> String| v.map(f);
        let parts: Vec<String> = [
            part(pr.decay_rate, &|v| format!("Re <= -{} 1/s (decay rate)", sig(v, 6))),
            part(pr.min_damping, &|v| format!("damping >= {}", sig(v, 6))),
            part(pr.max_frequency, &|v| format!("|lambda| <= {} rad/s", sig(v, 6))),
        ]
        .into_iter()
        .flatten()
        .collect();
        let _ =
            writeln!(o, "pole region certified for every frozen pole of the polytope: {}", parts.join(", "));
    }
    if let Some(sigma) = c.decay_rate_max {
        let _ = writeln!(
            o,
            "max-decay: largest certified decay rate {} 1/s ({} solves of the bisection); deployed at {} of it",
            sig(sigma, 6),
            d.decay_search.as_ref().map_or(0, Vec::len),
            s.decay_search.map_or(1.0, |ds| ds.backoff)
        );
    }
    if let Some(g) = c.gamma {
        let outputs =
            s.hinf.as_ref().map(|h| h.outputs.clone()).unwrap_or(super::spec::Hinf::RATE_ERRORS.to_vec());
        let min = c
            .gamma_min
            .map(|m| format!(" (min-gamma: minimum {}, backed off)", sig(m, 6)))
            .unwrap_or_default();
        let _ = writeln!(
            o,
            "L2 gain from w (N m) to z = x{outputs:?} (rad/s) certified <= {} rad/(N m s){min}",
            sig(g, 6)
        );
    }
    for n in &s.notes {
        let _ = writeln!(o, "note: {n}");
    }
    if let Some(ls) = &d.loop_search {
        loop_search_text(&mut o, ls);
    }
    if let Some(b) = &d.budget {
        budget_text(&mut o, b);
        if let Some(p) = &d.peak_bound {
            let _ = writeln!(
                o,
                "peak guarantee for amplitude-bounded disturbances (invariant ellipsoid, |w| <= {} / {} N m, the \
                 budget at errors up to {} / {} deg/s): |e_y| <= {} deg/s, |e_z| <= {} deg/s at all times from rest \
                 (one ellipsoid per error, alpha = {} 1/s, {} solves)",
                sig(p.disturbance[0], 4),
                sig(p.disturbance[1], 4),
                sig(p.error_bound_assumed.first().copied().unwrap_or(f64::NAN).to_degrees(), 4),
                sig(p.error_bound_assumed.get(1).copied().unwrap_or(f64::NAN).to_degrees(), 4),
                sig(p.bound[0].to_degrees(), 4),
                sig(p.bound[1].to_degrees(), 4),
                p.alpha.iter().map(|a| sig(*a, 4)).collect::<Vec<_>>().join(" / "),
                p.solves
            );
        }
    }
    let _ = writeln!(
        o,
        "\nvertex gains K_j (u = K(p) x, x = [int w_ey rad, w_ey rad/s, int w_ez rad, w_ez rad/s]; N m/rad, N m s/rad)"
    );
    let paper = d.paper_comparison.as_ref().map(|_| eq48_gains());
    let ours = d.gain_matrices();
    for (j, (k, v)) in ours.iter().zip(&d.vertices).enumerate() {
        let label = format!("K{} (omega_ax {:+}, omega_ay {:+})", j + 1, v.omega_ax, v.omega_ay);
        let _ = writeln!(o, "  {label}");
        for i in 0..2 {
            let mine = row(&[k[(i, 0)], k[(i, 1)], k[(i, 2)], k[(i, 3)]]);
            match &paper {
                Some(p) => {
                    let pk = &p[j];
                    let theirs = row(&[pk[(i, 0)], pk[(i, 1)], pk[(i, 2)], pk[(i, 3)]]);
                    let head = if i == 0 { "paper eq 48:" } else { "            " };
                    let _ = writeln!(o, "    [{mine} ]   {head} [{theirs} ]");
                }
                None => {
                    let _ = writeln!(o, "    [{mine} ]");
                }
            }
        }
    }
    if let Some(c) = &d.paper_comparison {
        let diffs: Vec<String> = c.relative_difference.iter().map(|r| format!("{r:.3}")).collect();
        let _ = writeln!(
            o,
            "  ||K_j - K_j(eq 48)||_F / ||K_j(eq 48)||_F = {} (a feasibility problem has many solutions; \
             docs/synthesis.md)",
            diffs.join(", ")
        );
    }
    let _ = writeln!(
        o,
        "\ncertificate: {} (LMI layer: {}; independent check from K_j X: {}), lambda1 = {}, lambda2 = {}, \
         lambda3 = {}",
        if c.certified { "CERTIFIED" } else { "NOT certified" },
        if c.lmi_layer_certified { "passed" } else { "failed" },
        if c.certified { "passed" } else { "failed" },
        sig(c.lambda1, 6),
        sig(c.lambda2, 6),
        sig(c.lambda3, 6)
    );
    let _ = writeln!(o, "  margin (lambda_min of F in F > 0)  condition");
    for cond in &c.conditions {
        let _ = writeln!(
            o,
            "  {:>12}  {}  {}",
            format!("{:.4e}", cond.margin),
            if cond.passed { "ok  " } else { "FAIL" },
            cond.name
        );
    }
    let mode_c2 = match s.mode {
        Mode::MinC2 => format!("smallest certified c2 = {} (at alpha = {})", sig(c.c2, 7), sig(s.alpha, 6)),
        Mode::Analysis => format!(
            "smallest certified c2 for these gains = {} (at alpha = {})",
            sig(c.c2, 7),
            sig(s.alpha, 6)
        ),
        _ => format!("c2 = {}", c.c2),
    };
    let _ = writeln!(
        o,
        "  {mode_c2}; (41) admits c2 >= {}; the Lyapunov certificate proves x'Rx <= {}^2 on [0, T]",
        sig(c.c2_lmi, 6),
        sig(c.c2_lyapunov, 6)
    );
    let _ = writeln!(
        o,
        "  min margin (39)-(43) = {:.4e}; LMI Lab tmin = {:.4e} (negative: strictly feasible)",
        c.min_margin, d.tmin
    );
    if let Some(tol) = &d.tolerance {
        let _ = writeln!(
            o,
            "  peak-error tolerance |e_y|, |e_z| <= {}, {} deg/s (integrals within {}, {} deg): the certificate \
             guarantees |e_y| <= {} deg/s, |e_z| <= {} deg/s (c2 sqrt((R^-1)_ii))",
            sig(tol.peak_error_deg_s[0], 4),
            sig(tol.peak_error_deg_s[1], 4),
            sig(tol.integral_deg[0], 4),
            sig(tol.integral_deg[1], 4),
            sig(tol.guaranteed_peak_deg_s[0], 4),
            sig(tol.guaranteed_peak_deg_s[1], 4)
        );
    }
    if let Some(points) = &d.alpha_search {
        let _ = writeln!(o, "\nalpha line search ({} solves):", d.solver.solves);
        for p in points {
            let c2 = p.c2.map(|v| sig(v, 7)).unwrap_or("infeasible".into());
            let k = p.gain_norm.map(|v| format!(", max ||K_j|| = {}", sig(v, 5))).unwrap_or_default();
            let _ = writeln!(o, "  alpha = {:<10} c2 = {c2}{k}", sig(p.alpha, 5));
        }
    }
    let _ = writeln!(o, "\nclosed-loop eigenvalues (1/s):");
    for (j, v) in d.spectra.vertices.iter().enumerate() {
        let ev: Vec<String> = v
            .eigenvalues
            .iter()
            .map(|e| if e[1] == 0.0 { sig(e[0], 5) } else { format!("{}{:+}i", sig(e[0], 5), sig(e[1], 5)) })
            .collect();
        let _ = writeln!(o, "  A{0} + B{0} K{0}: {1}", j + 1, ev.join(", "));
    }
    let g = &d.spectra.grid_worst;
    let _ = writeln!(
        o,
        "  box grid ({} points, A(p) + B(p) K(p)): largest real part {} at omega_ax = {}, omega_ay = {}, theta = {} deg",
        d.spectra.grid_points,
        sig(g.max_real, 5),
        sig(g.omega_ax, 4),
        sig(g.omega_ay, 4),
        sig(g.theta.to_degrees(), 4)
    );
    let _ = writeln!(
        o,
        "solver: {} in {} iterations, {} solve(s), {:.3} s",
        d.solver.status, d.solver.iterations, d.solver.solves, d.solver.solve_time_s
    );
    for w in &d.warnings {
        let _ = writeln!(o, "warning: {w}");
    }
    o
}

/// What the search for a design to a `[loop]` tried, and what it cost.
fn loop_search_text(o: &mut String, s: &super::loop_spec::LoopSearch) {
    let p = &s.spec;
    let _ = writeln!(
        o,
        "designed to the loop as it runs ([loop]): {} Hz, {} sample(s) of computation delay, PM >= {} deg, GM >= {} dB \
         on each axis at every vertex, peak torque <= {} / {} N m{}; tuned on {}",
        sig(p.sample_rate_hz, 6),
        p.computation_delay_samples,
        p.phase_margin_deg,
        p.gain_margin_db,
        p.torque_max_nm[0],
        p.torque_max_nm[1],
        p.max_crossover_hz.map(|f| format!(", crossover <= {f} Hz")).unwrap_or_default(),
        s.experiments.join(", ")
    );
    let _ = writeln!(
        o,
        "the search: {} LMI solves, {} closed-loop runs, {} margin checks in {:.2} s ({:.2} s of work)",
        s.lmi_solves, s.runs, s.margin_checks, s.seconds, s.work_s
    );
    for (disk, verdict) in &s.lmi_designs {
        let _ = writeln!(
            o,
            "  LMI design, max-decay in the disk {} rad/s and the damping cone: {verdict}",
            sig(*disk, 4)
        );
    }
    for c in &s.candidates {
        let _ = writeln!(
            o,
            "  finalist (disk {} rad/s): gain trims {} / {}, integral trims {} / {}; IAE {} / {} rad, peak torque {} / {} \
             N m, PM {} / {} deg, GM {} / {} dB: {}",
            sig(c.disk_rad_s, 4),
            sig(c.gain_scale[0], 4),
            sig(c.gain_scale[1], 4),
            sig(c.integral_scale[0], 3),
            sig(c.integral_scale[1], 3),
            sig(c.iae[0], 4),
            sig(c.iae[1], 4),
            sig(c.peak_torque[0], 3),
            sig(c.peak_torque[1], 3),
            sig(c.phase_margin_deg[0], 4),
            sig(c.phase_margin_deg[1], 4),
            sig(c.gain_margin_db[0], 3),
            sig(c.gain_margin_db[1], 3),
            c.verdict
        );
    }
}

/// The budget's breakdown: one line per cause, then the sum.
fn budget_text(o: &mut String, b: &super::budget::DisturbanceBudget) {
    let _ = writeln!(
        o,
        "disturbance budget (int_0^T w'w <= d^2 for every run within the bounds, T = {} s; {}):",
        b.t, b.g
    );
    let _ = writeln!(o, "  {:<8} {:>10} {:>10} {:>12}  what", "cause", "peak el", "peak az", "T |peak|^2");
    for t in &b.terms {
        let _ = writeln!(
            o,
            "  {:<8} {:>10} {:>10} {:>12}  {}",
            t.cause,
            sig(t.peak[0], 4),
            sig(t.peak[1], 4),
            sig(t.energy, 4),
            t.what
        );
    }
    let _ = writeln!(
        o,
        "  {:<8} {:>10} {:>10} {:>12}  d^2 = T (b_el^2 + b_az^2) = {}, d = {} (peaks in N m; LOS-rate errors \
         up to {}, {} deg/s)",
        "sum",
        sig(b.peak[0], 4),
        sig(b.peak[1], 4),
        sig(b.d2, 4),
        sig(b.d2, 5),
        sig(b.d, 5),
        sig(b.error_bound[0].to_degrees(), 4),
        sig(b.error_bound[1].to_degrees(), 4)
    );
}
