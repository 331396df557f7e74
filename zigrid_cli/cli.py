"""The ``zigrid`` command (thin: parse, call the library, render errors in one place)."""

from __future__ import annotations

import sys
import time

import numpy as np
import typer

from zigrid_cli.errors import SimulationError, ZigridError

app = typer.Typer(add_completion=False, no_args_is_help=True, help="zigrid: EMT studies of low- and zero-inertia grids.")


@app.command("steady-state")
def steady_state(
    grid: str = typer.Argument("ieee9", help="built-in grid name or path to a grid YAML"),
    t_end: float = typer.Option(1.0, "--t-end", min=0.0, help="simulated time, s"),
    dt: float = typer.Option(50e-6, "--dt", min=1e-9, help="network step, s"),
) -> None:
    """Power flow, then an EMT run with no event from it: shows the network starts flat.

    Example: zigrid steady-state ieee9 --t-end 1 --dt 50e-6
    """
    from zigrid_cli.grid import load_grid
    from zigrid_cli.grid.units import load_unit_params
    from zigrid_cli.powerflow import solve_power_flow
    from zigrid_cli.solver import Simulation
    from zigrid_cli.solver.grid_network import build_grid_network
    from zigrid_cli.solver.measure import positive_sequence

    g = load_grid(grid)
    pf = solve_power_flow(g)
    sources = {k: v.source for k, v in load_unit_params(g).items()}
    net = build_grid_network(g, pf, sources)
    every = max(1, int(round(1e-3 / dt)))
    sim = Simulation(net, dt, t_max=t_end, record_every=every)
    t0 = time.perf_counter()
    sim.advance_to(t_end)
    wall = time.perf_counter() - t0
    if sim.status == "diverged":
        raise SimulationError(f"the run diverged at t = {sim.time:.6f} s (a node voltage beyond {sim.vmax:g} pu)")
    t = sim.t()
    typer.echo(f"grid {g.name}: power flow in {pf.iterations} iterations (mismatch {pf.max_mismatch:.1e} pu)")
    typer.echo(f"EMT: {net.n_nodes} nodes, {net.n_branches} branches, dt {dt * 1e6:g} us, {t_end:g} s in {wall:.3f} s wall")
    typer.echo(f"{'bus':>4} {'PF |V| pu':>10} {'PF ang deg':>11} {'EMT |V| pu':>11} {'EMT ang deg':>12} {'drift pu/s':>11}")
    for k, b in enumerate(g.buses):
        ph = positive_sequence(sim.bus_v(b.id), t, sim.omega)
        slope = np.polyfit(t, np.abs(ph), 1)[0] if t.size > 1 else 0.0
        typer.echo(
            f"{b.id:>4} {pf.vm()[k]:>10.5f} {pf.va_deg()[k]:>11.4f} {abs(ph[-1]):>11.5f} "
            f"{np.degrees(np.angle(ph[-1])):>12.4f} {slope:>11.1e}"
        )
    for u in g.units:
        s = pf.unit_s[u.name] * g.s_base_mva
        typer.echo(f"{u.name}: P {s.real:8.2f} MW  Q {s.imag:8.2f} Mvar")


@app.command("powerflow")
def powerflow(grid: str = typer.Argument("ieee9", help="built-in grid name or path to a grid YAML")) -> None:
    """Solve and print the power flow of a grid.

    Example: zigrid powerflow ieee9
    """
    from zigrid_cli.grid import load_grid
    from zigrid_cli.powerflow import solve_power_flow

    g = load_grid(grid)
    pf = solve_power_flow(g)
    for k, b in enumerate(g.buses):
        typer.echo(f"bus {b.id:>3}: |V| {pf.vm()[k]:.6f} pu  angle {pf.va_deg()[k]:9.4f} deg")
    for u in g.units:
        s = pf.unit_s[u.name] * g.s_base_mva
        typer.echo(f"{u.name}: P {s.real:8.3f} MW  Q {s.imag:8.3f} Mvar")


def main() -> None:
    try:
        app(standalone_mode=False)
    except ZigridError as exc:
        typer.echo(f"zigrid: {exc}", err=True)
        sys.exit(exc.exit_code)
    except typer.Abort:
        sys.exit(130)
    except Exception as exc:  # click usage errors carry their own exit code
        code = getattr(exc, "exit_code", None)
        if code is None:
            raise
        if hasattr(exc, "show"):
            exc.show()
        sys.exit(code)


if __name__ == "__main__":
    main()
