"""Calibration: ``hdvib.fit(spec_or_dict, records=None, *, quiet=True)``.

The spec is the TOML of ``hdvib fit`` (``base``, ``set``, ``[[records]]``, ``[params]``,
``[objective]``, ``starts``, ``seed``, ``max_evaluations``; docs/calibration.md), given as the
path of its file or as a dict of the same structure. The fit is the library's, as the command
line runs it; the result holds what ``fit.json`` holds and the fitted ``Config``.
"""

import copy

import numpy as np

from . import _hdvib

__all__ = ["fit", "FitResult"]


class FitResult:
    """What a fit found: the content of ``fit.json`` and the fitted config.

    ``params``: one dict per fitted parameter, in the spec's order: ``key``, ``value`` (the
    key's unit), ``start``, ``min``, ``max``, ``scale``, ``std_error`` (``None`` where the
    records do not bound it), ``relative_std_error``, ``interval_95`` (a 2-element array, or
    ``None``), ``on_bound``, ``identifiability`` (0 to 1), ``verdict`` (``"identified"``,
    ``"weakly identified"`` or ``"not identifiable from these records"``) and ``reason``.
    ``values``: the fitted values by key. ``correlation``: the parameters' correlation matrix
    (float64, NaN where a standard error is undefined). ``singular_values``: of the weighted
    Jacobian in the scaled parameters, largest first (``singular_vectors`` their right
    vectors). ``records``: per record its speed, rate, lines and bands matched (measured,
    start and fitted levels in dB). ``starts``: every start's start, end, cost, evaluations and
    termination; ``best_start`` the best's index. ``history``: every evaluation's cost.
    ``cost`` (``Σ r²`` at the optimum), ``residual_variance``, ``degrees_of_freedom``,
    ``residuals``, ``evaluations``, ``forward_evaluations`` (steady states of one record
    each, Jacobians included), ``forward_evaluation_s`` (s), ``interrupted`` (always
    ``False``: an interrupted fit raises ``KeyboardInterrupt``). ``notes``: what reading the
    records' files noted. ``config``: the fitted ``hdvib.Config`` (the base model with the
    fitted values; ``config.set`` starts from it). ``to_dict()`` is the ``fit.json`` content,
    ``fitted_toml()`` the fitted config as commented TOML.
    """

    def __init__(self, report, config, notes):
        self._report = report
        self.config = config
        self.notes = list(notes)
        self.params = report["params"]
        self.values = {p["key"]: p["value"] for p in self.params}
        self.correlation = np.array(report["correlation"], dtype=np.float64).reshape(
            len(self.params), len(self.params)
        )
        self.singular_values = np.asarray(report["singular_values"], dtype=np.float64)
        self.singular_vectors = np.asarray(report["singular_vectors"], dtype=np.float64)
        self.records = report["records"]
        self.starts = report["starts"]
        self.best_start = report["best_start"]
        self.history = report["history"]
        self.cost = report["cost"]
        self.residual_variance = report["residual_variance"]
        self.degrees_of_freedom = report["degrees_of_freedom"]
        self.residuals = report["residuals"]
        self.evaluations = report["evaluations"]
        self.forward_evaluations = report["forward_evaluations"]
        self.forward_evaluation_s = report["forward_evaluation_s"]
        self.interrupted = report["interrupted"]

    def to_dict(self):
        """The report as ``fit.json`` holds it, as Python values (a copy): objects as dicts,
        arrays of numbers as numpy arrays, ``null`` as ``None``."""
        return copy.deepcopy(self._report)

    def fitted_toml(self):
        """The fitted config as commented TOML (``Config.to_toml()`` of ``config``), which
        ``hdvib.Config.from_toml`` and ``hdvib simulate --config`` read back."""
        return self.config.to_toml()

    def __repr__(self):
        values = ", ".join(f"{p['key']}={p['value']!r} ({p['verdict']})" for p in self.params)
        return f"FitResult({values}, cost={self.cost!r})"


def fit(spec_or_dict, records=None, *, quiet=True):
    """Fits the parameters of a fit spec to its records, as ``hdvib fit`` does, and returns a
    ``FitResult``.

    ``spec_or_dict``: the path (str or os.PathLike) of a spec TOML file, its records' paths
    relative to it; or a dict of the spec's keys (the same structure: ``{"records": [{...},
    ...], "params": {"mesh.stiffness": {"min": 1e5, "max": 1e6}}, ...}``; ``None`` values are
    left out), its relative paths relative to the current directory.

    ``records``: ``None`` reads every record from its ``path``. Otherwise a list with one
    entry per ``[[records]]`` of the spec, in order, each either a 1-D array of samples in the
    channel's SI unit (m/s² for an acceleration; its sample rate the record's ``fs`` in the
    spec), a tuple ``(array, sample_rate)`` (Hz), or a path (str or os.PathLike, relative to
    the current directory) read in place of the record's ``path`` (its other keys apply). A
    record given as an array needs no ``path`` (it is reported as ``<array>``), and may not have
    the keys that read a file (``scale``, ``full_scale``, ``sensitivity``, ``unit``,
    ``column``).

    ``quiet=False`` shows the starts' progress on standard error. The GIL is released during
    the fit; Ctrl-C stops it and raises ``KeyboardInterrupt`` (as ``hdvib.simulate`` and
    ``hdvib.sweep``).

    Errors, each with the command line's one-line message naming the spec and the key:
    ``ConfigError`` (a spec key missing, unknown or not valid, the wrong number of records, an
    array without a sample rate), ``SignalError`` (a record that cannot be read or used: not
    finite, too short, no line above the noise), ``SimulationError`` (the model cannot be
    evaluated at the start point), ``TypeError`` (an argument of the wrong type).
    """
    report, config, notes = _hdvib._fit(spec_or_dict, records, quiet)
    return FitResult(report, config, notes)
