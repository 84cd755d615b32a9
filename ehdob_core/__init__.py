"""ehdob_core: the plant, DOB, GSMC, PID and simulator of Zheng's DOB+GSMC paper.

Equation numbers in docstrings refer to the paper (Eq. (9) etc.).
"""
from .params import PAPER, PaperParams, CONVENTIONS, parameter_table
from .reference import SineReference, FunctionReference
from .cache import clear_caches
from .checks import SimulationRefused, check
from .options import SimOptions
from .simulate import (SCHEMES, SimResult, SimulationDiverged, simulate, closed_loop_system,
                       controller_system, closed_loop_poles, critical_sample_time, sampled_poles,
                       sampled_spectral_radius)
from . import plant, dob, gsmc, pid, reference

__all__ = [
    "PAPER", "PaperParams", "CONVENTIONS", "parameter_table", "SineReference", "FunctionReference",
    "SCHEMES", "SimResult", "SimulationDiverged", "SimulationRefused", "SimOptions", "simulate", "check",
    "clear_caches", "closed_loop_system", "controller_system", "closed_loop_poles", "critical_sample_time",
    "sampled_poles", "sampled_spectral_radius", "plant", "dob", "gsmc", "pid", "reference",
]
__version__ = "0.2.0"   # the one version: pyproject.toml, book footer, PDF, CITATION.cff, CHANGELOG.md
