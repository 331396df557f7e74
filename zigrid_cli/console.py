"""The ``zigrid`` console script, before anything heavy is imported.

A ``zigrid run`` that draws figures spends its last second or so in the plot worker
(report/plot_worker.py): importing matplotlib, laying out and drawing the figures.
The sooner that process starts, the sooner it is done; so this module, which
imports nothing but the standard library, forks it first, while the parent has yet
to import numpy, typer, numba and pydantic (0.4-0.5 s of a cached short run), and
then hands over to :func:`zigrid_cli.cli.entry`. Every other command goes straight
there.
"""

from __future__ import annotations

import os
import sys


def _draws_figures(argv: list[str]) -> bool:
    """Whether this command line is a ``zigrid run`` that will draw figures on a
    machine with a core to spare (a wrong guess costs a killed child, nothing more)."""
    return (argv[:1] == ["run"] and not {"--no-plots", "--help", "-h"} & set(argv[1:])
            and (os.cpu_count() or 1) > 1 and hasattr(os, "fork"))


def entry() -> None:
    if not _draws_figures(sys.argv[1:]):
        from zigrid_cli import cli

        cli.entry()
        return
    from zigrid_cli.report import plot_worker

    plot_worker.start_early(sys.argv[2:])
    try:
        from zigrid_cli import cli
    except BaseException:  # Ctrl-C during the imports: the worker is not left behind
        plot_worker.discard_early()
        raise
    cli.entry()  # which ends the worker if no run takes it
