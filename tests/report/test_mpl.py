"""report/mpl.py: matplotlib imported without its artists' ``set()`` documentation
draws the same figures, byte for byte, as matplotlib imported as it is; ``set()``
still takes every property and alias, and classes defined afterwards are documented
again. Fresh processes: the import is what is tested."""

from __future__ import annotations

import subprocess
import sys

import numpy as np

DRAW = r"""
import sys
if sys.argv[1] == "plain":
    import matplotlib.figure, matplotlib.backends.backend_agg  # as it is, before zigrid's
import numpy as np
from pathlib import Path
from zigrid_cli.report import plots
t = np.linspace(0.0, 2.0, 4001)
cols = {"time_s": t, "system_freq_hz": 60 - 0.3 * (1 - np.exp(-t)) }
for u, b in (("G1", 1), ("G2", 2)):
    cols |= {f"{u}_freq_hz": cols["system_freq_hz"] + 0.01 * np.sin(7 * t), f"bus{b}_v_kv": 230 + np.cos(3 * t),
             f"{u}_p_mw": 100 + 5 * t, f"{u}_q_mvar": 10 - t}
for b in (1, 2, 3):
    cols[f"bus{b}_v_pu"] = 1.0 - 0.01 * b * t
plots.draw(cols, ["G1", "G2"], {"G1": 1, "G2": 2}, [1, 2, 3], "case", Path(sys.argv[2]))
from matplotlib.lines import Line2D
line = Line2D([0, 1], [0, 1])
line.set(lw=3, color="r", label="x")  # an alias and two properties
assert (line.get_linewidth(), line.get_color(), line.get_label()) == (3, "r", "x")
class Mine(Line2D):
    pass
doc = Mine.set.__doc__ or ""
assert "linewidth" in doc, "a class defined afterwards lost its set() documentation"
print("patched" if "linewidth" not in (Line2D.set.__doc__ or "") else "plain")
"""


def test_same_figures_as_matplotlib_imported_as_it_is(tmp_path):
    seen = {}
    for how in ("plain", "zigrid"):
        r = subprocess.run([sys.executable, "-c", DRAW, how, str(tmp_path / how)], capture_output=True, text=True,
                           timeout=300)
        assert r.returncode == 0, r.stderr
        seen[how] = r.stdout.strip()
    # the zigrid import did skip the documentation (else this compares nothing)
    assert seen == {"plain": "plain", "zigrid": "patched"}
    for name in ("frequencies.png", "unit_G1.png", "unit_G2.png", "bus_voltages.png"):
        assert (tmp_path / "zigrid" / name).read_bytes() == (tmp_path / "plain" / name).read_bytes(), name


def _pixels(fig, canvas) -> np.ndarray:
    canvas(fig)
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba()).copy()


def test_kept_text_layouts_draw_matplotlibs_pixels():
    """The canvas's renderer with its kept glyph layouts and bitmaps draws what
    matplotlib's own canvas draws, the first time and from what it kept."""
    from matplotlib.backends import backend_agg

    from zigrid_cli.report import mpl, plots

    t = np.linspace(0.0, 10.0, 10001)
    cols = {"time_s": t, "bus1_v_kv": 230 + np.cos(3 * t), "G1_p_mw": 100 + 5 * np.sin(t), "G1_q_mvar": 10 - t}
    fig = plots._unit(t, cols, "G1", 1, "case")
    fig.set_dpi(plots.DPI)
    ours = [_pixels(fig, mpl.FigureCanvasAgg) for _ in range(2)]  # the second from the kept layouts
    if mpl._Renderer is not backend_agg.RendererAgg:
        assert mpl._LAYOUTS and mpl._BITMAPS, "nothing kept: this compares nothing"
    plain = _pixels(fig, backend_agg.FigureCanvasAgg)
    assert all((p == plain).all() for p in ours)


def test_a_long_title_rises_above_a_flat_traces_offset_text():
    """A flat trace gets an offset text (1e-6+2.3e2) at the axes' top left; a title long
    enough to reach it must be placed above it (matplotlib's search, which the
    figures keep)."""
    from zigrid_cli.report import plots

    t = np.linspace(0.0, 10.0, 2001)
    cols = {"time_s": t, "bus1_v_kv": 230 + 1e-6 * np.sin(t), "G1_p_mw": 100 + 5 * np.sin(t), "G1_q_mvar": 10 - t}
    fig = plots._unit(t, cols, "G1", 1, "a scenario name of about fifty characters, long")
    fig.set_dpi(plots.DPI)
    fig.canvas.draw()
    ax = fig.axes[0]
    offset = ax.yaxis.get_offset_text()
    assert offset.get_text(), "no offset text: this tests nothing"
    renderer = fig.canvas.get_renderer()
    title, off = ax.title.get_window_extent(renderer), offset.get_window_extent(renderer)
    assert title.x0 < off.x1, "the title does not reach the offset text: this tests nothing"
    assert title.y0 >= off.y1 - 0.5


def test_a_whole_pixel_shift_moves_a_glyph_bitmap_unchanged():
    """What the kept bitmaps rest on: FreeType's bitmap of a glyph placed a whole
    number of pixels further is the same pixels at offsets moved by as many; only an
    empty bitmap (a space) may report other offsets, and it draws nothing."""
    import pytest
    from matplotlib.backends.backend_agg import get_hinting_flag
    from matplotlib.font_manager import FontProperties, fontManager, get_font

    ft2font = pytest.importorskip("matplotlib.ft2font")
    if not hasattr(ft2font, "RenderMode"):
        pytest.skip("matplotlib before 3.11 renders whole strings")
    font = get_font(fontManager._find_fonts_by_props(FontProperties()))
    flags = get_hinting_flag()
    rng = np.random.default_rng(3)
    compared = 0
    for size, turn in ((8, (0x10000, 0, 0, 0x10000)), (10, (0x10000, 0, 0, 0x10000)), (10, (0, -0x10000, 0x10000, 0))):
        font.set_size(size, 110)
        matrix = np.array(turn).reshape(2, 2)
        for item in font._layout("time (s) frequency (Hz) -0.25 59.95 bus 7 V (kV, LL RMS) Q (Mvar)", flags=flags):
            for fx, fy in rng.integers(0, 64, (6, 2)):
                seen = set()
                for kx, ky in ((0, 0), (3, 5), (-7, 11), (640, 480)):
                    item.ft_object.set_size(size, 110)
                    item.ft_object._set_transform(matrix, [int(fx + 64 * kx), int(fy + 64 * ky)])
                    b = item.ft_object._render_glyph(item.glyph_index, flags, ft2font.RenderMode.NORMAL)
                    if b.buffer.size:
                        seen.add((b.buffer.tobytes(), b.buffer.shape, b.left - kx, b.top - ky))
                        compared += 1
                assert len(seen) <= 1
    assert compared > 1000
