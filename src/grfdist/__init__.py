"""grfdist: ground-reaction-force distribution strategies for legged locomotion.

One :class:`Problem` (demand wrench + contacts over a trajectory), a registry of
strategies that split the demand between the contacts, one :class:`Solution` type,
an independent equilibrium check and one set of metrics for all of them.
"""

from importlib.metadata import PackageNotFoundError, version

from .sole import admissibility, cop_margin, equivalent_cop, friction_demand
from .equilibrium import centroidal_residual, equilibrium_residual
from .errors import GrfdistError
from .problem import Problem, ProblemError
from .online import Distributor, DistributorError, Step
from .registry import available_strategies, get_strategy, register, solve, strategy_class
from .solution import Solution, Status
from .strategy import SolvedArrays, Strategy, StrategyError
from . import testing  # the contract suite, for the tests of strategy authors

try:
    __version__ = version("grfdist")
except PackageNotFoundError:  # running from a source tree without installation
    __version__ = "0.0.0+unknown"

__all__ = [
    "Distributor", "DistributorError", "GrfdistError", "Problem", "ProblemError", "Result", "RunError", "Solution", "SolvedArrays", "Status", "Step", "Strategy", "StrategyError",
    "admissibility", "available_strategies", "centroidal_residual", "cop_margin",
    "equilibrium_residual", "equivalent_cop",
    "friction_demand", "get_strategy", "register", "run_experiment", "solve", "strategy_class",
    "__version__",
]


def __getattr__(name):
    # the experiment runner pulls in pydantic, pinocchio and matplotlib: load it on first use
    if name in ("Result", "RunError", "run_experiment"):
        from . import experiment
        return getattr(experiment, name)
    raise AttributeError(f"module 'grfdist' has no attribute {name!r}")
