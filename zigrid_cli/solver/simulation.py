"""Python driver of the compiled loop: state, topology, factorisation cache, blocks.

Numerical choices made here:

- Integration: trapezoidal rule (Dommel), fixed step ``dt``; the step after every
  topology change is two backward-Euler half steps (critical damping adjustment).
- Build once: the network is assembled first (solver/assembly.py: merge and fold,
  coefficients, line buffers, steady state), then the units are packed and
  initialised from it, then the recorder; the network is not revisited.
- Start: ``"steady"`` sets every branch state from the discrete periodic steady state
  (:mod:`zigrid_cli.network.phasor`) and every unit at equilibrium with it, so a run
  with no event is flat from the first step; ``"zero"`` starts de-energised, the
  sources switching on at t = 0 (the first step is then damped as after any
  switching).
- Events at their exact time: :meth:`advance_to` a time between two steps takes one
  shortened trapezoidal step to it (with its own factorisation), and the step grid
  continues from there; times within 1e-9 dt of a step are on it.
- Topology: a factorisation is cached per switch state (and step size), so
  reclosing into a known state costs no inversion.
- Work: parallel branches that are one companion branch are merged, and a machine
  behind its bus's one series branch (its step-up transformer) is folded with it,
  the bus out of the network matrix (:mod:`zigrid_cli.network.merge`); switches,
  sources and recorded branches stay apart.
- Bergeron lines: ring buffers sized and filled in solver/assembly.py.
- Time: ``t = t_base + k dt`` with an integer step count since the last shortened
  step, never an accumulated sum, so the same input gives the same output bit for bit.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from zigrid_cli import interrupt
from zigrid_cli.errors import SimulationError
from zigrid_cli.inverters import layout as IL
from zigrid_cli.inverters.converter import CONVERTERS
from zigrid_cli.inverters.unit import IbrUnit, init_inverters, pack_inverters
from zigrid_cli.machines import layout as ML
from zigrid_cli.machines.unit import SgUnit, choose_evaluation, init_units, pack_units
from zigrid_cli.network import columns as C
from zigrid_cli.network.builder import Network
from zigrid_cli.network.factor import Factor, factorise
from zigrid_cli.solver import kernel as K
from zigrid_cli.solver import substep as SS
from zigrid_cli.solver.assembly import RING_MARGIN, SubstepPlan, assemble, step_coefficients

#: Node voltage (per unit, instantaneous) beyond which a run is declared diverged.
V_DIVERGED_PU = 10.0
#: Steps per call of the compiled kernel when nothing else stops it earlier. The
#: calls end on a fixed grid of steps (multiples of BLOCK_STEPS counted from the
#: last shortened step), never where a caller happened to stop: the kernel takes
#: its step times as ``t0 + s dt`` from the call's start ``t0``, which rounds
#: differently from another start (a few 1e-17 s, enough to change the last bits
#: of every result), and it looks for divergence at the end of each call. A caller
#: that stops only on this grid (:meth:`Simulation.block_time`; the progress chunks
#: of ``run_study``) gets the same result bit for bit however it chunks the run.
#: 20 000 steps: short enough in wall time for a progress display to be redrawn
#: often, long enough that a call's own cost is negligible (docs/benchmarks.md).
BLOCK_STEPS = 20_000
#: Event times closer than this fraction of a step to a step boundary are on it
#: (rounding of t = k dt reaches 1e-9 dt at 10 s and 1 us; a step of 1e-4 dt
#: would be an ill-conditioned factorisation for no gain in timing).
ON_GRID = 1e-4
#: Recorder rows kept beyond t_max / (dt * every), for shortened steps.
ROW_MARGIN = 1000


class Simulation:
    """One EMT run of a :class:`Network` with step ``dt`` (seconds)."""

    def __init__(
        self,
        net: Network,
        dt: float,
        *,
        t_max: float,
        start: str = "steady",
        record_every: int = 1,
        record_branches: Sequence[str] = (),
        vmax: float = V_DIVERGED_PU,
        damp_switching: bool = True,
        units: Sequence[SgUnit] = (),
        inverters: Sequence[IbrUnit] = (),
        s_base_mva: float = 100.0,
        fold_units: bool = True,
        substep: tuple[int, Sequence[str]] | None = None,
        substep_nodes: tuple[int, Sequence[int]] | None = None,
    ) -> None:
        """``fold_units``: each synchronous machine behind its bus's one series branch
        folded with it (network/merge.py; False keeps every bus in the matrix, the same
        results to rounding, slower: what tests compare the folding with).
        ``substep``: ``(k, units)``, the inverter units that run in a substep of
        ``dt / k`` behind their interface links (solver/substep.py; the network built
        with them, solver/grid_network.py); ``substep_nodes``: ``(k, nodes)``, the nodes
        of a substep given directly (a network of its own, without units)."""
        if not dt > 0:
            raise ValueError("dt must be > 0")
        self.net = net
        self.dt = float(dt)
        self.omega = 2 * math.pi * net.frequency_hz
        self.vmax = vmax
        #: critical damping adjustment after topology changes (off only to show why it is on)
        self.damp_switching = damp_switching
        self.t_base = 0.0
        self.k = 0  # steps since t_base
        self.k_total = 0
        self.cda = 0
        self.status = "running"
        self.units = list(units)
        self.inverters = list(inverters)
        self.closed = net.switch_closed0.copy()
        self._factors: dict[tuple, Factor] = {}
        self._coef_cache: dict[float, np.ndarray] = {}
        self._watch: list[tuple[tuple[str, ...], Callable[[], None]]] = []
        n = net.n_nodes
        idx = np.array([net.branch(b) for b in record_branches], dtype=np.int64)
        if start not in ("steady", "zero"):
            raise ValueError(f"start must be 'steady' or 'zero', got {start!r}")
        if start == "zero" and (self.units or self.inverters):
            raise SimulationError("a de-energised start is for networks without units")
        # what the units need of the network, said before it is assembled (solver/assembly.py):
        # a cascaded inverter measures its filter capacitor's own current: keep it unmerged
        # the cascaded loops and the current limits are compiled in only when a unit has them
        cascaded = [u for u in self.inverters if u.params.needs_inner_stage]
        apart = set(idx.tolist()) | {k for u in cascaded for k in u.caps}
        # each machine behind its step-up transformer: one computational branch, its bus out of the
        # matrix; a recorded machine current is the folded row's own, so recording does not stop it
        fold = [u.branches for u in self.units] if fold_units else []
        self.subplan: SubstepPlan | None = None
        fast: frozenset[str] = frozenset()
        if substep is not None:
            k, names = substep
            fast = frozenset(names)
            missing = fast - {u.name for u in self.inverters}
            if missing or int(k) < 1:
                raise SimulationError(f"substep: {', '.join(sorted(missing)) or 'k < 1'}: only inverter units, k >= 1")
            self.subplan = SubstepPlan.of(net, int(k), [n for u in self.inverters if u.name in fast for n in u.nodes])
        elif substep_nodes is not None:
            self.subplan = SubstepPlan.of(net, int(substep_nodes[0]), substep_nodes[1])
        asm = assemble(net, self.dt, keep_apart=apart, fold=fold, steady=start == "steady", sub=self.subplan)
        self._coef_cache[self.dt] = asm.nominal
        self.plan, self.br, self.emf, self.sw = asm.plan, asm.br, asm.emf, asm.sw
        self.tw, self.fl, self.v = asm.tw, asm.fl, asm.v
        cmap = self.plan.comp_of
        d = self.br.d
        # the units, packed and initialised from the assembled network's steady state
        self.un = pack_units(self.units, cmap, s_base_mva, self.dt)
        self.iv = pack_inverters(self.inverters, cmap, s_base_mva, self.dt,
                                 (self.dt / self.subplan.k, fast) if self.subplan is not None else None)
        self.sub_br, self.link = asm.sub_br, asm.link
        self.sub: SS.Substep | None = None  # set with the factorisation (_refactor)
        none = np.zeros(0, np.int64)
        self.sub_cap = K.Capture(np.array([np.inf]), np.zeros(0), np.zeros((0, 0)), none, none, none,
                                 np.zeros(1, np.int64))
        # None for a family without units: the time loop is then compiled without their code
        self._un = self.un if self.units else None
        self._iv = self.iv if self.inverters else None
        self.casc = None  # None: numba compiles the time loop without the cascaded inner control
        # None: every inverter on the kernel's fast path (averaged, controlled every step, ideal DC)
        self.conv = np.zeros(1) if any(u.params.needs_converter_stage for u in self.inverters) else None
        if cascaded:
            self.casc = np.array([[cmap[k] for k in u.caps] if u.caps else [-1, -1, -1] for u in self.inverters],
                                 dtype=np.int64).reshape(len(self.inverters), 3)
        self._unit_of_device = {f"UNIT {u.name}": m for m, u in enumerate(self.units)}
        self._ibr_of_device = {f"UNIT {u.name}": m for m, u in enumerate(self.inverters)}
        self.unit_hlambda = np.zeros(len(self.units))  # h |lambda|max per unit (choose_evaluation)
        ss = asm.steady
        if ss is not None:
            init_units(self.units, self.un, [-ss.i[u.branches[0]] for u in self.units], [ss.v[u.nodes[0]] for u in self.units],
                       s_base_mva)
            if self.units:
                self.unit_hlambda = choose_evaluation(self.un, self.dt, self.omega)
            init_inverters(self.inverters, self.iv, [-ss.i[u.branches[0]] for u in self.inverters],
                           [ss.v[u.nodes[0]] for u in self.inverters],
                           [complex(ss.i[u.caps[0]]) if u.caps else 0j for u in self.inverters], self.omega)
            for m in range(len(self.inverters)):  # leg currents out of the bridge at t = 0
                self.iv.B[m, [IL.IL_A, IL.IL_B, IL.IL_C]] = -d[self.iv.br[m], C.I]
        else:
            self.cda = 1 if damp_switching else 0
        self.sw.i_last[:] = d[self.sw.branch, C.I]

        self.t_max = float(t_max)
        rows = int(math.floor(t_max / self.dt / record_every + 1e-9)) + 2 + ROW_MARGIN
        self._rec_names = list(record_branches)
        nu, ni = len(self.units), len(self.inverters)
        # the bus nodes' running integrals (kernel.Record's vi, advance's acc): over the nodes up
        # to the last bus node (the grid's buses are its first nodes, solver/grid_network.py),
        # in a run with a switching bridge (whose ripple the output rate would alias; without
        # one, nothing sits at its multiples: the samples are the measurement, as they were)
        pwm = any(getattr(CONVERTERS.entry(u.params.model).module, "PWM", False) for u in self.inverters)
        pwm = pwm or self.subplan is not None  # (a substep's link sums its end's integral anyway)
        n_acc = 1 + max((x for b in net.bus_nodes.values() for x in b), default=-1) if pwm else 0
        self.acc = np.zeros(n_acc) if pwm else None
        self.rec = K.Record(
            int(record_every), np.zeros(rows), np.zeros((rows, n)), np.zeros((rows, idx.size)), cmap[idx],
            np.zeros((rows, nu, ML.N_STATE)), np.zeros((rows, nu, ML.N_ALG)),
            np.zeros((rows, ni, IL.N_STATE)), np.zeros((rows, ni, IL.N_ALG)),
            np.zeros((rows,) + (self.fl.zs.shape if self.fl is not None else (0, 0))), np.zeros(1, np.int64),
            np.zeros((rows, n_acc)),
        )
        #: the start's node phasors (the box means' first row, bus_v_mean), None for a de-energised start
        self._v0 = asm.steady.v.copy() if asm.steady is not None else None
        self.rec.v[0] = self.v[:n]
        self.rec.i[0] = d[cmap[idx], C.I]
        self.rec.ux[0] = self.un.X
        self.rec.ua[0] = self.un.A
        self.rec.ix[0] = self.iv.Y
        self.rec.ia[0] = self.iv.B
        if self.fl is not None:
            self.rec.fz[0] = self.fl.zs
        self.rec.row[0] = 1
        none = np.zeros(0, np.int64)
        self.cap = K.Capture(np.array([np.inf]), np.zeros(0), np.zeros((0, 0)), none, none, none, np.zeros(1, np.int64))
        self.events: list[tuple[float, str]] = []
        self._cap_of: dict[int, tuple[int, int, int]] = {}
        self._cap_from = math.inf
        self._refactor(self.dt)

    # -- topology
    def _nominal(self, h: float) -> np.ndarray:
        c = self._coef_cache.get(h)
        if c is None:
            c = step_coefficients(self.net, h, self.subplan)
            self._coef_cache[h] = c
        return c

    def _coef(self, h: float) -> np.ndarray:
        coef = self._nominal(h).copy()
        coef[self.net.switch_branch[self.closed == 0]] = 0.0
        return coef

    def _refactor(self, h: float) -> None:
        key = (h,) + tuple(int(x) for x in self.closed)
        coef = self._coef(h)
        ccoef = self.plan.coefficients(coef)
        self.br.d[:, [C.G, C.A_TR, C.B_TR, C.A_BE, C.B_BE]] = ccoef
        self.br.s[:, : C.S_N_COEF] = self.plan.section_coefficients(coef)
        fac = self._factors.get(key)
        sp = self.subplan
        if fac is None:
            g = coef[:, 0].copy()
            p = self.plan
            g[p.fold_machine] = 0.0
            g[p.fold_partner] = 0.0
            fold = (p.fold_node, p.f[: p.n_fold], p.wf[: p.n_fold] ** 2 * ccoef[: p.n_fold, 0])
            if sp is None:
                fac = factorise(self.net, g, fold=fold)
            else:  # the two rates apart: no branch joins them (solver/substep.py)
                main = np.setdiff1d(np.arange(self.net.n_nodes), sp.nodes)
                fac = (factorise(self.net, g, fold=fold, nodes=main), factorise(self.net, g, nodes=sp.nodes))
            self._factors[key] = fac
        n1 = self.net.n_nodes + 1
        if sp is None:
            self.factor = fac
        else:
            self.factor, sub_fac = fac
            self.sub = SS.Substep(np.array([sp.k], np.int64), self.sub_br,
                                  K.Solve(*sub_fac.solve_args(np.zeros(n1), self.v)), self.link, self.br.d,
                                  self.plan.f, self.sub_cap)
        # work: the gathered right-hand sides (and, for a sparse LU, its solution vector)
        self.sol = K.Solve(*self.factor.solve_args(np.zeros(n1), self.v))

    def _set_poles(self, poles: np.ndarray, closed: int) -> None:
        self.closed[poles] = closed
        if closed == 0:
            self.br.d[self.sw.branch[poles], C.I] = 0.0
        self._refactor(self.dt)
        self.cda = 1 if self.damp_switching else 0
        self._after_switching()

    def _after_switching(self) -> None:
        for dev, m in self._unit_of_device.items():
            if self.un.A[m, ML.IN_SERVICE] and np.all(self.closed[self.net.devices[dev]] == 0):
                self.un.A[m, ML.IN_SERVICE] = 0.0
                # its states frozen: the kernel's state loops run over every unit, and
                # zero derivatives leave them as they are (machines/kernel.py)
                for a in (self.un.F, self.un.FP, self.un.W):
                    a[m] = 0.0
                self.events.append((self.time, f"{dev}: out of service"))
        for dev, m in self._ibr_of_device.items():
            if self.iv.B[m, IL.ON] and np.all(self.closed[self.net.devices[dev]] == 0):
                self.iv.B[m, IL.ON] = 0.0
                self.events.append((self.time, f"{dev}: out of service"))
        ready = [w for w in self._watch if all(np.all(self.closed[self.net.devices[d]] == 0) for d in w[0])]
        # Taken off the list before they run: an action may switch again.
        self._watch = [w for w in self._watch if w not in ready]
        for _, action in ready:
            action()

    def when_open(self, devices: Sequence[str], action: Callable[[], None]) -> None:
        """Call ``action`` once every pole of ``devices`` is open (a fault's arc is
        extinguished when the last breaker pole of its line opens)."""
        for d in devices:
            self._poles(d)
        self._watch.append((tuple(devices), action))
        self._after_switching()

    def _poles(self, device: str) -> np.ndarray:
        try:
            return self.net.devices[device]
        except KeyError:
            raise SimulationError(f"no switching device {device!r} in the network") from None

    def open(self, device: str, immediate: bool = False) -> None:
        """Order a device open: each pole at its next current zero, or all at once."""
        poles = self._poles(device)
        self.events.append((self.time, f"{device}: open order" + (" (immediate)" if immediate else "")))
        if immediate:
            self.sw.pending[poles] = 0
            self._set_poles(poles, 0)
            self.events.append((self.time, f"{device}: all poles open"))
        else:
            live = poles[self.closed[poles] == 1]
            self.sw.pending[live] = 1
            self.sw.i_last[live] = self.br.d[self.sw.branch[live], C.I]
            if live.size == 0:
                self._after_switching()

    def turn_source(self, name: str, dphi_rad: float) -> None:
        """A phase jump of the ideal source ``name`` (its EMFs ``name.a``, ``.b``, ``.c``):
        their phasors turned by ``dphi_rad`` from now on (the EMF steps; the current
        through its series inductance does not)."""
        net = self.net
        sine = np.flatnonzero((net.src >= 0) & ~np.isin(net.src, np.flatnonzero(net.emf_driven)))  # the Emfs' order
        turn = complex(math.cos(dphi_rad), math.sin(dphi_rad))
        hit = [j for j, k in enumerate(sine) if net.branch_names[k].startswith(f"{name}.")]
        if not hit:
            raise SimulationError(f"no ideal source {name!r} in the network")
        for j in hit:
            e = complex(self.emf.ec[j], self.emf.es[j]) * turn
            self.emf.ec[j], self.emf.es[j] = e.real, e.imag
        self.events.append((self.time, f"source {name}: phase jump {math.degrees(dphi_rad):+.3f} deg"))

    def set_power_reference(self, unit: str, p_pu: float) -> None:
        """An inverter's active-power reference P_ref from now on (pu of its rating): what
        its control law holds or droops about (grid-following: its P order's target)."""
        m = next((k for k, u in enumerate(self.inverters) if u.name == unit), None)
        if m is None:
            raise SimulationError(f"no inverter {unit!r} in the network")
        self.iv.Q[m, IL.PREF] = p_pu
        self.events.append((self.time, f"unit {unit}: P_ref {p_pu * self.inverters[m].params.p_max_mw:.3f} MW"))

    def close(self, device: str) -> None:
        if device in self._unit_of_device or device in self._ibr_of_device:
            raise SimulationError(f"{device}: closing a unit's breaker again (resynchronising) is not modelled")
        poles = self._poles(device)
        self.sw.pending[poles] = 0
        self._set_poles(poles, 1)
        self.events.append((self.time, f"{device}: closed"))

    # -- time
    @property
    def time(self) -> float:
        return self.t_base + self.k * self.dt

    def _run(self, n: int, h: float) -> None:
        """Up to ``n`` steps of ``h``, stopping to open poles that reached a zero."""
        left = n
        while left > 0 and self.status == "running":
            interrupt.check()  # a stop whose KeyboardInterrupt was dropped (zigrid_cli/interrupt.py)
            t0 = self.t_base + self.k * self.dt if h == self.dt else self.time
            # to the next point of the block grid at most (BLOCK_STEPS: why)
            block = BLOCK_STEPS - self.k % BLOCK_STEPS if h == self.dt else left
            done, status, self.cda = K.advance(
                t0, self.k_total, min(left, block), h, self.omega, self.cda, self.vmax,
                self.br, self.emf, self._un, self._iv, self.sw, self.sol, self.rec, self.cap, self.casc, self.conv,
                self.tw, self.fl, self.sub, self.acc,
            )
            left -= done
            self.k_total += done
            if h == self.dt:
                self.k += done
            if status == K.STATUS_SWITCH:
                fired = np.flatnonzero(self.sw.fired)
                self.sw.fired[fired] = 0
                self.sw.pending[fired] = 0
                t_now = t0 + done * h
                for p in fired:
                    name = self.net.branch_names[self.net.switch_branch[p]]
                    self.events.append((t_now, f"{name}: pole open at current zero"))
                if h != self.dt:
                    self.t_base, self.k = t_now, 0
                self._set_poles(fired, 0)
                if h != self.dt:
                    return
            elif status == K.STATUS_DIVERGED:
                self.status = "diverged"
            if self.rec.row[0] >= self.rec.t.size:
                raise SimulationError("the recorder is full (more shortened steps than it was sized for)")
            if self.link is not None and (self.link.hm[1] > 0 or self.link.hs[1] > 0):
                raise SimulationError(
                    f"a substep interface's history buffer overflowed at t = {self.time:.6f} s: more than {RING_MARGIN} "
                    "shortened steps within one main step")
            if self.tw is not None and self.tw.head[1] > 0:
                raise SimulationError(
                    f"a Bergeron line's history buffer overflowed at t = {self.time:.6f} s: more than {RING_MARGIN} "
                    "shortened steps within one travel time (switchings closer than the buffer allows)")

    def advance_to(self, t: float) -> None:
        """Step to time ``t`` exactly (a shortened last step if it is off the grid)."""
        if t > self.t_max * (1 + 1e-12) + ON_GRID * self.dt:
            raise ValueError(f"advance_to({t:g}) is past t_max = {self.t_max:g} s that the recorder was sized for")
        steps = (t - self.t_base) / self.dt
        k_end = int(math.floor(steps + ON_GRID))
        if k_end > self.k:
            self._run(k_end - self.k, self.dt)
        rest = t - self.time
        if self.status == "running" and rest > ON_GRID * self.dt and self.k == k_end:
            self._refactor(rest)
            t_start = self.time
            self._run(1, rest)
            self.t_base, self.k = t_start + rest, 0
            self._refactor(self.dt)

    def block_time(self, n_blocks: int) -> float:
        """Time (s) of the ``n_blocks``-th point of the block grid after the present
        step (BLOCK_STEPS): stopping there with :meth:`advance_to` changes nothing in
        the result."""
        k = (self.k // BLOCK_STEPS + n_blocks) * BLOCK_STEPS
        return self.t_base + k * self.dt

    def capture(self, t_from: float, nodes: Sequence[int], branches: Sequence[int], emfs: Sequence[int] = ()) -> None:
        """Record the voltages of ``nodes``, the currents of (unmerged) original
        ``branches`` and the EMFs of the source branches ``emfs`` at every step from
        ``t_from`` to ``t_max``."""
        rows = int(math.ceil((self.t_max - t_from) / self.dt)) + 2 + ROW_MARGIN
        comp = np.array([self._own(k) for k in branches], dtype=np.int64)
        ecomp = np.array([self._own(k) for k in emfs], dtype=np.int64)
        n = len(nodes) + comp.size + ecomp.size
        self.cap = K.Capture(np.array([t_from]), np.zeros(rows), np.zeros((rows, n)),
                             np.array(nodes, dtype=np.int64), comp, ecomp, np.zeros(1, np.int64))

    def capture_inverters(self, t_from: float, substep_from: float | None = None) -> None:
        """Capture every inverter's bus voltages, bridge currents and bridge EMFs from
        ``t_from`` on, each at its own step (a substep unit's at every substep, from
        ``substep_from`` on if that is earlier: the substep's waveforms)."""
        fast = [m for m, u in enumerate(self.inverters) if self.iv.Q[m, IL.RATE] == 1.0]
        slow = [m for m in range(len(self.inverters)) if m not in fast]
        inv = self.inverters
        self.capture(t_from, [n for m in slow for n in inv[m].nodes], [k for m in slow for k in inv[m].branches],
                     [k for m in slow for k in inv[m].branches])
        self._cap_of = {m: (0, j, len(slow)) for j, m in enumerate(slow)}
        self._cap_from = t_from
        if fast:
            hs = self.dt / self.subplan.k
            s_from = t_from if substep_from is None else min(t_from, substep_from)
            rows = int(math.ceil((self.t_max - s_from) / hs)) + 2 + ROW_MARGIN * self.subplan.k
            br = np.array([self._own(k) for m in fast for k in inv[m].branches], dtype=np.int64)
            nodes = np.array([n for m in fast for n in inv[m].nodes], dtype=np.int64)
            self.sub_cap = K.Capture(np.array([s_from]), np.zeros(rows), np.zeros((rows, 9 * len(fast))), nodes, br,
                                     br.copy(), np.zeros(1, np.int64))
            self.sub = self.sub._replace(cap=self.sub_cap)
            self._cap_of.update({m: (1, j, len(fast)) for j, m in enumerate(fast)})

    def captured_inverter(self, m: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(times, bus voltages, bridge currents, bridge EMFs) of inverter ``m``'s capture
        (:meth:`capture_inverters`), each (rows, 3); the currents as the bridge branch's
        (bus to ground)."""
        if m not in self._cap_of:
            e = np.zeros((0, 3))
            return np.zeros(0), e, e, e
        which, j, n = self._cap_of[m]
        cap = self.cap if which == 0 else self.sub_cap
        r = int(cap.row[0])
        t = cap.t[:r]
        # the window asked for (a substep capture may start earlier, for its waveforms)
        r0 = int(np.searchsorted(t, self._cap_from - 1e-9 * self.dt)) if which == 1 else 0
        x = cap.x[r0:r]
        return (t[r0:], x[:, 3 * j: 3 * j + 3], x[:, 3 * n + 3 * j: 3 * n + 3 * j + 3],
                x[:, 6 * n + 3 * j: 6 * n + 3 * j + 3])

    def substep_waveforms(self) -> tuple[np.ndarray, dict[str, tuple[np.ndarray, np.ndarray]]]:
        """(times, per substep unit its bus voltages and its bridge currents into the bus,
        each (rows, 3), system per unit) of the substep's capture, every row it holds."""
        out: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        r = int(self.sub_cap.row[0])
        for m, (which, j, n) in self._cap_of.items():
            if which == 1:
                x = self.sub_cap.x[:r]
                out[self.inverters[m].name] = (x[:, 3 * j: 3 * j + 3], -x[:, 3 * n + 3 * j: 3 * n + 3 * j + 3])
        return self.sub_cap.t[:r], out

    def captured(self) -> tuple[np.ndarray, np.ndarray]:
        """(times, channels) of the capture window: the nodes' voltages, the branches'
        currents, then the EMFs."""
        r = int(self.cap.row[0])
        return self.cap.t[:r], self.cap.x[:r]

    # -- results
    @property
    def n_rows(self) -> int:
        return int(self.rec.row[0])

    def t(self) -> np.ndarray:
        return self.rec.t[: self.n_rows]

    def node_v(self, name: str) -> np.ndarray:
        return self.rec.v[: self.n_rows, self.net.node(name)]

    def bus_v(self, bus: int) -> np.ndarray:
        """Recorded phase voltages of a bus, shape (rows, 3)."""
        return self.rec.v[: self.n_rows, list(self.net.bus_nodes[bus])]

    def bus_v_mean(self, bus: int, rows: slice = slice(None)) -> np.ndarray:
        """The phase voltages of a bus averaged over each interval between the recorded
        rows ``rows`` (of the recorder's), shape (rows, 3), their fundamental's gain
        divided out: what the bus measurements read (``positive_sequence_rms``, the
        PLL), free of the components that sampling at the rows would alias onto the
        fundamental (a switching bridge's ripple at multiples of the output rate).

        Each node's mean is of its values at its own steps (the substep's at a substep
        node) over the interval ``T``; N = T/h samples of a sinusoid at the rated
        frequency average to it times ``G = sin(N w h / 2) / (N sin(w h / 2))`` behind a
        lag of ``(T - h)/2``: divided by ``|G|``, the lag left (half an output interval).
        The first row is that of the start's steady state over the first interval."""
        idx = list(self.net.bus_nodes[bus])
        n = self.n_rows
        t = self.rec.t[:n][rows]
        if self.acc is None or t.size < 2:  # a run without switching: the samples themselves
            return self.rec.v[:n][rows][:, idx]
        vi = self.rec.vi[:n][rows][:, idx]
        T = np.diff(t)
        h = np.array([self.dt / self.subplan.k if self.subplan is not None and x in set(self.subplan.nodes.tolist())
                      else self.dt for x in idx])
        w = self.omega

        def gain(T: np.ndarray) -> np.ndarray:
            N = T[:, None] / h[None, :]
            return np.sin(0.5 * N * w * h) / (N * np.sin(0.5 * w * h))

        out = np.empty_like(vi)
        out[1:] = np.diff(vi, axis=0) / T[:, None] / gain(T)
        if self._v0 is not None:  # the start's steady state, behind the same lag
            lag = 0.5 * (T[0] - h)
            out[0] = (self._v0[idx] * np.exp(1j * w * (t[0] - lag))).real
        else:
            out[0] = self.rec.v[:n][rows][0, idx]
        return out

    def node_v_row(self, r: int) -> np.ndarray:
        """Every node's voltage at recorded row ``r`` as the bus measurements read it: in a
        run with a switching bridge, the bus nodes' means over the interval before the row
        (:meth:`bus_v_mean`, a row at a time: what the relays sample); otherwise, and for
        the other nodes, the row's own values."""
        v = self.rec.v[r].copy()
        if self.acc is None or r == 0:
            return v
        T = float(self.rec.t[r] - self.rec.t[r - 1])
        n = self.acc.size
        h = np.full(n, self.dt)
        if self.subplan is not None:
            h[self.subplan.nodes] = self.dt / self.subplan.k
        N = T / h
        g = np.sin(0.5 * N * self.omega * h) / (N * np.sin(0.5 * self.omega * h))
        v[:n] = (self.rec.vi[r] - self.rec.vi[r - 1]) / T / g
        return v

    def branch_i(self, name: str) -> np.ndarray:
        """Recorded current of a branch named in ``record_branches``."""
        return self.rec.i[: self.n_rows, self._rec_names.index(name)]

    def unit_state(self, name: str, col: int) -> np.ndarray:
        m = [u.name for u in self.units].index(name)
        return self.rec.ux[: self.n_rows, m, col]

    def unit_alg(self, name: str, col: int) -> np.ndarray:
        m = [u.name for u in self.units].index(name)
        return self.rec.ua[: self.n_rows, m, col]

    def inverter_state(self, name: str, col: int) -> np.ndarray:
        m = [u.name for u in self.inverters].index(name)
        return self.rec.ix[: self.n_rows, m, col]

    def inverter_alg(self, name: str, col: int) -> np.ndarray:
        m = [u.name for u in self.inverters].index(name)
        return self.rec.ia[: self.n_rows, m, col]

    def _folded(self, k: int) -> int | None:
        """The row of a machine branch folded with its transformer, or None."""
        c = int(self.plan.comp_of[k])
        return c if c < self.plan.n_fold and int(self.plan.fold_machine[c]) == k else None

    def _own(self, k: int) -> int:
        """The computational row of original branch ``k``, whose current (and EMF) are
        its own: an unmerged branch, or a machine folded with its transformer."""
        c = int(self.plan.comp_of[k])
        if self._folded(k) is not None:
            return c
        if c < self.plan.n_fold:
            raise ValueError(f"branch {self.net.branch_names[k]!r} is folded with a machine's (network/merge.py); "
                             "a Simulation with fold_units=False keeps it apart")
        if np.count_nonzero(self.plan.comp_of == c) != 1:
            raise ValueError(f"branch {self.net.branch_names[k]!r} is merged with others; record it to keep it apart")
        return c

    def branch_state(self, k: int) -> tuple[float, float]:
        """Present current and element voltage of (unmerged) original branch ``k``."""
        c = self._own(k)
        u = self.br.d[c, C.U]
        if self._folded(k) is not None:  # the row's voltage less the transformer's section
            u = u - self.br.s[c, C.S_UT]
        return float(self.br.d[c, C.I]), float(u)

    def set_branch_state(self, k: int, i: float, u: float) -> None:
        """Set an initial condition of (unmerged) original branch ``k`` before running."""
        if self._folded(k) is not None:
            raise ValueError(f"branch {self.net.branch_names[k]!r} is folded with its transformer: "
                             "its state is the unit's, set at the start")
        c = self._own(k)
        self.br.d[c, C.I] = i
        self.br.d[c, C.U] = u
