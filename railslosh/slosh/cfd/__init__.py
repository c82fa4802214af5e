"""3-D CFD slosh model: incompressible laminar Navier-Stokes with a geometric VOF free
surface in the tank frame (see docs/cfd.md)."""

from .grid import Grid, box_grid, tank_grid
from .solver import CFDSolver, SolverSettings

__all__ = ["CFDSolver", "Grid", "SolverSettings", "box_grid", "tank_grid"]

from .model import CFDModel  # noqa: E402  (registers "cfd")

__all__ += ["CFDModel"]
