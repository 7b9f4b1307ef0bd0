import os
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from ._hdvib import Config

_Path = Union[str, "os.PathLike[str]"]
_Record = Union[npt.ArrayLike, Tuple[npt.ArrayLike, float], _Path]

class FitResult:
    """What a fit found: the content of fit.json and the fitted config."""

    params: List[Dict[str, Any]]
    values: Dict[str, float]
    correlation: npt.NDArray[np.float64]
    singular_values: npt.NDArray[np.float64]
    singular_vectors: npt.NDArray[np.float64]
    records: List[Dict[str, Any]]
    starts: List[Dict[str, Any]]
    best_start: int
    history: List[Dict[str, Any]]
    cost: float
    residual_variance: float
    degrees_of_freedom: int
    residuals: int
    evaluations: int
    forward_evaluations: int
    forward_evaluation_s: float
    interrupted: bool
    notes: List[str]
    config: Config
    def to_dict(self) -> Dict[str, Any]:
        """The fit.json content, as Python values."""
    def fitted_toml(self) -> str:
        """The fitted config as commented TOML."""

def fit(
    spec_or_dict: Union[_Path, Dict[str, Any]],
    records: Optional[Sequence[_Record]] = None,
    *,
    quiet: bool = True,
) -> FitResult:
    """Fits a spec's parameters to its records (``hdvib fit``); GIL released, Ctrl-C raises
    KeyboardInterrupt."""
