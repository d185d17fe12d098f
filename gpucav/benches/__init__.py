"""Benchmarks that compose several modules (the nuclei on a fluid grid): they build a Case, so they stand above
the modules and config.py, beside simulation.py.  Single-module benchmarks stay in ``gpucav/<module>/bench.py``."""
