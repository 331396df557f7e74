"""An inverter unit (two-level converter, averaged or switching; grid-forming or
grid-following by its control law), its network branch and its initialisation.

Circuit (docs/models.md): DC side (``dc_link.py``: ideal, or a capacitor fed by a
limited source) -> bridge (``converter/``: averaged or switching) -> R_f + L_f ->
the unit's bus, where the shunt filter capacitor C_f sits -> the unit's step-up
transformer (the grid's).
Filter data per unit on the unit's rating S_r (its MW capacity), converted to the
system base: X_sys = X S_base/S_r, B_sys = B S_r/S_base.

Initialisation from the steady state of the discretised network: with the bridge
EMF phasor E the network was solved with, the unit's output current I (bridge
current) and bus voltage V from that solution: θ = angle(E), ξ = |E| (inner control
``direct``; ``cascaded``: θ = angle(V), ξ = |V|, its loops' integrators from the same
solution), V_ref = V_f = |V|, P_ref = P_f = Re(V I*)/S_r, ω = γ = 0 — every
derivative zero. The DC side starts at v_dc = 1 with the source delivering the
bridge's power Re(E I*)/S_r; a sampled control holds, over its first interval, the
modulating voltages of E at that interval's middle.
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from zigrid_cli.errors import InputError
from zigrid_cli.inverters import CONTROLS, CONVERTERS, DC_LINKS, INNER
from zigrid_cli.inverters import layout as L
from zigrid_cli.inverters.controls.dynamic_vsg import DynamicVsgParams
from zigrid_cli.inverters.converter import ConverterParams
from zigrid_cli.inverters.converter.modulator import references
from zigrid_cli.inverters.current_limit import CurrentLimitParams
from zigrid_cli.inverters.dc_link import DcLinkParams
from zigrid_cli.inverters.inner.cascaded import CascadedParams
from zigrid_cli.inverters.kernel import Inverters
from zigrid_cli.network.builder import PHASES, NetworkBuilder

#: the outer control law's block, told apart by its ``control:`` (the registry's)
ControlParams = CONTROLS.params_union()


class FilterParams(BaseModel):
    """The LC filter: R_f + jX_f in series, shunt B_f at the bus; per unit on the unit's rating."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    r_pu: float = Field(default=0.005, ge=0, description="filter resistance R_f, on the rating", json_schema_extra={"unit": "pu"})
    x_pu: float = Field(default=0.10, gt=0, description="filter reactance X_f at rated frequency, on the rating",
                        json_schema_extra={"unit": "pu"})
    b_pu: float = Field(default=0.05, ge=0, description="filter capacitor susceptance B_f at rated frequency, on the rating "
                        "(the switching model needs b_pu > 0)", json_schema_extra={"unit": "pu"})


class IbrParams(BaseModel):
    """An inverter unit: capacities in MW / Mvar (``p_max_mw`` is the
    rating S_r of its per-unit data), the voltage control and the blocks."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    p_max_mw: float = Field(gt=0, description="active-power capacity (also the unit's rating S_r)", json_schema_extra={"unit": "MW"})
    p_min_mw: float = Field(default=0.0, description="lowest active power (negative: it can absorb); below p_max_mw",
                            json_schema_extra={"unit": "MW"})
    q_max_mvar: float = Field(gt=0, description="reactive-power capacity (reported, not enforced by 'direct')",
                              json_schema_extra={"unit": "Mvar"})
    filter: FilterParams = Field(default_factory=FilterParams, description="the LC filter")
    tau_m_s: float = Field(default=0.005, gt=0, description="measurement filter of P, Q, V", json_schema_extra={"unit": "s"})
    c_p: float = Field(default=0.2, ge=0, description="voltage PI: proportional gain (0.5 lets a 1.4 kHz network resonance grow with 3 IBR)",
                       json_schema_extra={"unit": "pu/pu"})
    c_i: float = Field(default=20.0, ge=0, description="voltage PI: integral gain", json_schema_extra={"unit": "1/s"})
    k_q: float = Field(default=0.0, ge=0, description="Q-V droop, pu voltage per pu reactive power (0: none)",
                       json_schema_extra={"unit": "pu/pu"})
    inner: INNER.literal() = Field(  # type: ignore[valid-type]
        default="direct", description="inner control: 'direct' (the paper's: V_set and θ_set to the modulator) "
                                      "or 'cascaded' (dq voltage and current loops, current limit)",
        json_schema_extra={"unit": "-"})
    cascaded: CascadedParams = Field(default_factory=CascadedParams, description="the cascaded inner control (inner: cascaded)")
    current_limit: CurrentLimitParams = Field(default_factory=CurrentLimitParams, description="how the unit limits its current")
    converter: ConverterParams = Field(default_factory=ConverterParams, description="the converter (bridge) model")
    dc_link: DcLinkParams = Field(default_factory=DcLinkParams, description="the DC side")
    control: ControlParams = Field(default_factory=DynamicVsgParams, description="the outer control law (the unit's control:)")

    @model_validator(mode="after")
    def _limits(self) -> "IbrParams":
        if self.p_min_mw >= self.p_max_mw:
            raise ValueError("p_min_mw must be below p_max_mw")
        self.current_limit.check(self.inner)
        self.control.check_unit(self)
        return self

    @property
    def model(self) -> str:
        """The converter model (the scenario loader fills in ``converter.model``)."""
        return self.converter.resolved_model("averaged")

    @property
    def needs_inner_stage(self) -> bool:
        """True unless the inner control is direct without a current limit (the
        kernel's fast path, compiled without the inner stage's hooks)."""
        return self.inner != INNER.none or self.current_limit.resolved_mode(self.inner) != "none"

    @property
    def needs_converter_stage(self) -> bool:
        """True unless averaged, controlled at every step and on an ideal DC source
        (the kernel's fast path)."""
        c = self.converter
        fast = getattr(CONVERTERS.entry(self.model).module, "FAST_PATH", False)
        return not fast or c.sampling(self.model) != "step" or self.dc_link.kind != DC_LINKS.none


@dataclass(frozen=True)
class IbrUnit:
    name: str
    bus: int
    params: IbrParams
    branches: tuple[int, int, int]
    nodes: tuple[int, int, int]
    emf: complex
    sr: float  # rating / system base
    caps: tuple[int, ...] = ()  # the filter capacitor's branches (phases a, b, c), if any

    @staticmethod
    def build(nb: NetworkBuilder, name: str, bus: int, params: IbrParams, s_base_mva: float, v: complex, s: complex) -> "IbrUnit":
        """Add the filter and the bridge branch behind the unit breaker ``UNIT name``;
        ``v``, ``s``: the power-flow voltage and the unit's injection (system base)."""
        wb = 2 * math.pi * nb.frequency_hz
        sr = params.p_max_mw / s_base_mva
        fl = params.filter
        r, x, b = fl.r_pu / sr, fl.x_pu / sr, fl.b_pu * sr
        nodes = nb.bus_nodes[bus]
        i_out = (s / v).conjugate()
        emf = v + complex(r, x) * (i_out + 1j * b * v)  # the bridge also feeds the filter capacitor
        a = cmath.exp(-2j * math.pi / 3)
        ks, caps = [], []
        for p, ph in enumerate(PHASES):
            if b > 0:
                caps.append(nb.capacitor(nodes[p], -1, b / wb, name=f"{name}.cf.{ph}", group=name))
            k = nb.series_rl(nodes[p], -1, r, x / wb, name=f"{name}.{ph}", group=name, emf=emf * a**p, driven=True)
            nb.make_switch(k, True, f"UNIT {name}")
            ks.append(k)
        return IbrUnit(name, bus, params, tuple(ks), nodes, emf, sr, tuple(caps))  # type: ignore[arg-type]


def pack_inverters(units: list[IbrUnit], comp_of: np.ndarray, s_base_mva: float, dt: float,
                   substep: tuple[float, frozenset[str]] | None = None) -> Inverters:
    """``substep``: the substep (s) and the units that run at it (solver/substep.py)."""
    n = len(units)
    h_sub, fast = substep if substep is not None else (dt, frozenset())
    Q = np.zeros((n, L.N_PAR))
    for m, u in enumerate(units):
        p = u.params
        if getattr(CONVERTERS.entry(p.model).module, "NEEDS_FILTER_CAPACITOR", None) and p.filter.b_pu <= 0:
            raise InputError(f"unit {u.name}: the {p.model} model needs the filter capacitor (filter.b_pu > 0)",
                             field=f"units.{u.name}.params.filter.b_pu")
        if p.control.NEEDS_DC_CAPACITOR and p.dc_link.kind != "capacitor":
            raise InputError(f"unit {u.name}: control {p.control.control} needs dc_link: capacitor, not {p.dc_link.kind}",
                             field=f"units.{u.name}.params.dc_link.kind")
        Q[m, L.CONTROL] = CONTROLS.of(p.control).code
        p.control.pack(Q[m])
        Q[m, L.SR] = u.sr
        Q[m, L.PMAX] = 1.0
        Q[m, L.PMIN] = p.p_min_mw / p.p_max_mw
        Q[m, L.QMAX] = p.q_max_mvar / p.p_max_mw
        Q[m, L.CP], Q[m, L.CI], Q[m, L.TAU_M] = p.c_p, p.c_i, p.tau_m_s
        Q[m, L.KQ] = p.k_q
        Q[m, L.INNER] = INNER.code(p.inner)
        p.cascaded.pack(Q[m])
        p.current_limit.pack(Q[m], p.inner)
        Q[m, L.XF], Q[m, L.BF], Q[m, L.RF] = p.filter.x_pu, p.filter.b_pu, p.filter.r_pu
        p.converter.pack(Q[m], p.model)
        p.dc_link.pack(Q[m])
        Q[m, L.RATE] = 1.0 if u.name in fast else 0.0
    br = np.array([[comp_of[k] for k in u.branches] for u in units], dtype=np.int64).reshape(n, 3)
    node = np.array([list(u.nodes) for u in units], dtype=np.int64).reshape(n, 3)
    B = np.zeros((n, L.N_ALG))
    B[:, L.ON] = 1.0
    B[:, L.VDC] = 1.0
    z = lambda: np.zeros((n, L.N_STATE))  # noqa: E731
    return Inverters(Q, z(), z(), z(), z(), z(), B, br, node, np.array([dt, h_sub]))


def init_inverters(units: list[IbrUnit], iv: Inverters, i_out: list[complex], v: list[complex],
                   i_cap: list[complex], wb: float) -> None:
    """``i_out``: bridge currents, ``v``: bus voltages, ``i_cap``: filter capacitor
    currents (phase-a phasors of the discrete steady state, system base); ``wb``
    the rated angular frequency."""
    for m, u in enumerate(units):
        _init_control(m, u, iv, i_out[m], v[m], i_cap[m], wb)
        _init_converter(m, u, iv, i_out[m], wb)


def _init_converter(m: int, u: IbrUnit, iv: Inverters, i_out: complex, wb: float) -> None:
    Q, B = iv.Q, iv.B
    p_bridge = (u.emf * i_out.conjugate()).real / u.sr
    if Q[m, L.DCLINK] == L.DCLINK_CAPACITOR and not Q[m, L.IDC_MIN] <= p_bridge <= Q[m, L.IDC_MAX]:
        side = "i_min_pu" if p_bridge < Q[m, L.IDC_MIN] else "i_max_pu"
        raise InputError(f"unit {u.name}: the power flow asks {p_bridge:.2f} pu of DC current, outside the "
                         f"DC source's limits [{Q[m, L.IDC_MIN]:g}, {Q[m, L.IDC_MAX]:g}] pu",
                         field=f"units.{u.name}.params.dc_link.{side}")
    steady = getattr(CONVERTERS.entry(u.params.model).module, "steady_dc_power", None)
    if u.params.control.NEEDS_DC_CAPACITOR and steady is not None:
        # the DC current the kernel computes in this steady state (averaged, endpoint EMFs: the
        # product of the step means of the EMF and the current, kernel._dc_side); a control whose
        # frequency follows the DC voltage turns a DC mismatch into a frequency error (matching:
        # k_θ ε / k_dc), so it starts from this one
        p_bridge = steady(p_bridge, Q[m], wb, float(iv.hp[int(Q[m, L.RATE])]))
    Q[m, L.PDC] = p_bridge
    B[m, L.IDC] = B[m, L.ISRC] = p_bridge  # at v_dc = 1
    ts = Q[m, L.TS]
    if ts > 0.0:
        e_mid = u.emf * cmath.exp(1j * wb * 0.5 * ts)
        B[m, L.REF_A], B[m, L.REF_B], B[m, L.REF_C] = references(Q, m, e_mid.real, e_mid.imag)
        B[m, L.T_NEXT], B[m, L.T_LAST] = ts, 0.0
        th = wb * ts + B[m, L.THSET]
        B[m, L.COS_T], B[m, L.SIN_T] = math.cos(th), math.sin(th)
        iv.YP[m] = iv.Y[m]


def _check_limit(u: IbrUnit, q: np.ndarray, i_pre: float) -> None:
    """A limit at or below the pre-fault current would act from the first step: no steady start."""
    mode = q[L.LIM_MODE]
    if mode == L.LIMIT_NONE:
        return
    what, lim = ("i_th_pu", q[L.I_TH]) if mode == L.LIMIT_VIRTUAL_IMPEDANCE else ("i_max_pu", q[L.IMAX])
    if i_pre >= lim:
        raise InputError(f"unit {u.name}: the power flow asks {i_pre:.3f} pu of current, at or above the limit's "
                         f"{lim:g} pu: the limit must lie above the pre-fault current",
                         field=f"units.{u.name}.params.current_limit.{what}")


def _init_control(m: int, u: IbrUnit, iv: Inverters, i_out: complex, v: complex, i_cap: complex, wb: float) -> None:
    Q, Y, B = iv.Q, iv.Y, iv.B
    s = v * i_out.conjugate() / u.sr
    if not Q[m, L.PMIN] - 1e-9 <= s.real <= Q[m, L.PMAX] + 1e-9:
        side = "p_min_mw" if s.real < Q[m, L.PMIN] else "p_max_mw"
        raise InputError(f"unit {u.name}: the power flow asks {s.real * u.params.p_max_mw:.1f} MW, "
                         f"outside its limits [{u.params.p_min_mw:g}, {u.params.p_max_mw:g}] MW",
                         field=f"units.{u.name}.params.{side}")
    inner = INNER.entry(u.params.inner).module
    ref = inner.set_point(v, u.emf)  # the filter voltage (cascaded) or the bridge EMF (direct)
    Y[m, L.THETA] = cmath.phase(ref)
    Y[m, L.XI] = abs(ref)
    Y[m, L.VF] = abs(v)
    Y[m, L.PF] = s.real
    Y[m, L.QF] = s.imag
    Q[m, L.VREF] = abs(v)
    Q[m, L.PREF] = s.real
    Q[m, L.QREF] = s.imag
    B[m, L.P], B[m, L.Q], B[m, L.V] = s.real, s.imag, abs(v)
    B[m, L.P_INST], B[m, L.Q_INST] = s.real, s.imag
    B[m, L.VSET], B[m, L.THSET] = abs(ref), cmath.phase(ref)
    B[m, L.I_PH] = abs(i_out) / u.sr  # the peak over a cycle (the instantaneous max varies by 13 %)
    _check_limit(u, Q[m], abs(i_out) / u.sr)
    B[m, L.IMAG_F] = abs(i_out) / u.sr
    # hp[rate]: the unit's own step (the run's, or its substep)
    inner.init(Q[m], Y[m], B[m], ref, v, i_out, i_cap, u.emf, u.sr, wb, float(iv.hp[int(Q[m, L.RATE])]))
    B[m, L.FREQ_PU] = 1.0
    u.params.control.init_run(Q[m], wb)
    Q[m, L.NO_PQF] = 0.0 if u.params.control.READS_PQ else 1.0
    Q[m, L.RN_S] = Q[m, L.RN] / Q[m, L.SR]  # the neutral's R_n on the system base (inner/cascaded.neutral)
    u.params.control.init_states(Q[m], Y[m], B[m], s, ref)
    B[m, L.I_PU] = abs(i_out) / u.sr
