"""zigrid_cli/registry.py, and the machine and event registries built on it: the
names, schema and DYR tables derive from the registered modules; the compiled
dispatch calls each module's function for its code (compiled and in plain Python)."""

from __future__ import annotations

import subprocess
import sys
from typing import get_args

import pytest

from zigrid_cli.events import EVENTS
from zigrid_cli.machines import EXCITERS, GOVERNORS, MACHINES, STABILIZERS
from zigrid_cli.machines import layout as L
from zigrid_cli.machines.unit import SgParams
from zigrid_cli.registry import Columns


def test_columns_share_a_name_within_an_axis_only():
    c = Columns("P")
    a = c.take("exciter", "KA", "TA")
    b = c.take("exciter", "TA", "KE")
    assert (a.KA, a.TA, b.TA, b.KE) == (0, 1, 1, 2) and c.size == 3
    with pytest.raises(ValueError, match="taken by exciter and governor"):
        c.take("governor", "KA")


def test_every_state_and_parameter_column_is_distinct_and_counted():
    assert L.N_PAR == len(set(L.PAR.index.values())) == max(L.PAR.index.values()) + 1
    assert L.N_STATE == len(L.STATE.names())
    for reg in (MACHINES, EXCITERS, GOVERNORS, STABILIZERS):
        for mod in reg.modules:
            for col in getattr(mod, "S", ()):
                assert 0 <= col < L.N_STATE
            for col in getattr(mod, "K", ()):
                assert 0 <= col < L.N_PAR


def _union_names(annotation) -> set[str]:
    args = get_args(annotation)
    classes = get_args(args[0]) if args and get_args(args[0]) else (args or (annotation,))
    return {get_args(c.model_fields["model"].annotation)[0] for c in classes if hasattr(c, "model_fields")}


def test_the_schema_takes_the_registered_models():
    ann = {k: SgParams.model_fields[k].annotation for k in ("machine", "exciter")}
    assert _union_names(ann["machine"]) == set(MACHINES.names)
    exc = get_args(ann["exciter"])[0]  # Optional[...]: the union first
    assert _union_names(exc) == set(EXCITERS.names)
    assert {"ieeet1", "exdc2", "ieeex1", "sexs", "exst1", "esst3a", "esst1a", "esdc1a", "esdc2a", "ieeet2",
            "scrx"} == set(EXCITERS.names)
    assert GOVERNORS.names == ("tgov1", "ieeeg1", "hygov", "gast", "ieesgo")
    assert STABILIZERS.names == ("ieeest", "st2cut", "stab2a")
    assert set(EVENTS.names) == {"fault", "load_step", "motor_start", "unit_trip", "line_open", "line_close", "set_point"}
    # one code a module: EXDC2 and IEEEX1 share theirs (one block diagram)
    assert EXCITERS.code("exdc2") == EXCITERS.code("ieeex1") != EXCITERS.code("sexs")


def test_the_dyr_tables_come_from_the_modules():
    from zigrid_cli.grid.psse import _tables

    native, subst, n_values = _tables()
    for reg in (MACHINES, EXCITERS, GOVERNORS, STABILIZERS):
        for mod in reg.modules:
            for rec, n in getattr(mod, "DYR", {}).items():
                assert native[rec] == (reg.axis, mod) and n_values[rec] == n
    assert subst["ESST3A"] == ("exciter", ("ieeet1", "none"))  # ieeet1 stands in for it
    assert native["IEEEG1"][0] == "governor" and subst["IEEEG1"] == ("governor", ("tgov1", "none"))  # native; tgov1 on request
    assert "GENROU" not in subst  # a machine is never replaced
    assert native["ESST1A"][0] == "exciter" and n_values["ESST1A"] == 20


SCRIPT = r"""
import numpy as np
from zigrid_cli._numba import jit, jit_inline
from zigrid_cli.registry import Registry
import types

def module(k):
    @jit_inline
    def derivs(x, out):
        out[0] = k * x
        return k
    m = types.ModuleType(f"m{k}")
    m.PARAMS, m.derivs = (), derivs
    return m

@jit_inline
def none(x, out):
    out[0] = -1.0
    return 0.0

bare = types.ModuleType("bare")
bare.PARAMS = ()
reg = Registry("demo", [module(2.0), module(3.0), bare])
call = reg.dispatch("derivs", none)

@jit
def run(codes, x, out):
    s = 0.0
    for i in range(codes.size):
        s += call(codes[i], x, out[i:])
    return s

out = np.zeros(4)
print(run(np.array([1.0, 2.0, 3.0, 0.0]), 1.5, out), out.tolist())
"""


@pytest.mark.parametrize("no_jit", ["0", "1"])
def test_dispatch_calls_each_code_s_function(no_jit, tmp_path):
    """Codes 1 and 2: the modules' functions; 3 (a module without one) and 0: the default."""
    env = {**__import__("os").environ, "ZIGRID_NO_JIT": no_jit, "ZIGRID_CACHE_DIR": str(tmp_path)}
    script = tmp_path / "demo.py"  # numba caches functions of a file only
    script.write_text(SCRIPT)
    r = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split(None, 1) == ["5.0", "[3.0, 4.5, -1.0, -1.0]\n"]
