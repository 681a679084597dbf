//! Sharded sweeps: N shards merged equal the single run byte for byte, whatever the thread count.

use super::tmp;
use gimbal::config::sweep::parse_sweep;
use gimbal::shard::{Shard, merge_shards};
use gimbal::sweep::run_sweep;
use std::path::{Path, PathBuf};

const SWEEP: &str =
    "[grid]\nalpha = [0.1, 0.3]\nc2 = { start = 2.0, stop = 200.0, count = 5, scale = \"log\" }\n";

#[test]
fn merged_shards_equal_the_single_run() {
    let sweep = parse_sweep(SWEEP, Some(Path::new("s.toml")), Path::new(".")).unwrap();
    let whole = tmp("whole");
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| run_sweep(&sweep, Shard::WHOLE, &whole, None))
        .unwrap();
    let dirs: Vec<PathBuf> = (1..=3)
        .map(|i| {
            let d = tmp(&format!("s{i}"));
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
    let out = tmp("merged");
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
