"""Numerical settings of the CFD solver (:class:`SolverSettings`; the defaults are what the
tests and the validation use; ``CFDModel.from_scenario`` sets the scenario's ``slosh.*``)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class SolverSettings:
    """Numerical settings (defaults are what the tests and validation use)."""

    cfl: float = 0.4
    advect: bool = True
    layers: int = 3
    # the pressure tolerance: max |div u| dt per cell after the projection (fraction of a cell; its
    # volume is put back) <= min(div_tol, max(div_floor, div_rel * C)), C the sub-step's Courant number:
    # a velocity error of about div_rel of the flow's, never looser than div_tol, and div_floor at rest
    div_tol: float = 1e-6
    div_rel: float = 2e-5
    div_floor: float = 1e-9
    rest_tol: float = 1e-11  # div_tol of the hydrostatic pressure at the start (equilibrate)
    maxit: int = 200
    max_substeps: int = 5000  # per exchange step: more means a CFL runaway
    gravity_number: float = 0.5
    viscous_number: float = 0.4
    theta_min: float = 1e-6
    hysteresis: float = 0.1  # liquid cells turn gas below f = 0.5 - hysteresis
    redistribute: bool = True  # move f > 1 / f < 0 to neighbours before clipping
    restore_volume: bool = True  # put the clipped volume and the pressure tolerance's back on the interface cells
    mean_loads: bool = True  # also average the wall loads over the sub-steps (extra)
    threads: int = 0  # numba threads; 0: one below parallel_cells cells, else all
    reported_loads: str = "blend"  # "blend" (see model.py), "balance" or "wall"
    # s: time constant of the blend's correction of the wall integral; None: 0.5 s, and with gas = "air"
    # infinite (the rest offset only: the two-phase balance has an O(h) error of its own, docs/cfd.md)
    balance_time: float | None = None
    # "void": gas at 0 gauge; "adiabatic": bubbles at p0 (V0/V)^gamma (bubbles.py); "air": two-phase (two_phase.py)
    gas: str = "void"
    gas_density: float = 1.204  # kg/m^3, gas = "air": the gas's density (air at 20 C, 1 atm)
    # gas = "air": cells with less open volume than this (fraction of a cell) are left out of the flow
    # (the roof's slivers, two_phase.close_slivers; docs/cfd.md "The roof's sliver cells")
    air_min_volume: float = 0.01
    # gas = "air": the gas compressible (adiabatic, gas_pressure and gas_gamma; two_phase.compressibility;
    # the grid ladder: docs/cfd-journal.md)
    air_compressible: bool = True
    gas_pressure: float = 101325.0  # p0, Pa (absolute): the gas pressure at the start
    gas_gamma: float = 1.4  # p V^gamma = const (1: isothermal)
    # adiabatic: bubbles below this many cell volumes keep their pressure; air: gas regions below it are incompressible
    gas_min_cells: float = 4.0
    # air, compressible: regions of gas_min_cells .. gas_min_cells + gas_ramp_cells cells of gas keep a linearly
    # rising share of their compressibility (0: the bound is a switch; two_phase.drop_small_regions)
    gas_ramp_cells: float = 4.0
    gas_theta_min: float = 0.05  # smallest interface distance with two bubble pressures (a film between is kicked)
    parallel_cells: int = 30000
    courant: str = "local"  # "local": max over cells of the cell's sum over d of |u_d| / h_d; "sum": sum of the maxima

    def grid_threads(self, cells: int, ambient: int, ceiling: int) -> int:
        """Numba threads for a grid of ``cells`` solved cells: ``threads`` (at most ``ceiling``,
        numba's NUMBA_NUM_THREADS) if set, else the caller's ``ambient`` count from
        ``parallel_cells`` cells on (a parallel launch costs 10-300 us), else one."""
        if self.threads > 0:
            return min(self.threads, ceiling)
        return ambient if cells >= self.parallel_cells else 1
