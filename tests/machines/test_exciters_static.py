"""The PSS/E models of the Nordic44 and IEEE 14 (IEEEVC) cases: the IEEET2 and SCRX
exciters, the STAB2A stabiliser, the IEEEVC voltage compensator.

1. Closed form (ANDES has no IEEET2, SCRX or STAB2A: its DYR reader maps SCRX to
   SEXS with defaults): each model's compiled equations, as the kernel dispatches
   them (``drive`` integrates them with explicit Euler at a small step for given
   inputs, as test_exciters.py), against the published block diagram's transfer
   function with the limits inactive, integrated by ``scipy.signal.lsim`` here: a
   V_ref step (exciters) and an electrical-power step (STAB2A). Then the limits: the
   regulator / control signal held at its limit, SCRX's bus-fed output scaling with
   V_t, its negative-field-current logic, STAB2A's output limit.
2. Flat start: Kundur with every EXDC2 replaced by IEEET2 / SCRX (and SCRX + STAB2A
   on G1), read from DYR files written here, stays on its power flow for 1 s (every
   derivative ~0, the COI frequency flat to 1e-9 Hz).
3. IEEEVC against ANDES 2.0.0 (reference/make_andes_ieee14_ieeevc.py): ANDES's own
   ieee14_ieeevc.raw/.dyr (tests/grid/reference/andes_cases/), G6 tripped at 1 s,
   10 s, constant-impedance loads, ``stator_speed_voltage: false`` (ANDES GENROU's
   stator). zigrid reads the DYR without its IEEEVC record (the PSS/E reader,
   grid/psse.py, does not read the ``compensator`` axis yet) and the compensator is
   set on G8 from the record's own values. COI nadir within 0.05 Hz, its time within
   5 %, G8's field voltage over the run within 15 % of its largest excursion, G8's
   terminal voltage within 0.002 pu; and G8's field voltage closer to ANDES's run
   with the compensator than to its run without it (the check can tell). Measured
   (with the compensator): nadir 0.0008 Hz, its time 0.44 %, the COI trace within
   0.0009 Hz, G8's Efd within 0.0057 pu of a 0.187 pu excursion (3 %), its V_t within
   0.0010 pu; ANDES's own runs with and without the compensator differ by 0.026 pu
   in G8's Efd. The reference script corrects ANDES 2.0.0's initialisation of this
   case (not an equilibrium: its exciter's V_ref is set from the uncompensated
   voltage; see make_andes_ieee14_ieeevc.py).
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
from scipy import signal

from zigrid_cli._numba import jit
from zigrid_cli.events import UnitTripEvent
from zigrid_cli.grid.psse import dyr_params, raw_grid
from zigrid_cli.machines import EXCITERS, STABILIZERS
from zigrid_cli.machines import layout as L
from zigrid_cli.machines.compensators.ieeevc import IeeevcParams
from zigrid_cli.machines.exciters.ieeet2 import Ieeet2Params
from zigrid_cli.machines.exciters.scrx import ScrxParams
from zigrid_cli.machines.kernel import _exciter, _exciter_clamp, _stabilizer
from zigrid_cli.machines.stabilizers.stab2a import Stab2aParams
from zigrid_cli.solver.study import run_study
from zigrid_cli.solver.verdict import coi

HERE = Path(__file__).parent
GRIDS = HERE.parents[1] / "zigrid_cli" / "data" / "configs" / "grids"
REF14 = HERE.parent / "grid" / "reference"
SUMMARY = json.loads((REF14 / "andes_ieee14_ieeevc_summary.json").read_text())


# ---------------------------------------------------------------- 1. closed form


@jit
def drive(P, x, F, h, vt, w, te, xadifd, vref_step, t_step, out_efd, out_vs):
    """Euler-integrate unit 0's exciter (and stabiliser) for len(vt) steps: inputs
    vt[k] (= v_d, v_q = 0), w[k], te[k], xadifd[k]; V_ref raised by vref_step at step
    t_step; F scratch."""
    for k in range(vt.size):
        if k == t_step:
            P[0, L.VREF] += vref_step
        vs = _stabilizer(P[0, L.PSS], P, 0, x, w[k], te[k], vt[k], F)
        efd = _exciter(P[0, L.EXC], P, 0, x, vt[k], vt[k], 0.0, 0.0, 0.0, w[k], xadifd[k], vs, 0.0, F)
        out_efd[k] = efd
        out_vs[k] = vs
        for s in range(x.shape[1]):
            x[0, s] += h * F[0, s]
        _exciter_clamp(P[0, L.EXC], P, 0, x, vt[k])


def packed(exc, efd0=2.0, vt0=1.0, pss=None, te0=0.0, k_base=1.0):
    P = np.zeros((1, L.N_PAR))
    x = np.zeros((1, L.N_STATE))
    for reg, block, col in ((EXCITERS, exc, L.EXC), (STABILIZERS, pss, L.PSS)):
        if block is not None:  # as unit.pack_row, without a machine
            P[0, col] = reg.of(block).code
            block.pack(P[0], k_base=k_base)
            if hasattr(reg.of(block).module, "derive"):
                reg.of(block).module.derive(P[0])
    exc.init_states(efd0, vt0, x[0], P[0], v_dq=vt0 + 0j, i_dq=0j)
    if pss is not None:
        pss.init_states(pss.input_value(te0, k_base, vt0), x[0])
    return P, x


def run(P, x, t_end, h, vref_step=0.0, t_step=0, vt=1.0, w=1.0, te=0.0, xadifd=2.0):
    n = int(round(t_end / h))
    full = lambda v: np.full(n, float(v)) if np.isscalar(v) else v  # noqa: E731
    efd, vs = np.zeros(n), np.zeros(n)
    drive(P, x, np.zeros_like(x), h, full(vt), full(w), full(te), full(xadifd), vref_step, t_step, efd, vs)
    return np.arange(n) * h, efd, vs


def step_response(num, den, t):
    """The unit-step response of num(s)/den(s) (coefficients, highest power first) at t."""
    _, y, _ = signal.lsim((num, den), np.ones_like(t), t)
    return y


P2 = np.polynomial.polynomial  # coefficients lowest power first; reversed for scipy


def _tf(num_low, den_low):
    return list(np.trim_zeros(num_low[::-1], "f")), list(np.trim_zeros(den_low[::-1], "f"))


IEEET2 = dict(tr_s=0.0, ka=40.0, ta_s=0.05, vr_max_pu=8.0, vr_min_pu=-8.0, ke=1.0, te_s=0.5, kf=0.06, tf1_s=1.0,
              tf2_s=0.3)


@pytest.mark.parametrize("tf2", [0.3, 0.0])
def test_ieeet2_vref_step_against_transfer_function(tf2):
    """dEfd/dV_ref = G / ((1 + G H)(K_E + s T_E)), G = K_A/(1 + s T_A),
    H = s K_F/((1 + s T_F1)(1 + s T_F2)): the rate feedback on V_R."""
    p = {**IEEET2, "tf2_s": tf2}
    P, x = packed(Ieeet2Params(**p), efd0=1.8)
    h, dv = 2e-5, 0.01
    t, efd, _ = run(P, x, 3.0, h, vref_step=dv, t_step=1)
    a1, f1, f2, e = [1, p["ta_s"]], [1, p["tf1_s"]], [1, tf2], [p["ke"], p["te_s"]]
    num = p["ka"] * P2.polymul(f1, f2)
    den = P2.polymul(P2.polyadd(P2.polymul(a1, P2.polymul(f1, f2)), [0, p["ka"] * p["kf"]]), e)
    want = 1.8 + dv * step_response(*_tf(num, den), t[1:] - t[1])
    assert efd[0] == pytest.approx(1.8, abs=1e-12)
    assert np.max(np.abs(efd[1:] - want)) < 1e-4 * np.max(np.abs(want - 1.8))  # measured 3e-6, 1.6e-5


def test_ieeet2_regulator_limit():
    """A large V_ref step drives V_R onto V_Rmax and holds it there (non-windup); Efd
    rises toward V_Rmax / K_E with T_E."""
    P, x = packed(Ieeet2Params(**{**IEEET2, "vr_max_pu": 2.5, "kf": 0.0}), efd0=1.8)
    _, efd, _ = run(P, x, 1.0, 1e-4, vref_step=0.5, t_step=1)
    assert x[0, L.VR] == 2.5
    assert 1.8 + 0.7 * (1 - np.exp(-0.9 / 0.5)) < efd[-1] < 2.5


SCRX = dict(ta_tb=0.1, tb_s=2.0, k=100.0, te_s=0.05, e_min_pu=-5.0, e_max_pu=5.0)


@pytest.mark.parametrize("bus_fed, vt", [(False, 1.0), (True, 0.92)])
def test_scrx_vref_step_against_transfer_function(bus_fed, vt):
    """dEfd/dV_ref = k_s K (1 + s T_A)/((1 + s T_B)(1 + s T_E)), T_A = (T_A/T_B) T_B,
    k_s = V_t bus fed, 1 solid fed; the equilibrium E0 = Efd0 / k_s."""
    P, x = packed(ScrxParams(**SCRX, bus_fed=bus_fed), efd0=2.0, vt0=vt)
    assert x[0, L.VR] == pytest.approx(2.0 / (vt if bus_fed else 1.0), rel=1e-14)
    h, dv = 1e-5, 0.001
    t, efd, _ = run(P, x, 1.0, h, vref_step=dv, t_step=1, vt=vt)
    ks = vt if bus_fed else 1.0
    num = ks * SCRX["k"] * np.array([1.0, SCRX["ta_tb"] * SCRX["tb_s"]])
    den = P2.polymul([1, SCRX["tb_s"]], [1, SCRX["te_s"]])
    want = 2.0 + dv * step_response(*_tf(num, den), t[1:] - t[1])
    assert efd[0] == pytest.approx(2.0, abs=1e-12)
    assert np.max(np.abs(efd[1:] - want)) < 1e-4 * np.max(np.abs(want - 2.0))  # measured 6.6e-6


def test_scrx_limit_times_terminal_voltage():
    """A large step holds E at E_max (non-windup): Efd = E_max V_t bus fed (at two
    terminal voltages), E_max solid fed."""
    for bus_fed, vt in ((True, 0.9), (True, 0.7), (False, 0.7)):
        P, x = packed(ScrxParams(**{**SCRX, "e_max_pu": 3.0}, bus_fed=bus_fed), efd0=2.0, vt0=0.9)
        _, efd, _ = run(P, x, 0.5, 1e-4, vref_step=0.2, t_step=1, vt=vt)
        assert x[0, L.VR] == 3.0
        assert efd[-1] == pytest.approx(3.0 * (vt if bus_fed else 1.0), rel=1e-12)


def test_scrx_negative_field_current():
    """r_c/r_fd > 0: with X_ad I_fd < 0 the bridge blocks, Efd = -(r_c/r_fd) X_ad I_fd;
    r_c/r_fd = 0 (negative current capability): Efd the bridge's output."""
    P, x = packed(ScrxParams(**SCRX, rc_rfd=10.0), efd0=2.0)
    _, efd, _ = run(P, x, 1e-3, 1e-4, xadifd=-0.05)
    assert efd == pytest.approx(0.5, rel=1e-12)
    _, efd, _ = run(P, x, 1e-3, 1e-4, xadifd=0.3)
    assert efd == pytest.approx(2.0, rel=1e-9)
    P, x = packed(ScrxParams(**SCRX, rc_rfd=0.0), efd0=2.0)
    _, efd, _ = run(P, x, 1e-3, 1e-4, xadifd=-0.05)
    assert efd == pytest.approx(2.0, rel=1e-9)


STAB2A = dict(k2=1.2, t2_s=1.0, k3=2.0, t3_s=0.5, k4=0.5, k5=1.5, t5_s=0.05, h_lim_pu=1.0)


def test_stab2a_power_step_against_transfer_function():
    """V_S/dP = -K2^3 (s T2)^3/(1 + s T2)^3 (K3/(1 + s T3) + K4) K5^2/(1 + s T5)^2,
    P on the machine base (k_base = S_base/MBASE)."""
    k_base = 100 / 250
    pss = Stab2aParams(**STAB2A)
    P, x = packed(ScrxParams(**SCRX), pss=pss, te0=0.8, k_base=k_base)
    h, dte = 1e-5, 0.05
    t, _, vs = run(P, x, 4.0, h, te=0.8 + dte)
    k2, t2, k3, t3, k4, k5, t5 = (STAB2A[k] for k in ("k2", "t2_s", "k3", "t3_s", "k4", "k5", "t5_s"))
    wash = P2.polypow([1, t2], 3)  # polynomials lowest power first
    num = P2.polymul([0, 0, 0, -(k2 ** 3) * t2 ** 3], P2.polyadd([k3], P2.polymul([k4], [1, t3]))) * k5 ** 2
    den = P2.polymul(P2.polymul(wash, [1, t3]), P2.polypow([1, t5], 2))
    want = dte * k_base * step_response(*_tf(num, den), t)
    assert np.max(np.abs(vs - want)) < 1e-4 * np.max(np.abs(want))  # measured 2.5e-5


def test_stab2a_flat_and_limited():
    """At the steady input: zero output, zero derivatives; a large step holds the output at -H_LIM."""
    pss = Stab2aParams(**{**STAB2A, "h_lim_pu": 0.02})
    P, x = packed(ScrxParams(**SCRX), pss=pss, te0=0.8)
    _, _, vs = run(P, x, 0.5, 1e-4, te=0.8)
    assert np.max(np.abs(vs)) == 0.0
    _, _, vs = run(P, x, 0.5, 1e-4, te=1.3)
    assert np.min(vs) == -0.02 and np.max(vs) <= 0.02


def test_from_dyr():
    """The DYR CONs in PSS/E's order."""
    from zigrid_cli.machines.exciters import ieeet2, scrx
    from zigrid_cli.machines.stabilizers import stab2a

    e = scrx.from_dyr("SCRX", [0.1, 10, 200, 0.05, 0, 4, 1, 10], None)
    assert ScrxParams(**e) == ScrxParams(ta_tb=0.1, tb_s=10, k=200, te_s=0.05, e_min_pu=0, e_max_pu=4, bus_fed=False,
                                         rc_rfd=10)
    e = ieeet2.from_dyr("IEEET2", [0.02, 50, 0.05, 5, -5, 1, 0.5, 0.04, 1, 0.2, 3.0, 0.1, 4.0, 0.3], None)
    b = Ieeet2Params(**e)
    assert (b.ka, b.tf1_s, b.tf2_s, b.vr_min_pu) == (50, 1, 0.2, -5)
    assert b.se(3.0) == pytest.approx(0.1) and b.se(4.0) == pytest.approx(0.3)
    s = Stab2aParams(**stab2a.from_dyr("STAB2A", [1, 4.4, 10, 1.8, 1, 1.41, 0.01, 0.05], None))
    assert (s.k2, s.t2_s, s.k3, s.t3_s, s.k4, s.k5, s.t5_s, s.h_lim_pu) == (1, 4.4, 10, 1.8, 1, 1.41, 0.01, 0.05)


# ---------------------------------------------------------------- 2. flat start

#: PSS/E records written in place of kundur.dyr's EXDC2 (CONs in PSS/E's order)
FLAT = {
    "ieeet2": [("IEEET2", [0.02, 40, 0.05, 8, -8, 1, 0.5, 0.06, 1.0, 0.3, 0, 0, 0, 0])],
    "ieeet2_sat": [("IEEET2", [0.02, 40, 0.05, 8, -8, 1, 0.5, 0.06, 1.0, 0.0, 2.5, 0.05, 3.5, 0.2])],
    "scrx": [("SCRX", [0.1, 10, 200, 0.05, 0, 5, 0, 10])],
    "scrx_stab2a": [("SCRX", [0.1, 10, 200, 0.05, 0, 5, 1, 0]), ("STAB2A", [1, 4.4, 10, 1.8, 1, 1.41, 0.01, 0.05])],
}


def _records(text):
    for rec in text.split("/"):
        m = re.match(r"\s*(\d+)\s*,?\s*'([^']*)'\s*,?\s*(\S+)(.*)", rec, re.S)
        if m:
            yield int(m[1]), m[2].strip(), m[3].strip("'"), [float(v) for v in m[4].replace(",", " ").split()]


def kundur_dyr(case: str) -> str:
    out = []
    for bus, model, ident, v in _records((GRIDS / "kundur.dyr").read_text()):
        if model == "EXDC2":
            for rec, cons in FLAT[case]:
                if rec == "STAB2A" and bus != 1:
                    continue
                out.append(f"{bus} '{rec}' {ident} " + " ".join(f"{c:.10g}" for c in cons) + " /")
            continue
        out.append(f"{bus} '{model}' {ident} " + " ".join(f"{c:.10g}" for c in v) + " /")
    return "\n".join(out) + "\n"


@pytest.mark.parametrize("case", FLAT)
def test_flat_start(case, tmp_path):
    dyr = tmp_path / f"kundur_{case}.dyr"
    dyr.write_text(kundur_dyr(case))
    pg = raw_grid(GRIDS / "kundur.raw", "kundur")
    params = dyr_params(pg, dyr)
    assert {p.sg.exciter.model for p in params.values()} == {FLAT[case][0][0].lower()}
    assert (params["G1"].sg.stabilizer is not None) == (case == "scrx_stab2a")
    r = run_study(pg.grid, params, {}, [], t_end=1.0, dt=50e-6, output_dt=1e-3)
    f, _ = coi(r.sim, pg.grid)
    assert np.max(np.abs(f - 60.0)) < 1e-9
    assert np.max(np.abs(r.sim.un.F)) < 1e-8


# ---------------------------------------------------------------- 3. IEEEVC against ANDES


@pytest.fixture(scope="module")
def ieeevc_runs():
    """The case as ANDES ships it (its IEEEVC record read natively), and the same case
    with G8's compensator removed ("plain")."""
    cases = REF14 / "andes_cases"
    text = (cases / "ieee14_ieeevc.dyr").read_text()
    rec = re.search(r"\s*(\d+)\s+'IEEEVC'\s+(\S+)\s+(\S+)\s+(\S+)\s*/", text)
    pg = raw_grid(cases / "ieee14_ieeevc.raw", "ieee14_ieeevc")
    params = dyr_params(pg, cases / "ieee14_ieeevc.dyr")
    for p in params.values():
        p.sg.machine.stator_speed_voltage = False  # ANDES GENROU's stator
    assert f"G{rec[1]}" == SUMMARY["compensated"]
    vc = params["G8"].sg.compensator
    assert isinstance(vc, IeeevcParams) and [u for u, p in params.items() if p.sg.compensator] == ["G8"]
    # the record's values on the machine base (G8's MBASE is the system base here)
    assert (vc.rc_pu, vc.xc_pu) == (float(rec[3]), float(rec[4])) == (SUMMARY["ieeevc"]["rc"], SUMMARY["ieeevc"]["xc"])
    out = {}
    ev = SUMMARY["event"]
    for case in ("ieeevc", "plain"):
        ps = {u: p.model_copy(deep=True) for u, p in params.items()}
        if case == "plain":
            ps["G8"].sg.compensator = None
        r = run_study(pg.grid, ps, {}, [UnitTripEvent(ev["t_s"], ev["trip"])],
                      t_end=SUMMARY["integration"]["tf_s"], dt=50e-6, output_dt=1e-3)
        f, _ = coi(r.sim, pg.grid)
        t = r.sim.t()
        k = int(np.argmin(f))
        out[case] = dict(t=t, f=f, nadir=f[k], t_nadir=t[k], efd=r.sim.unit_alg("G8", L.VF).copy(),
                         vt=r.sim.unit_alg("G8", L.VT).copy(), x0=r.sim.un.X[0].copy())
    return out


def _andes(case):
    return np.loadtxt(REF14 / SUMMARY["cases"][case]["csv"], delimiter=",", skiprows=1)


@pytest.mark.parametrize("case", ["ieeevc", "plain"])
def test_ieeevc_nadir_against_andes(ieeevc_runs, case):
    r, a = ieeevc_runs[case], SUMMARY["cases"][case]
    assert abs(r["nadir"] - a["coi_nadir_hz"]) < 0.05
    assert abs(r["t_nadir"] - a["t_nadir_s"]) < 0.05 * a["t_nadir_s"]


@pytest.mark.parametrize("case", ["ieeevc", "plain"])
def test_ieeevc_field_and_terminal_voltage_against_andes(ieeevc_runs, case):
    r, a, d = ieeevc_runs[case], SUMMARY["cases"][case], _andes(case)
    assert r["efd"][0] == pytest.approx(a["G8_efd0_pu"], abs=5e-5)
    err = np.max(np.abs(np.interp(d[:, 0], r["t"], r["efd"]) - d[:, 4]))
    assert err < 0.15 * a["G8_efd_peak_dev_pu"], (err, a["G8_efd_peak_dev_pu"])
    assert np.max(np.abs(np.interp(d[:, 0], r["t"], r["vt"]) - d[:, 2])) < 0.002


def test_ieeevc_is_what_matches(ieeevc_runs):
    """zigrid's compensated G8 is nearer ANDES's compensated run than its plain one,
    and the compensator's effect on G8's field voltage is several times the error."""
    r = ieeevc_runs["ieeevc"]
    d_vc, d_plain = _andes("ieeevc"), _andes("plain")
    z = np.interp(d_vc[:, 0], r["t"], r["efd"])
    err = np.max(np.abs(z - d_vc[:, 4]))
    effect = np.max(np.abs(d_vc[:, 4] - d_plain[:, 4]))
    assert err < np.max(np.abs(z - d_plain[:, 4])) and effect > 2 * err, (err, effect)
