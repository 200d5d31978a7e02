"""rollsweep: rolling friction of a rigid cylinder on an adhesive viscoelastic half-plane.

The package is layered; each layer imports only from the ones before it:

- :mod:`rollsweep.model`, :mod:`rollsweep.errors` and :mod:`rollsweep.timelimit`:
  the dimensionless problem (:class:`Problem`), the Lennard-Jones law,
  reference solutions, the exceptions, and the wall-clock limit of a solve;
- :mod:`rollsweep.bem`: the discretised problem -- materials, kernel, meshes,
  the BEM equations with their Newton solver, continuation, contact measures;
- :mod:`rollsweep.solvers`: the solver contract (settings, Richardson
  estimates, result base, the method registry) and the three methods built
  on it: the adhesive rolling case, adhesion-free rolling, the load-approach curve;
- :mod:`rollsweep.science`: Persson-Brener theory, the alpha fits, the
  dissipation formula, SI units;
- :mod:`rollsweep.sweeps`: YAML specs, warm-start chains, executors, the
  journal and the HDF5 archive;
- :mod:`rollsweep.plotting`: the paper's figures; :mod:`rollsweep.cli`: the
  command line.

The names below are the public Python API that the README documents.
The model, its units, and the corrections to the paper: docs/model.md.
"""
from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("rollsweep")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+unknown"

from .bem.materials import Material, power_law_spectrum, prony_spectrum  # noqa: E402
from .errors import InputError, RollsweepError, TimeLimitExceeded  # noqa: E402
from .model import Problem  # noqa: E402
from .solvers import METHODS, SolverSettings, get_method  # noqa: E402
from .solvers.adhesionless import AdhesionlessResult, solve_adhesionless  # noqa: E402
from .solvers.load_curve import LoadCurve, load_curve  # noqa: E402
from .solvers.lowspeed import LowSpeedLimit, low_speed_limit  # noqa: E402
from .solvers.result import SolveResult  # noqa: E402
from .solvers.rolling import solve  # noqa: E402
from .timelimit import time_limit  # noqa: E402

__all__ = ["Problem", "SolveResult", "solve", "solve_adhesionless", "AdhesionlessResult", "load_curve", "LoadCurve",
           "low_speed_limit", "LowSpeedLimit", "Material", "prony_spectrum", "power_law_spectrum", "SolverSettings",
           "METHODS", "get_method", "InputError", "RollsweepError", "TimeLimitExceeded", "time_limit", "__version__"]
