"""The linear model from Python: python-control takes it unchanged, and its poles and
margins are the CLI's (``rmsim poles``, ``rmsim margins``)."""

from __future__ import annotations

import json

import control
import numpy as np
import pytest

import rmsim
from conftest import cli


def test_the_model_is_the_clis_and_control_takes_it():
    m = rmsim.linearize("fig13", 0.5)
    done = cli("linearize", "assets/scenarios/fig13.json", "--at", "0.5", "--json")
    assert done.returncode == 0, done.stderr
    v = json.loads(done.stdout)
    # The same numbers, to the bit, and the names.
    for key in ("A", "B", "C", "D", "K", "B_u"):
        assert np.array_equal(getattr(m, key), np.array(v[key])), key
    assert (m.states, m.inputs, m.outputs, m.dt) == (v["states"], v["inputs"], v["outputs"], 0.00875)
    sys = m.to_control()
    assert sys.dt == m.dt and sys.nstates == len(m.states)
    # python-control's poles are the loop's and the reference's, as `rmsim poles` lists them:
    # eigenvalues of the same matrix by another library (LAPACK against nalgebra's Schur
    # form). The three joints' alike motors give nearly repeated eigenvalues, which are
    # ill-conditioned: the two agree to 5e-7 there, to 1e-12 elsewhere.
    done = cli("poles", "assets/scenarios/fig13.json", "--at", "0.5", "--json")
    listed = json.loads(done.stdout)
    ours = np.sort_complex(np.array([p["re"] + 1j * p["im"] for p in listed["poles"] + listed["reference_poles"]]))
    theirs = np.sort_complex(control.poles(sys))
    assert len(ours) == len(theirs)
    for z in ours:
        assert np.min(np.abs(theirs - z)) < 2e-6, z
    assert m.stable == listed["stable"]


def test_margins_are_the_clis_and_control_confirms_them():
    # Gain 3 on the loaded arm at rest, engaged springs. python-control's own margin search
    # (stability_margins) breaks down on this 21-state loop: its transfer-function route
    # loses the poles near z = 1 and it reports dozens of crossings its own state-space
    # evaluation does not show. So its evaluation of the loop confirms ours: at our
    # crossovers |L| is 1 and arg L is −180°, and |L| there gives our gain margin.
    m = rmsim.linearize("fig17", 0.0, engaged=True)
    done = cli("margins", "assets/scenarios/fig17.json", "--at", "0", "--engaged", "--json")
    theirs = json.loads(done.stdout)["margins"]
    for j in (1, 2, 3):
        ours = theirs[j - 1]
        assert ours == m.margins[j - 1]
        loop = m.loop(j)
        sys = control.ss(loop["A"], loop["B"], loop["C"], loop["D"], m.dt)
        at = lambda hz: complex(np.squeeze(sys(np.exp(2j * np.pi * hz * m.dt))))
        g = at(ours["gain_crossover_hz"])
        # Interpolated between 4000 frequencies: to 0.05 dB and 0.2 degrees.
        assert abs(20 * np.log10(abs(g))) < 0.05, (j, g)
        pm = (np.degrees(np.angle(g)) + 180.0 + 180.0) % 360.0 - 180.0
        assert pm == pytest.approx(ours["phase_margin_deg"], abs=0.2), (j, pm, ours)
        p = at(ours["phase_crossover_hz"])
        assert abs(abs(np.degrees(np.angle(p))) - 180.0) < 0.2, (j, p)
        assert -20 * np.log10(abs(p)) == pytest.approx(ours["gain_margin_db"], abs=0.05), (j, p, ours)


def test_a_time_outside_the_run_and_a_joint_that_is_not_are_refused():
    with pytest.raises(rmsim.InputError, match="joint 0: must be 1, 2 or 3"):
        rmsim.linearize("fig13", 0.0).loop(0)
    with pytest.raises(rmsim.InputError, match="`at` = 41 s is out of range"):
        rmsim.linearize("fig13", 41.0)
    with pytest.raises(rmsim.InputError, match="observed link states"):
        rmsim.linearize({**json.loads(rmsim._core.scenario_json("fig13")), "link_states": "observed"}, 1.0)


def test_the_plant_ports_passivity_is_numpys():
    # Fig. 13 at rest on engaged springs: the plant's ports as numpy evaluates them from the
    # model's continuous matrices, against the core's index ν = λ_min(G + Gᴴ)/(2 σ_max(G)).
    m = rmsim.linearize("fig13", 0.0, engaged=True)
    assert m.torque_A.shape == (12, 12) and m.torque_B.shape == (12, 3)
    assert m.plant_A.shape[0] == m.plant_B.shape[0] >= 12
    for key, (a, b) in {"torque": (m.torque_A, m.torque_B), "voltage": (m.plant_A, m.plant_B)}.items():
        for k in range(0, len(m.passivity_hz), 50):
            s = 2j * np.pi * m.passivity_hz[k]
            g = np.linalg.solve(s * np.eye(a.shape[0]) - a, b)[9:12, :]
            nu = np.linalg.eigvalsh(g + g.conj().T).min() / (2 * np.linalg.norm(g, 2))
            assert nu == pytest.approx(m.passivity[key][k], abs=1e-6), (key, m.passivity_hz[k])
    # At rest the mechanical plant is lossless (ν = 0), the sampled port is not passive near
    # the Nyquist frequency (the hold's lag).
    assert np.all(np.abs(m.passivity["torque"]) < 1e-6)
    assert m.passivity["sampled"][-1] < 0.0 and m.passivity["voltage"].min() >= -1e-6
    assert m.unstable_modes == {"torque": 0, "voltage": 0, "sampled": 0}
