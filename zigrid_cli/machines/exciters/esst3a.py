"""ESST3A static exciter with a compound power source (IEEE 421.5 ST3A; PSS/E;
ANDES 2.0.0 andes/models/exciter/esst3a.py). Per unit, time constants in s; ``V``
and ``I`` the terminal voltage and the stator current phasors (I on the machine's
rating, as the DYR data are), ``X_ad I_fd`` the field current in pu field voltage::

    T_R dV_m/dt = V_t - V_m                                   (T_R = 0: V_m = V_t)
    V_i  = V_ref - V_m + V_S,    V_l = clamp(V_i, V_Imin, V_Imax)
    V_A  = (1 + s T_C)/(1 + s T_B) V_l                        (T_B = 0: V_A = V_l)
    T_A dV_R/dt = K_A V_A - V_R,   V_R in [V_Rmin, V_Rmax]    (non-windup; T_A = 0: V_R = clamp(K_A V_A))
    V_E  = |K_P e^{j theta_P} V + j (K_I + K_P e^{j theta_P} X_L) I|
    I_N  = K_C X_ad I_fd / V_E,   F_EX = f(I_N)               (rectifier regulation, IEEE 421.5 annex D)
    V_B  = min(V_E F_EX, V_Bmax)
    V_G  = min(K_G Efd, V_Gmax)
    T_M dV_M/dt = K_M (V_R - V_G) - V_M,   V_M in [V_Mmin, V_Mmax]   (non-windup)
    Efd  = V_B V_M

    f(I_N) = 1 (I_N <= 0), 1 - 0.577 I_N (<= 0.433), sqrt(0.75 - I_N^2) (<= 0.75),
             1.732 (1 - I_N) (<= 1), 0 above

No under-excitation limiter (ANDES's UEL input is -9999: the HV gate passes V_l).
ANDES forms V_E with its stator current on the system base; here I is on the
machine's rating (the base of K_I and X_L in PSS/E): the same when MBASE = S_base.

States: VM, XLL (common.py), VR, XI (= V_M); K_P e^{j theta_P}
in KPR + j KPI, (K_I + K_P e^{j theta_P} X_L) S_base/MBASE in KQR + j KQI (for I on
the system base). Efd is not a state (the kernel writes it to A[m, VF]).
Initialised at equilibrium from Efd, V, I (X_ad I_fd = Efd): V_M = Efd / V_B,
V_R = V_M / K_M + V_G, V_A = V_R / K_A, V_ref = V_t + V_A; V_M, V_R, V_A inside
their limits, else an error. T_M = 0 is refused (V_G closes an algebraic loop).
"""

from __future__ import annotations

import cmath
import math
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from zigrid_cli._numba import jit_inline
from zigrid_cli.machines import layout as L
from zigrid_cli.machines.exciters import common
from zigrid_cli.machines.exciters.common import inv, lag_aw, lead_lag, transducer
from zigrid_cli.machines.limits import InitLimitError, check_within

K = L.PAR.take("exciter", "TR", "VIMAX", "VIMIN", "KM", "TC", "TB", "KA", "TA", "VRMAX", "VRMIN", "KG", "VBMAX", "KC",
               "VGMAX", "TMI", "VMMAX", "VMMIN", "KPR", "KPI", "KQR", "KQI", "ITA", "ITM")
S = L.STATE.take("exciter", "VM", "XLL", "VR", "XI", "EFD")


def fex(i_n: float) -> float:
    """The rectifier regulation F_EX(I_N) (IEEE 421.5 annex D)."""
    if i_n <= 0.0:
        return 1.0
    if i_n <= 0.433:
        return 1.0 - 0.577 * i_n
    if i_n <= 0.75:
        return math.sqrt(0.75 - i_n * i_n)
    if i_n <= 1.0:
        return 1.732 * (1.0 - i_n)
    return 0.0


class Esst3aParams(BaseModel):
    """ESST3A data, per unit on the machine's rating (field and terminal voltage, K_I
    and X_L for the stator current), time constants in s, theta_P in degrees."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    model: Literal["esst3a"] = Field(default="esst3a", description="exciter model", json_schema_extra={"unit": "-"})
    tr_s: float = Field(default=0.0, ge=0, description="voltage transducer time constant T_R (0: none)", json_schema_extra={"unit": "s"})
    vi_max_pu: float = Field(description="input limit V_Imax", json_schema_extra={"unit": "pu"})
    vi_min_pu: float = Field(description="input limit V_Imin", json_schema_extra={"unit": "pu"})
    km: float = Field(gt=0, description="inner-loop forward gain K_M", json_schema_extra={"unit": "pu/pu"})
    tc_s: float = Field(default=0.0, ge=0, description="lead-lag lead time constant T_C", json_schema_extra={"unit": "s"})
    tb_s: float = Field(default=0.0, ge=0, description="lead-lag lag time constant T_B (0: no lead-lag)", json_schema_extra={"unit": "s"})
    ka: float = Field(gt=0, description="regulator gain K_A", json_schema_extra={"unit": "pu/pu"})
    ta_s: float = Field(ge=0, description="regulator time constant T_A (0: no lag)", json_schema_extra={"unit": "s"})
    vr_max_pu: float = Field(description="regulator upper limit V_Rmax", json_schema_extra={"unit": "pu"})
    vr_min_pu: float = Field(description="regulator lower limit V_Rmin", json_schema_extra={"unit": "pu"})
    kg: float = Field(ge=0, description="inner-loop feedback gain K_G", json_schema_extra={"unit": "pu/pu"})
    kp: float = Field(gt=0, description="potential circuit gain K_P", json_schema_extra={"unit": "pu/pu"})
    ki: float = Field(ge=0, description="current circuit gain K_I, on the machine rating", json_schema_extra={"unit": "pu/pu"})
    vb_max_pu: float = Field(gt=0, description="power source limit V_Bmax", json_schema_extra={"unit": "pu"})
    kc: float = Field(ge=0, description="rectifier loading factor K_C", json_schema_extra={"unit": "pu/pu"})
    xl_pu: float = Field(ge=0, description="potential source reactance X_L, on the machine rating", json_schema_extra={"unit": "pu"})
    vg_max_pu: float = Field(description="inner-loop feedback limit V_Gmax", json_schema_extra={"unit": "pu"})
    theta_p_deg: float = Field(default=0.0, description="potential circuit phase angle theta_P", json_schema_extra={"unit": "deg"})
    tm_s: float = Field(gt=0, description="inner-loop time constant T_M", json_schema_extra={"unit": "s"})
    vm_max_pu: float = Field(description="inner-loop upper limit V_Mmax", json_schema_extra={"unit": "pu"})
    vm_min_pu: float = Field(description="inner-loop lower limit V_Mmin", json_schema_extra={"unit": "pu"})

    def _kpc(self) -> complex:
        return self.kp * cmath.exp(1j * math.radians(self.theta_p_deg))

    def pack(self, row: np.ndarray, k_base: float = 1.0, **_) -> None:
        """``k_base`` = S_base / MBASE: the stator current from the system base to the machine's."""
        row[K.TR], row[K.VIMAX], row[K.VIMIN], row[K.KM] = self.tr_s, self.vi_max_pu, self.vi_min_pu, self.km
        row[K.TC], row[K.TB], row[K.KA], row[K.TA] = self.tc_s, self.tb_s, self.ka, self.ta_s
        row[K.VRMAX], row[K.VRMIN], row[K.KG], row[K.VBMAX] = self.vr_max_pu, self.vr_min_pu, self.kg, self.vb_max_pu
        row[K.KC], row[K.VGMAX], row[K.TMI] = self.kc, self.vg_max_pu, self.tm_s
        row[K.VMMAX], row[K.VMMIN] = self.vm_max_pu, self.vm_min_pu
        kp = self._kpc()
        kq = (self.ki + kp * self.xl_pu) * k_base
        row[K.KPR], row[K.KPI], row[K.KQR], row[K.KQI] = kp.real, kp.imag, kq.real, kq.imag

    def ve(self, v_dq: complex, i_dq: complex, k_base: float = 1.0) -> float:
        """V_E from the terminal voltage and the stator current (system base, dq or any frame)."""
        kp = self._kpc()
        return abs(kp * v_dq + 1j * (self.ki + kp * self.xl_pu) * k_base * i_dq)

    def init_states(self, efd: float, vt: float, x: np.ndarray, row: np.ndarray, *, v_dq: complex = 1.0,
                    i_dq: complex = 0.0, k_base: float = 1.0, **_) -> None:
        ve = self.ve(v_dq, i_dq, k_base)
        vb = min(ve * fex(self.kc * efd / ve), self.vb_max_pu)
        if vb <= 0:
            raise InitLimitError("kc", f"ESST3A power source V_B = {vb:g} at the power flow (K_C I_N too large)")
        vmi = efd / vb
        check_within("V_M", vmi, self.vm_min_pu, self.vm_max_pu, "vm_max_pu" if vmi > 0 else "vm_min_pu")
        vr = vmi / self.km + min(self.kg * efd, self.vg_max_pu)
        check_within("V_R", vr, self.vr_min_pu, self.vr_max_pu, "vr_max_pu" if vr > 0 else "vr_min_pu")
        va = vr / self.ka
        check_within("V_I", va, self.vi_min_pu, self.vi_max_pu, "vi_max_pu" if va > self.vi_max_pu else "vi_min_pu",
                     " (regulator input)")
        x[S.VM], x[S.XLL], x[S.VR], x[S.XI], x[S.EFD] = vt, va, vr, vmi, efd
        row[L.VREF] = vt + va


PARAMS = (Esst3aParams,)


def derive(row: np.ndarray) -> None:
    common.derive(row)
    row[K.ITA], row[K.ITM] = inv(row[K.TA]), inv(row[K.TMI])


@jit_inline
def derivs(P, m, x, vt, v_d, v_q, i_d, i_q, w, xadifd, vs, se, out):
    """Derivatives into ``out[m]``; returns Efd."""
    vm = transducer(P, m, x, vt, out)
    vi = P[m, L.VREF] - vm + vs
    vl = min(max(vi, P[m, K.VIMIN]), P[m, K.VIMAX])
    va = lead_lag(P, m, x, out, vl)
    vr = lag_aw(P, m, x, out, S.VR, P[m, K.KA] * va, P[m, K.ITA], P[m, K.VRMIN], P[m, K.VRMAX])
    # V_E = |K_P e^{j theta_P} V + j (K_I + K_P e^{j theta_P} X_L) I| (I on the machine base)
    er = P[m, K.KPR] * v_d - P[m, K.KPI] * v_q - (P[m, K.KQR] * i_q + P[m, K.KQI] * i_d)
    ei = P[m, K.KPR] * v_q + P[m, K.KPI] * v_d + (P[m, K.KQR] * i_d - P[m, K.KQI] * i_q)
    ve = np.sqrt(er * er + ei * ei)
    i_n = P[m, K.KC] * xadifd / ve if ve > 0.0 else 0.0
    if i_n <= 0.0:
        f = 1.0
    elif i_n <= 0.433:
        f = 1.0 - 0.577 * i_n
    elif i_n <= 0.75:
        f = np.sqrt(0.75 - i_n * i_n)
    elif i_n <= 1.0:
        f = 1.732 * (1.0 - i_n)
    else:
        f = 0.0
    vb = min(ve * f, P[m, K.VBMAX])
    efd = vb * x[m, S.XI]
    vg = min(P[m, K.KG] * efd, P[m, K.VGMAX])
    d = (P[m, K.KM] * (vr - vg) - x[m, S.XI]) * P[m, K.ITM]
    if (x[m, S.XI] >= P[m, K.VMMAX] and d > 0.0) or (x[m, S.XI] <= P[m, K.VMMIN] and d < 0.0):
        d = 0.0
    out[m, S.XI] = d
    return efd


@jit_inline
def clamp(P, m, X, vt):
    """The regulator's and the inner loop's non-windup limits on the corrected states."""
    X[m, S.VR] = min(max(X[m, S.VR], P[m, K.VRMIN]), P[m, K.VRMAX])
    X[m, S.XI] = min(max(X[m, S.XI], P[m, K.VMMIN]), P[m, K.VMMAX])


#: PSS/E DYR records read as this model, with their number of values
DYR = {"ESST3A": 21}


def from_dyr(record: str, c: list[float], fail, **_) -> dict:
    """CONs: TR VIMAX VIMIN KM TC TB KA TA VRMAX VRMIN KG KP KI VBMAX KC XL VGMAX THETAP
    TM VMMAX VMMIN."""
    keys = ("tr_s", "vi_max_pu", "vi_min_pu", "km", "tc_s", "tb_s", "ka", "ta_s", "vr_max_pu", "vr_min_pu", "kg",
            "kp", "ki", "vb_max_pu", "kc", "xl_pu", "vg_max_pu", "theta_p_deg", "tm_s", "vm_max_pu", "vm_min_pu")
    return dict(zip(keys, c[:21]), model="esst3a")
