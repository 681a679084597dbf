"""gimbal.design and Design: the CLI's design bit for bit, the same validation and messages."""

import json

import numpy as np
import pytest

import gimbal
from conftest import EXAMPLES, run_cli, same_error


def test_paper_setting_gives_the_cli_gains_bit_for_bit(paper_design_json):
    d = gimbal.design()
    cli = json.loads(paper_design_json.read_text())
    expected = np.array(cli["gains"], dtype=float)
    assert d.gains.shape == (4, 2, 4)
    # bit for bit: the same doubles, not merely close ones
    assert d.gains.tobytes() == expected.tobytes()
    assert gimbal.design({}).gains.tobytes() == expected.tobytes()
    # the whole record too, but for the solver's wall time
    mine = json.loads(d.to_json())
    for rec in (mine, cli):
        rec["solver"].pop("solve_time_s")
    assert mine == cli
    assert d.certificate == cli["certificate"]
    assert d.vertices == cli["vertices"]
    assert "c1 = 1" in d.report or "c1" in d.report


def test_a_design_file_and_the_same_keys_as_a_dict(cli, tmp_path):
    spec = EXAMPLES / "design-paper.toml"
    out = tmp_path / "d.json"
    run_cli(cli, "design", "--config", spec, "--out", out)
    expected = np.array(json.loads(out.read_text())["gains"])
    assert gimbal.design(spec).gains.tobytes() == expected.tobytes()
    assert gimbal.design(str(spec)).gains.tobytes() == expected.tobytes()
    # a dict of other settings designs something else, as a file with those keys would
    (tmp_path / "c2.toml").write_text("c2 = 120.0\n")
    run_cli(cli, "design", "--config", tmp_path / "c2.toml", "--out", tmp_path / "c2.json")
    expected = np.array(json.loads((tmp_path / "c2.json").read_text())["gains"])
    assert gimbal.design({"c2": 120.0}).gains.tobytes() == expected.tobytes()


def test_load_and_to_json_round_trip(paper_design_json, tmp_path):
    d = gimbal.Design.load(paper_design_json)
    assert d.source == str(paper_design_json)
    text = paper_design_json.read_text()
    assert d.to_json().strip() == text.strip()
    d.save(tmp_path / "again.json")
    assert gimbal.Design.load(tmp_path / "again.json").gains.tobytes() == d.gains.tobytes()
    assert gimbal.Design.from_json(text).gains.tobytes() == d.gains.tobytes()


def test_bad_file_raises_input_error_with_the_cli_message(cli, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("c3 = 1.0\n")
    e = same_error(cli, gimbal.InputError, ["design", "--config", bad], lambda: gimbal.design(bad))
    assert "unknown field `c3`" in str(e) and "did you mean" in str(e)


def test_bad_value_raises_input_error_with_the_cli_message(cli, tmp_path):
    bad = tmp_path / "neg.toml"
    bad.write_text("c2 = -3.0\n")
    e = same_error(cli, gimbal.InputError, ["design", "--config", bad], lambda: gimbal.design(bad))
    assert "c2" in str(e)


def test_a_bad_dict_is_named_and_has_no_line_numbers():
    with pytest.raises(gimbal.InputError) as e:
        gimbal.design({"c3": 1.0})
    msg = str(e.value)
    assert msg.startswith("design spec: unknown field `c3`"), msg
    assert "did you mean" in msg and "line 1" not in msg
    with pytest.raises(gimbal.InputError, match="field `c2`"):
        gimbal.design({"c2": -1.0})
    with pytest.raises(gimbal.InputError, match="cannot be written in an input file"):
        gimbal.design({"c2": object()})


def test_missing_file_is_an_input_error(cli, tmp_path):
    nope = tmp_path / "nope.toml"
    same_error(cli, gimbal.InputError, ["design", "--config", nope], lambda: gimbal.design(nope))


def test_infeasible_raises_infeasible_with_the_cli_message(cli, tmp_path):
    spec = tmp_path / "tight.toml"
    # a tiny c2 with a large disturbance budget: no certified controller
    spec.write_text("c2 = 1.001\nd = 50.0\n")
    e = same_error(cli, gimbal.Infeasible, ["design", "--config", spec], lambda: gimbal.design(spec), expect=2)
    assert isinstance(e, gimbal.GimbalError)


def test_vertex_state_space_is_the_design_model(paper_design_json):
    d = gimbal.Design.load(paper_design_json)
    for j in range(len(d.vertices)):
        m = d.vertex_state_space(j)
        assert m.A.shape == (4, 4) and m.B.shape == (4, 2) and m.G.shape == (4, 2) and m.C.shape == (2, 4)
        # z = the rate errors omega_ey, omega_ez (states 1 and 3)
        assert np.array_equal(m.C, np.array([[0, 1, 0, 0], [0, 0, 0, 1.0]]))
        # the certificate's closed loop A + B K_j is Hurwitz at every vertex
        assert np.all(np.linalg.eigvals(m.A + m.B @ d.gains[j]).real < 0)
    with pytest.raises(gimbal.InputError, match="vertex 4 does not exist"):
        d.vertex_state_space(4)


def test_gimbal_objects():
    p = gimbal.Gimbal.paper()
    assert p.reference == "paper"
    assert p.params["inner"]["yy"] == 0.325
    custom = gimbal.Gimbal.from_toml(EXAMPLES / "gimbal-custom.toml")
    assert custom.reference == str(EXAMPLES / "gimbal-custom.toml")
    # a design of a gimbal named by its object: the same as naming its file
    a = gimbal.design({"gimbal": custom, "c2": 165.0})
    b = gimbal.design({"gimbal": str(EXAMPLES / "gimbal-custom.toml"), "c2": 165.0})
    assert a.gains.tobytes() == b.gains.tobytes()
    kw = gimbal.Gimbal(name="k", inner={"jxx": 0.05, "jyy": 0.325, "jzz": 0.2},
                       outer={"jxx": 0.1, "jyy": 0.4, "jzz": 0.6},
                       elevation={"viscous": 0.56, "coulomb": 0.75, "cable": 0.1},
                       azimuth={"viscous": 0.56, "coulomb": 0.75, "cable": 0.1})
    assert kw.reference is None and kw.params["elevation"]["viscous"] == 0.56
    with pytest.raises(gimbal.InputError, match="Gimbal.save"):
        gimbal.design({"gimbal": kw})
    with pytest.raises(gimbal.InputError, match=r"Gimbal\(\.\.\.\): field `inner.jxx`"):
        gimbal.Gimbal(inner={"jxx": -1.0, "jyy": 0.3, "jzz": 0.2}, outer={"jxx": 0.1, "jyy": 0.4, "jzz": 0.6},
                      elevation={"viscous": 0.5, "coulomb": 0.7, "cable": 0.1},
                      azimuth={"viscous": 0.5, "coulomb": 0.7, "cable": 0.1})
