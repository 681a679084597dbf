//! Sharded sweeps: N shards merged equal the single run byte for byte, whatever the thread count.

use super::scratch;
use gimbal::config::sweep::parse_sweep;
use gimbal::shard::{Shard, merge_shards};
use gimbal::sweep::run_sweep;
use std::path::{Path, PathBuf};

const SWEEP: &str =
    "[grid]\nalpha = [0.1, 0.3]\nc2 = { start = 2.0, stop = 200.0, count = 5, scale = \"log\" }\n";

#[test]
fn merged_shards_equal_the_single_run() {
    let sweep = parse_sweep(SWEEP, Some(Path::new("s.toml")), Path::new(".")).unwrap();
    let whole = scratch("whole");
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| run_sweep(&sweep, Shard::WHOLE, &whole, None))
        .unwrap();
    let dirs: Vec<PathBuf> = (1..=3)
        .map(|i| {
            let d = scratch(&format!("s{i}"));
            rayon::ThreadPoolBuilder::new()
                .num_threads(2)
                .build()
                .unwrap()
                .install(|| run_sweep(&sweep, Shard::new(i, 3).unwrap(), &d, None))
                .unwrap();
            d
        })
        .collect();
    let merged = merge_shards(&dirs).unwrap();
    let out = scratch("merged");
    merged.write(&out).unwrap();
    gimbal::sweep::summary::finish(&out, &merged.manifest, &merged.tables[0]).unwrap();
    for f in ["points.csv", "manifest.json", "summary.json", "c2-bandwidth.svg", "feasibility-alpha-c2.svg"] {
        let a = std::fs::read(whole.join(f)).unwrap();
        let b = std::fs::read(out.join(f)).unwrap();
        assert!(a == b, "{f} differs between the single run and the merge");
    }
    let csv = String::from_utf8(std::fs::read(whole.join("points.csv")).unwrap()).unwrap();
    assert_eq!(csv.lines().count(), 11);
    assert!(csv.contains(",infeasible,") && csv.contains(",feasible,"));
    for d in dirs.iter().chain([&whole, &out]) {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// One verdict for each swept design: over +-89.94 deg the vertex LMIs hold but the grid check of
/// `gimbal verify` fails, so the point is `numerical` ("not certified"), as `gimbal design` says;
/// over +-20 deg both pass and the point is `feasible`.
#[test]
fn a_swept_design_that_fails_the_grid_check_is_not_certified() {
    let text = "[[points]]\ntheta_range_deg = [-89.94, 89.94]\n[[points]]\ntheta_range_deg = [-20.0, 20.0]\n";
    let sweep = parse_sweep(text, Some(Path::new("s.toml")), Path::new(".")).unwrap();
    let dir = scratch("theta-range");
    let out = run_sweep(&sweep, Shard::WHOLE, &dir, None).unwrap();
    let status = out.points.column("status").unwrap();
    let message = out.points.column("message").unwrap();
    let rows: Vec<(String, String)> =
        out.points.records().map(|(_, r)| (r[status].to_string(), r[message].to_string())).collect();
    assert_eq!(rows[0].0, "numerical", "{rows:?}");
    assert!(rows[0].1.contains("not certified") && rows[0].1.contains("grid check"), "{rows:?}");
    assert_eq!(rows[1].0, "feasible", "{rows:?}");
    let _ = std::fs::remove_dir_all(&dir);
}
