"""``wsmoe.WakeSleepMoE``: a wake-sleep mixture of experts that learns in this process (docs/python.md).

It is one trial of ``wsmoe run`` held open: the same config (keyword arguments or a dict, validated by the
same schema), the same start (the first day's statistics under ``standardize`` and its "auto" values),
the same learner. ``fit(X, Y, days=…)`` deals the points into days as ``wsmoe run`` does and learns them
one after another, so its predictions are those of a run with ``trials: 1`` and the same seed.
``learn_day(X, Y)`` learns one day and sleeps its night, seeing no day before it comes: the data's
statistics and the "auto" values come from the first day, as in a run.

Arrays: X is (samples × inputs); Y is (samples × outputs), or (samples,) for one output. Any numeric
dtype is accepted; a Fortran-ordered float64 array is read in place, any other is converted once.
"""
from __future__ import annotations

import copy
import json
import os
from typing import Any, NamedTuple, Optional

import numpy as np

from . import _engine

__all__ = ["WakeSleepMoE", "ConfigError", "NumericalFault", "Score", "DATA_KEYS", "Dataset", "dataset", "dataset_names"]

#: A bad config key, model file or argument: a ValueError whose ``field`` names it.
ConfigError = _engine.FieldError
#: The model or its figures stopped being finite; the model from before the failed step is kept.
NumericalFault = _engine.NumericalFault

#: The config keys that describe data or a run of trials rather than learning, and what to use instead.
DATA_KEYS = {
    "dataset": "pass the data to fit(X, Y) or learn_day(X, Y)",
    "trials": "one estimator is one trial: make one per seed (seed=…)",
    "split": "pass split=… to fit(X, Y, days=…, split=…)",
    "init_model": "continue from a saved model with WakeSleepMoE.load(path, …)",
}


class Score(NamedTuple):
    """What ``score`` reports, in the data's units."""

    log_likelihood: float  #: Σ_n log p(y_n | x_n), the test log likelihood of docs/design.md §6
    rmse: float  #: the root of the squared error averaged over points and outputs


def _json_value(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"{type(value).__name__} is not a config value")


def _engine_config(params: dict) -> str:
    for key in params:
        if key in DATA_KEYS:
            raise _argument_error(key, f"not a key of WakeSleepMoE: {DATA_KEYS[key]}")
    try:
        return json.dumps(params, default=_json_value, allow_nan=True)
    except TypeError as error:
        raise _argument_error("config", str(error)) from None


def _matrix(value: Any, name: str, *, columns: Optional[int] = None, one_column: bool = False) -> np.ndarray:
    """`value` as a 2-D Fortran-ordered float64 array (a copy only when it is not one already)."""
    try:
        array = np.asarray(value)
    except (TypeError, ValueError) as error:
        raise _argument_error(name, f"not an array of numbers ({error})") from None
    if array.dtype.kind not in "iuf":
        raise _argument_error(name, f"an array of numbers is needed, not of dtype {array.dtype}")
    if array.ndim == 1 and one_column:
        array = array.reshape(-1, 1)
    if array.ndim != 2:
        shape = "(samples, inputs)" if not one_column else "(samples,) or (samples, outputs)"
        hint = "; one input column is X.reshape(-1, 1)" if array.ndim == 1 else ""
        raise _argument_error(name, f"expected shape {shape}, got {array.shape}{hint}")
    if array.shape[0] == 0 or array.shape[1] == 0:
        raise _argument_error(name, f"it has no {'rows' if array.shape[0] == 0 else 'columns'} (shape {array.shape})")
    if columns is not None and array.shape[1] != columns:
        raise _argument_error(name, f"{array.shape[1]} column(s), the model has {columns}")
    array = np.asarray(array, dtype=np.float64, order="F")
    finite = np.isfinite(array)
    if not finite.all():
        row = int(np.argwhere(~finite)[0][0])
        raise _argument_error(f"{name}[{row}]", "not finite (NaN or ±inf)")
    return array


def _argument_error(field: str, message: str) -> ValueError:
    error = ConfigError(f"{field}: {message}")
    error.field = field
    return error


class WakeSleepMoE:
    """A wake-sleep mixture of experts (Rother 2017), learning one day at a time.

    ``WakeSleepMoE(config=None, **params)``: ``config`` a dict in the form of ``wsmoe run``'s config
    (docs/config.md), ``params`` top-level keys that override it (``profile="default"``,
    ``online={"splitting_threshold": 0.2}``, ``method="online"``, ``seed=3``, ``days=5``). A bad key or
    value raises ``ConfigError`` (a ValueError) with ``field`` naming it, as ``wsmoe run`` names it. The
    keys ``dataset``, ``trials``, ``split`` and ``init_model`` describe data or runs and are refused
    (``DATA_KEYS`` says what to use instead). ``days`` is the number of days ``fit`` deals the data into
    when it is given none, and the run's length that ``online.window: "auto"`` assumes (N·days).
    """

    def __init__(self, config: Optional[dict] = None, **params: Any):
        if config is not None and not isinstance(config, dict):
            raise ConfigError(f"config: a dict of config keys is needed, not {type(config).__name__}")
        self._params = dict(config or {})
        self._params.update(params)
        self._engine = _engine.Learner(_engine_config(self._params))

    # ---- the scikit-learn conventions -------------------------------------------------------------

    def get_params(self, deep: bool = True) -> dict:
        """The config keys this estimator was given (top-level keys; nested objects as dicts)."""
        return copy.deepcopy(self._params) if deep else dict(self._params)

    def set_params(self, **params: Any) -> "WakeSleepMoE":
        """Sets config keys and starts over with no model. ``online__window=50`` sets a nested key
        (scikit-learn's convention), as ``online={"window": 50}`` would with the other online keys kept."""
        merged = copy.deepcopy(self._params)
        for key, value in params.items():
            *parents, leaf = key.split("__")
            node = merged
            for parent in parents:
                child = node.get(parent)
                node = node.setdefault(parent, {}) if child is None else child
                if not isinstance(node, dict):
                    raise _argument_error(parent, "not an object of keys, so it has no key " + leaf)
            node[leaf] = value
        engine = _engine.Learner(_engine_config(merged))
        self._params, self._engine = merged, engine
        return self

    # ---- learning -------------------------------------------------------------------------------------

    def learn_day(self, X: Any, Y: Any, validation: Optional[tuple] = None) -> "WakeSleepMoE":
        """Learns one day on (X, Y): online learning by day, then its night (prune, EM under the trust
        regions, validation), then every expert ages a day. ``validation=(X, Y)``: the points the night
        validates on, needed when the config's ``validation.data`` is ``test`` (and only then)."""
        self.wake(X, Y)
        return self.sleep(validation)

    def partial_fit(self, X: Any, Y: Any, validation: Optional[tuple] = None) -> "WakeSleepMoE":
        """``learn_day``: scikit-learn's name for learning from one more batch."""
        return self.learn_day(X, Y, validation)

    def wake(self, X: Any, Y: Any) -> "WakeSleepMoE":
        """Online learning on (X, Y) (nothing when ``online.enabled`` is false), which the coming night
        also sleeps on. Several calls before ``sleep`` make one day."""
        inputs, targets = self._pair(X, Y)
        self._engine.wake(inputs, targets)
        return self

    def sleep(self, validation: Optional[tuple] = None) -> "WakeSleepMoE":
        """Ends the day that ``wake`` began: its night (for methods that sleep) and the experts' ageing."""
        self._engine.sleep(*self._validation(validation))
        return self

    def fit(self, X: Any, Y: Any, days: Optional[int] = None, split: str = "contiguous", day: Any = None,
            validation: Optional[tuple] = None) -> "WakeSleepMoE":
        """Learns (X, Y) from the start (a fresh model, or the one ``load`` read) as ``wsmoe run`` learns
        one trial: dealt into ``days`` days (default: the config's) by ``split`` (``contiguous`` along
        ``split_column``, ``random``, or ``column``: one day per distinct value of ``day``, an array of one
        label per row), each learned and slept on in turn. Method ``em`` fits all points at once."""
        inputs, targets = self._pair(X, Y)
        labels: list = []
        if day is not None:
            labels = _matrix(day, "day", one_column=True)[:, 0].tolist()
            if len(labels) != inputs.shape[0]:
                raise _argument_error("day", f"{len(labels)} labels for {inputs.shape[0]} rows of X")
        elif split == "column":
            raise _argument_error("day", "split 'column' needs day=…, one day label per row")
        if days is not None and (isinstance(days, bool) or not isinstance(days, (int, np.integer))):
            raise _argument_error("days", f"an integer is needed, not {days!r}")
        self._engine.fit(inputs, targets, None if days is None else int(days), split, labels,
                         *self._validation(validation))
        return self

    # ---- using the model ------------------------------------------------------------------------------

    def predict(self, X: Any, return_gates: bool = False):
        """ŷ(x) for each row of X: (samples,) for one output, else (samples, outputs). With
        ``return_gates``, also the gating g_k(x) (2.6) of every row: (samples, experts), rows summing to 1."""
        inputs = _matrix(X, "X", columns=self._dims()[0])
        mean = self._engine.predict(inputs)
        if mean.shape[1] == 1:
            mean = mean[:, 0]
        return (mean, self._engine.gates(inputs)) if return_gates else mean

    def score(self, X: Any, Y: Any) -> Score:
        """The test log likelihood Σ log p(y|x) and the RMSE on (X, Y), in the data's units."""
        inputs, targets = self._pair(X, Y, self._dims())
        return Score(*self._engine.score(inputs, targets))

    @property
    def experts(self) -> dict:
        """Copies of every expert's parameters, in the units the model learns in (z-scores under
        ``standardize``: see ``standardizer``): ``alpha`` (K,), ``mean`` (K, D), ``covariance`` (K, D, D),
        ``beta`` (K, D+1, M: the inputs' rows, then the bias), ``variance`` σ² (K,), ``age`` in days (K,)."""
        self._dims()
        return self._engine.experts()

    @property
    def standardizer(self) -> Optional[dict]:
        """The z-score statistics the model learns in (``input_mean``, ``input_std``, ``output_mean``,
        ``output_std``), or None when it learns in the data's units."""
        return self._engine.standardizer()

    @property
    def is_fitted(self) -> bool:
        """Whether there is a model (learned, or read by ``load``)."""
        return self._engine.fitted

    @property
    def day(self) -> int:
        """The days the model has completed (0 before the first night)."""
        return self._engine.day

    @property
    def n_experts(self) -> int:
        """The number of experts K."""
        return self._engine.size

    @property
    def config(self) -> dict:
        """The resolved config: every key, with the profile's default where none was given."""
        return json.loads(self._engine.config_json())

    # ---- files ----------------------------------------------------------------------------------------

    def save(self, path: "os.PathLike | str") -> None:
        """Writes the model as ``model.json`` (docs/experiments.md), the file ``wsmoe run`` writes and
        ``wsmoe predict``, ``init_model`` and ``WakeSleepMoE.load`` read."""
        self._dims()
        text = self._engine.model_json()
        with open(path, "w", encoding="utf-8") as out:
            out.write(text)

    @classmethod
    def load(cls, path: "os.PathLike | str", config: Optional[dict] = None, **params: Any) -> "WakeSleepMoE":
        """An estimator that continues from the ``model.json`` at ``path``, as a run with ``init_model``
        does: its days, statistics and "auto" values carry on. ``config`` and ``params`` as for the
        constructor (the learning that follows). A file that does not fit the schema raises ConfigError
        naming the JSON path of the bad field."""
        with open(path, encoding="utf-8") as source:
            text = source.read()
        estimator = cls(config, **params)
        estimator._engine = _engine.Learner.continuing(_engine_config(estimator._params), text)
        return estimator

    # ---- helpers ---------------------------------------------------------------------------------------

    def _dims(self) -> tuple:
        if not self._engine.fitted:
            raise RuntimeError("the model has learned nothing yet: call fit, learn_day or wake first")
        return self._engine.dims

    def _pair(self, X: Any, Y: Any, dims: Optional[tuple] = None, names: tuple = ("X", "Y")) -> tuple:
        if dims is None and self._engine.fitted:
            dims = self._engine.dims
        inputs = _matrix(X, names[0], columns=dims[0] if dims else None)
        targets = _matrix(Y, names[1], columns=dims[1] if dims else None, one_column=True)
        if inputs.shape[0] != targets.shape[0]:
            raise _argument_error(names[1], f"{targets.shape[0]} rows for {inputs.shape[0]} rows of {names[0]}")
        return inputs, targets

    def _validation(self, validation: Optional[tuple]) -> tuple:
        if validation is None:
            return None, None
        if not isinstance(validation, (tuple, list)) or len(validation) != 2:
            raise _argument_error("validation", "a pair (X, Y) of the points the nights validate on is needed")
        return self._pair(*validation, names=("validation[0]", "validation[1]"))

    def __repr__(self) -> str:
        given = ", ".join(f"{key}={value!r}" for key, value in self._params.items())
        return f"WakeSleepMoE({given})"


class Dataset(NamedTuple):
    """A built-in task's points for one seed, as ``wsmoe run`` with ``dataset: name`` learns them."""

    X: np.ndarray  #: training inputs (samples, inputs)
    Y: np.ndarray  #: training targets (samples, outputs)
    X_test: np.ndarray
    Y_test: np.ndarray
    day: Optional[np.ndarray]  #: each training row's day, for tasks that have days of their own (else None)
    day_test: Optional[np.ndarray]
    input_names: list
    output_names: list
    test_set: str  #: which points the test set is: "given" (the task's own), or "train"


def dataset(name: str, seed: int = 1) -> Dataset:
    """The built-in task ``name`` (``dataset_names()``: the thesis' sine, NIST Nelson, the suite's
    tasks of docs/continual.md) generated for ``seed``: the points a trial with that seed learns."""
    data = _engine.dataset(name, seed)
    day = np.asarray(data["day"]) if data["day_column"] else None
    day_test = np.asarray(data["day_test"]) if data["day_column"] else None
    return Dataset(data["X"], data["Y"], data["X_test"], data["Y_test"], day, day_test, data["input_names"],
                   data["output_names"], data["test_set"])


def dataset_names() -> list:
    """The names ``dataset`` accepts."""
    return _engine.dataset_names()
