"""Shared fixtures: the repository, the `gimbal` command (built from it) and optional packages."""

import json
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
EXAMPLES = REPO / "examples"
IN_CI = os.environ.get("CI", "").lower() == "true"


def need(module: str):
    """Imports an optional package; skips without it, except under CI=true, where it fails."""
    try:
        return __import__(module)
    except ImportError:
        if IN_CI:
            pytest.fail(f"`{module}` is not installed, and CI=true: the interop tests must run in CI")
        pytest.skip(f"`{module}` is not installed")


@pytest.fixture(scope="session")
def cli() -> Path:
    """The `gimbal` binary of this repository: $GIMBAL_BIN, or `cargo build --release -p gimbal-cli`."""
    given = os.environ.get("GIMBAL_BIN")
    if given:
        return Path(given)
    out = subprocess.run(
        ["cargo", "build", "--release", "-p", "gimbal-cli", "--message-format=json"],
        cwd=REPO, check=True, capture_output=True, text=True,
    ).stdout
    for line in out.splitlines():
        msg = json.loads(line)
        if msg.get("reason") == "compiler-artifact" and msg.get("executable") and msg["target"]["name"] == "gimbal":
            return Path(msg["executable"])
    raise RuntimeError("cargo built no `gimbal` binary")


def run_cli(cli: Path, *args, cwd=None, expect: int = 0) -> subprocess.CompletedProcess:
    """Runs the CLI and checks its exit code."""
    p = subprocess.run([str(cli), *map(str, args)], cwd=cwd, capture_output=True, text=True)
    assert p.returncode == expect, f"exit {p.returncode}, expected {expect}: {p.stderr}"
    return p


def cli_error(p: subprocess.CompletedProcess) -> str:
    """The CLI's one-line error message, without `error: `."""
    line = p.stderr.strip().splitlines()[-1]
    assert line.startswith("error: "), p.stderr
    return line[len("error: "):]


@pytest.fixture(scope="session")
def paper_design_json(cli, tmp_path_factory) -> Path:
    """`gimbal design --out design.json` (the paper's setting)."""
    out = tmp_path_factory.mktemp("cli-design") / "design.json"
    run_cli(cli, "design", "--out", out)
    return out


def same_error(cli: Path, error, cli_args, call, expect: int = 1):
    """`call()` raises `error` with the message and exit code of the CLI run with `cli_args`."""
    p = run_cli(cli, *cli_args, expect=expect)
    with pytest.raises(error) as e:
        call()
    assert str(e.value) == cli_error(p)
    assert e.value.exit_code == expect
    return e.value
