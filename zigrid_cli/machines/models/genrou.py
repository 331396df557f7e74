"""Sixth-order synchronous machine (GENROU type), Sauer & Pai (1998) sec. 3.

Per unit on the system base; time constants in s; ``i_d, i_q`` generator currents
(out of the machine) in the rotor frame; ``w`` rotor speed (pu); ``Efd`` field voltage::

    T'd0  dE'q/dt  = -E'q - (Xd - X'd)[i_d - (X'd - X''d)/(X'd - Xl)^2 (psi1d + (X'd - Xl) i_d - E'q)] + Efd
    T''d0 dpsi1d/dt = -psi1d + E'q - (X'd - Xl) i_d
    T'q0  dE'd/dt  = -E'd + (Xq - X'q)[i_q - (X'q - X''q)/(X'q - Xl)^2 (psi2q + (X'q - Xl) i_q + E'd)]
    T''q0 dpsi2q/dt = -psi2q - E'd - (X'q - Xl) i_q
    psi''_d = (X''d - Xl)/(X'd - Xl) E'q + (X'd - X''d)/(X'd - Xl) psi1d
    psi''_q = -(X''q - Xl)/(X'q - Xl) E'd + (X'q - X''q)/(X'q - Xl) psi2q
    psi_d = -X''d i_d + psi''_d,   psi_q = -X''q i_q + psi''_q
    T_e = psi_d i_q - psi_q i_d
    d delta/dt = w_b (w - 1),      2H dw/dt = T_m - T_e - D (w - 1)

The stator (with its flux transients) is the network's R-L branch behind
``e''`` (see :mod:`zigrid_cli.machines.kernel`); this needs X''d = X''q, which the
typical subtransient data of the 9-bus units satisfy.

Magnetic saturation (optional, ``saturation: {s10, s12}``), PSS/E's GENROU as
ANDES 2.0.0 writes it: a function of the subtransient flux magnitude
``psi'' = |psi''_d + j psi''_q|``, quadratic through S(1.0) and S(1.2),

    S_e(psi'') = B (psi'' - A)^2 / psi''   for psi'' > A, else 0
                 (S_e(1.0) = S(1.0), S_e(1.2) = S(1.2); A, B as limits.QuadSaturation)

adds ``S_e psi''_d`` to the field current term (X_ad I_fd, the bracket of the
first equation: ``Efd - E'q - (Xd - X'd)[...] - S_e psi''_d``) and
``(Xq - Xl)/(Xd - Xl) S_e psi''_q`` to the right-hand side of T'q0 dE'd/dt. The
stator interface does not change (the EMF is still ``j w psi''``). In equilibrium
(w = 1, ``E''`` = j psi'' the network's EMF phasor, ``I`` the current) the q axis
lies along ``k E'' + j (Xq - X''q) I`` with ``k = 1 + S_e(|E''|) (Xq - Xl)/(Xd - Xl)``
(unit.py), and ``Efd = (1 + S_e) psi''_d + (Xd - X''d) i_d``.
"""

from __future__ import annotations

import cmath
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from zigrid_cli._numba import jit_inline
from zigrid_cli.machines import layout as L
from zigrid_cli.machines.models.base import MachineParams

K = L.PAR.take("machine", "XD", "XQ", "XD1", "XQ1", "XD2", "XQ2", "XL", "TQ10", "TD20", "TQ20", "ITQ10", "ITD20", "ITQ20", "KD1", "KD2", "KQ1", "KQ2", "CD", "CQ", "GSA", "GSB", "GQD")
from zigrid_cli.machines.limits import QuadSaturation


class GenrouSaturation(BaseModel):
    """GENROU saturation, PSS/E's two data: the saturation factor at 1.0 and at 1.2 pu of
    subtransient flux (S(1.0) = 0: none)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    s10: float = Field(ge=0, description="saturation factor S(1.0) at |psi''| = 1.0 pu", json_schema_extra={"unit": "-"})
    s12: float = Field(gt=0, description="saturation factor S(1.2) at |psi''| = 1.2 pu", json_schema_extra={"unit": "-"})

    @model_validator(mode="after")
    def _curve(self) -> "GenrouSaturation":
        if self.s10 > 0 and not self.s12 > 1.2 * self.s10:
            # the quadratic through both points would start at A <= 0 (a field current at zero flux)
            raise ValueError(f"saturation needs S(1.2) > 1.2 S(1.0) (here {self.s12:g}, {self.s10:g}): the curve "
                             "through both points would start at or below zero flux")
        return self

    def ab(self) -> tuple[float, float]:
        """(A, B) of S_e(psi) psi = B (psi - A)^2 (B = 0 when S(1.0) = 0)."""
        if self.s10 == 0.0:
            return 0.0, 0.0
        return QuadSaturation(e1_pu=1.0, se1=self.s10, e2_pu=1.2, se2=self.s12).ab()

    def factor(self, psi: float) -> float:
        """S_e(psi) for a subtransient flux magnitude ``psi`` (pu)."""
        a, b = self.ab()
        return b * (psi - a) ** 2 / psi if psi > a and b > 0.0 else 0.0


class GenrouParams(MachineParams):
    """GENROU data, per unit on the system base (100 MVA), time constants in s.
    Needs Xd >= X'd > X''d > Xl, Xq >= X'q > X''q > Xl and X''d = X''q."""

    model: Literal["genrou"] = Field(default="genrou", description="machine model", json_schema_extra={"unit": "-"})
    xd1_pu: float = Field(gt=0, description="transient reactance X'd", json_schema_extra={"unit": "pu"})
    xq1_pu: float = Field(gt=0, description="transient reactance X'q", json_schema_extra={"unit": "pu"})
    xd2_pu: float = Field(gt=0, description="subtransient reactance X''d (= X''q: the EMT interface)", json_schema_extra={"unit": "pu"})
    xq2_pu: float = Field(gt=0, description="subtransient reactance X''q (= X''d)", json_schema_extra={"unit": "pu"})
    xl_pu: float = Field(gt=0, description="leakage reactance Xl", json_schema_extra={"unit": "pu"})
    td10_s: float = Field(gt=0, description="d-axis transient open-circuit time constant T'd0", json_schema_extra={"unit": "s"})
    tq10_s: float = Field(gt=0, description="q-axis transient open-circuit time constant T'q0", json_schema_extra={"unit": "s"})
    td20_s: float = Field(gt=0, description="d-axis subtransient open-circuit time constant T''d0", json_schema_extra={"unit": "s"})
    tq20_s: float = Field(gt=0, description="q-axis subtransient open-circuit time constant T''q0", json_schema_extra={"unit": "s"})
    saturation: GenrouSaturation | None = Field(
        default=None, description="magnetic saturation {s10, s12}: S(1.0), S(1.2) of the subtransient flux (none: no "
        "saturation)", json_schema_extra={"unit": "-"})

    @model_validator(mode="after")
    def _ordering(self) -> "GenrouParams":
        if not (self.xd_pu >= self.xd1_pu > self.xd2_pu > self.xl_pu):
            raise ValueError("need Xd >= X'd > X''d > Xl")
        if not (self.xq_pu >= self.xq1_pu > self.xq2_pu > self.xl_pu):
            raise ValueError("need Xq >= X'q > X''q > Xl")
        if abs(self.xd2_pu - self.xq2_pu) > 1e-12:
            raise ValueError("the EMT interface of this GENROU needs X''d = X''q")
        return self

    @property
    def x_interface_pu(self) -> float:
        return self.xd2_pu

    def pack(self, row: np.ndarray, **_) -> None:
        self.pack_rotor(row)
        row[K.XD], row[K.XQ], row[K.XD1], row[K.XQ1] = self.xd_pu, self.xq_pu, self.xd1_pu, self.xq1_pu
        row[K.XD2], row[K.XQ2], row[K.XL] = self.xd2_pu, self.xq2_pu, self.xl_pu
        row[L.TD10], row[K.TQ10], row[K.TD20], row[K.TQ20] = self.td10_s, self.tq10_s, self.td20_s, self.tq20_s
        row[L.XINT] = self.x_interface_pu
        row[K.GSA], row[K.GSB] = self.saturation.ab() if self.saturation is not None else (0.0, 0.0)
        row[K.GQD] = (self.xq_pu - self.xl_pu) / (self.xd_pu - self.xl_pu)

    def saturation_factor(self, psi: float) -> float:
        """S_e at a subtransient flux magnitude ``psi`` (0 without saturation)."""
        return self.saturation.factor(psi) if self.saturation is not None else 0.0

    def rotor_angle(self, emf: complex, i: complex) -> float:
        """delta in equilibrium from the EMF phasor ``E''`` and the current ``I`` (module doc)."""
        k = 1.0 + self.saturation_factor(abs(emf)) * (self.xq_pu - self.xl_pu) / (self.xd_pu - self.xl_pu)
        return cmath.phase(k * emf + 1j * (self.xq_pu - self.x_interface_pu) * i)

    def init_states(self, i_dq: complex, e_dq: complex, x: np.ndarray) -> float:
        """Rotor states at equilibrium for the dq current and EMF (rotor frame, q axis
        from :meth:`rotor_angle`); returns Efd."""
        i_d, i_q = i_dq.real, i_dq.imag
        psi2d, psi2q = e_dq.imag, -e_dq.real  # e'' = j psi'' at w = 1
        se = self.saturation_factor(abs(e_dq))
        gqd = (self.xq_pu - self.xl_pu) / (self.xd_pu - self.xl_pu)
        x[L.EQ1] = psi2d + (self.xd1_pu - self.xd2_pu) * i_d
        x[L.ED1] = (self.xq_pu - self.xq1_pu) * i_q + se * gqd * psi2q
        x[L.PSI2Q] = -x[L.ED1] - (self.xq1_pu - self.xl_pu) * i_q
        x[L.PSI1D] = x[L.EQ1] - (self.xd1_pu - self.xl_pu) * i_d
        return x[L.EQ1] + (self.xd_pu - self.xd1_pu) * i_d + se * psi2d


PARAMS = (GenrouParams,)


def derive(row: np.ndarray) -> None:
    """Reciprocals and ratios (the step divides nothing)."""
    inv = lambda x: 1.0 / x if x != 0.0 else 0.0  # noqa: E731
    row[K.ITQ10], row[K.ITD20], row[K.ITQ20] = inv(row[K.TQ10]), inv(row[K.TD20]), inv(row[K.TQ20])
    xd1l, xq1l = row[K.XD1] - row[K.XL], row[K.XQ1] - row[K.XL]
    row[K.KD1], row[K.KD2] = (row[K.XD2] - row[K.XL]) / xd1l, (row[K.XD1] - row[K.XD2]) / xd1l
    row[K.KQ1], row[K.KQ2] = (row[K.XQ2] - row[K.XL]) / xq1l, (row[K.XQ1] - row[K.XQ2]) / xq1l
    row[K.CD], row[K.CQ] = (row[K.XD1] - row[K.XD2]) / xd1l**2, (row[K.XQ1] - row[K.XQ2]) / xq1l**2


@jit_inline
def derivs(P, m, x, i_d, i_q, out):
    """Sauer & Pai's sixth-order equations into ``out[m]`` (all but the field
    equation's Efd, machines/kernel.py); returns (T_e, X_ad I_fd)."""
    xd1l = P[m, K.XD1] - P[m, K.XL]
    xq1l = P[m, K.XQ1] - P[m, K.XL]
    xadifd = x[m, L.EQ1] + (P[m, K.XD] - P[m, K.XD1]) * (i_d - P[m, K.CD] * (x[m, L.PSI1D] + xd1l * i_d - x[m, L.EQ1]))
    out[m, L.PSI1D] = (-x[m, L.PSI1D] + x[m, L.EQ1] - xd1l * i_d) * P[m, K.ITD20]
    dq = -x[m, L.ED1] + (P[m, K.XQ] - P[m, K.XQ1]) * (i_q - P[m, K.CQ] * (x[m, L.PSI2Q] + xq1l * i_q + x[m, L.ED1]))
    if P[m, K.GSB] > 0.0:  # saturation on |psi''| (a branch: without it the sums are as they were)
        psi2d = P[m, K.KD1] * x[m, L.EQ1] + P[m, K.KD2] * x[m, L.PSI1D]
        psi2q = -P[m, K.KQ1] * x[m, L.ED1] + P[m, K.KQ2] * x[m, L.PSI2Q]
        psi2 = np.sqrt(psi2d * psi2d + psi2q * psi2q)
        if psi2 > P[m, K.GSA]:
            sat = P[m, K.GSB] * (psi2 - P[m, K.GSA]) ** 2 / psi2
            xadifd += sat * psi2d
            dq += sat * P[m, K.GQD] * psi2q
    out[m, L.ED1] = dq * P[m, K.ITQ10]
    out[m, L.PSI2Q] = (-x[m, L.PSI2Q] - x[m, L.ED1] - xq1l * i_q) * P[m, K.ITQ20]
    psid = -P[m, K.XD2] * i_d + P[m, K.KD1] * x[m, L.EQ1] + P[m, K.KD2] * x[m, L.PSI1D]
    psiq = -P[m, K.XQ2] * i_q - P[m, K.KQ1] * x[m, L.ED1] + P[m, K.KQ2] * x[m, L.PSI2Q]
    return psid * i_q - psiq * i_d, xadifd


@jit_inline
def flux(P, m, XP, F, FP, A, h, q, hp):
    """The subtransient fluxes behind X_int at the predicted states, and their
    derivatives extrapolated to the new time (``q`` = h/h_prev): (psi_d, psi_q,
    dpsi_d/dt, dpsi_q/dt)."""
    w_eq1 = F[m, L.EQ1] + q * (F[m, L.EQ1] - FP[m, L.EQ1])
    w_ed1 = F[m, L.ED1] + q * (F[m, L.ED1] - FP[m, L.ED1])
    w_psi1d = F[m, L.PSI1D] + q * (F[m, L.PSI1D] - FP[m, L.PSI1D])
    w_psi2q = F[m, L.PSI2Q] + q * (F[m, L.PSI2Q] - FP[m, L.PSI2Q])
    psid = P[m, K.KD1] * XP[m, L.EQ1] + P[m, K.KD2] * XP[m, L.PSI1D]
    psiq = -P[m, K.KQ1] * XP[m, L.ED1] + P[m, K.KQ2] * XP[m, L.PSI2Q]
    dpsid = P[m, K.KD1] * w_eq1 + P[m, K.KD2] * w_psi1d
    dpsiq = -P[m, K.KQ1] * w_ed1 + P[m, K.KQ2] * w_psi2q
    return psid, psiq, dpsid, dpsiq


#: PSS/E DYR records read as this model, with their number of values
DYR = {"GENROU": 14}


def from_dyr(record: str, c: list[float], fail, *, k: float, r_pu: float, **_) -> dict:
    """CONs T'd0 T''d0 T'q0 T''q0 H D Xd Xq X'd X'q X''d Xl S(1.0) S(1.2), on the
    machine base (``k`` = S_base/MBASE converts); ``r_pu`` the RAW's ZSORCE R on the
    machine base."""
    td10, td20, tq10, tq20, h, d, xd, xq, xd1, xq1, xd2, xl = c[:12]
    data = {"model": "genrou", "h_s": h / k, "d_pu": d / k, "ra_pu": r_pu * k,
            "xd_pu": xd * k, "xq_pu": xq * k, "xd1_pu": xd1 * k, "xq1_pu": xq1 * k,
            "xd2_pu": xd2 * k, "xq2_pu": xd2 * k, "xl_pu": xl * k,
            "td10_s": td10, "tq10_s": tq10, "td20_s": td20, "tq20_s": tq20}
    s10, s12 = c[12], c[13]
    if s10 < 0 or s12 < 0:
        fail(f"GENROU S(1.0) = {s10:g}, S(1.2) = {s12:g}: saturation factors must be >= 0")
    if s10 > 0:  # S(1.0) = 0: no saturation (as PSS/E and ANDES)
        if not s12 > 1.2 * s10:
            fail(f"GENROU S(1.0) = {s10:g}, S(1.2) = {s12:g}: the saturation curve through both would "
                 "start at or below zero flux (needs S(1.2) > 1.2 S(1.0))")
        data["saturation"] = {"s10": s10, "s12": s12}
    return data
