//! The FTB design the reproduction runs: what the report and `summary.json` say about it.

use crate::control::Gain;
use crate::synthesis::{Design, FtbDesign};
use serde::Serialize;

/// The paper's published gains, eq 48, K_1..K_4 in the printed order.
pub(crate) fn paper_gains() -> Vec<Gain> {
    crate::paper::eq48_gains()
}

/// A gain as rows, for JSON.
pub(crate) fn rows(k: &Gain) -> [[f64; 4]; 2] {
    let mut r = [[0.0; 4]; 2];
    for (i, row) in r.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = k[(i, j)];
        }
    }
    r
}

/// One labelled setting of the design, for the report's definition list and the summary.
#[derive(Clone, Debug, Serialize)]
pub struct Setting {
    /// Name, e.g. `c2`.
    pub name: String,
    /// Value with units, as text.
    pub value: String,
    /// Where it comes from: `paper` (printed), `chosen` (unstated by the paper, chosen here), ...
    pub source: String,
}

/// The design as the report presents it: the design itself ([`FtbDesign`], whose `c1`, `c2`, `T`,
/// `d` and gains the report quotes) and what is said about it.
#[derive(Clone, Debug, Serialize)]
pub struct DesignView {
    /// The design the FTB runs use and are measured against.
    #[serde(skip)]
    pub ftb: FtbDesign,
    /// How it was obtained, in words.
    pub origin: String,
    /// The settings (c1, c2, T, d, alpha, R, box, model form, weights).
    pub settings: Vec<Setting>,
    /// Whether an independent check passed, and its findings, as lines.
    pub certificate: Vec<String>,
    /// Whether the design carries a certificate that was checked.
    pub certified: Option<bool>,
    /// Closed-loop eigenvalues (re, im) at each vertex, if known.
    pub spectra: Vec<Vec<(f64, f64)>>,
    /// Warnings from the design step.
    pub warnings: Vec<String>,
    /// The full design as JSON (written to `design.json`).
    #[serde(skip)]
    pub json: String,
}

impl DesignView {
    /// The vertex gains as rows, in vertex order.
    pub(crate) fn gain_rows(&self) -> Vec<[[f64; 4]; 2]> {
        self.ftb.gains.iter().map(rows).collect()
    }
}

/// The report's view of the paper study's FTB design `d` (synthesised with the paper's setting,
/// examples/design-paper.toml), with `design`, its certificate's settings, which the FTB runs are
/// measured against.
pub(crate) fn view(d: &Design, design: FtbDesign) -> crate::error::Result<DesignView> {
    use crate::report::sig_trim;
    let st = &d.settings;
    let identity = (0..4).all(|i| (0..4).all(|j| st.r[i][j] == if i == j { 1.0 } else { 0.0 }));
    let theta = if st.theta_min == st.theta_max {
        format!("theta = {} deg", sig_trim(st.theta_min.to_degrees(), 4))
    } else {
        format!(
            "theta in [{}, {}] deg",
            sig_trim(st.theta_min.to_degrees(), 4),
            sig_trim(st.theta_max.to_degrees(), 4)
        )
    };
    let settings = vec![
        setting("c1", &sig_trim(st.c1, 6), "paper, sec. 3"),
        setting("c2", &sig_trim(st.c2, 6), "paper, sec. 3"),
        setting("T", &format!("{} s", sig_trim(st.t, 6)), "paper, sec. 3"),
        setting("d", &sig_trim(st.d, 6), "paper, sec. 3"),
        setting(
            "alpha",
            &format!(
                "{} 1/s (at most ln(c2\u{b2}/c1\u{b2})/T = {})",
                sig_trim(st.alpha, 4),
                sig_trim(st.alpha_cap, 4)
            ),
            "chosen: the paper does not state it",
        ),
        setting(
            "R",
            if identity { "identity (4 x 4)" } else { "see design.json" },
            "chosen: the paper prints none",
        ),
        setting(
            "scheduling box",
            &format!("|omega_ax| <= {} rad/s, |omega_ay| <= {} rad/s, {theta}", st.omega_ax0, st.omega_ay0),
            "0.5 rad/s implied by eqs 49-52; theta chosen (the paper states none)",
        ),
        setting(
            "design model",
            &format!(
                "{:?} LPV form (eqs 23-25{})",
                st.form,
                if format!("{:?}", st.form) == "Paper" { ": B without cos theta" } else { "" }
            ),
            "paper",
        ),
        setting(
            "mode, scheduling",
            &format!("{}, {}", st.mode.name(), st.scheduling.name()),
            "feasibility as in the paper's Remark; exact weights (erratum E13)",
        ),
    ];
    let c = &d.certificate;
    let mut certificate = vec![format!(
        "{}: the LMI layer's eigenvalue check {} and the independent rebuild of every condition from K_j = L_j X^-1 {}.",
        if c.certified { "Certified" } else { "Not certified" },
        if c.lmi_layer_certified { "passed" } else { "failed" },
        if c.certified { "passed" } else { "failed" }
    )];
    certificate.push(format!(
        "lambda1 = {}, lambda2 = {}, lambda3 = {}; smallest margin of (39)-(43) {} (LMI Lab tmin = {}).",
        sig_trim(c.lambda1, 4),
        sig_trim(c.lambda2, 4),
        sig_trim(c.lambda3, 4),
        crate::report::sig(c.min_margin, 3),
        crate::report::sig(d.tmin, 3)
    ));
    certificate.push(format!(
        "c2 = {}; condition (41) admits any c2 >= {}; the Lyapunov certificate itself proves x'Rx <= {}\u{b2} on [0, T].",
        sig_trim(c.c2, 6),
        sig_trim(c.c2_lmi, 4),
        sig_trim(c.c2_lyapunov, 4)
    ));
    let failed: Vec<&str> = c.conditions.iter().filter(|k| !k.passed).map(|k| k.name.as_str()).collect();
    certificate.push(if failed.is_empty() {
        format!("All {} conditions hold with positive margin.", c.conditions.len())
    } else {
        format!("Failed: {}.", failed.join(", "))
    });
    certificate.push(format!(
        "Solver: {} in {} iterations, {} solve(s), {:.3} s.",
        d.solver.status, d.solver.iterations, d.solver.solves, d.solver.solve_time_s
    ));
    let spectra =
        d.spectra.vertices.iter().map(|v| v.eigenvalues.iter().map(|z| (z[0], z[1])).collect()).collect();
    let mut warnings = d.warnings.clone();
    warnings.extend(st.notes.iter().filter(|n| !n.contains("this project's choice")).cloned());
    let view = DesignView {
        origin: format!(
            "synthesised here from the LMIs (39)-(45) with the built-in paper setting ({} mode, {} vertices)",
            st.mode.name(),
            d.gains.len()
        ),
        ftb: design,
        settings,
        certificate,
        certified: Some(c.certified),
        spectra,
        warnings,
        json: d.to_json()?,
    };
    Ok(view)
}

fn setting(name: &str, value: &str, source: &str) -> Setting {
    Setting { name: name.into(), value: value.into(), source: source.into() }
}
