//! The C99 template: `gimbal_controller.h` and `gimbal_controller.c`.

use super::law::{LawKind, Precision, SampledLaw, Status};
use super::{ExportSummary, Meta, literal, scheduled_sides};
use std::fmt::Write as _;

fn ty(p: Precision) -> &'static str {
    match p {
        Precision::F64 => "double",
        Precision::F32 => "float",
    }
}

/// A literal of the precision's type (`1e0`, `1e0f`).
fn lit(v: f64, p: Precision) -> String {
    match p {
        Precision::F64 => literal(v, p),
        Precision::F32 => format!("{}f", literal(v, p)),
    }
}

fn base_len(law: &SampledLaw) -> usize {
    if law.schedules_theta() { 3 } else { 2 }
}

/// The law in words, shared by the C header and the Rust crate's documentation (each line is
/// prefixed by the caller).
pub(crate) fn law_text(law: &SampledLaw, summary: &ExportSummary, precision: Precision) -> Vec<String> {
    let mut v = Vec::new();
    let o = &summary.ops;
    match &law.kind {
        LawKind::Scheduled { gains, sides } => {
            let sch = scheduled_sides(sides);
            let names = ["omega_ax", "omega_ay", "theta"];
            v.push("Gain-scheduled state feedback u = K(p) x (the FTB design), one call per sample:".into());
            v.push("  x = [z_y, e_y, z_z, e_z], e = gyro - cmd, z = the integrals of e (the state).".into());
            if sch.is_empty() {
                v.push("  The box is a single point: K is the one vertex gain (w_1 = 1).".into());
            } else {
                let list: Vec<&str> = sch.iter().map(|(i, _)| names[*i]).collect();
                v.push(format!(
                    "  1. Clamp {} onto the design's box, v = min(max(p, lo), hi), and take the",
                    list.join(", ")
                ));
                v.push(
                    "     interpolation factor l = (v - lo) / (hi - lo) of each (clamped to [0, 1]).".into(),
                );
                v.push(format!(
                    "  2. Exact convex weights of the {} box vertices: w_j = product of (1 - l) or l",
                    gains.len()
                ));
                v.push(
                    "     per side (low end first; omega_ax varies fastest, then omega_ay, then theta)."
                        .into(),
                );
            }
            v.push(
                "  3. K = sum_j w_j K_j element by element (starting from 0, in vertex order), then".into(),
            );
            v.push("     u = K x with each row summed left to right.".into());
            v.push("  4. Afterwards z <- z + Ts e (forward Euler).".into());
        }
        LawKind::Pi { .. } => {
            v.push("PI rate compensator of eq 55, kp (s + zero)/s per axis, one call per sample:".into());
            v.push("  e = cmd - gyro, u = kp (e + zero z), then z <- z + Ts e (forward Euler).".into());
        }
    }
    v.extend(limits_text(law, summary, precision));
    v.push(format!(
        "Per step: {} multiplications, {} additions/subtractions, {} divisions, {} comparisons.",
        o.mul, o.add, o.div, o.cmp
    ));
    v.push(format!(
        "State: {} bytes; constants: {} bytes ({}).",
        summary.state_bytes,
        summary.constant_bytes,
        precision.name()
    ));
    v
}

/// The limits, the faults and the floating point, in words (C header and Rust documentation).
pub(crate) fn limits_text(law: &SampledLaw, summary: &ExportSummary, precision: Precision) -> Vec<String> {
    let mut v = Vec::new();
    let f = |x: f64| crate::report::sig(x, 4);
    match &summary.torque_limit {
        Some((t, from)) => {
            v.push(format!(
                "Torque limit ({from}): |T_el| <= {} N m, |T_az| <= {} N m. Each torque is clamped",
                literal(t[0], Precision::F64),
                literal(t[1], Precision::F64)
            ));
            v.push("  to its limit; anti-windup by conditional integration: an axis' integrator (z_y for".into());
            v.push("  T_el, z_z for T_az) is held on a sample where its unlimited torque is beyond the".into());
            v.push("  limit and integrating would push it further (du/dz times e of the torque's sign).".into());
            v.push("  Status SATURATED reports such a sample.".into());
        }
        None => v.push("No torque limit (neither the design nor --torque-max gives one): no saturation, so no anti-windup.".into()),
    }
    match (summary.certified_torque, &summary.torque_limit) {
        (Some(c), Some((t, _))) if c[0] <= t[0] && c[1] <= t[1] => {
            v.push(format!(
                "Certificate: on its region x'Rx < c2^2 the torque is at most {} / {} N m (el/az), within",
                f(c[0]),
                f(c[1])
            ));
            v.push(
                "  the limit: certified trajectories never saturate, so the certificate holds as limited."
                    .into(),
            );
        }
        (Some(c), Some(_)) => {
            v.push(format!(
                "Certificate: it assumes the loop does not saturate. Its region x'Rx < c2^2 allows up to {} / {}",
                f(c[0]),
                f(c[1])
            ));
            v.push(
                "  N m (el/az), beyond the limit: the guarantee covers the limited loop only while the"
                    .into(),
            );
            v.push("  torque stays within the limit (no SATURATED status).".into());
        }
        (Some(c), None) => {
            v.push(format!(
                "Certificate: it assumes unlimited torque; its region x'Rx < c2^2 needs up to {} / {} N m",
                f(c[0]),
                f(c[1])
            ));
            v.push("  (el/az): the motors must deliver that for the guarantee to hold.".into());
        }
        (None, _) => v.push("The design's certificate is about the FTB state feedback, not this PI.".into()),
    }
    v.push(format!(
        "Faults: a gyro reading beyond +-{} rad/s ({} deg/s), NaN or infinite gives status",
        literal(summary.gyro_max, Precision::F64),
        f(summary.gyro_max.to_degrees())
    ));
    v.push("  FAULT_GYRO; a NaN or infinite cmd or base FAULT_INPUT. Then the torque is 0 (the safe".into());
    v.push("  torque: the motors are released, whatever the fault lasts) and the state is held: the".into());
    v.push(
        "  sample is dropped, nothing of it reaches z, and the next good sample continues as if it".into(),
    );
    v.push("  had not been there. Faults never latch.".into());
    let _ = law;
    if precision == Precision::F32 {
        v.push("The f32 integrators carry Kahan compensation terms (zc): small increments of a large".into());
        v.push("  integral are kept (10 minutes at 1 kHz of 2e-5 rad/s: within 1e-5 relative).".into());
    }
    v
}

/// `gimbal_controller.h`.
pub(crate) fn header(law: &SampledLaw, p: Precision, meta: &Meta, summary: &ExportSummary) -> String {
    let t = ty(p);
    let nb = base_len(law);
    let mut s = String::new();
    let _ = writeln!(s, "/* gimbal_controller.h: {}.", meta.provenance());
    s.push_str(" * Do not edit: regenerate with `gimbal export`.\n *\n");
    let _ = writeln!(
        s,
        " * Line-of-sight rate controller of a two-axis gimbal, {} arithmetic ({t}), sampled at {} Hz\n * (Ts = {} s).",
        p.name(),
        meta.rate_hz,
        literal(law.ts, Precision::F64)
    );
    s.push_str(
        " *\n * Inputs, SI units: gyro = measured line-of-sight rates (w_ey, w_ez), rad/s; cmd = commanded\n \
         * rates (w_ey, w_ez), rad/s;",
    );
    if nb == 3 {
        s.push_str(
            " base = the scheduling point (omega_ax, omega_ay, theta): the base rate\n * projected on the \
             azimuth gimbal's x and y axes, rad/s (eqs 53-54), and the elevation angle, rad.\n",
        );
    } else {
        s.push_str(
            " base = the scheduling point (omega_ax, omega_ay): the base rate projected\n * on the azimuth \
             gimbal's x and y axes, rad/s (eqs 53-54).\n",
        );
    }
    s.push_str(" * Output: torque = (T_el, T_az), N m.\n *\n");
    for line in law_text(law, summary, p) {
        let _ = writeln!(s, " * {line}");
    }
    s.push_str(
        " *\n * No dynamic memory, no library calls. The outputs equal the simulator's controller bit for bit\n \
         * on IEEE hardware evaluating each operation in the declared type (no excess precision:\n \
         * FLT_EVAL_METHOD 0, checked) and without contraction into fused multiply-adds: the source\n \
         * says `#pragma STDC FP_CONTRACT OFF` (clang honours it, unless -ffp-contract=fast overrides\n \
         * it) and `#pragma GCC optimize (\"fp-contract=off\")` for gcc (whose GNU modes and -march with\n \
         * FMA would fuse otherwise); -ffast-math (and -Ofast) is refused with #error.\n */\n",
    );
    s.push_str("#ifndef GIMBAL_CONTROLLER_H\n#define GIMBAL_CONTROLLER_H\n\n#ifdef __cplusplus\nextern \"C\" {\n#endif\n\n");
    let _ = writeln!(s, "/* Sample rate, Hz, and period, s. */");
    let _ = writeln!(s, "#define GIMBAL_CTRL_SAMPLE_RATE_HZ {}", literal(meta.rate_hz, Precision::F64));
    let _ = writeln!(s, "#define GIMBAL_CTRL_TS {}", literal(law.ts, Precision::F64));
    let _ = writeln!(s, "/* Number of entries of the base argument (3: theta is scheduled too). */");
    let _ = writeln!(s, "#define GIMBAL_CTRL_BASE_LEN {nb}");
    let _ = writeln!(s, "/* Gyro range, rad/s: a reading beyond it is a fault. */");
    let _ = writeln!(s, "#define GIMBAL_CTRL_GYRO_MAX {}", literal(law.limits.gyro_max, Precision::F64));
    if let Some(m) = law.limits.torque_max {
        let _ = writeln!(s, "/* Torque limits, N m (elevation, azimuth). */");
        let _ = writeln!(s, "#define GIMBAL_CTRL_TORQUE_MAX_EL {}", literal(m[0], Precision::F64));
        let _ = writeln!(s, "#define GIMBAL_CTRL_TORQUE_MAX_AZ {}", literal(m[1], Precision::F64));
    }
    s.push('\n');
    s.push_str("/* What a call reports. */\ntypedef enum gimbal_ctrl_status {\n");
    for (i, st) in Status::ALL.iter().enumerate() {
        let _ = writeln!(
            s,
            "    {} = {}{} /* {} */",
            st.c_name(),
            st.code(),
            if i + 1 < Status::ALL.len() { "," } else { "" },
            status_doc(*st)
        );
    }
    s.push_str("} gimbal_ctrl_status;\n\n");
    let zdoc = match law.kind {
        LawKind::Scheduled { .. } => "integrals of e = gyro - cmd (y, z), rad",
        LawKind::Pi { .. } => "integrals of e = cmd - gyro (y, z), rad",
    };
    let zc = if p == Precision::F32 {
        format!("\n    {t} zc[2]; /* their Kahan compensation terms, rad */")
    } else {
        String::new()
    };
    let _ = writeln!(
        s,
        "/* The controller's state, visible so callers can allocate it (statically or on the stack). */\n\
         typedef struct gimbal_ctrl {{\n    {t} z[2]; /* {zdoc} */{zc}\n}} gimbal_ctrl;\n"
    );
    s.push_str("/* Sets the state to its initial value (zero): the reset. */\n");
    s.push_str("void gimbal_ctrl_init(gimbal_ctrl *c);\n\n");
    let _ = writeln!(
        s,
        "/* Sets the integrals z (rad); a NaN or infinite value is refused (FAULT_INPUT, state unchanged). */\n\
         gimbal_ctrl_status gimbal_ctrl_set_state(gimbal_ctrl *c, const {t} z[2]);\n"
    );
    let _ = writeln!(
        s,
        "/* Bumpless transfer: sets z so that a step with these inputs outputs torque (N m, clamped to the\n \
         * limit first), to rounding. Faults as in a step; FAULT_SINGULAR if the integrator gain cannot\n \
         * produce it. The state is unchanged unless OK. */\n\
         gimbal_ctrl_status gimbal_ctrl_bumpless(gimbal_ctrl *c, const {t} torque[2], const {t} gyro[2],\n                                        const {t} cmd[2], const {t} base[{nb}]);\n"
    );
    s.push_str("/* One sample: torque from the state and the inputs, then the state advanced by Ts. */\n");
    let _ = writeln!(
        s,
        "gimbal_ctrl_status gimbal_ctrl_step(gimbal_ctrl *c, const {t} gyro[2], const {t} cmd[2],\n                                    const {t} base[{nb}], {t} torque[2]);"
    );
    s.push_str("\n#ifdef __cplusplus\n}\n#endif\n\n#endif /* GIMBAL_CONTROLLER_H */\n");
    s
}

/// What a status means, for the C header and the Rust crate.
pub(crate) fn status_doc(st: Status) -> &'static str {
    match st {
        Status::Ok => "a normal sample",
        Status::Saturated => "a normal sample, the torque limited on an axis (not a fault)",
        Status::GyroFault => "gyro NaN, infinite or beyond the gyro range: torque 0, state held",
        Status::InputFault => "cmd, base or a requested value NaN or infinite: torque 0, state held",
        Status::Singular => "bumpless: the integrator gain cannot produce the torque; state held",
    }
}

/// The floating-point guards at the top of the C source.
const FP_GUARDS: &str = "\
#if defined(__FAST_MATH__)
#error \"gimbal_controller.c must not be built with -ffast-math or -Ofast: they reorder and fuse the arithmetic and drop the NaN checks, so the outputs would not be the simulator's (build with -O2)\"
#endif
#if defined(__FLT_EVAL_METHOD__) && (__FLT_EVAL_METHOD__ != 0)
#error \"gimbal_controller.c needs FLT_EVAL_METHOD 0 (each operation rounded to its type): on 32-bit x86 build with -msse2 -mfpmath=sse\"
#endif
/* No fused multiply-adds: the outputs are the simulator's only with every product rounded. */
#if defined(__clang__) || !defined(__GNUC__)
#pragma STDC FP_CONTRACT OFF
#else
#pragma GCC optimize (\"fp-contract=off\")
#endif
";

/// `gimbal_controller.c`.
pub(crate) fn source(law: &SampledLaw, p: Precision, meta: &Meta) -> String {
    let t = ty(p);
    let nb = base_len(law);
    let l = |v: f64| lit(v, p);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "/* gimbal_controller.c: {}.\n * Do not edit: regenerate with `gimbal export`. */\n",
        meta.provenance()
    );
    s.push_str("#include \"gimbal_controller.h\"\n\n");
    s.push_str(FP_GUARDS);
    s.push('\n');
    let _ = writeln!(s, "static const {t} TS = {};", l(law.ts));
    let _ = writeln!(s, "static const {t} GYRO_MAX = {};", l(law.limits.gyro_max));
    let max = match p {
        Precision::F64 => f64::MAX,
        Precision::F32 => f32::MAX as f64,
    };
    let _ = writeln!(s, "/* The largest finite {t}. */\nstatic const {t} REAL_MAX = {};", l(max));
    if let Some(m) = law.limits.torque_max {
        let _ = writeln!(s, "/* Torque limits, N m (elevation, azimuth). */");
        let _ = writeln!(s, "static const {t} TMAX[2] = {{{}, {}}};", l(m[0]), l(m[1]));
    }
    s.push('\n');
    let zero = l(0.0);
    let clamps = law.limits.torque_max.is_some()
        || matches!(&law.kind, LawKind::Scheduled { sides, .. } if !scheduled_sides(sides).is_empty());
    if clamps {
        let _ = writeln!(
            s,
            "/* v clamped to [lo, hi]; a NaN passes through. */\nstatic {t} gimbal_clamp({t} v, {t} lo, {t} hi)\n{{\n    return v < lo ? lo : (v > hi ? hi : v);\n}}\n"
        );
    }
    let _ = writeln!(
        s,
        "/* 1 if v is a finite number, 0 for NaN and +-inf (no <math.h>). */\nstatic int gimbal_finite({t} v)\n{{\n    return v >= -REAL_MAX && v <= REAL_MAX;\n}}\n"
    );
    let base_ok: Vec<String> = (0..nb).map(|i| format!("gimbal_finite(base[{i}])")).collect();
    let _ = writeln!(
        s,
        "/* The fault checks of a step's inputs. */\nstatic gimbal_ctrl_status gimbal_check(const {t} gyro[2], const {t} cmd[2], const {t} base[{nb}])\n{{\n    if (!(gyro[0] >= -GYRO_MAX && gyro[0] <= GYRO_MAX && gyro[1] >= -GYRO_MAX && gyro[1] <= GYRO_MAX)) {{\n        return GIMBAL_CTRL_FAULT_GYRO;\n    }}\n    if (!(gimbal_finite(cmd[0]) && gimbal_finite(cmd[1]) && {})) {{\n        return GIMBAL_CTRL_FAULT_INPUT;\n    }}\n    return GIMBAL_CTRL_OK;\n}}\n",
        base_ok.join(" && ")
    );
    if p == Precision::F32 {
        let _ = writeln!(
            s,
            "/* z <- z + x with Kahan's compensation zc. */\nstatic void gimbal_integrate({t} *z, {t} *zc, {t} x)\n{{\n    const {t} y = x - *zc;\n    const {t} t = *z + y;\n    *zc = (t - *z) - y;\n    *z = t;\n}}\n"
        );
    }
    let integrate = |a: usize| match p {
        Precision::F64 => format!("c->z[{a}] = c->z[{a}] + e[{a}] * TS;"),
        Precision::F32 => format!("gimbal_integrate(&c->z[{a}], &c->zc[{a}], e[{a}] * TS);"),
    };
    let scheduled = matches!(law.kind, LawKind::Scheduled { .. });
    let (ee, ss, uu): ([&str; 2], [&str; 2], [&str; 2]) = match &law.kind {
        LawKind::Scheduled { gains, sides } => {
            gain_fn(&mut s, law, gains, sides, p);
            (
                ["gyro[0] - cmd[0]", "gyro[1] - cmd[1]"],
                ["k[0][0]", "k[1][2]"],
                [
                    "k[0][0] * c->z[0] + k[0][1] * e[0] + k[0][2] * c->z[1] + k[0][3] * e[1]",
                    "k[1][0] * c->z[0] + k[1][1] * e[0] + k[1][2] * c->z[1] + k[1][3] * e[1]",
                ],
            )
        }
        LawKind::Pi { kp, zero } => {
            let _ = writeln!(
                s,
                "/* Proportional gains (N m s/rad) and zeros (rad/s), elevation then azimuth. */"
            );
            let _ = writeln!(s, "static const {t} KP[2] = {{{}, {}}};", l(kp[0]), l(kp[1]));
            let _ = writeln!(s, "static const {t} ZERO[2] = {{{}, {}}};\n", l(zero[0]), l(zero[1]));
            (
                ["cmd[0] - gyro[0]", "cmd[1] - gyro[1]"],
                ["KP[0] * ZERO[0]", "KP[1] * ZERO[1]"],
                ["KP[0] * (e[0] + ZERO[0] * c->z[0])", "KP[1] * (e[1] + ZERO[1] * c->z[1])"],
            )
        }
    };

    // init, set_state
    let zc_init = if p == Precision::F32 {
        format!("\n    c->zc[0] = {zero};\n    c->zc[1] = {zero};")
    } else {
        String::new()
    };
    let _ = writeln!(
        s,
        "void gimbal_ctrl_init(gimbal_ctrl *c)\n{{\n    c->z[0] = {zero};\n    c->z[1] = {zero};{zc_init}\n}}\n"
    );
    let _ = writeln!(
        s,
        "gimbal_ctrl_status gimbal_ctrl_set_state(gimbal_ctrl *c, const {t} z[2])\n{{\n    if (!(gimbal_finite(z[0]) && gimbal_finite(z[1]))) {{\n        return GIMBAL_CTRL_FAULT_INPUT;\n    }}\n    c->z[0] = z[0];\n    c->z[1] = z[1];{zc_init}\n    return GIMBAL_CTRL_OK;\n}}\n"
    );

    // bumpless
    let _ = writeln!(
        s,
        "gimbal_ctrl_status gimbal_ctrl_bumpless(gimbal_ctrl *c, const {t} torque[2], const {t} gyro[2],\n                                        const {t} cmd[2], const {t} base[{nb}])\n{{"
    );
    if scheduled {
        let _ = writeln!(s, "    {t} k[2][4], e[2], u[2], r[2], det, z[2];");
    } else {
        let _ = writeln!(s, "    {t} e[2], u[2], z[2];");
    }
    s.push_str(
        "    const gimbal_ctrl_status st = gimbal_check(gyro, cmd, base);\n    if (st != GIMBAL_CTRL_OK) {\n        return st;\n    }\n    if (!(gimbal_finite(torque[0]) && gimbal_finite(torque[1]))) {\n        return GIMBAL_CTRL_FAULT_INPUT;\n    }\n",
    );
    if law.limits.torque_max.is_some() {
        s.push_str(
            "    u[0] = gimbal_clamp(torque[0], -TMAX[0], TMAX[0]);\n    u[1] = gimbal_clamp(torque[1], -TMAX[1], TMAX[1]);\n",
        );
    } else {
        s.push_str("    u[0] = torque[0];\n    u[1] = torque[1];\n");
    }
    let _ = writeln!(s, "    e[0] = {};\n    e[1] = {};", ee[0], ee[1]);
    if scheduled {
        s.push_str(
            "    gimbal_gain(base, k);\n    r[0] = u[0] - (k[0][1] * e[0] + k[0][3] * e[1]);\n    r[1] = u[1] - (k[1][1] * e[0] + k[1][3] * e[1]);\n    det = k[0][0] * k[1][2] - k[0][2] * k[1][0];\n    z[0] = (r[0] * k[1][2] - k[0][2] * r[1]) / det;\n    z[1] = (k[0][0] * r[1] - k[1][0] * r[0]) / det;\n",
        );
    } else {
        s.push_str(
            "    (void)base; /* the PI is not scheduled */\n    z[0] = (u[0] / KP[0] - e[0]) / ZERO[0];\n    z[1] = (u[1] / KP[1] - e[1]) / ZERO[1];\n",
        );
    }
    let _ = writeln!(
        s,
        "    if (!(gimbal_finite(z[0]) && gimbal_finite(z[1]))) {{\n        return GIMBAL_CTRL_FAULT_SINGULAR;\n    }}\n    c->z[0] = z[0];\n    c->z[1] = z[1];{zc_init}\n    return GIMBAL_CTRL_OK;\n}}\n"
    );

    // step
    let _ = writeln!(
        s,
        "gimbal_ctrl_status gimbal_ctrl_step(gimbal_ctrl *c, const {t} gyro[2], const {t} cmd[2],\n                                    const {t} base[{nb}], {t} torque[2])\n{{"
    );
    if scheduled {
        let _ = writeln!(s, "    {t} k[2][4], e[2], u[2];");
    } else {
        let _ = writeln!(s, "    {t} e[2], u[2];");
    }
    if law.limits.torque_max.is_some() {
        let _ = writeln!(s, "    {t} slope[2];\n    int a;");
    }
    let _ = writeln!(
        s,
        "    gimbal_ctrl_status st = gimbal_check(gyro, cmd, base);\n    if (st != GIMBAL_CTRL_OK) {{\n        torque[0] = {zero};\n        torque[1] = {zero};\n        return st;\n    }}"
    );
    let _ = writeln!(s, "    e[0] = {};\n    e[1] = {};", ee[0], ee[1]);
    if scheduled {
        s.push_str("    gimbal_gain(base, k);\n");
    } else {
        s.push_str("    (void)base; /* the PI is not scheduled */\n");
    }
    let _ = writeln!(s, "    u[0] = {};\n    u[1] = {};", uu[0], uu[1]);
    if law.limits.torque_max.is_some() {
        let int_a = match p {
            Precision::F64 => "c->z[a] = c->z[a] + e[a] * TS;",
            Precision::F32 => "gimbal_integrate(&c->z[a], &c->zc[a], e[a] * TS);",
        };
        let _ = writeln!(
            s,
            "    slope[0] = {};\n    slope[1] = {};\n    for (a = 0; a < 2; ++a) {{\n        /* conditional integration: hold z[a] while u[a] is beyond the limit and integrating\n           would push it further */\n        const {t} push = slope[a] * e[a];\n        const int run = !((u[a] > TMAX[a] && push > {zero}) || (u[a] < -TMAX[a] && push < {zero}));\n        if (u[a] > TMAX[a] || u[a] < -TMAX[a]) {{\n            st = GIMBAL_CTRL_SATURATED;\n        }}\n        torque[a] = gimbal_clamp(u[a], -TMAX[a], TMAX[a]);\n        if (run) {{\n            {int_a}\n        }}\n    }}",
            ss[0], ss[1],
        );
    } else {
        let _ = writeln!(
            s,
            "    torque[0] = u[0];\n    torque[1] = u[1];\n    {}\n    {}",
            integrate(0),
            integrate(1)
        );
    }
    s.push_str("    return st;\n}\n");
    s
}

/// The scheduled law's constants and `gimbal_gain` (clamp, weights, blend) in C.
fn gain_fn(
    s: &mut String,
    law: &SampledLaw,
    gains: &[[[f64; 4]; 2]],
    sides: &[super::Side; 3],
    p: Precision,
) {
    let t = ty(p);
    let nb = base_len(law);
    let l = |v: f64| lit(v, p);
    let n = gains.len();
    let sch = scheduled_sides(sides);
    s.push_str("/* Vertex gains K_j: rows T_el, T_az; columns z_y, e_y, z_z, e_z (N m/rad, N m s/rad). */\n");
    let _ = writeln!(s, "static const {t} GAIN[{n}][2][4] = {{");
    for (j, g) in gains.iter().enumerate() {
        let row = |r: usize| g[r].iter().map(|v| l(*v)).collect::<Vec<_>>().join(", ");
        let _ =
            writeln!(s, "    {{{{{}}},\n     {{{}}}}}{}", row(0), row(1), if j + 1 < n { "," } else { "" });
    }
    s.push_str("};\n\n");
    if !sch.is_empty() {
        let names = ["omega_ax (rad/s)", "omega_ay (rad/s)", "theta (rad)"];
        let list: Vec<&str> = sch.iter().map(|(i, _)| names[*i]).collect();
        let _ = writeln!(s, "/* Scheduled sides of the box: {}. WIDTH = HI - LO. */", list.join(", "));
        let arr = |name: &str, f: &dyn Fn(&super::Side) -> f64| {
            let vals: Vec<String> = sch.iter().map(|(_, sd)| l(f(sd))).collect();
            format!("static const {t} {name}[{}] = {{{}}};\n", sch.len(), vals.join(", "))
        };
        s.push_str(&arr("LO", &|sd| sd.lo));
        s.push_str(&arr("HI", &|sd| sd.hi));
        s.push_str(&arr("WIDTH", &|sd| sd.width));
        s.push('\n');
    }
    let _ = writeln!(
        s,
        "/* The blended gain K(p) at the scheduling point base (clamped onto the box). */\nstatic void gimbal_gain(const {t} base[{nb}], {t} k[2][4])\n{{"
    );
    if !sch.is_empty() {
        let _ = writeln!(s, "    {t} l[{0}], h[{0}];", sch.len());
    } else {
        s.push_str("    (void)base; /* a single-point box: nothing is scheduled */\n");
    }
    let _ = writeln!(s, "    {t} w[{n}];\n    int i, j, r;\n");
    for (q, (i, _)) in sch.iter().enumerate() {
        let _ = writeln!(
            s,
            "    l[{q}] = gimbal_clamp((gimbal_clamp(base[{i}], LO[{q}], HI[{q}]) - LO[{q}]) / WIDTH[{q}], {}, {});\n    h[{q}] = {} - l[{q}];",
            l(0.0),
            l(1.0),
            l(1.0)
        );
    }
    let idx: Vec<usize> = sch.iter().map(|x| x.0).collect();
    for j in 0..n {
        let _ =
            writeln!(s, "    w[{j}] = {};", weight_expr(j, &idx, &sides_levels(sides), p, "l[{}]", "h[{}]"));
    }
    let _ = writeln!(
        s,
        "\n    for (r = 0; r < 2; ++r) {{\n        for (i = 0; i < 4; ++i) {{\n            {t} acc = {};\n            for (j = 0; j < {n}; ++j) {{\n                acc = acc + GAIN[j][r][i] * w[j];\n            }}\n            k[r][i] = acc;\n        }}\n    }}\n}}\n",
        l(0.0)
    );
}

/// Levels per side: 2 for a scheduled side, 1 otherwise.
pub(crate) fn sides_levels(sides: &[super::Side; 3]) -> [usize; 3] {
    sides.map(|s| if s.scheduled() { 2 } else { 1 })
}

/// The weight of vertex `j` as a product of factors, in the simulator's order (omega_ax factor,
/// then omega_ay, then theta); `hi_fmt`/`lo_fmt` format the factor of scheduled side number q
/// (`{}` is replaced by q) at the high (l) and low (1 - l) end.
pub(crate) fn weight_expr(
    j: usize,
    scheduled: &[usize],
    levels: &[usize; 3],
    p: Precision,
    hi_fmt: &str,
    lo_fmt: &str,
) -> String {
    // vertex index j = ix + nx (iy + ny it)
    let idx = [j % levels[0], (j / levels[0]) % levels[1], j / (levels[0] * levels[1])];
    let factors: Vec<String> = scheduled
        .iter()
        .enumerate()
        .map(|(q, &side)| {
            let f = if idx[side] == 1 { hi_fmt } else { lo_fmt };
            f.replace("{}", &q.to_string())
        })
        .collect();
    if factors.is_empty() { lit(1.0, p) } else { factors.join(" * ") }
}
