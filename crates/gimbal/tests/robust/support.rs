//! Strategies shared by the `robust_*` property tests.
#![allow(dead_code)]

use gimbal::model::{GimbalParams, Inertia, Joint};
use proptest::prelude::*;

/// A log-uniform positive value over `decades` decades starting at `lo`.
pub fn log_uniform(lo: f64, decades: f64) -> impl Strategy<Value = f64> {
    (0.0..decades).prop_map(move |e| lo * 10f64.powf(e))
}

/// A friction coefficient: off (0) or log-uniform over 1e-4..1e2.
pub fn friction() -> impl Strategy<Value = f64> {
    prop_oneof![Just(0.0), log_uniform(1e-4, 6.0)]
}

/// Random valid gimbals: inertias over ten decades (1e-6 kg m^2 tiny gimbals to 1e4, i.e. values
/// written in g cm^2 by mistake), friction on or off.
pub fn gimbal_params() -> impl Strategy<Value = GimbalParams> {
    let inertia = || (log_uniform(1e-6, 10.0), log_uniform(1e-6, 10.0), log_uniform(1e-6, 10.0));
    let joint = || (friction(), friction(), friction());
    (inertia(), inertia(), joint(), joint()).prop_map(|(i, o, e, a)| GimbalParams {
        name: "random".into(),
        inner: Inertia { xx: i.0, yy: i.1, zz: i.2 },
        outer: Inertia { xx: o.0, yy: o.1, zz: o.2 },
        elevation: Joint { viscous: e.0, coulomb: e.1, cable: e.2 },
        azimuth: Joint { viscous: a.0, coulomb: a.1, cable: a.2 },
    })
}
