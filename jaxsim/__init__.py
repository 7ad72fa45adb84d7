"""jaxsim: vectorised JAX simulation — DES runtime for compiled supervisors, contact manipulation, nonprehensile dynamics."""

# Nonprehensile manipulation (issue 8): Lie-bracket controllability and dynamic workspaces.
from jaxsim.nonprehensile.lie import larc_rank, lie_bracket, sussmann_stlc  # noqa: E402,F401
from jaxsim.nonprehensile.workspace import disk_workspace_radii  # noqa: E402,F401
