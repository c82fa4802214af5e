"""Writing a run directory: summary.json (last), timeseries.nc/.csv, scenario.toml, figures,
and tank_motion.csv (``output.motion_table``).

Every file is written under a temporary name and renamed into place, and ``summary.json``
comes last, so a run killed while writing leaves no summary; an interrupted or failed run
writes what it computed with ``"complete": false``.
"""

from __future__ import annotations

import json
from pathlib import Path

from .atomic import atomic_text, atomic_write
from .timeseries import write_csv, write_netcdf


def write_run(result, out: Path, figures: bool = True) -> list[Path]:
    """Write the run directory ``out``; return the paths written."""
    from ..scenario import to_toml

    out.mkdir(parents=True, exist_ok=True)
    stale = out / "summary.json"
    if stale.exists():
        stale.unlink()
    ds = result.timeseries
    paths = [out / "scenario.toml", out / "timeseries.nc", out / "timeseries.csv"]
    atomic_text(paths[0], to_toml(result.scenario))
    atomic_write(paths[1], lambda p: write_netcdf(ds, p))
    atomic_write(paths[2], lambda p: write_csv(ds, p))
    if result.scenario.output.motion_table and "vehicle_g_eff" in ds:  # a train: per wagon, and the CFD study
        from .oneway import write_oneway

        paths += write_oneway(ds, result.scenario, out)
    elif result.scenario.output.motion_table:
        from .motion_table import write_motion_table

        paths.append(write_motion_table(ds, out / "tank_motion.csv", result.scenario.run.gravity))
    if figures:
        from ..plots import write_figures

        paths += write_figures(ds, out / "figures")
    summary = out / "summary.json"
    atomic_text(summary, json.dumps(result.summary, indent=2) + "\n")
    return paths + [summary]
