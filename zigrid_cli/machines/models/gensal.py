"""Salient-pole synchronous machine (PSS/E GENSAL), fifth order.

Per unit on the system base (data on MBASE are converted by :func:`from_dyr`);
time constants in s; ``i_d, i_q`` generator currents (out of the machine) in the
rotor frame (Sauer & Pai's convention, as genrou.py: q axis on the internal EMF);
``w`` rotor speed (pu); ``Efd`` field voltage (pu: 1 pu gives 1 pu of open-circuit
voltage on the air-gap line). The d axis is GENROU's (field winding, E'q with
T'd0, and one damper, psi1d with T''d0); the q axis has only one subtransient
(damper) winding, T''q0, and no transient one::

    T'd0  dE'q/dt   = Efd - X_ad I_fd
    X_ad I_fd       = E'q + (Xd - X'd)[i_d - (X'd - X''d)/(X'd - Xl)^2 (psi1d + (X'd - Xl) i_d - E'q)]
                      + S_e(E'q) E'q
    T''d0 dpsi1d/dt = -psi1d + E'q - (X'd - Xl) i_d
    T''q0 dpsi''q/dt = -psi''q - (Xq - X''q) i_q
    psi''_d = (X''d - Xl)/(X'd - Xl) E'q + (X'd - X''d)/(X'd - Xl) psi1d
    psi_d = -X''d i_d + psi''_d,   psi_q = -X''q i_q + psi''_q
    T_e = psi_d i_q - psi_q i_d
    d delta/dt = w_b (w - 1),      2H dw/dt = T_m - T_e - D (w - 1)

(``psi''_q`` with genrou.py's sign, psi''_q = -E''d; OpenIPSL's GENSAL.mo carries
-psi''_q as its state, T''q0 d(-psi''q)/dt = psi''q + (Xq - X''q) i_q: the same equation.)
The q-axis state kept (column ``PSI2Q``) is the damper flux psi2q of genrou.py's
equations with X'q = Xq, ``psi''_q = (Xq - X''q)/(Xq - Xl) psi2q``, so that

    T''q0 dpsi2q/dt = -psi2q - (Xq - Xl) i_q

is the equation above times (Xq - Xl)/(Xq - X''q). Without saturation the model is
then exactly genrou.py with X'q = Xq and E'd = 0 (its T'q0 equation decays E'd,
and the transient winding carries no flux); ``E'd`` (column ``ED1``) stays zero here.

Saturation (optional, ``saturation: {s10, s12}``): on the d axis only, a function of
E'q as PSS/E's GENSAL (OpenIPSL GENSAL.mo; PowerSystems.jl SalientPoleQuadratic),
quadratic through S(1.0) and S(1.2) (A, B as limits.QuadSaturation),

    S_e(E'q) E'q = B (E'q - A)^2   for E'q > A, else 0

added to the field-current term X_ad I_fd above; no q-axis saturation.

PSS/E's GENSAL has one X'' (X''d = X''q): the stator (with its flux transients) is
the network's R-L branch behind ``e'' = j w psi''`` with X_int = X'' (see
:mod:`zigrid_cli.machines.kernel`), exact, as for GENROU.

Equilibrium (w = 1, ``E''`` the network's EMF phasor behind X'', ``I`` the current
out of the machine; unit.py): the q-axis equation at rest gives psi''_q = -(Xq -
X''q) i_q, i.e. e''_d = (Xq - X''q) i_q, so the q axis lies along

    E'' + j (Xq - X''q) I        (= V + (R_a + j Xq) I: the salient-pole phasor diagram)

whatever the saturation (it is on the d axis only). Then, in the rotor frame with
psi''_d = e''_q, the d-axis equations at rest give

    psi1d = E'q - (X'd - Xl) i_d,   E'q = psi''_d + (X'd - X''d) i_d  (= v_q + R_a i_q + X'd i_d),
    Efd   = X_ad I_fd = E'q (1 + S_e(E'q)) + (Xd - X'd) i_d,
    psi2q = -(Xq - Xl) i_q,

and at no load (I = 0) E'q = |V| and Efd = E'q (1 + S_e(E'q)).
"""

from __future__ import annotations

import cmath
from typing import Literal

import numpy as np
from pydantic import Field, model_validator

from zigrid_cli._numba import jit_inline
from zigrid_cli.machines import layout as L
from zigrid_cli.machines.models.base import MachineParams
from zigrid_cli.machines.models.genrou import GenrouSaturation

# every column is one genrou.py takes, with the same meaning (KQ2: psi''_q / psi2q; GSA, GSB: A, B
# of the saturation curve, here of E'q)
K = L.PAR.take("machine", "XD", "XQ", "XD1", "XD2", "XQ2", "XL", "TD20", "TQ20", "ITD20", "ITQ20", "KD1", "KD2", "KQ2",
               "CD", "GSA", "GSB")


class GensalSaturation(GenrouSaturation):
    """GENSAL saturation, PSS/E's two data: the saturation factor at 1.0 and at 1.2 pu of
    E'q (S(1.0) = 0: none); on the d axis only."""

    s10: float = Field(ge=0, description="saturation factor S(1.0) at E'q = 1.0 pu", json_schema_extra={"unit": "-"})
    s12: float = Field(gt=0, description="saturation factor S(1.2) at E'q = 1.2 pu", json_schema_extra={"unit": "-"})


class GensalParams(MachineParams):
    """GENSAL (salient pole) data, per unit on the system base (100 MVA), time constants
    in s. Needs Xd >= X'd > X''d > Xl and Xq >= X''d (one X'': X''q = X''d)."""

    model: Literal["gensal"] = Field(default="gensal", description="machine model", json_schema_extra={"unit": "-"})
    xd1_pu: float = Field(gt=0, description="transient reactance X'd", json_schema_extra={"unit": "pu"})
    xd2_pu: float = Field(gt=0, description="subtransient reactance X'' (= X''d = X''q: PSS/E's GENSAL has one; "
                          "the EMT interface)", json_schema_extra={"unit": "pu"})
    xl_pu: float = Field(gt=0, description="leakage reactance Xl", json_schema_extra={"unit": "pu"})
    td10_s: float = Field(gt=0, description="d-axis transient open-circuit time constant T'd0", json_schema_extra={"unit": "s"})
    td20_s: float = Field(gt=0, description="d-axis subtransient open-circuit time constant T''d0", json_schema_extra={"unit": "s"})
    tq20_s: float = Field(gt=0, description="q-axis subtransient open-circuit time constant T''q0", json_schema_extra={"unit": "s"})
    saturation: GensalSaturation | None = Field(
        default=None, description="d-axis magnetic saturation {s10, s12}: S(1.0), S(1.2) of E'q (none: no saturation)",
        json_schema_extra={"unit": "-"})

    @model_validator(mode="after")
    def _ordering(self) -> "GensalParams":
        if not (self.xd_pu >= self.xd1_pu > self.xd2_pu > self.xl_pu):
            raise ValueError("need Xd >= X'd > X'' > Xl")
        if not self.xq_pu >= self.xd2_pu:
            raise ValueError("need Xq >= X''")
        return self

    @property
    def x_interface_pu(self) -> float:
        return self.xd2_pu

    def pack(self, row: np.ndarray, **_) -> None:
        self.pack_rotor(row)
        row[K.XD], row[K.XQ], row[K.XD1] = self.xd_pu, self.xq_pu, self.xd1_pu
        row[K.XD2], row[K.XQ2], row[K.XL] = self.xd2_pu, self.xd2_pu, self.xl_pu
        row[L.TD10], row[K.TD20], row[K.TQ20] = self.td10_s, self.td20_s, self.tq20_s
        row[L.XINT] = self.x_interface_pu
        row[K.GSA], row[K.GSB] = self.saturation.ab() if self.saturation is not None else (0.0, 0.0)

    def saturation_factor(self, eq1: float) -> float:
        """S_e at E'q = ``eq1`` (0 without saturation)."""
        return self.saturation.factor(eq1) if self.saturation is not None else 0.0

    def rotor_angle(self, emf: complex, i: complex) -> float:
        """delta in equilibrium from the EMF phasor ``E''`` and the current ``I`` (module
        doc): the q axis along E'' + j (Xq - X'') I."""
        return cmath.phase(emf + 1j * (self.xq_pu - self.x_interface_pu) * i)

    def init_states(self, i_dq: complex, e_dq: complex, x: np.ndarray) -> float:
        """Rotor states at equilibrium for the dq current and EMF (rotor frame, q axis
        from :meth:`rotor_angle`); returns Efd."""
        i_d, i_q = i_dq.real, i_dq.imag
        psi2d = e_dq.imag  # e'' = j psi'' at w = 1
        x[L.EQ1] = psi2d + (self.xd1_pu - self.xd2_pu) * i_d
        x[L.PSI1D] = x[L.EQ1] - (self.xd1_pu - self.xl_pu) * i_d
        x[L.ED1] = 0.0
        x[L.PSI2Q] = -(self.xq_pu - self.xl_pu) * i_q
        return x[L.EQ1] * (1.0 + self.saturation_factor(x[L.EQ1])) + (self.xd_pu - self.xd1_pu) * i_d


PARAMS = (GensalParams,)


def derive(row: np.ndarray) -> None:
    """Reciprocals and ratios (the step divides nothing)."""
    row[K.ITD20], row[K.ITQ20] = 1.0 / row[K.TD20], 1.0 / row[K.TQ20]
    xd1l = row[K.XD1] - row[K.XL]
    row[K.KD1], row[K.KD2] = (row[K.XD2] - row[K.XL]) / xd1l, (row[K.XD1] - row[K.XD2]) / xd1l
    row[K.KQ2] = (row[K.XQ] - row[K.XQ2]) / (row[K.XQ] - row[K.XL])
    row[K.CD] = (row[K.XD1] - row[K.XD2]) / xd1l**2


@jit_inline
def derivs(P, m, x, i_d, i_q, out):
    """The GENSAL equations into ``out[m]`` (all but the field equation's Efd,
    machines/kernel.py); returns (T_e, X_ad I_fd)."""
    xd1l = P[m, K.XD1] - P[m, K.XL]
    eq1 = x[m, L.EQ1]
    xadifd = eq1 + (P[m, K.XD] - P[m, K.XD1]) * (i_d - P[m, K.CD] * (x[m, L.PSI1D] + xd1l * i_d - eq1))
    if P[m, K.GSB] > 0.0 and eq1 > P[m, K.GSA]:  # S_e(E'q) E'q = B (E'q - A)^2
        xadifd += P[m, K.GSB] * (eq1 - P[m, K.GSA]) ** 2
    out[m, L.PSI1D] = (-x[m, L.PSI1D] + eq1 - xd1l * i_d) * P[m, K.ITD20]
    out[m, L.PSI2Q] = (-x[m, L.PSI2Q] - (P[m, K.XQ] - P[m, K.XL]) * i_q) * P[m, K.ITQ20]
    psid = -P[m, K.XD2] * i_d + P[m, K.KD1] * eq1 + P[m, K.KD2] * x[m, L.PSI1D]
    psiq = -P[m, K.XQ2] * i_q + P[m, K.KQ2] * x[m, L.PSI2Q]
    return psid * i_q - psiq * i_d, xadifd


@jit_inline
def flux(P, m, XP, F, FP, A, h, q, hp):
    """The subtransient fluxes behind X'' at the predicted states, and their
    derivatives extrapolated to the new time (``q`` = h/h_prev): (psi_d, psi_q,
    dpsi_d/dt, dpsi_q/dt)."""
    w_eq1 = F[m, L.EQ1] + q * (F[m, L.EQ1] - FP[m, L.EQ1])
    w_psi1d = F[m, L.PSI1D] + q * (F[m, L.PSI1D] - FP[m, L.PSI1D])
    w_psi2q = F[m, L.PSI2Q] + q * (F[m, L.PSI2Q] - FP[m, L.PSI2Q])
    psid = P[m, K.KD1] * XP[m, L.EQ1] + P[m, K.KD2] * XP[m, L.PSI1D]
    psiq = P[m, K.KQ2] * XP[m, L.PSI2Q]
    dpsid = P[m, K.KD1] * w_eq1 + P[m, K.KD2] * w_psi1d
    dpsiq = P[m, K.KQ2] * w_psi2q
    return psid, psiq, dpsid, dpsiq


#: PSS/E DYR records read as this model, with their number of values
DYR = {"GENSAL": 12}


def from_dyr(record: str, c: list[float], fail, *, k: float, r_pu: float, **_) -> dict:
    """CONs T'd0 T''d0 T''q0 H D Xd Xq X'd X''d Xl S(1.0) S(1.2), on the machine base
    (``k`` = S_base/MBASE converts: X k, H / k, D / k); ``r_pu`` the RAW's ZSORCE R on
    the machine base."""
    td10, td20, tq20, h, d, xd, xq, xd1, xd2, xl = c[:10]
    data = {"model": "gensal", "h_s": h / k, "d_pu": d / k, "ra_pu": r_pu * k,
            "xd_pu": xd * k, "xq_pu": xq * k, "xd1_pu": xd1 * k, "xd2_pu": xd2 * k, "xl_pu": xl * k,
            "td10_s": td10, "td20_s": td20, "tq20_s": tq20}
    s10, s12 = c[10], c[11]
    if s10 < 0 or s12 < 0:
        fail(f"GENSAL S(1.0) = {s10:g}, S(1.2) = {s12:g}: saturation factors must be >= 0")
    if s10 > 0:  # S(1.0) = 0: no saturation (as PSS/E)
        if not s12 > 1.2 * s10:
            fail(f"GENSAL S(1.0) = {s10:g}, S(1.2) = {s12:g}: the saturation curve through both would "
                 "start at or below zero E'q (needs S(1.2) > 1.2 S(1.0))")
        data["saturation"] = {"s10": s10, "s12": s12}
    return data
