"""Numerical methods the model families share (compiled): the units' integrator."""
