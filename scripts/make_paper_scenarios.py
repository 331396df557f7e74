"""Write the single-scenario files of the study matrix (scenarios/paper/) from the
all-SG files and the mixes of matrix.yaml: one file per mix and event, so that
`zigrid run scenarios/paper/<mix>-<event>.yaml` runs any cell of the matrix alone.
The ``-switching`` mixes run the same inverters with the switching converter
(5 kHz carrier, control sampled at half the carrier period) at a 5 us step, the
largest whose fundamental and ripple errors stay below 0.5 %
(tests/inverters/converter/test_edges.py). The ``-substep`` mixes run the same
switching units the paper's way: in a 2 us substep, the grid at 50 us
(docs/substep.md).

The ``1gfl2sg`` and ``2gfl1sg`` mixes (not the paper's) put grid-following units
(``control: grid_following``) where the paper's mixes have grid-forming ones; a
third would leave nothing to follow, so there is no ``3gfl``.

    python scripts/make_paper_scenarios.py      # rewrites scenarios/paper/{1ibr2sg,2ibr1sg,3ibr,1gfl2sg,2gfl1sg}*-*.yaml
"""

from __future__ import annotations

from pathlib import Path

import yaml

PAPER = Path(__file__).resolve().parents[1] / "scenarios" / "paper"
EVENTS = ("loadstep", "fault15ms", "fault300ms", "trip-g1", "islanding")
MIXES = {
    "1ibr2sg": ("G1",),
    "2ibr1sg": ("G1", "G2"),
    "3ibr": ("G1", "G2", "G3"),
}
HEADER = """# Paper, sec. IV: {mix_text}; event as in sg3-{event}.yaml.
# Written by scripts/make_paper_scenarios.py (edit that script, not this file).
# Inverters: the paper's dynamic VSG (docs/models.md defaults), {converter},
# inner control 'direct' (the paper's: V_set and theta_set to the modulator).
"""
SWITCHING = {"inverter_model": "switching", "dt": 5.0e-6}
#: the paper's way (its RTDS runs): the switching units in a 2 us substep of a 50 us step
SUBSTEP = {"inverter_model": "switching", "dt": 50.0e-6}
#: grid-following variants of the paper's inverter mixes (averaged converter only)
GFL_MIXES = {"1gfl2sg": ("G1",), "2gfl1sg": ("G1", "G2")}
GFL_HEADER = """# Not the paper's: {mix_text}; event as in sg3-{event}.yaml.
# Written by scripts/make_paper_scenarios.py (edit that script, not this file).
# Grid-following inverters (docs/models.md, "Grid-following inverter"; defaults),
# averaged converter, inner control 'current' (the one grid_following runs with).
"""


def main() -> None:
    for event in EVENTS:
        src = PAPER / f"sg3-{event}.yaml"
        base = yaml.safe_load(src.read_text())
        for mix, ibrs in MIXES.items():
            sc = dict(base)
            sc["name"] = f"{mix}-{event}"
            sc["units"] = {
                g: ({"kind": "ibr", "control": "dynamic_vsg", "params": {"inner": "direct"}} if g in ibrs else {"kind": "sg"})
                for g in ("G1", "G2", "G3")
            }
            text = "IBR at " + ", ".join(ibrs) + (", SG at the others" if len(ibrs) < 3 else ", no SG")
            out = PAPER / f"{mix}-{event}.yaml"
            out.write_text(HEADER.format(mix_text=text, event=event, converter="averaged converter")
                           + yaml.safe_dump(sc, sort_keys=False, default_flow_style=None))
            sw = dict(sc, name=f"{mix}-switching-{event}", simulation={**sc["simulation"], **SWITCHING})
            out = PAPER / f"{mix}-switching-{event}.yaml"
            out.write_text(HEADER.format(mix_text=text, event=event,
                                         converter="switching converter (5 kHz carrier, control sampled at half its period)")
                           + yaml.safe_dump(sw, sort_keys=False, default_flow_style=None))
            sub = dict(sc, name=f"{mix}-substep-{event}",
                       simulation={**sc["simulation"], **SUBSTEP, "substep": {"dt": 2.0e-6, "units": list(ibrs)}})
            out = PAPER / f"{mix}-substep-{event}.yaml"
            out.write_text(HEADER.format(mix_text=text, event=event,
                                         converter="switching converter (5 kHz carrier, control sampled at half its period)"
                                                   " in a 2 us substep, the grid at 50 us (the paper's way; docs/substep.md)")
                           + yaml.safe_dump(sub, sort_keys=False, default_flow_style=None))
        for mix, gfls in GFL_MIXES.items():
            sc = dict(base)
            sc["name"] = f"{mix}-{event}"
            sc["units"] = {g: ({"kind": "ibr", "control": "grid_following"} if g in gfls else {"kind": "sg"})
                           for g in ("G1", "G2", "G3")}
            text = "grid-following IBR at " + ", ".join(gfls) + ", SG at the others"
            (PAPER / f"{mix}-{event}.yaml").write_text(GFL_HEADER.format(mix_text=text, event=event)
                                                       + yaml.safe_dump(sc, sort_keys=False, default_flow_style=None))


if __name__ == "__main__":
    main()
