"""The commit a generated page is made from, for its header line (the validation page,
the paper report): ``git rev-parse HEAD``, with ``+dirty`` when the work tree differs
from it in anything but the page's own outputs (a tracked file changed, or an
untracked one not ignored)."""

from __future__ import annotations

import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def commit(outputs: tuple[str, ...] | list[str]) -> str:
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True,
                              check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--", ".", *(f":(exclude){o}" for o in outputs)],
                               cwd=ROOT, capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown (not a git checkout)"
    return head + ("+dirty" if dirty else "")
