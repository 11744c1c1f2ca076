from typing import Any, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from .models import FrictionModel

_Array = npt.NDArray[np.float64]
_ArrayLike = Union[Sequence[float], npt.NDArray[Any]]

class Observer:
    """A friction observer with its state."""

    @property
    def state(self) -> float: ...
    @property
    def kind(self) -> str: ...
    @property
    def level(self) -> Optional[float]: ...
    def estimate(
        self, velocity: float, control: float = 0.0, passive_output: float = 0.0, applied: float = 0.0
    ) -> float: ...
    def update(
        self, h: float, velocity: float, control: float = 0.0, passive_output: float = 0.0, applied: float = 0.0
    ) -> None: ...
    def reset(self) -> None: ...
    def run(
        self,
        h: float,
        velocity: _ArrayLike,
        control: Optional[_ArrayLike] = None,
        passive_output: Optional[_ArrayLike] = None,
        applied: Optional[_ArrayLike] = None,
    ) -> Tuple[_Array, _Array]: ...

def dahl(model: FrictionModel, k: Optional[float] = None, rho: Optional[float] = None) -> Observer: ...
def lugre(model: FrictionModel, k: Optional[float] = None, rho: Optional[float] = None) -> Observer: ...
def disturbance(inertia: float, bandwidth: float) -> Observer: ...
def adaptive_lugre(
    model: FrictionModel,
    rho: float,
    adaptation_gain: float,
    min_level: float,
    max_level: float,
    initial_level: float = 1.0,
) -> Observer: ...
