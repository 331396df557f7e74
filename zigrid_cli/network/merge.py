"""Merge parallel primitive branches into fewer computational branches (exactly).

Branches between the same two nodes with the same weights and the same history
factors ``a`` (trapezoidal and backward Euler) are one companion branch:
``i = sum(i_k)``, ``g = sum(g_k)``, ``b = sum(b_k)``. A resistor (``a = b = 0``) joins
any such group: its current ``g_R u`` is inside the group's ``i``, so the group's
history ``a i + b u`` must take ``a g_R u`` back out: ``b -= a g_R``. This is exact
for both integration rules, because it is the same linear recurrence.

In the 9-bus system the line charging capacitors meeting at a bus node and each
load's R and L become one branch each: 90 branches become 63, and the time loop
does a third less work. Switches, EMF branches and any branch whose own current
is recorded are kept apart. Computational branches are ordered shunts first
(``t`` = ground, ``w_f`` = 1; with an EMF, then without), then plain series
branches, then the rest, so the kernel runs a loop per class with only the
operations that class needs. In a substep run the branches of the substep
(solver/substep.py) come after all the others, in the same classes of their own
(``sub_classes``), so that each rate's rows are one contiguous range.

A synchronous machine's interface branch (an EMF behind R-L, bus to ground) whose
bus has nothing else but one plain series branch (the unit's step-up
transformer) is folded with it into one computational branch from the far node to
ground (``fold``): two branches in series carry one current, so

    i = g_T u_T + h_T = g_M u_M + h_M,   u = u_T + u_M
    =>  i = g u + h,   g = 1/(r_T + r_M),   h = g (r_T h_T + r_M h_M)    (r = 1/g)

exactly, each section keeping its own history (``h_T' = a_T i + b_T u_T``, likewise
M) in a row of its own (network/columns.py, ``S_*``) and the bus voltage recovered
after the solve as ``v_bus = w v_far - u_T``, where ``u_T = w v_far - v_bus`` (``w``
the transformer's off-nominal tap on the far side, 1 without) is the folded row's
``u = w v_far - e`` less the machine's part. The bus drops out of the network matrix:
the 9-bus's 9 nodes per phase become 6, and a dense solve costs the square of its
nodes. Folded rows come first (class -1 below).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from zigrid_cli.network.builder import Network
from zigrid_cli.network.columns import (
    S_AM_BE, S_AM_TR, S_AT_BE, S_AT_TR, S_BM_BE, S_BM_TR, S_BT_BE, S_BT_TR, S_N_COEF, S_RM, S_RT,
)
from zigrid_cli.network.companion import KIND_C, KIND_R


@dataclass(frozen=True)
class MergePlan:
    comp_of: np.ndarray  # original branch -> computational branch
    n_comp: int
    #: class boundaries: computational branches [0, c[0]) are folded pairs (a
    #: machine behind its series branch, from the far node to ground, with an EMF),
    #: [c[0], c[1]) unit-weight shunts to ground with an EMF, [c[1], c[2]) shunts
    #: without, [c[2], c[3]) series branches with weights (1, -1) and no EMF,
    #: [c[3], c[4]) everything else with two terminals, [c[4], n_comp) the branches
    #: with a third terminal (delta windings).
    classes: np.ndarray
    f: np.ndarray
    t: np.ndarray
    wf: np.ndarray
    wt: np.ndarray
    resistive: np.ndarray  # original branch is a plain resistor
    #: the third terminal (``ground`` where none) and its weight (0 where none)
    x: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    wx: np.ndarray = field(default_factory=lambda: np.zeros(0))
    #: folded pairs (see the module docstring), one row each, in the order of the
    #: computational rows [0, classes[0]): the machine branch, its series partner,
    #: the bus node between them, and +1 if the partner's element voltage points
    #: from the far node to the bus (the machine current's direction), -1 if not
    fold_machine: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    fold_partner: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    fold_node: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    fold_sign: np.ndarray = field(default_factory=lambda: np.zeros(0))
    #: rows [0, n_main) run at the main step, [n_main, n_comp) in the substep, with their
    #: class boundaries ``sub_classes`` counted from n_main (``classes`` are the main rows')
    n_main: int = -1
    sub_classes: np.ndarray = field(default_factory=lambda: np.zeros(5, np.int64))

    @property
    def n_fold(self) -> int:
        return int(self.fold_machine.size)

    def coefficients(self, coef: np.ndarray) -> np.ndarray:
        """Computational ``(g, a_tr, b_tr, a_be, b_be)`` from the original rows."""
        out = np.zeros((self.n_comp, 5))
        np.add.at(out[:, 0], self.comp_of, coef[:, 0])
        hist = ~self.resistive
        # a: shared by the non-resistive members (all equal by construction).
        out[self.comp_of[hist], 1] = coef[hist, 1]
        out[self.comp_of[hist], 3] = coef[hist, 3]
        np.add.at(out[:, 2], self.comp_of[hist], coef[hist, 2])
        np.add.at(out[:, 4], self.comp_of[hist], coef[hist, 4])
        r = self.resistive
        g_r = coef[r, 0]
        np.add.at(out[:, 2], self.comp_of[r], -out[self.comp_of[r], 1] * g_r)
        np.add.at(out[:, 4], self.comp_of[r], -out[self.comp_of[r], 3] * g_r)
        # folded rows: the two sections in series; their histories live in the section rows
        gm, gt = coef[self.fold_machine, 0], coef[self.fold_partner, 0]
        both = (gm > 0.0) & (gt > 0.0)  # an open machine breaker: no conductance at all
        out[: self.n_fold] = 0.0
        out[: self.n_fold, 0][both] = gm[both] * gt[both] / (gm[both] + gt[both])
        return out

    def section_coefficients(self, coef: np.ndarray) -> np.ndarray:
        """The folded rows' section columns ``S_RT .. S_BM_BE`` (network/columns.py)
        from the original rows; all zero while the machine's breaker is open."""
        out = np.zeros((self.n_fold, S_N_COEF))
        cm, ct = coef[self.fold_machine], coef[self.fold_partner]
        both = (cm[:, 0] > 0.0) & (ct[:, 0] > 0.0)
        out[both, S_RT] = 1.0 / ct[both, 0]
        out[both, S_RM] = 1.0 / cm[both, 0]
        for col, src, j in ((S_AT_TR, ct, 1), (S_BT_TR, ct, 2), (S_AT_BE, ct, 3), (S_BT_BE, ct, 4),
                            (S_AM_TR, cm, 1), (S_BM_TR, cm, 2), (S_AM_BE, cm, 3), (S_BM_BE, cm, 4)):
            out[both, col] = src[both, j]
        return out

    def sum_current(self, i: np.ndarray) -> np.ndarray:
        out = np.zeros(self.n_comp)
        parallel = np.ones(self.comp_of.size, bool)
        parallel[self.fold_partner] = False  # in series: the machine's current is the row's
        np.add.at(out, self.comp_of[parallel], i[parallel])
        return out

    def element_voltage(self, u: np.ndarray) -> np.ndarray:
        out = np.zeros(self.n_comp)
        out[self.comp_of] = u
        out[: self.n_fold] = u[self.fold_machine] + self.partner_voltage(u)
        return out

    def partner_voltage(self, u: np.ndarray) -> np.ndarray:
        """u_T of each folded pair (from the far node to the bus) from the original
        branches' element voltages."""
        return self.fold_sign * u[self.fold_partner]


def plan_merge(net: Network, coef: np.ndarray, keep: set[int], ground: int,
               fold: Sequence[Sequence[int]] = (), sub: set[int] | None = None) -> MergePlan:
    """``coef``: nominal rows of the original branches; ``keep``: branches never merged;
    ``ground``: the node index that stands for ground in the computational arrays;
    ``fold``: machine interface branches that may be folded with their bus's one
    series branch (module docstring), in groups folded all or none (a unit's phases:
    a partial fold would give the phases different matrices, no longer one inverse);
    ``sub``: the branches of a substep, whose rows come last."""
    sub = sub or set()
    nb = net.n_branches
    resistive = (net.kind == KIND_R) & (net.src < 0)
    keep = set(keep) | set(int(k) for k in net.switch_branch) | set(int(k) for k in np.flatnonzero(net.src >= 0))
    third = net.x if net.x.size else np.full(nb, -1, np.int64)
    weight = net.wx if net.wx.size else np.zeros(nb)
    pairs = _fold_pairs(net, keep, fold)
    partners = {j for _, j, _, _ in pairs}
    machines = {k for k, _, _, _ in pairs}
    groups: dict[tuple, list[int]] = {}
    singles: list[list[int]] = []
    folded: list[list[int]] = [[k, j] for k, j, _, _ in pairs]
    for k in range(nb):
        if k in partners or k in machines:
            continue
        if k in keep:
            singles.append([k])
            continue
        ends = _ends(net, k)
        if resistive[k]:
            continue  # placed below, once the history groups exist
        key = ends + (float(coef[k, 1]), float(coef[k, 3]))
        groups.setdefault(key, []).append(k)
    by_ends: dict[tuple, tuple] = {}
    for key in groups:
        by_ends.setdefault(key[:6], key)
    for k in range(nb):
        if k in keep or not resistive[k]:
            continue
        ends = _ends(net, k)
        key = by_ends.get(ends)
        if key is None:
            key = ends + ("R",)
            by_ends[ends] = key
            groups[key] = []
        groups[key].append(k)
    members = list(groups.values()) + singles

    def klass(m: list[int]) -> int:
        k = m[0]
        if len(m) == 2 and m[1] in partners:
            return -1
        if third[k] >= 0:
            return 4
        if net.t[k] < 0 and net.wf[k] == 1.0:
            return 0 if net.src[k] >= 0 else 1
        if net.wf[k] == 1.0 and net.wt[k] == -1.0 and net.src[k] < 0:
            return 2
        return 3

    members.sort(key=lambda m: (m[0] in sub, klass(m), m[0]))
    members = folded + members  # in the order of ``pairs``
    counts = np.bincount([klass(m) + 1 for m in members if m[0] not in sub], minlength=6)
    sub_counts = np.bincount([klass(m) + 1 for m in members if m[0] in sub], minlength=6)
    if any(m[0] in sub and any(k not in sub for k in m) for m in members):
        raise ValueError("a computational branch mixes substep and main-step branches")
    comp_of = np.empty(nb, dtype=np.int64)
    for c, m in enumerate(members):
        comp_of[m] = c
    first = np.array([m[0] for m in members], dtype=np.int64)
    gmap = lambda x: np.where(x >= 0, x, ground).astype(np.int64)  # noqa: E731
    f = gmap(net.f[first])
    for c, (_, _, _, far) in enumerate(pairs):
        f[c] = far  # a folded row runs from the far node to ground
    plan = MergePlan(
        comp_of=comp_of,
        n_comp=len(members),
        classes=np.cumsum(counts)[:5].astype(np.int64),
        f=f,
        t=gmap(net.t[first]),
        wf=net.wf[first].copy(),
        wt=net.wt[first].copy(),
        resistive=resistive,
        x=gmap(third[first]),
        wx=weight[first].copy(),
        fold_machine=np.array([p[0] for p in pairs], dtype=np.int64),
        fold_partner=np.array([p[1] for p in pairs], dtype=np.int64),
        fold_node=np.array([p[2] for p in pairs], dtype=np.int64),
        fold_sign=np.array([1.0 if net.t[p[1]] == p[2] else -1.0 for p in pairs]),
        n_main=int(counts.sum()),
        sub_classes=np.cumsum(sub_counts)[:5].astype(np.int64),
    )
    # the folded rows' weight: u = w v_far - e, w the partner's far-side weight, signed as
    # u_T (far node to bus); the ground end unused
    for c, (_, j, n, _) in enumerate(pairs):
        plan.wf[c] = net.wf[j] if net.t[j] == n else -net.wt[j]
        plan.wt[c] = 0.0
    return plan


def _ends(net: Network, k: int) -> tuple:
    """A branch's terminals and weights (the third terminal -1, weight 0 where none)."""
    x = (int(net.x[k]), float(net.wx[k])) if net.x.size else (-1, 0.0)
    return (int(net.f[k]), int(net.t[k]), float(net.wf[k]), float(net.wt[k])) + x


def _fold_pairs(net: Network, keep: set[int], fold: Sequence[Sequence[int]]) -> list[tuple[int, int, int, int]]:
    """(machine branch, partner, bus node, far node) of the branches of ``fold`` that
    can be folded, a group (a unit's phases) all or none: each a shunt from its bus to
    ground whose bus has exactly one other branch, plain (R, L or R-L, no EMF, no
    switch, not kept apart, the bus side's weight that of a current into the bus) to a
    node that is not itself the bus of another foldable unit, and no Bergeron line end
    on the bus."""
    if not fold:
        return []
    ends = {int(x) for tw in net.travelling for x in (tw.k, tw.m)}
    at: dict[int, list[int]] = {}
    third = net.x if net.x.size else np.full(net.n_branches, -1, np.int64)
    for k in range(net.n_branches):
        for n in (int(net.f[k]), int(net.t[k]), int(third[k])):
            if n >= 0:
                at.setdefault(n, []).append(k)

    def pair(k: int) -> tuple[int, int, int, int] | None:
        n = int(net.f[k])
        if net.t[k] >= 0 or net.wf[k] != 1.0 or n < 0 or n in ends or len(at.get(n, [])) != 2:
            return None
        j = next(b for b in at[n] if b != k)
        if j in keep or net.kind[j] == KIND_C or third[j] >= 0:  # not behind a delta winding
            return None
        # the bus side's weight must be the one of a current into the bus (-1 at t, 1 at f);
        # the far side's (an off-nominal tap) becomes the folded row's weight
        if net.t[j] == n and net.wt[j] == -1.0:
            far = int(net.f[j])
        elif net.f[j] == n and net.wf[j] == 1.0:
            far = int(net.t[j])
        else:
            return None
        if far < 0 or far == n:
            return None
        return k, j, n, far

    groups = [[pair(int(k)) for k in group] for group in fold]
    groups = [g for g in groups if g and all(p is not None for p in g)]
    # two machine buses tied by one branch: neither folds (each pair would drop the
    # node the other stands on)
    dropped = {p[2] for g in groups for p in g}
    pairs: list[tuple[int, int, int, int]] = []
    for g in groups:
        if not any(p[3] in dropped for p in g):
            pairs += g
    return pairs
