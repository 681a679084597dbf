//! The paper's tuning statement (sec. 3): "a smaller c2 will result in a bigger gain and a higher
//! bandwidth", checked on a sweep over c2 at the paper's other settings (feasibility mode, as the
//! paper solves it). Measured result (docs/sweep-verify.md): it holds from the feasibility boundary
//! (c2 about 3.8) up to c2 of about 8.5-9; above that the feasibility solver's answer grows again
//! with c2 (the LMIs have many solutions and the solver returns a central one), so the statement
//! breaks there. The test asserts the first part and reports where it breaks.

use gimbal::config::sweep::parse_sweep;
use gimbal::shard::Shard;
use gimbal::sweep::run_sweep;
use std::path::Path;

fn run(text: &str, name: &str) -> gimbal::sweep::SweepSummary {
    let dir = super::scratch(name);
    let sweep = parse_sweep(text, Some(Path::new("test.toml")), Path::new(".")).unwrap();
    let out = run_sweep(&sweep, Shard::WHOLE, &dir, None).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    out.summary.unwrap()
}

#[test]
fn smaller_c2_gives_larger_gain_and_higher_bandwidth_near_the_boundary() {
    let s = run("[grid]\nc2 = { start = 3.0, stop = 8.0, count = 12, scale = \"log\" }\n", "low");
    let g = &s.groups[0];
    // The low end is infeasible: (41) needs c2 > e^(alpha T / 2) = 3.67 at alpha = 0.2, T = 13.
    assert!(s.status.get("infeasible").copied().unwrap_or(0) >= 2, "{s:?}");
    assert!(g.c2_min_feasible > 3.67 && g.c2_min_feasible < 4.2, "{g:?}");
    assert!(g.monotone_gain && g.monotone_bandwidth, "the trade-off breaks below c2 = 8: {:?}", s.breaks);
    // Strictly: the gain and the bandwidth fall by a large factor across the branch.
    assert!(g.gain_norm_range[0] > 5.0 * g.gain_norm_range[1], "{g:?}");
    assert!(g.bandwidth_at_min_c2[0] > 5.0 * g.bandwidth_at_max_c2[0], "{g:?}");
}

#[test]
fn where_the_trade_off_breaks_is_reported() {
    let s = run("[grid]\nc2 = { start = 4.0, stop = 400.0, count = 25, scale = \"log\" }\n", "wide");
    let g = &s.groups[0];
    eprintln!(
        "c2 sweep 4..400: monotone gain {}, bandwidth {}; first break at c2 = {}; gain at c2 = 4 / 400: {:?}",
        g.monotone_gain, g.monotone_bandwidth, g.first_break_c2, g.gain_norm_range
    );
    // Whatever the solver returns above the branch, the report must name the first break, and the
    // statement must hold below it.
    if !(g.monotone_gain && g.monotone_bandwidth) {
        assert!(g.first_break_c2 >= 8.0, "breaks already at c2 = {}", g.first_break_c2);
        assert!(!s.breaks.is_empty());
    }
}
