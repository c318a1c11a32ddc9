"""Batch runs and parameter sweeps (``chipsim sweep``): see ``chipsim.batch.sweep``.

Imports are lazy, so that ``python -m chipsim.batch.runner`` (one run, in its own process) does
not load the sweep driver and Dask.
"""

_EXPORTS = {
    "PlannedRun": "chipsim.batch.sweep", "SweepOutcome": "chipsim.batch.sweep",
    "plan_runs": "chipsim.batch.sweep", "run_sweep": "chipsim.batch.sweep",
    "SweepSpec": "chipsim.batch.sweep_file", "load_sweep": "chipsim.batch.sweep_file",
    "parse_sweep": "chipsim.batch.sweep_file",
}
__all__ = sorted(_EXPORTS)


def __getattr__(name):
    if name in _EXPORTS:
        import importlib
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(name)
