"""The one-way path from a train to the CFD model (issue #12 item 3).

A train run with ``output.motion_table = true`` writes, per tank wagon k (1-based, front to
rear), the tank's motion as ``tank_motion_kk.csv`` (the motion-table format of
``motion.file``), and a study ``oneway_cfd.toml`` with one case per wagon: the liquid alone
(``run.mode = "prescribed"``, ``motion.kind = "table"``) by the CFD model under that wagon's
motion, with the wagon's own fill, density and viscosity. One command then reruns every
wagon's liquid with CFD, in parallel processes or on a Dask cluster:

    railslosh sweep runs/<train>/oneway_cfd.toml --set slosh.cells=6000 [--workers 2]

One-way: the CFD liquid does not act back on the train (the train's motion came from its own
slosh model). docs/train.md says when that is accurate enough.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from .atomic import atomic_text
from .motion_table import write_motion_rows


def wagon_entries(sc) -> list[tuple[int, object]]:
    """(vehicle index, its [train] entry) of every tank wagon, front to rear."""
    return [(k, e) for k, (_, e) in enumerate(sc.train.expanded()) if e.kind == "tank_wagon"]


def write_oneway(ds, sc, out: Path) -> list[Path]:
    """Write every tank wagon's motion table and the study of the one-way CFD rerun into the
    run directory ``out``; return the paths written (the study last)."""
    from ..scenario import TrainConfig, to_toml

    out = Path(out).resolve()
    t = ds["time"].values
    g, w, a = (ds[f"vehicle_{n}"].values for n in ("g_eff", "omega", "alpha"))
    paths, cases = [], []
    for k, e in wagon_entries(sc):
        path = write_motion_rows(t, g[:, k], w[:, k], a[:, k], out / f"tank_motion_{k + 1:02d}.csv", sc.run.gravity)
        paths.append(path)
        liquid = {f"liquid.{f}": getattr(e, f) for f in ("fill", "density", "viscosity") if getattr(e, f) is not None}
        cases.append((f"wagon_{k + 1:02d}", {"motion.file": str(path), **liquid}))
    no_tables = sc.output.model_copy(update={"motion_table": False})
    base = sc.model_copy(update={"train": TrainConfig(), "output": no_tables})
    paths.append(atomic_text(out / "oneway_base.toml", to_toml(base)))
    name = re.sub(r"[^A-Za-z0-9._+-]", "-", out.name).lstrip(".-")[:80] or "train"
    lines = [f'name = "{name}-oneway-cfd"',
             f'description = "the liquid of each tank wagon of train run {name}, by the CFD model under that '
             'wagon\'s motion (one-way: no feedback on the train)"',
             'base = "oneway_base.toml"', "",
             "[scenario.run]", 'mode = "prescribed"', "", "[scenario.motion]", 'kind = "table"',
             f"initial_speed = {float(sc.run.initial_speed)!r}", "", "[scenario.slosh]", 'model = "cfd"', ""]
    for name, ov in cases:
        lines += ["[[case]]", f'name = "{name}"'] + [f'"{k}" = {_toml(v)}' for k, v in ov.items()] + [""]
    paths.append(atomic_text(out / "oneway_cfd.toml", "\n".join(lines)))
    return paths


def _toml(v) -> str:
    """A TOML scalar (strings with backslashes escaped)."""
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    return repr(float(v)) if isinstance(v, float | np.floating) else repr(v)
