"""rollsweep: rolling friction of a rigid cylinder on an adhesive viscoelastic half-plane.

The public entry points are :func:`rollsweep.solve.solve` (one case, with
resolution control) and :class:`rollsweep.model.Problem` (the dimensionless
parameters).  Conventions follow ``THEORY.md`` of the project.
"""
from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("rollsweep")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+unknown"

from .errors import InputError, RollsweepError  # noqa: E402
from .model import Problem  # noqa: E402
from .result import SolveResult  # noqa: E402
from .solver import solve  # noqa: E402

__all__ = ["Problem", "SolveResult", "solve", "InputError", "RollsweepError", "__version__"]
