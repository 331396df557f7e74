"""Write docs/vsg-tuning.md: the eigenvalues behind the dynamic VSG's defaults.

The single-inverter system of zigrid_cli.analysis.vsg_smib (a 100 MW unit, its
filter and transformer, a line to a stiff bus; the line 1x and 4x the 9-bus
line 4-5 impedance for a strong and a weak grid), linearised at:

- inside the limits with a fixed α (α_min = 0.005 by default, 0 the isochronous
  option): the electromechanical mode set by 2H = τ_ω/α and D = 1/α;
- on the upper limit, the grid 0.1 / 0.3 Hz low (a deficit: the paper's case),
  with 60 MW more load at the HV bus: the γ loop that holds P at P_max.

    python scripts/vsg_tuning.py        # or: make tuning
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from zigrid_cli.analysis.vsg_smib import SmibVsg
from zigrid_cli.inverters.controls.dynamic_vsg import DynamicVsgParams

OUT = Path(__file__).resolve().parents[1] / "docs" / "vsg-tuning.md"


def zeta(ev):
    """(ζ, eigenvalue) of the least-damped mode, zero eigenvalues left out."""
    ev = ev[np.abs(ev) > 1e-6]
    z = -ev.real / np.abs(ev)
    k = int(np.argmin(z))
    return float(z[k]), complex(ev[k])


def slowest(ev):
    """The eigenvalue nearest zero (a zero one included), and how many are zero."""
    k = int(np.argmin(np.abs(ev)))
    return complex(ev[k]), int(np.sum(np.abs(ev) < 1e-6))


def fmt_ev(e: complex) -> str:
    return f"{e.real:.2f}" if abs(e.imag) < 1e-9 else f"{e.real:.2f} ± j{abs(e.imag):.2f}"


def ninebus_limit_event(alpha_min: float | None = None):
    """3-IBR 9-bus, +90 MW: unit 3's peak power, final power and α peak (the figures of
    items 5 and 7), with the default α_min or the one given."""
    from zigrid_cli.grid import load_grid
    from zigrid_cli.grid.units import load_unit_params
    from zigrid_cli.inverters import layout as L
    from zigrid_cli.events import LoadStepEvent
    from zigrid_cli.solver.study import run_study

    g = load_grid("ieee9")
    ev = [LoadStepEvent(1.0, b, 0.3, 0.0001, f"ls{b}") for b in (5, 6, 8)]
    params = load_unit_params(g)
    if alpha_min is not None:
        for n in ("G1", "G2", "G3"):
            params[n].ibr.control = DynamicVsgParams(alpha_min=alpha_min)
    r = run_study(g, params, {"G1": "ibr", "G2": "ibr", "G3": "ibr"}, ev, t_end=10.0, dt=50e-6, output_dt=5e-3)
    p = r.sim.inverter_alg("G3", L.P)
    return float(p.max()), float(p[-1]) * 100.0, float(r.sim.inverter_alg("G3", L.ALPHA).max())


def filter_mode_against_cp(c_ps=(0.0, 0.1, 0.2, 0.25, 0.3, 0.5), dts=(50e-6, 20e-6)):
    """The 3-IBR 9-bus's least damped mode above 1 kHz, linearised from the EMT model
    itself (``zigrid modes``, analysis/modes.py) for each voltage-PI gain c_P and
    step: rows of (c_P, dt, its frequency in the phases Hz, σ of its positive- and
    negative-sequence members 1/s, [(state, share)] of its three largest
    participants, the control states' total share)."""
    import copy

    from zigrid_cli.analysis.modes import analyse
    from zigrid_cli.grid import load_grid
    from zigrid_cli.grid.units import load_unit_params
    from zigrid_cli.solver.study import prepare_study

    g = load_grid("ieee9")
    base = load_unit_params(g)
    kinds = {n: "ibr" for n in ("G1", "G2", "G3")}
    rows = []
    for dt in dts:
        for c_p in c_ps:
            params = copy.deepcopy(base)
            for n in kinds:
                params[n].ibr.c_p = c_p
            _, _, sim = prepare_study(g, params, kinds, [], t_end=1.0, dt=dt, record_every=10**9)
            ms = analyse(sim, fmax=3000.0)
            # G3's resonance in the phases shows as a pair in the dq frame: its positive-
            # sequence member at f - f_n, its negative-sequence member at f + f_n
            hi = sorted((k for k in range(len(ms)) if ms.kind(k) == "oscillatory" and ms.freq_hz[k] > 1000),
                        key=lambda k: ms.damping_ratio[k])[:2]
            pos, neg = sorted(hi, key=lambda k: ms.freq_hz[k])
            info = ms.mono.info
            control = float(ms.participation[pos][info.family == "inverter"].sum())
            rows.append((c_p, dt, float(ms.freq_hz[pos] + ms.freq_hz[neg]) / 2, float(ms.sigma[pos]),
                         float(ms.sigma[neg]), ms.participation_by(pos, "state")[:3], control))
    return rows


def main() -> None:
    d = DynamicVsgParams()
    lines = []
    for scale, grid in ((1.0, "strong (line 0.01 + j0.085)"), (4.0, "weak (4x)")):
        base = SmibVsg(sr=1.0, z_f=0.005 + 0.10j, b_f=0.05, z_tr=0.0625j, z_line=(0.01 + 0.085j) * scale, b_line=0.176,
                       z_inf=1e-3j, tau_omega=d.tau_omega, alpha_min=d.alpha_min, alpha_max=d.alpha_max, c_alpha=d.c_alpha,
                       c_theta=d.c_theta, c_omega=d.c_omega, tau_gamma=d.tau_gamma)
        s0, x0 = base.equilibrium_inside(0.9, 1.02)
        ev = s0.with_(alpha_min=0.0).eigenvalues(x0)
        z, e = zeta(ev)
        e0, n0 = slowest(ev)
        lines.append(f"| {grid} | inside, α = α_min = 0 (the isochronous option) | 0.9000 | {fmt_ev(e)} | {z:.3f} | "
                     f"{fmt_ev(e0)} ({n0} zero: the free angle) |")
        for a in (0.005, 0.01, 0.02):
            ev = s0.with_(alpha_min=a, alpha_max=max(a, d.alpha_max)).eigenvalues(x0)
            z, e = zeta(ev)
            tag = " (the default α_min)" if a == d.alpha_min else ""
            lines.append(f"| {grid} | inside, α = {a}{tag} (H = {d.tau_omega / (2 * a):.0f} s, D = {1 / a:.0f} pu) | 0.9000 | "
                         f"{fmt_ev(e)} | {z:.3f} | {fmt_ev(slowest(ev)[0])} |")
        for wg in (-0.1 / 60, -0.3 / 60):
            s = s0.with_(y_load=0.6, w_inf=wg)
            sol = solve_ivp(lambda t, x: s.rhs_frame(x), (0, 4), x0, method="LSODA", max_step=0.005, rtol=1e-8, atol=1e-10)
            xe = s.equilibrium(sol.y[:, -1])
            ev = s.eigenvalues(xe)
            z, e = zeta(ev)
            stable = "" if np.all(ev.real < -1e-9) else " UNSTABLE"
            lines.append(f"| {grid} | on P_max, grid {wg * 60:+.1f} Hz | {xe[0]:.4f} (γ {xe[6]:.4f}, α {s.alpha(xe[6]):.4f}) | "
                         f"{fmt_ev(e)} | {z:.3f} | {fmt_ev(slowest(ev)[0])}{stable} |")
    p_peak, p_end_mw, a_peak = ninebus_limit_event()
    p_peak0, p_end0_mw, _ = ninebus_limit_event(0.0)
    cp_rows = filter_mode_against_cp()
    at50 = {r[0]: r for r in cp_rows if r[1] == 50e-6}
    at20 = {r[0]: r for r in cp_rows if r[1] == 20e-6}
    slope = (at50[0.5][3] - at50[0.0][3]) / 0.5
    cross = -at50[0.0][3] / slope
    parts = ", ".join(f"{n} {p:.0%}" for n, p in at50[0.5][5])
    cp_table = "\n".join(
        f"   | {c_p:g} | {dt * 1e6:g} | {f:.1f} | {sp:+.2f} | {sn:+.2f} | {', '.join(f'{n} {p:.0%}' for n, p in pp)} |"
        f" {ctl:.2%} |" for c_p, dt, f, sp, sn, pp, ctl in cp_rows)
    OUT.parent.mkdir(exist_ok=True)
    OUT.write_text(f"""# Dynamic VSG: how the defaults were chosen

Generated by `scripts/vsg_tuning.py`; do not edit by hand.

Defaults: τ_ω = {d.tau_omega} s, α ∈ [{d.alpha_min}, {d.alpha_max}], c_α = {d.c_alpha}, c_θ = {d.c_theta} rad/pu,
c_ω = {d.c_omega} pu/pu, τ_γ = {d.tau_gamma} s; voltage PI c_P = 0.2, c_I = 20 /s; measurement filter 5 ms.

1. **τ_ω and the α range** are fixed by the inertia and damping the issue asks
   for while a limit is active: H = τ_ω/(2α) from 100 to 25 s and D = 1/α from
   200 to 50 pu give τ_ω = 2H/D = 1 s and α from 0.005 to 0.02.
2. **The electromechanical mode inside the limits** (α_min > 0, the default
   0.005 being the paper's Table II: H = 100 s, D = 200 pu) has
   σ ≈ −1/(2τ_ω) and ζ ≈ 1/(2√(τ_ω α K ω_b)): 0.07–0.25 below. The c's cannot
   change it (γ = 0 there); this is the price of α_min > 0.
3. **On a limit**, linearising the paper's equations gives a loop in which c_ω
   acts as an integral gain on the excess power (θ drifts at ω_b c_ω γ) and c_θ
   as a proportional one that lowers the effective synchronising coefficient
   K/(1 + K c_θ). c_θ = 3 makes that loop well damped (ζ ≥ 0.5) from a strong to
   a weak grid; τ_γ = 0.1 s filters the measured power. Its slowest eigenvalue,
   a real one near −1.4 /s (τ ≈ 0.7 s), sets how fast the output settles on the
   limit. Inside the limits with α_min = 0 the angle is free (a zero eigenvalue:
   the paper's det A ≠ 0 does not hold there).
4. **The settling point on a limit** in a grid that runs at ω_g off 60 Hz (a
   deficit or surplus) follows from the stationary-point equations:
   γ (c_ω + c_α |P_ref − P_lim − γ|) = |ω_g|, so the excess over P_max is about
   |ω_g| / (c_ω + c_α (P_max − P_ref)): it depends on the unit's headroom. For a
   unit dispatched 0.1 pu below its limit, c_ω = 0.3 keeps it within 1 % of the
   rating for deviations up to about 0.25 Hz (table: 0.3 Hz gives 1.2 %); for a
   unit at its limit, up to 0.18 Hz. The output settles at P_lim + γ, slightly
   beyond the limit (also at P_min), not exactly on it.
5. **c_α = 1** makes α = |γ|: α reaches α_max at a 2 % excess. In the 9-bus
   limit event below it peaks at {a_peak:.4f} ({100 * a_peak / d.alpha_max:.0f} % of α_max): the inertia
   and damping do not sweep the whole range there.
6. **c_P = 0.2**: with c_P = 0.5 a 1.4 kHz oscillation grows in the 3-IBR 9-bus
   EMT system, with Δt = 50 and 20 µs alike; with c_P ≤ 0.2 it does not
   (`tests/inverters/test_voltage_pi.py`). `zigrid modes` finds it
   ([small-signal.md](small-signal.md); the table below). It is the LC
   resonance of G3's filter: the capacitor against the bridge reactor and the
   step-up transformer, at {at50[0.5][2]:.0f} Hz in the phases (in the dq frame a pair:
   its positive-sequence member {at50[0.5][2] - 60:.0f} Hz, its negative-sequence one
   {at50[0.5][2] + 60:.0f} Hz). At c_P = 0.5 its participants are {parts} (`G3 cf`:
   the filter capacitor, `G3`: the bridge branch); the
   control's states take {at50[0.5][6]:.2%} of it. The decay rate of its
   positive-sequence member is linear in c_P: from {at50[0.0][3]:+.2f} /s at c_P = 0
   (the resistances' damping) by {slope:+.2f} /s per unit of c_P, so it crosses zero
   at c_P = {cross:.2f}. That is a small feedback on a lightly damped resonance.
   The PI's proportional path feeds the measured terminal voltage, through the
   5 ms lag (at 1.4 kHz a gain of 0.02 and a lag of 90°), back to the bridge EMF's
   magnitude. The sign and the linear growth are consistent with a voltage fed
   back in quadrature acting on the resonance as a negative series resistance,
   proportional to c_P; the resistances' damping is small enough for a small gain
   to cancel it. The frequency hardly moves with c_P. It moves with the step,
   {at50[0.5][2]:.0f} Hz at 50 µs and {at20[0.5][2]:.0f} Hz at 20 µs: the trapezoidal rule's
   warping of one analog resonance near 1455 Hz. The phasor model below cannot have
   this mode, nor can any phasor tool. c_P = 0.2 keeps a margin of
   {-at50[0.2][3]:.2f} /s.

   | c_P | Δt (µs) | f in the phases (Hz) | σ, positive sequence (1/s) | σ, negative sequence (1/s) | largest participants | control states |
   |---|---|---|---|---|---|---|
{cp_table}

7. **Why α_min > 0 by default.** With α_min = 0 (isochronous units), on a bus
   that stays at 60 Hz there is no attracting point on P_max: the equilibria are
   every P ≤ P_max with γ = 0, and the unit stops wherever its angle drift ends —
   below P_max, sometimes below P_ref (9-bus, 3 IBR, +90 MW, computed here: unit 3
   peaks at {100 * p_peak0:.1f} % and ends at {p_end0_mw:.1f} MW, its P_ref being 85 MW). With the
   default α_min = {d.alpha_min:g} the units share the deficit by droop and the grid
   settles below 60 Hz, where the paper's convergence proof holds (ω_S < 0): unit 3
   peaks at {100 * p_peak:.1f} % and ends at {p_end_mw:.1f} MW, on its limit
   (`tests/inverters/test_power_limits.py`, `test_dynamic_inertia.py`).

| grid | operating point | P (pu of rating) | least-damped eigenvalue (1/s) | ζ | slowest eigenvalue (1/s) |
|---|---|---|---|---|---|
""" + "\n".join(lines) + "\n")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
