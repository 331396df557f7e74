"""A COMTRADE writer (IEEE Std C37.111-1999 and C37.111-2013 / IEC 60255-24:2013).

A record is two files with the same name: ``NAME.cfg`` (the configuration, text)
and ``NAME.dat`` (the samples, ``ASCII`` or 16-bit ``BINARY``). Written from the
standard's description of the files; what this writer puts in each field:

``.cfg`` lines, each ended by CR LF, fields separated by commas:

1. ``station_name,rec_dev_id,rev_year`` (``rev_year`` 1999 or 2013)
2. ``TT,##A,##D``: the channel counts (total, analog, digital)
3. one line per analog channel:
   ``An,ch_id,ph,ccbm,uu,a,b,skew,min,max,primary,secondary,PS``. A stored
   integer ``x`` stands for the value ``a x + b`` in the unit ``uu``. ``a`` and
   ``b`` are chosen per channel so that the integers -32767..32767 span the
   channel's finite minimum..maximum (``b`` the middle, ``a`` the half range over
   32767): the quantisation step is ``a``, the error at most ``a / 2``. ``min`` and
   ``max`` are that integer range, -32767 and 32767, in both revisions and both
   data formats (the 16-bit binary code -32768, 0x8000, is reserved for a missing
   sample and so is never a value). ``skew`` 0 (every channel sampled at the same
   instant). The values are primary quantities (``PS`` = ``P``) with
   ``primary`` = ``secondary`` = 1: a simulation has no instrument transformers.
4. one line per digital (status) channel: ``Dn,ch_id,ph,ccbm,y`` (``y`` the
   normal state, 0 or 1)
5. ``lf``: the line frequency, Hz
6. ``nrates`` (1) and one ``samp,endsamp`` line: the sampling rate in Hz and the
   number of the last sample (the samples are numbered from 1)
7. the time of the first sample and of the trigger, ``dd/mm/yyyy,hh:mm:ss.ssssss``
8. ``ft``: ``ASCII`` or ``BINARY``
9. ``timemult``: 1 (the ``.dat`` timestamps are in microseconds)
10. 2013 only: ``time_code,local_code`` (``0,0``: the times are UTC) and
    ``tmq_code,leapsec`` (``F,0``: the clock quality code says "time not
    reliable", which is true of a simulated date; no leap second)

``.dat`` rows, one per sample: the sample number (from 1), its timestamp (integer
microseconds since the first sample, times ``timemult``), the analog integers,
then the digital states.

- ``ASCII``: ``n,timestamp,A1,...,Ak,D1,...,Dm`` with CR LF; a missing analog
  sample is 99999.
- ``BINARY``: little-endian, per row an unsigned 32-bit sample number, an
  unsigned 32-bit timestamp, a signed 16-bit integer per analog channel, and the
  digital channels packed 16 to an unsigned 16-bit word (channel 1 in bit 0 of
  the first word); a missing analog sample is -32768 (0x8000).

Because the rate line is given (``nrates`` 1, ``samp`` > 0), readers take each
sample's time from its number and ``samp``; the timestamps are exact to the
microsecond when the sampling period is a whole number of microseconds and
rounded to the nearest one otherwise.

Text fields are plain ASCII without commas (anything else is replaced), so both
revisions' readers accept them. The output depends on the inputs only: the same
record gives the same bytes.
"""

from __future__ import annotations

import datetime as _dt
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

#: the integer range a channel is scaled to; -32768 is the binary missing-value code
INT_MAX = 32767
MISSING_BINARY = -32768
MISSING_ASCII = 99999
#: the fixed date of t = 0 s of a run: a convention (a simulation has no wall clock)
#: that keeps the files deterministic
REFERENCE_DATE = _dt.datetime(2000, 1, 1, 0, 0, 0)
STANDARDS = (1999, 2013)
_TS_MAX = 0xFFFFFFFF - 1  # 0xFFFFFFFF is the "missing timestamp" code in binary files


@dataclass
class Analog:
    """An analog channel: ``values`` in ``unit`` (one per sample; NaN = missing)."""

    name: str
    unit: str
    values: np.ndarray
    phase: str = ""
    component: str = ""  # the standard's ccbm: the circuit component being monitored


@dataclass
class Digital:
    """A status channel: ``values`` 0 or 1 per sample; ``normal`` its normal state."""

    name: str
    values: np.ndarray
    phase: str = ""
    component: str = ""
    normal: int = 0


@dataclass
class Record:
    """One COMTRADE record: samples at ``rate_hz`` from ``t_start_s`` (seconds of
    the run, placed on :data:`REFERENCE_DATE`), the trigger at ``t_trigger_s``."""

    station: str
    device: str
    frequency_hz: float
    rate_hz: float
    analogs: list[Analog]
    digitals: list[Digital] = field(default_factory=list)
    t_start_s: float = 0.0
    t_trigger_s: float = 0.0

    @property
    def n_samples(self) -> int:
        n = {len(c.values) for c in [*self.analogs, *self.digitals]}
        if len(n) != 1:
            raise ValueError(f"channels of different lengths: {sorted(n)}")
        return n.pop()


def _text(s: str, limit: int) -> str:
    """A field as the standard allows it: ASCII, no comma, at most ``limit`` characters."""
    s = str(s).encode("ascii", "replace").decode("ascii").replace(",", ";").replace("\r", " ").replace("\n", " ")
    return s[:limit]


def _real(x: float) -> tuple[str, float]:
    """A real field (no exponent, at most 32 characters) and the value a reader gets
    back from it: the scaling uses that value, so a reader's ``a x + b`` is exactly
    the value quantised."""
    s = np.format_float_positional(float(x), unique=True, trim="-")
    if len(s) > 32:
        s = np.format_float_positional(float(x), precision=max(1, 30 - s.index(".")), unique=True, trim="-")[:32]
    return s, float(s)


def scaling(values: np.ndarray) -> tuple[str, str, float, float]:
    """``a`` and ``b`` (their text and their value) mapping -32767..32767 onto the
    finite minimum..maximum of ``values`` (a constant channel: ``b`` the value).

    ``b`` is the middle of the range rounded to a thousandth of a step (so a
    symmetric wave gets ``b`` = 0, not a round-off residue), ``a`` the half range
    over 32767 rounded up to six significant digits (short fields; rounding up
    keeps the extremes inside the range)."""
    finite = values[np.isfinite(values)]
    lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 0.0)
    half = 0.5 * (hi - lo)
    if not half > 0:
        half = max(abs(lo), 1.0)  # any step: every sample is the integer 0
    step0 = half / INT_MAX
    digits = max(0, -int(np.floor(np.log10(step0 * 1e-3))))
    b_txt, b = _real(float(np.format_float_positional(0.5 * (lo + hi), precision=digits, unique=False)) + 0.0)
    half = max(hi - b, b - lo, half if hi == lo else 0.0)
    step = half / INT_MAX
    e = int(np.floor(np.log10(step))) - 5
    a_txt, a = _real(float(np.format_float_positional(np.ceil(step / 10.0 ** e) * 10.0 ** e, precision=max(0, -e),
                                                      unique=False)))
    while half / a > INT_MAX + 0.5:  # only if the decimal text fell below the step
        a_txt, a = _real(a * (1 + 1e-6))
    return a_txt, b_txt, a, b


def quantise(values: np.ndarray, a: float, b: float, missing: int) -> np.ndarray:
    """The stored integers ``round((v - b) / a)``, ``missing`` where ``v`` is not finite."""
    v = np.asarray(values, dtype=float)
    ok = np.isfinite(v)
    x = np.full(v.shape, missing, dtype=np.int64)
    x[ok] = np.clip(np.rint((v[ok] - b) / a), -INT_MAX, INT_MAX).astype(np.int64)
    return x


def _stamp(t_s: float) -> str:
    t = REFERENCE_DATE + _dt.timedelta(microseconds=int(round(t_s * 1e6)))
    return t.strftime("%d/%m/%Y,%H:%M:%S.%f")


def _timestamps_us(n: int, rate_hz: float) -> np.ndarray:
    ts = np.rint(np.arange(n) * (1e6 / rate_hz)).astype(np.int64)
    if n and ts[-1] > _TS_MAX:
        raise ValueError(f"a record longer than {_TS_MAX / 1e6:.0f} s does not fit the 32-bit microsecond timestamps")
    return ts


def cfg_text(rec: Record, standard: int, binary: bool) -> tuple[str, list[tuple[float, float]]]:
    """The ``.cfg`` file of ``rec`` and each analog channel's ``(a, b)``."""
    if standard not in STANDARDS:
        raise ValueError(f"unknown COMTRADE revision {standard} (1999 or 2013)")
    n = rec.n_samples
    name_len = 64 if standard == 1999 else 128
    lines = [f"{_text(rec.station, 64)},{_text(rec.device, 64)},{standard}",
             f"{len(rec.analogs) + len(rec.digitals)},{len(rec.analogs)}A,{len(rec.digitals)}D"]
    ab = []
    for k, ch in enumerate(rec.analogs, start=1):
        a_txt, b_txt, a, b = scaling(np.asarray(ch.values, dtype=float))
        ab.append((a, b))
        lines.append(",".join([str(k), _text(ch.name, name_len), _text(ch.phase, 2), _text(ch.component, 64),
                               _text(ch.unit, 32), a_txt, b_txt, "0", str(-INT_MAX), str(INT_MAX), "1", "1", "P"]))
    for k, ch in enumerate(rec.digitals, start=1):
        lines.append(",".join([str(k), _text(ch.name, name_len), _text(ch.phase, 2), _text(ch.component, 64),
                               str(int(bool(ch.normal)))]))
    lines.append(_real(rec.frequency_hz)[0])
    lines.append("1")
    lines.append(f"{_real(rec.rate_hz)[0]},{n}")
    lines.append(_stamp(rec.t_start_s))
    lines.append(_stamp(rec.t_trigger_s))
    lines.append("BINARY" if binary else "ASCII")
    lines.append("1")
    if standard == 2013:
        lines.append("0,0")
        lines.append("F,0")
    return "\r\n".join(lines) + "\r\n", ab


def dat_bytes(rec: Record, ab: list[tuple[float, float]], binary: bool) -> bytes:
    """The ``.dat`` file of ``rec`` with the scaling ``ab`` from :func:`cfg_text`."""
    n = rec.n_samples
    ts = _timestamps_us(n, rec.rate_hz)
    missing = MISSING_BINARY if binary else MISSING_ASCII
    ints = [quantise(ch.values, a, b, missing) for ch, (a, b) in zip(rec.analogs, ab)]
    states = [np.asarray(ch.values).astype(np.int64) != 0 for ch in rec.digitals]
    if binary:
        n_words = (len(states) + 15) // 16
        dtype = np.dtype([("n", "<u4"), ("t", "<u4"), ("a", "<i2", (len(ints),)), ("d", "<u2", (n_words,))])
        rows = np.zeros(n, dtype=dtype)
        rows["n"] = np.arange(1, n + 1)
        rows["t"] = ts
        if ints:
            rows["a"] = np.stack(ints, axis=1)
        if n_words:
            words = np.zeros((n, n_words), dtype=np.uint16)
            for k, s in enumerate(states):
                words[:, k // 16] |= (s.astype(np.uint16) << (k % 16))
            rows["d"] = words
        return rows.tobytes()
    table = np.stack([np.arange(1, n + 1), ts, *ints, *(s.astype(np.int64) for s in states)], axis=1)
    return rows_text(table, "%d", "\r\n").encode("ascii")


def rows_text(table: np.ndarray, spec: str, eol: str, block: int = 4096) -> str:
    """A 2-D array as comma-separated lines, each value formatted by ``spec``
    (``%d``, ``%r``). One ``%`` per block of rows, not a join of the values one by
    one: far fewer Python operations, in bounded memory."""
    n, m = table.shape
    line = ",".join([spec] * m) + eol
    return "".join((line * len(chunk)) % tuple(chunk.ravel().tolist())
                   for chunk in (table[i:i + block] for i in range(0, n, block)))


def write(stem: Path, rec: Record, standard: int = 1999, binary: bool = False) -> tuple[Path, Path]:
    """Write ``stem.cfg`` and ``stem.dat``: a complete pair or none.

    Both are written to temporary files first. An older ``.cfg`` of the same name
    is removed before the new ``.dat`` takes its name, and the ``.cfg`` comes last,
    so a reader never finds a ``.cfg`` with a ``.dat`` of another record; if the
    last rename fails, the new ``.dat`` is removed again."""
    import os

    cfg, ab = cfg_text(rec, standard, binary)
    dat = dat_bytes(rec, ab, binary)
    cfg_path, dat_path = stem.with_name(stem.name + ".cfg"), stem.with_name(stem.name + ".dat")
    stem.parent.mkdir(parents=True, exist_ok=True)
    tmps = [p.with_name(f".{p.name}.tmp{os.getpid()}") for p in (cfg_path, dat_path)]
    placed = False
    try:
        tmps[0].write_bytes(cfg.encode("ascii"))
        tmps[1].write_bytes(dat)
        cfg_path.unlink(missing_ok=True)
        os.replace(tmps[1], dat_path)
        placed = True
        os.replace(tmps[0], cfg_path)
    except BaseException:
        if placed:
            dat_path.unlink(missing_ok=True)
        raise
    finally:
        for t in tmps:
            if t.exists():
                t.unlink()
    return cfg_path, dat_path
