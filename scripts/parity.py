#!/usr/bin/env python3
"""Parity harness: do two versions of zigrid's code compute the same results, bit for bit?

Why: the code is being restructured, and the restructure must not change a single
number. This script runs one fixed set of cases with a given copy of the code and
keeps every output file; ``compare`` then checks two such output folders against
each other column by column, bit for bit.

What it runs (``list`` prints it), all with figures off (``--no-plots``), the
scenario files always from the repository this script is in (``--root``), only the
code differs:

- the sweeps: the CI gate ``scenarios/ci/sweep.yaml``, the study matrix
  ``scenarios/paper/matrix.yaml`` and the Tayyebi 2020 benchmark's ``sweep.yaml``,
  ``sweep-dclimit.yaml`` and ``sweep-halfstep.yaml`` (``--workers 2 --force``, their
  own settings: a sweep has no ``--t-end``);
- every paper scenario ``scenarios/paper/*.yaml`` (not the matrix) cut to
  ``--t-end 2.5`` (every paper event is at 1.0 s, the last reclosing at 1.8 s; the
  matrix runs the same cells at full length): the all-machine ones once; the ones
  with inverters with ``--inverter-model averaged`` and ``--inverter-model switching``
  (the averaged files at ``--dt 1e-5``, the coarsest step the 5 kHz carrier allows;
  the switching files at their own 5 us), and one averaged file with
  ``--inverter-model switching`` at its 50 us, which zigrid refuses (exit 2);
- every YAML in ``scripts/parity/`` as written (each short): the current-limit modes
  and Q-V droop on ieee9, waveforms.parquet (float64 at every step; float32 at
  10 kHz with Bergeron lines and switching inverters), and a short run of each
  built-in PSS/E grid (ieee14, kundur, ieee39, npcc, with and without inverters;
  ``grid-ieee39.yaml`` as shipped fails at initialisation with exit 1, which is
  recorded and must stay so).

How: ``zigrid`` is started as ``python -c "...from zigrid_cli.cli import entry;
entry()"`` with ``PYTHONPATH=--code`` (that copy's ``zigrid_cli`` shadows the
editable install; checked before anything runs), which is what the console script
does in the old code (``zigrid_cli.console:entry`` hands ``--no-plots`` runs
straight to ``cli.entry``) and in the new (``zigrid_cli.cli:entry``). The
environment is pinned: ``PYTHONHASHSEED=0``, one BLAS thread, no ``ZIGRID_*`` or
``NUMBA_*`` overrides (each code compiles into its own kernel cache, named by its
source hash). Each case gets ``OUT/<case>/``: ``result/`` (zigrid's ``--out``),
``stdout.txt``, ``stderr.txt``, ``case.json`` (command, exit code, wall time);
``OUT/manifest.json`` lists them all with the code's git commit and a hash of its
``zigrid_cli`` tree.

What ``compare A B`` checks, per case: the exit code (and for a failed run the last
line of stderr, the error, with both folders' paths blanked); the same set of
result files (figures, ``plots/``, ignored); every Parquet file (``timeseries``,
``waveforms``, a sweep's ``summary``): the same columns in the same order, the same
types, the same rows, and each column's values bit for bit (NaN positions included,
-0.0 is not 0.0), the file's zigrid metadata the same except ``zigrid.version``;
``metrics.json`` field by field except what a run cannot repeat: ``run.wall_s``,
``run.real_time_factor`` (wall clock) and ``code_hash`` (a hash of the code's
source: differs by design); ``events.log`` and ``scenario.resolved.yaml`` (less its
``zigrid_version`` line) text for text. A sweep's ``summary.parquet`` column
``wall_s`` (wall clock) is skipped. It prints one line per case: identical,
differs (the largest relative difference and its column), or missing; exit 0 only
when every case is identical. ``--rtol R`` (and ``--atol``) accepts numeric
differences up to ``|a - b| <= atol + R max(|a|, |b|)`` and says so; a NaN where the
other has a number, a different exit code, text, type or column is never accepted.

    python scripts/parity.py run --code /work/parity/base --out /work/parity/out-base
    python scripts/parity.py run --code /work/main --out /work/parity/out-new
    python scripts/parity.py compare /work/parity/out-base /work/parity/out-new
    python scripts/parity.py run --code /work/main --out /tmp/p --only 'sweep-ci,paper-3ibr-*'
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import fnmatch
import hashlib
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

HARNESS_VERSION = 1
HERE = Path(__file__).resolve().parent
DEFAULT_ROOT = HERE.parent

#: the paper scenarios are cut to this (s): every event is at 1.0 s, the last reclosing at 1.8 s
PAPER_T_END = 2.5
#: an averaged paper file run with the switching converter: the coarsest step its 5 kHz carrier allows
SWITCHING_DT = 1e-5
SWEEPS = [
    ("sweep-ci", "scenarios/ci/sweep.yaml"),
    ("sweep-matrix", "scenarios/paper/matrix.yaml"),
    ("sweep-tayyebi2020", "scenarios/benchmarks/tayyebi2020/sweep.yaml"),
    ("sweep-tayyebi2020-dclimit", "scenarios/benchmarks/tayyebi2020/sweep-dclimit.yaml"),
    ("sweep-tayyebi2020-halfstep", "scenarios/benchmarks/tayyebi2020/sweep-halfstep.yaml"),
]
SWEEP_WORKERS = 2
#: the case that checks a refusal: an averaged file with the switching converter at its own 50 us
REFUSED_SWITCHING = "3ibr-loadstep"

#: wall-clock and code-identity fields of metrics.json (paths of keys), never compared
METRICS_IGNORED = {("run", "wall_s"), ("run", "real_time_factor"), ("code_hash",)}
#: per Parquet file name: columns never compared (wall clock)
PARQUET_IGNORED_COLUMNS = {"summary.parquet": {"wall_s"}}
#: Parquet metadata keys never compared (the version string)
PARQUET_IGNORED_META = {"zigrid.version"}
#: the launcher: the console script's entry in the old and the new code
LAUNCH = "import sys; sys.argv[0] = 'zigrid'; from zigrid_cli.cli import entry; entry()"


# ---------------------------------------------------------------------------------- cases

@dataclass
class Case:
    name: str
    kind: str  # run | sweep
    argv: list[str]  # after "zigrid"; the output folder is appended as --out
    source: str  # the scenario or sweep file, relative to the root
    cost: float = 0.0  # a guess of the run time, to start the long ones first
    note: str = ""


def _load_yaml(path: Path) -> dict:
    import yaml

    doc = yaml.safe_load(path.read_text())
    return doc if isinstance(doc, dict) else {}


def _has_inverters(doc: dict) -> bool:
    return any(isinstance(u, dict) and u.get("kind") == "ibr" for u in (doc.get("units") or {}).values())


def _cost(doc: dict, t_end: float | None = None, dt: float | None = None, model: str | None = None) -> float:
    sim = doc.get("simulation") or {}
    t_end = t_end or float(sim.get("t_end", 10.0))
    dt = dt or float(sim.get("dt", 50e-6))
    model = model or sim.get("inverter_model", "averaged")
    n_ibr = sum(isinstance(u, dict) and u.get("kind") == "ibr" for u in (doc.get("units") or {}).values())
    return t_end / dt * (1 + (2.0 * n_ibr if model == "switching" else 0.2 * n_ibr)) * 1e-6


def all_cases(root: Path) -> list[Case]:
    """Every case, in a fixed order (the sweeps, the paper scenarios, the parity YAMLs)."""
    out: list[Case] = []
    for name, rel in SWEEPS:
        out.append(Case(name, "sweep", ["sweep", str(root / rel), "--workers", str(SWEEP_WORKERS), "--force",
                                        "--no-plots", "--quiet"], rel, cost=1e9))
    paper = sorted(p for p in (root / "scenarios" / "paper").glob("*.yaml") if p.name != "matrix.yaml")
    for p in paper:
        doc = _load_yaml(p)
        rel = str(p.relative_to(root))
        base = ["run", str(root / rel), "--no-plots", "--quiet", "--t-end", f"{PAPER_T_END:g}"]
        if not _has_inverters(doc):
            out.append(Case(f"paper-{p.stem}", "run", base, rel, _cost(doc, PAPER_T_END)))
            continue
        own = (doc.get("simulation") or {}).get("inverter_model", "averaged")
        out.append(Case(f"paper-{p.stem}.averaged", "run", base + ["--inverter-model", "averaged"], rel,
                        _cost(doc, PAPER_T_END, model="averaged")))
        if own == "switching":
            out.append(Case(f"paper-{p.stem}.switching", "run", base + ["--inverter-model", "switching"], rel,
                            _cost(doc, PAPER_T_END, model="switching")))
        else:
            out.append(Case(f"paper-{p.stem}.switching", "run",
                            base + ["--inverter-model", "switching", "--dt", f"{SWITCHING_DT:g}"], rel,
                            _cost(doc, PAPER_T_END, SWITCHING_DT, "switching"), note=f"dt {SWITCHING_DT:g}"))
        if p.stem == REFUSED_SWITCHING:
            out.append(Case(f"paper-{p.stem}.switching-50us", "run", base + ["--inverter-model", "switching"], rel,
                            0.0, note="refused: dt too coarse for the carrier (exit 2)"))
    for p in sorted(HERE.joinpath("parity").glob("*.yaml")):
        rel = str(p.relative_to(root)) if p.is_relative_to(root) else str(p)
        doc = _load_yaml(p)
        out.append(Case(f"parity-{p.stem}", "run", ["run", str(p), "--no-plots", "--quiet"], rel, _cost(doc)))
    return out


def select(cases: list[Case], only: list[str] | None) -> list[Case]:
    if not only:
        return cases
    pats = [s.strip() for arg in only for s in arg.split(",") if s.strip()]
    chosen = [c for c in cases if any(fnmatch.fnmatchcase(c.name, p) for p in pats)]
    unknown = [p for p in pats if not any(fnmatch.fnmatchcase(c.name, p) for c in cases)]
    if unknown:
        sys.exit(f"parity: --only matches no case: {', '.join(unknown)} (python scripts/parity.py list)")
    return chosen


# ---------------------------------------------------------------------------------- run

def child_env(code: Path) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items()
           if not (k.startswith("NUMBA_") or (k.startswith("ZIGRID_") and k != "ZIGRID_CACHE_DIR"))}
    env.pop("PYTHONSTARTUP", None)
    env.pop("PYTHONHOME", None)
    env.update(PYTHONPATH=str(code), PYTHONHASHSEED="0", PYTHONDONTWRITEBYTECODE="1", OPENBLAS_NUM_THREADS="1",
               OMP_NUM_THREADS="1", MKL_NUM_THREADS="1", COLUMNS="120", NO_COLOR="1", TERM="dumb")
    return env


def preflight(python: str, code: Path, env: dict[str, str]) -> dict[str, Any]:
    """That ``PYTHONPATH=code`` really imports that copy of zigrid_cli (not the editable install)."""
    probe = ("import json, zigrid_cli, zigrid_cli.cli, zigrid_cli._numba as n; "
             "print(json.dumps({'file': zigrid_cli.__file__, 'cli': zigrid_cli.cli.__file__, "
             "'version': zigrid_cli.__version__, 'source_hash': n.SOURCE_HASH}))")
    r = subprocess.run([python, "-c", probe], env=env, capture_output=True, text=True, cwd="/")
    if r.returncode != 0:
        sys.exit(f"parity: cannot import zigrid_cli from {code}:\n{r.stderr}")
    info = json.loads(r.stdout.strip().splitlines()[-1])
    for k in ("file", "cli"):
        if not Path(info[k]).resolve().is_relative_to(code.resolve()):
            sys.exit(f"parity: PYTHONPATH={code} imports {info[k]}, not the code under {code}")
    return info


def _git(code: Path) -> dict[str, Any]:
    def g(*args: str) -> str:
        r = subprocess.run(["git", "-C", str(code), *args], capture_output=True, text=True)
        return r.stdout.strip() if r.returncode == 0 else ""

    status = g("status", "--porcelain", "--untracked-files=no", "--", "zigrid_cli")
    return {"commit": g("rev-parse", "HEAD"), "zigrid_cli_modified_files": len(status.splitlines()) if status else 0}


def tree_hash(code: Path) -> str:
    """sha256 over every file of the code's zigrid_cli (paths and bytes; no caches)."""
    h = hashlib.sha256()
    root = code / "zigrid_cli"
    for p in sorted(root.rglob("*")):
        if p.is_file() and "__pycache__" not in p.parts and p.suffix not in (".pyc", ".nbi", ".nbc"):
            h.update(p.relative_to(root).as_posix().encode() + b"\0")
            h.update(p.read_bytes())
    return h.hexdigest()


def _run_one(case: Case, python: str, env: dict[str, str], out: Path, timeout: float, root: Path) -> dict[str, Any]:
    cdir = out / case.name
    if cdir.exists():
        shutil.rmtree(cdir)
    cdir.mkdir(parents=True)
    result = cdir / "result"
    argv = [python, "-c", LAUNCH, *case.argv, "--out", str(result)]
    t0 = time.perf_counter()
    started = time.strftime("%Y-%m-%dT%H:%M:%S")
    with open(cdir / "stdout.txt", "wb") as so, open(cdir / "stderr.txt", "wb") as se:
        proc = subprocess.Popen(argv, env=env, cwd=cdir, stdout=so, stderr=se, stdin=subprocess.DEVNULL,
                                start_new_session=True)
        try:
            code: int | str = proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)  # this case's own process group only
            proc.wait()
            code = "timeout"
    rec = {"name": case.name, "kind": case.kind, "source": case.source, "note": case.note,
           "argv": ["zigrid", *case.argv, "--out", "<OUT>/" + case.name + "/result"], "exit_code": code,
           "wall_s": round(time.perf_counter() - t0, 3), "started": started,
           "error": failure_line(cdir, env["PYTHONPATH"], out, root) if code != 0 else ""}
    (cdir / "case.json").write_text(json.dumps(rec, indent=1) + "\n")
    return rec


def failure_line(cdir: Path, code: str, out: Path, root: Path) -> str:
    """The last non-empty line of a run's stderr, the output, code and scenario folders blanked."""
    try:
        lines = [ln.strip() for ln in (cdir / "stderr.txt").read_text(errors="replace").splitlines() if ln.strip()]
    except OSError:
        return ""
    if not lines:
        return ""
    # the scenario folder first: it may be the code's own folder (a checkout run on itself)
    return lines[-1].replace(str(out.resolve()), "<OUT>").replace(str(out), "<OUT>").replace(
        str(root), "<ROOT>").replace(str(Path(code).resolve()), "<CODE>").replace(code, "<CODE>")


def cmd_run(args: argparse.Namespace) -> int:
    root = Path(args.root).resolve()
    code = Path(args.code).resolve()
    out = Path(args.out).resolve()
    if not (code / "zigrid_cli" / "__init__.py").is_file():
        sys.exit(f"parity: {code} has no zigrid_cli/__init__.py")
    cases = select(all_cases(root), args.only)
    env = child_env(code)
    info = preflight(args.python, code, env)
    out.mkdir(parents=True, exist_ok=True)
    mpath = out / "manifest.json"
    manifest: dict[str, Any] = json.loads(mpath.read_text()) if (args.only and mpath.exists()) else {}
    if not args.only:  # a full run starts clean: no case of an older set left behind
        for old in out.iterdir():
            if old.is_dir() and (old / "case.json").exists():
                shutil.rmtree(old)
    manifest.update({"harness_version": HARNESS_VERSION, "code": str(code), "root": str(root),
                     "python": args.python, "zigrid": info, "git": _git(code), "tree_sha256": tree_hash(code),
                     "env": {k: env[k] for k in ("PYTHONPATH", "PYTHONHASHSEED", "OPENBLAS_NUM_THREADS")},
                     "paper_t_end": PAPER_T_END})
    manifest.setdefault("cases", {})
    print(f"parity: code {code} (zigrid_cli {info['version']}, source hash {info['source_hash']}, "
          f"commit {manifest['git']['commit'][:10] or '?'}), {len(cases)} cases -> {out}", flush=True)

    def done(rec: dict[str, Any], i: list[int] = [0]) -> None:  # noqa: B006 (a counter)
        i[0] += 1
        manifest["cases"][rec["name"]] = rec
        mpath.write_text(json.dumps(manifest, indent=1) + "\n")
        tail = f"  {rec['error'][:100]}" if rec["exit_code"] != 0 else ""
        print(f"[{i[0]:3d}/{len(cases)}] {rec['name']:<48} exit {rec['exit_code']!s:<7} {rec['wall_s']:8.1f} s{tail}",
              flush=True)

    t0 = time.perf_counter()
    for c in (c for c in cases if c.kind == "sweep"):  # one at a time: each runs SWEEP_WORKERS processes
        done(_run_one(c, args.python, env, out, args.timeout, root))
    runs = sorted((c for c in cases if c.kind == "run"), key=lambda c: -c.cost)
    with cf.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        futs = [pool.submit(_run_one, c, args.python, env, out, args.timeout, root) for c in runs]
        for f in cf.as_completed(futs):
            done(f.result())
    total = time.perf_counter() - t0
    manifest["wall_s"] = round(total, 1) if not args.only else manifest.get("wall_s")
    mpath.write_text(json.dumps(manifest, indent=1) + "\n")
    failed = [r for r in (manifest["cases"][c.name] for c in cases) if r["exit_code"] != 0]
    print(f"parity: {len(cases)} cases in {total:.0f} s; {len(failed)} exited non-zero"
          + "".join(f"\n  {r['name']}: exit {r['exit_code']}: {r['error']}" for r in failed))
    return 0


def cmd_list(args: argparse.Namespace) -> int:
    for c in select(all_cases(Path(args.root).resolve()), args.only):
        print(f"{c.name:<48} {' '.join(c.argv[:1] + [c.source] + c.argv[2:])}" + (f"   # {c.note}" if c.note else ""))
    return 0


# ---------------------------------------------------------------------------------- compare

@dataclass
class Diff:
    file: str
    what: str  # a column, a metrics path, or a description
    detail: str
    rel: float | None = None  # the largest relative difference, for numbers
    numeric: bool = False  # True: within --rtol/--atol it is accepted
    abs_: float | None = None


@dataclass
class Tol:
    rtol: float = 0.0
    atol: float = 0.0

    def on(self) -> bool:
        return self.rtol > 0 or self.atol > 0


def _float_diff(a, b) -> tuple[int, float, float, int, bool]:
    """(values differing in bits, max rel diff, max abs diff, NaN position mismatches,
    within tolerance) of two float arrays of the same length and type."""
    import numpy as np

    ua = a.view(np.uint64 if a.dtype.itemsize == 8 else np.uint32 if a.dtype.itemsize == 4 else np.uint16)
    ub = b.view(ua.dtype)
    neq = ua != ub
    n = int(neq.sum())
    if n == 0:
        return 0, 0.0, 0.0, 0, True
    a, b = a[neq].astype(np.float64), b[neq].astype(np.float64)
    na, nb = np.isnan(a), np.isnan(b)
    nan_mismatch = int((na != nb).sum())
    both = ~na & ~nb
    x, y = a[both], b[both]
    with np.errstate(invalid="ignore", over="ignore"):
        d = np.abs(x - y)
        d[np.isnan(d)] = np.inf  # inf against -inf
        d[x == y] = 0.0  # -0.0 against 0.0, equal infinities
        scale = np.maximum(np.abs(x), np.abs(y))
        rel = np.where(d == 0, 0.0, d / np.where(scale == 0, 1.0, scale))
    rmax = float(rel.max()) if rel.size else 0.0
    amax = float(d.max()) if d.size else 0.0
    return n, rmax, amax, nan_mismatch, bool(nan_mismatch == 0)


def compare_parquet(pa_path: Path, pb_path: Path, rel: str, tol: Tol) -> list[Diff]:
    import numpy as np
    import pyarrow as pa
    import pyarrow.compute as pc
    import pyarrow.parquet as pq

    ta, tb = pq.read_table(pa_path), pq.read_table(pb_path)
    diffs: list[Diff] = []
    ignored = PARQUET_IGNORED_COLUMNS.get(Path(rel).name, set())
    ma, mb = (dict(t.schema.metadata or {}) for t in (ta, tb))
    for k in sorted(set(ma) | set(mb)):
        key = k.decode(errors="replace")
        if key in PARQUET_IGNORED_META or key.startswith("ARROW:") or key == "pandas":
            continue
        va, vb = ma.get(k), mb.get(k)
        if key == "zigrid.scenario" and va is not None and vb is not None:
            va, vb = (_drop_version_lines(v.decode()) for v in (va, vb))
        if va != vb:
            diffs.append(Diff(rel, f"metadata {key}", "missing on one side" if va is None or vb is None else "differs"))
    ca, cb = ta.column_names, tb.column_names
    if ca != cb:
        only_a, only_b = [c for c in ca if c not in cb], [c for c in cb if c not in ca]
        detail = (f"only in A: {only_a[:5]}{'...' if len(only_a) > 5 else ''} " if only_a else "") + (
            f"only in B: {only_b[:5]}{'...' if len(only_b) > 5 else ''}" if only_b else "")
        diffs.append(Diff(rel, "columns", detail.strip() or "same names, other order"))
    if ta.num_rows != tb.num_rows:
        diffs.append(Diff(rel, "rows", f"{ta.num_rows} against {tb.num_rows}"))
        return diffs
    for c in (c for c in ca if c in cb and c not in ignored):
        xa, xb = ta.column(c).combine_chunks(), tb.column(c).combine_chunks()
        if xa.type != xb.type:
            diffs.append(Diff(rel, c, f"type {xa.type} against {xb.type}"))
            continue
        if xa.null_count or xb.null_count:
            if not pc.all(pc.equal(xa.is_null(), xb.is_null())).as_py():
                diffs.append(Diff(rel, c, "null positions differ"))
                continue
        if pa.types.is_floating(xa.type):
            va = xa.fill_null(0).to_numpy(zero_copy_only=False) if xa.null_count else xa.to_numpy(zero_copy_only=False)
            vb = xb.fill_null(0).to_numpy(zero_copy_only=False) if xb.null_count else xb.to_numpy(zero_copy_only=False)
            n, rmax, amax, nanm, _ = _float_diff(np.ascontiguousarray(va), np.ascontiguousarray(vb))
            if n:
                detail = f"{n} of {len(va)} values differ, max rel {rmax:.3g}, max abs {amax:.3g}"
                if nanm:
                    detail += f", {nanm} NaN positions differ"
                if nanm:  # a NaN against a number: never within a tolerance
                    diffs.append(Diff(rel, c, detail))
                else:
                    diffs.append(Diff(rel, c, detail, rel=rmax, numeric=True, abs_=amax))
        elif not xa.equals(xb):
            la, lb = xa.to_pylist(), xb.to_pylist()
            bad = [i for i, (u, v) in enumerate(zip(la, lb)) if u != v]
            diffs.append(Diff(rel, c, f"{len(bad)} of {len(la)} values differ (first row {bad[0] if bad else '?'}: "
                                      f"{_short(la[bad[0]]) if bad else ''} against {_short(lb[bad[0]]) if bad else ''})"))
    return diffs


def _short(v: Any, n: int = 60) -> str:
    s = repr(v)
    return s if len(s) <= n else s[: n - 3] + "..."


def _drop_version_lines(text: str) -> str:
    return "\n".join(ln for ln in text.splitlines() if not ln.startswith("zigrid_version:"))


def compare_json(a: Any, b: Any, rel: str, path: tuple = ()) -> list[Diff]:
    if path in METRICS_IGNORED:
        return []
    name = ".".join(str(p) for p in path) or "(top)"
    if isinstance(a, dict) and isinstance(b, dict):
        out: list[Diff] = []
        for k in list(a) + [k for k in b if k not in a]:
            if (*path, k) in METRICS_IGNORED:
                continue
            if k not in a or k not in b:
                out.append(Diff(rel, ".".join(str(p) for p in (*path, k)), f"only in {'A' if k in a else 'B'}"))
            else:
                out += compare_json(a[k], b[k], rel, (*path, k))
        if list(k for k in a if (*path, k) not in METRICS_IGNORED) != list(k for k in b if (*path, k) not in METRICS_IGNORED) \
                and not out:
            out.append(Diff(rel, name, "same keys, other order"))
        return out
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [Diff(rel, name, f"{len(a)} items against {len(b)}")]
        out = []
        for i, (u, v) in enumerate(zip(a, b)):
            out += compare_json(u, v, rel, (*path, i))
        return out
    if type(a) is float and type(b) is float:
        if a == b and math.copysign(1, a) == math.copysign(1, b):
            return []
        d = abs(a - b)
        r = 0.0 if d == 0 else d / max(abs(a), abs(b))
        return [Diff(rel, name, f"{a!r} against {b!r} (rel {r:.3g})", rel=r, numeric=True, abs_=d)]
    if type(a) is not type(b) or a != b:
        return [Diff(rel, name, f"{_short(a)} against {_short(b)}")]
    return []


def _result_files(d: Path) -> set[str]:
    if not d.is_dir():
        return set()
    return {p.relative_to(d).as_posix() for p in d.rglob("*")
            if p.is_file() and p.suffix != ".png" and "plots" not in p.relative_to(d).parts
            and not p.name.startswith(".")}


def compare_case(a: Path, b: Path, ra: dict | None, rb: dict | None, tol: Tol) -> tuple[str, list[Diff]]:
    """('identical' | 'within-tol' | 'differs' | 'missing', the differences)."""
    if ra is None or rb is None:
        return "missing", [Diff("", "case", f"not run in {'A' if ra is None else 'B'}")]
    diffs: list[Diff] = []
    if ra["exit_code"] != rb["exit_code"]:
        diffs.append(Diff("", "exit code", f"{ra['exit_code']} against {rb['exit_code']}"))
    if (ra.get("error") or rb.get("error")) and ra.get("error") != rb.get("error"):
        diffs.append(Diff("stderr", "error", f"{_short(ra.get('error'), 90)} against {_short(rb.get('error'), 90)}"))
    da, db = a / ra["name"] / "result", b / rb["name"] / "result"
    fa, fb = _result_files(da), _result_files(db)
    for f in sorted(fa ^ fb):
        diffs.append(Diff(f, "file", f"only in {'A' if f in fa else 'B'}"))
    for f in sorted(fa & fb):
        pa_, pb_ = da / f, db / f
        name = Path(f).name
        if name.endswith(".parquet"):
            if pa_.read_bytes() == pb_.read_bytes():
                continue
            try:
                diffs += compare_parquet(pa_, pb_, f, tol)
            except Exception as exc:  # an unreadable file is a difference, not a crash
                diffs.append(Diff(f, "file", f"cannot compare: {type(exc).__name__}: {exc}"))
        elif name == "metrics.json":
            try:
                diffs += compare_json(json.loads(pa_.read_text()), json.loads(pb_.read_text()), f)
            except ValueError as exc:
                diffs.append(Diff(f, "file", f"not JSON: {exc}"))
        elif name == "scenario.resolved.yaml":
            if _drop_version_lines(pa_.read_text()) != _drop_version_lines(pb_.read_text()):
                diffs.append(Diff(f, "text", "differs (zigrid_version line aside)"))
        elif pa_.read_bytes() != pb_.read_bytes():
            diffs.append(Diff(f, "bytes", "differ"))
    if not diffs:
        return "identical", []
    if tol.on() and all(d.numeric and _within(d, tol) for d in diffs):
        return "within-tol", diffs
    return "differs", diffs


def _within(d: Diff, tol: Tol) -> bool:
    """Conservative: the largest relative and absolute differences of a column are
    taken together (rel <= rtol, or abs <= atol)."""
    if d.rel is None:
        return False
    return d.rel <= tol.rtol or (d.abs_ is not None and d.abs_ <= tol.atol)


def _summary(diffs: list[Diff]) -> str:
    numeric = [d for d in diffs if d.rel is not None]
    other = [d for d in diffs if d.rel is None]
    parts = []
    if numeric:
        worst = max(numeric, key=lambda d: d.rel)
        parts.append(f"max rel {worst.rel:.3g} in {worst.file}:{worst.what}"
                     + (f" (+{len(numeric) - 1} more)" if len(numeric) > 1 else ""))
    for d in other[:3]:
        parts.append(f"{d.file + ': ' if d.file else ''}{d.what}: {d.detail}")
    if len(other) > 3:
        parts.append(f"+{len(other) - 3} more")
    return "; ".join(parts)


def _load_manifest(d: Path) -> dict:
    m = d / "manifest.json"
    if not m.exists():
        sys.exit(f"parity: {m} is missing (not an output folder of 'parity.py run')")
    return json.loads(m.read_text())


def cmd_compare(args: argparse.Namespace) -> int:
    a, b = Path(args.a).resolve(), Path(args.b).resolve()
    ma, mb = _load_manifest(a), _load_manifest(b)
    tol = Tol(args.rtol, args.atol)
    names = list(ma["cases"]) + [n for n in mb["cases"] if n not in ma["cases"]]
    if args.only:
        pats = [s.strip() for arg in args.only for s in arg.split(",") if s.strip()]
        names = [n for n in names if any(fnmatch.fnmatchcase(n, p) for p in pats)]
    order = {c.name: i for i, c in enumerate(all_cases(Path(ma.get("root", DEFAULT_ROOT))))}
    names.sort(key=lambda n: order.get(n, len(order)))
    print(f"A: {a}  (code {ma['code']}, commit {ma.get('git', {}).get('commit', '')[:10]}, "
          f"source hash {ma.get('zigrid', {}).get('source_hash')})")
    print(f"B: {b}  (code {mb['code']}, commit {mb.get('git', {}).get('commit', '')[:10]}, "
          f"source hash {mb.get('zigrid', {}).get('source_hash')})")
    if ma.get("root") != mb.get("root"):
        print(f"note: the scenario roots differ: {ma.get('root')} against {mb.get('root')}")
    if tol.on():
        print(f"tolerance: numeric differences with |a - b| <= {tol.atol:g} + {tol.rtol:g} max(|a|, |b|) are ACCEPTED "
              "(reported as within-tol, not identical)")
    counts: dict[str, int] = {}
    report = []
    w = max((len(n) for n in names), default=10)
    print(f"{'case':<{w}}  {'status':<10}  {'exit':<4}  detail")
    for n in names:
        ra, rb = ma["cases"].get(n), mb["cases"].get(n)
        status, diffs = compare_case(a, b, ra, rb, tol)
        counts[status] = counts.get(status, 0) + 1
        ea, eb = (str(r["exit_code"]) if r else "-" for r in (ra, rb))
        ex = ea if ea == eb else f"{ea}/{eb}"
        print(f"{n:<{w}}  {status:<10}  {ex!s:<4}  {_summary(diffs)}", flush=True)
        if args.verbose and diffs:
            for d in diffs[: args.verbose_limit]:
                print(f"{'':<{w}}    {d.file}: {d.what}: {d.detail}")
            if len(diffs) > args.verbose_limit:
                print(f"{'':<{w}}    ... {len(diffs) - args.verbose_limit} more")
        report.append({"case": n, "status": status, "diffs": [asdict(d) for d in diffs]})
    ok = counts.get("identical", 0) + (counts.get("within-tol", 0) if tol.on() else 0)
    print(f"{len(names)} cases: " + ", ".join(f"{v} {k}" for k, v in sorted(counts.items()))
          + (f" (within-tol accepted: rtol {tol.rtol:g}, atol {tol.atol:g})" if tol.on() and counts.get("within-tol") else ""))
    if args.json:
        Path(args.json).write_text(json.dumps({"a": str(a), "b": str(b), "rtol": tol.rtol, "atol": tol.atol,
                                               "cases": report}, indent=1, default=str) + "\n")
    return 0 if ok == len(names) and names else 1


# ---------------------------------------------------------------------------------- main

def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], epilog="python scripts/parity.py CMD --help",
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="run every case with one copy of the code")
    r.add_argument("--code", required=True, help="folder holding the zigrid_cli package to run (set as PYTHONPATH)")
    r.add_argument("--out", required=True, help="output folder (one subfolder per case, manifest.json)")
    r.add_argument("--only", action="append", metavar="NAMES",
                   help="comma-separated case names or glob patterns (see 'list'); repeatable; "
                        "updates those cases of an existing output folder")
    r.add_argument("--jobs", type=int, default=2, help="single runs in parallel (default 2; sweeps run alone, "
                                                       f"each with --workers {SWEEP_WORKERS})")
    r.add_argument("--timeout", type=float, default=1800.0, help="seconds per case (default 1800)")
    r.add_argument("--python", default=sys.executable, help="interpreter with zigrid's dependencies (default this one)")
    r.add_argument("--root", default=str(DEFAULT_ROOT), help="repository whose scenario files are run (default this one)")
    r.set_defaults(fn=cmd_run)
    ls = sub.add_parser("list", help="print the cases")
    ls.add_argument("--only", action="append", metavar="NAMES")
    ls.add_argument("--root", default=str(DEFAULT_ROOT))
    ls.set_defaults(fn=cmd_list)
    c = sub.add_parser("compare", help="compare two output folders bit for bit")
    c.add_argument("a")
    c.add_argument("b")
    c.add_argument("--rtol", type=float, default=0.0, help="accept numeric differences up to this relative size")
    c.add_argument("--atol", type=float, default=0.0, help="and up to this absolute size (default 0)")
    c.add_argument("--only", action="append", metavar="NAMES")
    c.add_argument("-v", "--verbose", action="store_true", help="every difference, not only the worst")
    c.add_argument("--verbose-limit", type=int, default=20)
    c.add_argument("--json", help="also write the full report here")
    c.set_defaults(fn=cmd_compare)
    args = ap.parse_args(argv)
    return args.fn(args)


if __name__ == "__main__":
    sys.exit(main())
