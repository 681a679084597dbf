//! The results the paper publishes in sec. 4: Table 2 (tracking error integrals), Table 3
//! (coupling error integrals) and the maximum errors quoted in the text, with the reading of
//! Table 3 this project uses.
//!
//! Units as printed: IAE and ISE of the error in rad/s (IAE in rad, ISE in rad^2/s; the values
//! are consistent with rad/s and not with deg/s, see `docs/experiments.md`), maxima in deg/s.
//!
//! **Table 3 as printed** has the headings "Yaw channel coupling | Pitch channel coupling" over
//! "PI controller | FTB controller", but only three values per row: IAE 0.05914, 0.0143, 0.01882
//! and ISE 4.3e-4, 2.524e-5, 3.371e-5. The maxima quoted in the text bound each IAE by
//! `max|e| T`: the FTB pitch coupling (0.06 deg/s) allows at most 0.0136 rad, so neither 0.0143
//! nor 0.01882 is it; the PI pitch coupling (0.14 deg/s) allows 0.0318, so 0.05914 is not it.
//! Read here: yaw coupling PI 0.05914 / 4.3e-4, yaw coupling FTB 0.0143 / 2.524e-5, pitch
//! coupling PI 0.01882 / 3.371e-5, pitch coupling FTB not printed.

use serde::Serialize;

/// The two experiments of sec. 4.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum Exp {
    /// The pitch channel tracks the command; yaw is commanded to zero (Fig. 4).
    Pitch,
    /// The yaw channel tracks the command; pitch is commanded to zero (Fig. 5).
    Yaw,
}

impl Exp {
    /// Both, in the paper's order.
    pub const ALL: [Exp; 2] = [Exp::Pitch, Exp::Yaw];

    /// The built-in experiment's name.
    pub fn name(self) -> &'static str {
        match self {
            Exp::Pitch => "paper-pitch",
            Exp::Yaw => "paper-yaw",
        }
    }

    /// The commanded channel, in words.
    pub(crate) fn tracking_channel(self) -> &'static str {
        match self {
            Exp::Pitch => "pitch",
            Exp::Yaw => "yaw",
        }
    }

    /// The channel commanded to zero, in words.
    pub(crate) fn coupling_channel(self) -> &'static str {
        match self {
            Exp::Pitch => "yaw",
            Exp::Yaw => "pitch",
        }
    }
}

/// The controllers compared.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum Ctl {
    /// The paper's PI, eq 55.
    Pi,
    /// A PI with the FTB design's proportional gains and the paper's zero (not in the paper).
    PiMatched,
    /// The FTB gain-scheduled state feedback of this project's design.
    Ftb,
    /// The FTB state feedback with the paper's published gains, eq 48 (the paper's own FTB).
    FtbEq48,
}

impl Ctl {
    /// All of them, in report order.
    pub(crate) const ALL: [Ctl; 4] = [Ctl::Pi, Ctl::PiMatched, Ctl::Ftb, Ctl::FtbEq48];

    /// The controller's command-line name.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Ctl::Pi => "pi",
            Ctl::PiMatched => "pi-matched",
            Ctl::Ftb => "ftb",
            Ctl::FtbEq48 => "ftb-eq48",
        }
    }

    /// The name in tables and legends.
    pub(crate) fn label(self) -> &'static str {
        match self {
            Ctl::Pi => "PI",
            Ctl::PiMatched => "PI matched",
            Ctl::Ftb => "FTB",
            Ctl::FtbEq48 => "FTB (eq 48)",
        }
    }
}

/// Which error of an experiment.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum Role {
    /// The commanded channel's error.
    Tracking,
    /// The other channel's error (commanded to zero).
    Coupling,
}

impl Role {
    /// Both.
    pub(crate) const ALL: [Role; 2] = [Role::Tracking, Role::Coupling];

    /// The key in `summary.json`.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Role::Tracking => "tracking",
            Role::Coupling => "coupling",
        }
    }
}

pub(crate) use crate::paper::Published;

/// The paper's value for an experiment, role and controller (`None` for `pi-matched`, which the
/// paper does not have), from [`crate::paper::PUBLISHED`]. The paper's FTB values are those of its
/// eq-48 gains: `Ftb` and `FtbEq48` get the same.
pub(crate) fn published(exp: Exp, role: Role, ctl: Ctl) -> Option<Published> {
    let ctl = match ctl {
        Ctl::Pi => "pi",
        Ctl::Ftb | Ctl::FtbEq48 => "ftb",
        Ctl::PiMatched => return None,
    };
    crate::paper::PUBLISHED
        .iter()
        .find(|(e, r, c, _)| *e == exp.name() && *r == role.name() && *c == ctl)
        .map(|(_, _, _, p)| *p)
}

/// Length of the paper's evaluation window, s.
pub(crate) const T_EVAL: f64 = crate::paper::EVALUATION_WINDOW_S;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_published_iae_respects_its_quoted_maximum() {
        // IAE <= max|e| T is what the reading of Table 3 rests on.
        for exp in Exp::ALL {
            for role in Role::ALL {
                for ctl in [Ctl::Pi, Ctl::Ftb] {
                    let p = published(exp, role, ctl).unwrap();
                    if let Some(iae) = p.iae {
                        assert!(iae <= p.max_deg_s.to_radians() * T_EVAL, "{exp:?} {role:?} {ctl:?}");
                    }
                    if let (Some(iae), Some(ise)) = (p.iae, p.ise) {
                        // Cauchy-Schwarz: IAE^2 <= T ISE.
                        assert!(iae * iae <= T_EVAL * ise * 1.0001, "{exp:?} {role:?} {ctl:?}");
                    }
                }
            }
        }
    }
}
