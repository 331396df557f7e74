"""``zigrid compare NEW BASELINE``: a regression gate on metrics.

NEW and BASELINE are each a run folder (its ``metrics.json``), a metrics JSON, a
sweep folder (its ``summary.parquet``) or a summary Parquet. Each becomes
``{case: {metric: value}}``; a regression is a case whose frequency nadir is lower
than the baseline's by more than ``tol_hz``, a case that survived and no longer
does, or a case of the baseline missing from NEW.
"""

from __future__ import annotations

import json
import math
import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from zigrid_cli.errors import InputError
from zigrid_cli.io.results import read_parquet

DEFAULT_METRICS = ("system_freq_nadir_hz", "system_rocof_max_hz_s", "system_freq_final_hz")


def _source(path: Path) -> Path:
    if path.is_dir():
        for name in ("summary.parquet", "metrics.json"):
            if (path / name).exists():
                return path / name
        raise InputError("no summary.parquet or metrics.json in this folder", file=path)
    if not path.exists():
        raise InputError("file not found", file=path)
    return path


def load_cases(path: Path) -> dict[str, dict[str, float]]:
    src = _source(path)
    if src.suffix == ".parquet":
        try:
            cols, _ = read_parquet(src)
        except Exception as exc:
            raise InputError(f"not a readable summary Parquet: {exc}", file=src) from None
        if "case" not in cols:
            raise InputError("not a sweep summary (no 'case' column)", file=src)
        out = {}
        for i, case in enumerate(cols["case"]):
            out[str(case)] = {k: (bool(v[i]) if k == "survived" else float(v[i])) for k, v in cols.items()
                              if k == "survived" or (k.startswith(("system_", "bus")) and np.issubdtype(np.asarray(v).dtype, np.number))}
        return out
    try:
        m = json.loads(src.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise InputError(f"not a readable metrics JSON: {exc}", file=src) from None
    if "system" not in m:
        raise InputError("not a zigrid metrics.json (no 'system' section)", file=src)
    name = m.get("scenario") or (src.parent.name if src.name == "metrics.json" else src.stem)
    row = {f"system_{k}": (math.nan if v is None else float(v)) for k, v in m["system"].items()}
    row["survived"] = bool(m.get("survived", False))
    return {name: row}


@dataclass
class Line:
    case: str
    metric: str
    base: float
    new: float
    verdict: str


def compare(new: Path, baseline: Path, tol_hz: float, metrics: tuple[str, ...]) -> tuple[list[Line], bool]:
    n, b = load_cases(new), load_cases(baseline)
    if len(n) == 1 and len(b) == 1 and set(n) != set(b):
        raise InputError(f"compares scenario {next(iter(n))!r} with a baseline of {next(iter(b))!r}", file=new)
    known = {k for rows in (n, b) for r in rows.values() for k in r}
    for m in metrics:
        if m not in known:
            raise InputError(f"unknown metric (known: {', '.join(sorted(k for k in known if k != 'survived'))})", field=f"--metric {m}")
    if "system_freq_nadir_hz" not in metrics:
        metrics = ("system_freq_nadir_hz",) + tuple(metrics)  # the gate is always on
    lines: list[Line] = []
    bad = False
    for case, base in b.items():
        if case not in n:
            lines.append(Line(case, "(case)", math.nan, math.nan, "MISSING"))
            bad = True
            continue
        new_row = n[case]
        if base.get("survived") and not new_row.get("survived"):
            lines.append(Line(case, "survived", 1.0, 0.0, "REGRESSION"))
            bad = True
        for m in metrics:
            bv, nv = base.get(m, math.nan), new_row.get(m, math.nan)
            verdict = "ok"
            if m.endswith("freq_nadir_hz") and math.isfinite(bv) and (not math.isfinite(nv) or nv < bv - tol_hz):
                verdict = "REGRESSION"
                bad = True
            elif m.endswith("freq_nadir_hz") and math.isfinite(bv) and nv > bv + tol_hz:
                verdict = "better"
            lines.append(Line(case, m, bv, nv, verdict))
    return lines, bad


def render(lines: list[Line]) -> str:
    w = max([len(x.case) for x in lines] + [4])
    out = [f"{'case':<{w}}  {'metric':<24} {'baseline':>12} {'new':>12} {'diff':>10}  verdict"]
    for x in lines:
        diff = x.new - x.base if math.isfinite(x.new) and math.isfinite(x.base) else math.nan
        out.append(f"{x.case:<{w}}  {x.metric:<24} {x.base:>12.4f} {x.new:>12.4f} {diff:>+10.4f}  {x.verdict}")
    return "\n".join(out)


def update_baseline(new: Path, baseline: Path) -> None:
    src = _source(new)
    baseline.parent.mkdir(parents=True, exist_ok=True)
    tmp = baseline.with_name(f".{baseline.name}.tmp")
    shutil.copyfile(src, tmp)
    tmp.replace(baseline)
