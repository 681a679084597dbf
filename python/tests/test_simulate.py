"""gimbal.simulate: the CLI's CSV to the last digit, its metrics, its messages; Ctrl-C."""

import json
import os
import signal
import threading

import numpy as np
import pytest

import gimbal
from conftest import EXAMPLES, need, run_cli, same_error


def read_csv(path):
    """The CSV's header and columns, every number parsed exactly (shortest round-trip text)."""
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    rows = [[float(v) for v in line.split(",")] for line in lines[1:]]
    return header, np.array(rows, dtype=float).T


def assert_same_columns(run, path):
    header, cols = read_csv(path)
    assert run.columns == header
    for name, col in zip(header, cols):
        # to the last digit: the same doubles
        assert run[name].tobytes() == col.tobytes(), name


def test_open_loop_equals_the_cli_csv(cli, tmp_path):
    out = tmp_path / "traj.csv"
    run_cli(cli, "simulate", "--scenario", EXAMPLES / "open-loop.toml", "--out", out)
    run = gimbal.simulate(EXAMPLES / "open-loop.toml", frame=False)
    assert isinstance(run, gimbal.Run) and run.metrics is None
    assert len(run["t"]) == 5001
    assert_same_columns(run, out)


def test_closed_loop_ftb_equals_the_cli_csv_and_metrics(cli, paper_design_json, tmp_path):
    out, metrics = tmp_path / "pitch.csv", tmp_path / "m.json"
    run_cli(cli, "simulate", "--scenario", "paper-pitch", "--controller", "ftb", "--design", paper_design_json,
            "--out", out, "--metrics", metrics)
    d = gimbal.Design.load(paper_design_json)
    run = gimbal.simulate("paper-pitch", "ftb", design=d, frame=False)
    assert_same_columns(run, out)
    assert run.metrics == json.loads(metrics.read_text())
    # a path works as well as a Design, and a design made in Python runs the same loop
    again = gimbal.simulate("paper-pitch", "ftb", design=str(paper_design_json), frame=False)
    assert again["e_y"].tobytes() == run["e_y"].tobytes()
    fresh = gimbal.simulate("paper-pitch", "ftb", design=gimbal.design(), frame=False)
    assert fresh["u_el"].tobytes() == run["u_el"].tobytes()
    assert fresh.metrics["design"] == "design (Python)"


def test_closed_loop_flags_as_the_cli(cli, tmp_path):
    out, metrics = tmp_path / "yaw.csv", tmp_path / "m.json"
    run_cli(cli, "simulate", "--scenario", "paper-yaw", "--controller", "pi", "--sample-rate-hz", "2000",
            "--dt", "1e-4", "--out", out, "--metrics", metrics)
    run = gimbal.simulate("paper-yaw", "pi", sample_rate_hz=2000, dt=1e-4, frame=False)
    assert_same_columns(run, out)
    assert run.metrics == json.loads(metrics.read_text())


def test_a_scenario_dict_is_a_scenario_file(cli, tmp_path):
    text = (EXAMPLES / "open-loop.toml").read_text()
    (tmp_path / "s.toml").write_text(text)
    run_cli(cli, "simulate", "--scenario", tmp_path / "s.toml", "--out", tmp_path / "s.csv")
    tomllib = pytest.importorskip("tomllib") if __import__("sys").version_info >= (3, 11) else None
    if tomllib is None:
        pytest.skip("reading TOML into a dict needs Python 3.11 (tomllib)")
    spec = tomllib.loads(text)
    run = gimbal.simulate(spec, frame=False)
    header, cols = read_csv(tmp_path / "s.csv")
    for name, col in zip(header, cols):
        assert run[name].tobytes() == col.tobytes(), name


def test_dataframe_when_pandas_is_installed():
    pd = need("pandas")
    df = gimbal.simulate("paper-pitch", "pi")
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns)[:3] == ["t", "psi", "theta"] and "e_y" in df.columns
    assert df.attrs["metrics"]["controller"] == "pi"
    assert "paper-pitch" in df.attrs["about"]


def test_bad_scenario_raises_the_cli_message(cli, tmp_path):
    bad = tmp_path / "run.toml"
    bad.write_text((EXAMPLES / "open-loop.toml").read_text().replace("duration", "durration"))
    e = same_error(cli, gimbal.InputError, ["simulate", "--scenario", bad, "--out", tmp_path / "x.csv"],
                   lambda: gimbal.simulate(bad))
    assert "did you mean `duration`" in str(e)


def test_flags_that_do_not_apply_raise_the_cli_message(cli, paper_design_json, tmp_path):
    s, x = EXAMPLES / "open-loop.toml", tmp_path / "x.csv"
    same_error(cli, gimbal.InputError, ["simulate", "--scenario", s, "--design", paper_design_json, "--out", x],
               lambda: gimbal.simulate(s, design=paper_design_json))
    same_error(cli, gimbal.InputError,
               ["simulate", "--scenario", "paper-pitch", "--controller", "pi", "--design", paper_design_json, "--out", x],
               lambda: gimbal.simulate("paper-pitch", "pi", design=paper_design_json))
    same_error(cli, gimbal.InputError,
               ["simulate", "--scenario", "paper-pitch", "--controller", "ftb", "--sample-rate-hz", "0", "--out", x],
               lambda: gimbal.simulate("paper-pitch", "ftb", sample_rate_hz=0.0))
    with pytest.raises(gimbal.InputError, match="^--controller: unknown controller kind `lqr`"):
        gimbal.simulate("paper-pitch", "lqr")


def test_a_step_rk4_cannot_take_is_refused_before_the_run(cli, tmp_path):
    # the paper's PI on a 5 ms RK4 step: friction too stiff for it, refused before any work (rows
    # every 10 ms, so that the step divides their spacing, as --dt requires)
    text = (EXAMPLES / "closed-loop.toml").read_text().replace("output_every = 10 ", "output_every = 100 ")
    text = "\n".join(line for line in text.splitlines() if not line.startswith("sample_rate_hz"))
    coarse = tmp_path / "coarse.toml"
    coarse.write_text(text)
    args = ["simulate", "--scenario", coarse, "--controller", "pi", "--dt", "0.005", "--out", tmp_path / "w.csv"]
    e = same_error(cli, gimbal.InputError, args, lambda: gimbal.simulate(coarse, "pi", dt=0.005))
    assert "too fast for RK4" in str(e)


def test_ctrl_c_interrupts_a_long_run():
    # 100 s at 1e-5 s: ten million RK4 steps, tens of seconds; SIGINT after 0.3 s stops it
    s = {
        "duration": 100.0, "dt": 1e-5, "output_every": 1000, "gimbal": "paper",
        "initial": {"psi_deg": 0.0, "theta_deg": 20.0, "psi_dot_deg_s": 0.0, "theta_dot_deg_s": 0.0},
        "base": {"p": [], "q": [], "r": []},
        "friction": {"viscous": True, "coulomb": False, "cable": False},
    }
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            gimbal.simulate(s, frame=False)
    finally:
        timer.cancel()
    # the cancel request is cleared: the next run works
    short = dict(s, duration=0.01)
    assert len(gimbal.simulate(short, frame=False)["t"]) == 2


def test_a_panic_is_an_internal_error_not_a_crash():
    with pytest.raises(gimbal.InternalError) as e:
        gimbal._native._panic_on_worker()
    assert str(e.value).startswith("internal error: a deliberate panic (python/tests)")
    assert "a bug in gimbal" in str(e.value) and e.value.exit_code == 101
    # the module still works
    assert gimbal.design().gains.shape == (4, 2, 4)
