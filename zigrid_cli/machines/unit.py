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

from zigrid_cli.errors import InputError, SimulationError
from zigrid_cli.machines import layout as L
from zigrid_cli.machines.esst3a import Esst3aParams
from zigrid_cli.machines.exdc2 import Exdc2Params, Ieeex1Params
from zigrid_cli.machines.exst1 import Exst1Params
from zigrid_cli.machines.genrou import GenrouParams
from zigrid_cli.machines.ieeest import IeeestParams
from zigrid_cli.machines.ieeet1 import Ieeet1Params
from zigrid_cli.machines.kernel import Units
from zigrid_cli.machines.limits import InitLimitError
from zigrid_cli.machines.sexs import SexsParams
from zigrid_cli.machines.tgov1 import Tgov1Params
from zigrid_cli.machines.two_axis import TwoAxisParams
from zigrid_cli.network.builder import PHASES, NetworkBuilder

#: Machine models, by the ``model:`` key of their parameter block.
MACHINE_MODELS = (GenrouParams, TwoAxisParams)
MachineParams = Annotated[Union[GenrouParams, TwoAxisParams], Field(discriminator="model")]
#: Exciter models, by the ``model:`` key of their parameter block (kernel code: layout.EXC_*)
EXCITER_MODELS = (Ieeet1Params, Exdc2Params, Ieeex1Params, SexsParams, Exst1Params, Esst3aParams)
ExciterParams = Annotated[Union[Ieeet1Params, Exdc2Params, Ieeex1Params, SexsParams, Exst1Params, Esst3aParams],
                          Field(discriminator="model")]
#: Stabiliser models (kernel code: layout.PSS_*)
STABILIZER_MODELS = (IeeestParams,)
StabilizerParams = IeeestParams
#: the ``model:`` tags of every block (pydantic puts them in an error's location)
MODEL_TAGS = tuple(c.model_fields["model"].default for c in (GenrouParams, TwoAxisParams, *EXCITER_MODELS, IeeestParams,
                                                                Tgov1Params))


class SgParams(BaseModel):
    """A synchronous unit's data: its machine, exciter, stabiliser and governor (none:
    constant field voltage / no stabiliser / constant mechanical torque)."""

    model_config = ConfigDict(extra="forbid")
    machine: MachineParams = Field(description="the machine model and its data")
    exciter: ExciterParams | None = Field(default=None, description="the exciter (none: constant field voltage)")
    governor: Tgov1Params | None = Field(default=None, description="the governor (none: constant mechanical torque or power)")
    stabilizer: StabilizerParams | None = Field(default=None, description="the power-system stabiliser, its output "
                                                "into the exciter's summing junction (none: no stabiliser)")

    @model_validator(mode="after")
    def _stabilizer_needs_exciter(self) -> "SgParams":
        if self.stabilizer is not None and self.exciter is None:
            raise ValueError("a stabiliser needs an exciter (its output enters the exciter's summing junction)")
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


def derive(row: np.ndarray) -> None:
    """Reciprocals and ratios of a packed parameter row, so the step divides nothing."""
    inv = lambda x: 1.0 / x if x != 0.0 else 0.0  # noqa: E731
    row[L.ITD10], row[L.ITQ10] = inv(row[L.TD10]), inv(row[L.TQ10])
    row[L.ITD20], row[L.ITQ20] = inv(row[L.TD20]), inv(row[L.TQ20])
    row[L.I2H] = inv(2.0 * row[L.H])
    xd1l, xq1l = row[L.XD1] - row[L.XL], row[L.XQ1] - row[L.XL]
    if row[L.MODEL] == L.MODEL_GENROU:
        row[L.KD1], row[L.KD2] = (row[L.XD2] - row[L.XL]) / xd1l, (row[L.XD1] - row[L.XD2]) / xd1l
        row[L.KQ1], row[L.KQ2] = (row[L.XQ2] - row[L.XL]) / xq1l, (row[L.XQ1] - row[L.XQ2]) / xq1l
        row[L.CD], row[L.CQ] = (row[L.XD1] - row[L.XD2]) / xd1l**2, (row[L.XQ1] - row[L.XQ2]) / xq1l**2
    row[L.ITA], row[L.ITE], row[L.ITF], row[L.ITR] = inv(row[L.TA]), inv(row[L.TE]), inv(row[L.TF]), inv(row[L.TR])
    row[L.KFTF] = row[L.KF] * inv(row[L.TF])
    row[L.ITB], row[L.ITM] = inv(row[L.TB]), inv(row[L.TMI])
    row[L.LLR] = row[L.TC] * row[L.ITB] if row[L.TB] > 0.0 else 1.0  # lead-lag: T_B = 0 is a unit gain
    row[L.IGR], row[L.IGT1], row[L.IGT3] = inv(row[L.GR]), inv(row[L.GT1]), inv(row[L.GT3])
    row[L.GT23] = row[L.GT2] * inv(row[L.GT3])


def pack_units(units: list[SgUnit], comp_of: np.ndarray, s_base_mva: float, dt: float) -> Units:
    n = len(units)
    P = np.zeros((n, L.N_PAR))
    for m, u in enumerate(units):
        k_base = s_base_mva / u.rating_mva  # system base -> machine rating (stator current, power)
        P[m, L.NX] = L.NX_BASE
        u.params.machine.pack(P[m])
        if u.params.exciter is not None:
            if isinstance(u.params.exciter, (Exst1Params, Esst3aParams)):
                u.params.exciter.pack(P[m], k_base)
            else:
                u.params.exciter.pack(P[m])
        if u.params.stabilizer is not None:
            u.params.stabilizer.pack(P[m], k_base)
        if u.params.governor is not None:
            u.params.governor.pack(P[m], u.rating_mva, s_base_mva)
        derive(P[m])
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
            try:
                u.params.exciter.init_states(efd, vt, x, row, v_dq=V * rot, i_dq=i_dq, k_base=k_base)
            except InitLimitError as exc:
                raise InputError(f"unit {u.name}: {u.params.exciter.model} exciter: {exc}", field=f"{u.name}.exciter.{exc.field}") from None
        else:
            x[L.EFD] = efd
        if u.params.stabilizer is not None:
            u.params.stabilizer.init_states(u.params.stabilizer.input_value(tm, k_base, vt), x)
        un.A[m, L.VF] = efd
        if u.params.governor is not None:
            g = u.params.governor
            lo, hi = row[L.GVMIN], row[L.GVMAX]
            if not lo <= tm <= hi:
                raise SimulationError(f"unit {u.name}: initial mechanical power {tm:.3f} pu is outside the governor limits [{lo:.3f}, {hi:.3f}]")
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
