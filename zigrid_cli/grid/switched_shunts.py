"""Voltage control of PSS/E switched shunts in the power flow (``psse: switched_shunts: control``).

A switched shunt (RAW switched-shunt record) holds the voltage of its regulated bus
(SWREM/SWREG, else its own) inside the band [VSWLO, VSWHI] by its susceptance B, in
Mvar at 1 pu on the system base:

- MODSW 0 (locked): B stays at BINIT.
- MODSW 1 (discrete): B takes the values of its blocks switched one step at a time in
  the order of the record (PSS/E's ADJM 0): capacitor steps (Bk > 0) add up from 0 in
  their order, reactor steps (Bk < 0) likewise, so the admissible values are
  0, c_1, c_1 + c_2, ... and r_1, r_1 + r_2, ... (Nk steps of Bk each). BINIT is
  taken to the nearest admissible value.
- MODSW 2 (continuous): B anywhere between the sum of the reactors and the sum of the
  capacitors.

The control is an outer loop around the power flow (as PSS/E's switched-shunt
adjustment): after each solution, every discrete shunt whose regulated voltage is
below VSWLO switches one step up, above VSWHI one step down (at its last step it
stays); a continuous shunt outside its band moves its B by a secant step towards the
violated limit (held there within 1e-6 pu). The loop ends when nothing moves. A
position of the discrete shunts that comes back (a band narrower than one step's
effect) ends it at the second visit, with a note. Per unit: B Mvar / S_base; voltages
pu of the bus base.

In the time domain the shunt is a fixed capacitor or reactor at the B found (zigrid
has no shunt switching during a run).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

#: most outer rounds of the control before it gives up (each moves at least one step)
MAX_ROUNDS = 200
#: a continuous shunt's regulated voltage is held at its violated limit within this (pu)
V_TOL = 1e-6


@dataclass
class SwitchedShunt:
    """One switched shunt under control (Mvar at 1 pu, system base)."""

    name: str
    bus: int  # where it is connected (the zigrid bus, after jumper merges)
    regulated: int  # the bus whose voltage it holds
    mode: int  # MODSW: 0 locked, 1 discrete, 2 continuous
    v_lo: float
    v_hi: float
    b_init: float
    caps: list[float] = field(default_factory=list)  # capacitor steps, in switching order
    reactors: list[float] = field(default_factory=list)  # reactor steps (< 0), in switching order

    def b_at(self, pos: int) -> float:
        """B at a discrete position: pos > 0 capacitor steps in, pos < 0 reactor steps in."""
        return sum(self.caps[:pos]) if pos >= 0 else sum(self.reactors[:-pos])

    @property
    def positions(self) -> range:
        return range(-len(self.reactors), len(self.caps) + 1)

    def nearest(self, b: float) -> int:
        return min(self.positions, key=lambda p: (abs(self.b_at(p) - b), abs(p)))

    @property
    def b_min(self) -> float:
        return sum(self.reactors)

    @property
    def b_max(self) -> float:
        return sum(self.caps)


def blocks(values: dict, v35: bool) -> tuple[list[float], list[float]]:
    """The capacitor and reactor steps of a switched-shunt record's blocks (N1 B1 .. N8 B8;
    v35: a block with status S = 0 is out)."""
    caps: list[float] = []
    reactors: list[float] = []
    for k in range(1, 9):
        n, b = int(values.get(f"N{k}", 0)), float(values.get(f"B{k}", 0.0))
        if n <= 0 or b == 0 or (v35 and values.get(f"S{k}", 1) == 0):
            continue
        (caps if b > 0 else reactors).extend([b] * n)
    return caps, reactors


def control(shunts: list[SwitchedShunt], solve: Callable[[list[float]], dict[int, float]]
            ) -> tuple[list[float], list[str], int]:
    """The B of every shunt (Mvar) once the control settles, the notes for the run, and
    the rounds taken. ``solve(b)`` solves the power flow with the shunts at ``b`` and
    returns the voltage magnitude of each regulated bus."""
    notes: list[str] = []
    pos: dict[int, int] = {}
    b = []
    for i, s in enumerate(shunts):
        if s.mode == 1:
            pos[i] = s.nearest(s.b_init)
            b.append(s.b_at(pos[i]))
            if abs(b[i] - s.b_init) > 1e-9:
                notes.append(f"switched shunt {s.name}: BINIT {s.b_init:g} Mvar is not a step of its blocks; "
                             f"starts at {b[i]:g} Mvar")
        else:
            b.append(min(max(s.b_init, s.b_min), s.b_max) if s.mode == 2 else s.b_init)
    seen = {tuple(pos.values())}
    last: dict[int, tuple[float, float]] = {}  # continuous shunts: the previous (B, V), for the secant
    aim: dict[int, float] = {}  # continuous shunts: the limit each holds once its band was left
    for rounds in range(1, MAX_ROUNDS + 1):
        v = solve(b)
        moved = False
        for i, s in enumerate(shunts):
            vi = v[s.regulated]
            if s.mode == 1:
                step = 1 if vi < s.v_lo else (-1 if vi > s.v_hi else 0)
                if step and (pos[i] + step) in s.positions:
                    pos[i] += step
                    b[i] = s.b_at(pos[i])
                    moved = True
            elif s.mode == 2:
                if i not in aim and (vi < s.v_lo - V_TOL or vi > s.v_hi + V_TOL):
                    aim[i] = s.v_lo if vi < s.v_lo else s.v_hi  # the violated limit, held from then on
                target = aim.get(i)
                if target is None or abs(vi - target) <= V_TOL:
                    continue
                if i in last and last[i][0] != b[i] and last[i][1] != vi:
                    slope = (vi - last[i][1]) / (b[i] - last[i][0])
                else:  # first move: a tenth of the range in the right direction
                    slope = None
                new = b[i] + (target - vi) / slope if slope else b[i] + (0.1 if target > vi else -0.1) * (
                    s.b_max - s.b_min)
                new = min(max(new, s.b_min), s.b_max)
                if new != b[i]:
                    last[i] = (b[i], vi)
                    b[i] = new
                    moved = True
        if not moved:
            break
        key = tuple(pos.values())
        if key in seen and not any(s.mode == 2 for s in shunts):
            v = solve(b)
            notes.append("switched shunts: the discrete positions came back to an earlier set (a band narrower than "
                         "a step's effect); stopped there")
            break
        seen.add(key)
    else:
        notes.append(f"switched shunts: the control did not settle in {MAX_ROUNDS} rounds; stopped there")
    for i, s in enumerate(shunts):
        if s.mode in (1, 2) and abs(b[i] - s.b_init) > 1e-9:
            vi = v[s.regulated]
            where = "" if s.regulated == s.bus else f" at bus {s.regulated}"
            held = "inside its band" if s.v_lo - V_TOL <= vi <= s.v_hi + V_TOL else "outside its band, at its last step"
            notes.append(f"switched shunt {s.name}: {s.b_init:g} -> {b[i]:g} Mvar, {vi:.4f} pu{where} "
                         f"({held} [{s.v_lo:g}, {s.v_hi:g}])")
    return b, notes, rounds
