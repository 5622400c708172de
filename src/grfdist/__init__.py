"""grfdist: ground-reaction-force distribution strategies for legged locomotion.

One :class:`Problem` (demand wrench + contacts over a trajectory), a registry of
strategies that split the demand between the contacts, one :class:`Solution` type,
an independent equilibrium check and one set of metrics for all of them.

Every name here is imported from its module on first use (``grfdist.Problem``,
``from grfdist import solve``), so that ``import grfdist`` and ``grfdist --help`` load
neither numpy nor the experiment layer; the imports under ``TYPE_CHECKING`` say the same
for the readers of the code and the tools.
"""

from typing import TYPE_CHECKING

from .lazy_names import lazy_attributes

if TYPE_CHECKING:
    from . import testing  # the contract suite, for the tests of strategy authors
    from .equilibrium import centroidal_residual, equilibrium_residual
    from .errors import GrfdistError
    from .experiment import Result, RunError, run_experiment
    from .online import Distributor, DistributorError, Step
    from .problem import Problem, ProblemError
    from .registry import available_strategies, get_strategy, register, solve, strategy_class
    from .sole import admissibility, cop_margin, equivalent_cop, friction_demand
    from .solution import Solution, Status
    from .strategy import SolvedArrays, Strategy, StrategyError
    from .version import __version__

_LAZY = {
    "centroidal_residual": "equilibrium", "equilibrium_residual": "equilibrium",
    "GrfdistError": "errors",
    # the experiment runner pulls in pydantic, pinocchio and matplotlib
    "Result": "experiment", "RunError": "experiment", "run_experiment": "experiment",
    "Distributor": "online", "DistributorError": "online", "Step": "online",
    "Problem": "problem", "ProblemError": "problem",
    **dict.fromkeys(["available_strategies", "get_strategy", "register", "solve", "strategy_class"],
                    "registry"),
    **dict.fromkeys(["admissibility", "cop_margin", "equivalent_cop", "friction_demand"], "sole"),
    "Solution": "solution", "Status": "solution",
    "SolvedArrays": "strategy", "Strategy": "strategy", "StrategyError": "strategy",
    "__version__": "version",
}

__all__ = [
    "Distributor", "DistributorError", "GrfdistError", "Problem", "ProblemError", "Result", "RunError", "Solution", "SolvedArrays", "Status", "Step", "Strategy", "StrategyError",
    "admissibility", "available_strategies", "centroidal_residual", "cop_margin",
    "equilibrium_residual", "equivalent_cop",
    "friction_demand", "get_strategy", "register", "run_experiment", "solve", "strategy_class",
    "__version__",
]

__getattr__, __dir__ = lazy_attributes(__name__, _LAZY, __all__)
