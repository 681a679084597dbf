//! End to end through the command line: `verify` and `sweep` in shards, `merge`, and the errors
//! for bad `--shard` values and incomplete shard sets.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn gimbal(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gimbal")).args(args).output().expect("the gimbal binary runs")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gimbal-shard-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "exit {:?}\nstdout: {}\nstderr: {}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn verify_shards_merge_to_the_single_run() {
    let root = tmp("verify");
    let design = root.join("design.json");
    ok(&gimbal(&["design", "--out", s(&design)]));
    let common =
        ["verify", "--design", s(&design), "--runs", "7", "--seed", "11", "--dt", "1e-3", "--grid", "5"];
    let single = root.join("single");
    ok(&gimbal(&[&common[..], &["--out", s(&single)]].concat()));
    let mut shards = Vec::new();
    for i in 1..=3 {
        let d = root.join(format!("shard{i}"));
        let shard = format!("{i}/3");
        ok(&gimbal(&[&common[..], &["--shard", &shard, "--threads", "1", "--out", s(&d)]].concat()));
        shards.push(d);
    }
    let merged = root.join("merged");
    ok(&gimbal(&["merge", s(&shards[2]), s(&shards[0]), s(&shards[1]), "--out", s(&merged)]));
    for f in ["grid.csv", "runs.csv", "manifest.json", "summary.json"] {
        assert!(
            std::fs::read(single.join(f)).unwrap() == std::fs::read(merged.join(f)).unwrap(),
            "{f} differs"
        );
    }

    // Incomplete or inconsistent shard sets are refused with exit code 1 and a clear message.
    let o = gimbal(&["merge", s(&shards[0]), s(&shards[1]), "--out", s(&root.join("m2"))]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("missing shard 3/3"));
    let other = root.join("other");
    ok(&gimbal(&[
        "verify",
        "--design",
        s(&design),
        "--runs",
        "7",
        "--seed",
        "12",
        "--dt",
        "1e-3",
        "--grid",
        "5",
        "--shard",
        "3/3",
        "--out",
        s(&other),
    ]));
    let o = gimbal(&["merge", s(&shards[0]), s(&shards[1]), s(&other), "--out", s(&root.join("m3"))]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("configuration hash"));

    // Bad --shard values.
    for bad in ["0/3", "4/3", "1-3", "a/b", "1/0"] {
        let o = gimbal(&[&common[..], &["--shard", bad, "--out", s(&root.join("bad"))]].concat());
        assert_eq!(o.status.code(), Some(1), "--shard {bad}");
        assert!(String::from_utf8_lossy(&o.stderr).contains("--shard"), "--shard {bad}");
    }
    // A broken design exits 3 after writing its outputs.
    let broken = root.join("broken");
    let o = gimbal(&[&common[..], &["--scale-gains", "0.01", "--out", s(&broken)]].concat());
    assert_eq!(o.status.code(), Some(3));
    assert!(broken.join("summary.json").exists() && broken.join("report.html").exists());
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn sweep_shards_merge_to_the_single_run() {
    let root = tmp("sweep");
    let cfg = root.join("sweep.toml");
    std::fs::write(&cfg, "[grid]\nc2 = { start = 2.0, stop = 300.0, count = 7, scale = \"log\" }\n").unwrap();
    let single = root.join("single");
    ok(&gimbal(&["sweep", "--config", s(&cfg), "--out", s(&single)]));
    let (a, b) = (root.join("a"), root.join("b"));
    ok(&gimbal(&["sweep", "--config", s(&cfg), "--shard", "1/2", "--out", s(&a)]));
    ok(&gimbal(&["sweep", "--config", s(&cfg), "--shard", "2/2", "--out", s(&b)]));
    let merged = root.join("merged");
    ok(&gimbal(&["merge", s(&a), s(&b), "--out", s(&merged)]));
    for f in ["points.csv", "manifest.json", "summary.json", "c2-bandwidth.svg"] {
        assert!(
            std::fs::read(single.join(f)).unwrap() == std::fs::read(merged.join(f)).unwrap(),
            "{f} differs"
        );
    }
    let o = gimbal(&["merge", s(&a), s(&a), s(&b), "--out", s(&root.join("m"))]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("duplicate shard 1/2"));
    let _ = std::fs::remove_dir_all(&root);
}
