"""report/png.py against an independent decoder (Pillow reads what we write)."""

from __future__ import annotations

import io

import numpy as np
import pytest
from PIL import Image

from zigrid_cli.report import plots
from zigrid_cli.report.png import encode


def _figure_pixels() -> np.ndarray:
    fig, ax = plots.subplots(figsize=(3, 2))
    ax.plot([0.0, 1.0, 2.0], [1.0, 0.0, 2.0], label="x")
    ax.set(xlabel="time (s)", title="a figure")
    ax.legend()
    fig.set_dpi(plots.DPI)
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba()).copy()


def test_opaque_figure_round_trips_as_rgb():
    px = _figure_pixels()
    data = encode(px, plots.DPI)
    im = Image.open(io.BytesIO(data))
    im.load()
    assert im.mode == "RGB" and im.size == (px.shape[1], px.shape[0])
    assert np.array_equal(np.asarray(im), px[..., :3])
    assert im.info["dpi"] == pytest.approx((plots.DPI, plots.DPI), abs=0.01)
    assert encode(px, plots.DPI) == data  # the same pixels, the same bytes


def test_transparent_pixels_keep_their_alpha():
    rng = np.random.default_rng(3)
    px = rng.integers(0, 256, size=(17, 23, 4), dtype=np.uint8)
    im = Image.open(io.BytesIO(encode(px, 72.0)))
    assert im.mode == "RGBA"
    assert np.array_equal(np.asarray(im), px)


def test_refuses_other_arrays():
    with pytest.raises(ValueError):
        encode(np.zeros((4, 4, 3), np.uint8), 100.0)
