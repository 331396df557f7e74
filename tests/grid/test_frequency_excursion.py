"""Where zigrid and ANDES part at large frequency excursions (issue 30): the
classical-machine cases of ``reference/excursion/`` against an independent phasor
reference with the network at 60 Hz (ANDES's model) and with the network at the
actual frequency (zigrid's EMT network), docs/validation.md section 7.

Cases (``reference/excursion/cases.py``): every unit the classical model (zigrid's
two-axis machine with Xd = Xq = X'd = X'q, no exciter, governor or stabiliser;
ANDES's GENCLS), constant mechanical torque, constant-impedance loads, D = 0:

* ``ieee9_islanding``: lines 5-7 and 6-9 opened at 1 s; each island's COI
  frequency ramps (G1: -1.42 Hz/s to 57.16 Hz at 3 s; G2+G3: +4.70 Hz/s to 69.4 Hz).
* ``kundur_trip_g4``: G4 tripped at 1 s; without exciters the constant-impedance
  loads' voltage absorbs the deficit: the bus-7 voltage swings 0.67-0.91 pu, the COI
  frequency stays within 59.7-60.2 Hz (a voltage swing, not a frequency excursion).

The events open every pole at once at 1.0 s in zigrid (``zigrid_runs.py``), as ANDES
and the reference switch; zigrid's default (each pole at its current zero, a mean
3.4-3.6 ms later) shifts a 4.7 Hz/s ramp by a further -0.016 Hz (README there).

References (``reference/excursion/make_phasor_reference.py``, numpy/scipy, stored):

* ``at60``: algebraic network at 60 Hz; reproduces ANDES 2.0.0 (``make_andes_classical.py``)
  within 0.24 mHz (``test_reference_is_andes_at_60_hz``).
* ``freq`` / ``freq_sv``: the same, quasi-statically at each island's COI frequency
  (X = w L, B = w C, the loads' L and C, the machines' X'd); ``_sv`` with the stator
  speed voltage (EMF w E', T_e = P_e / w), the model of zigrid's default stator.
* ``dynamic`` / ``dynamic_sv``: the network with its transients (positive-sequence
  EMT in the 60-Hz frame: (X/w_b) dI/dt + (R + jX) I = dV; no frequency chosen).

Measured (zigrid at 50 us; 0.01-s samples, the whole run):

=================  ==========  ==============  ============  ==============
case, stator       vs ANDES    vs ``freq``     vs dynamic    gap explained
=================  ==========  ==============  ============  ==============
9-bus G2+G3, ph.   -72.2 mHz   1.44 mHz        0.08 mHz      by ``freq`` and dynamic
9-bus G2+G3, EMT   -558.6 mHz  1.50 mHz        0.08 mHz      (-485 of it the speed voltage)
9-bus G1, ph./EMT  -1.9/+106   1.17 mHz        0.08 mHz      by both
Kundur, ph.        -22.1 mHz   +78.8 mHz       0.45 mHz      by dynamic only
Kundur, EMT        -113.0 mHz  +61.1 mHz       0.38 mHz      by dynamic only
=================  ==========  ==============  ============  ==============

Tolerances: the dynamic reference 2 mHz, the quasi-static one 3 mHz, for the
trajectory and for the explained gap. What they must hold: the reference's own
error (0.24 mHz against ANDES at 60 Hz: ANDES's event sub-steps), zigrid's step
error (halving the step to 25 us moves zigrid by 0.07-0.36 mHz; at 25 us it is
0.02-0.1 mHz from the dynamic reference), and for the quasi-static reference what it
leaves out (the network's amplitude transients: 1.2-1.5 mHz, largest in the first
50 ms after the opening). They are 20-200 times below the gaps they explain
(72, 559, 113 mHz; Kundur's phasor-stator 22 mHz: 11 times), so a wrong frequency
law (a reactance held at 60 Hz, a load's L and C swapped, the torque form) fails them.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from tests.grid.reference.excursion import zigrid_runs as Z
from tests.grid.reference.excursion.cases import CASES

REF = Path(__file__).parent / "reference" / "excursion"
SUMMARY = json.loads((REF / "phasor_reference_summary.json").read_text())
TOL_DYNAMIC = 0.002  # Hz
TOL_QUASI_STATIC = 0.003  # Hz


def table(name):
    path = REF / name
    hdr = path.read_text().split("\n", 1)[0].split(",")
    return hdr, np.loadtxt(path, delimiter=",", skiprows=1)


@pytest.fixture(scope="module")
def runs():
    """zigrid, both stators, both cases (3 s and 6 s at 50 us)."""
    return {(case, sv): Z.run(case, sv) for case in CASES for sv in (False, True)}


def series(runs, case, sv, key):
    """(t grid, zigrid, ANDES, reference columns by variant) on the 0.01-s grid."""
    ah, a = table(f"andes_{case}.csv")
    ph, p = table(f"phasor_{case}.csv")
    t, f, _ = runs[case, sv]
    g = a[:, 0]
    assert np.allclose(g, p[:, 0])
    ref = {v: p[:, ph.index(f"{v}_{key}_hz")] for v in SUMMARY["cases"][case]["variants"]}
    return g, np.interp(g, t, f[key]), a[:, ah.index(f"coi_freq_{key}_hz")], ref


PARAMS = [pytest.param(case, sv, key, id=f"{case}-{'emt' if sv else 'phasor_stator'}-{key}")
          for case in CASES for sv in (False, True) for key in CASES[case]["islands"]]
ISLANDING = [p for p in PARAMS if p.values[0] == "ieee9_islanding"]
KUNDUR = [p for p in PARAMS if p.values[0] == "kundur_trip_g4"]


def test_reference_is_andes_at_60_hz():
    """The reference's 60-Hz network reproduces ANDES's GENCLS runs (validates the
    script): largest COI difference over the whole run below 0.5 mHz."""
    for case, c in SUMMARY["cases"].items():
        for key, err in c["variants"]["at60"]["max_abs_diff_to_andes_hz"].items():
            assert err < 5e-4, (case, key, err)


@pytest.mark.parametrize("case,sv,key", PARAMS)
def test_dynamic_reference_is_zigrid(runs, case, sv, key):
    """The network with its transients (no frequency chosen): zigrid's COI
    trajectory within 2 mHz, both stators, both cases."""
    g, z, _, ref = series(runs, case, sv, key)
    err = np.max(np.abs(z - ref["dynamic_sv" if sv else "dynamic"]))
    assert err < TOL_DYNAMIC, err


@pytest.mark.parametrize("case,sv,key", PARAMS)
def test_the_gap_to_andes_is_the_emt_network(runs, case, sv, key):
    """zigrid - ANDES equals the reference's (network with transients) - (network at
    60 Hz, ANDES's model) within 2 mHz at every sample: with the phasor-like stator
    the whole gap is the network; with the EMT stator it is the network and the
    speed voltage (T_e = P_e / w: the reference's ``sv_only`` - ``at60``)."""
    g, z, a, ref = series(runs, case, sv, key)
    err = np.max(np.abs((z - a) - (ref["dynamic_sv" if sv else "dynamic"] - ref["at60"])))
    assert err < TOL_DYNAMIC, err


@pytest.mark.parametrize("case,sv,key", ISLANDING)
def test_islanding_gap_is_the_reactances_at_the_island_frequency(runs, case, sv, key):
    """The 9-bus islanding (smooth ramps to 57.2 and 69.4 Hz): the quasi-static
    correction alone (X = w L, B = w C at each island's COI frequency) gives zigrid's
    trajectory within 3 mHz and explains its gap to ANDES; the G2+G3 gap itself is
    far outside that (72 mHz phasor stator, 559 mHz EMT stator)."""
    g, z, a, ref = series(runs, case, sv, key)
    corr = ref["freq_sv" if sv else "freq"]
    assert np.max(np.abs(z - corr)) < TOL_QUASI_STATIC
    assert np.max(np.abs((z - a) - (corr - ref["at60"]))) < TOL_QUASI_STATIC
    if key == "G2+G3":
        assert z[-1] - a[-1] < -0.06  # the gap this explains: zigrid lower at 69 Hz
        # the network's part alone (the same stator on both sides) is that large too
        assert corr[-1] - ref["sv_only" if sv else "at60"][-1] < -0.06


@pytest.mark.parametrize("case,sv,key", KUNDUR)
def test_kundur_swing_is_not_quasi_static(runs, case, sv, key):
    """Kundur's classical G4 trip (the voltage swinging 0.67-0.91 pu at 0.7 Hz, the
    frequency within +-0.3 Hz): the quasi-static correction predicts a gap 3-4 times
    too large (and of the wrong size), the network with its transients gives the
    measured one (test_the_gap_to_andes_is_the_emt_network). The quasi-static
    correction is the criterion only for smooth excursions."""
    g, z, a, ref = series(runs, case, sv, key)
    corr = ref["freq_sv" if sv else "freq"]
    assert np.max(np.abs(z - corr)) > 0.03
    assert abs(z[-1] - a[-1]) > 5 * TOL_DYNAMIC  # there is a gap, and the dynamic reference has it


# --------------------------------------------------------------------------
# The full Kundur models (GENROU + EXDC2 + TGOV1, kundur.dyr unchanged: the case of
# test_psse_dynamics.py whose G4-trip nadir is xfail there): the reference of
# reference/excursion/make_full_reference.py with the same models. Its 60-Hz network
# reproduces ANDES's stored run (../andes_kundur_trip_g4.csv) within 0.08 mHz over
# 15 s; with the network's transients it gives zigrid's nadir: the whole -0.061 Hz.
# --------------------------------------------------------------------------
FULL = json.loads((REF / "full_reference_summary.json").read_text())["variants"]
T_FULL = 6.5  # past the nadir (5.6 s)


@pytest.fixture(scope="module")
def full_run():
    from tests.machines.test_against_andes import phasor_stator
    from zigrid_cli.grid import load_grid
    from zigrid_cli.grid.units import load_unit_params
    from zigrid_cli.solver.study import run_study
    from zigrid_cli.solver.verdict import coi

    grid = load_grid("kundur")
    r = run_study(grid, phasor_stator(load_unit_params(grid)), {}, [Z.UnitTripNow(1.0, "G4")],
                  t_end=T_FULL, dt=50e-6, output_dt=1e-3)
    return r.sim.t(), coi(r.sim, grid)[0]


def test_full_kundur_reference_is_andes_at_60_hz():
    assert FULL["at60"]["max_abs_diff_to_andes_hz"] < 5e-4


def test_full_kundur_nadir_gap_is_the_emt_network(full_run):
    """Phasor-like stator: zigrid's trajectory within 2 mHz of the reference with the
    network's transients (0.15 mHz measured over 15 s), and the nadir gap to ANDES
    (-61 mHz, test_psse_dynamics.py's xfail) is the reference's dynamic - at60."""
    t, f = full_run
    hdr, q = table("full_kundur_trip_g4.csv")
    m = q[:, 0] <= T_FULL + 1e-9
    z = np.interp(q[m, 0], t, f)
    assert np.max(np.abs(z - q[m, hdr.index("dynamic_coi_hz")])) < TOL_DYNAMIC
    post = t >= 1.0
    nadir = float(np.min(f[post]))
    andes = json.loads((REF.parent / "andes_kundur_summary.json").read_text())["cases"]["trip_g4"]["coi_nadir_hz"]
    gap, explained = nadir - andes, FULL["dynamic"]["coi_nadir_hz"] - FULL["at60"]["coi_nadir_hz"]
    assert gap < -0.05  # the gap of test_psse_dynamics.py
    assert abs(gap - explained) < TOL_DYNAMIC, (gap, explained)
