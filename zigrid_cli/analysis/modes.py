"""Modes of the EMT model: Floquet multipliers of its monodromy matrix, their
frequencies resolved from the eigenvectors, damping ratios, participation factors
and mode shapes (:mod:`zigrid_cli.analysis.floquet` builds the matrix).

For a multiplier μ with right eigenvector v and left eigenvector w (w^H Ψ = μ w^H):

- exponent λ = ln(μ)/T_M + j 2π k/T_M, with k the harmonic that dominates the
  eigenvector's trajectory in the synchronous frame (floquet.py); frequency
  f = Im λ / 2π (Hz, in the dq frame), damping ratio ζ = −Re λ / |λ|;
- participation of state i: p_i = |w̄_i v_i| / Σ_j |w̄_j v_j| (Pérez-Arriaga,
  Verghese & Schweppe 1982; invariant to the states' scaling), summed over the
  states of a unit, of a network element, or of one state of a unit (its value,
  derivative and prediction memories together; the phases of a branch together);
- mode shape: v on each unit's speed (a machine's OMEGA, an inverter control's
  W, else its angle THETA), scaled so that the largest is 1 ∠ 0.

Multipliers smaller than ``MU_MIN`` are below the finite differences' noise (a
decay by e^-20 or more within T_M): they are left out, as is every multiplier's
conjugate (one mode per pair, reported with f ≥ 0).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from zigrid_cli.analysis.floquet import EPS, Channels, Monodromy, monodromy
from zigrid_cli.solver.simulation import Simulation

#: multipliers below this are left out (below the differences' noise)
MU_MIN = 1e-9
#: a multiplier's imaginary part below this (relative) is that of a real multiplier
REAL_TOL = 1e-9
#: multipliers this close to 1 are separated by the one-step map (:func:`_split_unit_cluster`)
CLUSTER_TOL = 1e-3
#: an exponent this small (1/s) is a zero eigenvalue (a free angle), within the differences' noise
ZERO_TOL = 1e-3
#: a decay rate this small (1/s) is neither stable nor unstable within the differences' noise
#: (an undamped loop of lossless inductors, as transformers with R = 0 form)
MARGINAL_TOL = 1e-3
#: the speed state of each family, in order of preference
SPEED_STATES = {"machine": ("OMEGA",), "inverter": ("W", "THETA")}


@dataclass
class ModeSet:
    """The modes of one linearisation, least damped first (the free angle and the
    trapezoidal rule's alternation last).

    Arrays (one entry per mode): ``multiplier`` (μ), ``exponent`` (λ, 1/s, resolved),
    ``freq_hz``, ``damping_ratio``, ``resolved`` (share of the eigenvector's
    trajectory in its dominant harmonic: 1 for a mode of a time-invariant dq model;
    NaN where not resolved). ``participation``: modes × states (each row sums to 1).
    ``right``: states × modes. ``numerical``: the trapezoidal rule's alternation
    (:func:`_split_unit_cluster`), not a mode of the physical model. ``mono``: the linearisation (its states in
    ``mono.info``)."""

    multiplier: np.ndarray
    exponent: np.ndarray
    freq_hz: np.ndarray
    damping_ratio: np.ndarray
    resolved: np.ndarray
    participation: np.ndarray
    right: np.ndarray
    numerical: np.ndarray
    mono: Monodromy

    def __len__(self) -> int:
        return self.multiplier.size

    @property
    def sigma(self) -> np.ndarray:
        return self.exponent.real

    def groups(self, by: str) -> np.ndarray:
        """Each state's group: ``unit`` (a unit's states and its own network branches,
        those of its machine, bridge and filter; the rest as ``network``), ``element`` (a network element or bus; unit states
        under their unit), ``state`` ("G1 OMEGA", "line 5-7 current")."""
        info = self.mono.info
        unit = np.isin(info.family, ("machine", "inverter", "follower"))
        base = np.array([_state_name(q) for q in info.quantity], dtype=object)
        if by == "unit":
            # a unit's own network branches (its machine's, its bridge's and filter's) count as its own
            names = {u.name for u in self.mono.step_map.sim.units} | {u.name for u in self.mono.step_map.sim.inverters}
            own = [next((p for p in o.split(" + ") if p in names), "network") for o in info.owner]
            return np.where(unit, info.owner, np.array(own, dtype=object))
        if by == "element":
            return info.owner
        if by == "state":
            return np.array([f"{o} {q}" for o, q in zip(info.owner, base)], dtype=object)
        raise ValueError(f"participation by unit, element or state, not {by!r}")

    def participation_by(self, mode: int, by: str = "unit") -> list[tuple[str, float]]:
        """[(group, share)] of one mode, largest first."""
        g = self.groups(by)
        names, inv = np.unique(g, return_inverse=True)
        p = np.bincount(inv, weights=self.participation[mode], minlength=names.size)
        order = np.argsort(-p, kind="stable")
        return [(str(names[i]), float(p[i])) for i in order if p[i] > 0]

    def shape(self, mode: int) -> dict[str, complex]:
        """Each unit's speed in the mode's right eigenvector, the largest 1 ∠ 0."""
        info = self.mono.info
        out: dict[str, complex] = {}
        for fam, names in SPEED_STATES.items():
            for owner in dict.fromkeys(info.owner[info.family == fam]):
                for q in names:
                    k = np.flatnonzero((info.family == fam) & (info.owner == owner) & (info.quantity == q))
                    if k.size:
                        out[str(owner)] = complex(self.right[k[0], mode])
                        break
        if out:
            ref = max(out.values(), key=abs)
            if abs(ref) > 0:
                out = {u: z / ref for u, z in out.items()}
        return out

    def kind(self, mode: int) -> str:
        """``numerical`` (the trapezoidal rule's alternation), ``zero`` (|λ| below
        ZERO_TOL: a free angle), ``oscillatory`` or ``real``."""
        if self.numerical[mode]:
            return "numerical"
        lam = self.exponent[mode]
        if abs(lam) < ZERO_TOL:
            return "zero"
        return "oscillatory" if lam.imag > 0 else "real"

    def stable(self, mode: int) -> bool | None:
        """σ < 0; None (marginal) for a free angle, the rule's alternation and a decay
        rate within MARGINAL_TOL of zero."""
        if self.kind(mode) in ("zero", "numerical") or abs(self.exponent[mode].real) < MARGINAL_TOL:
            return None
        return bool(self.exponent[mode].real < 0)

    def unstable(self) -> list[int]:
        """The modes that grow."""
        return [k for k in range(len(self)) if self.stable(k) is False]

    def rows(self, top: int = 3) -> list[dict]:
        """One record per mode: what modes.json and modes.parquet hold."""
        out = []
        for k in range(len(self)):
            units = self.participation_by(k, "unit")
            elems = self.participation_by(k, "element")
            states = self.participation_by(k, "state")
            mu = complex(self.multiplier[k])
            out.append({
                "mode": k + 1,
                "freq_hz": float(self.freq_hz[k]),
                "damping_ratio": float(self.damping_ratio[k]),
                "sigma_per_s": float(self.exponent[k].real),
                "omega_rad_s": float(self.exponent[k].imag),
                "multiplier_abs": abs(mu),
                "multiplier_angle_deg": math.degrees(math.atan2(mu.imag, mu.real)),
                "resolved_share": float(self.resolved[k]),
                "stable": self.stable(k),
                "kind": self.kind(k),
                "participation_units": [{"name": n, "share": p} for n, p in units[:top]],
                "participation_elements": [{"name": n, "share": p} for n, p in elems[:top]],
                "participation_states": [{"name": n, "share": p} for n, p in states[:top]],
                "shape": {u: {"abs": abs(z), "angle_deg": math.degrees(math.atan2(z.imag, z.real))}
                          for u, z in self.shape(k).items()},
            })
        return out

    def table(self):
        """The modes as a pyarrow Table (``.to_pandas()`` gives a DataFrame)."""
        import pyarrow as pa

        rows = self.rows(top=1)
        cols = {c: [r[c] for r in rows] for c in ("mode", "freq_hz", "damping_ratio", "sigma_per_s", "omega_rad_s",
                                                     "multiplier_abs", "multiplier_angle_deg", "resolved_share",
                                                     "stable", "kind")}
        for key, name in (("participation_units", "top_unit"), ("participation_elements", "top_element"),
                          ("participation_states", "top_state")):
            cols[name] = [r[key][0]["name"] if r[key] else None for r in rows]
            cols[name + "_share"] = [r[key][0]["share"] if r[key] else None for r in rows]
        return pa.table(cols)

    def frame(self):
        """The modes as a pandas DataFrame (pandas needed)."""
        return self.table().to_pandas()


def _state_name(q: str) -> str:
    """A state's name without its memory's tag: 'OMEGA (F)' -> 'OMEGA'."""
    return re.sub(r" \((F|FP|XP|YP|W)\)$", "", q)


def analyse(sim: Simulation, *, fmax: float | None = None, resolve: bool = True,
            mono: Monodromy | None = None) -> ModeSet:
    """The modes of ``sim`` about its present (steady) state: the monodromy matrix
    (:func:`floquet.monodromy`), its eigen-decomposition, each mode's frequency
    resolved from its eigenvector's trajectory, participation and shape. ``fmax``
    (Hz): keep the modes up to it. ``sim`` is left at its state."""
    mono = mono or monodromy(sim)
    T = mono.period_s
    mu, wl, vr = scipy.linalg.eig(mono.matrix, left=True, right=True)
    numerical = np.zeros(mu.size, bool)
    cl = np.flatnonzero(np.abs(mu - 1.0) < CLUSTER_TOL)
    if cl.size:
        wl[:, cl], vr[:, cl], numerical[cl] = _split_unit_cluster(mono, wl[:, cl], vr[:, cl])
        mu[cl] = mu[cl].real  # one real multiplier each (the cluster's spread is the differences' noise)
    keep = np.flatnonzero((np.abs(mu) >= MU_MIN) & (mu.imag >= -REAL_TOL * np.abs(mu)))
    # the conjugate of a real multiplier's twin: a real multiplier once
    mu, wl, vr, numerical = mu[keep], wl[:, keep], vr[:, keep], numerical[keep]
    lam0 = np.log(mu.astype(complex)) / T
    shift = np.zeros(mu.size)
    share = np.full(mu.size, np.nan)
    if resolve and mu.size:
        phys = np.flatnonzero(~numerical)
        shift[phys], share[phys] = _resolve(mono, vr[:, phys], lam0[phys])
    lam = lam0 + 2j * math.pi * shift / T
    # the trapezoidal rule's alternation, (-1)^k, at 1/(2h) in the phase quantities
    f_alt = 1.0 / (2.0 * mono.dt) - mono.step_map.sim.net.frequency_hz
    lam[numerical] = lam0[numerical].real + 2j * math.pi * f_alt
    # one mode per conjugate pair, with f >= 0 (a resolved exponent may land below zero)
    lam = np.where(lam.imag < 0, lam.conj(), lam)
    f = lam.imag / (2 * math.pi)
    zeta = np.where(np.abs(lam) > 0, -lam.real / np.where(np.abs(lam) > 0, np.abs(lam), 1.0), 1.0)
    pf = np.abs(np.conj(wl) * vr)
    pf = (pf / pf.sum(axis=0, keepdims=True)).T
    sel = np.arange(mu.size) if fmax is None else np.flatnonzero(f <= fmax)
    # least damped first; the free angle and the rule's alternation, whose damping means
    # nothing, after the rest
    marked = numerical | (np.abs(lam) < ZERO_TOL)
    order = sel[np.lexsort((f[sel], zeta[sel], marked[sel]))]
    return ModeSet(mu[order], lam[order], f[order], zeta[order], share[order], pf[order], vr[:, order],
                   numerical[order], mono)


def _split_unit_cluster(mono: Monodromy, wl: np.ndarray, vr: np.ndarray):
    """Separate the multipliers at 1 by the step map of one step.

    Over T_M an even number of steps, two kinds of mode have μ = 1: a free angle
    (λ = 0) and the trapezoidal rule's undamped alternation, a sign change every
    step, of inductors in series whose common current carries no node between them
    (the sections of a machine folded with its transformer, network/merge.py: their
    histories' difference changes sign each step and nothing else sees it, a
    property of the rule and of the model, which no event excites). Their
    eigenvectors mix freely. Within their subspace B the one-step map Φ_0 acts as
    C = B⁺ Φ_0 B, whose eigenvalues are near +1 (a slow mode: one step turns the
    phase quantities by ω_n h only) or −1 (the alternation): its eigenvectors P give
    the separated modes B P, and the left vectors follow from w^H v = 1.
    Returns (left, right, numerical)."""
    sm = mono.step_map
    base = sm.run(steps=1)[mono.keep]
    full = np.zeros(sm.n)
    img = np.zeros_like(vr)
    for j in range(vr.shape[1]):
        u = vr[:, j] / np.max(np.abs(vr[:, j]) / sm.scale[mono.keep])
        col = np.zeros(vr.shape[0], complex)
        for part, unit in ((u.real, 1.0), (u.imag, 1j)):
            if np.any(part):
                full[:] = 0.0
                full[mono.keep] = part
                col += unit * (sm.run(sm.x0 + EPS * full, steps=1)[mono.keep] - base) / EPS
        img[:, j] = col * np.max(np.abs(vr[:, j]) / sm.scale[mono.keep])
    sm.restore()
    C = np.linalg.lstsq(vr, img, rcond=None)[0]
    z, P = np.linalg.eig(C)
    right = vr @ P
    G = np.conj(wl).T @ right  # (W^H B P): the new right vectors in the old left basis
    left = wl @ np.linalg.inv(G).conj().T
    return left, right, z.real < 0


def _resolve(mono: Monodromy, vr: np.ndarray, lam0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For each eigenvector, the multiple k of 2π/T_M that its exponent lacks, and
    the coherence of the estimate. The eigenvector's trajectory over the M steps in
    the synchronous frame, δx(t), is e^{λt} times a constant for a mode of a
    time-invariant dq model, so its per-step multiplier z (least squares over the
    steps and the channels) gives Im λ = arg(z)/h within ±π/h, and k is the multiple
    of 2π/T_M nearest to Im λ − Im λ0. The coherence |Σ δx_s* δx_{s+1}| /
    (Σ|δx_s|² Σ|δx_{s+1}|²)^½ is 1 for such a mode, lower where the trajectory is not
    one exponential in that frame (a decaying DC offset of phase currents shows at
    ±f_n there).

    The channels are three groups, each estimated on its own, and the estimate of
    the group with the most of the trajectory's energy is taken: the phase
    quantities' space vectors d + jq, their counterparts d − jq, and the rest (zero
    sequences, unit states). A decaying DC offset of the phase currents (a real
    multiplier) turns at −ω_n in the first group, at +ω_n in the second and not at
    all in a zero sequence; mixed, the rotations would average away. Such offsets
    of a grounded three-phase element come three at a time with one multiplier (one
    per phase), whose eigenvectors mix the sequences freely: they are reported at
    f_n, each."""
    sm = mono.step_map
    ch = Channels(sm.sim)
    base = sm.trajectory(None, ch)
    pos, neg, rest = ch.groups()
    T = mono.period_s
    full = np.zeros(sm.n)
    shifts = np.zeros(lam0.size)
    shares = np.zeros(lam0.size)
    for k in range(lam0.size):
        v = vr[:, k]
        u = v / np.max(np.abs(v) / sm.scale[mono.keep])
        parts = []
        for comp in (u.real, u.imag):
            if not np.any(comp):
                parts.append(np.zeros_like(base))
                continue
            full[:] = 0.0
            full[mono.keep] = comp
            parts.append((sm.trajectory(sm.x0 + EPS * full, ch) - base) / EPS)
        dx = parts[0] + 1j * parts[1]
        best = None
        for g in (pos, neg, rest):
            # the per-step multiplier in the synchronous frame, least squares over the steps
            # (energy-weighted: a strongly damped mode's noisy tail does not count)
            a, b = dx[:-1, g], dx[1:, g]
            num = np.vdot(a, b)
            den = math.sqrt(float(np.vdot(a, a).real * np.vdot(b, b).real))
            energy = float(np.vdot(dx[:, g], dx[:, g]).real)
            if den > 0.0 and (best is None or energy > best[0] * (1 + 1e-9)):
                best = (energy, num, den)
        if best is None:
            shares[k] = np.nan
            continue
        _, num, den = best
        omega = math.atan2(num.imag, num.real) / mono.dt
        shifts[k] = round((omega - lam0[k].imag) * T / (2 * math.pi))
        shares[k] = abs(num) / den
    return shifts, shares
