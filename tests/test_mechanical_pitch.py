"""The mechanical analogue under a pitching tank against the CFD (``slosh.oscillators.forcing``'s
-alpha . (p_n x e) term, docs/slosh-models.md "Rotation").

The default tank at 50 %, pitched about its origin O, theta(t) = 0.01 sin(2 pi 0.5 t) rad, no
translation (a motion table: tilted gravity, pitch rate and pitch acceleration). Measured
(2026-12-25, after 1 s, rms of the difference over the CFD's dynamic rms):

| | F_x | M_y |
|---|---|---|
| the analogue with the rotation forcing | 0.09 | 0.08 |
| without it (commit 01eb9b4) | 2.11 | 0.30 |

(CFD at 6,000 target cells; at 69,936 cells: 0.11 and 0.05 against 2.12 and 0.30.) A flipped
sign of the term, or its absence, fails this test.
"""

from __future__ import annotations

import numpy as np
import pytest

import railslosh
from railslosh.scenario import scenario_from_dict

G = 9.81


def _table(path, end: float) -> None:
    t = np.arange(0.0, end + 1e-9, 0.005)
    w = 2 * np.pi * 0.5
    th = 0.01 * np.sin(w * t)
    z = np.zeros_like(t)
    rate, acc = 0.01 * w * np.cos(w * t), -0.01 * w * w * np.sin(w * t)
    cols = (t, G * np.sin(th), z, G - G * np.cos(th), z, rate, z, z, acc, z)
    with open(path, "w") as fh:
        fh.write("time,ax,ay,az,wx,wy,wz,alphax,alphay,alphaz\n")
        for row in zip(*cols, strict=True):
            fh.write(",".join(f"{v:.12g}" for v in row) + "\n")


@pytest.mark.timeout(300)
def test_the_analogue_follows_the_cfd_under_a_pitching_tank(tmp_path):
    end = 6.0
    _table(tmp_path / "pitch.csv", end)
    out = {}
    for model in ("mechanical", "cfd"):
        sc = scenario_from_dict({"run": {"mode": "prescribed", "end_time": end},
                                 "motion": {"kind": "table", "file": str(tmp_path / "pitch.csv")},
                                 "liquid": {"fill": 0.5}, "slosh": {"model": model, "cells": 6000},
                                 "output": {"figures": False}})
        out[model] = railslosh.simulate(sc).timeseries
    t = out["cfd"]["time"].values
    late = t > 1.0
    for var, bound in (("F_fx", 0.25), ("M_fy", 0.2)):
        ref = out["cfd"][var].values[late]
        mech = out["mechanical"][var].interp(time=t).values[late]
        dyn = np.sqrt(np.mean((ref - ref.mean()) ** 2))
        assert dyn > (500.0 if var == "F_fx" else 1e4)  # the pitch moves the liquid
        assert np.sqrt(np.mean((mech - ref) ** 2)) < bound * dyn, var
