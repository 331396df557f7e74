"""One grid-forming inverter against an infinite bus, in the phasor domain.

The quasi-static counterpart of the EMT unit (``inverters/``), written separately
from it: the network and the filter are algebraic at rated frequency (their
electromagnetic modes, > 300 rad/s, are left out), the control is the same set of
equations (docs/models.md, per unit on the unit's rating ``S_r``)::

    τ_m dP_f/dt = P − P_f,   τ_m dQ_f/dt = Q − Q_f,   τ_m dV_f/dt = |V_t| − V_f
    dξ/dt = c_I (V_ref − V_f),     V_set = c_P (V_ref − V_f) + ξ
    τ_ω dω/dt = −ω + α (P_ref − P_f)
    dθ/dt     = ω_b (ω − c_ω γ)
    τ_γ dγ/dt = −γ + max(0, P_f − P_max) + min(0, P_f − P_min)
    α = clip(α_min + c_α |γ|, α_min, α_max),     θ_set = θ − c_θ γ

Network (system base, per unit): the bridge EMF ``E = V_set ∠θ_set`` behind the
filter ``z_f`` at the terminal bus t, which has the filter capacitor; a step-up
transformer ``z_tr`` to the HV bus h, which has a constant-admittance load
``y_load``; a pi line to the infinite bus, ``E_inf`` behind ``z_inf``.
``P + jQ = V_t I*/S_r`` with I the bridge current, as the EMT unit measures.

``jacobian`` linearises the right-hand side by central differences (the matrix A
of the paper's Section III, here with the network and the inner loops in it);
``eigenvalues`` are its eigenvalues.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

STATES = ("P_f", "Q_f", "V_f", "xi", "omega", "theta", "gamma")


@dataclass(frozen=True)
class SmibVsg:
    """Data of the single-inverter system; impedances in pu on the system base."""

    sr: float  # rating / system base
    z_f: complex
    b_f: float
    z_tr: complex
    z_line: complex
    b_line: float  # total line charging
    z_inf: complex
    y_load: complex = 0j
    e_inf: complex = 1.0 + 0j
    w_inf: float = 0.0  # per-unit frequency deviation of the infinite bus
    wb: float = 2 * np.pi * 60.0
    tau_m: float = 0.005
    c_p: float = 0.2
    c_i: float = 20.0
    tau_omega: float = 1.0
    alpha_min: float = 0.005
    alpha_max: float = 0.02
    c_alpha: float = 1.0
    c_theta: float = 3.0
    c_omega: float = 0.3
    tau_gamma: float = 0.1
    p_max: float = 1.0
    p_min: float = 0.0
    p_ref: float = 0.0
    v_ref: float = 1.0
    extra: dict = field(default_factory=dict)

    def with_(self, **kw) -> "SmibVsg":
        return replace(self, **kw)

    def admittance(self) -> np.ndarray:
        """Nodal admittance of buses (t, h, inf) with the filter and the source's Norton branches."""
        Y = np.zeros((3, 3), complex)

        def add(i, j, y):
            Y[i, i] += y
            Y[j, j] += y
            Y[i, j] -= y
            Y[j, i] -= y

        add(0, 1, 1 / self.z_tr)
        add(1, 2, 1 / self.z_line)
        Y[0, 0] += 1j * self.b_f + 1 / self.z_f
        Y[1, 1] += 0.5j * self.b_line + self.y_load
        Y[2, 2] += 0.5j * self.b_line + 1 / self.z_inf
        return Y

    def network(self, e: complex, t: float = 0.0) -> tuple[complex, complex]:
        """Terminal voltage and bridge current (system base) for a bridge EMF e at time t."""
        e_inf = self.e_inf * np.exp(1j * self.wb * self.w_inf * t)
        inj = np.array([e / self.z_f, 0.0, e_inf / self.z_inf])
        v = np.linalg.solve(self.admittance(), inj)
        return complex(v[0]), complex((e - v[0]) / self.z_f)

    def alpha(self, g: float) -> float:
        return min(max(self.alpha_min + self.c_alpha * abs(g), self.alpha_min), self.alpha_max)

    def rhs(self, x: np.ndarray, t: float = 0.0) -> np.ndarray:
        pf, qf, vf, xi, w, th, g = x
        vset = self.c_p * (self.v_ref - vf) + xi
        e = vset * np.exp(1j * (th - self.c_theta * g))
        vt, i = self.network(e, t)
        s = vt * np.conj(i) / self.sr
        pen = max(0.0, pf - self.p_max) + min(0.0, pf - self.p_min)
        return np.array([
            (s.real - pf) / self.tau_m,
            (s.imag - qf) / self.tau_m,
            (abs(vt) - vf) / self.tau_m,
            self.c_i * (self.v_ref - vf),
            (-w + self.alpha(g) * (self.p_ref - pf)) / self.tau_omega,
            self.wb * (w - self.c_omega * g),
            (-g + pen) / self.tau_gamma,
        ])

    def rhs_frame(self, x: np.ndarray) -> np.ndarray:
        """The right-hand side in the frame of the infinite bus (θ relative to it):
        autonomous also when ``w_inf`` is not 0, so it has equilibria to linearise at."""
        d = self.rhs(x, 0.0)
        d[5] -= self.wb * self.w_inf
        return d

    def equilibrium(self, x_guess: np.ndarray) -> np.ndarray:
        """An equilibrium of ``rhs_frame`` near x_guess (for example on a limit)."""
        from scipy.optimize import fsolve

        return fsolve(self.rhs_frame, x_guess, xtol=1e-13)

    def equilibrium_inside(self, p: float, v: float) -> tuple["SmibVsg", np.ndarray]:
        """The steady state delivering p (pu on S_r) at terminal voltage v inside the
        limits (γ = ω = 0); returns the system with P_ref, V_ref set to it."""
        from scipy.optimize import fsolve

        def mis(z):
            vt, i = self.network(z[0] * np.exp(1j * z[1]))
            s = vt * np.conj(i) / self.sr
            return [s.real - p, abs(vt) - v]

        mag, ang = fsolve(mis, [v, 0.1], xtol=1e-14)
        e = mag * np.exp(1j * ang)
        vt, i = self.network(e)
        s = vt * np.conj(i) / self.sr
        sys = self.with_(p_ref=p, v_ref=v)
        return sys, np.array([s.real, s.imag, abs(vt), mag, 0.0, ang, 0.0])

    def jacobian(self, x0: np.ndarray, eps: float = 1e-7) -> np.ndarray:
        n = len(x0)
        A = np.empty((n, n))
        for k in range(n):
            d = np.zeros(n)
            d[k] = eps
            A[:, k] = (self.rhs_frame(x0 + d) - self.rhs_frame(x0 - d)) / (2 * eps)
        return A

    def eigenvalues(self, x0: np.ndarray) -> np.ndarray:
        return np.linalg.eigvals(self.jacobian(x0))
