"""Exceptions of friction_toolkit: one family per Rust crate, with the crate's message.

Every class derives from :class:`FrictionToolkitError`. Where the input is at fault (a bad
parameter, shape, sample period, scenario file, too few data, an equation without a
solution for these data) the class also derives from :class:`ValueError`; where the
computation failed on valid input (an iteration that did not converge, a fit that
recovered a non-physical value) it does not.
"""

__all__ = [
    "FrictionToolkitError",
    "ArgumentError",
    "FrictionModelError",
    "ControlError",
    "ControlInputError",
    "NoStabilizingSolutionError",
    "ObserverError",
    "EstimationError",
    "EstimationInputError",
    "IdentificationError",
    "ExperimentError",
    "ExperimentInputError",
]


class FrictionToolkitError(Exception):
    """Base class of every error raised by friction_toolkit."""


class ArgumentError(FrictionToolkitError, ValueError):
    """A bad argument caught by the bindings (unknown option, mismatched lengths)."""


class FrictionModelError(FrictionToolkitError, ValueError):
    """friction-models rejected a parameter (non-finite or non-physical)."""


class ControlError(FrictionToolkitError):
    """control: the solver failed on valid input (no convergence, eigenvalue failure)."""


class ControlInputError(ControlError, ValueError):
    """control: a shape, symmetry, definiteness, finiteness or parameter check failed."""


class NoStabilizingSolutionError(ControlInputError):
    """control: the Riccati equation has no stabilising solution for these data
    (e.g. an unstabilisable pair), where python-control may return K = 0 silently."""


class ObserverError(FrictionToolkitError, ValueError):
    """observers: a parameter, sample period, input or state was rejected."""


class EstimationError(FrictionToolkitError):
    """estimation: base class of the identification errors."""


class EstimationInputError(EstimationError, ValueError):
    """estimation: bad, mismatched, non-finite or too few data, or a bad parameter."""


class IdentificationError(EstimationError):
    """estimation: the fit broke down, did not converge or gave a non-physical value."""


class ExperimentError(FrictionToolkitError):
    """experiments: a run, file or output failed."""


class ExperimentInputError(ExperimentError, ValueError):
    """experiments: an unknown scenario, a bad TOML/dict scenario or sweep file."""
