"""A synchronous generating unit: machine model + exciter + governor, and its
network interface (an R-L branch per phase behind the EMF the kernel writes).

Initialisation from the steady state of the discretised network: with the EMF
phasor ``E''`` the network was solved with and the unit's current ``I`` (out of
the machine) and terminal voltage ``V`` from that solution,

    q axis:  delta = angle(E'' + j (Xq - X_int) I)          (= angle(V + (R_a + j Xq) I);
             with GENROU saturation E'' scaled first, genrou.py)
    dq:      x_dq = x exp(-j (delta - pi/2))
    rotor:   psi''_dq = -j e''_dq, then each model's equilibrium (its init_states)
    torque:  T_m = T_e = Re(E'' conj(I))  (power behind X_int), w = 1

which makes every derivative zero and reproduces ``E''`` exactly, so the run is
flat from the first step.
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass
from typing import Annotated, Union

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from zigrid_cli.errors import InputError
from zigrid_cli.machines import COMPENSATORS, EXCITERS, GOVERNORS, MACHINES, STABILIZERS
from zigrid_cli.machines import layout as L
from zigrid_cli.machines.kernel import Units
from zigrid_cli.machines.limits import InitLimitError
from zigrid_cli.network.builder import PHASES, NetworkBuilder

#: the parameter blocks, from the registries (machines/__init__.py)
MachineParams = MACHINES.params_union()
ExciterParams = EXCITERS.params_union()
GovernorParams = GOVERNORS.params_union()
StabilizerParams = STABILIZERS.params_union()
CompensatorParams = COMPENSATORS.params_union()
#: the ``model:`` tags of every block (pydantic puts them in an error's location)
MODEL_TAGS = MACHINES.names + EXCITERS.names + STABILIZERS.names + GOVERNORS.names + COMPENSATORS.names


class SgParams(BaseModel):
    """A synchronous unit's data: its machine, exciter, stabiliser and governor (none:
    constant field voltage / no stabiliser / constant mechanical torque)."""

    model_config = ConfigDict(extra="forbid")
    machine: MachineParams = Field(description="the machine model and its data")
    exciter: ExciterParams | None = Field(default=None, description="the exciter (none: constant field voltage)")
    governor: GovernorParams | None = Field(default=None, description="the governor (none: constant mechanical torque or power)")
    stabilizer: StabilizerParams | None = Field(default=None, description="the power-system stabiliser, its output "
                                                "into the exciter's summing junction (none: no stabiliser)")
    compensator: CompensatorParams | None = Field(default=None, description="the voltage compensator: the exciter "
                                                  "regulates |V_t + Z_c I_t| (none: the terminal voltage V_t)")

    @model_validator(mode="after")
    def _stabilizer_needs_exciter(self) -> "SgParams":
        if self.stabilizer is not None and self.exciter is None:
            raise ValueError("a stabiliser needs an exciter (its output enters the exciter's summing junction)")
        if self.compensator is not None and self.exciter is None:
            raise ValueError("a voltage compensator needs an exciter (it sets the voltage the exciter regulates)")
        return self


@dataclass(frozen=True)
class SgUnit:
    """One synchronous unit placed in a network."""

    name: str
    bus: int
    rating_mva: float
    params: SgParams
    branches: tuple[int, int, int]  # original branch indices of the phases
    nodes: tuple[int, int, int]
    emf: complex  # E'' phasor the network was built with

    @staticmethod
    def build(
        nb: NetworkBuilder, name: str, bus: int, rating_mva: float, params: SgParams, emf: complex
    ) -> "SgUnit":
        """Add the interface branches (switchable: the unit breaker) to a network."""
        wb = 2 * math.pi * nb.frequency_hz
        m = params.machine
        nodes = nb.bus_nodes[bus]
        a = cmath.exp(-2j * math.pi / 3)
        ks = []
        for p, ph in enumerate(PHASES):
            k = nb.series_rl(
                nodes[p], -1, m.ra_pu, m.x_interface_pu / wb, name=f"{name}.{ph}", group=name,
                emf=emf * a**p, driven=True,
            )
            nb.make_switch(k, True, f"UNIT {name}")
            ks.append(k)
        return SgUnit(name, bus, rating_mva, params, tuple(ks), nodes, emf)  # type: ignore[arg-type]


def _models(p: SgParams):
    """The unit's parameter blocks with their registries and the column of their
    model code (the machine first)."""
    blocks = ((MACHINES, p.machine, L.MODEL), (GOVERNORS, p.governor, L.GOV), (EXCITERS, p.exciter, L.EXC),
              (STABILIZERS, p.stabilizer, L.PSS), (COMPENSATORS, p.compensator, L.VCMP))
    return [(reg, blk, col) for reg, blk, col in blocks if blk is not None]


def pack_row(row: np.ndarray, p: SgParams, rating_mva: float, s_base_mva: float) -> None:
    """One unit's parameter row: each model's code, data and derived columns
    (reciprocals and ratios: the step divides nothing), and the unit's state count
    (the columns up to its models' last)."""
    k_base = s_base_mva / rating_mva  # system base -> machine rating (stator current, power)
    nx = max(L.EQ1, L.PSI1D, L.ED1, L.PSI2Q, L.DELTA, L.OMEGA)
    for reg, blk, code_col in _models(p):
        e = reg.of(blk)
        row[code_col] = e.code
        blk.pack(row, k_base=k_base, rating_mva=rating_mva, s_base_mva=s_base_mva)
        if hasattr(e.module, "derive"):
            e.module.derive(row)
        nx = max((nx, *getattr(e.module, "S", ())))
    row[L.ITD10] = 1.0 / row[L.TD10]
    row[L.I2H] = 1.0 / (2.0 * row[L.H])
    row[L.NX] = nx + 1


def pack_units(units: list[SgUnit], comp_of: np.ndarray, s_base_mva: float, dt: float) -> Units:
    n = len(units)
    P = np.zeros((n, L.N_PAR))
    for m, u in enumerate(units):
        pack_row(P[m], u.params, u.rating_mva, s_base_mva)
    br = np.array([[comp_of[k] for k in u.branches] for u in units], dtype=np.int64).reshape(n, 3)
    node = np.array([list(u.nodes) for u in units], dtype=np.int64).reshape(n, 3)
    A = np.zeros((n, L.N_ALG))
    A[:, L.IN_SERVICE] = 1.0
    X, F, FP, XP, W = (np.zeros((n, L.N_STATE)) for _ in range(5))
    # flat views of the same memory (C order: reshape makes no copy), for the kernel's
    # state loops over every unit at once
    return Units(P, X, F, FP, XP, W, A, br, node, np.array([dt]),
                 X.reshape(-1), F.reshape(-1), FP.reshape(-1), XP.reshape(-1), W.reshape(-1))


def init_units(units: list[SgUnit], un: Units, i_gen: list[complex], v: list[complex], s_base_mva: float = 100.0) -> None:
    """Set every state at equilibrium from the steady-state phasors (see module doc)."""
    for m, u in enumerate(units):
        mp = u.params.machine
        x = un.X[m]
        row = un.P[m]
        I, V, E = i_gen[m], v[m], u.emf
        delta = mp.rotor_angle(E, I)
        rot = cmath.exp(-1j * (delta - math.pi / 2))
        i_dq, e_dq = I * rot, E * rot
        x[L.DELTA] = delta
        x[L.OMEGA] = 1.0
        efd = mp.init_states(i_dq, e_dq, x)
        tm = (E * I.conjugate()).real  # = T_e at w = 1 (the damping term is zero)
        vt = abs(V)
        k_base = s_base_mva / u.rating_mva
        if u.params.exciter is not None:
            # the voltage the exciter regulates: V_t, or the compensator's
            vreg = vt if u.params.compensator is None else u.params.compensator.voltage(V, I, k_base)
            try:
                u.params.exciter.init_states(efd, vreg, x, row, v_dq=V * rot, i_dq=i_dq, k_base=k_base)
            except InitLimitError as exc:
                raise InputError(f"unit {u.name}: {u.params.exciter.model} exciter: {exc}",
                                 field=f"units.{u.name}.params.exciter.{exc.field}") from None
        else:
            x[L.EFD] = efd
        if u.params.stabilizer is not None:
            u.params.stabilizer.init_states(u.params.stabilizer.input_value(tm, k_base, vt), x)
        un.A[m, L.VF] = efd
        if u.params.governor is not None:
            g = u.params.governor
            lo, hi = g.limits(row)
            if not lo <= tm <= hi:
                # the unit's data cannot hold this dispatch: bad input, named at the limit it breaks
                side = getattr(g, "LIMIT_FIELDS", ("v_min_pu", "v_max_pu"))[0 if tm < lo else 1]
                raise InputError(f"unit {u.name}: initial mechanical power {tm:.3f} pu (the power flow's dispatch) is "
                                 f"outside the governor limits [{lo:.3f}, {hi:.3f}] pu (system base)",
                                 field=f"units.{u.name}.params.governor.{side}")
            g.init_states(tm, x, row)
        else:
            row[L.PREF] = tm
        un.A[m, L.ID] = i_dq.real
        un.A[m, L.IQ] = un.A[m, L.IQ_PREV] = i_dq.imag
        un.A[m, L.VT] = vt
        un.A[m, L.TE_] = un.A[m, L.TM] = tm
        un.A[m, L.PE] = (V * I.conjugate()).real
        un.A[m, L.QE] = (V * I.conjugate()).imag


#: h |lambda| up to which a unit is integrated without the final evaluation (PEC):
#: a quarter of PEC's stability radius, 0.5 (machines/kernel.py, "Integration")
PEC_LIMIT = 0.125


def choose_evaluation(un: Units, h: float, wb: float) -> np.ndarray:
    """Set ``P[m, PECE]`` for every unit from its fastest eigenvalue at the initial
    point (machines/kernel.py, "Integration"); returns h |lambda|max per unit."""
    from zigrid_cli.machines.kernel import unit_jacobians

    n = un.P.shape[0]
    J = np.zeros((n, L.N_STATE, L.N_STATE))
    w = lambda c: np.zeros((1, c))  # noqa: E731
    unit_jacobians(wb, un.P, un.X, un.A, J, w(L.N_STATE), w(L.N_STATE), w(L.N_STATE), w(L.N_ALG), w(L.N_PAR))
    z = np.zeros(n)
    for m in range(n):
        nx = int(un.P[m, L.NX])
        z[m] = h * float(np.max(np.abs(np.linalg.eigvals(J[m, :nx, :nx])))) if nx else 0.0
        un.P[m, L.PECE] = 0.0 if z[m] <= PEC_LIMIT else 1.0
    return z
