"""SCRX bus-fed or solid-fed static (SCR bridge) exciter, as PSS/E models it (PSS/E
Model Library, SCRX; OpenIPSL's Electrical/Controls/PSSE/ES/SCRX.mo reads it the
same way). Per unit (field voltage and terminal voltage on the machine's base), time
constants in s::

    V_A  = (1 + s T_A)/(1 + s T_B) (V_ref - V_c + V_S),   T_A = (T_A/T_B) T_B   (T_B = 0: V_A = V_i)
    T_E dE/dt = K V_A - E,   E in [E_min, E_max]           (non-windup; T_E = 0: E = clamp(K V_A))
    E_bridge = E_T E (CSWITCH = 0, bus fed)  or  E (CSWITCH = 1, solid fed)
    Efd  = E_bridge                          while X_ad I_fd >= 0, or always when r_c/r_fd = 0
         = -(r_c/r_fd) X_ad I_fd              while X_ad I_fd < 0 and r_c/r_fd > 0

``V_c`` is the voltage the exciter regulates (the terminal voltage magnitude, or a
compensator's, ieeevc.py); ``E_T`` the terminal voltage magnitude |v_d + j v_q|
itself (PSS/E's ETERM: a compensator does not change the bridge's supply). No
transducer lag (PSS/E's SCRX has none).

Negative field current (CON r_c/r_fd): PSS/E's note reads 0 as an exciter that can
carry negative field current (Efd = E_bridge always) and > 0 (typically 10) as one
that cannot: while the field current X_ad I_fd (the machine model's, the same
quantity the field equation uses) is negative the bridge blocks and the field
discharges through the crowbar resistance r_c, Efd = -(r_c/r_fd) X_ad I_fd, which
opposes the negative current. (OpenIPSL's NegCurLogic gives Efd = 0 for r_c/r_fd = 0
with a negative current; this follows PSS/E's note.) The switch is taken on the
field current at each evaluation; it only acts when X_ad I_fd < 0 (a pole slip, a
large load rejection), never at a normal operating point.

States XLL (the lead-lag, common.py) and VR (E, the lag's output before the bridge
multiplier). Initialised at equilibrium from the machine's Efd (V_S = 0):
E = Efd / E_T (bus fed) or Efd (solid fed), inside [E_min, E_max] (else an error);
V_A = E / K, V_ref = V_c + E / K.

PSS/E DYR record (8 CONs): TA/TB TB K TE EMIN EMAX CSWITCH rc/rfd.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from zigrid_cli._numba import jit_inline
from zigrid_cli.machines import layout as L
from zigrid_cli.machines.exciters import common
from zigrid_cli.machines.exciters.common import inv, lag_aw, lead_lag
from zigrid_cli.machines.limits import check_within

K = L.PAR.take("exciter", "TR", "TB", "TC", "KA", "TE", "VRMAX", "VRMIN", "ITE", "CSW", "RCRFD")
S = L.STATE.take("exciter", "XLL", "VR")


class ScrxParams(BaseModel):
    """SCRX static exciter data (bus or solid fed, SCR bridge), per unit (field and
    terminal voltage on the machine's base), time constants in s."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    model: Literal["scrx"] = Field(default="scrx", description="exciter model", json_schema_extra={"unit": "-"})
    ta_tb: float = Field(ge=0, description="lead-lag ratio T_A/T_B", json_schema_extra={"unit": "-"})
    tb_s: float = Field(ge=0, description="lead-lag lag time constant T_B (0: no lead-lag)", json_schema_extra={"unit": "s"})
    k: float = Field(gt=0, description="gain K", json_schema_extra={"unit": "pu/pu"})
    te_s: float = Field(ge=0, description="exciter time constant T_E (0: no lag)", json_schema_extra={"unit": "s"})
    e_min_pu: float = Field(description="lower limit E_min of the bridge's control signal (times E_T when bus fed)",
                            json_schema_extra={"unit": "pu"})
    e_max_pu: float = Field(description="upper limit E_max of the bridge's control signal (times E_T when bus fed)",
                            json_schema_extra={"unit": "pu"})
    bus_fed: bool = Field(default=True, description="bus fed (PSS/E CSWITCH = 0: the output times the terminal "
                          "voltage) or solid fed (CSWITCH = 1)", json_schema_extra={"unit": "-"})
    rc_rfd: float = Field(default=0.0, ge=0, description="crowbar to field resistance ratio r_c/r_fd (0: the "
                          "exciter carries negative field current; > 0: it does not, typically 10)",
                          json_schema_extra={"unit": "-"})

    def pack(self, row: np.ndarray, **_) -> None:
        row[K.TR] = 0.0
        row[K.TB], row[K.TC] = self.tb_s, self.ta_tb * self.tb_s
        row[K.KA], row[K.TE] = self.k, self.te_s
        row[K.VRMAX], row[K.VRMIN] = self.e_max_pu, self.e_min_pu
        row[K.CSW] = 0.0 if self.bus_fed else 1.0
        row[K.RCRFD] = self.rc_rfd

    def init_states(self, efd: float, vt: float, x: np.ndarray, row: np.ndarray, *, v_dq: complex | None = None,
                    **_) -> None:
        et = abs(v_dq) if v_dq is not None else vt
        e = efd / et if self.bus_fed else efd
        what = f" (Efd {efd:.3f}, E_T {et:.3f})" if self.bus_fed else ""
        check_within("E", e, self.e_min_pu, self.e_max_pu, "e_max_pu" if e > 0 else "e_min_pu", what)
        x[S.VR], x[S.XLL] = e, e / self.k
        row[L.VREF] = vt + e / self.k


PARAMS = (ScrxParams,)


def derive(row: np.ndarray) -> None:
    common.derive(row)
    row[K.ITE] = inv(row[K.TE])


@jit_inline
def derivs(P, m, x, vt, v_d, v_q, i_d, i_q, w, xadifd, vs, se, out):
    """Derivatives into ``out[m]``; returns Efd."""
    va = lead_lag(P, m, x, out, P[m, L.VREF] - vt + vs)
    e = lag_aw(P, m, x, out, S.VR, P[m, K.KA] * va, P[m, K.ITE], P[m, K.VRMIN], P[m, K.VRMAX])
    if P[m, K.CSW] == 0.0:
        e = e * np.sqrt(v_d * v_d + v_q * v_q)  # bus fed: the bridge's supply is the terminal voltage
    if xadifd < 0.0 and P[m, K.RCRFD] > 0.0:
        return -P[m, K.RCRFD] * xadifd  # the bridge blocks: the field discharges through r_c
    return e


@jit_inline
def clamp(P, m, X, vt):
    """The control signal's non-windup limits on the corrected state."""
    X[m, S.VR] = min(max(X[m, S.VR], P[m, K.VRMIN]), P[m, K.VRMAX])


#: PSS/E DYR records read as this model, with their number of values
DYR = {"SCRX": 8}


def from_dyr(record: str, c: list[float], fail, **_) -> dict:
    """CONs: TA/TB TB K TE EMIN EMAX CSWITCH rc/rfd."""
    if c[6] not in (0.0, 1.0):
        fail(f"CSWITCH = {c[6]:g}: must be 0 (bus fed) or 1 (solid fed)", field="CSWITCH")
    if c[7] < 0:
        fail(f"rc/rfd = {c[7]:g}: must be >= 0", field="rc/rfd")
    out = dict(zip(("ta_tb", "tb_s", "k", "te_s", "e_min_pu", "e_max_pu"), c[:6]))
    return {"model": "scrx", **out, "bus_fed": c[6] == 0.0, "rc_rfd": c[7]}
