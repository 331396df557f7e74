"""Impedance scans of the EMT model: the dq impedance of the grid seen from a bus
and the dq admittance of a unit, from the linear model of the step map and, as a
check, by small-signal injection in the time domain.

**What is injected and measured.** A balanced small current is injected into the
three phase nodes of bus K; it is given in the synchronous dq frame (Park's
transform at ω_n t, amplitude-invariant) as δi_dq(t) = Re(î e^{jΩt}), so in the
phases it is at ω_n ± Ω. Measured: the bus's phase voltages and, when a unit U is
named, the current U injects into the bus (its branches at the bus: its bridge or
machine and its filter capacitor), both in the same dq frame. Two injections,
along d and along q, give the 2×2 matrices (real dq axes, complex entries):

- Z_bus(Ω) = δv_dq / δi_dq: the impedance of everything at the bus, the unit
  included;
- Y_U(Ω) = −δi_U / δv_dq: the unit's admittance, the current it draws from the
  bus (δi_U is the current it puts in) per volt, whatever drives its terminal (no
  test bench needed: its current and its terminal voltage are both measured);
- Z_grid(Ω) = δv_dq / (δi_dq + δi_U): the rest of the grid seen from the bus, the
  unit left out, so that Z_bus = (1 + Z_grid Y_U)⁻¹ Z_grid.

Frequencies Ω are those of the dq frame, positive (the matrices at −Ω are the
complex conjugates).

**The injection** is a Norton source at the bus (components/injection.py): a
resistor of R_INJ to ground behind an EMF that the scan writes step by step, so
that it drives the wanted current at each solve's instant. The current it actually
puts in, (e − v)/R_INJ, is measured and used, so its resistor is not in the
results.

**The linear model** (:func:`linear_scan`): the monodromy Ψ of the step map
(floquet.py) and the forced response to the injection. For a complex exponential input u_k = û e^{jΩ t_k}, the
periodic steady state x_k = e^{jΩ t_k} p_k (p of period M) follows from one
period: x_M = Ψ x_0 + G(Ω), where G is the state after M steps of the input from
zero, and x_M = e^{jΩ T_M} x_0, so x_0 = (e^{jΩT_M} − Ψ)^{-1} G. The outputs over
the period are the forced response plus the free response from x_0, each a pair
of finite-difference runs (real and imaginary parts) of the compiled step map;
their component at Ω (a Fourier projection over the M steps) is the response. No
transient has to decay: the steady state is exact to the differences' accuracy.

**The injection check** (:func:`injection_scan`). The same current, with a small
finite amplitude, injected into the nonlinear run step by step for ``settle_s``;
then the difference from the run without injection (the operating point) is
projected on e^{jΩt} over a window of whole periods of Ω (to the nearest step).

Numerical choices: EPS as floquet.EPS; injection amplitude ``INJ_PU`` (system
pu, peak) in the time-domain check. Grids with Bergeron lines are refused as for
the modes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from zigrid_cli.analysis.floquet import EPS, Monodromy, monodromy
from zigrid_cli.components.injection import R_INJ, injection_name
from zigrid_cli.errors import SimulationError
from zigrid_cli.network import columns as C
from zigrid_cli.solver.simulation import Simulation

#: the time-domain check's injection, system pu peak current
INJ_PU = 2e-3
#: ... run before its measurement, s, and the measurement window's least length
SETTLE_S = 1.0
WINDOW_S = 0.25


@dataclass
class Scan:
    """A scan's results: ``freq_hz`` (F,), and (F, 2, 2) complex matrices in the dq
    frame, rows and columns (d, q): ``z_bus``; with a unit, ``y_unit`` and ``z_grid``
    (else None). Per unit on the system base (the impedances on the bus's base)."""

    bus: int
    unit: str | None
    freq_hz: np.ndarray
    z_bus: np.ndarray
    y_unit: np.ndarray | None
    z_grid: np.ndarray | None
    method: str

    def return_difference(self) -> np.ndarray:
        """(F,) det(1 + Z_grid Y_unit): its zeros are the interconnection's poles. With
        the unit and the rest of the grid stable on their own, its phase rises by π
        across a lightly damped closed-loop pole and falls by π across a growing one."""
        if self.y_unit is None:
            raise ValueError("a scan without a unit has no return ratio")
        return np.linalg.det(np.eye(2)[None] + self.z_grid @ self.y_unit)

    def loop_eigenvalues(self) -> np.ndarray:
        """(F, 2) eigenvalues of the return ratio Z_grid Y_unit, each locus followed
        by continuity over the frequencies (the generalized
        Nyquist criterion: the interconnection is stable when, with both sides stable
        on their own, their loci do not encircle −1)."""
        if self.y_unit is None:
            raise ValueError("a scan without a unit has no return ratio")
        lam = np.linalg.eigvals(self.z_grid @ self.y_unit)
        # each locus followed from one frequency to the next (eigvals orders them anyhow)
        for k in range(1, lam.shape[0]):
            if abs(lam[k, 0] - lam[k - 1, 1]) + abs(lam[k, 1] - lam[k - 1, 0]) < \
                    abs(lam[k, 0] - lam[k - 1, 0]) + abs(lam[k, 1] - lam[k - 1, 1]):
                lam[k] = lam[k, ::-1]
        return lam


class _Probe:
    """The injection and the measured quantities of a scan in ``sim``: the bus's
    injection branches (components/injection.py) and their EMFs, the unit's branches
    at the bus."""

    def __init__(self, sim: Simulation, bus: int, unit: str | None) -> None:
        net = sim.net
        if bus not in net.bus_nodes:
            raise SimulationError(f"no bus {bus} in the network")
        name = injection_name(bus)
        if name not in net.groups:
            raise SimulationError(f"the network has no current injection at bus {bus} (prepare_study(injections=...))")
        self.sim = sim
        self.nodes = np.array(net.bus_nodes[bus], dtype=np.int64)
        inj = [int(k) for k in net.groups[name]]
        sine = np.flatnonzero((net.src >= 0) & ~np.isin(net.src, np.flatnonzero(net.emf_driven)))  # the Emfs' order
        self.emf = np.array([int(np.flatnonzero(sine == k)[0]) for k in inj], dtype=np.int64)
        self.inj_rows, self.inj_w = self._into_bus(inj)
        self.rows = np.zeros(0, np.int64)
        self.weight = np.zeros((3, 0))
        if unit is not None:
            if unit not in net.groups or not (any(u.name == unit for u in sim.units)
                                              or any(u.name == unit for u in sim.inverters)):
                raise SimulationError(f"no unit {unit!r} in the network")
            self.rows, self.weight = self._into_bus([int(k) for k in net.groups[unit]])
            if self.rows.size == 0:
                raise SimulationError(f"unit {unit} has no branch at bus {bus}")

    def _into_bus(self, ks: list[int]) -> tuple[np.ndarray, np.ndarray]:
        """The computational rows of the branches ``ks`` at the bus and the weights
        that give, from their currents, the phase currents they put into it (KCL: a
        branch takes w i out of a node, w its weight there)."""
        net = self.sim.net
        w = np.zeros((3, len(ks)))
        for j, k in enumerate(ks):
            for p, node in enumerate(self.nodes):
                if net.f[k] == node:
                    w[p, j] -= net.wf[k]
                if net.t[k] == node:
                    w[p, j] -= net.wt[k]
        keep = np.flatnonzero(np.any(w != 0, axis=0))
        return np.array([self.sim._own(ks[j]) for j in keep], dtype=np.int64), w[:, keep]

    def inject(self, i_abc: np.ndarray) -> None:
        """The injection's EMFs for the coming step: R_INJ i at its end."""
        sim = self.sim
        th = sim.omega * (sim.time + sim.dt)
        e = R_INJ * i_abc
        sim.emf.ec[self.emf] = e * math.cos(th)
        sim.emf.es[self.emf] = -e * math.sin(th)

    def read(self) -> np.ndarray:
        """(9,) now: the bus's phase voltages, the unit's phase currents into it, the
        injection's phase currents into it."""
        d = self.sim.br.d
        i = self.weight @ d[self.rows, C.I] if self.rows.size else np.zeros(3)
        return np.concatenate([self.sim.v[self.nodes], i, self.inj_w @ d[self.inj_rows, C.I]])


def _park(x: np.ndarray, t: np.ndarray, omega: float) -> np.ndarray:
    """(rows, 3) phase quantities -> (rows, 2) d, q (amplitude-invariant; complex ok)."""
    th = omega * t[:, None] - np.array([0.0, 2 * np.pi / 3, -2 * np.pi / 3])[None, :]
    return np.stack([(2 / 3) * np.sum(x * np.cos(th), axis=1), -(2 / 3) * np.sum(x * np.sin(th), axis=1)], axis=1)


def _inverse_park(dq: np.ndarray, t: np.ndarray, omega: float) -> np.ndarray:
    """(rows, 2) d, q -> (rows, 3) phase quantities."""
    th = omega * t[:, None] - np.array([0.0, 2 * np.pi / 3, -2 * np.pi / 3])[None, :]
    return dq[:, :1] * np.cos(th) - dq[:, 1:] * np.sin(th)


def _stepped(sm, x: np.ndarray | None, inj: np.ndarray | None, probe: _Probe,
             steps: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """From the saved state (with ``x``), ``steps`` (default M) steps one at a time,
    ``inj`` (steps, 3) the injected phase currents at the end of each: the probe's
    readings after each step (steps, 9) and the state vector at the end. The
    simulation (the injection's EMFs included) is left at its saved state."""
    n = sm.steps if steps is None else steps
    sm.restore()
    if x is not None:
        sm.set(x)
    sim = sm.sim
    own = sim.rec, sim.cap
    sim.rec, sim.cap = sm._quiet, sm._no_capture
    out = np.empty((n, 9))
    try:
        for k in range(n):
            if inj is not None:
                probe.inject(inj[k])
            sim._run(1, sim.dt)
            if sim.status != "running":
                break
            out[k] = probe.read()
        end = sm.get()
    finally:
        sim.rec, sim.cap = own
        status = sim.status
        sm.restore()
    if status != "running":
        raise SimulationError(f"the scan's perturbed run {status}")
    return out, end


def _free(sm, x: np.ndarray, probe: _Probe) -> np.ndarray:
    """The probe's readings (M, 9) after each of the M steps from the saved state
    with ``x``, no injection: one call of the compiled loop, recording every step."""
    sim = sm.sim
    rows = np.concatenate([probe.rows, probe.inj_rows])
    rec = sm._quiet._replace(every=1, t=np.zeros(sm.steps + 2), v=np.zeros((sm.steps + 2, sim.rec.v.shape[1])),
                             i=np.zeros((sm.steps + 2, rows.size)), branches=rows,
                             ux=np.zeros((sm.steps + 2,) + sim.rec.ux.shape[1:]),
                             ua=np.zeros((sm.steps + 2,) + sim.rec.ua.shape[1:]),
                             ix=np.zeros((sm.steps + 2,) + sim.rec.ix.shape[1:]),
                             ia=np.zeros((sm.steps + 2,) + sim.rec.ia.shape[1:]),
                             fz=np.zeros((sm.steps + 2,) + sim.rec.fz.shape[1:]),
                             vi=np.zeros((sm.steps + 2,) + sim.rec.vi.shape[1:]), row=np.zeros(1, np.int64))
    sm._go(x, None, rec)
    sm.restore()
    n = int(rec.row[0])
    i = rec.i[:n]
    nu = probe.rows.size
    return np.concatenate([rec.v[:n][:, probe.nodes], i[:, :nu] @ probe.weight.T if nu else np.zeros((n, 3)),
                           i[:, nu:] @ probe.inj_w.T], axis=1)[-sm.steps:]


def linear_scan(sim: Simulation, bus: int, unit: str | None, freq_hz: np.ndarray,
                mono: Monodromy | None = None) -> Scan:
    """The scan from the linear model of ``sim``'s step map about its present,
    steady state (module docstring). ``sim`` is left at that state."""
    mono = mono or monodromy(sim)
    sm = mono.step_map
    probe = _Probe(sim, bus, unit)
    M, h, T = mono.steps, sim.dt, mono.period_s
    t = mono.t0_s + np.arange(1, M + 1) * h  # the instants of the steps' solves
    base, base_end = _stepped(sm, None, None, probe)
    # every state but those the step overwrites before reading them (an exactly zero
    # column): the couplings the modes' analysis treats as noise (floquet.COUPLING_TOL)
    # can carry an injection's response
    kept = np.flatnonzero(np.any(mono.full != 0.0, axis=0))
    psi = mono.full[np.ix_(kept, kept)]
    n = kept.size

    base_free = _free(sm, sm.x0, probe)

    def forced(inj_c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The complex response (kept states after the M steps, readings (M, 9)) to the
        complex injection ``inj_c`` (M, 3) from the steady state: the runs of its real
        and imaginary parts, by linearity."""
        st = np.zeros(n, complex)
        rd = np.zeros((M, 9), complex)
        for part, unit_ in ((np.real, 1.0), (np.imag, 1j)):
            r, end = _stepped(sm, None, part(inj_c) * EPS, probe)
            rd += unit_ * (r - base) / EPS
            st += unit_ * (end - base_end)[kept] / EPS
        return st, rd

    def free(x_c: np.ndarray) -> np.ndarray:
        """The complex readings (M, 9) of the free response from the kept states' x_c."""
        rd = np.zeros((M, 9), complex)
        for part, unit_ in ((np.real, 1.0), (np.imag, 1j)):
            full = np.zeros(sm.n)
            full[kept] = part(x_c) * EPS
            rd += unit_ * (_free(sm, sm.x0 + full, probe) - base_free) / EPS
        return rd

    F = freq_hz.size
    vz = np.zeros((F, 2, 2), complex)  # v_dq per unit d, q injection asked
    iz = np.zeros((F, 2, 2), complex)  # the unit's current into the bus
    jz = np.zeros((F, 2, 2), complex)  # the injection's actual current
    for a, f in enumerate(freq_hz):
        Om = 2 * math.pi * f
        rot = np.exp(1j * Om * (t - mono.t0_s))
        for axis in range(2):
            u = np.zeros((M, 2), complex)
            u[:, axis] = rot
            G, y_forced = forced(_inverse_park(u, t, sim.omega))
            # least squares: a state nothing moves has a multiplier of 1, singular where Ω T_M
            # is a multiple of 2π; the input does not reach it, and it stays at 0
            x0 = np.linalg.lstsq(np.exp(1j * Om * T) * np.eye(n) - psi, G, rcond=1e-12)[0]
            y = y_forced + free(x0)
            vdq = _park(y[:, :3], t, sim.omega)
            for out, cols in ((vz, slice(0, 3)), (iz, slice(3, 6)), (jz, slice(6, 9))):
                out[a, :, axis] = np.mean(_park(y[:, cols], t, sim.omega) * np.conj(rot)[:, None], axis=0)
    return _matrices(bus, unit, freq_hz, vz, iz, jz, "linear model")


def _matrices(bus, unit, freq_hz, vz, iz, jz, method) -> Scan:
    """From the responses to the d and q injections (the bus voltage ``vz``, the
    unit's current into the bus ``iz``, the injection's own ``jz``; columns: the
    two injections): Z_bus = v j⁻¹; the unit draws −i: Y_U = −i v⁻¹; the grid takes
    the injection and the unit's current: Z_grid = v (j + i)⁻¹."""
    z_bus = vz @ np.linalg.inv(jz)
    if unit is None:
        return Scan(bus, None, freq_hz, z_bus, None, None, method)
    y_unit = -iz @ np.linalg.inv(vz)
    z_grid = vz @ np.linalg.inv(jz + iz)
    return Scan(bus, unit, freq_hz, z_bus, y_unit, z_grid, method)


def injection_scan(sim: Simulation, bus: int, unit: str | None, freq_hz: np.ndarray, *,
                   amplitude: float = INJ_PU, settle_s: float = SETTLE_S, window_s: float = WINDOW_S) -> Scan:
    """The scan by injection in the nonlinear time domain (module docstring): per
    frequency and axis, one run from ``sim``'s present state; ``sim`` is left there."""
    from zigrid_cli.analysis.floquet import StepMap

    sm = StepMap(sim, 1)  # the saved state every run starts from
    probe = _Probe(sim, bus, unit)
    h, t0 = sim.dt, sim.time
    F = freq_hz.size
    vz = np.zeros((F, 2, 2), complex)
    iz = np.zeros((F, 2, 2), complex)
    jz = np.zeros((F, 2, 2), complex)
    settle = int(round(settle_s / h))
    # each frequency's window: the whole periods of it nearest to window_s (at least
    # one), in whole steps; the run without injection, once, is subtracted, so that
    # the operating point does not leak into the projection
    wins = [max(1, int(round(max(1, round(window_s * f)) / f / h))) for f in freq_hz]
    base, _ = _stepped(sm, None, None, probe, steps=settle + max(wins))
    for a, f in enumerate(freq_hz):
        steps = settle + wins[a]
        t = t0 + np.arange(1, steps + 1) * h
        w = slice(settle, steps)
        ph = np.exp(-2j * math.pi * f * (t[w] - t0))[:, None]
        for axis in range(2):
            u = np.zeros((steps, 2))
            u[:, axis] = amplitude * np.cos(2 * math.pi * f * (t - t0))
            y, _ = _stepped(sm, None, _inverse_park(u, t, sim.omega), probe, steps=steps)
            dy = y[w] - base[w]
            # the response's component at Ω, per unit of the injection's amplitude
            for out, cols in ((vz, slice(0, 3)), (iz, slice(3, 6)), (jz, slice(6, 9))):
                out[a, :, axis] = 2 * np.mean(_park(dy[:, cols], t[w], sim.omega) * ph, axis=0) / amplitude
    return _matrices(bus, unit, freq_hz, vz, iz, jz, "injection")
