"""PSS/E GENSAL, the salient-pole machine (machines/models/gensal.py).

1. Against ANDES 2.0.0 (reference/make_andes_gensal.py, outputs beside it): ANDES has
   no GENSAL, but its GENROU with X'q = Xq is GENSAL without saturation (the module
   docstring). One machine (the 9-bus G2 data) against an infinite bus, no exciter or
   governor; at 1 s a 30 MW constant-impedance load step at the HV bus, or a 0.1-s
   resistive three-phase fault there (0.1 pu, the bus voltage down to about 0.5 pu;
   delta swings over 1.1 rad). Criteria (each the largest difference over the 6-s run,
   relative to ANDES's peak-to-peak excursion; P_e averaged over one 60 Hz cycle, and
   from a cycle before each switching to 20 ms after it left out: the EMT network's
   own transients):

   ========================  ============  ===========  ===============================
   stator                    delta, omega  P_e (cycle)  measured (delta, omega, P_e)
   ========================  ============  ===========  ===============================
   ``stator_speed_voltage``  2.5 %         2 %          load step 1.76, 1.86, 1.31 %;
   false (phasor-like)                                  fault 1.83, 1.72, 1.48 %
   true (the EMT default)    0.6 %         0.75 %       load step 0.16, 0.25, 0.27 %;
                                                        fault 0.21, 0.46, 0.47 %
   ========================  ============  ===========  ===============================

   (the fault's 0.46 % in omega is during the fault: the EMT stator's DC-offset torque.)
   The initial point within 2e-5 rad (delta) and 5e-5 pu (Efd) (measured 7.6e-6 and
   1.4e-5: zigrid starts from its discretised network's steady state). Why the EMT
   stator is the closer one here: with the speed voltage at 1 pu (false) the EMF is
   psi'' while the EMT network's reactances act at the rotor's speed, so the current
   carries a (w - 1) P term (a damping the phasor tool does not have); with the speed
   voltage at w the two cancel, I = w psi'' / (j w X''), as in ANDES. A scipy phasor
   model with the same equations (test_smib_phasor.py's) agrees with ANDES to 6.7e-5
   rad on the load step. GENSAL is also GENROU with X'q = Xq in zigrid, bit for bit.
2. Saturation, in closed form from the equations (not from zigrid's code): the
   open-circuit equilibrium Efd = E'q (1 + S_e(E'q)) with S_e the quadratic through
   S(1.0), S(1.2) solved here; the loaded equilibrium from the salient-pole phasor
   diagram (q axis along V + (R_a + j Xq) I, E'q = v_q + R_a i_q + X'd i_d, Efd =
   E'q (1 + S_e(E'q)) + (Xd - X'd) i_d), with the compiled derivatives zero there; a
   saturated machine against the infinite bus starts on that diagram and stays put.
3. Flat start: Kundur with every machine GENSAL (reference/kundur_gensal.dyr, made
   by reference/gensal_cases.py; d-axis saturation on), its EXDC2 and TGOV1 kept: unit
   frequencies within 1e-3 Hz over 2 s (measured: 0).
4. DYR: a GENSAL record is read on MBASE and converted to the system base (H and D
   times MBASE/S_b, reactances times S_b/MBASE); bad curves and short records refused.
"""

from __future__ import annotations

import cmath
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from tests.machines.test_smib_phasor import GRID, XINF
from zigrid_cli._numba import jit
from zigrid_cli.errors import InputError
from zigrid_cli.events import FaultEvent, LoadStepEvent
from zigrid_cli.grid.psse import dyr_params, raw_grid
from zigrid_cli.grid.units import SourceParams, UnitParams
from zigrid_cli.machines import layout as L
from zigrid_cli.machines.kernel import _machine
from zigrid_cli.machines.models.genrou import GenrouParams
from zigrid_cli.machines.models.gensal import GensalParams, GensalSaturation
from zigrid_cli.machines.unit import SgParams, pack_row
from zigrid_cli.powerflow import solve_power_flow
from zigrid_cli.solver.study import run_study

REF = Path(__file__).parent / "reference"
sys.path.insert(0, str(REF))
import gensal_cases as GC  # noqa: E402

SUMMARY = json.loads((REF / "andes_gensal.json").read_text())
G = SUMMARY["machine"]
EV = SUMMARY["events"]
T_END = SUMMARY["integration"]["tf_s"]
F_N = 60.0
#: 400 steps a 60 Hz cycle (41.7 us), a row every 10: one cycle is 40 rows
DT, EVERY, ROWS_PER_CYCLE = 1.0 / (F_N * 400), 10, 40
#: (delta and omega, P_e cycle-averaged) tolerances, fractions of ANDES's peak-to-peak
TOL = {"phasor": (0.025, 0.02), "emt": (0.006, 0.0075)}
SAT = GensalSaturation(s10=0.09, s12=0.38)
#: a curve with a low knee (A = 0.20) for the infinite-bus machine, whose E'q (0.87 pu) is below SAT's (A = 0.84)
SAT_LOW = GensalSaturation(s10=0.1, s12=0.13)


def gensal(**kw) -> GensalParams:
    data = dict(h_s=G["H"], d_pu=G["D"], ra_pu=G["ra"], xd_pu=G["xd"], xq_pu=G["xq"], xd1_pu=G["xd1"],
                xd2_pu=G["xd2"], xl_pu=G["xl"], td10_s=G["Td10"], td20_s=G["Td20"], tq20_s=G["Tq20"])
    return GensalParams(**(data | kw))


def smib(machine, events, t_end=T_END, dt=DT, every=EVERY):
    params = {"G1": UnitParams(rating_mva=192.0, source=SourceParams(x_pu=machine.xd2_pu), sg=SgParams(machine=machine)),
              "INF": UnitParams(rating_mva=1e4, source=SourceParams(x_pu=XINF))}
    return run_study(GRID, params, {"G1": "sg", "INF": "source"}, events, t_end=t_end, dt=dt, record_every=every)


CASES = {
    "loadstep": lambda: [LoadStepEvent(EV["t_s"], EV["loadstep"]["bus"], EV["loadstep"]["p_pu"], 0.0, "ls2")],
    "fault": lambda: [FaultEvent(at=EV["t_s"], duration=EV["fault"]["duration_s"], r_pu=EV["fault"]["rf_pu"],
                                 bus=EV["fault"]["bus"])],
}


# ---------------------------------------------------------------- 1. against ANDES


def test_andes_case_is_gensal_unsaturated():
    """The reference is ANDES GENROU with X'q = Xq, X''q = X''d and no saturation."""
    assert G["xq1"] == G["xq"] and G["xq2"] == G["xd2"] and SUMMARY["andes_version"] == "2.0.0"


@pytest.fixture(scope="module")
def andes_runs():
    out = {}
    for stator in TOL:
        m = gensal(stator_speed_voltage=stator == "emt")
        for case, events in CASES.items():
            r = smib(m, events())
            assert r.sim.status not in ("diverged", "interrupted")
            out[stator, case] = dict(t=r.sim.t().copy(), delta=r.sim.unit_state("G1", L.DELTA).copy(),
                                     omega=r.sim.unit_state("G1", L.OMEGA).copy(),
                                     pe=r.sim.unit_alg("G1", L.PE).copy(), efd=r.sim.unit_alg("G1", L.VF).copy())
    return out


def test_initial_point_against_andes(andes_runs):
    z = andes_runs["phasor", "loadstep"]
    assert z["delta"][0] == pytest.approx(SUMMARY["initial"]["delta_rad"], abs=2e-5)
    assert z["efd"][0] == pytest.approx(SUMMARY["initial"]["efd_pu"], abs=5e-5)


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("stator", TOL)
def test_trajectories_against_andes(andes_runs, stator, case):
    z = andes_runs[stator, case]
    a = np.loadtxt(REF / SUMMARY["cases"][case]["csv"], delimiter=",", skiprows=1)
    ta = a[:, 0]
    tol_state, tol_p = TOL[stator]
    for col, key in ((1, "delta"), (2, "omega")):
        err = np.max(np.abs(np.interp(ta, z["t"], z[key]) - a[:, col]))
        assert err < tol_state * np.ptp(a[:, col]), (key, err, np.ptp(a[:, col]))
    # P_e over one cycle (centred), from a cycle before each switching to 20 ms after it left out
    n = ROWS_PER_CYCLE
    pe = np.convolve(z["pe"], np.ones(n) / n, mode="valid")
    tp = z["t"][n - 1:] - 0.5 * (n - 1) * DT * EVERY
    switched = [EV["t_s"]] + ([EV["t_s"] + EV["fault"]["duration_s"]] if case == "fault" else [])
    keep = (ta > tp[0]) & (ta < tp[-1])
    for ts in switched:
        keep &= (ta < ts - 1.0 / F_N) | (ta > ts + 0.02)
    err = np.max(np.abs(np.interp(ta[keep], tp, pe) - a[keep, 3]))
    assert err < tol_p * np.ptp(a[:, 3]), (err, np.ptp(a[:, 3]))


def test_same_as_genrou_with_xq1_equal_xq():
    """Parity (not a reference): zigrid's genrou with X'q = Xq runs GENSAL's equations."""
    m = gensal()
    ro = GenrouParams(h_s=m.h_s, xd_pu=m.xd_pu, xq_pu=m.xq_pu, xd1_pu=m.xd1_pu, xq1_pu=m.xq_pu, xd2_pu=m.xd2_pu,
                      xq2_pu=m.xd2_pu, xl_pu=m.xl_pu, td10_s=m.td10_s, tq10_s=G["Tq10"], td20_s=m.td20_s,
                      tq20_s=m.tq20_s)
    a, b = (smib(x, CASES["fault"](), t_end=1.5, dt=50e-6, every=20) for x in (m, ro))
    for col in (L.DELTA, L.OMEGA, L.EQ1, L.PSI1D, L.PSI2Q):
        assert np.array_equal(a.sim.unit_state("G1", col), b.sim.unit_state("G1", col)), col
    assert np.array_equal(a.sim.unit_alg("G1", L.PE), b.sim.unit_alg("G1", L.PE))


# ---------------------------------------------------------------- 2. saturation, closed form


def s_e(e, s10, s12):
    """PSS/E's quadratic: S_e(E) E = B (E - A)^2 above A, through S_e(1) = S10, S_e(1.2) = S12."""
    r = math.sqrt(1.2 * s12 / s10)  # (1.2 - A) / (1 - A)
    a = (r - 1.2) / (r - 1.0)
    b = s10 / (1.0 - a) ** 2
    return b * (e - a) ** 2 / e if e > a else 0.0


@jit
def _rates(P, x, i_d, i_q, out):
    te, xadifd = _machine(P[0, L.MODEL], P, 0, x, i_d, i_q, out)
    return te, xadifd


def packed(m):
    P = np.zeros((1, L.N_PAR))
    pack_row(P[0], SgParams(machine=m), 100.0, 100.0)
    return P


def test_saturation_curve_through_its_points():
    for e, s in ((1.0, SAT.s10), (1.2, SAT.s12)):
        assert s_e(e, SAT.s10, SAT.s12) == pytest.approx(s, rel=1e-12)
        assert SAT.factor(e) == pytest.approx(s, rel=1e-12)


@pytest.mark.parametrize("e", [0.5, 0.9, 1.0, 1.1, 1.3])
def test_open_circuit_equilibrium(e):
    """No load: V = E'q = E'' and Efd = E'q (1 + S_e(E'q)); every derivative zero there."""
    m = gensal(saturation=SAT)
    x = np.zeros((1, L.N_STATE))
    efd = m.init_states(0j, 1j * e, x[0])  # the q axis on the EMF
    assert x[0, L.EQ1] == pytest.approx(e, rel=1e-14)
    assert efd == pytest.approx(e * (1.0 + s_e(e, SAT.s10, SAT.s12)), rel=1e-13)
    out = np.zeros_like(x)
    te, xadifd = _rates(packed(m), x, 0.0, 0.0, out)
    assert xadifd == pytest.approx(efd, rel=1e-13) and te == 0.0
    assert np.max(np.abs(out)) < 1e-13


def phasor_diagram(m, v, s):
    """The salient-pole phasor diagram at terminal voltage ``v`` and power ``s`` (out of
    the machine): (delta, i_d, i_q, E'q, Efd)."""
    i = (s / v).conjugate()
    delta = cmath.phase(v + (m.ra_pu + 1j * m.xq_pu) * i)
    rot = cmath.exp(-1j * (delta - math.pi / 2))
    idq, vdq = i * rot, v * rot
    eq1 = vdq.imag + m.ra_pu * idq.imag + m.xd1_pu * idq.real
    sat = s_e(eq1, m.saturation.s10, m.saturation.s12) if m.saturation is not None else 0.0
    return delta, idq.real, idq.imag, eq1, eq1 * (1.0 + sat) + (m.xd_pu - m.xd1_pu) * idq.real


@pytest.mark.parametrize("ra", [0.0, 0.004])
@pytest.mark.parametrize("v,s", [(1.02 * cmath.exp(0.3j), 1.2 + 0.4j), (1.0, 0.5 + 0.5j), (1.05 * cmath.exp(-0.2j), 0.9 + 0.8j)])
def test_loaded_equilibrium_phasor_diagram(v, s, ra):
    """The initialisation (from the EMF behind R_a + jX'', as unit.py) lands on the
    phasor diagram, where the compiled derivatives are zero and T_e = P + R_a |I|^2."""
    m = gensal(saturation=SAT, ra_pu=ra)
    delta, i_d, i_q, eq1, efd = phasor_diagram(m, v, s)
    i = (s / v).conjugate()
    emf = v + (ra + 1j * m.xd2_pu) * i
    assert m.rotor_angle(emf, i) == pytest.approx(delta, abs=1e-13)
    rot = cmath.exp(-1j * (delta - math.pi / 2))
    x = np.zeros((1, L.N_STATE))
    got = m.init_states(i * rot, emf * rot, x[0])
    assert x[0, L.EQ1] == pytest.approx(eq1, rel=1e-13)
    assert got == pytest.approx(efd, rel=1e-13)
    assert s_e(eq1, SAT.s10, SAT.s12) > 0.03  # on the saturated part of the curve
    out = np.zeros_like(x)
    te, xadifd = _rates(packed(m), x, i_d, i_q, out)
    assert xadifd == pytest.approx(efd, rel=1e-13)
    assert te == pytest.approx(s.real + ra * abs(i) ** 2, rel=1e-13)
    assert np.max(np.abs(out)) < 1e-13


def test_saturated_machine_starts_on_the_phasor_diagram():
    """The infinite-bus machine saturated: the run starts at the diagram of the power
    flow's V and S (within the discretised network's steady state) and stays there."""
    m = gensal(saturation=SAT_LOW)
    r = smib(m, [], t_end=1.0, dt=50e-6, every=20)
    pf = solve_power_flow(GRID)
    delta, _, _, eq1, efd = phasor_diagram(m, pf.bus_v(1), pf.unit_s["G1"])
    assert r.sim.unit_state("G1", L.DELTA)[0] == pytest.approx(delta, abs=5e-5)
    assert r.sim.unit_state("G1", L.EQ1)[0] == pytest.approx(eq1, abs=5e-5)
    assert r.sim.unit_alg("G1", L.VF)[0] == pytest.approx(efd, abs=1e-4)
    assert efd > phasor_diagram(gensal(), pf.bus_v(1), pf.unit_s["G1"])[4] + 0.05  # saturation needs more field
    w = r.sim.unit_state("G1", L.OMEGA)
    assert np.max(np.abs(w - 1.0)) < 1e-9
    vf = r.sim.unit_alg("G1", L.VF)
    assert np.max(np.abs(vf - vf[0])) < 1e-9


# ---------------------------------------------------------------- 3. flat start, Kundur with GENSAL


def test_kundur_dyr_is_what_gensal_cases_makes():
    assert (REF / "kundur_gensal.dyr").read_text() == GC.dyr_text()


def test_kundur_gensal_flat_start():
    pg = raw_grid(GC.RAW, "kundur")
    params = dyr_params(pg, GC.DYR)
    assert all(p.sg.machine.model == "gensal" and p.sg.machine.saturation is not None for p in params.values())
    r = run_study(pg.grid, params, {}, [], t_end=2.0, dt=50e-6, output_dt=1e-3)
    for u in r.study.units:
        f = F_N * r.sim.unit_state(u.name, L.OMEGA)
        assert np.max(np.abs(f - F_N)) < 1e-3, u.name
        eq1 = r.sim.unit_state(u.name, L.EQ1)[0]
        assert r.sim.unit_alg(u.name, L.VF)[0] > eq1 * (1.0 + u.params.machine.saturation_factor(eq1))
    assert max(u.params.machine.saturation_factor(r.sim.unit_state(u.name, L.EQ1)[0]) for u in r.study.units) > 0.04
    assert np.max(np.abs(r.sim.un.F)) < 1e-8


# ---------------------------------------------------------------- 4. DYR


def _kundur(tmp_path, text):
    (tmp_path / "kundur.raw").write_text(Path(GC.RAW).read_text())
    (tmp_path / "kundur.dyr").write_text(text)
    return raw_grid(tmp_path / "kundur.raw"), tmp_path / "kundur.dyr"


def test_dyr_record_to_system_base(tmp_path):
    # T'd0 T''d0 T''q0 H D Xd Xq X'd X''d Xl S(1.0) S(1.2), on MBASE
    cons = [7.0, 0.04, 0.06, 5.0, 2.0, 1.1, 0.7, 0.35, 0.25, 0.15, 0.1, 0.4]
    text = GC.dyr_text().replace("1 'GENSAL' 1 8 0.03 0.05 6.5 0 1.8 1.7 0.3 0.25 0.06 0.09 0.38 /",
                                 "1 'GENSAL' 1 " + " ".join(f"{c:g}" for c in cons) + " /")
    pg, dyr = _kundur(tmp_path, text)
    gen = next(g for g in pg.gens.values() if g.unit == "G1")
    k = pg.grid.s_base_mva / gen.mbase
    assert gen.mbase == 900.0 and pg.grid.s_base_mva == 100.0
    m = dyr_params(pg, dyr)["G1"].sg.machine
    assert m.model == "gensal"
    assert (m.td10_s, m.td20_s, m.tq20_s) == (7.0, 0.04, 0.06)
    assert m.h_s == pytest.approx(5.0 * 900 / 100, rel=1e-14) and m.d_pu == pytest.approx(2.0 * 9, rel=1e-14)
    for got, x in ((m.xd_pu, 1.1), (m.xq_pu, 0.7), (m.xd1_pu, 0.35), (m.xd2_pu, 0.25), (m.xl_pu, 0.15)):
        assert got == pytest.approx(x * 100 / 900, rel=1e-14)
    assert m.ra_pu == pytest.approx(gen.zr * k, rel=1e-14, abs=1e-15)
    assert (m.saturation.s10, m.saturation.s12) == (0.1, 0.4)
    no_sat = dyr_params(pg, dyr)["G2"].sg.machine  # the others as gensal_cases wrote them
    assert no_sat.h_s == pytest.approx(58.5) and no_sat.xd2_pu == pytest.approx(0.25 / 9)


@pytest.mark.parametrize("cons,what", [
    ("8 0.03 0.05 6.5 0 1.8 1.7 0.3 0.25 0.06 0.1 0.11", "S(1.2) > 1.2 S(1.0)"),
    ("8 0.03 0.05 6.5 0 1.8 1.7 0.3 0.25 0.06 -0.1 0.3", ">= 0"),
    ("8 0.03 0.05 6.5 0 1.8 1.7 0.3 0.25", "values"),
    ("8 0.03 0.05 6.5 0 1.8 1.7 0.25 0.3 0.06 0 0", "X'"),  # X'd < X''
])
def test_bad_dyr_records_refused(tmp_path, cons, what):
    text = GC.dyr_text().replace("1 'GENSAL' 1 8 0.03 0.05 6.5 0 1.8 1.7 0.3 0.25 0.06 0.09 0.38 /",
                                 f"1 'GENSAL' 1 {cons} /")
    pg, dyr = _kundur(tmp_path, text)
    with pytest.raises(InputError) as exc:
        dyr_params(pg, dyr)
    assert what in str(exc.value)
