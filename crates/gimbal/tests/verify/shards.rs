//! Sharding and reproducibility of `verify`: N shards merged equal the single run byte for byte,
//! the thread count does not change anything, and bad shard sets are refused with a clear error.

use super::scratch;
use gimbal::shard::{Shard, merge_shards};
use gimbal::synthesis::FtbDesign;
use gimbal::verify::grid::GridSettings;
use gimbal::verify::{McSettings, VerifySettings, eq48_plain_target, run_verify};
use std::path::{Path, PathBuf};

fn target() -> FtbDesign {
    eq48_plain_target(0.4)
}

fn settings(seed: u64) -> VerifySettings {
    VerifySettings {
        mc: McSettings { runs: 11, seed, dt: 1e-3, ..McSettings::default() },
        grid: GridSettings { per_side: 4, theta_points: 1 },
    }
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn merged_shards_equal_the_single_run_byte_for_byte() {
    let t = target();
    let s = settings(7);
    let whole = scratch("whole");
    run_verify(&t, &s, Shard::WHOLE, &whole, None).unwrap();
    let n = 3;
    let dirs: Vec<PathBuf> = (1..=n)
        .map(|i| {
            let d = scratch(&format!("shard{i}"));
            run_verify(&t, &s, Shard::new(i, n).unwrap(), &d, None).unwrap();
            d
        })
        .collect();
    // Any order of the directories.
    let mut shuffled = dirs.clone();
    shuffled.reverse();
    let merged = merge_shards(&shuffled).unwrap();
    let out = scratch("merged");
    merged.write(&out).unwrap();
    gimbal::verify::run::finish(&out, &merged.manifest, &merged.tables[0], &merged.tables[1]).unwrap();
    for f in ["grid.csv", "runs.csv", "manifest.json", "summary.json", "ratio-histogram.svg", "report.html"] {
        assert!(
            read(&whole.join(f)) == read(&out.join(f)),
            "{f} differs between the single run and the merge"
        );
    }
    for d in dirs.iter().chain([&whole, &out]) {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn thread_count_does_not_change_results() {
    let t = target();
    let s = settings(3);
    let one = scratch("threads1");
    let two = scratch("threads2");
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| run_verify(&t, &s, Shard::WHOLE, &one, None))
        .unwrap();
    rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap()
        .install(|| run_verify(&t, &s, Shard::WHOLE, &two, None))
        .unwrap();
    for f in ["grid.csv", "runs.csv", "manifest.json", "summary.json"] {
        assert!(read(&one.join(f)) == read(&two.join(f)), "{f} depends on the thread count");
    }
    let _ = std::fs::remove_dir_all(&one);
    let _ = std::fs::remove_dir_all(&two);
}

#[test]
fn bad_shard_sets_are_refused() {
    let t = target();
    let s = settings(5);
    let d1 = scratch("bad1");
    let d2 = scratch("bad2");
    let d3 = scratch("bad3");
    run_verify(&t, &s, Shard::new(1, 2).unwrap(), &d1, None).unwrap();
    run_verify(&t, &s, Shard::new(2, 2).unwrap(), &d2, None).unwrap();
    // Another seed: a different configuration.
    run_verify(&t, &settings(6), Shard::new(2, 2).unwrap(), &d3, None).unwrap();

    let e = merge_shards(std::slice::from_ref(&d1)).unwrap_err().to_string();
    assert!(e.contains("missing shard 2/2"), "{e}");
    let e = merge_shards(&[d1.clone(), d1.clone(), d2.clone()]).unwrap_err().to_string();
    assert!(e.contains("duplicate shard 1/2"), "{e}");
    let e = merge_shards(&[d1.clone(), d3.clone()]).unwrap_err().to_string();
    assert!(e.contains("configuration hash"), "{e}");
    // A shard table with a row removed.
    let runs = d2.join("runs.csv");
    let text = String::from_utf8(read(&runs)).unwrap();
    let cut: Vec<&str> = text.lines().collect();
    std::fs::write(&runs, format!("{}\n", cut[..cut.len() - 1].join("\n"))).unwrap();
    let e = merge_shards(&[d1.clone(), d2.clone()]).unwrap_err().to_string();
    assert!(e.contains("missing rows 9"), "{e}");
    let e = merge_shards(&[scratch("empty")]).unwrap_err().to_string();
    assert!(e.contains("manifest"), "{e}");
    for d in [d1, d2, d3] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn runs_do_not_depend_on_the_run_count() {
    // Run g is the same whether 5 or 11 runs are made: its stream depends on (seed, g) only.
    let t = target();
    let a = scratch("count5");
    let b = scratch("count11");
    let mut s5 = settings(9);
    s5.mc.runs = 5;
    let o5 = run_verify(&t, &s5, Shard::WHOLE, &a, None).unwrap();
    let o11 = run_verify(&t, &settings(9), Shard::WHOLE, &b, None).unwrap();
    assert_eq!(o5.runs.rows[..], o11.runs.rows[..5]);
    let _ = std::fs::remove_dir_all(&a);
    let _ = std::fs::remove_dir_all(&b);
}
