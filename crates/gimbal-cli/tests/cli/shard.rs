//! End to end through the command line: `verify` and `sweep` in shards, `merge`, and the errors
//! for bad `--shard` values and incomplete shard sets.

use super::{gimbal, ok, s, scratch};
use std::path::Path;
use std::process::Command;

#[test]
fn verify_shards_merge_to_the_single_run() {
    let root = scratch("verify");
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
    let root = scratch("sweep");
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

/// Tamper-evident shards: a shard table edited after it was written (one value changed, row
/// count and indices intact) is refused by merge, naming the file; the manifest's checksum is the
/// one `sha256sum` prints.
#[test]
fn merge_refuses_an_edited_shard_table() {
    let root = scratch("tamper");
    let design = root.join("design.json");
    ok(&gimbal(&["design", "--out", s(&design)]));
    let common =
        ["verify", "--design", s(&design), "--runs", "4", "--seed", "3", "--dt", "1e-3", "--grid", "3"];
    let mut shards = Vec::new();
    for i in 1..=2 {
        let d = root.join(format!("shard{i}"));
        let shard = format!("{i}/2");
        let o = gimbal(&[&common[..], &["--shard", &shard, "--out", s(&d)]].concat());
        ok(&o);
        shards.push(d);
    }
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(shards[1].join("manifest.json")).unwrap()).unwrap();
    let sum = manifest["checksums"]["runs.csv"].as_str().unwrap().to_string();
    assert!(sum.starts_with("sha256:") && sum.len() == 7 + 64, "{sum}");
    let runs = shards[1].join("runs.csv");
    let text = std::fs::read_to_string(&runs).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut fields: Vec<String> = lines[1].split(',').map(String::from).collect();
    let last = fields.len() - 3;
    fields[last] = "1e99".into();
    lines[1] = fields.join(",");
    std::fs::write(&runs, lines.join("\n") + "\n").unwrap();
    let out = root.join("merged");
    let o = gimbal(&["merge", s(&shards[0]), s(&shards[1]), "--out", s(&out)]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("runs.csv") && err.contains("checksum") && err.contains("shard2"), "{err}");
    assert!(!out.join("summary.json").exists());
}

/// A real one-node Slurm cluster: the job array and the afterok merge of docs/cluster.md, checked
/// against the unsharded run, then a task killed mid-run and resubmitted alone. Needs root,
/// slurm-wlm and munge; .ci/run installs them and runs this test:
/// `cargo test -p gimbal-cli --test shard_cli -- --ignored slurm`. Without them it skips, except
/// under CI=true, where it fails.
#[test]
#[ignore = "starts a real Slurm (root, slurm-wlm, munge): run by .ci/run"]
fn slurm_job_array_and_merge_end_to_end() {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../.ci/slurm-e2e.sh");
    let o = Command::new("bash")
        .arg(&script)
        .env("GIMBAL", env!("CARGO_BIN_EXE_gimbal"))
        .output()
        .expect("bash runs");
    let (out, err) = (String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    print!("{out}");
    eprint!("{err}");
    if o.status.code() == Some(77) && std::env::var("CI").as_deref() != Ok("true") {
        return; // skipped outside CI (the script said why)
    }
    assert!(o.status.success(), "the Slurm end-to-end test failed (exit {:?})", o.status.code());
    assert!(out.contains("slurm-e2e: PASS"));
}
