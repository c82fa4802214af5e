"""docs/guide.md's figures from the runs: runs each guide case (examples/guide_*.toml) as
``railslosh run`` does (``railslosh.simulate`` + ``io.results.write_run``), reads the numbers
the guide quotes from each run's summary.json and timeseries.nc (and the tank's modes, as
``railslosh modes`` prints them), copies the run figures the guide shows into docs/figures/,
and rewrites every marked number of docs/guide.md::

    <!-- guide:KEY -->VALUE<!-- /guide -->

    python validation/guide.py                      # run all cases, rewrite the guide and its figures
    python validation/guide.py --check              # run, compare, exit 1 listing what differs
    python validation/guide.py --cases own_tank record --out runs/guide
    python validation/guide.py --check --from DIR   # compare against runs already made by this script

``--out DIR``: where the runs go, one folder per run (DIR/own_tank, DIR/own_liquid_mechanical,
...); a folder that exists is refused, never written into. Without ``--out`` a new temporary
folder is used (its path is printed). ``--check`` writes nothing into docs/; a quoted number
passes when it is the run's value to the digits quoted (within half a unit of its last digit).
The mechanical cases take seconds, the CFD case (own_liquid, 10,000 target cells) about half a
minute once the kernels are compiled; on a shared machine set NUMBA_NUM_THREADS=1.
"""

import argparse
import json
import os
import re
import shutil
import sys
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
GUIDE = ROOT / "docs" / "guide.md"
FIGURES = ROOT / "docs" / "figures"
MARK = re.compile(r"<!-- guide:([A-Za-z0-9_.]+) -->(.*?)<!-- /guide -->")


@dataclass(frozen=True)
class Run:
    """One run of a guide case: the example file and the --set overrides the guide names."""

    name: str  # the run's folder under --out
    example: str  # examples/<example>.toml
    sets: tuple[str, ...] = ()


@dataclass(frozen=True)
class Number:
    """A number the guide quotes: the run it comes from, how it is computed and printed."""

    run: str
    value: Callable[[dict], float]  # from the run's data (summary, timeseries, modes, tank)
    fmt: str  # format spec of the printed value, e.g. ",.0f", ".2f"
    scale: float = 1.0  # SI value times scale = the printed unit's value


#: guide case -> its runs (the first is the case as the example file sets it up)
CASES: dict[str, tuple[Run, ...]] = {
    "own_tank": (Run("own_tank", "guide_own_tank"),),
    "own_liquid": (Run("own_liquid", "guide_own_liquid"),
                   Run("own_liquid_mechanical", "guide_own_liquid", ("slosh.model=mechanical",))),
    "own_wagon": (Run("own_wagon", "guide_own_wagon"),),
    "record": (Run("record", "guide_braking_record"),),
}
#: figures the guide shows: docs/figures/<name> <- <run>/figures/<file>
IMAGES = {"guide_own_tank_wheel_loads.png": ("own_tank", "wheel_loads.png")}


def _s(key: str) -> Callable[[dict], float]:
    return lambda d: float(d["summary"][key])


def _first_mode(direction: str, what: str) -> Callable[[dict], float]:
    def get(d: dict) -> float:
        f = d["modes"][direction][0]["frequency_hz"]
        return f if what == "f" else 1.0 / f
    return get


def _stop_of_table(d: dict) -> float:
    """Where the integrated speed first reaches run.stop_speed: the line the figures draw."""
    import numpy as np

    ds, stop = d["timeseries"], d["scenario"]["run"].get("stop_speed", 1e-3)
    below = np.nonzero(ds["v"].values <= stop)[0]
    return float(ds["time"].values[below[0]])


def _nose_down(d: dict) -> float:
    return -float(d["timeseries"]["theta_c"].values.min())  # theta_c is nose up (docs/conventions.md)


NUMBERS: dict[str, Number] = {
    # 1. own tank
    "own_tank.head_depth": Number("own_tank", lambda d: d["head_depth"], ".2f"),
    "own_tank.overall_length": Number("own_tank", lambda d: d["overall_length"], ".1f"),
    "own_tank.mass": Number("own_tank", _s("liquid_mass_kg"), ",.0f"),
    "own_tank.stop_time": Number("own_tank", _s("stopping_time_s"), ".2f"),
    "own_tank.stop_distance": Number("own_tank", _s("stopping_distance_m"), ".1f"),
    "own_tank.force": Number("own_tank", _s("max_abs_slosh_force_x_N"), ".1f", 1e-3),
    "own_tank.unloading": Number("own_tank", _s("max_wheel_unloading_ratio"), ".1f", 100.0),
    "own_tank.long_f": Number("own_tank", _first_mode("longitudinal", "f"), ".3f"),
    "own_tank.long_period": Number("own_tank", _first_mode("longitudinal", "T"), ".1f"),
    "own_tank.trans_f": Number("own_tank", _first_mode("transverse", "f"), ".3f"),
    # 2. own liquid
    "own_liquid.mass": Number("own_liquid", _s("liquid_mass_kg"), ",.0f"),
    "own_liquid.cells": Number("own_liquid", _s("cells"), ",.0f"),
    "own_liquid.stop_time": Number("own_liquid", _s("stopping_time_s"), ".2f"),
    "own_liquid.stop_distance": Number("own_liquid", _s("stopping_distance_m"), ".1f"),
    "own_liquid.force": Number("own_liquid", _s("max_abs_slosh_force_x_N"), ".1f", 1e-3),
    "own_liquid.unloading": Number("own_liquid", _s("max_wheel_unloading_ratio"), ".1f", 100.0),
    "own_liquid.mech_stop_time": Number("own_liquid_mechanical", _s("stopping_time_s"), ".2f"),
    "own_liquid.mech_stop_distance": Number("own_liquid_mechanical", _s("stopping_distance_m"), ".1f"),
    "own_liquid.mech_force": Number("own_liquid_mechanical", _s("max_abs_slosh_force_x_N"), ".1f", 1e-3),
    "own_liquid.mech_unloading": Number("own_liquid_mechanical", _s("max_wheel_unloading_ratio"), ".1f", 100.0),
    # 3. own wagon
    "own_wagon.static_load": Number("own_wagon", lambda d: sum(d["summary"]["initial_wheel_loads_N"]) / 8, ".2f",
                                    1e-3),
    "own_wagon.total_mass": Number("own_wagon", _s("total_mass_kg"), ".1f", 1e-3),
    "own_wagon.stop_time": Number("own_wagon", _s("stopping_time_s"), ".1f"),
    "own_wagon.stop_distance": Number("own_wagon", _s("stopping_distance_m"), ".0f"),
    "own_wagon.max_decel": Number("own_wagon", _s("max_deceleration_m_s2"), ".2f"),
    "own_wagon.pitch": Number("own_wagon", _nose_down, ".1f", 1e3),
    "own_wagon.unloading": Number("own_wagon", _s("max_wheel_unloading_ratio"), ".1f", 100.0),
    # 4. measured record
    "record.max_decel": Number("record", _s("max_deceleration_m_s2"), ".2f"),
    "record.force": Number("record", _s("max_abs_slosh_force_x_N"), ".1f", 1e-3),
    "record.moment": Number("record", _s("max_abs_slosh_moment_y_Nm"), ".0f", 1e-3),
    "record.zero_speed": Number("record", _stop_of_table, ".2f"),
}


def case_of(key: str) -> str:
    run = NUMBERS[key].run
    return next(c for c, runs in CASES.items() if any(r.name == run for r in runs))


def formatted(key: str, data: dict) -> str:
    n = NUMBERS[key]
    return format(n.value(data) * n.scale, n.fmt)


def _parse(text: str) -> tuple[float, int]:
    """The quoted number and its decimals ('54,298' -> (54298.0, 0))."""
    t = text.replace(",", "").replace("\u2212", "-").strip()
    return float(t), len(t.split(".")[1]) if "." in t else 0


def agrees(quoted: str, key: str, data: dict) -> bool:
    """The quoted number is the run's to its digits: within half a unit of its last digit."""
    n = NUMBERS[key]
    value = n.value(data) * n.scale
    q, decimals = _parse(quoted)
    return abs(q - value) <= 0.5 * 10.0 ** -decimals * (1 + 1e-9)


# ---------------------------------------------------------------------------- running
def run_case(run: Run, out: Path) -> Path:
    """One run as `railslosh run examples/<example>.toml --set ... --out out/<name>` writes it."""
    from railslosh.io.outdir import OutputDir
    from railslosh.io.results import write_run
    from railslosh.scenario import load_scenario
    from railslosh.simulation import simulate

    folder = out / run.name
    if folder.exists():
        raise SystemExit(f"guide.py: {folder} exists; give another --out (runs are never written into a folder "
                         "that exists)")
    sc = load_scenario(ROOT / "examples" / f"{run.example}.toml", list(run.sets))  # motion tables: from ROOT
    print(f"guide.py: {run.name}: railslosh run examples/{run.example}.toml"
          + "".join(f" --set {s}" for s in run.sets) + f" --out {folder}", flush=True)
    with OutputDir(folder, "run"):
        res = simulate(sc)
        write_run(res, folder, figures=sc.output.figures)
    if not res.summary.get("complete"):
        raise SystemExit(f"guide.py: {run.name} did not complete (see {folder}/summary.json)")
    return folder


def load_run(folder: Path, example: str) -> dict:
    """What the numbers are read from: summary.json, timeseries.nc, the scenario as run, and
    (for the tank case) the modes and the tank's overall length."""
    import tomllib

    import xarray as xr

    from railslosh.scenario import load_scenario
    from railslosh.slosh import modal
    from railslosh.tank import build_tank

    with xr.open_dataset(folder / "timeseries.nc") as ds:
        ts = ds.load()
    data = {"summary": json.loads((folder / "summary.json").read_text()), "timeseries": ts,
            "scenario": tomllib.loads((folder / "scenario.toml").read_text())}
    if example == "guide_own_tank":
        sc = load_scenario(folder / "scenario.toml")
        tank = build_tank(sc.tank)
        lo, hi = tank.bounds()
        data["overall_length"] = float(hi[0] - lo[0])
        data["head_depth"] = (data["overall_length"] - sc.tank.length) / 2
        modes = modal.compute_modes(tank, sc.liquid.fill, sc.liquid.density, gravity=sc.run.gravity,
                                    n_modes=sc.slosh.modes)
        data["modes"] = json.loads(modes.to_json())
    return data


# ---------------------------------------------------------------------------- the guide
def guide_numbers(text: str) -> list[tuple[str, str]]:
    return MARK.findall(text)


def rewrite(text: str, data: dict[str, dict]) -> str:
    def sub(m: re.Match) -> str:
        key = m.group(1)
        if key not in NUMBERS or NUMBERS[key].run not in data:
            return m.group(0)
        return f"<!-- guide:{key} -->{formatted(key, data[NUMBERS[key].run])}<!-- /guide -->"
    return MARK.sub(sub, text)


def check(text: str, data: dict[str, dict]) -> list[str]:
    bad = []
    for key, quoted in guide_numbers(text):
        if key not in NUMBERS:
            bad.append(f"{key}: not a key of validation/guide.py")
        elif NUMBERS[key].run in data and not agrees(quoted, key, data[NUMBERS[key].run]):
            bad.append(f"{key}: the guide says {quoted}, the run gives {formatted(key, data[NUMBERS[key].run])}")
    return bad


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--check", action="store_true", help="compare the guide with the runs; write nothing to docs/")
    ap.add_argument("--cases", nargs="+", choices=list(CASES), default=list(CASES), help="guide cases to run")
    ap.add_argument("--out", type=Path, help="folder for the runs (each run's folder must not exist)")
    ap.add_argument("--from", dest="from_", type=Path, metavar="DIR",
                    help="read runs this script made earlier into DIR instead of running")
    args = ap.parse_args(argv)
    os.chdir(ROOT)  # the record's motion table is relative to the repository root
    runs = [r for c in args.cases for r in CASES[c]]
    if args.from_:
        folders = {r.name: args.from_ / r.name for r in runs}
    else:
        out = args.out or Path(tempfile.mkdtemp(prefix="railslosh-guide-"))
        print(f"guide.py: runs go to {out}", flush=True)
        folders = {r.name: run_case(r, out) for r in runs}
    data = {r.name: load_run(folders[r.name], r.example) for r in runs}
    text = GUIDE.read_text()
    quoted = {k for k, _ in guide_numbers(text)}
    missing = [k for k in NUMBERS if case_of(k) in args.cases and k not in quoted]
    if args.check:
        bad = check(text, data) + [f"{k}: not marked in docs/guide.md" for k in missing]
        for name, (run, fig) in IMAGES.items():
            if run in data and not (FIGURES / name).is_file():
                bad.append(f"docs/figures/{name}: missing (the run's figures/{fig})")
        for line in bad:
            print(f"guide.py: {line}")
        n = sum(1 for k, _ in guide_numbers(text) if k in NUMBERS and NUMBERS[k].run in data)
        print(f"guide.py: {n} numbers checked, {len(bad)} differ" if bad else
              f"guide.py: {n} numbers checked, docs/guide.md agrees with the runs")
        return 1 if bad else 0
    new = rewrite(text, data)
    for key, before in guide_numbers(text):
        after = formatted(key, data[NUMBERS[key].run]) if key in NUMBERS and NUMBERS[key].run in data else before
        if after != before:
            print(f"guide.py: {key}: {before} -> {after}")
    if new != text:
        GUIDE.write_text(new)
    for name, (run, fig) in IMAGES.items():
        if run in folders:
            FIGURES.mkdir(exist_ok=True)
            shutil.copyfile(folders[run] / "figures" / fig, FIGURES / name)
            print(f"guide.py: docs/figures/{name} <- {folders[run] / 'figures' / fig}")
    for k in missing:
        print(f"guide.py: warning: {k} is not marked in docs/guide.md", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
