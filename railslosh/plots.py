"""Figures of a run (matplotlib, Agg backend): one PNG per quantity group."""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

_PANELS = {
    "velocity": [("v", "speed [m/s]")],
    "deceleration": [("a", "acceleration [m/s²]")],
    "carbody": [("z_c", "vertical [m]"), ("theta_c", "pitch [rad]"), ("phi_c", "roll [rad]")],
    "wheel_loads": [("wheel_load", "wheel load [N]")],
    "liquid_force": [("F_fx", "F_x [N]"), ("F_fz", "F_z [N]"), ("M_fy", "M_y [N m]")],
}


def write_figures(ds, folder: Path) -> list[Path]:
    """Write figures/{velocity, deceleration, carbody, wheel_loads, liquid_force}.png."""
    folder.mkdir(parents=True, exist_ok=True)
    t = ds["time"].values
    paths = []
    title = f"railslosh: slosh model '{ds.attrs.get('slosh_model', '?')}'"
    for name, panels in _PANELS.items():
        fig, axes = plt.subplots(len(panels), 1, figsize=(8, 2.6 * len(panels)), sharex=True, squeeze=False)
        for ax, (var, label) in zip(axes[:, 0], panels, strict=True):
            da = ds[var]
            if da.ndim == 1:
                ax.plot(t, da.values, lw=1)
            else:
                for i in range(da.shape[1]):
                    ax.plot(t, da.values[:, i], lw=0.8, label=f"{da.dims[1]} {i + 1}")
                ax.legend(fontsize=7, ncol=4)
            ax.set_ylabel(label)
            ax.grid(alpha=0.3)
        axes[-1, 0].set_xlabel("time [s]")
        axes[0, 0].set_title(title)
        fig.tight_layout()
        path = folder / f"{name}.png"
        tmp = folder / f".{name}.part.png"
        fig.savefig(tmp, dpi=100)
        plt.close(fig)
        os.replace(tmp, path)
        paths.append(path)
    return paths
