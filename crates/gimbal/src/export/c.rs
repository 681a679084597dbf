//! The C99 template: `gimbal_controller.h` and `gimbal_controller.c`.

use super::law::{LawKind, Precision, SampledLaw};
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
    v.push("No torque limit (the design has none): no saturation, so no anti-windup.".into());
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
         * on IEEE hardware evaluating each operation in the declared type (no excess precision,\n \
         * FLT_EVAL_METHOD 0) and without contraction into fused multiply-adds (-ffp-contract=off, the\n \
         * default of gcc -std=c99; never -ffast-math).\n */\n",
    );
    s.push_str("#ifndef GIMBAL_CONTROLLER_H\n#define GIMBAL_CONTROLLER_H\n\n#ifdef __cplusplus\nextern \"C\" {\n#endif\n\n");
    let _ = writeln!(s, "/* Sample rate, Hz, and period, s. */");
    let _ = writeln!(s, "#define GIMBAL_CTRL_SAMPLE_RATE_HZ {}", literal(meta.rate_hz, Precision::F64));
    let _ = writeln!(s, "#define GIMBAL_CTRL_TS {}", literal(law.ts, Precision::F64));
    let _ = writeln!(s, "/* Number of entries of the base argument (3: theta is scheduled too). */");
    let _ = writeln!(s, "#define GIMBAL_CTRL_BASE_LEN {nb}\n");
    let (zdoc, init) = match law.kind {
        LawKind::Scheduled { .. } => ("integrals of e = gyro - cmd (y, z), rad", "zero"),
        LawKind::Pi { .. } => ("integrals of e = cmd - gyro (y, z), rad", "zero"),
    };
    let _ = writeln!(
        s,
        "/* The controller's state, visible so callers can allocate it (statically or on the stack). */\n\
         typedef struct gimbal_ctrl {{\n    {t} z[2]; /* {zdoc} */\n}} gimbal_ctrl;\n"
    );
    let _ = writeln!(s, "/* Sets the state to its initial value ({init}). */");
    s.push_str("void gimbal_ctrl_init(gimbal_ctrl *c);\n\n");
    s.push_str("/* One sample: torque from the state and the inputs, then the state advanced by Ts. */\n");
    let _ = writeln!(
        s,
        "void gimbal_ctrl_step(gimbal_ctrl *c, const {t} gyro[2], const {t} cmd[2],\n                      const {t} base[{nb}], {t} torque[2]);"
    );
    s.push_str("\n#ifdef __cplusplus\n}\n#endif\n\n#endif /* GIMBAL_CONTROLLER_H */\n");
    s
}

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
    let _ = writeln!(s, "static const {t} TS = {};\n", l(law.ts));
    match &law.kind {
        LawKind::Scheduled { gains, sides } => {
            let n = gains.len();
            let sch = scheduled_sides(sides);
            s.push_str(
                "/* Vertex gains K_j: rows T_el, T_az; columns z_y, e_y, z_z, e_z (N m/rad, N m s/rad). */\n",
            );
            let _ = writeln!(s, "static const {t} GAIN[{n}][2][4] = {{");
            for (j, g) in gains.iter().enumerate() {
                let row = |r: usize| g[r].iter().map(|v| l(*v)).collect::<Vec<_>>().join(", ");
                let _ = writeln!(
                    s,
                    "    {{{{{}}},\n     {{{}}}}}{}",
                    row(0),
                    row(1),
                    if j + 1 < n { "," } else { "" }
                );
            }
            s.push_str("};\n\n");
            if !sch.is_empty() {
                let names = ["omega_ax (rad/s)", "omega_ay (rad/s)", "theta (rad)"];
                let list: Vec<&str> = sch.iter().map(|(i, _)| names[*i]).collect();
                let _ =
                    writeln!(s, "/* Scheduled sides of the box: {}. WIDTH = HI - LO. */", list.join(", "));
                let arr = |name: &str, f: &dyn Fn(&super::Side) -> f64| {
                    let vals: Vec<String> = sch.iter().map(|(_, sd)| l(f(sd))).collect();
                    format!("static const {t} {name}[{}] = {{{}}};\n", sch.len(), vals.join(", "))
                };
                s.push_str(&arr("LO", &|sd| sd.lo));
                s.push_str(&arr("HI", &|sd| sd.hi));
                s.push_str(&arr("WIDTH", &|sd| sd.width));
                let _ = writeln!(
                    s,
                    "\n/* v clamped to [lo, hi]; a NaN passes through. */\nstatic {t} gimbal_clamp({t} v, {t} lo, {t} hi)\n{{\n    return v < lo ? lo : (v > hi ? hi : v);\n}}\n"
                );
            }
            init_fn(&mut s, p);
            step_signature(&mut s, t, nb);
            s.push_str("{\n");
            let _ =
                writeln!(s, "    const {t} e_y = gyro[0] - cmd[0];\n    const {t} e_z = gyro[1] - cmd[1];");
            if !sch.is_empty() {
                let _ = writeln!(s, "    {t} l[{0}], h[{0}];", sch.len());
            }
            let _ = writeln!(s, "    {t} w[{n}], k[2][4];\n    int i, j, r;\n");
            for (q, (i, _)) in sch.iter().enumerate() {
                let _ = writeln!(
                    s,
                    "    l[{q}] = gimbal_clamp((gimbal_clamp(base[{i}], LO[{q}], HI[{q}]) - LO[{q}]) / WIDTH[{q}], {}, {});\n    h[{q}] = {} - l[{q}];",
                    l(0.0),
                    l(1.0),
                    l(1.0)
                );
            }
            for j in 0..n {
                let _ = writeln!(
                    s,
                    "    w[{j}] = {};",
                    weight_expr(
                        j,
                        &sch.iter().map(|x| x.0).collect::<Vec<_>>(),
                        &sides_levels(sides),
                        p,
                        "l[{}]",
                        "h[{}]"
                    )
                );
            }
            let _ = writeln!(
                s,
                "\n    for (r = 0; r < 2; ++r) {{\n        for (i = 0; i < 4; ++i) {{\n            {t} acc = {};\n            for (j = 0; j < {n}; ++j) {{\n                acc = acc + GAIN[j][r][i] * w[j];\n            }}\n            k[r][i] = acc;\n        }}\n    }}\n",
                l(0.0)
            );
            s.push_str(
                "    torque[0] = k[0][0] * c->z[0] + k[0][1] * e_y + k[0][2] * c->z[1] + k[0][3] * e_z;\n",
            );
            s.push_str(
                "    torque[1] = k[1][0] * c->z[0] + k[1][1] * e_y + k[1][2] * c->z[1] + k[1][3] * e_z;\n",
            );
            s.push_str("    c->z[0] = c->z[0] + e_y * TS;\n    c->z[1] = c->z[1] + e_z * TS;\n}\n");
        }
        LawKind::Pi { kp, zero } => {
            let _ = writeln!(
                s,
                "/* Proportional gains (N m s/rad) and zeros (rad/s), elevation then azimuth. */"
            );
            let _ = writeln!(s, "static const {t} KP[2] = {{{}, {}}};", l(kp[0]), l(kp[1]));
            let _ = writeln!(s, "static const {t} ZERO[2] = {{{}, {}}};\n", l(zero[0]), l(zero[1]));
            init_fn(&mut s, p);
            step_signature(&mut s, t, nb);
            let _ = writeln!(
                s,
                "{{\n    const {t} e_y = cmd[0] - gyro[0];\n    const {t} e_z = cmd[1] - gyro[1];\n    (void)base; /* the PI is not scheduled */\n    torque[0] = KP[0] * (e_y + ZERO[0] * c->z[0]);\n    torque[1] = KP[1] * (e_z + ZERO[1] * c->z[1]);\n    c->z[0] = c->z[0] + e_y * TS;\n    c->z[1] = c->z[1] + e_z * TS;\n}}"
            );
        }
    }
    s
}

fn init_fn(s: &mut String, p: Precision) {
    let z = lit(0.0, p);
    let _ = writeln!(
        s,
        "void gimbal_ctrl_init(gimbal_ctrl *c)\n{{\n    c->z[0] = {z};\n    c->z[1] = {z};\n}}\n"
    );
}

fn step_signature(s: &mut String, t: &str, nb: usize) {
    let _ = writeln!(
        s,
        "void gimbal_ctrl_step(gimbal_ctrl *c, const {t} gyro[2], const {t} cmd[2],\n                      const {t} base[{nb}], {t} torque[2])"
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
