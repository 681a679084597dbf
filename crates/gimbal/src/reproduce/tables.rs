//! The paper's Tables 2 and 3 and the maxima of sec. 4, laid out as the paper lays them out,
//! this project's values beside the paper's, with FTB/PI ratios and the matched PI.

use super::paper_results::{Ctl, Exp, Published, Role, published};
use crate::report::html::{Cell, Mark, Table, Text};
use crate::report::sig;

/// The three numbers per error signal that the tables need (error in rad/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Errors {
    /// IAE, rad.
    pub iae: f64,
    /// ISE, rad^2/s.
    pub ise: f64,
    /// max |e|, rad/s.
    pub max_abs: f64,
}

/// The controllers of a study beyond the paper's four: each with its label and its errors by
/// experiment and role (extra columns of every table).
pub(crate) type Others<'a> = [Other<'a>];

/// One of [`Others`]: a label and the controller's errors by experiment and role.
pub(crate) type Other<'a> = (String, Box<dyn Fn(Exp, Role) -> Option<Errors> + 'a>);

/// Which integral a row shows.
#[derive(Clone, Copy)]
enum Quantity {
    Iae,
    Ise,
}

impl Quantity {
    fn label(self) -> &'static str {
        match self {
            Quantity::Iae => "IAE",
            Quantity::Ise => "ISE",
        }
    }

    fn of(self, e: &Errors) -> f64 {
        match self {
            Quantity::Iae => e.iae,
            Quantity::Ise => e.ise,
        }
    }

    fn of_published(self, p: &Published) -> Option<f64> {
        match self {
            Quantity::Iae => p.iae,
            Quantity::Ise => p.ise,
        }
    }
}

fn ratio_cell(num: Option<f64>, den: Option<f64>, mark: bool) -> Cell {
    match (num, den) {
        (Some(a), Some(b)) if b > 0.0 && a.is_finite() && b.is_finite() => {
            let r = a / b;
            let c = Cell::num_sig(r, 3);
            if mark { c.mark(if r < 1.0 { Mark::Good } else { Mark::Bad }) } else { c }
        }
        _ => Cell::num_str("\u{2014}").mark(Mark::Muted),
    }
}

/// A value: this project's with 4 significant digits, the paper's as printed (`muted`).
fn value_cell(v: Option<f64>, muted: bool) -> Cell {
    match v {
        Some(v) if muted => Cell::num_str(crate::report::sig_trim(v, 4)).mark(Mark::Muted),
        Some(v) => Cell::num(v),
        None => Cell::num_str("not printed").mark(Mark::Muted),
    }
}

/// One table of integrals over two column groups `(experiment, role)`, rows IAE/ISE x
/// paper/this project.
/// One table of integrals: the paper's rows (IAE, ISE) and columns (PI, FTB), this project's
/// values under the paper's, and the two channels of the paper's column groups stacked as row
/// groups so that the table fits a page.
fn integral_table(
    caption: Text,
    groups: [(Exp, Role, &str); 2],
    get: &dyn Fn(Exp, Ctl, Role) -> Option<Errors>,
    others: &Others<'_>,
) -> Table {
    let mut head = vec![Cell::head("").span(2)];
    head.extend(["PI", "FTB", "FTB/PI", "FTB (eq 48)", "PI matched"].map(Cell::head_num));
    head.extend(others.iter().map(|(label, _)| Cell::head_num(label.as_str())));
    let mut t = Table::new(caption).header(head);
    for (exp, role, title) in groups {
        t = t.row(vec![Cell::head(title).span(7 + others.len() as u32).mark(Mark::Strong)]);
        for q in [Quantity::Iae, Quantity::Ise] {
            let pp = published(exp, role, Ctl::Pi).and_then(|p| q.of_published(&p));
            let pf = published(exp, role, Ctl::Ftb).and_then(|p| q.of_published(&p));
            let dash = || Cell::num_str("\u{2014}").mark(Mark::Muted);
            let mut paper = vec![
                Cell::head(q.label()).rows(2),
                Cell::head("paper").mark(Mark::Muted),
                value_cell(pp, true),
                value_cell(pf, true),
                ratio_cell(pf, pp, false).mark(Mark::Muted),
                dash(),
                dash(),
            ];
            paper.extend(others.iter().map(|_| dash()));
            let v = |c: Ctl| get(exp, c, role).map(|e| q.of(&e));
            let (op, of, oe, om) = (v(Ctl::Pi), v(Ctl::Ftb), v(Ctl::FtbEq48), v(Ctl::PiMatched));
            let mut ours = vec![
                Cell::head("this project"),
                value_cell(op, false),
                value_cell(of, false),
                ratio_cell(of, op, true),
                value_cell(oe, false),
                value_cell(om, false),
            ];
            ours.extend(others.iter().map(|(_, g)| value_cell(g(exp, role).map(|e| q.of(&e)), false)));
            t = t.row(paper).row(ours);
        }
    }
    t
}

/// Table 2 of the paper: the tracking errors' IAE and ISE.
pub(crate) fn table2(get: &dyn Fn(Exp, Ctl, Role) -> Option<Errors>, others: &Others<'_>) -> Table {
    integral_table(
        Text::from(format!(
            "Tracking error integrals (\u{201c}error analysis results of elevation and azimuth \
             channels\u{201d}): IAE in rad and ISE in rad\u{b2}/s of the error in rad/s (eq 56), T = {} s.",
            crate::report::sig_trim(super::paper_results::T_EVAL, 3)
        )),
        [
            (Exp::Pitch, Role::Tracking, "Pitch channel error (paper-pitch)"),
            (Exp::Yaw, Role::Tracking, "Yaw channel error (paper-yaw)"),
        ],
        get,
        others,
    )
    .label("Paper's Table 2.")
    .note(
        "FTB is this project's certified design, FTB (eq 48) the paper's published gains: the paper's FTB values are \
         those of eq 48. FTB/PI below 1 means this project's FTB does better than the paper's PI. \u{201c}PI matched\u{201d} \
         is not in the paper: the PI of eq 55 with the FTB design's proportional rate gains.",
    )
}

/// Table 3 of the paper: the coupling errors' IAE and ISE.
pub(crate) fn table3(get: &dyn Fn(Exp, Ctl, Role) -> Option<Errors>, others: &Others<'_>) -> Table {
    integral_table(
        Text::from(format!(
            "Coupling error integrals (\u{201c}coupling interference analysis results\u{201d}): \
             the channel commanded to zero, IAE in rad and ISE in rad\u{b2}/s, T = {} s.",
            crate::report::sig_trim(super::paper_results::T_EVAL, 3)
        )),
        [
            (Exp::Pitch, Role::Coupling, "Yaw channel coupling (paper-pitch)"),
            (Exp::Yaw, Role::Coupling, "Pitch channel coupling (paper-yaw)"),
        ],
        get,
        others,
    )
    .label("Paper's Table 3.")
    .note(table3_reading())
}

/// The reading of Table 3, with the paper's values.
fn table3_reading() -> String {
    let v = |exp: Exp, ctl: Ctl| {
        let p = published(exp, Role::Coupling, ctl);
        match p.and_then(|p| p.iae.zip(p.ise)) {
            Some((iae, ise)) => {
                format!("{} / {}", crate::report::sig_trim(iae, 4), crate::report::sig_trim(ise, 4))
            }
            None => "not printed".to_string(),
        }
    };
    format!(
        "The paper prints three values per row under four headings; read as: yaw coupling PI {}, FTB {}; pitch coupling PI \
         {}; pitch coupling FTB {} (the maxima quoted in the paper's sec. 4 rule out the other assignments, since \
         IAE <= max|e| T).",
        v(Exp::Pitch, Ctl::Pi),
        v(Exp::Pitch, Ctl::Ftb),
        v(Exp::Yaw, Ctl::Pi),
        v(Exp::Yaw, Ctl::Ftb)
    )
}

/// The maximum errors quoted in sec. 4, in deg/s, against this project's.
pub(crate) fn maxima(get: &dyn Fn(Exp, Ctl, Role) -> Option<Errors>, others: &Others<'_>) -> Table {
    let mut t = Table::new(
        "Maximum errors |e| in deg/s, as quoted in the text of the paper's sec. 4, and this project's.",
    )
    .label("Paper's sec. 4 maxima.")
    .header({
        let mut h = vec![
            Cell::head("Experiment").rows(2),
            Cell::head("Error").rows(2),
            Cell::head("PI").span(2),
            Cell::head("FTB").span(2),
            Cell::head("FTB/PI").span(2),
            Cell::head("FTB (eq 48)").rows(2),
            Cell::head("PI matched").rows(2),
        ];
        h.extend(others.iter().map(|(label, _)| Cell::head(label.as_str()).rows(2)));
        h
    })
    .header(vec![
        Cell::head_num("paper"),
        Cell::head_num("ours"),
        Cell::head_num("paper"),
        Cell::head_num("ours"),
        Cell::head_num("paper"),
        Cell::head_num("ours"),
    ]);
    for exp in Exp::ALL {
        for role in Role::ALL {
            let ch = match role {
                Role::Tracking => format!("{} tracking", exp.tracking_channel()),
                Role::Coupling => format!("{} coupling", exp.coupling_channel()),
            };
            let pp = published(exp, role, Ctl::Pi).map(|p| p.max_deg_s);
            let pf = published(exp, role, Ctl::Ftb).map(|p| p.max_deg_s);
            let o = |c: Ctl| get(exp, c, role).map(|e| e.max_abs.to_degrees());
            let (op, of, oe, om) = (o(Ctl::Pi), o(Ctl::Ftb), o(Ctl::FtbEq48), o(Ctl::PiMatched));
            let mut row = Vec::new();
            if role == Role::Tracking {
                row.push(Cell::head(exp.name()).rows(2));
            }
            row.extend([
                Cell::head(ch),
                deg_cell(pp, true),
                deg_cell(op, false),
                deg_cell(pf, true),
                deg_cell(of, false),
                ratio_cell(pf, pp, false).mark(Mark::Muted),
                ratio_cell(of, op, true),
                deg_cell(oe, false),
                deg_cell(om, false),
            ]);
            row.extend(
                others.iter().map(|(_, g)| deg_cell(g(exp, role).map(|e| e.max_abs.to_degrees()), false)),
            );
            t = t.row(row);
        }
    }
    t.note(
        "The paper quotes one or two significant digits, read off its Figs. 4-5; its FTB is the eq-48 design. FTB here is \
         this project's design; \u{201c}ours\u{201d}: this project's values.",
    )
}

fn deg_cell(v: Option<f64>, muted: bool) -> Cell {
    match v {
        Some(v) => {
            let c = Cell::num_str(if muted { crate::report::sig_trim(v, 3) } else { sig(v, 3) });
            if muted { c.mark(Mark::Muted) } else { c }
        }
        None => Cell::num_str("\u{2014}").mark(Mark::Muted),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fake(exp: Exp, ctl: Ctl, role: Role) -> Option<Errors> {
        let base = match (exp, role) {
            (Exp::Pitch, Role::Tracking) => 0.05,
            (Exp::Pitch, Role::Coupling) => 0.36,
            (Exp::Yaw, Role::Tracking) => 0.06,
            (Exp::Yaw, Role::Coupling) => 0.24,
        };
        let f = match ctl {
            Ctl::Pi => 1.0,
            Ctl::PiMatched => 0.3,
            Ctl::Ftb => 2.0,
            Ctl::FtbEq48 => 1.5,
        };
        Some(Errors { iae: base * f, ise: base * base * f * 0.1, max_abs: base * f * 0.3 })
    }

    #[test]
    fn tables_show_paper_and_project_side_by_side() {
        let others: Vec<Other<'_>> =
            vec![("ftb-tuned".to_string(), Box::new(|e, r| fake(e, Ctl::PiMatched, r)))];
        let t2 = table2(&fake, &others).to_text();
        assert!(t2.contains("ftb-tuned"), "{t2}");
        assert!(t2.contains("0.01881") && t2.contains("3.507e-5") && t2.contains("this project"), "{t2}");
        let t3 = table3(&fake, &[]).to_text();
        assert!(t3.contains("0.05914") && t3.contains("not printed"), "{t3}");
        let m = maxima(&fake, &others).to_text();
        assert!(m.contains("ftb-tuned"), "{m}");
        assert!(m.contains("0.14") && m.contains("0.06") && m.contains("yaw coupling"), "{m}");
        eprintln!("{t2}\n{t3}\n{m}");
    }
}
