"""Shared fixtures: the IEEE 9-bus grid, its power flow and the stand-in sources; and
the ``slow`` marker of the test tiers.

Tiers: ``make test`` runs everything (CI); ``make test-fast`` (``-m "not slow"``) leaves
out the tests listed in ``SLOW`` below, for the edit-run loop (under a minute on 2
cores with a warm kernel cache). The list is kept here, in one place, rather than as
decorators spread over the files: which tests are slow is a measurement of the whole
suite, redone with ``pytest -n 2 --dist loadfile --durations=0`` when it changes.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import pytest

from zigrid_cli.grid import load_grid
from zigrid_cli.grid.units import load_unit_params
from zigrid_cli.powerflow import solve_power_flow

#: The tests ``make test-fast`` leaves out: a file (every test in it: the cost is a
#: module fixture, or every test is a long run), ``file::test`` (every parametrisation)
#: or a full node id. Slow: 2.5 s or more with a warm kernel cache, or a module fixture
#: that compiles kernels no other test needs (psse_dynamics). The seconds, warm / cold
#: (an empty kernel cache): ``pytest -q -n 2 --dist loadfile --durations=0`` on 2 cores,
#: setup + call + teardown summed over the entry's tests; the whole suite took 4:57 warm,
#: 6:16 cold, on a machine shared with other jobs (load about 3); what this list leaves,
#: 38-43 s warm, 84 s cold on quiet cores (Makefile, test-fast). An entry that no
#: longer names a test is reported as a warning.
SLOW = {
    # the paper's switching matrix twice: single rate at 5 us, in a 2 us substep
    "tests/solver/test_substep_matrix.py": "40 s (15 cells, each twice; warm)",
    # 2 us single-rate runs against the substep
    "tests/solver/test_substep.py": "35 s (10 tests; warm)",
    # sweeps through process pools: interrupt, resume, figures per case, compare
    "tests/test_sweep_compare.py": "164 / 148 s",
    # a real Dask scheduler and workers
    "tests/distributed/test_dask_sweep.py": "80 / 86 s",
    # five cases run compiled and as plain Python
    "tests/solver/test_nojit_parity.py": "41 / 71 s",
    # COMTRADE export: some twenty `zigrid export` processes
    "tests/report/test_comtrade.py": "24 / 22 s",
    # 46 terminal faults, every limit mode with both inner controls
    "tests/inverters/test_current_limit.py": "21 / 52 s",
    # the EEAC critical-time runs of the module fixture
    "tests/solver/test_sg_faults.py": "11 / 7 s",
    # builds and installs the wheel
    "tests/test_wheel.py": "6 / 9 s",
    # npcc (48 machines) against ANDES
    "tests/grid/test_npcc_dynamics.py": "5 / 9 s",
    # kundur and ieee14 against ANDES: the module fixture compiles the PSS/E exciters' kernels
    "tests/grid/test_psse_dynamics.py": "2 / 28 s",
    "tests/grid/test_psse_builtin.py::test_flat_start": "17 / 14 s (ieee39, ieee14, kundur)",
    "tests/grid/test_psse_builtin.py::test_steady_state_of_a_users_case_reads_its_dyr": "3 / 7 s",
    "tests/components/test_line_bergeron.py::test_a_scenario_chooses_bergeron_per_line_and_stays_one_island": "6 / 4 s",
    "tests/test_run_command.py::test_figures_after_the_run_and_later": "9 / 8 s",
    "tests/report/test_plots.py::test_same_data_same_bytes": "11 / 9 s",
    # every built-in grid: a flat start and a unit trip (six runs), and validated as shipped
    "tests/grid/test_builtin_grids.py": "16 s warm (load about 3)",
    "tests/test_validate.py::test_every_built_in_grid_is_listed_and_validates_as_shipped": "13 s warm",
    "tests/test_validate.py::test_a_rate_the_step_override_does_not_divide_warns_and_the_resolved_file_reruns": "4 s",
    # draws a run's figures in a fresh process
    "tests/report/test_plots_report.py::test_same_notes_same_bytes": "5 s",
    # measured 2026-12-25 (warm, load below 1): the fast tier had grown to 67 s
    "tests/report/test_overlay.py": "13 s (a small sweep and its overlays)",
    "tests/solver/test_invariants.py::test_compiled_kernel_matches_plain_python": "3.5 s",
    "tests/solver/test_invariants.py::test_same_input_same_output_bit_for_bit": "3.0 s",
    "tests/grid/test_tayyebi2020.py::test_all_machine_flat_start": "3.3 s",
    "tests/grid/test_tayyebi2020.py::test_the_frequency_band_of_the_verdict_is_relative_to_50_hz": "2.9 s",
    "tests/report/test_plots.py::test_the_files_are_the_canvas_pixels": "5 / 4 s",
    "tests/report/test_overlay.py::test_plot_of_a_sweep_draws_every_case": "12 / 11 s",
    "tests/schema/test_resolved_rerun.py::test_resolved_file_reruns_bit_for_bit": "9 / 16 s",
    "tests/io/test_store.py::test_a_sweep_into_a_file_url_writes_what_a_folder_sweep_writes": "11 / 11 s",
    # issue 31: scans stepped from Python (injection, the Nyquist sweeps), the CLI's modes and scans
    "tests/analysis/test_scan.py::test_linear_model_against_injection": "43 s warm",
    "tests/analysis/test_scan.py::test_nyquist_predicts_the_time_domain": "50 s warm (two cases)",
    "tests/test_small_signal.py::test_switching_model_is_not_linearised_but_scanned_by_injection": "19 s warm",
    "tests/test_small_signal.py::test_modes_command_writes_its_files": "15 s warm",
    "tests/test_small_signal.py::test_scan_command_writes_its_files": "11 s warm",
}


def _is_slow(nodeid: str) -> str | None:
    """The ``SLOW`` entry that covers a node id, if any."""
    path = nodeid.split("::", 1)[0]
    for key in (nodeid, nodeid.split("[", 1)[0], path):
        if key in SLOW:
            return key
    return None


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    used: set[str] = set()
    files: set[str] = set()
    for item in items:
        files.add(item.nodeid.split("::", 1)[0])
        key = _is_slow(item.nodeid)
        if key is not None:
            item.add_marker(pytest.mark.slow)
            used.add(key)
    # an entry of a file that was collected (or no longer exists) but that names no
    # test any more: a renamed or removed test, the list to be brought up to date
    root = Path(str(config.rootpath))
    stale = [k for k in SLOW if k not in used
             and (k.split("::", 1)[0] in files or not (root / k.split("::", 1)[0]).exists())]
    if stale:
        warnings.warn(pytest.PytestWarning("tests/conftest.py SLOW names no test: " + ", ".join(sorted(stale))))


@pytest.fixture(scope="session")
def ieee9():
    return load_grid("ieee9")


@pytest.fixture(scope="session")
def ieee9_pf(ieee9):
    return solve_power_flow(ieee9)


@pytest.fixture(scope="session")
def ieee9_sources():
    return {k: v.source for k, v in load_unit_params("ieee9").items()}


@pytest.fixture(scope="session")
def ieee9_params(ieee9):
    return load_unit_params(ieee9)
