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
operations that class needs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from zigrid_cli.network.builder import Network
from zigrid_cli.network.companion import KIND_R


@dataclass(frozen=True)
class MergePlan:
    comp_of: np.ndarray  # original branch -> computational branch
    n_comp: int
    #: class boundaries: computational branches [0, c[0]) are unit-weight shunts to
    #: ground with an EMF, [c[0], c[1]) shunts without, [c[1], c[2]) series branches
    #: with weights (1, -1) and no EMF, [c[2], n_comp) everything else.
    classes: np.ndarray
    f: np.ndarray
    t: np.ndarray
    wf: np.ndarray
    wt: np.ndarray
    resistive: np.ndarray  # original branch is a plain resistor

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
        return out

    def sum_current(self, i: np.ndarray) -> np.ndarray:
        out = np.zeros(self.n_comp)
        np.add.at(out, self.comp_of, i)
        return out

    def element_voltage(self, u: np.ndarray) -> np.ndarray:
        out = np.zeros(self.n_comp)
        out[self.comp_of] = u
        return out


def plan_merge(net: Network, coef: np.ndarray, keep: set[int], ground: int) -> MergePlan:
    """``coef``: nominal rows of the original branches; ``keep``: branches never merged;
    ``ground``: the node index that stands for ground in the computational arrays."""
    nb = net.n_branches
    resistive = (net.kind == KIND_R) & (net.src < 0)
    keep = set(keep) | set(int(k) for k in net.switch_branch) | set(int(k) for k in np.flatnonzero(net.src >= 0))
    groups: dict[tuple, list[int]] = {}
    singles: list[list[int]] = []
    for k in range(nb):
        if k in keep:
            singles.append([k])
            continue
        ends = (int(net.f[k]), int(net.t[k]), float(net.wf[k]), float(net.wt[k]))
        if resistive[k]:
            continue  # placed below, once the history groups exist
        key = ends + (float(coef[k, 1]), float(coef[k, 3]))
        groups.setdefault(key, []).append(k)
    by_ends: dict[tuple, tuple] = {}
    for key in groups:
        by_ends.setdefault(key[:4], key)
    for k in range(nb):
        if k in keep or not resistive[k]:
            continue
        ends = (int(net.f[k]), int(net.t[k]), float(net.wf[k]), float(net.wt[k]))
        key = by_ends.get(ends)
        if key is None:
            key = ends + ("R",)
            by_ends[ends] = key
            groups[key] = []
        groups[key].append(k)
    members = list(groups.values()) + singles

    def klass(m: list[int]) -> int:
        k = m[0]
        if net.t[k] < 0 and net.wf[k] == 1.0:
            return 0 if net.src[k] >= 0 else 1
        if net.wf[k] == 1.0 and net.wt[k] == -1.0 and net.src[k] < 0:
            return 2
        return 3

    members.sort(key=lambda m: (klass(m), m[0]))
    counts = np.bincount([klass(m) for m in members], minlength=4)
    comp_of = np.empty(nb, dtype=np.int64)
    for c, m in enumerate(members):
        comp_of[m] = c
    first = np.array([m[0] for m in members], dtype=np.int64)
    gmap = lambda x: np.where(x >= 0, x, ground).astype(np.int64)  # noqa: E731
    return MergePlan(
        comp_of=comp_of,
        n_comp=len(members),
        classes=np.cumsum(counts)[:3].astype(np.int64),
        f=gmap(net.f[first]),
        t=gmap(net.t[first]),
        wf=net.wf[first].copy(),
        wt=net.wt[first].copy(),
        resistive=resistive,
    )
