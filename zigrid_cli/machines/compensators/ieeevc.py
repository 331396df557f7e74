"""IEEEVC voltage compensator (PSS/E; ANDES 2.0.0 andes/models/vcomp/ieeevc.py):
the exciter regulates a voltage compensated by the stator current instead of the
terminal voltage itself. Per unit on the machine's base (R_C, X_C; converted to the
system base when packed, as the currents are)::

    V_c = |V_t + (R_C + j X_C) I_t|

with ``V_t``, ``I_t`` the terminal voltage and the current out of the machine (the
rotor-frame phasors v_d + j v_q, i_d + j i_q: the magnitude is the frame's
invariant). X_C > 0 regulates a point inside the generator step-up transformer
(line-drop compensation), X_C < 0 shares the reactive power among units on one bus
(reactive droop).

A unit's ``compensator:`` block (none: the exciter regulates V_t). The kernel
(machines/kernel.py) passes V_c to the exciter in place of V_t, every model: it
enters the exciter's summing junction (after its transducer lag, when it has one),
and its initialisation (V_ref from V_c0). What the exciter's limits scale with
stays the terminal voltage where the model takes it from v_d, v_q (ESST3A's V_E,
SCRX's bus-fed bridge) and at the corrected-state limits (``clamp``, every model);
ESST1A's and ESDC2A's bus-fed limits inside ``derivs`` take the voltage the exciter
is given, V_c under a compensator (an approximation: the two differ by the
compensation, a few per cent). The stabiliser's voltage input stays V_t. ANDES
2.0.0 does the same: its IEEEVC replaces the exciter's input voltage (``v``, the
transducer's input and V_ref's), and its exciters take their bus-fed limits from the
machine's v_d, v_q.

No states. PSS/E DYR record (2 CONs): RC XC.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from zigrid_cli._numba import jit_inline
from zigrid_cli.machines import layout as L

#: the unit's compensator code (the registry's, 0: none) and R_C, X_C on the system base
K = L.PAR.take("compensator", "VCMP", "CRC", "CXC")


class IeeevcParams(BaseModel):
    """IEEEVC voltage compensator data, per unit on the machine's base."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    model: Literal["ieeevc"] = Field(default="ieeevc", description="compensator model", json_schema_extra={"unit": "-"})
    rc_pu: float = Field(default=0.0, description="compensating resistance R_C (machine base)",
                         json_schema_extra={"unit": "pu"})
    xc_pu: float = Field(default=0.0, description="compensating reactance X_C (machine base; > 0: line-drop "
                         "compensation, < 0: reactive droop)", json_schema_extra={"unit": "pu"})

    def pack(self, row: np.ndarray, k_base: float = 1.0, **_) -> None:
        """``k_base`` = S_base / MBASE: R_C, X_C from the machine's base to the system's."""
        row[K.CRC], row[K.CXC] = self.rc_pu * k_base, self.xc_pu * k_base

    def voltage(self, v: complex, i: complex, k_base: float = 1.0) -> float:
        """V_c of the terminal voltage ``v`` and the current ``i`` out of the machine (system base)."""
        return abs(v + complex(self.rc_pu, self.xc_pu) * k_base * i)


PARAMS = (IeeevcParams,)


@jit_inline
def voltage(P, m, vt, v_d, v_q, i_d, i_q):
    """The compensated voltage V_c = |v + (R_C + j X_C) i| (system base)."""
    re = v_d + P[m, K.CRC] * i_d - P[m, K.CXC] * i_q
    im = v_q + P[m, K.CRC] * i_q + P[m, K.CXC] * i_d
    return np.sqrt(re * re + im * im)


#: PSS/E DYR records read as this model, with their number of values
DYR = {"IEEEVC": 2}


def from_dyr(record: str, c: list[float], fail, **_) -> dict:
    """CONs: RC XC (machine base)."""
    return {"model": "ieeevc", "rc_pu": c[0], "xc_pu": c[1]}
