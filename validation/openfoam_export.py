"""railslosh's CFD against interFoam in the 3-D tank: a run exported by ``railslosh export openfoam``.

The check of issue #28 item 5 (and #26 item 4 at 95 % fill): a railslosh run of the paper's
coupled case (``examples/paper.toml``: the wagon braking from 5 m/s, the liquid by the CFD at
``--cells``, ``--end`` seconds, ``output.motion_table = true``), exported as an interFoam case
(the same tank, fill, liquid and tank motion: docs/openfoam.md), run with OpenFOAM v1912's
``Allrun`` on one core, and its ``forces`` read back by ``railslosh compare``'s reader
(tank axes). This is one-way: interFoam's liquid sees the coupled run's tank motion, and its
loads do not act back on the wagon.

Prints, for both: the largest |F_x| of the 0.01 s means (what railslosh reports per exchange
step) and of the 0.1 s means, in N and over m_f a (m_f the liquid mass, a the run's mean
deceleration), with its time; the RMS difference of the 0.1 s means over the run over m_f a;
the weight check (F_z at rest over m_f g); the wall-clock times. Not a test: it needs OpenFOAM
(``apt-get install openfoam``) and minutes.

    python validation/openfoam_export.py [--fill 0.5] [--end 8] [--cells 10000] [--foam-cells N]
        [--gas void|air] [--work /tmp/ofexport] [--reuse]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from railslosh.compare import _read_run
from railslosh.export_openfoam import export_openfoam
from railslosh.io.openfoam import window_means

BASHRC = os.environ.get("OPENFOAM_BASHRC", "/usr/share/openfoam/etc/bashrc")


def rail_run(out: Path, fill: float, end: float, cells: int, gas: str) -> float:
    """The railslosh run (``railslosh run``, one Numba thread); its wall-clock seconds."""
    cmd = [sys.executable, "-m", "railslosh.cli", "run", "examples/paper.toml", "--out", str(out), "--overwrite",
           "--quiet", "--set", f"liquid.fill={fill}", "--set", f"run.end_time={end}", "--set", f"slosh.cells={cells}",
           "--set", f"slosh.gas={gas}", "--set", "output.motion_table=true", "--set", "output.figures=false"]
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, env={**os.environ, "NUMBA_NUM_THREADS": "1"})
    return time.perf_counter() - t0


def foam_run(case: Path) -> float:
    """The case's Allrun (one core); its wall-clock seconds."""
    t0 = time.perf_counter()
    r = subprocess.run(["bash", "-c", f". {BASHRC} >/dev/null 2>&1; ./Allrun"], cwd=case)
    if r.returncode:
        raise SystemExit(f"Allrun failed (exit {r.returncode}); see the logs in {case}")
    return time.perf_counter() - t0


def series(path: Path) -> tuple[dict, np.ndarray, np.ndarray, np.ndarray]:
    """(summary, t, F_x, F_z) of a run or an exported case, as railslosh compare reads them."""
    summary, ds = _read_run(path)
    return summary, ds["time"].values, ds["F_fx"].values, ds["F_fz"].values


def peaks(t: np.ndarray, f: np.ndarray) -> list[tuple[float, float]]:
    """(largest |mean|, its time) of the 0.01 s means (the samples after t = 0, each the mean
    over the step before it) and of the 0.1 s means."""
    out = []
    for width in (0.01, 0.1):
        tw, fw = window_means(t[1:], f[1:], width)
        k = int(np.argmax(np.abs(fw)))
        out.append((float(abs(fw[k])), float(tw[k])))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fill", type=float, default=0.5)
    ap.add_argument("--end", type=float, default=8.0)
    ap.add_argument("--cells", type=int, default=10000, help="railslosh slosh.cells")
    ap.add_argument("--foam-cells", type=int, default=None, help="export --cells (default: the run's)")
    ap.add_argument("--gas", default="void", choices=["void", "air"])
    ap.add_argument("--work", default="/tmp/ofexport")
    ap.add_argument("--reuse", action="store_true", help="reuse the run and the case's results in --work")
    a = ap.parse_args()
    work = Path(a.work)
    run, case = work / "run", work / "case"
    t_rail = t_foam = float("nan")
    if not (a.reuse and (run / "summary.json").is_file()):
        t_rail = rail_run(run, a.fill, a.end, a.cells, a.gas)
    if not (a.reuse and (case / "log.interFoam").is_file()):
        export_openfoam(run, case, cells=a.foam_cells, overwrite=True)
        t_foam = foam_run(case)
    meta = json.loads((case / "railslosh_case.json").read_text())
    s_r, t_r, fx_r, fz_r = series(run)
    s_f, t_f, fx_f, fz_f = series(case)
    m_f, g = s_r["liquid_mass_kg"], meta["gravity"]
    v = _read_run(run)[1]["v"].values
    acc = float(v[0] - v[-1]) / float(t_r[-1])  # the mean deceleration over the run
    n = meta["background_cells"]
    print(f"paper tank, fill {a.fill:.0%}, gas {a.gas}, coupled braking from 5 m/s, {a.end:g} s; m_f = {m_f:.0f} kg, "
          f"a = {acc:.4f} m/s^2 (the run's mean deceleration), m_f a = {m_f * acc:.0f} N")
    print(f"railslosh CFD {s_r.get('cells')} cells (slosh.cells {a.cells}); interFoam background "
          f"{n[0]}x{n[1]}x{n[2]}, {_cells(case)} cells after snappyHexMesh")
    print("solver       peak |F_x| 0.01 s mean  at t s   0.1 s mean  at t s   (N; / m_f a)   F_z(0)/(m_f g)  wall s")
    for name, t, fx, fz, wall in (("railslosh", t_r, fx_r, fz_r, t_rail), ("interFoam", t_f, fx_f, fz_f, t_foam)):
        (p1, t1), (p2, t2) = peaks(t, fx)
        print(f"{name:12s} {p1:10.0f} ({p1 / (m_f * acc):.3f})  {t1:6.2f}  {p2:9.0f} ({p2 / (m_f * acc):.3f})  "
              f"{t2:6.2f}   {fz[0] / (m_f * g):14.4f}  {wall:7.0f}")
    _, mr = window_means(t_r[1:], fx_r[1:], 0.1)
    _, mf = window_means(t_f[1:], fx_f[1:], 0.1)
    k = min(len(mr), len(mf))
    rms = float(np.sqrt(np.mean((mr[:k] - mf[:k]) ** 2)))
    print(f"RMS difference of the 0.1 s means of F_x over {k / 10:g} s: {rms:.0f} N = {rms / (m_f * acc):.4f} m_f a")
    print(f"interFoam solver wall time (log.interFoam ClockTime): {s_f.get('wall_time_s')} s; railslosh time loop "
          f"{s_r.get('wall_time_s'):.1f} s, set-up {s_r.get('setup_time_s'):.1f} s")


def _cells(case: Path) -> str:
    log = case / "log.checkMesh"
    for line in log.read_text().splitlines() if log.is_file() else []:
        if line.strip().startswith("cells:"):
            return line.split()[-1]
    return "?"


if __name__ == "__main__":
    main()
