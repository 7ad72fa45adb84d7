"""Nonprehensile manipulation of a planar body (Lynch, "Issues in Nonprehensile Manipulation").

Submodules: ``body`` (system (1)), ``one_joint`` (eqs 3–6), ``lie`` (brackets, LARC, Sussmann),
``pushing`` (Props 2, 4, 5), ``workspace`` (§3.5), ``planner3r`` (§4.1), ``trajopt`` (§4.2).
"""

from .lie import larc_rank, lie_bracket, sussmann_stlc
from .workspace import disk_workspace_intervals, disk_workspace_radii

__all__ = ["lie_bracket", "larc_rank", "sussmann_stlc", "disk_workspace_radii", "disk_workspace_intervals"]
