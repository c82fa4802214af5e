"""CFD first longitudinal mode of the paper's cylinder against the linear modal analysis.

Coarse version (6,000 target cells, two periods) of validation/cfd_cylinder_longitudinal.py;
the issue asks for 3 %.
"""

from __future__ import annotations

import pytest


@pytest.mark.parametrize("fill", [0.3, 0.5, 0.7])
def test_first_longitudinal_mode_matches_modal_analysis(fill: float, validation) -> None:  # noqa: ANN001
    mod = validation("cfd_cylinder_longitudinal")
    f1, f2 = mod.modal_frequencies(fill)
    assert 0.09 < f1 < 0.16  # 0.0996 / 0.1244 / 0.1497 Hz (issue #3)
    f, m = mod.cfd_frequency(fill, 6000, f1, f2, periods=2.0)
    assert abs(f / f1 - 1) < 0.03
    assert abs(m.diagnostics()["liquid_volume_drift_rel"]) < 1e-8
