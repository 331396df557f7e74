"""Two-axis synchronous machine (fourth order), Sauer & Pai (1998) sec. 3.

Per unit on the system base::

    T'd0 dE'q/dt = -E'q - (Xd - X'd) i_d + Efd
    T'q0 dE'd/dt = -E'd + (Xq - X'q) i_q
    psi_d = -X'd i_d + E'q,   psi_q = -X'q i_q - E'd,   T_e = psi_d i_q - psi_q i_d
    d delta/dt = w_b (w - 1),  2H dw/dt = T_m - T_e - D (w - 1)

EMT interface: the network branch has X_int = X'd; the transient saliency
(X'q - X'd) i_q enters the q-axis flux behind it with i_q extrapolated from the two
previous steps (an explicit compensation, accurate to O(dt^2), no iteration).
"""

from __future__ import annotations

import cmath
from typing import Literal

import numpy as np
from pydantic import Field, model_validator

from zigrid_cli._numba import jit_inline
from zigrid_cli.machines import layout as L
from zigrid_cli.machines.models.base import MachineParams

K = L.PAR.take("machine", "XD", "XQ", "XD1", "XQ1", "XD2", "XQ2", "XL", "TQ10", "TD20", "TQ20", "ITQ10")


class TwoAxisParams(MachineParams):
    """Two-axis machine data, per unit on the system base (100 MVA), time constants
    in s. Needs Xd >= X'd and Xq >= X'q."""

    model: Literal["two_axis"] = Field(default="two_axis", description="machine model", json_schema_extra={"unit": "-"})
    xd1_pu: float = Field(gt=0, description="transient reactance X'd (the EMT interface)", json_schema_extra={"unit": "pu"})
    xq1_pu: float = Field(gt=0, description="transient reactance X'q", json_schema_extra={"unit": "pu"})
    xl_pu: float = Field(default=0.0, ge=0, description="leakage reactance Xl: unused by the model; kept for data sets",
                         json_schema_extra={"unit": "pu"})
    td10_s: float = Field(gt=0, description="d-axis transient open-circuit time constant T'd0", json_schema_extra={"unit": "s"})
    tq10_s: float = Field(gt=0, description="q-axis transient open-circuit time constant T'q0", json_schema_extra={"unit": "s"})

    @model_validator(mode="after")
    def _ordering(self) -> "TwoAxisParams":
        if not (self.xd_pu >= self.xd1_pu and self.xq_pu >= self.xq1_pu):
            raise ValueError("need Xd >= X'd and Xq >= X'q")
        return self

    @property
    def x_interface_pu(self) -> float:
        return self.xd1_pu

    def pack(self, row: np.ndarray, **_) -> None:
        self.pack_rotor(row)
        row[K.XD], row[K.XQ], row[K.XD1], row[K.XQ1] = self.xd_pu, self.xq_pu, self.xd1_pu, self.xq1_pu
        row[K.XD2], row[K.XQ2], row[K.XL] = self.xd1_pu, self.xq1_pu, self.xl_pu
        row[L.TD10], row[K.TQ10], row[K.TD20], row[K.TQ20] = self.td10_s, self.tq10_s, 1.0, 1.0
        row[L.XINT] = self.x_interface_pu

    def rotor_angle(self, emf: complex, i: complex) -> float:
        """delta in equilibrium: the q axis along ``E'' + j (Xq - X_int) I`` (unit.py)."""
        return cmath.phase(emf + 1j * (self.xq_pu - self.x_interface_pu) * i)

    def init_states(self, i_dq: complex, e_dq: complex, x: np.ndarray) -> float:
        """Rotor states at equilibrium for the dq current and EMF; returns Efd."""
        i_d, i_q = i_dq.real, i_dq.imag
        x[L.EQ1] = e_dq.imag
        x[L.ED1] = (self.xq_pu - self.xq1_pu) * i_q
        x[L.PSI1D] = 0.0
        x[L.PSI2Q] = 0.0
        return x[L.EQ1] + (self.xd_pu - self.xd1_pu) * i_d


PARAMS = (TwoAxisParams,)


def derive(row: np.ndarray) -> None:
    row[K.ITQ10] = 1.0 / row[K.TQ10]


@jit_inline
def derivs(P, m, x, i_d, i_q, out):
    """The two-axis equations into ``out[m]`` (all but the field equation's Efd,
    machines/kernel.py); returns (T_e, X_ad I_fd)."""
    xadifd = x[m, L.EQ1] + (P[m, K.XD] - P[m, K.XD1]) * i_d
    out[m, L.ED1] = (-x[m, L.ED1] + (P[m, K.XQ] - P[m, K.XQ1]) * i_q) * P[m, K.ITQ10]
    psid = -P[m, K.XD1] * i_d + x[m, L.EQ1]
    psiq = -P[m, K.XQ1] * i_q - x[m, L.ED1]
    return psid * i_q - psiq * i_d, xadifd


@jit_inline
def flux(P, m, XP, F, FP, A, h, q, hp):
    """The fluxes behind X_int = X'd at the predicted states and their derivatives
    at the new time: the saliency (X'q - X'd) i_q with i_q extrapolated from the two
    previous steps."""
    w_eq1 = F[m, L.EQ1] + q * (F[m, L.EQ1] - FP[m, L.EQ1])
    w_ed1 = F[m, L.ED1] + q * (F[m, L.ED1] - FP[m, L.ED1])
    diq = (A[m, L.IQ] - A[m, L.IQ_PREV]) / hp
    dx = P[m, K.XQ1] - P[m, L.XINT]
    psid = XP[m, L.EQ1]
    psiq = -XP[m, L.ED1] - dx * (A[m, L.IQ] + h * diq)
    dpsid = w_eq1
    dpsiq = -w_ed1 - dx * diq
    return psid, psiq, dpsid, dpsiq


#: PSS/E DYR records read as this model, with their number of values
DYR = {"GENCLS": 2}


def from_dyr(record: str, c: list[float], fail, *, k: float, r_pu: float, x_pu: float, **_) -> dict:
    """GENCLS (H D): the classical model, a constant EMF behind X'd (two-axis with Xd =
    Xq = X'd = X'q = the RAW's ZSORCE X and no exciter: E' never moves, the time
    constants do not matter)."""
    h, d = c[:2]
    if x_pu <= 0:
        fail("GENCLS needs the generator's ZSORCE X (its X'd) > 0 in the RAW")
    x = x_pu * k
    return {"model": "two_axis", "h_s": h / k, "d_pu": d / k, "ra_pu": r_pu * k,
            "xd_pu": x, "xq_pu": x, "xd1_pu": x, "xq1_pu": x, "td10_s": 1.0, "tq10_s": 1.0}
