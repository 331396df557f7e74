"""Ring buffers of stored steps, looked up at a time in the past.

A Bergeron line (network/bergeron.py) and a substep interface link
(network/interface.py) keep their ends' values of the last steps in a ring, each slot
with its time, and read them one travel time back: the newest slot at or before that
time, found by a cursor that only moves forward (amortised one look per step), and
linear interpolation to the next slot; each solved step takes the oldest slot.
"""

from __future__ import annotations

from zigrid_cli._numba import jit_inline


@jit_inline
def ring_at(target, bt, hd, c):
    """``(c, nx, w)``: the slot ``c`` at or before ``target`` (the cursor, moved forward
    from where it was), the slot after it and the weight of that one in the linear
    interpolation between them; at the newest slot ``hd``, ``nx = c`` and ``w = 0`` (its
    values at or after it). ``bt``: the slots' times."""
    ns = bt.size
    while c != hd:
        nx = c + 1
        if nx == ns:
            nx = 0
        if bt[nx] <= target:
            c = nx
        else:
            break
    if c == hd:
        return c, c, 0.0
    nx = c + 1
    if nx == ns:
        nx = 0
    return c, nx, (target - bt[c]) / (bt[nx] - bt[c])


@jit_inline
def ring_push(t_b, bt, head):
    """The next slot of a ring (the oldest, overwritten), made the newest at time ``t_b``:
    ``head[0]`` its index, which is returned."""
    hd = head[0] + 1
    if hd == bt.size:
        hd = 0
    head[0] = hd
    bt[hd] = t_b
    return hd
