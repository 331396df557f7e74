"""A figure drawn again with new data (report/plots.py reuses a figure of the same
layout) is the same PNG, byte for byte, as the figure drawn new."""

from __future__ import annotations

import io

import numpy as np

from zigrid_cli.report import plots


def _cols(scale: float):
    t = np.linspace(0.0, 2.0, 2001)
    cols = {"time_s": t, "system_freq_hz": 60 - scale * 0.1 * t}
    for u, b in (("G1", 1), ("G2", 2)):
        cols |= {f"{u}_freq_hz": 60 - scale * 0.1 * np.sin(t * b), f"bus{b}_v_kv": 16.5 + scale * np.cos(t),
                 f"{u}_p_mw": 100 * scale + t, f"{u}_q_mvar": 10 + scale * t**2, f"bus{b}_v_pu": 1.0 - 0.01 * scale * t}
    return cols


def _png(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, dpi=110, pil_kwargs={"compress_level": 1})
    return buf.getvalue()


def test_reused_figure_is_the_new_figure():
    a, b = _cols(1.0), _cols(3.0)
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
