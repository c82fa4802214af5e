"""Motion-table files (``motion.kind = "table"``, ``motion.file``): reading one, and writing
one from a run (``output.motion_table``, ``tank_motion.csv``). The format, its parser and the
motion it defines are in ``railslosh.motion``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import ScenarioError
from ..input_checks import read_text
from ..motion import MOTION_COLUMNS, parse_motion_table
from .atomic import atomic_text

_KEY = "motion.file"


def read_motion_table(path: str | None) -> np.ndarray:
    """The rows of the motion table in file ``path`` (``motion.parse_motion_table``); a one-line
    ScenarioError naming ``motion.file`` for no path or a missing, unreadable or binary file."""
    if not path:
        raise ScenarioError(_KEY, path, "motion.kind = 'table' needs a CSV file with the header: "
                            + ", ".join(MOTION_COLUMNS))
    return parse_motion_table(read_text(path, _KEY, "CSV"), str(path))


def write_motion_table(ds, path: str | Path, gravity: float) -> Path:
    """Write the tank motion of a run's time series ``ds`` (variables ``g_eff``, ``omega``,
    ``alpha``) as a motion table, every value to 17 significant digits, so that a prescribed
    run of it sees the same kinematics at the rows as the run did. Written to a temporary
    name and renamed into place."""
    return write_motion_rows(ds["time"].values, ds["g_eff"].values, ds["omega"].values, ds["alpha"].values,
                             path, gravity)


def motion_rows(time: np.ndarray, g_eff: np.ndarray, omega: np.ndarray, alpha: np.ndarray,
                gravity: float) -> np.ndarray:
    """The motion-table rows of the tank kinematics at the times ``time`` (s): g_eff (m/s^2),
    omega (rad/s), alpha (rad/s^2), each (len(time), 3) in tank axes; (ax, ay, az) = (0, 0, g) - g_eff."""
    a = -np.array(g_eff, float)
    a[:, 2] += gravity
    return np.column_stack([time, a, omega, alpha]) + 0.0  # no "-0"


def motion_text(rows: np.ndarray) -> str:
    """Motion-table rows as the file's text: the header, then every value to 17 significant digits."""
    return (", ".join(MOTION_COLUMNS) + "\n"
            + "".join(", ".join(f"{v + 0.0:.17g}" for v in r) + "\n" for r in np.asarray(rows, float)))


def write_motion_rows(time: np.ndarray, g_eff: np.ndarray, omega: np.ndarray, alpha: np.ndarray,
                      path: str | Path, gravity: float) -> Path:
    """The motion table (:func:`motion_rows`) written to ``path`` atomically."""
    return atomic_text(Path(path), motion_text(motion_rows(time, g_eff, omega, alpha, gravity)))
