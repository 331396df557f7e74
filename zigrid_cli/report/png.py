"""PNG files from a rendered figure's pixels, written here rather than by Pillow.

Why: matplotlib hands its RGBA buffer to Pillow, whose PNG encoder tries the five
row filters on every row and keeps the best (adaptive filtering): for a figure of
the run (880 x 770 pixels) that took 33-45 ms at any zlib level, a fifth of the
figure's whole cost, where deflating the unfiltered rows at level 1 takes 9 ms.
The file is ~10 % larger (58 kB against 52 kB); plots with large flat areas
compress well without filtering.

Format (PNG specification, ISO/IEC 15948): signature; IHDR (width, height, bit
depth 8, colour type 2 = RGB or 6 = RGBA, no interlace); pHYs (pixels per metre,
from the dpi, so that viewers and documents size the figure as matplotlib would);
one IDAT with the zlib stream of the rows, each preceded by its filter byte 0
(none); IEND. Each chunk is length, type, data, CRC-32 of type and data. The
alpha channel is dropped when every pixel is opaque (the figures' white
background): the same image in three quarters of the bytes. Deterministic: the
same pixels give the same bytes.
"""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np

_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


def encode(rgba: np.ndarray, dpi: float, level: int = 1) -> bytes:
    """The PNG file of ``rgba`` (height x width x 4, uint8, rows top to bottom)."""
    if rgba.dtype != np.uint8 or rgba.ndim != 3 or rgba.shape[2] != 4:
        raise ValueError("expected an (h, w, 4) uint8 array")
    h, w, _ = rgba.shape
    channels = 3 if bool((rgba[..., 3] == 255).all()) else 4
    rows = np.empty((h, 1 + w * channels), np.uint8)
    rows[:, 0] = 0  # filter type 0 (none) on every row
    dst = rows[:, 1:].reshape(h, w, channels)
    for c in range(channels):  # a plane at a time: 6x faster than copying (h, w, 3) pixel by pixel
        dst[:, :, c] = rgba[:, :, c]
    ppm = int(round(dpi / 0.0254))
    return b"".join((
        _SIGNATURE,
        _chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2 if channels == 3 else 6, 0, 0, 0)),
        _chunk(b"pHYs", struct.pack(">IIB", ppm, ppm, 1)),
        _chunk(b"IDAT", zlib.compress(rows.tobytes(), level)),
        _chunk(b"IEND", b""),
    ))


def save_figure(fig, path: Path, dpi: float) -> None:
    """Render ``fig`` (a Figure on an Agg canvas) at ``dpi`` and write it to ``path``."""
    fig.set_dpi(dpi)
    fig.canvas.draw()
    path.write_bytes(encode(np.asarray(fig.canvas.buffer_rgba()), dpi))
