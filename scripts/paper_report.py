"""Write docs/paper-reproduction.md (and its figures) from a sweep of
scenarios/paper/matrix.yaml: each finding of the paper's study (sec. IV) beside what zigrid
gives, marked reproduced / differs. Every number in the page is read from the
sweep's files here; the page is not edited by hand.

    zigrid sweep scenarios/paper/matrix.yaml --out results/matrix --workers 2
    python scripts/paper_report.py results/matrix       # or: make report
"""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pyarrow.parquet as pq  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
FIG = DOCS / "figures"
MIXES = {"3sg": "3 SG", "1ibr2sg": "1 IBR + 2 SG", "2ibr1sg": "2 IBR + 1 SG", "3ibr": "3 IBR"}  # the paper's
EXTRA = {"3ibr-cascaded": "3 IBR, cascaded inner control",  # not the paper's: its 3 IBR with a current limit
         "3ibr-limited": "3 IBR, direct with current limit"}
SWITCHING = {f"{m}-switching": f"{MIXES[m]}, switching" for m in ("1ibr2sg", "2ibr1sg", "3ibr")}  # the switching bridge
# not the paper's: grid-following units where its mixes have grid-forming ones, and its 3 SG with UFLS
GFL = {"1gfl2sg": "1 GFL + 2 SG", "2gfl1sg": "2 GFL + 1 SG"}
UFLS = {"3sg-ufls": "3 SG, UFLS"}
#: the switching units in 2 us substeps of a 50 us step, the paper's way (docs/substep.md)
SUBSTEP = {f"{m}-substep": f"{MIXES[m]}, switching in a substep" for m in ("1ibr2sg", "2ibr1sg", "3ibr")}
ALL = {**MIXES, **EXTRA, **GFL, **UFLS, **SWITCHING, **SUBSTEP}
EVENTS = {"loadstep": "+90 MW load step", "fault15ms": "15 ms fault, line 5-7", "fault300ms": "300 ms fault, line 5-7",
          "trip-g1": "unit 1 trip", "islanding": "islanding (5-7 and 6-9 open)"}
UNITS = ("G1", "G2", "G3")
IBR_MW = {"G1": 150.0, "G2": 250.0, "G3": 100.0}  # inverter capacities (configs/units/ieee9.yaml)
SG_MVA = {"G1": 247.5, "G2": 192.0, "G3": 128.0}  # machine ratings
T_EVENT = 1.0  # every matrix event is at 1 s (scenarios/paper/)


class Case:
    def __init__(self, root: Path, mix: str, event: str):
        self.dir = root / f"matrix-{mix}-{event}"
        self.m = json.loads((self.dir / "metrics.json").read_text())
        t = pq.read_table(self.dir / "timeseries.parquet")
        self.d = {k: t.column(k).to_numpy() for k in t.column_names}
        self.t = self.d["time_s"]

    @property
    def survived(self) -> bool:
        return bool(self.m["survived"])

    @property
    def outcome(self) -> str:
        """survives / lost / undetermined"""
        v = self.m.get("verdict", "survived" if self.survived else "lost")
        return {"survived": "survives"}.get(v, v)

    def least_damped(self) -> str:
        """The least damped significant mode over the units: 'f Hz, ζ %' (— if none)."""
        modes = [md for md in (self.m.get("modes") or {}).values() if md]
        if not modes:
            return "—"
        md = min(modes, key=lambda x: x["damping_ratio"])
        return f"{md['freq_hz']:.2f} Hz, {100 * md['damping_ratio']:.1f} %"

    def sysm(self, key: str):
        return self.m["system"][key]

    def units_present(self):
        return [u for u in UNITS if f"{u}_p_mw" in self.d]

    def rating(self, u: str) -> float:
        """The unit's rating in this case: MW capacity of an inverter, MVA of a machine."""
        return IBR_MW[u] if f"{u}_vdc_pu" in self.d else SG_MVA[u]  # every inverter has a DC side

    def peak(self, q: str) -> float:
        """Largest |P| (MW) or |Q| (Mvar) over the units after the first event."""
        m = self.t >= T_EVENT
        return max(float(np.nanmax(np.abs(self.d[f"{u}_{q}"][m]))) for u in self.units_present())

    def swing_last(self, seconds: float = 2.0) -> float:
        """Largest peak-to-peak unit power over the last seconds, in % of the unit's rating."""
        m = self.t >= self.t[-1] - seconds
        return max(100 * float(np.ptp(self.d[f"{u}_p_mw"][m])) / self.rating(u) for u in self.units_present())

    def unit_settling(self):
        """The latest settling time over the units (their own frequencies; None if one never settles)."""
        vals = [self.m["units"][u]["settling_time_s"] for u in self.units_present() if u in self.m["units"]]
        return None if any(v is None for v in vals) else max(vals)

    def overvoltage_after(self, t_clear: float) -> float:
        """Largest rise of a bus voltage after t_clear above its own pre-event value (pu)."""
        pre = self.t < T_EVENT
        post = self.t >= t_clear
        return max(float(np.nanmax(self.d[f"bus{b}_v_pu"][post]) - np.nanmean(self.d[f"bus{b}_v_pu"][pre])) for b in range(1, 10))

    def bus_v(self, bus: int, what: str) -> float:
        return float(self.m["buses"][str(bus)][what]) if "buses" in self.m and str(bus) in self.m["buses"] else float("nan")

    def max_dev(self) -> float:
        f = self.d["system_freq_hz"][self.t >= T_EVENT]
        return float(np.nanmax(np.abs(f - 60.0)))


def side_by_side(c) -> list[str]:
    """The findings the paper makes with inverters, averaged and switching bridge
    side by side, and what the switching bridge changes."""
    out = ["| finding (3 IBR) | averaged | switching | what the switching bridge changes |", "|---|---|---|---|"]

    def line(finding, a, s, va, vs, rel_tol, unit=""):
        if va is None or vs is None or not np.isfinite(va) or not np.isfinite(vs):
            change = "—"
        elif abs(vs - va) <= rel_tol * max(abs(va), 1e-9):
            change = (f"nothing ({'+' if vs >= va else ''}{fmt(vs - va, 3)}{unit}): a gap to the paper here "
                      "is not the averaged bridge's")
        else:
            change = f"moves it by {'+' if vs >= va else ''}{fmt(vs - va, 3)}{unit}"
        out.append(f"| {finding} | {a} | {s} | {change} |")

    a, w = c("3ibr", "loadstep"), c("3ibr-switching", "loadstep")
    line("load step: final deviation from 60 Hz", f"{fmt(60 - a.sysm('freq_final_hz'), 3)} Hz",
         f"{fmt(60 - w.sysm('freq_final_hz'), 3)} Hz", 60 - a.sysm("freq_final_hz"), 60 - w.sysm("freq_final_hz"), 0.2, " Hz")
    a, w = c("3ibr", "fault15ms"), c("3ibr-switching", "fault15ms")
    line("15 ms fault: largest COI deviation", f"{fmt(a.max_dev(), 3)} Hz", f"{fmt(w.max_dev(), 3)} Hz",
         a.max_dev(), w.max_dev(), 0.05, " Hz")
    line("15 ms fault: peak P", f"{fmt(a.peak('p_mw'), 0)} MW", f"{fmt(w.peak('p_mw'), 0)} MW",
         a.peak("p_mw"), w.peak("p_mw"), 0.05, " MW")
    line("15 ms fault: peak Q", f"{fmt(a.peak('q_mvar'), 0)} Mvar", f"{fmt(w.peak('q_mvar'), 0)} Mvar",
         a.peak("q_mvar"), w.peak("q_mvar"), 0.05, " Mvar")
    a, w = c("3ibr", "fault300ms"), c("3ibr-switching", "fault300ms")
    ra, rw = a.overvoltage_after(T_EVENT + 0.3), w.overvoltage_after(T_EVENT + 0.3)
    out.append(f"| 300 ms fault | {a.outcome}, overvoltage {fmt(ra)} pu | "
               f"{w.outcome}, overvoltage {fmt(rw)} pu | "
               f"{'the same verdict' if a.outcome == w.outcome else 'a different verdict'}; overvoltage "
               f"{fmt(rw - ra, 3)} pu |")
    a, w = c("3ibr", "trip-g1"), c("3ibr-switching", "trip-g1")
    line("unit 1 trip: COI nadir", f"{fmt(a.sysm('freq_nadir_hz'))} Hz", f"{fmt(w.sysm('freq_nadir_hz'))} Hz",
         60 - a.sysm("freq_nadir_hz"), 60 - w.sysm("freq_nadir_hz"), 0.2, " Hz in the deviation")
    a, w = c("3ibr", "islanding"), c("3ibr-switching", "islanding")
    out.append(f"| islanding: buses 5, 6, 8 | {fmt(a.bus_v(5, 'v_final_pu'))}, {fmt(a.bus_v(6, 'v_final_pu'))}, "
               f"{fmt(a.bus_v(8, 'v_final_pu'))} pu; {a.outcome} | "
               f"{fmt(w.bus_v(5, 'v_final_pu'))}, {fmt(w.bus_v(6, 'v_final_pu'))}, {fmt(w.bus_v(8, 'v_final_pu'))} pu; "
               f"{w.outcome} | "
               f"{'the same verdict' if a.outcome == w.outcome else 'a different verdict'} |")
    out += ["", "| mix | event | averaged: verdict, COI nadir | switching at 5 µs: verdict, COI nadir | "
            "switching in 2 µs substeps of 50 µs (the paper's way): verdict, COI nadir |", "|---|---|---|---|---|"]
    for m in ("1ibr2sg", "2ibr1sg", "3ibr"):
        for e in EVENTS:
            a, w, s_ = c(m, e), c(f"{m}-switching", e), c(f"{m}-substep", e)
            out.append(f"| {MIXES[m]} | {e} | {a.outcome}, {fmt(a.sysm('freq_nadir_hz'))} Hz | "
                       f"{w.outcome}, {fmt(w.sysm('freq_nadir_hz'))} Hz | "
                       f"{s_.outcome}, {fmt(s_.sysm('freq_nadir_hz'))} Hz |")
    return out


def forming_following(c) -> list[str]:
    """Grid-forming, grid-following and synchronous units side by side on each event,
    and the 3 SG with and without under-frequency load shedding."""
    out = ["| event | mix | verdict | COI nadir (Hz) | RoCoF (Hz/s) | peak P (MW) | peak Q (Mvar) |",
           "|---|---|---|---|---|---|---|"]
    for e, what in EVENTS.items():
        for m, label in (("3sg", MIXES["3sg"]), ("1ibr2sg", "1 GFM + 2 SG"), ("1gfl2sg", GFL["1gfl2sg"]),
                         ("2ibr1sg", "2 GFM + 1 SG"), ("2gfl1sg", GFL["2gfl1sg"])):
            k = c(m, e)
            verdict = k.outcome if k.outcome == "survives" else f"{k.outcome}: " + cell(k.m.get("reason") or "")
            out.append(f"| {what} | {label} | {verdict} | {fmt(k.sysm('freq_nadir_hz'))} | "
                       f"{fmt(k.sysm('rocof_max_hz_s'))} | {fmt(k.peak('p_mw'), 0)} | {fmt(k.peak('q_mvar'), 0)} |")
    out += ["", "| event | 3 SG: verdict, COI nadir, final | with UFLS: verdict, COI nadir, final | load shed |",
            "|---|---|---|---|"]
    for e, what in EVENTS.items():
        a, u = c("3sg", e), c("3sg-ufls", e)
        shed = (u.m.get("protection") or {}).get("load_shed_mw_total") or 0.0
        out.append(f"| {what} | {a.outcome}, {fmt(a.sysm('freq_nadir_hz'))} Hz, {fmt(a.sysm('freq_final_hz'))} Hz | "
                   f"{u.outcome}, {fmt(u.sysm('freq_nadir_hz'))} Hz, {fmt(u.sysm('freq_final_hz'))} Hz | "
                   f"{fmt(shed, 1)} MW |")
    return out


def fmt(x, nd=2):
    if x is None or (isinstance(x, float) and not np.isfinite(x)):
        return "—"
    return f"{x + 0.0:.{nd}f}".replace("-0." + "0" * nd, "0." + "0" * nd)


def cell(text: str) -> str:
    return str(text).replace("|", "/").replace("\n", " ")


def _island_series(c: "Case", with_g1: bool):
    """The COI frequency of the island with (or without) G1, when the grid split."""
    for isl in c.m.get("islands") or []:
        if ("G1" in isl["units"]) == with_g1:
            return c.d.get(f"island{isl['island']}_freq_hz")
    return None


def figures(cases: dict) -> list[str]:
    FIG.mkdir(parents=True, exist_ok=True)
    names = []
    for ev, title in EVENTS.items():
        split = ev == "islanding"
        # a split grid: each island's own COI (one COI across islands that run apart means nothing)
        panels = [(True, "island of G1 (buses 1, 4, 5, 6)"), (False, "island of G2, G3")] if split else [(None, title)]
        fig, axs = plt.subplots(1, len(panels), figsize=(9 if not split else 12, 3.2), squeeze=False)
        series = []
        for ax, (g1, sub) in zip(axs[0], panels):
            for mix, label in ALL.items():
                if mix in SUBSTEP:  # on the switching mix's line to the figure's width (the table gives both)
                    continue
                c = cases[(mix, ev)]
                f = c.d["system_freq_hz"] if g1 is None else _island_series(c, g1)
                if f is None:
                    continue
                dash = mix in SWITCHING  # the switching bridge dashed, over its averaged mix
                ax.plot(c.t, f, label=label, lw=1, ls="--" if dash else "-",
                        color=f"C{list(MIXES).index(mix.replace('-switching', ''))}" if dash else None)
                if not dash:
                    series.append(f)
            ax.set_xlabel("time (s)")
            ax.set_ylabel("COI frequency (Hz)")
            ax.set_title(sub if split else title)
            ax.grid(alpha=0.3)
        axs[0][-1].legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
        lo = min(float(np.nanmin(f)) for f in series)
        hi = max(float(np.nanmax(f)) for f in series)
        for ax in axs[0]:
            ax.set_ylim(max(lo, 52.0) - 0.1, min(hi, 68.0) + 0.1)
        if split:
            fig.suptitle(title, fontsize=10)
        name = f"freq-{ev}.png"
        fig.tight_layout()
        fig.savefig(FIG / name, dpi=110, metadata={"Software": None})
        plt.close(fig)
        names.append(name)
    return names


def provenance(cases: dict, outputs: list[str]) -> str:
    """The header line: the commit the page is made from (``git rev-parse HEAD``, ``+dirty``
    when the work tree differs from it in anything but this page and its figures) and
    zigrid's code hash the results were computed by (the ``code_hash`` of the cases'
    metrics.json: ``zigrid_cli._numba.SOURCE_HASH`` of the code that ran them), with the
    code hash of the checked-out code when that is another: then the sweep is not this
    code's, and ``make report`` reruns it."""
    from zigrid_cli._numba import SOURCE_HASH

    from provenance import commit as _commit

    commit = _commit(outputs)
    hashes = sorted({str(k.m.get("code_hash", "unknown")) for k in cases.values()})
    made = ", ".join(f"`{h}`" for h in hashes)
    if hashes == [SOURCE_HASH]:
        return f"Made from commit `{commit}`, zigrid code hash {made} (the results' and the checked-out code's)."
    many = "es" if len(hashes) > 1 else ""
    return (f"Made from commit `{commit}`, results from zigrid code hash{many} {made} (the cases' metrics.json"
            f"{': computed by different code' if many else ''}); the code checked out has hash `{SOURCE_HASH}`, "
            "so the sweep is not this code's (`make report` reruns it).")


def main(root: Path, previous: Path | None = None) -> None:
    cases = {(m, e): Case(root, m, e) for m in ALL for e in EVENTS}
    c = lambda m, e: cases[(m, e)]  # noqa: E731
    rows = []

    def row(finding, paper, ours, ok, why=""):
        rows.append(f"| {finding} | {paper} | {ours} | {'reproduced' if ok else '**differs**'} | {why} |")

    # load step
    fin = {m: c(m, "loadstep").sysm("freq_final_hz") for m in MIXES}
    dev = {m: 60.0 - fin[m] for m in MIXES}
    sett = {m: c(m, "loadstep").sysm("settling_time_s") for m in MIXES}
    row("load step, 3 SG", "frequency drops and does not recover",
        f"nadir {fmt(c('3sg', 'loadstep').sysm('freq_nadir_hz'))} Hz, {fmt(fin['3sg'])} Hz at 10 s", dev["3sg"] > 0.2)
    srt = [dev[m] for m in MIXES]  # recovery: the final deviation falls with every IBR added
    row("load step, more IBR", "recovery faster as the IBR share grows",
        "settling " + " → ".join(fmt(sett[m], 1) for m in MIXES) + " s, final deviation "
        + " → ".join(fmt(dev[m], 3) for m in MIXES) + " Hz (3 SG → 3 IBR)",
        all(a >= b for a, b in zip(srt, srt[1:])) and dev["3ibr"] < dev["3sg"],
        "the frequency recovers better with every IBR added (the final deviation falls), but the settling "
        "time is not monotonic: with 1 IBR + 2 SG the frequency sits within 0.05 Hz of its final value almost at "
        "once, with 2 IBR + 1 SG its last swing takes longer; settling against a ±0.05 Hz band is a coarse "
        "measure of 'faster recovery' for deviations this small")
    # 15 ms fault
    all_ok = all(c(m, "fault15ms").survived for m in MIXES)
    row("15 ms fault, all mixes", "stable", ", ".join(f"{MIXES[m]}: {c(m, 'fault15ms').outcome}" for m in MIXES), all_ok)
    f15 = c("3sg", "fault15ms")
    st = f15.unit_settling()
    ok = st is not None and 6.75 <= st <= 11.25
    row("15 ms fault, 3 SG settling", "speeds settle in about 9 s",
        f"unit speeds within ±0.05 Hz of their final value after {fmt(st, 1)} s (criterion 9 s ± 25 %); "
        f"least damped mode {f15.least_damped()}", ok,
        "" if ok else "our machines' speeds settle sooner; the SG, exciter and governor models of the paper's RSCAD case are not published")
    d3, ds = c("3ibr", "fault15ms").max_dev(), f15.max_dev()
    ok = d3 < 0.5 * ds
    row("15 ms fault, 3 IBR frequency", "barely disturbed (better than 3 SG)",
        f"largest COI deviation from 60 Hz {fmt(d3, 3)} Hz against {fmt(ds, 3)} Hz with 3 SG (criterion: under half)", ok,
        "" if ok else "with no current limit the units' power surges past P_max during the fault, γ rises and their "
        "frequency f_n(1 + ω − c_ω γ) dips by c_ω γ for a few cycles")
    d1 = c("1ibr2sg", "fault15ms")
    row("15 ms fault, trend over mixes", "frequency better held as the IBR share grows",
        "COI nadir " + " → ".join(fmt(c(m, "fault15ms").sysm("freq_nadir_hz")) for m in MIXES) + " Hz (3 SG → 3 IBR)",
        all(c(m, "fault15ms").sysm("freq_nadir_hz") >= f15.sysm("freq_nadir_hz") for m in MIXES),
        "" if d1.sysm("freq_nadir_hz") >= f15.sysm("freq_nadir_hz") else
        f"1 IBR + 2 SG dips deeper than 3 SG: the two machines swing against the inverter (least damped mode "
        f"{d1.least_damped()}); the inverter's virtual inertia (H = 100 s on 150 MW) does not follow them")
    p3, q3 = f15.peak("p_mw"), f15.peak("q_mvar")
    ok = 300 <= p3 <= 500 and 600 <= q3 <= 1000
    row("15 ms fault, 3 SG peaks", "≈ 400 MW / 800 Mvar", f"{fmt(p3, 0)} MW / {fmt(q3, 0)} Mvar (criterion ±25 %)", ok,
        "" if ok else "the reactive peak is lower: our IEEE T1 exciters (Sauer-Pai data) and subtransient data are not the paper's")
    pi, qi = c("3ibr", "fault15ms").peak("p_mw"), c("3ibr", "fault15ms").peak("q_mvar")
    row("15 ms fault, 3 IBR peaks", "within 250 MW / 80 Mvar", f"{fmt(pi, 0)} MW / {fmt(qi, 0)} Mvar", pi <= 250 and qi <= 80,
        "" if pi <= 250 and qi <= 80 else "inner control 'direct' without a current limit (the default): the bridge EMF stays at "
        "its set point through the fault (the paper's converter limits its current: see the rows *direct, limited* below)")
    # 300 ms fault
    row("300 ms fault, 3 SG", "loses stability", "survives" if c("3sg", "fault300ms").survived else "loses synchronism", not c("3sg", "fault300ms").survived)
    s3 = c("3ibr", "fault300ms")
    rise = s3.overvoltage_after(T_EVENT + 0.3)
    row("300 ms fault, 3 IBR", "survives (brief overvoltage)",
        f"{s3.outcome}; after clearing a bus voltage rises {fmt(rise)} pu above its pre-fault value",
        s3.survived and rise > 0.05, "" if rise > 0.05 else "no overvoltage of more than 0.05 pu after clearing")
    extra = []
    for m in ("1ibr2sg", "2ibr1sg"):
        k = c(m, "fault300ms")
        if not k.survived:
            extra.append(f"- 300 ms fault, {MIXES[m]}: lost ({cell(k.m.get('reason'))}). The machines' first swing "
                         "after the 300 ms fault carries them past 180° from the inverter, whose angle moves slowly "
                         "(α_min = 0.005: H = 100 s); the paper reports this event for 3 SG and 3 IBR only.")
    # unit 1 trip
    tn = c("3sg", "trip-g1")
    row("unit 1 trip, 3 SG", "falls to ≈ 57.5 Hz, keeps oscillating",
        f"nadir {fmt(tn.sysm('freq_nadir_hz'))} Hz, final {fmt(tn.sysm('freq_final_hz'))} Hz", tn.sysm("freq_nadir_hz") < 58.0,
        "our TGOV1/GENROU with Sauer-Pai data arrest the fall at a higher nadir and damp it; the RSCAD models are not published")
    ti = c("3ibr", "trip-g1")
    sw = ti.swing_last()
    nad = ti.sysm("freq_nadir_hz")
    ok = ti.survived and ti.sysm("freq_final_hz") > 59.9 and sw < 10 and 59.25 <= nad <= 59.75
    row("unit 1 trip, 3 IBR", "dips to ≈ 59.5 Hz and recovers",
        f"nadir {fmt(nad)} Hz, final {fmt(ti.sysm('freq_final_hz'))} Hz; {ti.outcome}; "
        f"largest unit power swing over the last 2 s {fmt(sw, 1)} % of rating (criterion: nadir 59.5 ± 0.25 Hz)", ok,
        "" if ok else "recovers as the paper's, but the dip is shallower: with α ∈ [0.005, 0.02] the units take the lost "
        "power as a droop of α_min (0.2 pu more per unit costs 0.001 pu, 0.06 Hz); a 0.5 Hz dip needs a softer "
        "droop or a slower response than the paper's Table II values give here")
    # islanding
    il = c("3ibr", "islanding")
    v8, v5, v6 = il.bus_v(8, "v_final_pu"), il.bus_v(5, "v_final_pu"), il.bus_v(6, "v_final_pu")
    row("islanding, 3 IBR", "bus 8 island holds voltage; buses 5, 6 sag to ≈ 0.52 pu; survives",
        f"bus 8 {fmt(v8)} pu, bus 5 {fmt(v5)} pu, bus 6 {fmt(v6)} pu; {il.outcome}",
        il.survived and v8 > 0.9 and 0.3 < min(v5, v6) < 0.75,
        "" if il.survived and v8 > 0.9 and 0.3 < min(v5, v6) < 0.75 else
        "G1 alone in the 5-6 island has more load than P_max and, with inner control 'direct', holds its voltage: the "
        "load cannot fall, γ settles at the excess and the unit's frequency moves by c_ω γ (a single-unit island "
        "island); the paper's converter sags the voltage instead, which sheds constant-impedance load")

    # the same findings with a current limit: the cascaded inner control, and the paper's 'direct' with the
    # circular limit (neither is the paper's converter control, whose limit is not published)
    for mix, tag, what in (("3ibr-cascaded", "*cascaded*", "the cascaded inner control's circular limit"),
                           ("3ibr-limited", "*direct, limited*", "the circular limit of 'direct'")):
        kc = c(mix, "fault15ms")
        pc, qc = kc.peak("p_mw"), kc.peak("q_mvar")
        row(f"15 ms fault, 3 IBR peaks, {tag}", "within 250 MW / 80 Mvar", f"{fmt(pc, 0)} MW / {fmt(qc, 0)} Mvar",
            pc <= 250 and qc <= 80, "" if pc <= 250 and qc <= 80 else
            f"{what} (1.2 pu of each unit's rating, 600 MVA in all) brings the peaks down from {fmt(pi, 0)} MW / "
            f"{fmt(qi, 0)} Mvar without a limit; the paper's level needs a lower limit or another split between active "
            "and reactive current, and the paper publishes neither (its Q priority and limits)")
        kc = c(mix, "fault300ms")
        row(f"300 ms fault, 3 IBR, {tag}", "survives (brief overvoltage)",
            f"{kc.outcome}; after clearing a bus voltage rises {fmt(kc.overvoltage_after(T_EVENT + 0.3))} pu",
            kc.survived and kc.overvoltage_after(T_EVENT + 0.3) > 0.05,
            "" if kc.overvoltage_after(T_EVENT + 0.3) > 0.05 else "no overvoltage of more than 0.05 pu after clearing")
        kc = c(mix, "islanding")
        v8, v5, v6 = kc.bus_v(8, "v_final_pu"), kc.bus_v(5, "v_final_pu"), kc.bus_v(6, "v_final_pu")
        ok = kc.survived and v8 > 0.9 and 0.3 < min(v5, v6) < 0.75
        row(f"islanding, 3 IBR, {tag}", "bus 8 island holds voltage; buses 5, 6 sag to ≈ 0.52 pu; survives",
            f"bus 8 {fmt(v8)} pu, bus 5 {fmt(v5)} pu, bus 6 {fmt(v6)} pu; {'survives' if kc.survived else 'lost: ' + cell(kc.m.get('reason'))}",
            ok, "" if ok else ("G1 at its current limit sags the 5-6 island's voltage, which sheds constant-impedance load, "
                               "but less than the paper's (its limit and the island's loads are not published)"
                               if min(v5, v6) < 0.9 else
                               "G1's current in the 5-6 island stays below its limit, so nothing sags the voltage: the "
                               "island's excess load shows in its frequency instead"))

    sbs = side_by_side(c)
    full = ["| mix | event | verdict | nadir (Hz) | instantaneous min (Hz) | final (Hz) | settling (s) | peak P (MW) | peak Q (Mvar) | least damped mode (f, ζ) |",
            "|---|---|---|---|---|---|---|---|---|---|"]
    for m in ALL:
        for e in EVENTS:
            k = c(m, e)
            verdict = k.outcome if k.outcome == "survives" else f"{k.outcome}: " + cell(k.m.get("reason") or "")
            full.append(f"| {ALL[m]} | {e} | {verdict} | "
                        f"{fmt(k.sysm('freq_nadir_hz'))} | {fmt(k.sysm('freq_min_instant_hz'))} | {fmt(k.sysm('freq_final_hz'))} | "
                        f"{fmt(k.sysm('settling_time_s'), 1)} | "
                        f"{fmt(k.peak('p_mw'), 0)} | {fmt(k.peak('q_mvar'), 0)} | {k.least_damped()} |")
    figs = figures(cases)
    n_ok = sum("| reproduced |" in r for r in rows)
    from zigrid_cli.inverters.controls.dynamic_vsg import DynamicVsgParams

    d = DynamicVsgParams()
    changes = what_changed(c, previous) if previous else ""
    made_from = provenance(cases, ["docs/paper-reproduction.md", *(f"docs/figures/{f}" for f in figs)])
    text = f"""# Paper reproduction: the study matrix

{made_from}

Generated by `scripts/paper_report.py` from a sweep of `scenarios/paper/matrix.yaml`
(`make report`); do not edit by hand. Inverters: the paper's dynamic VSG with the
defaults (τ_ω {d.tau_omega:g} s, α ∈ [{d.alpha_min:g}, {d.alpha_max:g}], c_α {d.c_alpha:g}, c_θ {d.c_theta:g} rad, c_ω {d.c_omega:g}, τ_γ {d.tau_gamma:g} s;
see `docs/vsg-tuning.md`), averaged converter, inner control `direct` (the
paper's); rows marked *cascaded* run the same 3 IBR with the cascaded,
current-limited inner control instead, rows marked *direct, limited* the paper's
`direct` with the circular current limit at 1.2 pu (`docs/models.md`, "Current
limiting"; neither is the paper's converter control, whose limit is not published). The
same mixes with the switching bridge are compared with the averaged ones below.
Synchronous units: GENROU, IEEE T1, TGOV1 (Sauer-Pai data).
Frequencies are centre-of-inertia values of each island (after a split, the
worst island's); the nadir is that of a 100 ms moving mean after the event (the
instantaneous minimum is in the table of every case); "final" is the mean of
the last 0.5 s.

{n_ok} of {len(rows)} findings reproduced.

| finding | paper | zigrid | | why it differs |
|---|---|---|---|---|
""" + "\n".join(rows) + """

The verdict (survives / lost / undetermined) is zigrid's: loss of synchronism
(> 180° from the island's centre of inertia), frequency outside 57–63 Hz,
voltage below 0.5 pu, a sustained power oscillation (a mode of a unit's power in
0.2–4 Hz damped below 3 %, matrix pencil after the last event), divergence;
undetermined when the run is too short to judge a swing. The last column of the
table below gives the least damped mode found over the units.
""" + changes + """

## Averaged and switching bridge side by side

The same mixes with the switching two-level bridge (5 kHz carrier, control
sampled at half the carrier period, 5 µs step) instead of the averaged one; in the
last table also with the switching units in 2 µs substeps of a 50 µs step, as the
paper's RTDS runs them (`docs/substep.md`).
Unit powers of a switching unit are what its control measures (averages over
one carrier period); the averaged model's are instantaneous.

""" + "\n".join(sbs) + """

## Grid-forming, grid-following and synchronous side by side

Not the paper's: its mixes with grid-following units (`control: grid_following`,
`docs/models.md`) where it has grid-forming ones (GFM: the paper's dynamic VSG),
on the same events; the centre of inertia is the synchronous and grid-forming
units' (a grid-following unit has none). Below, the 3 SG with under-frequency load
shedding (the ERCOT scheme at every load bus, `docs/protection.md`) against
the same without.

""" + "\n".join(forming_following(c)) + """

## Beyond the paper's findings

""" + ("\n".join(extra) if extra else "Nothing.") + """

## Every case

""" + "\n".join(full) + "\n\n## Figures\n\n" + "\n".join(f"![{f}](figures/{f})" for f in figs) + "\n"
    (DOCS / "paper-reproduction.md").write_text(text)
    print(f"wrote {DOCS / 'paper-reproduction.md'}: {n_ok}/{len(rows)} reproduced")


def what_changed(c, previous: Path) -> str:
    """A section comparing this matrix with an earlier sweep's summary (``--previous``)."""
    rows = {r["case"]: r for r in pq.read_table(previous).to_pylist()}
    out = ["", "## What changed since the previous report", "",
           "Since the previous version of this page: the dynamic VSG's α_min default is 0.005 (was 0: the paper's",
           "Table II has finite inertia and damping), the nadir is that of a 100 ms moving mean after the event (was",
           "the instantaneous minimum over the run), RoCoF is over 500 ms (was 100 ms), a split grid is reported per",
           "island (the worst island's figure, was one COI across islands), and a sustained oscillation is judged by",
           "its damping ratio (was: a swing over the last 2 s).", "",
           "| case | verdict before → now | nadir before → now (Hz) | final before → now (Hz) |", "|---|---|---|---|"]
    for m in ALL:
        for e in EVENTS:
            k = c(m, e)
            old = rows.get(f"matrix-{m}-{e}")
            if old is None:
                continue
            was = {"survived": "survives"}.get(old.get("verdict") or "", "survives" if old["survived"] else "lost")
            dn = abs(old["system_freq_nadir_hz"] - k.sysm("freq_nadir_hz"))
            df = abs(old["system_freq_final_hz"] - k.sysm("freq_final_hz"))
            if was == k.outcome and dn < 0.005 and df < 0.005:
                continue
            out.append(f"| {ALL[m]}, {e} | {was} → {k.outcome} | {fmt(old['system_freq_nadir_hz'], 3)} → "
                       f"{fmt(k.sysm('freq_nadir_hz'), 3)} | {fmt(old['system_freq_final_hz'], 3)} → {fmt(k.sysm('freq_final_hz'), 3)} |")
    out += ["", "Cases not listed changed by less than 0.005 Hz, with the same verdict.", ""]
    return "\n".join(out)


if __name__ == "__main__":
    import argparse

    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("root", nargs="?", type=Path, default=ROOT / "results" / "matrix")
    ap.add_argument("--previous", type=Path, help="an earlier sweep's summary.parquet, to say what changed")
    a = ap.parse_args()
    main(a.root, a.previous)
