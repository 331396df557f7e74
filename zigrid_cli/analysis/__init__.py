"""Analyses beside the EMT core: small-signal models written independently of
the time-domain kernels (phasor network, numpy), for tuning and for tests."""
