"""gimbal.verify, gimbal.export and gimbal.study: the CLI's outputs."""

import json

import numpy as np
import pytest

import gimbal
from conftest import EXAMPLES, run_cli, same_error


def test_verify_equals_the_cli(cli, paper_design_json, tmp_path):
    out = tmp_path / "cli"
    run_cli(cli, "verify", "--design", paper_design_json, "--runs", "20", "--seed", "7", "--grid", "9",
            "--theta-grid", "3", "--out", out)
    r = gimbal.verify(paper_design_json, runs=20, seed=7, grid=9, theta_grid=3, out=tmp_path / "py")
    assert (tmp_path / "py" / "runs.csv").read_text() == (out / "runs.csv").read_text()
    assert (tmp_path / "py" / "grid.csv").read_text() == (out / "grid.csv").read_text()
    assert r["summary"] == json.loads((out / "summary.json").read_text())
    assert r["summary"]["verdict"] == "pass" and len(r["runs"]) == 20
    # without out: a temporary directory
    again = gimbal.verify(gimbal.Design.load(paper_design_json), runs=20, seed=7, grid=9, theta_grid=3)
    assert again["summary"] == r["summary"]


def test_a_failing_verification_raises_with_the_cli_message(cli, paper_design_json, tmp_path):
    args = ["--runs", "10", "--grid", "5", "--theta-grid", "2", "--claim-c2", "1.5"]
    e = same_error(cli, gimbal.NumericalError, ["verify", "--design", paper_design_json, *args, "--out", tmp_path / "c"],
                   lambda: gimbal.verify(paper_design_json, runs=10, grid=5, theta_grid=2, claim_c2=1.5), expect=3)
    assert e.summary["verdict"] == "fail"


def test_verify_checks_its_arguments_as_the_cli(cli, paper_design_json, tmp_path):
    x = tmp_path / "x"
    same_error(cli, gimbal.InputError, ["verify", "--design", paper_design_json, "--runs", "0", "--out", x],
               lambda: gimbal.verify(paper_design_json, runs=0))
    same_error(cli, gimbal.InputError, ["verify", "--design", paper_design_json, "--kinds", "sine,gust", "--out", x],
               lambda: gimbal.verify(paper_design_json, kinds=["sine", "gust"]))
    assert not x.exists()


def test_export_writes_the_cli_files(cli, paper_design_json, tmp_path):
    run_cli(cli, "export", "--design", paper_design_json, "--sample-rate-hz", "1000", "--out", tmp_path / "cli")
    s = gimbal.export(paper_design_json, 1000, tmp_path / "py")
    for f in ("vectors.csv", "c/gimbal_controller.c", "c/gimbal_controller.h"):
        assert (tmp_path / "py" / f).read_text() == (tmp_path / "cli" / f).read_text(), f
    assert s["rows"] > 0 and s["ops"]["mul"] > 0 and max(s["spectral_radius"]) < 1
    # (the CLI's argument parser refuses f16 before the library sees it; the library says the same)
    with pytest.raises(gimbal.InputError, match="f16"):
        gimbal.export(paper_design_json, 1000, tmp_path / "bad", precision="f16")
    assert not (tmp_path / "bad").exists()
    # the torque limit and gyro range, as --torque-max 1.5,2 --gyro-range-deg-s 500
    run_cli(cli, "export", "--design", paper_design_json, "--sample-rate-hz", "1000", "--out", tmp_path / "cli-lim",
            "--torque-max", "1.5,2", "--gyro-range-deg-s", "500")
    gimbal.export(paper_design_json, 1000, tmp_path / "py-lim", torque_max=(1.5, 2), gyro_range_deg_s=500)
    for f in ("vectors.csv", "c/gimbal_controller.h"):
        assert (tmp_path / "py-lim" / f).read_text() == (tmp_path / "cli-lim" / f).read_text(), f
    with pytest.raises(gimbal.InputError, match="torque_max"):
        gimbal.export(paper_design_json, 1000, tmp_path / "bad3", torque_max=(1, 2, 3))


def test_study_writes_the_cli_summary(cli, tmp_path):
    cfg = EXAMPLES / "study-custom.toml"
    run_cli(cli, "study", "--config", cfg, "--out", tmp_path / "cli", "--dt", "1e-3")
    r = gimbal.study(cfg, tmp_path / "py", dt=1e-3)
    assert (tmp_path / "py" / "report.html").exists()
    cli_summary = json.loads((tmp_path / "cli" / "summary.json").read_text())

    def strip(s):
        # wall times and thread counts differ between two runs; everything else is the same
        s = json.loads(json.dumps(s))
        s.pop("timing", None)
        return s

    assert strip(r["summary"]) == strip(cli_summary)
    csvs = sorted(p.name for p in (tmp_path / "cli").glob("*.csv"))
    assert csvs and csvs == sorted(p.name for p in (tmp_path / "py").glob("*.csv"))
    for name in csvs:
        assert (tmp_path / "py" / name).read_text() == (tmp_path / "cli" / name).read_text(), name
