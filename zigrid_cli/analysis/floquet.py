"""The linear model of the compiled EMT step map about a periodic steady state.

A balanced three-phase EMT model in steady state is periodic, not constant: its
phase currents and voltages are sinusoids of the rated frequency. The discrete
model that ``Simulation`` advances is the map ``x_{k+1} = Φ_k(x_k)`` of its step
state (what carries from one step to the next: each family declares it beside its
named tuple, ``*_STEP_STATE`` in solver/kernel.py, machines/kernel.py,
inverters/kernel.py, network/follower.py). About a steady state ``x*_k`` its
linearisation is time-periodic, and the composition over ``M`` steps that span a
whole number of fundamental cycles (and of every sampled control's period) is its
monodromy matrix

    Ψ = ∂(Φ_{M-1} ∘ ... ∘ Φ_0) / ∂x  at x*_0,         T_M = M h.

Its eigenvalues μ are the Floquet multipliers: a small perturbation along the
eigenvector v returns after T_M multiplied by μ. Floquet exponents λ = ln(μ)/T_M
are defined up to multiples of j 2π/T_M (T_M is three cycles at 60 Hz: ±10 Hz);
the multiple is found from the eigenvector's trajectory over the M steps
(:func:`resolve`): in a frame that rotates at the rated frequency (Park's, at
ω_n t) a mode of the dq-frame model is e^{λt} times a constant, so the harmonic of
1/T_M that dominates e^{-λ0 t} δx(t) is the missing multiple. Frequencies are thus
those of the synchronous dq frame, as in a phasor tool's eigen-analysis (in the
phase quantities a mode at f shows at f_n ± f), resolved up to 1/(2h).

Numerical choices:

- Ψ by one-sided finite differences of the compiled step map itself, column by
  column, each a run of M steps from the saved state (the same code, step,
  sampling and integration rule as a time-domain run): a relative perturbation
  ``EPS`` of each state (at least ``EPS * SCALE_FLOOR``). The truncation error is of
  order EPS relative (the model's curvature), the rounding error, accumulated over
  the M steps, of order 1e-12/EPS.
- States that the map overwrites before it reads them give an exactly zero column,
  states that nothing reads and nothing writes (unused columns) an exact unit
  column: both are removed before the eigen-decomposition. They carry only the
  multipliers 0 and 1 (the matrix is block-triangular in them), so removing them
  is exact.
- The steady state is checked first: the states after M steps must be those at
  the start within ``STEADY_TOL`` (relative to each state's scale); otherwise the
  linear model would be about a trajectory that is not periodic.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from zigrid_cli.errors import SimulationError
from zigrid_cli.inverters import layout as IL
from zigrid_cli.inverters.kernel import INVERTER_STEP_STATE
from zigrid_cli.machines import layout as ML
from zigrid_cli.machines.kernel import UNIT_STEP_STATE
from zigrid_cli.network.follower import FOLLOWER_STEP_STATE
from zigrid_cli.solver import kernel as K
from zigrid_cli.solver.simulation import Simulation

#: relative finite-difference perturbation of a state: the rounding error of a
#: difference over M steps grows as 1/EPS (1e-6 relative at EPS = 1e-6 on a linear RLC
#: circuit, tests/analysis/test_floquet.py), its truncation error as EPS; at 1e-5 the
#: electromechanical and converter modes of the 9-bus and Kundur systems agree with
#: those at 1e-4 and 1e-6 within 1e-4 /s
EPS = 1e-5
#: the smallest state scale the perturbation is relative to: a state at zero (a
#: derivative in steady state) is perturbed by EPS, per unit, so that its effect on the
#: others (a derivative's is h/2 times smaller) stays well above their rounding
SCALE_FLOOR = 1.0
#: couplings below this are the differences' noise (rounding, EPS-relative): a column or
#: row with nothing above it off the diagonal is treated as uncoupled
COUPLING_TOL = 1e-8
#: how close to periodic the start must be: the largest change of a state over the M
#: steps, relative to its scale. Off the periodic orbit by δ, the linear model is off by
#: δ times the model's curvature: at 1e-4, 1e-4 relative, within the differences' own
#: accuracy for the modes that matter; a run still settling by more is refused
STEADY_TOL = 1e-4
#: the most fundamental cycles the linearisation horizon may span
MAX_CYCLES = 60


@dataclass(frozen=True)
class StateInfo:
    """Who owns each state of the linear model: ``family`` (network, machine,
    inverter, follower), ``owner`` (a unit's name, a network element's, a bus),
    ``quantity`` (a state's or column's name; a branch row's prefixed by its part of
    the element, ``cf voltage``: floquet._row_names), ``phase`` (a, b, c or '')."""

    family: np.ndarray
    owner: np.ndarray
    quantity: np.ndarray
    phase: np.ndarray

    def take(self, idx: np.ndarray) -> "StateInfo":
        return StateInfo(self.family[idx], self.owner[idx], self.quantity[idx], self.phase[idx])


@dataclass
class Monodromy:
    """Ψ (``matrix``, over the states ``info``) of a simulation's step map over
    ``steps`` steps of ``dt`` (``period_s`` = steps dt, ``cycles`` fundamental cycles)
    from time ``t0_s``; ``residual``: the steady-state check's largest relative change
    over the period; ``removed``: the states dropped as overwritten or inert."""

    matrix: np.ndarray
    info: StateInfo
    steps: int
    dt: float
    cycles: int
    t0_s: float
    residual: float
    removed: int
    wall_s: float
    #: the kept states' positions in the map's state vector, and the map (for the trajectories)
    keep: np.ndarray = field(repr=False)
    step_map: "StepMap" = field(repr=False)
    #: Ψ over every declared state (an impedance scan's forced response needs the held ones)
    full: np.ndarray = field(default=None, repr=False)

    @property
    def period_s(self) -> float:
        return self.steps * self.dt


def horizon(sim: Simulation, max_cycles: int = MAX_CYCLES) -> tuple[int, int]:
    """(cycles, steps): the fewest whole fundamental cycles that are a whole number
    of steps and of every sampled control's period, and their step count."""
    f = sim.net.frequency_hz
    periods = [sim.dt] + [float(u.params.ts_s) for u in sim.inverters if getattr(u.params, "ts_s", 0.0) > 0]
    for p in range(1, max_cycles + 1):
        T = p / f
        if all(abs(T / q - round(T / q)) < 1e-6 for q in periods):
            return p, int(round(T / sim.dt))
    raise SimulationError(
        f"no whole number of cycles up to {max_cycles} at {f:g} Hz is a whole number of steps of {sim.dt:g} s"
        + (" and of the sampled controls' periods" if len(periods) > 1 else "")
        + ": the linear model needs a period of the step map (choose a step that divides a few cycles)")


class StepMap:
    """The state vector of ``sim`` (the families' declared step state) and the map
    over ``steps`` steps from the present state, which it saves: every call starts
    from there and leaves ``sim`` as it found it."""

    def __init__(self, sim: Simulation, steps: int) -> None:
        if sim.tw is not None:
            raise SimulationError("Bergeron lines are not linearised yet (their history is a ring buffer of "
                                  "past steps): use the lines' pi model for a modal analysis")
        if sim.status != "running":
            raise SimulationError(f"the run is {sim.status}: no steady state to linearise about")
        self.sim = sim
        self.steps = steps
        self.slots, self.info = _slots(sim)
        # everything a run changes, saved to start every run from the same state
        self._saved = [(a, a.copy()) for a in _all_arrays(sim)]
        self._scalars = (sim.k, sim.t_base, sim.k_total, sim.cda, sim.status)
        # the runs record nothing (every 2^62 steps) and capture nothing
        self._quiet = Channels.empty_recorder(sim.rec)
        self._no_capture = sim.cap._replace(t_from=np.array([np.inf]), row=np.zeros(1, np.int64))
        self.x0 = self.get()
        self.scale = np.maximum(np.abs(self.x0), SCALE_FLOOR)

    @property
    def n(self) -> int:
        return self.x0.size

    def get(self) -> np.ndarray:
        return np.concatenate([a[idx] for a, idx in self.slots]) if self.slots else np.zeros(0)

    def set(self, x: np.ndarray) -> None:
        i = 0
        for a, idx in self.slots:
            n = idx.size
            a[idx] = x[i:i + n]
            i += n

    def restore(self) -> None:
        for a, s in self._saved:
            a[...] = s
        sim = self.sim
        sim.k, sim.t_base, sim.k_total, sim.cda, sim.status = self._scalars

    def run(self, x: np.ndarray | None = None, steps: int | None = None) -> np.ndarray:
        """The state after the M steps (or ``steps``) from ``x`` (default: the saved state)."""
        self._go(x, steps, self._quiet)
        return self.get()

    def trajectory(self, x: np.ndarray | None, channels: "Channels") -> np.ndarray:
        """The channels (rows: steps 1..M) of a run of the M steps from ``x``."""
        rec = channels.recorder(self.sim.rec, self.steps)
        self._go(x, None, rec)
        out = channels.read(rec, self.steps)
        self.restore()
        return out

    def _go(self, x: np.ndarray | None, steps: int | None, rec) -> None:
        """From the saved state (with ``x``), ``steps`` steps recorded into ``rec`` and
        captured nowhere; the run's own recorder and capture are left as they were."""
        self.restore()
        if x is not None:
            self.set(x)
        sim = self.sim
        own = sim.rec, sim.cap
        sim.rec, sim.cap = rec, self._no_capture
        try:
            sim._run(self.steps if steps is None else steps, sim.dt)
        finally:
            sim.rec, sim.cap = own
        if sim.status != "running":
            status = sim.status
            self.restore()
            raise SimulationError(f"the linearisation's perturbed run {status}")


def _all_arrays(sim: Simulation) -> list[np.ndarray]:
    """Every float and integer array of the families' tuples that a step may write
    (views of another taken once)."""
    out: list[np.ndarray] = []
    for tup in (sim.br, sim.emf, sim._un, sim._iv, sim.sw, sim.sol, sim.fl):
        if tup is None:
            continue
        for a in tup:
            if isinstance(a, np.ndarray) and a.size and not any(np.shares_memory(a, b) for b in out):
                out.append(a)
    return out


def _cols(spec, shape) -> np.ndarray:
    """The flat indices of an array of ``shape`` that a STEP_STATE entry declares."""
    if spec is None:
        return np.arange(int(np.prod(shape)))
    rows = shape[0]
    cols = np.asarray(spec, dtype=np.int64)
    cols = cols[cols < shape[-1]]
    return (np.repeat(np.arange(rows), cols.size) * shape[-1] + np.tile(cols, rows))


def _slots(sim: Simulation):
    """[(flat view, flat indices)], and who owns each state."""
    net, plan = sim.net, sim.plan
    fam: list[str] = []
    own: list[str] = []
    qty: list[str] = []
    pha: list[str] = []
    slots: list[tuple[np.ndarray, np.ndarray]] = []

    def add(a: np.ndarray, idx: np.ndarray, labels) -> None:
        if idx.size == 0:
            return
        flat = a.reshape(-1)
        if not np.shares_memory(flat, a):
            raise AssertionError("a step-state array that is not contiguous")
        slots.append((flat, idx))
        for f, o, q, p in labels(idx):
            fam.append(f), own.append(o), qty.append(q), pha.append(p)

    # network rows: each computational row named for the original branches it carries
    elem, part, phase = _row_names(sim)
    cname = {K.E: "emf", K.I: "current", K.U: "voltage", K.H: "history"}
    d = sim.br.d

    def named(r: int, what: str) -> str:
        return f"{part[r]} {what}" if part[r] else what

    idx = _cols(K.BRANCH_STEP_STATE["d"], d.shape)
    add(d, idx, lambda ix: [("network", elem[i // d.shape[1]], named(i // d.shape[1], cname[i % d.shape[1]]),
                             phase[i // d.shape[1]]) for i in ix])
    s = sim.br.s
    if s.size:
        sname = {K.S_UT: "transformer voltage", K.S_HT: "transformer history", K.S_HM: "machine history"}
        idx = _cols(K.BRANCH_STEP_STATE["s"], s.shape)
        add(s, idx, lambda ix: [("network", elem[i // s.shape[1]], named(i // s.shape[1], sname[i % s.shape[1]]),
                                 phase[i // s.shape[1]]) for i in ix])
    bus_of = {}
    for b, nodes in net.bus_nodes.items():
        for p, k in zip("abc", nodes):
            bus_of[k] = (f"bus {b}", p)
    for name in ("rhs", "v"):
        a = getattr(sim.sol, name)
        n = min(a.size, net.n_nodes)  # the ground entry last stays 0
        add(a, np.arange(n), lambda ix, name=name: [
            ("network", *(lambda o: (o[0], f"node {name}", o[1]))(bus_of.get(int(i), (f"node {net.node_names[i]}", "")))
             ) for i in ix])
    # synchronous units: their used state columns, the algebraic values but the clocks
    if sim._un is not None:
        un = sim._un
        snames, anames = ML.STATE.names(), ML.ALG.names()
        for fname, spec in UNIT_STEP_STATE.items():
            a = getattr(un, fname)
            if spec == "used":
                nx = un.P[:, ML.NX].astype(np.int64)
                idx = np.concatenate([m * a.shape[1] + np.arange(nx[m]) for m in range(a.shape[0])]).astype(np.int64)
                names = snames
            else:
                idx = _cols(spec, a.shape)
                names = anames
            add(a, idx, lambda ix, a=a, fname=fname, names=names: [
                ("machine", sim.units[i // a.shape[1]].name,
                 names[i % a.shape[1]] + ("" if fname in ("X", "A") else f" ({fname})"), "") for i in ix])
    if sim._iv is not None:
        iv = sim._iv
        snames, anames = IL.STATE.names(), IL.ALG.names()
        for fname, spec in INVERTER_STEP_STATE.items():
            a = getattr(iv, fname)
            idx = _cols(spec, a.shape)
            names = anames if fname == "B" else snames
            add(a, idx, lambda ix, a=a, fname=fname, names=names: [
                ("inverter", sim.inverters[i // a.shape[1]].name,
                 names[i % a.shape[1]] + ("" if fname in ("Y", "B") else f" ({fname})"), "") for i in ix])
    if sim.fl is not None:
        fnames = [f.name if hasattr(f, "name") else f"follower {j}" for j, f in enumerate(net.followers)]
        for fname, spec in FOLLOWER_STEP_STATE.items():
            a = getattr(sim.fl, fname)
            idx = _cols(spec, a.shape)
            w = a.shape[1] if a.ndim > 1 else 1
            add(a, idx, lambda ix, w=w, fname=fname: [
                ("follower", fnames[i // w], f"{fname}[{i % w}]" if w > 1 else fname, "") for i in ix])
    info = StateInfo(np.array(fam, dtype=object), np.array(own, dtype=object), np.array(qty, dtype=object),
                     np.array(pha, dtype=object))
    return slots, info


def _row_names(sim: Simulation) -> tuple[list[str], list[str], list[str]]:
    """Each computational branch row's element (the components of the original
    branches it carries, joined), their parts within them (a branch's name past its
    component's: ``cf`` a shunt capacitor at the from end, ``s2`` a line's second
    section; empty for the component's own branch) and phase."""
    net, plan = sim.net, sim.plan
    group_of: dict[int, str] = {}
    for g, ks in net.groups.items():
        for k in ks:
            group_of.setdefault(int(k), g)
    n_rows = sim.br.d.shape[0]
    elems: list[set[str]] = [set() for _ in range(n_rows)]
    parts: list[set[str]] = [set() for _ in range(n_rows)]
    phases: list[set[str]] = [set() for _ in range(n_rows)]
    for k, c in enumerate(plan.comp_of):
        name = net.branch_names[k]
        base, _, ph = name.rpartition(".")
        if ph not in ("a", "b", "c"):
            base, ph = name, ""
        group = group_of.get(k, base)
        elems[int(c)].add(group)
        parts[int(c)].add(base[len(group) + 1:] if base.startswith(group + ".") else "")
        phases[int(c)].add(ph)
    return ([" + ".join(sorted(e)) or f"row {c}" for c, e in enumerate(elems)],
            ["/".join(sorted(p for p in q if p)) for q in parts],
            ["".join(sorted(p)) for p in phases])


def monodromy(sim: Simulation, *, cycles: int | None = None, eps: float = EPS,
              steady_tol: float = STEADY_TOL) -> Monodromy:
    """Ψ of ``sim``'s step map over the fewest whole cycles that fit its steps
    (:func:`horizon`; or ``cycles``), from its present state, which must be a
    periodic steady state. ``sim`` is left at that state."""
    import time

    w0 = time.perf_counter()
    from zigrid_cli.inverters import CONVERTERS

    pwm = [u.name for u in sim.inverters if getattr(CONVERTERS.entry(u.params.model).module, "PWM", False)]
    if pwm:
        # a bridge that switches is a discontinuous map of the state: a difference across an edge means nothing
        raise SimulationError(f"{', '.join(pwm)}: the switching converter model is not linearised (its bridge's edges "
                              "make the step map discontinuous); use the averaged model (--inverter-model averaged), "
                              "or zigrid scan --method injection")
    if cycles is None:
        cycles, steps = horizon(sim)
    else:
        steps = int(round(cycles / sim.net.frequency_hz / sim.dt))
    t0 = sim.time
    sm = StepMap(sim, steps)
    x0, scale = sm.x0, sm.scale
    x1 = sm.run()
    n = x0.size
    J = np.empty((n, n))
    for j in range(n):
        e = eps * scale[j]
        x = x0.copy()
        x[j] += e
        J[:, j] = (sm.run(x) - x1) / e
    sm.restore()
    keep = _active(J)
    # periodic in the states that matter (a history the step rewrites before reading it may
    # hold anything at the start)
    change = np.abs(x1 - x0)[keep] / scale[keep]
    residual = float(change.max()) if change.size else 0.0
    if residual > steady_tol:
        k = int(keep[np.argmax(change)])
        raise SimulationError(
            f"not in steady state at t = {t0:g} s: over {cycles} cycle(s) {sm.info.owner[k]}'s "
            f"{sm.info.quantity[k]} changes by {residual:.1e} of its scale (at most {steady_tol:g}); "
            "linearise later in the run, after the transient has settled (a grid that settled off its rated "
            "frequency, as after a load step without secondary control, is not periodic at the rated "
            "frequency: linearise before the event)")
    return Monodromy(J[np.ix_(keep, keep)], sm.info.take(keep), steps, sim.dt, cycles, t0, residual,
                     n - keep.size, time.perf_counter() - w0, keep, sm, J)


def _active(J: np.ndarray) -> np.ndarray:
    """The states left after removing, again and again, each whose column is zero
    (overwritten before it is read), whose column is the unit column (read by
    nothing, written by nothing) or whose row is the unit row (written by nothing:
    a value the step reads and keeps, as a reference). Each carries one multiplier,
    0 or 1, and the others do not depend on it (the matrix is block-triangular in
    it), so the removal is exact."""
    alive = np.ones(J.shape[0], bool)
    while True:
        idx = np.flatnonzero(alive)
        sub = J[np.ix_(idx, idx)]
        diag = np.diag(sub)
        col = np.abs(sub).sum(axis=0)
        one = np.abs(diag - 1.0) < COUPLING_TOL
        dead = ((col < COUPLING_TOL) | ((col - np.abs(diag) < COUPLING_TOL) & one)
                | ((np.abs(sub).sum(axis=1) - np.abs(diag) < COUPLING_TOL) & one))
        if not dead.any():
            return idx
        alive[idx[dead]] = False


class Channels:
    """What the modes' resolution (analysis/modes.py) reads of a trajectory: every
    bus's phase voltages and every three-phase network element's currents in the
    synchronous dq0 frame (Park's transform at ω_n t, amplitude-invariant: the
    space vector d + jq and the zero sequence), and every unit state (machines, inverters, followers): all
    of them in frames that turn with the grid, in which a mode of a time-invariant
    dq0 model is e^{λt} times a constant."""

    def __init__(self, sim: Simulation) -> None:
        self.sim = sim
        self.bus_nodes = np.array([nodes for _, nodes in sorted(sim.net.bus_nodes.items())],
                                  dtype=np.int64).reshape(-1, 3)
        # the network rows that are the three phases of one element, as triplets
        elem, part, phase = _row_names(sim)
        rows: dict[tuple[str, str], dict[str, int]] = {}
        for c, (e, q, p) in enumerate(zip(elem, part, phase)):
            if p in ("a", "b", "c"):
                rows.setdefault((e, q), {})[p] = c
        self.branch_rows = np.array([[r["a"], r["b"], r["c"]] for r in rows.values() if len(r) == 3],
                                    dtype=np.int64).reshape(-1, 3)

    @staticmethod
    def empty_recorder(rec):
        """A recorder like ``rec`` that records no step."""
        return rec._replace(every=2**62, t=np.zeros(2), v=np.zeros((2,) + rec.v.shape[1:]),
                            i=np.zeros((2,) + rec.i.shape[1:]), ux=np.zeros((2,) + rec.ux.shape[1:]),
                            ua=np.zeros((2,) + rec.ua.shape[1:]), ix=np.zeros((2,) + rec.ix.shape[1:]),
                            ia=np.zeros((2,) + rec.ia.shape[1:]), fz=np.zeros((2,) + rec.fz.shape[1:]),
                            vi=np.zeros((2,) + rec.vi.shape[1:]), row=np.zeros(1, np.int64))

    def recorder(self, rec, steps: int):
        rows = steps + 2
        nu, ni = len(self.sim.units), len(self.sim.inverters)
        nb = self.branch_rows.size
        return rec._replace(
            every=1, t=np.zeros(rows), v=np.zeros((rows, rec.v.shape[1])), i=np.zeros((rows, nb)),
            branches=self.branch_rows.reshape(-1), ux=np.zeros((rows, nu, ML.N_STATE)),
            ua=np.zeros((rows, nu, ML.N_ALG)), ix=np.zeros((rows, ni, IL.N_STATE)), ia=np.zeros((rows, ni, IL.N_ALG)),
            fz=np.zeros((rows,) + rec.fz.shape[1:]), vi=np.zeros((rows,) + rec.vi.shape[1:]),
            row=np.zeros(1, np.int64))

    def read(self, rec, steps: int) -> np.ndarray:
        """The channels (complex: the space vectors) at steps 1..M of the run just made
        with :meth:`recorder`'s recorder."""
        n = int(rec.row[0])
        t = rec.t[:n]
        th = self.sim.omega * t[:, None] - np.array([0.0, 2 * np.pi / 3, -2 * np.pi / 3])[None, :]
        cos, sin = np.cos(th), np.sin(th)
        pos, neg, zero = [], [], []
        for x in (rec.v[:n][:, self.bus_nodes], rec.i[:n].reshape(n, -1, 3)):  # rows, triplets, 3
            d = (2 / 3) * np.einsum("rbp,rp->rb", x, cos)
            q = -(2 / 3) * np.einsum("rbp,rp->rb", x, sin)
            pos.append(d + 1j * q)
            neg.append(d - 1j * q)
            zero.append(x.mean(axis=2))  # the zero sequence, which does not turn
        rest = zero + [rec.ux[:n].reshape(n, -1), rec.ix[:n].reshape(n, -1), rec.fz[:n].reshape(n, -1)]
        return np.concatenate(pos + neg + rest, axis=1)[-steps:]

    def groups(self) -> tuple[slice, slice, slice]:
        """The columns of :meth:`read`'s channels: the space vectors d + jq, their
        counterparts d − jq, and the rest (zero sequences, unit states)."""
        m = self.bus_nodes.shape[0] + self.branch_rows.shape[0]
        return slice(0, m), slice(m, 2 * m), slice(2 * m, None)
