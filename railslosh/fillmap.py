"""The fill-level safety map of a sweep over ``liquid.fill`` (``railslosh report``).

RID/ADR 4.3.2.2.4 requires that shells carrying liquids which are not divided by partitions or
surge plates into sections of at most 7,500 litres be filled to at least 80 % or at most 20 %
of their capacity (liquids of kinematic viscosity at 20 °C of 2,680 mm²/s or more excepted).
The map shows, against the fill, the three quantities behind that rule: the peak in-train
compression (a train; absent for a single wagon), the peak wheel unloading and the stopping
distance, one line per combination of the study's other swept keys (brake position, baffles,
...), with the band 20 % < fill < 80 % shaded.

A sweep is a fill map when its grid sweeps ``liquid.fill`` over at least
:data:`MIN_FILLS` values. Summary keys used (``summary.SUMMARY``): ``max_coupler_compression_N``,
``max_wheel_unloading_ratio``, ``train_stopping_distance_m`` where present, else
``stopping_distance_m``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from .summary import RISE_LIMIT  # beyond it a point is drawn hollow (the analogue's linear range left)

#: the RID/ADR band in which an undivided shell may not be filled (fractions of capacity)
RID_BAND = (0.2, 0.8)
#: fewer swept fills than this and the sweep is no fill map
MIN_FILLS = 3
COLUMNS = ("group", "fill [%]", "RID/ADR (undivided shell)", "stopping distance [m]",
           "max wheel unloading [1]", "max coupler compression [kN]", "at coupling",
           "max coupler tension [kN]", "surface rise [1]", "complete")

#: (summary key, panel label, scale) of the figure's panels, top to bottom
PANELS = (("max_coupler_compression_N", "peak in-train compression [kN]", 1e-3),
          ("max_wheel_unloading_ratio", "peak wheel unloading (P0 - P)/P0 [1]", 1.0),
          ("stopping_distance", "stopping distance [m]", 1.0))


def is_fill_map(sw: Any) -> bool:
    """Whether a sweep (``report.Sweep``) sweeps liquid.fill over at least MIN_FILLS values."""
    return len(sw.grid.get("liquid.fill", [])) >= MIN_FILLS


def rule(fill: float) -> str:
    """'allowed' outside the RID/ADR band (fill <= 20 % or >= 80 %), else 'not allowed'."""
    lo, hi = RID_BAND
    return "allowed" if fill <= lo + 1e-12 or fill >= hi - 1e-12 else "not allowed"


def groups(sw: Any) -> dict[str, list]:
    """The grid cases by the values of the other swept keys (a label each), sorted by fill."""
    out: dict[str, list] = {}
    others = [k for k in sw.grid if k != "liquid.fill"]
    for c in sorted((c for c in sw.cases if c.kind == "grid"), key=lambda c: c.fill):
        label = ", ".join(_label(k, c.overrides.get(k)) for k in others) or "base"
        out.setdefault(label, []).append(c)
    return out


def _label(key: str, v: Any) -> str:
    """A short label of one swept value (baffles by their number)."""
    if key == "tank.baffles":
        return f"{len(v)} baffles" if v else "no baffles"
    if key == "brake.position":
        return f"position {v}"
    return f"{key} = {json.dumps(v, default=str)}"


def value(summary: dict, key: str) -> float | None:
    """A summary figure; ``stopping_distance``: the train's where the run is a train."""
    if key == "stopping_distance":
        v = summary.get("train_stopping_distance_m")
        return v if v is not None else summary.get("stopping_distance_m")
    return summary.get(key)


def rows(sw: Any) -> list[list[Any]]:
    """One row per grid case, by group and fill (the columns of :data:`COLUMNS`)."""
    out = []
    for label, cases in groups(sw).items():
        for c in cases:
            s = c.summary
            comp, ten = s.get("max_coupler_compression_N"), s.get("max_coupler_tension_N")
            out.append([label, 100.0 * c.fill, rule(c.fill), value(s, "stopping_distance"),
                        s.get("max_wheel_unloading_ratio"), None if comp is None else comp * 1e-3,
                        s.get("max_coupler_compression_coupling"), None if ten is None else ten * 1e-3,
                        s.get("max_surface_rise_ratio"), s.get("complete")])
    return out


def figure(sw: Any, path: Path, plt: Any) -> Path | None:
    """The map: a panel per quantity present in the summaries, against fill, one line per group,
    the RID/ADR band shaded (incomplete runs left out: the table lists them; a run whose
    mechanical analogue left its linear range drawn hollow); None when no panel has data."""
    gs = groups(sw)
    panels = [p for p in PANELS if any(value(c.summary, p[0]) is not None for g in gs.values() for c in g)]
    if not panels:
        return None
    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 2.9 * len(panels)), sharex=True, squeeze=False)
    for ax, (key, ylabel, scale) in zip(axes[:, 0], panels, strict=True):
        ax.axvspan(100 * RID_BAND[0], 100 * RID_BAND[1], color="0.85", zorder=0,
                   label="RID/ADR 4.3.2.2.4: not allowed in an undivided shell")
        for label, cases in gs.items():
            done = [c for c in cases if c.summary.get("complete") and value(c.summary, key) is not None]
            if not done:
                continue
            line, = ax.plot([100 * c.fill for c in done], [value(c.summary, key) * scale for c in done], "o-",
                            ms=3, lw=1.2, label=label)
            out = [c for c in done if (c.summary.get("max_surface_rise_ratio") or 0.0) > RISE_LIMIT]
            if out:  # outside the mechanical analogue's linear range: hollow markers
                ax.plot([100 * c.fill for c in out], [value(c.summary, key) * scale for c in out], "o", ms=6,
                        mfc="white", mec=line.get_color(), zorder=3)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    axes[-1, 0].set_xlim(0.0, 100.0)
    axes[-1, 0].set_xlabel("fill [% of the tank's volume]")
    fig.suptitle(f"Fill-level safety map: {sw.name}", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
