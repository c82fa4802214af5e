"""Sweep studies: the Study / Case model, reading a study TOML, ``--set`` overrides, the grid's
cartesian product and the validation of every case before anything runs.

A study file names a base scenario (``base = "file.toml"``, relative to the study file, and/or
inline tables under ``[scenario]``), a ``[sweep]`` grid of overrides (lists; their cartesian
product is run) and optional ``[[case]]`` explicit cases (a ``name`` plus overrides). See
docs/sweeps.md.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import ScenarioError
from ..scenario import MAX_CASES, MAX_NAME, Scenario, apply_overrides, flatten, read_toml, scenario_from_dict

STUDY_KEYS = ("base", "name", "description", "scenario", "sweep", "case")
_NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._+-]*$")


@dataclass(frozen=True)
class Case:
    """One run of a study: its name, origin ('grid' or 'case'), overrides and scenario."""

    name: str
    kind: str
    overrides: dict[str, Any]
    scenario: Scenario


@dataclass
class Study:
    """A validated study: the resolved cases, the grid (key -> values) and where it came from."""

    path: Path
    name: str
    grid: dict[str, list]
    cases: list[Case]
    description: str = ""

    def override_keys(self) -> list[str]:
        """Every overridden key, grid keys first, in order of appearance."""
        keys = list(self.grid)
        for c in self.cases:
            keys += [k for k in c.overrides if k not in keys]
        return keys


def _deep_merge(a: dict, b: dict) -> dict:
    """``a`` updated recursively by ``b`` (new dict)."""
    out = copy.deepcopy(a)
    for k, v in b.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _deep_merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def _set(data: dict, key: str, value: Any, where: str) -> None:
    node = data
    parts = key.split(".")
    for p in parts[:-1]:
        node = node.setdefault(p, {})
        if not isinstance(node, dict):
            raise ScenarioError(f"{where}: {key}", value, f"'{p}' is not a section")
    node[parts[-1]] = copy.deepcopy(value)


def _fmt_value(v: Any, index: int) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int | float):
        return f"{v:g}"
    if isinstance(v, str):
        return v
    return f"v{index}"


def _grid_names(grid: dict[str, list]) -> list[tuple[str, dict[str, Any]]]:
    """(name, overrides) of every grid point; names like ``fill-0.3_viscosity-0.001``."""
    if not grid:
        return []
    short = [k.rsplit(".", 1)[-1] for k in grid]
    labels = [s if short.count(s) == 1 else k.replace(".", "-") for s, k in zip(short, grid, strict=True)]
    out = []
    for combo in itertools.product(*(list(enumerate(v)) for v in grid.values())):
        parts = [f"{lab}-{_fmt_value(v, i)}" for lab, (i, v) in zip(labels, combo, strict=True)]
        name = re.sub(r"[^A-Za-z0-9._+-]", "-", "_".join(parts))
        if len(name) > MAX_NAME:  # many keys: the folder name's readable start and a digest of the rest
            name = f"{name[:MAX_NAME - 9]}-{hashlib.sha1(name.encode()).hexdigest()[:8]}"
        out.append((name, {k: v for k, (_, v) in zip(grid, combo, strict=True)}))
    return out


def _check_runnable(sc: Scenario, where: str) -> None:
    """What ``railslosh run`` checks before running (``build.plan``), the error naming the case."""
    from ..build import plan

    try:
        plan(sc)
    except ScenarioError as exc:
        raise ScenarioError(f"{where}: {exc.key}", exc.value, exc.allowed) from None


#: scenario keys a tank-wagon entry of a train can override with its own value
_VEHICLE_OVERRIDES = {"liquid.fill": "fill", "liquid.density": "density", "liquid.viscosity": "viscosity",
                      "slosh.model": "slosh_model"}


def _check_not_hidden(sc: Scenario, overrides: dict, where: str) -> None:
    """A case's key that every tank wagon of its train overrides would change nothing (a fill
    map would label identical runs with different fills): refused, naming the entry."""
    if sc.train.vehicles is None:
        return
    wagons = [(i, v) for i, v in enumerate(sc.train.vehicles) if v.kind == "tank_wagon"]
    for key, field in _VEHICLE_OVERRIDES.items():
        if key in overrides and wagons and all(getattr(v, field) is not None for _, v in wagons):
            i, v = wagons[0]
            raise ScenarioError(f"{where}: {key}", overrides[key],
                                f"changes nothing: train.vehicles[{i}].{field} = {getattr(v, field)!r} (and every "
                                f"tank wagon's {field}) overrides it; remove the vehicles' {field} to sweep it")


def study_from_dict(raw: dict, path: Path, overrides: list[str] | None = None) -> Study:
    """Resolve and validate a study (``raw``: the parsed study TOML, ``path``: its file)."""
    for k in raw:
        if k not in STUDY_KEYS:
            raise ScenarioError(k, raw[k], f"unknown study setting; allowed: {', '.join(STUDY_KEYS)}")
    data: dict = {}
    if "base" in raw:
        if not isinstance(raw["base"], str):
            raise ScenarioError("base", raw["base"], "expected a file name (relative to the study)")
        data = read_toml(path.parent / raw["base"], "base")
    inline = raw.get("scenario", {})
    if not isinstance(inline, dict):
        raise ScenarioError("scenario", inline, "expected scenario tables, e.g. [scenario.liquid]")
    data = _deep_merge(data, inline)
    apply_overrides(data, overrides)

    sweep = raw.get("sweep", {})
    if not isinstance(sweep, dict):
        raise ScenarioError("sweep", sweep, 'expected a table of lists, e.g. "liquid.fill" = [0.3, 0.5]')
    grid = flatten(sweep, where="sweep.")
    for k, v in grid.items():
        if not isinstance(v, list) or not v:
            raise ScenarioError(f"sweep.{k}", v, "expected a non-empty list of values")
    size = math.prod(len(v) for v in grid.values()) if grid else 0
    explicit = raw.get("case", [])
    if size + (len(explicit) if isinstance(explicit, list) else 0) > MAX_CASES:
        raise ScenarioError("sweep", " x ".join(str(len(v)) for v in grid.values()) or len(explicit),
                            f"gives {size + (len(explicit) if isinstance(explicit, list) else 0):,} cases; a study "
                            f"runs at most {MAX_CASES:,} (split it into several)")
    specs: list[tuple[str, str, dict]] = [(n, "grid", o) for n, o in _grid_names(grid)]
    if not isinstance(explicit, list) or not all(isinstance(c, dict) for c in explicit):
        raise ScenarioError("case", explicit, "expected [[case]] tables")
    for i, c in enumerate(explicit):
        name = c.get("name")
        if not isinstance(name, str) or not _NAME_RE.match(name) or len(name) > MAX_NAME:
            raise ScenarioError(f"case[{i}].name", name if not isinstance(name, str) else name[:60] + "...",
                                f"required: letters, digits and . _ + - (it names a directory), at most {MAX_NAME} "
                                "characters")
        specs.append((name, "case", flatten({k: v for k, v in c.items() if k != "name"}, where=f"case[{i}].")))
    if not specs:
        specs.append(("base", "case", {}))
    seen: set[str] = set()
    cases = []
    for name, kind, ov in specs:
        if name in seen:
            raise ScenarioError(f"case '{name}'", name, "duplicate case name")
        seen.add(name)
        where = f"case '{name}'"
        d = copy.deepcopy(data)
        for k, v in ov.items():
            _set(d, k, v, where)
        try:
            sc = scenario_from_dict(d)
        except ScenarioError as exc:
            raise ScenarioError(f"{where}: {exc.key}", exc.value, exc.allowed) from None
        _check_runnable(sc, where)
        _check_not_hidden(sc, ov, where)
        cases.append(Case(name, kind, ov, sc))
    return Study(path, _study_name(raw, path), grid, cases, str(raw.get("description", "")))


def _study_name(raw: dict, path: Path) -> str:
    """The study's name (it names ``runs/<name>``): one plain folder name, never a path -- no
    '/', no leading '.', so neither '..' nor an absolute path; the file's stem by default
    (other characters there become '-')."""
    if "name" not in raw:
        return re.sub(r"[^A-Za-z0-9._+-]", "-", path.stem).lstrip(".-") or "study"
    name = raw["name"]
    if not isinstance(name, str) or not _NAME_RE.match(name) or len(name) > MAX_NAME:
        raise ScenarioError("name", name, "the study's name names its folder runs/<name>: letters, digits and "
                            f". _ + - (not first), at most {MAX_NAME} characters; no '/' or '..'")
    return name


def load_study(path: str | Path, overrides: list[str] | None = None) -> Study:
    """Read and validate a study file; ``overrides`` (``--set``) change the base scenario."""
    p = Path(path)
    return study_from_dict(read_toml(p, "STUDY"), p, overrides)
