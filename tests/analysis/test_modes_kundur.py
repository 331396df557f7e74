"""Kundur's two-area system: the modes of zigrid's EMT model against ANDES 2.0.0's
eigen-analysis (EIG) of the same files and models (tests/grid/reference/
make_andes_kundur.py, which stored andes_kundur_summary.json: every eigenvalue
with 0.2-2 Hz, its damping ratio and the speed part of its right eigenvector).

ANDES linearises the phasor model (an algebraic network at 60 Hz, GENROU without
the stator's speed voltage); zigrid linearises its EMT step map over three cycles,
network transients and all. With the phasor-like stator (stator_speed_voltage
false) the inter-area and the two local modes agree within 2 % in frequency and
0.01 in damping ratio, as the issue asks, and so does the mode shape (speeds,
0.05 of the largest, 5 deg). With the EMT stator they move by less than 0.1 %
in frequency and 0.004 in damping (docs/small-signal.md gives the figures).
"""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import numpy as np
import pytest

from zigrid_cli.analysis.modes import analyse
from zigrid_cli.grid import load_grid
from zigrid_cli.grid.units import load_unit_params
from zigrid_cli.solver.study import prepare_study

REF = json.loads((Path(__file__).parents[1] / "grid" / "reference" / "andes_kundur_summary.json").read_text())
ANDES = REF["eig"]["all_modes_0p2_2hz"]


@pytest.fixture(scope="module")
def kundur_modes():
    grid = load_grid("kundur")
    base = load_unit_params(grid)
    out = {}
    for conv in ("phasor_stator", "emt"):
        params = copy.deepcopy(base)
        if conv == "phasor_stator":
            for p in params.values():
                p.sg.machine.stator_speed_voltage = False
        _, _, sim = prepare_study(grid, params, {}, [], t_end=1.0, dt=50e-6, record_every=10**9)
        out[conv] = analyse(sim, fmax=5.0)
    return out


def nearest(ms, f_hz):
    osc = [k for k in range(len(ms)) if ms.kind(k) == "oscillatory" and 0.2 <= ms.freq_hz[k] <= 2.0]
    return min(osc, key=lambda k: abs(ms.freq_hz[k] - f_hz))


@pytest.mark.parametrize("conv", ["phasor_stator", "emt"])
@pytest.mark.parametrize("which", [0, 1, 2], ids=["inter-area", "local-1", "local-2"])
def test_mode_against_andes_eig(kundur_modes, conv, which):
    want = ANDES[which]
    ms = kundur_modes[conv]
    k = nearest(ms, want["freq_hz"])
    assert abs(ms.freq_hz[k] - want["freq_hz"]) < 0.02 * want["freq_hz"], ms.freq_hz[k]
    assert abs(ms.damping_ratio[k] - want["zeta"]) < 0.01, ms.damping_ratio[k]
    # no other mode of the band is nearer to it than 2 %
    others = [j for j in range(len(ms)) if j != k and ms.kind(j) == "oscillatory"
              and abs(ms.freq_hz[j] - want["freq_hz"]) < 0.02 * want["freq_hz"]]
    assert not others


@pytest.mark.parametrize("which", [0, 1, 2], ids=["inter-area", "local-1", "local-2"])
def test_mode_shape_against_andes(kundur_modes, which):
    """The speeds in the right eigenvector, scaled to the largest 1 ∠ 0."""
    want = ANDES[which]["speed_shape"]
    ms = kundur_modes["phasor_stator"]
    got = ms.shape(nearest(ms, ANDES[which]["freq_hz"]))
    assert set(got) == set(want)
    for unit, (mag, ang) in want.items():
        z = got[unit]
        assert abs(abs(z) - mag) < 0.05, (unit, abs(z), mag)
        if mag > 0.1:
            d = (math.degrees(math.atan2(z.imag, z.real)) - ang + 180) % 360 - 180
            assert abs(d) < 5.0, (unit, d)


def test_participation_names_the_areas(kundur_modes):
    """The inter-area mode involves all four machines' rotors; each local mode is
    mostly the two machines of one area (ANDES's mode shapes say the same)."""
    ms = kundur_modes["phasor_stator"]
    units = dict(ms.participation_by(nearest(ms, ANDES[0]["freq_hz"]), "unit"))
    assert min(units[g] for g in ("G1", "G2", "G3", "G4")) > 0.1
    for which, area in ((1, ("G1", "G2")), (2, ("G3", "G4"))):
        units = dict(ms.participation_by(nearest(ms, ANDES[which]["freq_hz"]), "unit"))
        assert sum(units[g] for g in area) > 0.7, units
    states = [n for n, _ in ms.participation_by(nearest(ms, ANDES[0]["freq_hz"]), "state")[:4]]
    assert all(n.split()[1] in ("OMEGA", "DELTA") for n in states), states


def test_shapes_are_unit_speeds(kundur_modes):
    ms = kundur_modes["emt"]
    shape = ms.shape(0)
    assert set(shape) == {"G1", "G2", "G3", "G4"}
    assert max(abs(z) for z in shape.values()) == pytest.approx(1.0)
    assert np.isfinite(ms.participation).all() and np.allclose(ms.participation.sum(axis=1), 1.0)
