"""python-control on gimbal's loops: the margins of a vertex loop equal gimbal's frequency view."""

import math

import numpy as np
import pytest

import gimbal
from conftest import need


@pytest.fixture(scope="module")
def paper():
    return gimbal.design()


def test_margins_of_every_vertex_loop_equal_gimbals_own(paper):
    control = need("control")
    for j in range(len(paper.vertices)):
        loop = paper.vertex_loop(j)
        assert loop.analysis["stable"]
        for axis in (0, 1):
            ours = loop.axis_analysis(axis)
            L = loop.loop_gain(axis)
            gm, pm, wcg, wcp = control.margin(L)
            assert abs(pm - ours["phase_margin_deg"]) < 1e-6, (j, axis, pm, ours)
            assert abs(wcp / (2 * math.pi) - ours["crossover_hz"]) < 1e-6 * ours["crossover_hz"], (j, axis)
            # Every phase crossover python-control finds, but w = 0: the controller's integrator is
            # a pole at 0 that the eigenvalue solver puts at +-1e-19, so L(0) comes out a huge real
            # number and python-control takes DC for a phase crossover. (gimbal's grid starts at
            # 0.01 Hz; the phase of a loop with an integrator tends to -90 deg there, not -180.)
            gms, _pms, _sms, wpcs, _wgcs, _wms = control.stability_margins(L, returnall=True)
            crossings = [(g, w) for g, w in zip(gms, wpcs) if w > 0]
            if ours["gain_margin_db"] is None:
                assert crossings == [], (j, axis, crossings)
            else:
                g, w = min(crossings, key=lambda c: abs(math.log10(c[0])))
                assert abs(20 * math.log10(g) - ours["gain_margin_db"]) < 1e-6, (j, axis)
                assert abs(w / (2 * math.pi) - ours["phase_crossover_hz"]) < 1e-6 * ours["phase_crossover_hz"]


def test_bode_of_a_vertex_loop_equals_gimbals_loop_gain(paper):
    control = need("control")
    matplotlib = need("matplotlib")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    f = np.logspace(-2, 4, 61)  # Hz
    for j in range(len(paper.vertices)):
        loop = paper.vertex_loop(j)
        ours = loop.response(f)
        for axis in (0, 1):
            L = loop.loop_gain(axis)
            theirs = np.squeeze(control.frequency_response(L, 2 * np.pi * f).complex)
            assert np.allclose(theirs, ours[:, axis], rtol=1e-9, atol=0), (j, axis)
            # and control.bode draws it
            control.bode(L, 2 * np.pi * f)
            plt.close("all")


def test_vertex_state_space_as_control_statespace(paper):
    control = need("control")
    m = paper.vertex_state_space(1)
    sys = m.ss
    assert isinstance(sys, control.StateSpace)
    assert sys.ninputs == 4 and sys.noutputs == 2 and sys.nstates == 4
    # the closed loop of the vertex gain, built by python-control, has the design's poles
    K = paper.gains[1]
    closed = control.StateSpace(m.A + m.B @ K, m.G, m.C, np.zeros((2, 2)))
    assert np.allclose(np.sort_complex(closed.poles()), np.sort_complex(np.linalg.eigvals(m.A + m.B @ K)))
    assert np.all(closed.poles().real < 0)
    assert isinstance(paper.vertex_loop(1).plant_ss, control.StateSpace)
