"""The paper's matrix run the paper's way: its switching units in a 2 µs substep of a
50 µs grid step (scenarios/paper/<mix>-substep-<event>.yaml) against the single-rate
switching matrix at 5 µs (<mix>-switching-<event>.yaml): the same verdicts, system
frequency nadirs within 0.01 Hz."""

from __future__ import annotations

import pytest

from zigrid_cli.api import compute_run
from zigrid_cli.configs import scenario_path
from zigrid_cli.schema.load import load_scenario

MIXES = ("1ibr2sg", "2ibr1sg", "3ibr")
EVENTS = ("loadstep", "fault15ms", "fault300ms", "trip-g1", "islanding")


def _metrics(name: str) -> dict:
    """The run's metrics (metrics.json before its cleaning)."""
    return compute_run(load_scenario(scenario_path(f"paper/{name}"))).metrics


@pytest.mark.parametrize("mix", MIXES)
@pytest.mark.parametrize("event", EVENTS)
def test_substep_matrix_cell_as_single_rate(mix, event):
    a = _metrics(f"{mix}-switching-{event}")
    b = _metrics(f"{mix}-substep-{event}")
    assert b["verdict"] == a["verdict"]
    assert b["survived"] == a["survived"]
    na, nb = a["system"]["freq_nadir_hz"], b["system"]["freq_nadir_hz"]
    assert abs(na - nb) < 0.01, (na, nb)
