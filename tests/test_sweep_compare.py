"""``zigrid sweep`` and ``zigrid compare`` through the real entry point."""

from __future__ import annotations

import copy
import signal
import subprocess
import time

import pyarrow.parquet as pq
import pytest
import numpy as np
import yaml

from tests.scenario_helpers import LOADSTEP, ZIGRID, write, zigrid


def sweep_files(tmp, t_end=6.5, with_bad=True):
    base = copy.deepcopy(LOADSTEP)
    base["simulation"]["t_end"] = t_end
    write(tmp, base, "base.yaml")
    mix = {"3sg": {"units": {"G1": {"kind": "sg"}}}}
    if with_bad:
        mix["bad"] = {"units": {"G2": {"kind": "ibr", "params": {"p_max_mw": 50.0}}}}  # valid input; fails when it runs
    sweep = {"name": "sw", "base": "base.yaml", "axes": {
        "mix": mix,
        "h": {"h24": {}, "h10": {"units": {"G1": {"params": {"h_s": 10.0}}}}},
    }}
    return write(tmp, sweep, "sweep.yaml")


def summary(path):
    return pq.read_table(path).to_pylist()


def test_sweep_records_a_failing_case_and_resumes(tmp_path):
    sw = sweep_files(tmp_path)
    out = tmp_path / "out"
    r = zigrid("sweep", sw, "--out", out, "--workers", "2")
    assert r.returncode == 1, r.stderr  # the sweep finished, and says that a case did not
    assert "2 survived, 0 lost, 0 undetermined, 2 failed or invalid" in r.stdout, r.stdout
    rows = {x["case"]: x for x in summary(out / "summary.parquet")}
    assert set(rows) == {"sw-3sg-h24", "sw-3sg-h10", "sw-bad-h24", "sw-bad-h10"}
    assert rows["sw-3sg-h24"]["status"] == "completed" and rows["sw-3sg-h10"]["status"] == "completed"
    err = rows["sw-bad-h24"]["error"]
    assert rows["sw-bad-h24"]["status"] == "failed" and "outside its limits [0, 50] MW" in err, err
    # less inertia on G1: a deeper nadir (the variation really reached the case)
    assert rows["sw-3sg-h10"]["system_freq_nadir_hz"] < rows["sw-3sg-h24"]["system_freq_nadir_hz"] - 0.05
    assert (out / "sw-3sg-h10" / "metrics.json").exists() and (out / "plots" / "system_freq_nadir_hz.png").exists()
    # a second run skips what is done, re-runs what is missing
    (out / "sw-3sg-h10" / "metrics.json").unlink()
    r = zigrid("sweep", sw, "--out", out, "--workers", "1")
    assert "sw-3sg-h24: skipped (done)" in r.stderr and "sw-3sg-h10: completed (" in r.stderr
    r = zigrid("sweep", sw, "--out", out, "--workers", "1", "--force")
    assert "skipped" not in r.stderr


def test_interrupted_sweep_resumes(tmp_path):
    # long enough cases that the second is still running when the signal comes
    sw = sweep_files(tmp_path, t_end=20.0, with_bad=False)
    out = tmp_path / "out"
    # SIGINT at its default in the child: a test run started in the background (nohup,
    # `make test &`) has it ignored, and Python then installs no KeyboardInterrupt
    p = subprocess.Popen([ZIGRID, "sweep", str(sw), "--out", str(out), "--workers", "1"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    first = out / "summary.parquet"  # written after each finished case
    t0 = time.time()
    while not first.exists() and time.time() - t0 < 120:
        time.sleep(0.05)
    assert first.exists()
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 130, err
    done = {x["case"]: x["status"] for x in summary(out / "summary.parquet")}
    assert done["sw-3sg-h24"] == "completed"
    assert done.get("sw-3sg-h10") in (None, "interrupted")
    r = zigrid("sweep", sw, "--out", out, "--workers", "1")
    assert r.returncode == 0
    assert "sw-3sg-h24: skipped (done)" in r.stderr and "sw-3sg-h10: completed (" in r.stderr
    # a resumed sweep stopped before it reached a done case keeps that case in its
    # summary: the first case redone, the second done, the signal while the first runs
    (out / "sw-3sg-h24" / "metrics.json").unlink()
    first.unlink()
    p = subprocess.Popen([ZIGRID, "sweep", str(sw), "--out", str(out), "--workers", "1"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    t0 = time.time()
    while not first.exists() and time.time() - t0 < 120:
        time.sleep(0.05)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 130, err
    done = {x["case"]: x["status"] for x in summary(out / "summary.parquet")}
    assert done["sw-3sg-h10"] == "completed", done
    assert done.get("sw-3sg-h24") in (None, "interrupted"), done


def test_compare_is_two_sided(tmp_path):
    base = copy.deepcopy(LOADSTEP)
    base["simulation"]["t_end"] = 8.0  # long enough to judge the slower swing of a lighter G1
    p = write(tmp_path, base, "a.yaml")
    assert zigrid("run", p, "--out", tmp_path / "a", "-q", "--no-plots").returncode == 0
    assert zigrid("run", p, "--out", tmp_path / "b", "-q", "--no-plots").returncode == 0
    r = zigrid("compare", tmp_path / "b", tmp_path / "a" / "metrics.json")
    assert r.returncode == 0 and "no change beyond tolerance" in r.stdout
    # less inertia on G1: a deeper nadir and a faster RoCoF
    worse = copy.deepcopy(base)
    worse["units"]["G1"]["params"] = {"h_s": 8.0}
    assert zigrid("run", write(tmp_path, worse, "c.yaml"), "--out", tmp_path / "c", "-q", "--no-plots").returncode == 0
    r = zigrid("compare", tmp_path / "c", tmp_path / "a" / "metrics.json", "--tol-hz", "0.01")
    assert r.returncode == 1
    line = next(x for x in r.stdout.splitlines() if "system_freq_nadir_hz" in x)
    assert "CHANGED (down)" in line
    assert "CHANGED (up)" in next(x for x in r.stdout.splitlines() if "system_rocof_max_hz_s" in x)
    # more inertia: a higher nadir is a change too (the gate is two-sided)
    better = copy.deepcopy(base)
    better["units"]["G1"]["params"] = {"h_s": 40.0}
    assert zigrid("run", write(tmp_path, better, "d.yaml"), "--out", tmp_path / "d", "-q", "--no-plots").returncode == 0
    r = zigrid("compare", tmp_path / "d", tmp_path / "a" / "metrics.json")
    assert r.returncode == 1 and "CHANGED (up)" in next(x for x in r.stdout.splitlines() if "system_freq_nadir_hz" in x)
    # tolerances are honoured, per metric
    r = zigrid("compare", tmp_path / "c", tmp_path / "a" / "metrics.json", "--tol-hz", "5", "--tol", "rocof_max_hz_s=5")
    assert r.returncode == 0, r.stdout
    r = zigrid("compare", tmp_path / "c", tmp_path / "a", "--tol", "rocof=x")
    assert r.returncode == 2 and "--tol" in r.stderr


def test_compare_sweeps_missing_case_and_update(tmp_path):
    sw = sweep_files(tmp_path, with_bad=False)
    out = tmp_path / "out"
    assert zigrid("sweep", sw, "--out", out, "--workers", "2").returncode == 0
    base = tmp_path / "baseline.parquet"
    assert zigrid("compare", out, base, "--update").returncode == 0
    assert zigrid("compare", out, base).returncode == 0
    # a sweep that lost a case
    doc = yaml.safe_load(sw.read_text())
    del doc["axes"]["h"]["h10"]
    sw.write_text(yaml.safe_dump(doc))
    out2 = tmp_path / "out2"
    assert zigrid("sweep", sw, "--out", out2, "--workers", "1").returncode == 0
    r = zigrid("compare", out2, base)
    assert r.returncode == 1 and "MISSING" in r.stdout
    # per-unit metrics are in the summary too
    rows = summary(out / "summary.parquet")
    assert all(r["survived"] for r in rows)
    assert all(np.isfinite(r["G1_freq_nadir_hz"]) and np.isfinite(r["bus5_v_final_pu"]) for r in rows)


def test_compare_refuses_unrelated_runs_and_unknown_metrics(tmp_path):
    a = copy.deepcopy(LOADSTEP)
    b = copy.deepcopy(LOADSTEP)
    b["name"] = "other"
    assert zigrid("run", write(tmp_path, a, "a.yaml"), "--out", tmp_path / "a", "-q", "--no-plots").returncode == 0
    assert zigrid("run", write(tmp_path, b, "b.yaml"), "--out", tmp_path / "b", "-q", "--no-plots").returncode == 0
    r = zigrid("compare", tmp_path / "b", tmp_path / "a")
    assert r.returncode == 2 and "compares scenario 'other'" in r.stderr
    r = zigrid("compare", tmp_path / "a", tmp_path / "a", "--metric", "nadir")
    assert r.returncode == 2 and "--metric nadir: unknown metric" in r.stderr


@pytest.mark.parametrize("sig, times", [(signal.SIGINT, 1), (signal.SIGTERM, 1), (signal.SIGINT, 2)])
def test_a_pool_sweep_stops_cleanly(tmp_path, sig, times):
    """Ctrl-C or SIGTERM on a sweep with two workers: it exits 130 within 2 s without a
    traceback, the queued cases are cancelled and the running ones stopped (no case
    finishes after the exit), what finished is in the summary, and a rerun resumes.
    ``times`` = 2: the signal twice, 20 ms apart (a double Ctrl-C; GNU timeout signals
    the command and then its process group), which must not cut the cleanup short."""
    base = copy.deepcopy(LOADSTEP)
    base["simulation"]["t_end"] = 12.0
    write(tmp_path, base, "base.yaml")
    sweep = {"name": "st", "base": "base.yaml",
             "axes": {"h": {f"h{h}": {"units": {"G1": {"params": {"h_s": float(h)}}}} for h in (10, 14, 18, 22, 26, 30)}}}
    sw = write(tmp_path, sweep, "sweep.yaml")
    out = tmp_path / "out"
    p = subprocess.Popen([ZIGRID, "sweep", str(sw), "--out", str(out), "--workers", "2"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    first = out / "summary.parquet"
    t0 = time.time()
    while not first.exists() and time.time() - t0 < 300:
        time.sleep(0.05)
    assert first.exists()
    p.send_signal(sig)
    t_sig = time.time()
    for _ in range(times - 1):
        time.sleep(0.02)
        p.send_signal(sig)
    _, err = p.communicate(timeout=60)
    assert time.time() - t_sig < 2.0, err
    assert p.returncode == 130, err
    # the executor's thread must not complain about the cancelled queue (CPython 3.11's
    # InvalidStateError when a future cancelled from outside meets a broken pool)
    assert "Traceback" not in err, err
    done = {x["case"] for x in summary(first)}

    def finished():
        return {d.name for d in out.iterdir() if (d / "metrics.json").exists()}

    at_exit = finished()
    # a case may have written its files just before the signal and not yet reached
    # the summary; nothing finishes after the exit
    assert 1 <= len(done) < 6 and done <= at_exit
    time.sleep(3.0)
    assert finished() == at_exit
    r = zigrid("sweep", sw, "--out", out, "--workers", "2")
    assert r.returncode == 0 and r.stderr.count("skipped (done)") == len(at_exit), r.stderr


def test_a_patch_that_changes_a_units_kind_replaces_it():
    from zigrid_cli.schema.sweep import merge

    base = {"units": {"G1": {"kind": "ibr", "control": "dynamic_vsg", "params": {"inner": "cascaded"}}, "G2": {"kind": "sg"}}}
    out = merge(base, {"units": {"G1": {"kind": "sg"}}})
    assert out["units"]["G1"] == {"kind": "sg"} and out["units"]["G2"] == {"kind": "sg"}
    # the same kind: a patch of its parameters merges as before
    out = merge(base, {"units": {"G1": {"kind": "ibr", "params": {"k_q": 0.05}}}})
    assert out["units"]["G1"]["control"] == "dynamic_vsg" and out["units"]["G1"]["params"] == {"inner": "cascaded", "k_q": 0.05}


def test_resume_redoes_results_of_other_code_and_summary_reads(tmp_path):
    base = copy.deepcopy(LOADSTEP)
    write(tmp_path, base, "base.yaml")
    sw = write(tmp_path, {"name": "one", "base": "base.yaml", "axes": {"h": {"h24": {}}}}, "sweep.yaml")
    out = tmp_path / "out"
    assert zigrid("sweep", sw, "--out", out, "--workers", "1").returncode == 0
    r = zigrid("sweep", sw, "--out", out, "--workers", "1")
    assert "one-h24: skipped (done)" in r.stderr
    # a result stamped by other code (an older zigrid) is computed again, not reused
    mj = out / "one-h24" / "metrics.json"
    m = __import__("json").loads(mj.read_text())
    m["code_hash"] = "0000000000000000"
    mj.write_text(__import__("json").dumps(m))
    r = zigrid("sweep", sw, "--out", out, "--workers", "1")
    assert "one-h24: completed (" in r.stderr, r.stderr
    r = zigrid("summary", out, "--format", "csv")
    assert r.returncode == 0, r.stderr
    head, row = r.stdout.strip().splitlines()
    assert head.startswith("case,h,status,verdict,nadir_hz") and row.startswith("one-h24,h24,completed,survived,")
    nadir = float(row.split(",")[4])
    assert abs(nadir - summary(out / "summary.parquet")[0]["system_freq_nadir_hz"]) < 5e-4


FIGURES = ["frequencies.png", "unit_G1.png", "unit_G2.png", "unit_G3.png", "bus_voltages.png"]


@pytest.mark.parametrize("workers", ["1", "2"])
def test_case_figures_only_with_plots(tmp_path, workers):
    """By default the cases get their data files and no figures (the summary's are
    drawn); ``--plots`` draws each case's; on a resumed sweep ``--plots`` draws the
    figures of the cases done before without them, and those only; ``zigrid plot
    SWEEP`` draws the same bytes."""
    sw = sweep_files(tmp_path, t_end=1.0, with_bad=False)
    out = tmp_path / "out"
    r = zigrid("sweep", sw, "--out", out, "--workers", workers)
    assert r.returncode == 0, r.stderr
    cases = ["sw-3sg-h24", "sw-3sg-h10"]
    for case in cases:
        assert (out / case / "metrics.json").exists() and (out / case / "timeseries.parquet").exists()
        assert not (out / case / "plots").exists()
    assert (out / "plots" / "system_freq_nadir_hz.png").exists()
    r = zigrid("sweep", sw, "--out", out / "with", "--workers", workers, "--plots")
    assert r.returncode == 0, r.stderr
    drawn = {c: {n: (out / "with" / c / "plots" / n).read_bytes() for n in FIGURES} for c in cases}
    assert sorted(p.name for p in (out / "with" / cases[0] / "plots").iterdir()) == sorted(FIGURES)
    # resumed with --plots: the first folder's cases are done, without figures
    (out / cases[1] / "metrics.json").unlink()  # and this one is run again
    r = zigrid("sweep", sw, "--out", out, "--workers", workers, "--plots")
    assert r.returncode == 0, r.stderr
    assert f"{cases[0]}: skipped (done)" in r.stderr and f"{cases[0]}: figures drawn" in r.stderr, r.stderr
    assert f"{cases[1]}: completed (" in r.stderr and f"{cases[1]}: figures" not in r.stderr, r.stderr
    for c in cases:  # drawn from the files or by the run: the same bytes as a sweep with --plots
        assert {n: (out / c / "plots" / n).read_bytes() for n in FIGURES} == drawn[c], c
    r = zigrid("sweep", sw, "--out", out, "--workers", workers, "--plots")
    assert r.returncode == 0 and "figures" not in r.stderr, r.stderr  # nothing left to draw
    r = zigrid("plot", out / "with")
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == [str(out / "with" / c / "plots" / n) for c in cases for n in FIGURES]
    for c in cases:
        assert {n: (out / "with" / c / "plots" / n).read_bytes() for n in FIGURES} == drawn[c], c


def test_a_pool_takes_the_longest_cases_first():
    """On a pool the cases with the most steps go first (ties in the sweep's order);
    in one process, the sweep's order."""
    from types import SimpleNamespace

    from zigrid_cli.sweep import _longest_first

    def case(name, t_end, dt):
        return name, {}, SimpleNamespace(scenario=SimpleNamespace(simulation=SimpleNamespace(t_end=t_end, dt=dt)))

    todo = [case("a", 10.0, 50e-6), case("b", 20.0, 50e-6), case("c", 10.0, 5e-6), case("d", 10.0, 50e-6)]
    assert [c[0] for c in _longest_first(todo, 2)] == ["c", "b", "a", "d"]
    assert [c[0] for c in _longest_first(todo, 1)] == ["a", "b", "c", "d"]
