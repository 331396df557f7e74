"""Collect nodes and primitive branches, then freeze them into flat arrays.

Sign conventions: a branch's current ``i`` flows from node ``f`` to node ``t``
through the element; its element voltage is ``u = w_f v_f + w_t v_t - e`` where
``e`` is the series EMF (zero unless the branch drives a source). With the default
weights ``(1, -1)`` that is ``v_f - v_t - e``. Node ``-1`` is ground. A winding of a
transformer with a delta side (components/transformer.py) has a third terminal
``x`` of weight ``w_x``: ``u = w_f v_f + w_t v_t + w_x v_x``, its current entering
each terminal times that terminal's weight (a rank-one stamp ``g w w^T`` over three
nodes, as the two-terminal one over two).

Switches (breaker poles, fault contacts) are branches whose companion row is
zeroed while they are open: an open switch carries exactly no current and adds
nothing to the conductance matrix.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from zigrid_cli.network.companion import KIND_C, KIND_L, KIND_R, KIND_RL
from zigrid_cli.network.interface import InterfaceLink, end_conductance

GROUND = -1
PHASES = ("a", "b", "c")


@dataclass(frozen=True)
class Branch:
    kind: int
    f: int
    t: int
    r: float = 0.0
    l: float = 0.0
    c: float = 0.0
    wf: float = 1.0
    wt: float = -1.0
    src: int = -1
    name: str = ""
    x: int = GROUND  # a third terminal (GROUND: none)
    wx: float = 0.0


@dataclass(frozen=True)
class AngleFollower:
    """A three-phase EMF (driven sources ``src``, phases a, b, c) whose angle follows
    the angle of the voltage at ``nodes`` through a lag of ``t_follow_s``
    (network/follower.py); ``emf`` its phase-a phasor at the start, ``v_angle_rad``
    the voltage angle it starts from; ``zip``: empty, or a ZIP load's parameters
    (the columns Z_V0 .. Z_NQ of network/follower.py), whose EMF magnitude is set
    from the filtered bus voltage and frequency too."""

    name: str
    src: tuple[int, int, int]
    nodes: tuple[int, int, int]
    emf: complex
    v_angle_rad: float
    t_follow_s: float
    zip: tuple[float, ...] = ()
    #: an induction motor's parameters (the columns M_RS .. M_IT2 of network/follower.py):
    #: its EMF is its state E' or E'' (components/motor_load.py), it does not follow
    #: (t_follow_s inf); ``motor_e1``: its E' at the start, ``motor_s0``: its slip,
    #: ``motor_rating``: its rating (system pu)
    motor: tuple[float, ...] = ()
    motor_e1: complex = 0j
    motor_s0: float = 0.0
    motor_rating: float = 0.0


@dataclass(frozen=True)
class TravellingWave:
    """One phase of a Bergeron line (network/bergeron.py) between nodes ``k`` and
    ``m``: surge impedance ``zc``, total series resistance ``r`` (lumped R/4, R/2,
    R/4), travel time ``tau`` (s). Its conductances ``1/(zc + r/4)`` to ground are
    ordinary resistor branches; the history sources live in the kernel's ring
    buffers. ``line``: the grid line it comes from (for messages)."""

    name: str
    k: int
    m: int
    zc: float
    r: float
    tau: float
    line: str = ""
    field: str = ""  # where the grid file asks for it (lines[i].model), for messages


@dataclass
class Network:
    """Frozen network: flat arrays the compiled kernel consumes, plus names for people."""

    node_names: list[str]
    kind: np.ndarray
    f: np.ndarray
    t: np.ndarray
    wf: np.ndarray
    wt: np.ndarray
    r: np.ndarray
    l: np.ndarray
    c: np.ndarray
    src: np.ndarray
    branch_names: list[str]
    emf: np.ndarray  # complex phasor of each EMF (amplitude, peak), one per source phase
    emf_names: list[str]
    emf_driven: np.ndarray  # True: a unit model writes this EMF every step (its phasor is the initial one)
    switch_branch: np.ndarray
    switch_closed0: np.ndarray  # initial state of each switch (1 closed)
    devices: dict[str, np.ndarray]  # device name -> its switch indices
    groups: dict[str, np.ndarray]  # component name -> its branch indices
    bus_nodes: dict[int, tuple[int, int, int]]
    frequency_hz: float
    #: Bergeron line phases (empty: the kernel is compiled without their stage)
    travelling: list[TravellingWave] = field(default_factory=list)
    #: EMFs that follow a bus voltage's angle (empty: compiled without their stage)
    followers: list[AngleFollower] = field(default_factory=list)
    #: each branch's third terminal (-1: none) and its weight (0 without one)
    x: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    wx: np.ndarray = field(default_factory=lambda: np.zeros(0))
    #: substep interface links, one per phase (network/interface.py; empty: single rate)
    interfaces: list[InterfaceLink] = field(default_factory=list)

    @property
    def n_nodes(self) -> int:
        return len(self.node_names)

    @property
    def n_branches(self) -> int:
        return int(self.kind.size)

    def node(self, name: str) -> int:
        return self.node_names.index(name)

    def branch(self, name: str) -> int:
        return self.branch_names.index(name)


@dataclass
class NetworkBuilder:
    """Mutable collector used by the components' ``build`` methods."""

    frequency_hz: float = 60.0
    node_names: list[str] = field(default_factory=list)
    branches: list[Branch] = field(default_factory=list)
    emf: list[complex] = field(default_factory=list)
    emf_names: list[str] = field(default_factory=list)
    emf_driven: list[bool] = field(default_factory=list)
    switches: list[tuple[int, bool]] = field(default_factory=list)
    devices: dict[str, list[int]] = field(default_factory=dict)
    groups: dict[str, list[int]] = field(default_factory=dict)
    bus_nodes: dict[int, tuple[int, int, int]] = field(default_factory=dict)
    travelling: list[TravellingWave] = field(default_factory=list)
    followers: list[AngleFollower] = field(default_factory=list)
    interfaces: list[InterfaceLink] = field(default_factory=list)

    # -- nodes
    def add_node(self, name: str) -> int:
        if name in self.node_names:
            raise ValueError(f"node {name!r} exists already")
        self.node_names.append(name)
        return len(self.node_names) - 1

    def add_bus(self, bus: int) -> tuple[int, int, int]:
        nodes = tuple(self.add_node(f"bus{bus}.{p}") for p in PHASES)
        self.bus_nodes[bus] = nodes  # type: ignore[assignment]
        return nodes  # type: ignore[return-value]

    def add_phase_nodes(self, prefix: str) -> tuple[int, int, int]:
        return tuple(self.add_node(f"{prefix}.{p}") for p in PHASES)  # type: ignore[return-value]

    # -- branches
    def _add(self, br: Branch, group: str | None) -> int:
        self.branches.append(br)
        k = len(self.branches) - 1
        if group is not None:
            self.groups.setdefault(group, []).append(k)
        return k

    def resistor(self, f: int, t: int, r: float, name: str = "", group: str | None = None) -> int:
        if not r > 0:
            raise ValueError(f"{name or 'resistor'}: resistance must be > 0, got {r}")
        return self._add(Branch(KIND_R, f, t, r=r, name=name), group)

    def inductor(self, f: int, t: int, l: float, name: str = "", group: str | None = None) -> int:
        if not l > 0:
            raise ValueError(f"{name or 'inductor'}: inductance must be > 0, got {l}")
        return self._add(Branch(KIND_L, f, t, l=l, name=name), group)

    def capacitor(self, f: int, t: int, c: float, name: str = "", group: str | None = None) -> int:
        if not c > 0:
            raise ValueError(f"{name or 'capacitor'}: capacitance must be > 0, got {c}")
        return self._add(Branch(KIND_C, f, t, c=c, name=name), group)

    def series_rl(
        self,
        f: int,
        t: int,
        r: float,
        l: float,
        name: str = "",
        group: str | None = None,
        wf: float = 1.0,
        wt: float = -1.0,
        emf: complex | None = None,
        driven: bool = False,
    ) -> int:
        """Series R-L; reduces to an inductor (R = 0) or a resistor (L = 0).

        ``emf``: a series EMF, sinusoidal at the rated frequency with that phasor, or
        (``driven``) written every step by a unit model, starting from that phasor."""
        if r < 0 or l < 0 or (r == 0 and l == 0):
            raise ValueError(f"{name or 'series RL'}: need R >= 0, L >= 0, not both zero")
        kind = KIND_RL if (r > 0 and l > 0) else (KIND_L if l > 0 else KIND_R)
        src = -1
        if emf is not None:
            self.emf.append(complex(emf))
            self.emf_names.append(name)
            self.emf_driven.append(driven)
            src = len(self.emf) - 1
        return self._add(Branch(kind, f, t, r=r, l=l, wf=wf, wt=wt, src=src, name=name), group)

    def winding(self, f: int, t: int, x: int, r: float, l: float, wf: float, wt: float, wx: float,
                name: str = "", group: str | None = None) -> int:
        """A series R-L with three terminals: ``w_f v_f + w_t v_t + w_x v_x = R i + L di/dt``
        (a transformer winding across two nodes of its delta side; no EMF). ``x`` is
        neither ground nor ``f`` or ``t``."""
        if r < 0 or l < 0 or (r == 0 and l == 0):
            raise ValueError(f"{name or 'winding'}: need R >= 0, L >= 0, not both zero")
        if x < 0 or x in (f, t) or wx == 0.0:
            raise ValueError(f"{name or 'winding'}: the third terminal must be a node of its own with a weight")
        kind = KIND_RL if (r > 0 and l > 0) else (KIND_L if l > 0 else KIND_R)
        return self._add(Branch(kind, f, t, r=r, l=l, wf=wf, wt=wt, name=name, x=x, wx=wx), group)

    def travelling_wave(self, k: int, m: int, zc: float, r: float, tau: float, name: str = "",
                        group: str | None = None, line: str = "", field: str = "") -> int:
        """One phase of a Bergeron line between nodes ``k`` and ``m`` (neither ground):
        the two conductances ``1/(zc + r/4)`` to ground as resistors, and the
        element itself; returns its index in ``travelling``."""
        if k < 0 or m < 0 or k == m:
            raise ValueError(f"{name or 'travelling wave'}: needs two distinct nodes, got {k} and {m}")
        if not (zc > 0 and tau > 0 and r >= 0):
            raise ValueError(f"{name or 'travelling wave'}: need Z_c > 0, tau > 0, R >= 0")
        z = zc + r / 4
        self.resistor(k, GROUND, z, name=f"{name}.gk", group=group)
        self.resistor(m, GROUND, z, name=f"{name}.gm", group=group)
        self.travelling.append(TravellingWave(name, k, m, zc, r, tau, line, field))
        return len(self.travelling) - 1

    def interface_link(self, link: InterfaceLink, group: str | None = None) -> int:
        """One phase of a substep interface (network/interface.py): its two end
        conductances to ground as resistors, and the link itself; returns its index in
        ``interfaces``."""
        if link.k < 0 or link.m < 0 or link.k == link.m:
            raise ValueError(f"{link.name}: needs two distinct nodes, got {link.k} and {link.m}")
        if not (link.zc > 0 and link.tau > 0 and link.r >= 0 and link.wk > 0 and link.wm > 0):
            raise ValueError(f"{link.name}: need Z_c > 0, tau > 0, R >= 0 and positive weights")
        gk, gm = end_conductance(link)
        self.resistor(link.k, GROUND, 1.0 / gk, name=f"{link.name}.gk", group=group)
        self.resistor(link.m, GROUND, 1.0 / gm, name=f"{link.name}.gm", group=group)
        self.interfaces.append(link)
        return len(self.interfaces) - 1

    def switch(self, f: int, t: int, r_on: float, closed: bool, device: str, name: str = "") -> int:
        """A switch pole of its own: ``r_on`` while closed, open circuit while open."""
        k = self.resistor(f, t, r_on, name=name, group=device)
        return self.make_switch(k, closed, device)

    def make_switch(self, k: int, closed: bool, device: str) -> int:
        """Put branch ``k`` behind an ideal switch pole (a breaker in series with it,
        with no node between: opening the pole zeroes the branch)."""
        self.switches.append((k, closed))
        self.devices.setdefault(device, []).append(len(self.switches) - 1)
        return k

    def build(self) -> Network:
        b = self.branches
        used = {n for br in b for n in (br.f, br.t, br.x)} - {GROUND}
        dangling = [self.node_names[i] for i in range(len(self.node_names)) if i not in used]
        if dangling:
            raise ValueError(f"nodes with nothing connected: {', '.join(dangling)}")
        return Network(
            node_names=list(self.node_names),
            kind=np.array([x.kind for x in b], dtype=np.int64),
            f=np.array([x.f for x in b], dtype=np.int64),
            t=np.array([x.t for x in b], dtype=np.int64),
            wf=np.array([x.wf for x in b], dtype=float),
            wt=np.array([x.wt for x in b], dtype=float),
            r=np.array([x.r for x in b], dtype=float),
            l=np.array([x.l for x in b], dtype=float),
            c=np.array([x.c for x in b], dtype=float),
            src=np.array([x.src for x in b], dtype=np.int64),
            branch_names=[x.name for x in b],
            emf=np.array(self.emf, dtype=complex),
            emf_names=list(self.emf_names),
            emf_driven=np.array(self.emf_driven, dtype=bool),
            switch_branch=np.array([s[0] for s in self.switches], dtype=np.int64),
            switch_closed0=np.array([1 if s[1] else 0 for s in self.switches], dtype=np.int64),
            devices={k: np.array(v, dtype=np.int64) for k, v in self.devices.items()},
            groups={k: np.array(v, dtype=np.int64) for k, v in self.groups.items()},
            bus_nodes=dict(self.bus_nodes),
            frequency_hz=self.frequency_hz,
            travelling=list(self.travelling),
            followers=list(self.followers),
            interfaces=list(self.interfaces),
            x=np.array([br.x for br in b], dtype=np.int64),
            wx=np.array([br.wx for br in b], dtype=float),
        )
