"""Study report: ``railslosh report SWEEP_DIR`` -> the paper's Table 2 and Figures 9-15.

Reads what ``railslosh sweep`` wrote (``sweep.json``, ``cases/<name>/{case.json, summary.json,
scenario.toml, timeseries.nc}``) and writes into ``--out`` (default ``SWEEP_DIR/report``):

- ``table2.md`` / ``table2.csv``: fill, liquid mass, max braking deceleration, stopping
  distance and time of every case, beside the paper's Table 2 where the fill matches;
- ``viscosity.md`` / ``viscosity.csv``: cases that differ only in ``liquid.viscosity``;
- ``fig09_centroid.png`` (CG_x, CG_z), ``fig10_speed.png``, ``fig12_slosh_loads.png`` (F_x, M_y),
  ``fig13_carbody.png`` (z_c, theta_c, phi_c), ``fig14_viscosity.png``,
  ``fig15_stopping_distance.png``;
- for a sweep over ``liquid.fill`` (at least 3 fills): ``fill_map.md`` / ``fill_map.csv`` and
  ``fig16_fill_map.png``, the fill-level safety map (``fillmap``);
- ``report.md`` linking all of them.

Figures 9, 10, 12 and 13 show the grid cases along ``liquid.fill`` with every other swept key
at its first value (the paper's water cases); Figure 10 adds the explicit cases, dashed.
"""

from __future__ import annotations

import csv
import io
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .errors import ScenarioError
from .scenario import Scenario, load_scenario
from .summary import check_summary, header

#: the paper's Table 2 and stopping times (section 5.1), by fill
PAPER_TABLE2: dict[float, dict[str, float]] = {
    0.3: {"liquid_mass_kg": 19481.0, "max_deceleration_m_s2": 0.64, "stopping_distance_m": 27.5,
          "stopping_time_s": 10.4},
    0.5: {"liquid_mass_kg": 32416.0, "max_deceleration_m_s2": 0.49, "stopping_distance_m": 37.4,
          "stopping_time_s": 14.2},
    0.7: {"liquid_mass_kg": 45351.0, "max_deceleration_m_s2": 0.37, "stopping_distance_m": 47.0,
          "stopping_time_s": 18.0},
}
_MODEL_LABEL = {"none": "empty wagon", "rigid": "rigid cargo"}


@dataclass
class CaseData:
    """One case of a sweep directory, as the report sees it."""

    name: str
    kind: str
    overrides: dict[str, Any]
    status: str
    folder: Path
    summary: dict
    scenario: Scenario
    _ds: Any = field(default=None, repr=False)

    @property
    def model(self) -> str:
        return self.scenario.slosh.model

    @property
    def fill(self) -> float:
        """Liquid fill; 0 for the empty wagon."""
        return 0.0 if self.model == "none" else self.scenario.liquid.fill

    def ds(self) -> Any:
        """The case's time series (loaded once)."""
        if self._ds is None:
            import xarray as xr

            try:
                self._ds = xr.load_dataset(self.folder / "timeseries.nc", engine="h5netcdf")
            except Exception as exc:  # truncated or foreign: h5py and xarray raise several kinds
                raise ScenarioError("SWEEP_DIR", str(self.folder.parent.parent),
                                    f"case '{self.name}': timeseries.nc cannot be read ({type(exc).__name__}); delete "
                                    "the case's folder and re-run the sweep (it resumes)") from None
        return self._ds


@dataclass
class Sweep:
    """A sweep directory: its grid, the cases with results, the names of those without."""

    path: Path
    name: str
    grid: dict[str, list]
    cases: list[CaseData]
    missing: list[str]


def load_sweep(path: str | Path) -> Sweep:
    """Read a sweep directory written by ``railslosh sweep``."""
    p = Path(path)
    meta_path = p / "sweep.json"
    if not meta_path.is_file():
        raise ScenarioError("SWEEP_DIR", str(p), "no sweep.json here: not a sweep directory "
                            "(run 'railslosh sweep STUDY.toml --out DIR' first)")
    meta = _sweep_json(meta_path)
    cases, missing = [], []
    for c in meta["cases"]:
        folder = p / c.get("dir", f"cases/{c['name']}")
        s = folder / "summary.json"
        if not (s.is_file() and (folder / "timeseries.nc").is_file()):
            missing.append(c["name"])
            continue
        try:
            summary = json.loads(s.read_text(encoding="utf-8"))
        except (OSError, ValueError):  # a damaged summary: the case has no usable results
            missing.append(c["name"])
            continue
        bad = check_summary(summary)
        if bad is not None:
            raise ScenarioError("SWEEP_DIR", str(p), f"case '{c['name']}': summary.json is damaged ({bad}); "
                                "delete the case's folder and re-run the sweep (it resumes)")
        cases.append(CaseData(c["name"], c.get("kind", "case"), c.get("overrides", {}),
                              c.get("status", ""), folder, summary, load_scenario(folder / "scenario.toml")))
    return Sweep(p, meta.get("name", p.name), meta.get("grid", {}), cases, missing)


def _sweep_json(path: Path) -> dict:
    """sweep.json, checked: a dict with a list of cases, each a dict with a string name (and a
    'dir' below the sweep folder); a damaged or foreign file is a one-line ScenarioError."""
    key, where = "SWEEP_DIR", str(path.parent)
    try:
        meta = json.loads(path.read_bytes().decode("utf-8"))
    except (OSError, ValueError) as exc:  # UnicodeDecodeError and JSONDecodeError are ValueErrors
        why = " ".join(str(exc).split())[:120]
        raise ScenarioError(key, where, f"sweep.json is damaged (not UTF-8 JSON: {why}); "
                            "re-run 'railslosh sweep STUDY.toml --out DIR' to rewrite it") from None
    cases = meta.get("cases") if isinstance(meta, dict) else None
    ok = isinstance(cases, list) and all(
        isinstance(c, dict) and isinstance(c.get("name"), str) and isinstance(c.get("dir", ""), str)
        and "/" not in c["name"] and c["name"] not in ("", ".", "..")
        and ".." not in Path(c.get("dir", "")).parts and not Path(c.get("dir", "")).is_absolute()
        for c in cases)
    if ok:  # the sweep writes each case into cases/<its name>: another folder is another case's results
        names = [c["name"] for c in cases]
        odd = next((c for c in cases if Path(c.get("dir", f"cases/{c['name']}")) != Path("cases") / c["name"]), None)
        if odd is not None or len(set(names)) != len(names):
            what = (f"case '{odd['name']}' points at '{odd['dir']}', not cases/{odd['name']}" if odd is not None
                    else "a case name is listed twice")
            raise ScenarioError(key, where, f"sweep.json is inconsistent ({what}): its results would show under "
                                "the wrong name; re-run 'railslosh sweep STUDY.toml --out DIR'")
    if not ok or not isinstance(meta.get("grid", {}), dict):
        raise ScenarioError(key, where, "sweep.json is not a railslosh sweep index (expected a 'cases' list of "
                            "{name, dir} inside the folder); re-run 'railslosh sweep STUDY.toml --out DIR'")
    return meta


# --------------------------------------------------------------------------- selections


def _pretty(key: str, v: Any) -> str:
    if key == "liquid.viscosity":
        return f"μ = {v:g} Pa s"
    if key == "liquid.fill":
        return f"{100 * v:g} %"
    if key == "slosh.model":
        return _MODEL_LABEL.get(v, str(v))
    return f"{key} = {v}"


def primary_cases(sw: Sweep) -> tuple[list[CaseData], str]:
    """Grid cases along liquid.fill, every other swept key at its first value; and a caption
    naming those fixed values. Without a grid: every case with liquid."""
    grid = [c for c in sw.cases if c.kind == "grid"]
    if not grid:
        return [c for c in sw.cases if c.model != "none"], ""
    fixed = {k: v[0] for k, v in sw.grid.items() if k != "liquid.fill"}
    sel = [c for c in grid if all(c.overrides.get(k) == v for k, v in fixed.items())]
    return sorted(sel, key=lambda c: c.fill), ", ".join(_pretty(k, v) for k, v in fixed.items())


def _line_label(c: CaseData, sw: Sweep) -> str:
    return f"{100 * c.fill:g} %" if "liquid.fill" in sw.grid else c.name


def viscosity_groups(sw: Sweep) -> list[list[CaseData]]:
    """Groups of >= 2 cases whose overrides differ only in liquid.viscosity (by viscosity)."""
    groups: dict[str, list[CaseData]] = {}
    for c in sw.cases:
        rest = {k: v for k, v in c.overrides.items() if k != "liquid.viscosity"}
        groups.setdefault(json.dumps(rest, sort_keys=True, default=str), []).append(c)
    out = []
    for g in groups.values():
        if len({c.scenario.liquid.viscosity for c in g}) >= 2:
            out.append(sorted(g, key=lambda c: c.scenario.liquid.viscosity))
    return sorted(out, key=lambda g: g[0].fill)


def _group_title(g: list[CaseData]) -> str:
    rest = {k: v for k, v in g[0].overrides.items() if k != "liquid.viscosity"}
    return ", ".join(_pretty(k, v) for k, v in rest.items()) or "base"


def _series_label(c: CaseData) -> str:
    parts = [_MODEL_LABEL.get(c.model, c.model)]
    parts += [_pretty(k, v) for k, v in c.overrides.items() if k not in ("liquid.fill", "slosh.model")]
    return ", ".join(parts)


# --------------------------------------------------------------------------- tables


def _brake(sc: Scenario) -> str:
    from .plots import brake_label

    return brake_label(sc.brake.model_dump())


#: the summary keys of Table 2 (the paper's, and ours beside it)
TABLE2_KEYS = ("liquid_mass_kg", "max_deceleration_m_s2", "stopping_distance_m", "stopping_time_s")
TABLE2_COLUMNS = ("case", "slosh model", "fill [%]", *(header(k) for k in TABLE2_KEYS),
                  header("mean_deceleration_m_s2"), "brake", "complete",
                  *(f"paper: {header(k)}" for k in TABLE2_KEYS))


def table2_rows(sw: Sweep) -> list[list[Any]]:
    """Table 2 analogue: one row per case (liquid cases by fill, then the others)."""
    rows = []
    for c in sorted(sw.cases, key=lambda c: (c.kind != "grid", c.fill, c.name)):
        s = c.summary
        ref = PAPER_TABLE2.get(round(c.fill, 6), {}) if c.model != "none" else {}
        rows.append([c.name, c.model, 100 * c.fill, *(s.get(k) for k in TABLE2_KEYS),
                     s.get("mean_deceleration_m_s2"), _brake(c.scenario), s.get("complete"),
                     *(ref.get(k) for k in TABLE2_KEYS)])
    return rows


def viscosity_rows(sw: Sweep) -> list[list[Any]]:
    """Per viscosity group and case: stopping distance, its change and the time-series change
    against the lowest viscosity (mean |Δ CG_x|, mean |Δ F_x| / peak |F_x|)."""
    rows = []
    for g in viscosity_groups(sw):
        ref = g[0]
        t0 = ref.ds()["time"].values
        for c in g:
            d, d0 = c.summary.get("stopping_distance_m"), ref.summary.get("stopping_distance_m")
            t = c.ds()["time"].values
            dcg = np.interp(t0, t, c.ds()["cg_x"].values) - ref.ds()["cg_x"].values
            fx0 = ref.ds()["F_fx"].values
            dfx = np.interp(t0, t, c.ds()["F_fx"].values) - fx0
            peak = float(np.max(np.abs(fx0))) or 1.0
            rows.append([_group_title(g), c.name, c.scenario.liquid.viscosity, d,
                         None if d is None or d0 is None else d - d0,
                         float(np.mean(np.abs(dcg))), 100 * float(np.mean(np.abs(dfx))) / peak])
    return rows


VISCOSITY_COLUMNS = ("group", "case", "viscosity [Pa s]", "stopping distance [m]",
                     "Δ stopping distance [m]", "mean |Δ CG_x| [m]", "mean |Δ F_x| / peak |F_x| [%]")


def _cell(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def _md(columns: tuple[str, ...], rows: list[list[Any]]) -> str:
    out = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    out += ["| " + " | ".join(_cell(v) for v in r) + " |" for r in rows]
    return "\n".join(out) + "\n"


def _csv(columns: tuple[str, ...], rows: list[list[Any]]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    w.writerows([["" if v is None else v for v in r] for r in rows])
    return buf.getvalue()


# --------------------------------------------------------------------------- figures


def _plt() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _time_figure(path: Path, title: str, panels: list[tuple[str, str]],
                 lines: list[tuple[CaseData, str, str]]) -> Path | None:
    """Panels (variable, y label) against time, one line per (case, label, linestyle); None
    (no file) when no case has any of the variables (e.g. the single wagon's outputs of a train)."""
    if not any(var in c.ds() for var, _ in panels for c, _, _ in lines):
        return None
    plt = _plt()
    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 2.8 * len(panels)), sharex=True,
                             squeeze=False)
    for ax, (var, ylabel) in zip(axes[:, 0], panels, strict=True):
        for c, label, ls in lines:
            ds = c.ds()
            if var in ds:
                ax.plot(ds["time"].values, ds[var].values, ls, lw=1.1, label=label)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    if axes[0, 0].get_legend_handles_labels()[0]:
        axes[0, 0].legend(fontsize=8, ncol=2)
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def fig15(sw: Sweep, path: Path) -> Path | None:
    """Stopping distance by loading: groups by fill ('empty' first), one bar per series."""
    cases = [c for c in sw.cases if c.summary.get("stopping_distance_m") is not None]
    if not cases:
        return None
    plt = _plt()
    groups = sorted({c.fill for c in cases})
    series = list(dict.fromkeys(_series_label(c) for c in sorted(cases, key=lambda c: c.kind != "grid")))
    width = 0.8 / len(series)
    fig, ax = plt.subplots(figsize=(max(6.0, 1.6 * len(groups) + 2), 4.2))
    for j, s in enumerate(series):
        xs, ys = [], []
        for i, f in enumerate(groups):
            for c in cases:
                if c.fill == f and _series_label(c) == s:
                    xs.append(i - 0.4 + width * (j + 0.5))
                    ys.append(c.summary["stopping_distance_m"])
        bars = ax.bar(xs, ys, width * 0.95, label=s)
        ax.bar_label(bars, fmt="%.2f", fontsize=7)
    ax.set_xticks(range(len(groups)), ["empty" if f == 0 else f"{100 * f:g} %" for f in groups])
    ax.set_xlabel("filling volume")
    ax.set_ylabel("stopping distance [m]")
    ax.legend(fontsize=8)
    ax.grid(axis="y", alpha=0.3)
    ax.set_title(f"Stopping distance by loading (cf. paper Fig. 15) - {sw.name}", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def fig14(sw: Sweep, path: Path) -> Path | None:
    """Viscosity effect: CG_x and F_x of each viscosity group, one row per group."""
    groups = viscosity_groups(sw)
    if not groups:
        return None
    plt = _plt()
    fig, axes = plt.subplots(len(groups), 2, figsize=(11, 2.9 * len(groups)), squeeze=False)
    for row, g in zip(axes, groups, strict=True):
        for c in g:
            ds = c.ds()
            lab = _pretty("liquid.viscosity", c.scenario.liquid.viscosity)
            row[0].plot(ds["time"].values, ds["cg_x"].values, lw=1.1, label=lab)
            row[1].plot(ds["time"].values, ds["F_fx"].values, lw=1.1, label=lab)
        row[0].set_ylabel("CG_x [m]")
        row[1].set_ylabel("F_x [N]")
        row[0].set_title(_group_title(g), fontsize=9)
        for ax in row:
            ax.grid(alpha=0.3)
        row[0].legend(fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    fig.suptitle("Fluid viscosity effect (cf. paper Fig. 14): a) centroid, b) slosh force",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


# --------------------------------------------------------------------------- report


def write_report(sweep_dir: str | Path, out: str | Path | None = None) -> list[Path]:
    """Write tables, figures and report.md for a sweep directory; return the paths. ``out``
    must not hold a run's or a sweep's results (the report's files would sit among them)."""
    from .io.outdir import refuse_results

    sw = load_sweep(sweep_dir)
    if not sw.cases:
        raise ScenarioError("SWEEP_DIR", str(sweep_dir), "no case has results yet")
    o = Path(out) if out is not None else sw.path / "report"
    if out is not None:
        refuse_results(o, "--out", "a report")
    o.mkdir(parents=True, exist_ok=True)
    paths: list[Path] = []

    def text(name: str, content: str) -> None:
        (o / name).write_text(content)
        paths.append(o / name)

    t2 = table2_rows(sw)
    text("table2.md", _md(TABLE2_COLUMNS, t2))
    text("table2.csv", _csv(TABLE2_COLUMNS, t2))
    vr = viscosity_rows(sw)
    if vr:
        text("viscosity.md", _md(VISCOSITY_COLUMNS, vr))
        text("viscosity.csv", _csv(VISCOSITY_COLUMNS, vr))

    prim, fixed = primary_cases(sw)
    cap = f" ({fixed})" if fixed else ""
    lines = [(c, _line_label(c, sw), "-") for c in prim]
    extra = [(c, c.name, "--") for c in sw.cases if c.kind != "grid"]
    figs: dict[str, Path | None] = {}
    if prim:
        figs["Figure 9: liquid centroid"] = _time_figure(
            o / "fig09_centroid.png", f"Liquid centre of gravity (cf. paper Fig. 9){cap}",
            [("cg_x", "CG_x [m]"), ("cg_z", "CG_z [m], below axis")], lines)
        figs["Figure 12: slosh force and moment"] = _time_figure(
            o / "fig12_slosh_loads.png", f"Liquid force and moment on the tank (cf. Fig. 12){cap}",
            [("F_fx", "F_x [N]"), ("M_fy", "M_y [N m]")], lines)
        figs["Figure 13: car body"] = _time_figure(
            o / "fig13_carbody.png", f"Car body from static equilibrium (cf. Fig. 13){cap}",
            [("z_c", "vertical [m], down"), ("theta_c", "pitch [rad], nose up"),
             ("phi_c", "roll [rad]")], lines)
    if prim or extra:
        figs["Figure 10: wagon speed"] = _time_figure(
            o / "fig10_speed.png", f"Wagon speed (cf. paper Fig. 10){cap}",
            [("v", "speed [m/s]")], lines + extra)
    figs["Figure 14: viscosity effect"] = fig14(sw, o / "fig14_viscosity.png")
    figs["Figure 15: stopping distance by loading"] = fig15(sw, o / "fig15_stopping_distance.png")
    paths += [p for p in figs.values() if p is not None]

    brakes = sorted({_brake(c.scenario) for c in sw.cases})
    md = [f"# Report: {sw.name}", "",
          f"From `{sw.path}`: {len(sw.cases)} case(s) with results"
          + (f"; without results: {', '.join(sw.missing)}" if sw.missing else "") + ".", "",
          f"Brake: {'; '.join(brakes)} (docs/model.md, correction 15: 'wheel' is the literal eq. 8, "
          "2 T_b per wheelset; the paper's own numbers lie closer to 'wheelset').", "",
          "## Table 2: braking deceleration and stopping distance", "",
          "Paper columns: the paper's Table 2 (water, CFD) at the same fill.", "",
          _md(TABLE2_COLUMNS, t2)]
    incomplete = [c.name for c in sw.cases if not c.summary.get("complete")]
    if incomplete:
        md += [f"Incomplete runs (partial results): {', '.join(incomplete)}.", ""]
    if vr:
        md += ["## Viscosity effect", "", "Against the lowest viscosity of each group.", "",
               _md(VISCOSITY_COLUMNS, vr)]
    md += ["## Figures", ""]
    for title, p in figs.items():
        md.append(f"- {title}: " + (f"![{title}]({p.name})" if p is not None else
                                     "not drawn (no case of this sweep has these outputs)"))
    md += _fill_map_section(sw, o, text, paths)
    text("report.md", "\n".join(md) + "\n")
    return paths


def _fill_map_section(sw: Sweep, o: Path, text: Any, paths: list[Path]) -> list[str]:
    """For a sweep over liquid.fill (``fillmap.is_fill_map``): fill_map.md / .csv and
    fig16_fill_map.png; the report's lines for them ([] otherwise)."""
    from . import fillmap

    if not fillmap.is_fill_map(sw):
        return []
    r, cols = fillmap.rows(sw), fillmap.columns(sw)
    text("fill_map.md", _md(cols, r))
    text("fill_map.csv", _csv(cols, r))
    fig = fillmap.figure(sw, o / "fig16_fill_map.png", _plt())
    md = ["", "## Fill-level safety map", "",
          "RID/ADR 4.3.2.2.4: a shell not divided by partitions or surge plates into sections of at most "
          "7,500 l is filled to at least 80 % or at most 20 % (the shaded band is not allowed).", ""]
    if fig is not None:
        paths.append(fig)
        md += [f"![Fill-level safety map]({fig.name})", ""]
    if fillmap.has_twins(sw):
        md += ["Each point beside its frozen-cargo twin (slosh.model = 'rigid': the same mass and centre of mass, "
               "frozen; dashed in the figure) and the increment liquid − frozen: what the sloshing adds.", ""]
    else:
        md += ["No frozen-cargo twins in this sweep: sweep \"slosh.model\" over the liquid model and \"rigid\" "
               "to separate the liquid's effect from the brake's and the train's.", ""]
    return md + [_md(cols, r)]


def cmd_report(args: Any) -> int:
    """``railslosh report``: write the report; exit code."""
    paths = write_report(args.sweep_dir, args.out)
    if not args.quiet:
        print(f"railslosh report: {len(paths)} file(s) in {paths[-1].parent}/ (report.md)")
    return 0


def add_parser(sub: Any) -> None:
    """Add ``railslosh report`` to the CLI's subparsers."""
    p = sub.add_parser("report", help="Table 2 and Figures 9-15 of a sweep directory")
    p.add_argument("sweep_dir", help="directory written by 'railslosh sweep'")
    p.add_argument("--out", help="output directory (default: SWEEP_DIR/report)")
    p.add_argument("--quiet", action="store_true", help="print nothing")
    p.set_defaults(func=cmd_report)
