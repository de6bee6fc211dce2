"""wsmoe from Python: the wake-sleep mixture of experts engine, and a client for `wsmoe serve`.

- ``wsmoe.WakeSleepMoE`` learns in this process: one day at a time (``learn_day``), or a whole data set
  split into days as ``wsmoe run`` does (``fit``). It needs the compiled engine, ``wsmoe._engine``, which
  the project's CMake build puts beside this file (docs/python.md).
- ``wsmoe.Client`` drives a running ``wsmoe serve`` over its REST API (docs/api.md) with the standard
  library only, so it also works where the engine is not built.
"""
from .client import ApiError, Client, Event, NetworkError, Run, RunFailed, Sweep

# The engine's names, imported on first use.
_ENGINE_NAMES = ("WakeSleepMoE", "ConfigError", "NumericalFault", "Score", "DATA_KEYS", "Dataset", "dataset",
                 "dataset_names")

__all__ = ["ApiError", "Client", "Event", "NetworkError", "Run", "RunFailed", "Sweep", *_ENGINE_NAMES]


def __getattr__(name):
    # The engine is imported on first use, so that the client works without it.
    if name in _ENGINE_NAMES:
        from . import estimator

        return getattr(estimator, name)
    raise AttributeError(f"module 'wsmoe' has no attribute {name!r}")
