"""report/plots.py: a figure drawn again with new data (a figure of the same layout
is reused) is the same PNG, byte for byte, as the figure drawn new; the M4 envelope
of a long series draws the same figure as every sample of it."""

from __future__ import annotations

import numpy as np
import pytest

from zigrid_cli.report import plots
from zigrid_cli.report.png import encode


def _cols(scale: float, n: int = 2001):
    t = np.linspace(0.0, 2.0, n)
    cols = {"time_s": t, "system_freq_hz": 60 - scale * 0.1 * t}
    for u, b in (("G1", 1), ("G2", 2)):
        cols |= {f"{u}_freq_hz": 60 - scale * 0.1 * np.sin(t * b), f"bus{b}_v_kv": 16.5 + scale * np.cos(t),
                 f"{u}_p_mw": 100 * scale + t, f"{u}_q_mvar": 10 + scale * t**2, f"bus{b}_v_pu": 1.0 - 0.01 * scale * t}
    return cols


def _pixels(fig) -> np.ndarray:
    fig.set_dpi(plots.DPI)
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba()).copy()


def _png(fig) -> bytes:
    return encode(_pixels(fig), plots.DPI)


@pytest.mark.parametrize("n", [2001, 20001])  # 20001: drawn through the envelope
def test_reused_figure_is_the_new_figure(n):
    a, b = _cols(1.0, n), _cols(3.0, n)
    t = a["time_s"]
    makers = [
        lambda c, title: plots._frequencies(t, c, ["G1", "G2"], title),
        lambda c, title: plots._unit(t, c, "G2", 2, title),
        lambda c, title: plots._bus_voltages(t, c, [1, 2], title),
    ]
    for make in makers:
        plots._FIGURES.clear()
        new = _png(make(a, "case a"))
        make(b, "case b")  # the same layout with other data and texts
        again = _png(make(a, "case a"))
        assert again == new
    plots._FIGURES.clear()
    assert _png(makers[2](b, "case a")) != new  # the data do reach the figure


def _brute_m4(t, y, bins):
    """M4 written out run by run, the definition the vectorised envelope must meet."""
    k = len(t) // bins
    keep = set(range(k * bins, len(t)))
    for j in range(bins):
        run = y[j * k:(j + 1) * k]
        keep |= {j * k, (j + 1) * k - 1, j * k + int(np.argmin(run)), j * k + int(np.argmax(run))}
    keep = sorted(keep)
    return t[keep], y[keep]


def test_envelope_is_m4():
    rng = np.random.default_rng(7)
    t = np.linspace(0.0, 10.0, 20_003)  # not a multiple of the bins: the last samples kept whole
    y = np.cumsum(rng.standard_normal(t.size))
    te, ye = plots.envelope(t, y, 880)
    tb, yb = _brute_m4(t, y, 880)
    assert np.array_equal(te, tb) and np.array_equal(ye, yb)
    assert len(te) <= 4 * 880 + 20_003 % 880
    assert ye.min() == y.min() and ye.max() == y.max()
    assert te[np.argmin(ye)] == t[np.argmin(y)]  # the nadir where it was, at its time
    short = t[:3000], y[:3000]
    assert plots.envelope(*short, 880)[0] is short[0]  # short series whole
    bad = y.copy()
    bad[5000:] = np.nan  # a diverged run: drawn as it is
    assert len(plots.envelope(t, bad, 880)[1]) == t.size


@pytest.mark.parametrize("name", ["frequency", "waveform"])
def test_envelope_draws_the_full_series(name):
    """Closed-form signals at 2 kHz over 10 s, drawn in a run's figure size once with
    every sample and once through the envelope: the rendered pixels agree but for
    antialiasing at a few edge pixels."""
    t = np.linspace(0.0, 10.0, 20_001)
    if name == "frequency":  # a load step's dip and recovery with a 1.3 Hz swing
        y = 60.0 - 0.4 * (1 - np.exp(-np.clip(t - 1.0, 0.0, None) / 2.0)) * (t > 1.0)
        y += 0.02 * np.sin(2 * np.pi * 1.3 * t) * np.exp(-t / 5.0)
    else:  # a 60 Hz phase voltage, 20 % up at 3 s: 600 cycles in 880 pixels
        y = np.sin(2 * np.pi * 60.0 * t) * (1.0 + 0.2 * (t > 3.0))
    images = []
    for tt, yy in ((t, y), plots.envelope(t, y, int(8 * plots.DPI))):
        fig, ax = plots.subplots(figsize=(8, 4.5))
        ax.plot(tt, yy)
        ax.grid(alpha=0.3)
        images.append(_pixels(fig)[..., :3].astype(int))
    diff = np.abs(images[0] - images[1]).max(axis=2)
    assert (diff > 8).mean() < 1e-3  # of 380 000 pixels, fewer than 380 visibly different
    assert diff.max() <= 64  # and none by more than a quarter of the range


def test_prebuilt_figures_are_the_figures_drawn_new(tmp_path):
    """plots.prebuild (the plot worker's, while a run computes) changes no byte of
    the figures drawn afterwards."""
    c = _cols(1.0)
    args = (c, ["G1", "G2"], {"G1": 1, "G2": 2}, [1, 2], "case")
    plots._FIGURES.clear()
    plots.draw(*args, tmp_path / "new")
    plots._FIGURES.clear()
    plots.prebuild(["G1", "G2"], {"G1": 1, "G2": 2}, [1, 2], "case")
    assert len(plots._FIGURES) == 3  # frequencies, one unit layout, bus voltages
    plots.draw(*args, tmp_path / "pre")
    plots._FIGURES.clear()
    names = sorted(p.name for p in (tmp_path / "new").iterdir())
    assert len(names) == 4
    for n in names:
        assert (tmp_path / "pre" / n).read_bytes() == (tmp_path / "new" / n).read_bytes(), n


def test_parts_share_the_figures():
    """Two processes drawing a part each (the plot worker after a layout): every
    unit's figure in exactly one part, the two parts' figure counts within one, and
    the two parts drawn apart write the files drawing all at once writes."""
    for n in range(0, 13):
        names = [f"G{k}" for k in range(n)]
        p0, p1 = plots.parts(names)
        assert sorted(p0 + p1) == sorted(names) and not set(p0) & set(p1)
        assert abs((2 + len(p0)) - len(p1)) <= 1 or n == 0


def test_parts_drawn_apart_are_the_whole(tmp_path):
    c = _cols(1.0)
    for k in (3, 4, 5):
        c |= {f"G{k}_freq_hz": c["G1_freq_hz"], f"G{k}_p_mw": c["G1_p_mw"] + k, f"G{k}_q_mvar": c["G1_q_mvar"]}
    names = ["G1", "G2", "G3", "G4", "G5"]
    buses = {"G1": 1, "G2": 2, "G3": 1, "G4": 2, "G5": 1}
    plots._FIGURES.clear()
    whole = plots.draw(c, names, buses, [1, 2], "case", tmp_path / "whole")
    for part in (0, 1):
        plots._FIGURES.clear()
        plots.prebuild(names, buses, [1, 2], "case", part=part)
        plots.draw(c, names, buses, [1, 2], "case", tmp_path / "parts", part=part)
    plots._FIGURES.clear()
    assert sorted(p.name for p in (tmp_path / "parts").iterdir()) == sorted(p.name for p in whole)
    for p in whole:
        assert (tmp_path / "parts" / p.name).read_bytes() == p.read_bytes(), p.name


def _many(n_bus: int, n_unit: int, seed: int = 3):
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 2.0, 401)
    cols = {"time_s": t, "system_freq_hz": 60 - 0.05 * t}
    for b in range(1, n_bus + 1):
        cols[f"bus{b}_v_pu"] = rng.uniform(0.93, 1.06) + 0.01 * np.sin(rng.uniform(1, 5) * t)
    for k in range(1, n_unit + 1):
        cols[f"G{k}_freq_hz"] = 60 - rng.uniform(0.01, 0.1) * (1 - np.cos(rng.uniform(1, 4) * t))
    return t, cols


def _legend(fig):
    return [x.get_text() for x in fig.axes[0].get_legend().get_texts()]


def test_many_lines_name_the_extremes():
    """Past MAX_NAMED lines, the legend names the extremes (four lowest minima, lowest
    first, then the two highest maxima; for frequencies the six lowest minima) and one
    entry for the rest, drawn in grey: each choice checked against the data."""
    t, cols = _many(39, 14)
    fig = plots._bus_voltages(t, cols, list(range(1, 40)), "x")
    lo = sorted(range(1, 40), key=lambda b: cols[f"bus{b}_v_pu"].min())[:4]
    hi = [b for b in sorted(range(1, 40), key=lambda b: -cols[f"bus{b}_v_pu"].max()) if b not in lo][:2]
    assert _legend(fig) == ["33 other buses"] + [f"bus {b}" for b in lo + hi]
    assert len(fig.axes[0].lines) == 39
    fig = plots._frequencies(t, cols, [f"G{k}" for k in range(1, 15)], "x")
    deep = sorted(range(1, 15), key=lambda k: cols[f"G{k}_freq_hz"].min())[:6]
    assert _legend(fig) == ["8 other units"] + [f"G{k}" for k in deep] + ["system (COI)"]
    t, cols = _many(9, 3)
    assert _legend(plots._bus_voltages(t, cols, list(range(1, 10)), "x")) == [f"bus {b}" for b in range(1, 10)]


def test_bus_voltage_legend_beside_the_axes():
    """The legend sits right of the axes, inside the figure: it hides no trace."""
    t, cols = _many(9, 3)
    fig = plots._bus_voltages(t, cols, list(range(1, 10)), "x")
    fig.set_dpi(plots.DPI)
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    leg, ax = fig.axes[0].get_legend().get_window_extent(r), fig.axes[0].get_window_extent(r)
    assert leg.x0 > ax.x1 and leg.x1 <= fig.bbox.x1
