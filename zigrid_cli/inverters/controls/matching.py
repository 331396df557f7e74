"""Matching control: the converter's angle follows its DC voltage (Arghir, Jouini, Dörfler).

Per unit on the unit's rating ``S_r`` and the nominal DC voltage ``V_dc,n``
(``v_dc`` pu of V_dc,n, DC currents pu of S_r / V_dc,n, ``ω`` pu of the rated
angular frequency ``ω_b``)::

    ω_unit = 1 + k_θ (v_dc − 1),      dθ/dt = ω_b k_θ (v_dc − 1),      θ_set = θ,   f = f_n ω_unit

With k_θ = 1 (default) this is ω = k_θ,SI v_dc with k_θ,SI = ω_b / V_dc,ref
(Arghir et al.; Tayyebi et al. 2020, eq. of the matching control; the benchmark's
``eta_1 = w_b/Vdc_n``): ω = 1 pu at the nominal DC voltage. The voltage magnitude
is the unit's voltage PI (``c_p``, ``c_i``, ``k_q``), as for droop and VSM.

The DC voltage is regulated by the DC source of ``dc_link: capacitor``
(``inverters/dc_link.py``, which the control needs: ``dc_link: ideal`` is refused),
whose current reference is, with ``P_ref / v_dc,ref = p_dc,0`` (the bridge's
power at the operating point, v_dc,ref = 1)::

    i*_src = k_dc (1 − v_dc) + (1 − k_ff) p_dc,0 + k_ff i_dc
           = k_dc (v_dc,ref − v_dc) + P_ref / v_dc,ref + k_ff (i_dc − P_ref / v_dc,ref)

the proportional DC-voltage regulation K_p = k_dc, the dispatch P_ref / v_dc,ref and
a feed-forward of the bridge's (AC) power, ``i_dc = p_bridge / v_dc``, with weight
``k_ff``. Tayyebi et al.'s benchmark model has ``k_ff = 0`` and
``k_dc = k_θ,SI / (V_dc,n m_p)``, which is ``k_dc = 1 / m_p`` in this per unit (100 for
their m_p = 0.5 Hz per pu at 50 Hz); its conductance G_dc is left out.

Steady state (closed form): ``C_dc dv_dc/dt = 0`` and ``i_src = i*_src`` (inside
the source's limits) give, with ``p_b`` the bridge's power (terminal power plus the
filter's R_f I²)::

    (1 − k_ff) (p_b / v_dc − p_dc,0) = k_dc (1 − v_dc)
    ⇔ k_dc v_dc² − (k_dc + a p_dc,0) v_dc + a p_b = 0,   a = 1 − k_ff   (the root near 1)

and linearised a P-f droop ``Δω = −m_p,eq Δp_b`` with

    m_p,eq = k_θ (1 − k_ff) / (k_dc − (1 − k_ff) p_dc,0)

(the ``− a p_dc,0`` is the constant-power bridge drawing more current as v_dc falls;
the equilibrium needs ``k_dc > a p_dc,0``). ``k_ff = 1`` makes the unit isochronous
(v_dc returns to 1): units in parallel then have no steady-state sharing law; use
``k_ff < 1`` (Tayyebi's 0) for droop-like sharing.

Flat start: the DC dispatch ``p_dc,0`` is the bridge's power as the kernel's DC step
computes it in the steady state (``unit._init_converter``), else a mismatch ε would
settle as a frequency error k_θ ε (1 − k_ff) / k_dc. Known limitation (docs/models.md):
with ``inner: cascaded`` the unit swings unstable after a load step; use ``direct``.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import ConfigDict, Field

from zigrid_cli._numba import jit_inline
from zigrid_cli.inverters import layout as L
from zigrid_cli.inverters.controls.base import ControlLaw
from zigrid_cli.inverters.dc_link import V_DC_FLOOR

K = L.PAR.take("control", "K_THETA")


class MatchingParams(ControlLaw):
    """The matching control's parameters (its DC-voltage regulation is the DC link's
    ``k_dc`` and ``k_ff``), per unit on the rating and the nominal DC voltage."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    control: Literal["matching"] = Field(default="matching", description="the control law (set by the unit's control:)",
                                         json_schema_extra={"unit": "-"})
    k_theta: float = Field(default=1.0, gt=0, description="k_theta: pu frequency per pu DC voltage (1: omega = v_dc / v_dc,ref, "
                           "Tayyebi et al.'s w_b / V_dc,n); needs dc_link: capacitor",
                           json_schema_extra={"unit": "pu/pu"})

    NEEDS_DC_CAPACITOR = True
    UNSUPPORTED_INNER = {"cascaded": "it is unstable after a load step; docs/models.md"}

    def pack(self, row: np.ndarray) -> None:
        row[K.K_THETA] = self.k_theta


PARAMS = (MatchingParams,)


@jit_inline
def derivs(Q, m, Y, wb, out, B):
    # the DC voltage of the last DC step: the DC link advances once per network step
    w = Q[m, K.K_THETA] * (B[m, L.VDC] - 1.0)
    out[m, L.THETA] = wb * w
    B[m, L.FREQ_PU] = 1.0 + w
    return Y[m, L.THETA]


@jit_inline
def bridge_reference(Q, m, B, er, ei):
    """The modulation is not compensated for the DC voltage, so the bridge voltage
    follows v_dc (Arghir et al.; the benchmark model's gain 2/V_dc,n); with a
    compensated bridge the DC-voltage/angle mode grows."""
    vdc = max(B[m, L.VDC], V_DC_FLOOR)
    return er * vdc, ei * vdc
