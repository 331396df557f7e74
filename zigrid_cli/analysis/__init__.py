"""Analyses beside the EMT core: small-signal models written independently of
the time-domain kernels (phasor network, numpy) for tuning and for tests; the
ringdown fit of a recorded signal; and the linear model of the compiled EMT step
map itself, its Floquet modes (floquet.py, modes.py; docs/small-signal.md)."""
