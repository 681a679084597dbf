"""docs/python.md: its worked example runs as it stands."""

import re

from conftest import REPO, need


def test_worked_example_runs(tmp_path, monkeypatch):
    need("matplotlib")
    need("control")
    text = (REPO / "docs" / "python.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, "docs/python.md has no python block"
    monkeypatch.chdir(tmp_path)
    for code in blocks:
        exec(compile(code, "docs/python.md", "exec"), {"__name__": "docs_example"})
    assert (tmp_path / "pitch.png").stat().st_size > 10_000
