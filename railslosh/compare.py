"""``railslosh compare RUN RUN...``: any runs side by side (issue #28 item 3).

Reads each run directory's ``summary.json`` and ``timeseries.nc`` (nothing else, nothing
executed), or an OpenFOAM case's ``forces`` output (``railslosh export openfoam``: the
liquid's force and moment on the tank in tank axes, means over the exported run's output
interval; io/openfoam.read_case), and writes into ``--out`` (default ``runs/compare``; never a
folder that holds a run's or a sweep's results):

- ``compare.md`` / ``compare.csv``: every summary key (``railslosh.summary.SUMMARY``, with its
  label and unit) that some run has, one column per run and, for numbers, each run's
  difference from the first (absolute and relative);
- ``compare.png``: the time series the runs share, overlaid (speed, deceleration, the slosh
  force, the car body's pitch, the smallest wheel load; in trains the largest coupler
  compression and tension at each time).

The terminal gets the table's rows whose values differ. Run names are the folder names (a
run given twice, or two folders of one name, are told apart by their position).
"""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from .errors import ScenarioError
from .summary import SUMMARY, check_summary, header

#: the overlaid series: (variable, label, scale, unit shown); a variable over several vehicles
#: or wheels is reduced per time (``_series``)
SERIES = (("v", "speed", 3.6, "km/h"), ("a", "acceleration", 1.0, "m/s²"),
          ("F_fx", "slosh force x", 1e-3, "kN"), ("theta_c", "car body pitch", 1e3, "mrad"),
          ("wheel_load", "smallest wheel load", 1e-3, "kN"), ("coupler_force", "coupler force", 1e-3, "kN"))


def _read_run(path: Path) -> tuple[dict, Any]:
    """(summary, Dataset) of a run directory; one-line ScenarioError naming RUN otherwise."""
    import xarray as xr

    s, ts = path / "summary.json", path / "timeseries.nc"
    if not (s.is_file() and ts.is_file()):
        from .io.openfoam import forces_files, read_case

        if forces_files(path):  # an OpenFOAM case (railslosh export openfoam): its forces, tank axes
            return _read_case(path, read_case)
        raise ScenarioError("RUN", str(path), "no summary.json and timeseries.nc here: not a run directory "
                            "(run 'railslosh run SCENARIO.toml --out DIR' first), nor an OpenFOAM case with "
                            "postProcessing/<forces>/<time>/force.dat")
    try:
        summary = json.loads(s.read_bytes().decode("utf-8"))
    except (OSError, ValueError) as exc:
        raise ScenarioError("RUN", str(path), f"summary.json is damaged ({type(exc).__name__})") from None
    bad = check_summary(summary)
    if bad is not None:
        raise ScenarioError("RUN", str(path), f"summary.json is damaged ({bad})")
    try:
        ds = xr.load_dataset(io.BytesIO(ts.read_bytes()), engine="h5netcdf")
    except Exception as exc:  # a truncated or foreign file: h5py raises several kinds
        raise ScenarioError("RUN", str(path), f"timeseries.nc cannot be read ({type(exc).__name__}); "
                            "re-run it") from None
    if "time" not in ds.coords:
        raise ScenarioError("RUN", str(path), "timeseries.nc has no time axis: not a railslosh run")
    return summary, ds


def _read_case(path: Path, read_case: Any) -> tuple[dict, Any]:
    """(summary, Dataset) of an OpenFOAM case's forces (io/openfoam.read_case); a one-line
    ScenarioError naming RUN when they cannot be read or hold no rows."""
    try:
        summary, ds = read_case(path)
    except (OSError, ValueError) as exc:
        raise ScenarioError("RUN", str(path), f"the case's force.dat cannot be read ({type(exc).__name__})") from None
    if not len(ds["time"]):
        raise ScenarioError("RUN", str(path), "the case's force.dat holds no rows yet: run its Allrun first")
    return summary, ds


def _number(v: Any) -> float | None:
    if isinstance(v, bool) or not isinstance(v, int | float):
        return None
    return float(v) if math.isfinite(float(v)) else None


def rows(summaries: list[dict]) -> list[list[str]]:
    """The table: per summary key some run has, [label (unit), value per run, then per later
    run 'difference (relative)' against the first]; lists (wheel loads) are left out."""
    out = []
    for k in SUMMARY:
        vals = [s.get(k.key) for s in summaries]
        if all(v is None for v in vals) or k.type == "list" or k.key == "railslosh_version":
            continue
        row = [header(k.key)] + ["–" if v is None else _fmt(v) for v in vals]
        base = _number(vals[0])
        for v in vals[1:]:
            x = _number(v)
            if base is None or x is None or k.type != "float":
                row.append("")
                continue
            rel = f" ({(x - base) / abs(base):+.1%})" if base != 0 else ""
            row.append(f"{x - base:+.4g}{rel}")
        out.append(row)
    return out


def _fmt(v: Any) -> str:
    if isinstance(v, bool) or isinstance(v, str):
        return str(v)
    if isinstance(v, int):
        return f"{v:d}"
    return f"{v:.5g}"


def _series(ds: Any, name: str) -> tuple[np.ndarray, np.ndarray] | None:
    """(t, values) of an overlaid series; None where the run does not have it. The smallest
    wheel load over the wheels (and vehicles); coupler force: its extremes over the couplings,
    stacked (compression, tension)."""
    if name == "wheel_load":
        da = ds.get("wheel_load", ds.get("vehicle_wheel_load"))
        if da is None:
            return None
        v = da.values.reshape(len(ds["time"]), -1)
        return ds["time"].values, np.nanmin(v, axis=1) if np.isfinite(v).any() else v[:, 0]
    if name not in ds:
        return None
    v = ds[name].values
    if name == "coupler_force":
        v = v.reshape(len(ds["time"]), -1)
        return ds["time"].values, np.stack([v.min(axis=1), v.max(axis=1)], axis=1)
    return (ds["time"].values, v) if v.ndim == 1 else None


def figure(names: list[str], datasets: list[Any], path: Path) -> Path | None:
    """compare.png: the shared series overlaid, one panel each; None when the runs share none."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = [(var, label, scale, unit) for var, label, scale, unit in SERIES
              if all(_series(ds, var) is not None for ds in datasets)]
    if not panels:
        return None
    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 2.2 * len(panels)), sharex=True, squeeze=False)
    for ax, (var, label, scale, unit) in zip(axes[:, 0], panels, strict=True):
        for name, ds in zip(names, datasets, strict=True):
            t, v = _series(ds, var)
            if v.ndim == 2:  # coupler force: compression and tension envelopes
                line, = ax.plot(t, v[:, 1] * scale, lw=0.9, label=f"{name} (tension)")
                ax.plot(t, v[:, 0] * scale, lw=0.9, ls="--", color=line.get_color(), label=f"{name} (compression)")
            else:
                ax.plot(t, v * scale, lw=0.9, label=name)
        ax.set_ylabel(f"{label}, {unit}")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7, loc="best")
    axes[-1, 0].set_xlabel("time, s")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def compare(runs: list[str | Path], out: str | Path) -> tuple[list[Path], list[str], list[list[str]]]:
    """Write the comparison of ``runs`` (two or more run directories) into ``out``: the paths
    written, the runs' names and the table's rows."""
    from .io.atomic import atomic_text
    from .io.outdir import refuse_results

    if len(runs) < 2:
        raise ScenarioError("RUN", [str(r) for r in runs], "give two or more run directories to compare")
    paths = [Path(r) for r in runs]
    read = [_read_run(p) for p in paths]
    o = Path(out)
    refuse_results(o, "--out", "a comparison")
    names = [p.resolve().name or str(p) for p in paths]
    names = [n if names.count(n) == 1 else f"{n} ({i + 1})" for i, n in enumerate(names)]
    table = rows([s for s, _ in read])
    head = ["quantity"] + names + [f"{n} − {names[0]}" for n in names[1:]]
    o.mkdir(parents=True, exist_ok=True)
    md = ["# railslosh compare", "", "Runs: " + ", ".join(f"`{n}` ({p})" for n, p in zip(names, paths, strict=True)),
          "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    md += ["| " + " | ".join(r) + " |" for r in table]
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(head)
    w.writerows(table)
    written = [atomic_text(o / "compare.md", "\n".join(md) + "\n"), atomic_text(o / "compare.csv", buf.getvalue())]
    fig = figure(names, [ds for _, ds in read], o / "compare.png")
    if fig is not None:
        written.append(fig)
    return written, names, table


def cmd_compare(args: Any) -> int:
    """``railslosh compare``: write the comparison; print the rows whose values differ."""
    paths, names, table = compare(args.runs, args.out)
    if not args.quiet:
        from rich.console import Console
        from rich.markup import escape
        from rich.table import Table

        tab = Table(title="railslosh compare (rows that differ)")
        for h in ["quantity", *names, *(f"− {names[0]}" for _ in names[1:])]:
            tab.add_column(escape(h))
        for r in table:
            if len(set(r[1:1 + len(names)])) > 1:
                tab.add_row(*(escape(c) for c in r))  # "[m/s²]" is a unit, not rich markup
        Console(stderr=False).print(tab)
        print(f"railslosh compare: {len(paths)} file(s) in {paths[0].parent}/")
    return 0


def add_parser(sub: Any) -> None:
    """Add ``railslosh compare`` to the CLI's subparsers."""
    p = sub.add_parser("compare", help="compare two or more runs: a table of their summaries and overlaid series")
    p.add_argument("runs", nargs="+", metavar="RUN", help="run directories (written by 'railslosh run')")
    p.add_argument("--out", default="runs/compare", help="output directory (default: runs/compare)")
    p.add_argument("--quiet", action="store_true", help="print nothing")
    p.set_defaults(func=cmd_compare)

