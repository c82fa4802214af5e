"""OpenFOAM (v1912, openfoam.com) file formats for ``railslosh export openfoam`` and
``railslosh compare``: dictionary headers, the tank's walls as an ASCII STL with one solid per
wall part, the ``tabulated6DoFAcceleration`` table of ``tabulatedAccelerationSource``, and the
``forces`` function object's ``force.dat`` / ``moment.dat`` read back.

Case axes (docs/openfoam.md): the tank frame turned by 180° about x, as the field files
(docs/conventions.md): x forward, y to the **left**, z **up**, origin at the tank origin O.
A vector or pseudo-vector v of the tank frame is ``CASE_AXES * v`` in the case and back
(the turn is proper, det = +1, so angular velocities and moments turn as vectors do).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np

from .atomic import atomic_text

#: tank axes (x forward, y right, z down) -> case axes (x forward, y left, z up), and back
CASE_AXES = np.array([1.0, -1.0, -1.0])

BANNER = ("/*--------------------------------*- C++ -*----------------------------------*\\\n"
          "  written by railslosh export openfoam for OpenFOAM v1912 (www.openfoam.com)\n"
          "\\*---------------------------------------------------------------------------*/\n")


def foam_header(cls: str, obj: str, location: str | None = None) -> str:
    """The ``FoamFile`` header every OpenFOAM dictionary starts with (OpenFOAM User Guide,
    section 4.2.2 'Basic input/output file format')."""
    loc = f"    location    \"{location}\";\n" if location else ""
    return (BANNER + "FoamFile\n{\n    version     2.0;\n    format      ascii;\n"
            f"    class       {cls};\n{loc}    object      {obj};\n}}\n\n")


def write_dict(case: Path, rel: str, body: str, cls: str = "dictionary") -> Path:
    """Write ``case/rel`` (e.g. ``system/controlDict``) as a dictionary of class ``cls`` with
    its header; atomically (io/atomic.py)."""
    path = case / rel
    path.parent.mkdir(parents=True, exist_ok=True)
    parent = Path(rel).parent.as_posix()
    return atomic_text(path, foam_header(cls, path.name, parent if parent != "." else None) + body.lstrip("\n"))


def vec(v) -> str:
    """An OpenFOAM vector ``(x y z)``, 12 significant digits."""
    return "(" + " ".join(f"{float(c) + 0.0:.12g}" for c in v) + ")"


def clean_surface(points: np.ndarray, tris: np.ndarray, part: np.ndarray,
                  tol: float = 1e-9) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The triangulation with points closer than ``tol`` (m, on a grid of that size) merged and
    the triangles that then repeat a vertex (zero area) dropped: a ring of points given twice
    (the knuckle/crown junction of a torispherical head) would leave slivers whose normals
    snappyHexMesh cannot snap to."""
    key = np.round(np.asarray(points, float) / tol).astype(np.int64)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    t = inverse.reshape(-1)[np.asarray(tris)]
    ok = (t[:, 0] != t[:, 1]) & (t[:, 1] != t[:, 2]) & (t[:, 0] != t[:, 2])
    return np.asarray(points, float)[first], t[ok], np.asarray(part)[ok]


def stl_text(points: np.ndarray, tris: np.ndarray, part: np.ndarray, names: list[str]) -> str:
    """ASCII STL of the triangles ``tris`` (M, 3) of ``points`` (N, 3), one ``solid`` per part
    (``part`` (M,) indexes ``names``): snappyHexMesh reads each solid as a region of the surface
    (OpenFOAM User Guide, section 5.4 'Mesh generation with snappyHexMesh'). Facet normals from
    the vertex order (right-hand rule)."""
    out = []
    for k, name in enumerate(names):
        sel = tris[part == k]
        if not len(sel):
            continue
        out.append(f"solid {name}")
        a, b, c = points[sel[:, 0]], points[sel[:, 1]], points[sel[:, 2]]
        n = np.cross(b - a, c - a)
        n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
        for i in range(len(sel)):
            out.append(" facet normal {:.9g} {:.9g} {:.9g}\n  outer loop".format(*(n[i] + 0.0)))
            for p in (a[i], b[i], c[i]):
                out.append("   vertex {:.12g} {:.12g} {:.12g}".format(*(p + 0.0)))
            out.append("  endloop\n endfacet")
        out.append(f"endsolid {name}")
    return "\n".join(out) + "\n"


def acceleration_table(rows: np.ndarray) -> str:
    """The ``timeDataFileName`` file of ``tabulatedAccelerationSource`` (class
    ``tabulated6DoFAcceleration``): a list of ``(t ((a) (omega) (domega/dt)))``, here from
    motion-table rows (time, ax, ay, az, wx, wy, wz, alphax, alphay, alphaz) in **tank** axes,
    turned into case axes (``CASE_AXES``). OpenFOAM subtracts ``a`` from ``g`` and adds the
    Coriolis, centrifugal and angular-acceleration terms about the case origin (its
    ``tabulatedAccelerationSourceTemplates.C``)."""
    lines = [f"{len(rows)}", "("]
    for r in np.asarray(rows, float):
        a, w, al = (CASE_AXES * r[1:4], CASE_AXES * r[4:7], CASE_AXES * r[7:10])
        lines.append(f"({r[0]:.12g} ({vec(a)} {vec(w)} {vec(al)}))")
    return "\n".join(lines + [")", ""])


def parse_acceleration_table(text: str) -> np.ndarray:
    """Rows (time, a, omega, domega/dt) in case axes of an ``acceleration_table`` text (for checks)."""
    body = text.split("(", 1)[1].rsplit(")", 1)[0]
    nums = [float(x) for x in re.sub(r"[()]", " ", body).split()]
    return np.array(nums).reshape(-1, 10)


_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def _read_dat(path: Path) -> np.ndarray:
    """The rows of a ``forces`` output file (``force.dat`` / ``moment.dat``): time, then total,
    pressure and viscous (x, y, z), in v1912's layout ``t (total) (pressure) (viscous)`` or with
    the vectors as plain columns; ``#`` lines are comments."""
    rows = []
    for line in path.read_text(encoding="utf-8", errors="replace").splitlines():
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        v = [float(x) for x in _NUMBER.findall(s)]
        if len(v) >= 10:
            rows.append(v[:10])
    return np.array(rows).reshape(-1, 10)


def forces_files(case: Path) -> list[Path]:
    """The ``force.dat`` files of a case's ``forces`` function objects
    (``postProcessing/<name>/<start time>/force.dat``), one function object (the first name in
    sorted order), by start time."""
    found = sorted(p for p in (case / "postProcessing").glob("*/*/force.dat") if p.is_file())
    if not found:
        return []
    name = found[0].parent.parent.name
    mine = [p for p in found if p.parent.parent.name == name]

    def start(p: Path) -> float:
        try:
            return float(p.parent.name)
        except ValueError:
            return float("inf")

    return sorted(mine, key=start)


def read_forces(case: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t (n,), total force (n, 3), total moment (n, 3)) of the fluid on the walls from a case's
    ``forces`` output, in **case** axes (``CASE_AXES`` turns them into tank axes). A restart's
    later start-time folder replaces the earlier rows from its first time on; a moment file
    that is missing or shorter gives NaN moments."""
    t_all, f_all, m_all = np.zeros(0), np.zeros((0, 3)), np.zeros((0, 3))
    for fp in forces_files(case):
        f = _read_dat(fp)
        mp = fp.with_name("moment.dat")
        m = _read_dat(mp) if mp.is_file() else np.zeros((0, 10))
        mom = np.full((len(f), 3), np.nan)
        if len(m) == len(f) and np.array_equal(m[:, 0], f[:, 0]):
            mom = m[:, 1:4]
        if not len(f):
            continue
        keep = t_all < f[0, 0]
        t_all = np.concatenate([t_all[keep], f[:, 0]])
        f_all = np.vstack([f_all[keep], f[:, 1:4]])
        m_all = np.vstack([m_all[keep], mom])
    return t_all, f_all, m_all


def execution_time(log: Path) -> float | None:
    """The last ``ClockTime = X s`` of a solver log (wall-clock seconds), None without one."""
    if not log.is_file():
        return None
    hits = re.findall(r"ClockTime = ([0-9.eE+-]+) s", log.read_text(encoding="utf-8", errors="replace"))
    return float(hits[-1]) if hits else None


def window_means(t: np.ndarray, f: np.ndarray, width: float) -> tuple[np.ndarray, np.ndarray]:
    """Means of a step-wise signal over windows ``((k-1) width, k width]``, k = 1 .. the last
    whole window: a row's value holds over (its previous row's time, its time], as a solver
    that writes after each time step gives it. ``f`` (n,) or (n, m); (window ends, means)."""
    t = np.asarray(t, float)
    f = np.asarray(f, float)
    n = int(np.floor(t[-1] / width + 1e-9))
    edges = width * np.arange(n + 1)
    tt = np.concatenate([[0.0], t])
    flat = f.reshape(len(t), -1)
    cum = np.vstack([np.zeros((1, flat.shape[1])), np.cumsum(flat * np.diff(tt)[:, None], axis=0)])
    integral = np.column_stack([np.interp(edges, tt, cum[:, j]) for j in range(flat.shape[1])])
    means = np.diff(integral, axis=0) / width
    return edges[1:], means.reshape((n,) + f.shape[1:])


def read_case(case: Path) -> tuple[dict, Any]:
    """(summary, Dataset) of an OpenFOAM case's ``forces`` output, as ``railslosh compare`` shows
    a run: ``F_fx .. F_fz``, ``M_fx .. M_fz`` in tank axes (``CASE_AXES``; the fluid's force on
    the walls is the liquid's (and gas's) on the tank, weight included, as railslosh's), as
    means over the exported run's output interval (``railslosh_case.json``; without it, the
    rows as written), with the first row's value at t = 0. The summary holds what the case
    has: its peak |F_x| and |M_y| of those means, the fill, liquid mass and end time, the
    solver's wall time (``log.interFoam``); the rest is null."""
    import json

    import xarray as xr

    t, f, m = read_forces(case)
    meta: dict = {}
    if (case / "railslosh_case.json").is_file():
        try:
            meta = json.loads((case / "railslosh_case.json").read_text(encoding="utf-8"))
        except ValueError:
            meta = {}
    loads = np.column_stack([CASE_AXES * f, CASE_AXES * m])
    width = meta.get("sample_interval_s")
    if isinstance(width, int | float) and width > 0 and len(t) and t[-1] >= width:
        tw, lw = window_means(t, loads, float(width))
        t, loads = np.concatenate([[0.0], tw]), np.vstack([loads[:1], lw])
    names = ("F_fx", "F_fy", "F_fz", "M_fx", "M_fy", "M_fz")
    ds = xr.Dataset({n: ("time", loads[:, i], {"units": "N" if n[0] == "F" else "N m"})
                     for i, n in enumerate(names)}, coords={"time": ("time", t, {"units": "s"})})
    ds.attrs.update(title="OpenFOAM forces read by railslosh", source=str(case))
    end = meta.get("end_time_s")

    def peak(x: np.ndarray) -> float | None:
        x = x[np.isfinite(x)]
        return float(np.max(np.abs(x))) if len(x) else None

    summary = {"slosh_model": "interFoam", "mode": "prescribed", "fill": meta.get("fill"),
               "liquid_mass_kg": meta.get("liquid_mass_kg"), "end_time_s": float(t[-1]) if len(t) else None,
               "complete": bool(len(t) and isinstance(end, int | float) and t[-1] >= end * (1 - 1e-6)),
               "max_abs_slosh_force_x_N": peak(loads[:, 0]), "max_abs_slosh_moment_y_Nm": peak(loads[:, 4]),
               "wall_time_s": execution_time(case / "log.interFoam")}
    return summary, ds
