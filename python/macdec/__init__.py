"""macdec from Python: the SAR simulator and Dec-POMDP problems as step-by-step multi-agent
environments (PettingZoo's ParallelEnv shape, without depending on it), and collection, learning,
evaluation and sweeps with numpy arrays in and out.

Everything is computed by the C++ library (the extension module ``macdec._macdec``); the long
calls release the GIL. See the README section "Using macdec from Python".
"""

from ._macdec import (  # noqa: F401
    Controller,
    Dataset,
    DecPomdpEnv,
    Discrete,
    InputError,
    Problem,
    SarEnv,
    Scenario,
    __version__,
    collect,
    estimate,
    evaluate,
    learn,
    learners,
    sweep,
)

__all__ = [
    "Controller",
    "Dataset",
    "DecPomdpEnv",
    "Discrete",
    "InputError",
    "Problem",
    "SarEnv",
    "Scenario",
    "collect",
    "estimate",
    "evaluate",
    "learn",
    "learners",
    "sweep",
]
