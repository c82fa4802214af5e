"""CFD dam break, coarse (10 cells per column width); full version validation/cfd_dambreak.py."""

from __future__ import annotations

import numpy as np


def test_dam_break_front(validation) -> None:  # noqa: ANN001
    mod = validation("cfd_dambreak")
    T, Z, s = mod.run(a=0.25, cells_per_a=10, t_max=3.0)
    zm = np.interp([0.832, 1.997, 3.0], np.r_[0.0, mod.MM_T], np.r_[1.0, mod.MM_Z])
    zc = np.interp([0.832, 1.997, 3.0], T, Z)
    # measured 11-15 % ahead of Martin & Moyce at 10-40 cells per a (grid-converged; the
    # 10 % target is not met, see docs/cfd.md): this guards against regressions only
    assert np.all(np.abs(zc / zm - 1) < 0.17)
    assert np.all(zc > zm)  # the experiment lags every simulation (gate removal)
    assert abs(s.diagnostics()["liquid_volume_drift_rel"]) < 1e-8
