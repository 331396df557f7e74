# A regression gate for your own scenarios, GitHub Actions style: copy this file
# to .github/workflows/ in your repository, point SWEEP and BASELINE at your
# files. The job installs zigrid, runs the sweep and compares it with the
# committed baseline: it fails when a nadir, zenith, RoCoF or final frequency
# moves beyond its tolerance either way, or a case no longer survives.
# After an intended change: `zigrid compare results/gate BASELINE --update`, commit.
# zigrid's own CI (.ci/run -> make ci-compare) runs the same two commands.
name: zigrid-gate
on: [push, pull_request]
env:
  SWEEP: scenarios/ci/sweep.yaml
  BASELINE: scenarios/ci/baseline.parquet
  ZIGRID: zigrid      # what pip installs: a wheel's path, a git URL, a released version
jobs:
  gate:
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with: {python-version: "3.11"}
      - uses: actions/cache@v4  # compiled kernels: a minute saved per run
        with: {path: ~/.cache/zigrid, key: zigrid-numba-${{ runner.os }}}
      - run: pip install "$ZIGRID"
      - run: zigrid sweep "$SWEEP" --out results/gate --force --quiet
      - run: zigrid compare results/gate "$BASELINE"
