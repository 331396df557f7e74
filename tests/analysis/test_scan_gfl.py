"""The dq admittance of a grid-following unit (controls/grid_following.py with
inner/current.py, averaged bridge) from the impedance scan's linear model
(analysis/scan.py, ``linear_scan``) against a closed form derived from the unit's
documented equations, not from zigrid's code or its results.

Units: G1 (the slack's bus, frame angle 0) and G2 (bus 2, frame angle about 9 deg)
of paper/2gfl1sg-loadstep, the 9-bus with two grid-following units (one linear
model, two scans). Step h = 50 µs, rated ω_b = 2π 60. Everything sampled at the
solves' instants t_k; a dq quantity's phasor is that of e^{jΩ t_k}, z = e^{jΩh}
(Ω the dq-frame frequency). The admittance does not depend on the rest of the grid
(it is the unit's own current per its own terminal voltage): only the operating
point (the power flow's V and P + jQ at the unit's bus) comes from the grid.

**Complex-vector notation.** x = x_d + j x_q. A rotation-invariant (balanced)
linear block acts on x as a scalar G(Ω) at +Ω and G(−Ω) at −Ω; on the real pair
(d, q) of phasors at Ω it is the matrix [[(G⁺ + G⁻*)/2, j(G⁺ − G⁻*)/2],
[−j(G⁺ − G⁻*)/2, (G⁺ + G⁻*)/2]] (G^± = G(±Ω); with G⁻* = Z(Ω − ω_n) this is
test_scan.py's formula). A complex constant c is [[Re c, −Im c], [Im c, Re c]].
The PLL and the measured-voltage path are not rotation-invariant: the model is
written on real d and q components, in the frame G turned by θ₀ = ∠V from the
scan's (V = V₀ real there), and the result turned back: Y = R(θ₀) Y_G R(θ₀)ᵀ.

**Network side** (system base: r = R_f/s_r, L = X_f/(s_r ω_b), C = B_f s_r/ω_b,
s_r = S_r / 100 MVA; unit.py). The bridge branch, bus → ground, with the bridge EMF
e written at each step's end (the averaged bridge's endpoint EMFs: the trapezoidal
rule averages e_k and e_{k+1}), in the stationary frame:
i_{k+1} = a i_k + g (e_{k+1} − v_{k+1} + e_k − v_k), g = 1/(r + 2L/h),
a = g (2L/h − r) (network/companion.py), i the bridge current into the bus. Turned
into the dq frame (× e^{−jω_n t_{k+1}}, w = e^{−jω_n h}):

    δi = Y_L (δe − δv),      Y_L(Ω) = g (z + w) / (z − a w)

(= 1 / (r + j(2L/h) tan((ω_n + Ω) h/2)), the rule's warped reactance). The filter
capacitor: Y_C(Ω) = j (2C/h) tan((ω_n + Ω) h/2).

**Control side** (inner/current.py, grid_following.py, inverters/kernel.py; per
unit on the rating, in the control's frame at θ_k, the PLL's angle):

- measured at t_k, after the step's solve, in the frame the step's prediction set:
  v_m = e^{−jθ̂_k} v_k, i_m = e^{−jθ̂_k} i_k / s_r; linearised:
  δv_m = δv − j V₀ δθ̂,  δi_m = δi / s_r − j i₀ δθ̂;
- bridge EMF for t_{k+1} (a one-step delay), from the measurements of t_k:
  e_m,k+1 = v_m,k + j x_f i_m,k + k_pi (î*_{k+1} − i_m,k) + ζ̂_{k+1},
  applied as e = e^{jθ̂_{k+1}} e_m: δe = δe_m + j E₀ δθ̂ (E₀ = V₀ + (R_f + jX_f) i₀);
- every state x with dx/dt = f(x, m) advanced by the kernel's predictor-corrector
  (numerics/integrate.py, equal steps): x̂_{k+1} = x_k + h (3/2 F_k − 1/2 F_{k−1}),
  F_k = f(x_k, m_k); x_{k+1} = x_k + h/2 (F_k + f(x̂_{k+1}, m_{k+1})); the hat (the
  prediction) is what the bridge EMF of the step and the frame use;
- current PI: dζ/dt = k_ii (i* − i_m);
- PLL: dθ/dt = ω_b (k_p v_q,m + ω_i), dω_i/dt = k_i v_q,m, v_q,m = δv_q − V₀ δθ̂,
  k_p = 2ζ_pll ω_pll/ω_b, k_i = ω_pll²/ω_b;
- the current order: i* = (P_ord − j Q_ord) / V_f with τ_m dV_f/dt = |v| − V_f,
  δ|v| = δv_d (frame G): δi* = −(i₀/V₀) δV_f. P_ord and Q_ord are lags toward
  commands that a small signal does not move (the frequency-watt droop sits in its
  deadband, Q is constant_q): δP_ord = δQ_ord = 0.

Each relation is one linear equation between phasors (x_{k+1} ↔ z x); they are
solved at each Ω for δv along d and along q. The unit draws −δi + Y_C δv: its
admittance on the system base. Operating point: V₀, θ₀ from the power flow; i₀
the bridge current, the unit's injection plus the filter capacitor's current
(j B_f s_r V), in the frame G, on the rating. Left out, as not acting on a small
balanced signal: the current limit (|i| about 0.5 and 0.65 pu, far below 1.2), the
zero sequence, the P/Q measurement filters (the law does not read them), the
voltage PI (the law has none), the DC side (ideal).

**The current loop alone.** Holding δθ = 0 and δi* = 0 gives the textbook closed
form, the bridge inductor with the decoupled PI loop behind a one-step delay:

    e = z⁻¹ (v + (j x_f − K(z)) i/s_r),  K(z) = k_pi + h k_ii ((z+1)/(2(z−1)) + 3/2 − 1/(2z))
    Y_unit = −Y_L (z⁻¹ − 1) / (1 − Y_L z⁻¹ (j x_f − K(z))/s_r) + Y_C

The PLL adds terms of order ω_b k_p / Ω (k_p ω_b = 89 /s with the defaults' 10 Hz,
ζ 0.707) and the order's division by V_f terms of order 1/(Ω τ_m) (τ_m = 5 ms), both
times the operating current i₀: they decay only as 1/Ω, well above the PLL's and the
lags' bandwidths. Measured against the scan (the largest entry's difference over the
matrix's largest entry, G1 / G2), the current loop alone is off by 30 / 41 % at
200 Hz, 13 / 18 % at 300, 4.5 / 6.1 % at 500, 1.6 / 2.1 % at 800, 0.6 / 0.8 % at
1.2 kHz, 0.15 / 0.20 % at 2 kHz; the full model agrees within 3.4e-5 (and 0.004
deg) at every one of them: it is the discrete model itself, up to the scan's finite
differences. For scale, the same current loop in continuous time (1/(r + jωL), jωC,
a PI k_pi + k_ii/s and the delay e^{−sh}) is off by 3.4 % at 2 kHz, mostly the
capacitor's and the inductor's warping; with the customary 1.5-step delay
e^{−1.5sh}, by 12 to 16 % from 500 Hz to 2 kHz.

Asserted: the full model within 1e-3 of the matrix's largest entry and 0.1 deg on
the entries above 20 % of it, at 200 Hz to 2 kHz (tighter than the 5 % and 5 deg
the comparison was asked for: the derivation is exact, and 5 % would pass an
unwarped capacitor at 2 kHz); the current loop alone within 5 % and 5 deg from
800 Hz up; and at 200 Hz it is off by more than 10 % (the scan resolves the PLL and
the order's V_f, which the full model's agreement there is about).
"""

from __future__ import annotations

import cmath
import math

import numpy as np
import pytest

from zigrid_cli import configs
from zigrid_cli.analysis.floquet import monodromy
from zigrid_cli.analysis.scan import linear_scan
from zigrid_cli.schema.load import load_scenario
from zigrid_cli.solver.study import prepare_study

SCENARIO = "paper/2gfl1sg-loadstep"
H = 50e-6
F_HZ = np.array([200.0, 300.0, 500.0, 800.0, 1200.0, 2000.0])
#: from here up the current loop alone (PLL and the order's V_f held) is within the tolerance
F_LOOP_ONLY = 800.0
#: the current loop alone (an approximation) and the full model (exact but for the
#: scan's finite differences)
TOL, TOL_DEG, BIG = 0.05, 5.0, 0.2
TOL_FULL, TOL_FULL_DEG = 1e-3, 0.1


def _balanced(gp: complex, gn: complex) -> np.ndarray:
    """The dq matrix of a balanced block with G(+Ω) = gp, G(−Ω) = gn."""
    n = np.conj(gn)
    return np.array([[(gp + n) / 2, 1j * (gp - n) / 2], [-1j * (gp - n) / 2, (gp + n) / 2]])


def closed_form(f_hz: np.ndarray, ibr, s_base_mva: float, wb: float, h: float, v: complex, s: complex,
                outer: bool = True) -> np.ndarray:
    """(F, 2, 2): the unit's admittance (drawn, system base, the scan's dq frame) from the
    equations of the module docstring. ``ibr`` the unit's IbrParams, ``v`` its bus voltage
    and ``s`` its injection from the power flow (system pu). ``outer`` False: δθ = 0 and
    δi* = 0, the current loop alone."""
    sr = ibr.p_max_mw / s_base_mva
    fl, cc, ct = ibr.filter, ibr.cascaded, ibr.control
    rf, xf, bf, kpi, kii, tau = fl.r_pu, fl.x_pu, fl.b_pu, cc.kp_i, cc.ki_i, ibr.tau_m_s
    r, lh, c = rf / sr, 2.0 * (xf / sr) / (wb * h), bf * sr / wb
    g = 1.0 / (r + lh)
    a = g * (lh - r)
    wpll = 2 * math.pi * ct.pll_hz
    kp, ki = (2 * ct.pll_zeta * wpll / wb, wpll**2 / wb) if outer else (0.0, 0.0)
    th0, v0 = cmath.phase(v), abs(v)
    i0 = ((s / v).conjugate() + 1j * bf * sr * v) * cmath.exp(-1j * th0) / sr  # bridge current, frame G, rating pu
    e0 = v0 + complex(rf, xf) * i0
    kvf = -i0 / v0 if outer else 0j  # δi* per δV_f
    w = cmath.exp(-1j * wb * h)
    names = ("vf", "vfp", "fv", "th", "thp", "wi", "wip", "vq", "fth", "fw", "imd", "imq", "isd", "isq", "ipd",
             "ipq", "zd", "zq", "zpd", "zpq", "fzd", "fzq", "emd", "emq", "ed", "eq", "id", "iq")
    ix = {n: k for k, n in enumerate(names)}
    rot = np.array([[math.cos(th0), -math.sin(th0)], [math.sin(th0), math.cos(th0)]])
    out = []
    for f in f_hz:
        z = cmath.exp(1j * 2 * math.pi * f * h)
        ab2 = 1.5 - 0.5 / z
        yl = _balanced(g * (z + w) / (z - a * w), g * (1 / z + w) / (1 / z - a * w))
        yc = _balanced(1j * (2 * c / h) * math.tan((wb + 2 * math.pi * f) * h / 2),
                       1j * (2 * c / h) * math.tan((wb - 2 * math.pi * f) * h / 2))
        y = np.zeros((2, 2), complex)
        for col in range(2):
            dv = np.zeros(2)
            dv[col] = 1.0
            rows, rhs = [], []

            def eq(terms: dict, b: complex = 0.0) -> None:
                row = np.zeros(len(names), complex)
                for n, k in terms.items():
                    row[ix[n]] += k
                rows.append(row)
                rhs.append(b)

            # V_f: F = (|v| − V_f)/τ; prediction; trapezoidal correction at the prediction
            eq({"fv": 1, "vf": 1 / tau}, dv[0] / tau)
            eq({"vfp": z, "vf": -1, "fv": -h * ab2})
            eq({"vf": z - 1, "fv": -h / 2, "vfp": z * h / (2 * tau)}, z * h / (2 * tau) * dv[0])
            # PLL: v_q,m = δv_q − V0 θ̂; F_θ = ω_b (k_p v_q + ω_i), F_ω = k_i v_q
            eq({"vq": 1, "thp": v0}, dv[1])
            eq({"fth": 1, "vq": -wb * kp, "wi": -wb})
            eq({"fw": 1, "vq": -ki})
            eq({"thp": z, "th": -1, "fth": -h * ab2})
            eq({"wip": z, "wi": -1, "fw": -h * ab2})
            eq({"th": z - 1, "fth": -h / 2, "vq": -z * h / 2 * wb * kp, "wip": -z * h / 2 * wb})
            eq({"wi": z - 1, "fw": -h / 2, "vq": -z * h / 2 * ki})
            # measured bridge current (rating pu, control frame): δi/s_r − j i0 θ̂
            eq({"imd": 1, "id": -1 / sr, "thp": (1j * i0).real})
            eq({"imq": 1, "iq": -1 / sr, "thp": (1j * i0).imag})
            # the current order at the corrected (i*) and the predicted (î*) states
            eq({"isd": 1, "vf": -kvf.real})
            eq({"isq": 1, "vf": -kvf.imag})
            eq({"ipd": 1, "vfp": -kvf.real})
            eq({"ipq": 1, "vfp": -kvf.imag})
            # current PI's integrator: F = k_ii (i* − i_m); prediction; correction with î*
            for x in "dq":
                eq({"fz" + x: 1, "is" + x: -kii, "im" + x: kii})
                eq({"zp" + x: z, "z" + x: -1, "fz" + x: -h * ab2})
                eq({"z" + x: z - 1, "fz" + x: -h / 2, "ip" + x: -z * h / 2 * kii, "im" + x: z * h / 2 * kii})
            # z e_m = v_m + (j x_f − k_pi) i_m + z k_pi î* + z ζ̂,  v_m = δv − j V0 θ̂
            eq({"emd": z, "imd": kpi, "imq": xf, "ipd": -z * kpi, "zpd": -z}, dv[0])
            eq({"emq": z, "imd": -xf, "imq": kpi, "ipq": -z * kpi, "zpq": -z, "thp": v0}, dv[1])
            # into the fixed frame: δe = δe_m + j E0 θ̂
            eq({"ed": 1, "emd": -1, "thp": -(1j * e0).real})
            eq({"eq": 1, "emq": -1, "thp": -(1j * e0).imag})
            # the bridge branch: δi = Y_L (δe − δv)
            for k, n in enumerate(("id", "iq")):
                eq({n: 1, "ed": -yl[k, 0], "eq": -yl[k, 1]}, -(yl[k] @ dv))
            sol = np.linalg.solve(np.array(rows), np.array(rhs, complex))
            y[:, col] = -np.array([sol[ix["id"]], sol[ix["iq"]]]) + yc @ dv
        out.append(rot @ y @ rot.T)
    return np.array(out)


def loop_only(f_hz: np.ndarray, ibr, s_base_mva: float, wb: float, h: float) -> np.ndarray:
    """The current loop alone in closed form (module docstring): a balanced block."""
    sr = ibr.p_max_mw / s_base_mva
    fl, cc = ibr.filter, ibr.cascaded
    r, lh, c = fl.r_pu / sr, 2.0 * (fl.x_pu / sr) / (wb * h), fl.b_pu * sr / wb
    g = 1.0 / (r + lh)
    a = g * (lh - r)
    w = cmath.exp(-1j * wb * h)

    def y(om: float) -> complex:
        z = cmath.exp(1j * om * h)
        yl = g * (z + w) / (z - a * w)
        k = cc.kp_i + h * cc.ki_i * ((z + 1) / (2 * (z - 1)) + 1.5 - 0.5 / z)
        i = yl * (1 / z - 1) / (1 - yl / z * (1j * fl.x_pu - k) / sr)
        return -i + 1j * (2 * c / h) * math.tan((wb + om) * h / 2)

    return np.array([_balanced(y(2 * math.pi * f), y(-2 * math.pi * f)) for f in f_hz])


@pytest.fixture(scope="module")
def scans():
    rs = load_scenario(configs.scenario_path(SCENARIO))
    pf, _, sim = prepare_study(rs.grid, rs.params, rs.kinds, [], t_end=1.0, dt=H, record_every=10**9,
                               injections=[1, 2])
    mono = monodromy(sim)
    out = {}
    for name, bus in (("G1", 1), ("G2", 2)):
        lin = linear_scan(sim, bus, name, F_HZ, mono=mono)
        out[name] = (lin.y_unit, rs.params[name].ibr, rs.grid.s_base_mva, 2 * math.pi * rs.grid.frequency_hz,
                     pf.bus_v(bus), pf.unit_s[name])
    return out


def _errors(got: np.ndarray, want: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per frequency: the largest entry's difference relative to the largest entry of
    ``want``, and the largest phase difference (deg) on its entries above BIG of it."""
    rel, deg = [], []
    for a, b in zip(got, want):
        scale = np.abs(b).max()
        rel.append(np.abs(a - b).max() / scale)
        big = np.abs(b) > BIG * scale
        deg.append(np.abs(np.degrees(np.angle(a[big] / b[big]))).max())
    return np.array(rel), np.array(deg)


@pytest.mark.parametrize("unit", ["G1", "G2"])
def test_admittance_against_the_closed_form(scans, unit):
    y, ibr, sb, wb, v, s = scans[unit]
    rel, deg = _errors(y, closed_form(F_HZ, ibr, sb, wb, H, v, s))
    assert np.all(rel < TOL_FULL), dict(zip(F_HZ, rel))
    assert np.all(deg < TOL_FULL_DEG), dict(zip(F_HZ, deg))


@pytest.mark.parametrize("unit", ["G1", "G2"])
def test_the_current_loop_alone_holds_above_the_outer_loops(scans, unit):
    y, ibr, sb, wb, v, s = scans[unit]
    rel, deg = _errors(y, loop_only(F_HZ, ibr, sb, wb, H))
    hi = F_HZ >= F_LOOP_ONLY
    assert np.all(rel[hi] < TOL), dict(zip(F_HZ, rel))
    assert np.all(deg[hi] < TOL_DEG), dict(zip(F_HZ, deg))
    # the same as the full model with δθ = 0 and δi* = 0
    assert np.abs(loop_only(F_HZ, ibr, sb, wb, H) - closed_form(F_HZ, ibr, sb, wb, H, v, s, outer=False)).max() < 1e-9
    # below, the PLL and the order's V_f matter, and the scan has them
    assert rel[0] > 2 * TOL, dict(zip(F_HZ, rel))
