"""Newton-Raphson power flow in polar coordinates.

Unknowns: the angle of every non-slack bus and the magnitude of every PQ bus.
Mismatches ``dP_i = P_i^spec - Re(V_i conj(sum_k Y_ik V_k))`` (and ``dQ`` on PQ
buses) are driven below ``tol`` (per unit on the system base) with the full
analytic Jacobian, solved densely (grids here have tens of buses). Loads are
constant power; several units on one PV bus share its reactive power in
proportion to their ratings.

Q limits (``grid.q_limits``, off by default as in ANDES): after each solution, a
PV bus whose units' reactive power lies outside the sum of their limits is held
at that limit (it becomes PQ, its voltage free), every violating bus at once; a
held bus whose voltage has come back to the set-point's side (above it at the
upper limit, below at the lower) is released; then solved again from there, until
no bus changes (at most ``MAX_SWITCH_ROUNDS`` rounds). A held bus's units each
produce their own limit. The slack bus is never held.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from zigrid_cli.errors import SimulationError
from zigrid_cli.grid.model import Grid
from zigrid_cli.powerflow.ybus import build_ybus


@dataclass(frozen=True)
class PowerFlowResult:
    """Solution, per unit on the system base; angles in radians."""

    grid: Grid
    v: np.ndarray  # complex bus voltages, in the order of grid.buses
    unit_s: dict[str, complex]  # P + jQ injected by each unit, pu
    iterations: int
    max_mismatch: float
    mismatch_history: tuple[float, ...] = ()  # largest mismatch before each iteration, pu
    q_held: dict[str, str] = field(default_factory=dict)  # unit -> "max" | "min": held at its Q limit

    def vm(self) -> np.ndarray:
        return np.abs(self.v)

    def va_deg(self) -> np.ndarray:
        return np.degrees(np.angle(self.v))

    def bus_v(self, bus: int) -> complex:
        return complex(self.v[self.grid.bus_index()[bus]])

    def q_outside_limits(self) -> list[dict]:
        """PV buses whose units' Q lies outside the sum of their limits by more than
        1e-6 Mvar, as the power flow compares them: what ``q_limits: true`` would hold
        (empty when it is on). Per bus: its units, their Q and summed limits (None:
        unlimited on that side); the slack's bus is never limited."""
        out = []
        sb = self.grid.s_base_mva
        for bus in sorted({u.bus for u in self.grid.units}):
            here = [u for u in self.grid.units if u.bus == bus]
            if any(u.slack for u in here):
                continue
            q = sum(self.unit_s[u.name].imag for u in here) * sb
            hi = None if any(u.q_max_mvar is None for u in here) else sum(u.q_max_mvar for u in here)
            lo = None if any(u.q_min_mvar is None for u in here) else sum(u.q_min_mvar for u in here)
            if (hi is not None and q > hi + 1e-6) or (lo is not None and q < lo - 1e-6):
                out.append({"bus": bus, "units": [u.name for u in here], "q_mvar": q, "q_min_mvar": lo,
                            "q_max_mvar": hi})
        return out

    def load_s(self) -> list[complex]:
        """Each load's P + jQ in pu (constant power: the specification)."""
        s = self.grid.s_base_mva
        return [complex(ld.p_mw, ld.q_mvar) / s for ld in self.grid.loads]


#: rounds of PV/PQ switching at Q limits before the power flow gives up
MAX_SWITCH_ROUNDS = 20


def solve_power_flow(grid: Grid, tol: float = 1e-12, max_iter: int = 30,
                     interfaces: dict[str, float] | None = None) -> PowerFlowResult:
    """``interfaces``: the transformers that are substep interfaces (build_ybus)."""
    Y = build_ybus(grid, interfaces)
    idx = grid.bus_index()
    n = len(grid.buses)
    sb = grid.s_base_mva

    kind = np.zeros(n, dtype=int)  # 0 PQ, 1 PV, 2 slack
    vm = np.ones(n)
    va = np.zeros(n)
    p_spec = np.zeros(n)
    q_spec = np.zeros(n)
    v_set = np.ones(n)
    q_hi = np.zeros(n)  # the units' limits at each bus (pu), summed
    q_lo = np.zeros(n)
    for ld in grid.loads:
        p_spec[idx[ld.bus]] -= ld.p_mw / sb
        q_spec[idx[ld.bus]] -= ld.q_mvar / sb
    for u in grid.units:
        i = idx[u.bus]
        vm[i] = v_set[i] = u.v_set_pu
        q_hi[i] += np.inf if u.q_max_mvar is None else u.q_max_mvar / sb
        q_lo[i] += -np.inf if u.q_min_mvar is None else u.q_min_mvar / sb
        if u.slack:
            kind[i] = 2
            va[i] = np.radians(u.angle_deg)
        else:
            kind[i] = max(kind[i], 1)
            p_spec[i] += u.p_mw / sb
    # remote regulation: a unit holding another bus's voltage makes its own bus PQ with its
    # Q an unknown, and the regulated bus's |V| a given (_newton)
    remote: dict[int, int] = {}  # unit bus -> the bus it regulates
    for u in grid.units:
        if u.regulated_bus is None:
            continue
        i, r = idx[u.bus], idx.get(u.regulated_bus)
        if r is None:
            raise SimulationError(f"unit {u.name}: regulated_bus {u.regulated_bus} is not a bus of grid {grid.name!r}")
        if remote.get(i, r) != r:
            raise SimulationError(f"unit {u.name}: the units at bus {u.bus} regulate two buses")
        remote[i] = r
    for i, r in remote.items():
        if any(u.regulated_bus is None and idx[u.bus] == i for u in grid.units):
            raise SimulationError(f"bus {grid.buses[i].id}: one unit regulates it, another bus {grid.buses[r].id}")
        if kind[r] != 0 or r in remote.values() and list(remote.values()).count(r) > 1:
            raise SimulationError(f"bus {grid.buses[r].id}: regulated by a unit elsewhere and by another unit: "
                                  "zigrid holds one regulator per bus")
        kind[i] = 0
        vm[r] = v_set[r] = v_set[i]
    q_load = q_spec.copy()
    pv = np.flatnonzero(kind == 1)
    held = np.zeros(n, dtype=int)  # +1 held at the upper limit, -1 at the lower

    G, B = Y.real, Y.imag
    it = 0
    history: list[float] = []
    for _ in range(MAX_SWITCH_ROUNDS):
        k = kind.copy()
        k[held != 0] = 0
        qs = q_load + np.where(held > 0, q_hi, np.where(held < 0, q_lo, 0.0))
        # a diverging iteration overflows before its mismatch is found non-finite (an error then)
        with np.errstate(over="ignore", invalid="ignore"):
            v, s, it, worst = _newton(grid, Y, G, B, k, vm, va, p_spec, qs, tol, max_iter, it, history, remote)
        if not grid.q_limits:
            break
        q_units = s.imag - q_load  # what the units at each bus produce
        change = False
        for i in pv:
            if held[i] == 0 and (q_units[i] > q_hi[i] + tol or q_units[i] < q_lo[i] - tol):
                held[i] = 1 if q_units[i] > q_hi[i] else -1
                change = True
            elif held[i] > 0 and vm[i] > v_set[i] + tol or held[i] < 0 and vm[i] < v_set[i] - tol:
                held[i] = 0
                vm[i] = v_set[i]
                change = True
        if not change:
            break
    else:
        raise SimulationError(f"power flow of grid {grid.name!r}: the units' Q limits kept switching "
                              f"({MAX_SWITCH_ROUNDS} rounds)")

    # Unit injections: bus injection plus the load at that bus.
    s_bus = s.copy()
    for ld in grid.loads:
        s_bus[idx[ld.bus]] += complex(ld.p_mw, ld.q_mvar) / sb
    unit_s: dict[str, complex] = {}
    q_held: dict[str, str] = {}
    for i in range(n):
        here = [u for u in grid.units if idx[u.bus] == i]
        if not here:
            continue
        q_total = s_bus[i].imag
        rating = sum(u.rating_mva for u in here)
        p_fixed = sum(u.p_mw / sb for u in here if not u.slack)
        slack_units = [u for u in here if u.slack]
        for u in here:
            p = (s_bus[i].real - p_fixed) if u.slack else u.p_mw / sb
            if slack_units and not u.slack:
                p = u.p_mw / sb
            if held[i] != 0:  # each unit at its own limit
                q = (u.q_max_mvar if held[i] > 0 else u.q_min_mvar) / sb
                q_held[u.name] = "max" if held[i] > 0 else "min"
            else:
                q = q_total * u.rating_mva / rating
            unit_s[u.name] = complex(p, q)
    return PowerFlowResult(grid=grid, v=v, unit_s=unit_s, iterations=it, max_mismatch=worst,
                           mismatch_history=tuple(history), q_held=q_held)


def _newton(grid: Grid, Y, G, B, kind, vm, va, p_spec, q_spec, tol: float, max_iter: int, it: int,
            history: list[float], remote: dict[int, int] | None = None):
    """Newton iterations from (vm, va), updated in place, until the mismatch is below
    ``tol``; returns the voltages, the bus injections, the iteration count so far and
    the last mismatch. ``remote``: bus i -> bus r, the units at i holding r's voltage:
    i's Q balance gains the units' Q as an unknown (its Jacobian column -1 in that
    row), r's |V| is given (not an unknown); the unknowns stay as many as the
    equations."""
    pvpq = np.flatnonzero(kind != 2)
    pq = np.flatnonzero(kind == 0)
    remote = remote or {}
    gens = np.array(sorted(remote), dtype=int)
    qg = np.zeros(gens.size)  # the remote-regulating units' Q, pu (unknowns)
    pq_v = np.array([i for i in pq if i not in set(remote.values())], dtype=int)  # |V| unknowns
    start = it
    while True:
        v = vm * np.exp(1j * va)
        s = v * np.conj(Y @ v)
        dp = p_spec[pvpq] - s.real[pvpq]
        q_eff = q_spec.copy()
        q_eff[gens] += qg
        dq = q_eff[pq] - s.imag[pq]
        mis = np.concatenate([dp, dq])
        worst = float(np.max(np.abs(mis))) if mis.size else 0.0
        history.append(worst)
        if worst < tol:
            return v, s, it, worst
        if it - start >= max_iter or not np.isfinite(worst):
            k = int(np.argmax(np.where(np.isfinite(mis), np.abs(mis), np.inf)))
            at = grid.buses[int(pvpq[k] if k < dp.size else pq[k - dp.size])].id
            exc = SimulationError(f"power flow of grid {grid.name!r} did not converge in {it - start} iterations "
                                  f"(mismatch {worst:.3g} pu, largest at bus {at})")
            exc.bus = at  # where a reader of the case points its error (grid/psse.py)
            raise exc
        # Jacobian blocks from the standard polar expressions.
        ang = va[:, None] - va[None, :]
        cos, sin = np.cos(ang), np.sin(ang)
        vv = vm[:, None] * vm[None, :]
        dP_dth = vv * (G * sin - B * cos)
        dQ_dth = -vv * (G * cos + B * sin)
        np.fill_diagonal(dP_dth, -s.imag - B.diagonal() * vm**2)
        np.fill_diagonal(dQ_dth, s.real - G.diagonal() * vm**2)
        dP_dv = vm[:, None] * (G * cos + B * sin)
        dQ_dv = vm[:, None] * (G * sin - B * cos)
        np.fill_diagonal(dP_dv, s.real / vm + G.diagonal() * vm)
        np.fill_diagonal(dQ_dv, s.imag / vm - B.diagonal() * vm)
        if not remote:
            J = np.block(
                [
                    [dP_dth[np.ix_(pvpq, pvpq)], dP_dv[np.ix_(pvpq, pq)]],
                    [dQ_dth[np.ix_(pq, pvpq)], dQ_dv[np.ix_(pq, pq)]],
                ]
            )
            dx = np.linalg.solve(J, mis)
            va[pvpq] += dx[: pvpq.size]
            vm[pq] += dx[pvpq.size :]
        else:
            dqg = np.zeros((pq.size, gens.size))  # d(Q_i - Q_g,i)/dQ_g,i = -1 in unit bus i's row
            for c, g in enumerate(gens):
                dqg[int(np.flatnonzero(pq == g)[0]), c] = -1.0
            J = np.block(
                [
                    [dP_dth[np.ix_(pvpq, pvpq)], dP_dv[np.ix_(pvpq, pq_v)], np.zeros((pvpq.size, gens.size))],
                    [dQ_dth[np.ix_(pq, pvpq)], dQ_dv[np.ix_(pq, pq_v)], dqg],
                ]
            )
            dx = np.linalg.solve(J, mis)
            va[pvpq] += dx[: pvpq.size]
            vm[pq_v] += dx[pvpq.size: pvpq.size + pq_v.size]
            qg += dx[pvpq.size + pq_v.size:]
        it += 1
