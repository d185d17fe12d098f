"""gpucav: cavitation bubble dynamics and surface cleaning on GPUs (and CPUs)."""
import os

# Taichi prints a version banner on import; gpucav's `info` command reports the version instead, and
# the banner would land in the middle of `gpucav show` / `list` output.  A user's own setting wins.
os.environ.setdefault("ENABLE_TAICHI_HEADER_PRINT", "False")

__version__ = "0.1.0"  # the one source of the version: pyproject.toml reads it (tool.setuptools.dynamic)
