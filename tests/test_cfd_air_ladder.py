"""The fastest rung of the two-phase air's grid ladder (issue 26 item 2,
``validation/cfd_air_ladder.py``; the table in docs/cfd-journal.md "The grid ladder at 90-98 %"):
the paper's cylinder at 3,000 target cells, fills 0.90, 0.95, 0.956 and 0.98, under the
interFoam comparison's braking (0.49 m/s^2, 1 s ramp) and an emergency-like stop (1.5 m/s^2,
0.5 s ramp) from 5 m/s, 8 s each: every run completes, no exchange step's |F_x| reaches
2 m_f d, the liquid volume drifts by less than 1e-9."""

from __future__ import annotations

import pytest


@pytest.mark.parametrize("case", ["braking", "emergency"])
@pytest.mark.parametrize("fill", [0.90, 0.95, 0.956, 0.98])
def test_the_coarsest_rung_completes_within_the_bounds(validation, case: str, fill: float) -> None:  # noqa: ANN001
    out, h = validation("cfd_air_ladder").run(3000, fill, case, 8.0)
    assert out["completed"], out["failure"]
    assert len(h) == 800
    assert out["peak"] < 2.0, out  # measured: 1.22 .. 1.81 m_f d, compressible (docs/cfd-journal.md)
    assert abs(out["drift"]) < 1e-9, out
