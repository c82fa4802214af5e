"""Time series as an xarray.Dataset with CF-style attributes on every variable (``units`` in
UDUNITS form, a short ``long_name``, a ``description``), and the writers of ``timeseries.nc``
and ``timeseries.csv``. The variables are the named outputs of ``railslosh/outputs.py``.

``time`` is ``iteration * run.exchange_step`` (no accumulated round-off: ``ds.sel(time=5.0)``
finds the sample at 5 s). ``frames(ds)`` gives one tidy pandas DataFrame per group of
dimensions (``ds.to_dataframe()`` would broadcast every variable over every dimension).
"""

from __future__ import annotations

import contextlib
import json
from pathlib import Path

import numpy as np
import xarray as xr

from .. import __version__
from ..outputs import COORDS, OUTPUTS, describe


def to_dataset(arrays: dict[str, np.ndarray], dt: float, extra: dict[str, tuple[str, str]] | None = None,
               attrs: dict | None = None) -> xr.Dataset:
    """The Dataset of a run's ``Record.arrays()`` (``iteration`` becomes ``time`` = i dt);
    ``extra``: units and meaning of the slosh model's diagnostics; ``attrs``: global attributes."""
    t = np.asarray(arrays["iteration"], np.int64) * float(dt)
    vars_ = {}
    names = [n for n in OUTPUTS if n in arrays] + sorted(n for n in arrays if n not in OUTPUTS)
    for name in names:
        if name in ("iteration", "time"):
            continue
        values = arrays[name]
        out = describe(name, extra)
        da = xr.DataArray(np.asarray(values, float), dims=("time", *out.dims))
        da.attrs.update(units=out.units, long_name=out.long_name, description=out.description)
        vars_[name] = da
    used = {d for da in vars_.values() for d in da.dims if d != "time"}
    coords = {"time": ("time", t, {"units": "s", "long_name": "time", "standard_name": "time",
                                   "description": "simulated time since the start of the run"})}
    for d in sorted(used):
        values, long_name, desc = COORDS[d]
        if values is None:  # numbered 1 .. the run's count
            values = list(range(1, next(da.sizes[d] for da in vars_.values() if d in da.dims) + 1))
        units = {} if d == "axis" else {"units": "1"}
        coords[d] = (d, np.array(values), {"long_name": long_name, "description": desc, **units})
    ds = xr.Dataset(vars_, coords=coords)
    ds.attrs.update(title="railslosh time series", Conventions="CF-1.10", railslosh_version=__version__)
    ds.attrs.update(attrs or {})
    return ds


def run_attrs(scenario_toml: str, slosh_model: str, summary: dict | None) -> dict:
    """Global attributes of a run's Dataset: the scenario, the slosh model and the summary."""
    out = {"scenario": scenario_toml, "slosh_model": slosh_model}
    if summary is not None:
        out["complete"] = int(bool(summary.get("complete")))
        out["summary"] = json.dumps(summary)
    return out


def frames(ds: xr.Dataset) -> dict[tuple[str, ...], object]:
    """One tidy pandas DataFrame per group of dimensions: ``frames(ds)[("time",)]`` holds every
    scalar series, ``frames(ds)[("time", "wheel")]`` the wheel loads (long format, one row per
    time and wheel), and so on."""
    groups: dict[tuple[str, ...], list[str]] = {}
    for name, da in ds.data_vars.items():
        groups.setdefault(tuple(da.dims), []).append(name)
    return {dims: ds[names].to_dataframe() for dims, names in groups.items()}


def write_netcdf(ds: xr.Dataset, path: Path) -> None:
    """Write ``timeseries.nc`` (h5netcdf engine); coordinates carry no ``_FillValue``. The file
    is made in memory and written with plain file I/O: HDF5 writing to a full disk (or past a
    file-size limit) crashed the process in its clean-up; a plain write raises OSError."""
    enc = {c: {"_FillValue": None} for c in ds.coords}
    try:  # in a Dask worker xarray would take a distributed lock named after the in-memory target
        import dask

        local = dask.config.set(scheduler="synchronous")
    except ImportError:
        local = contextlib.nullcontext()
    with local:
        data = ds.to_netcdf(engine="h5netcdf", encoding=enc)
    with open(path, "wb") as fh:
        fh.write(data)


def write_csv(ds: xr.Dataset, path: Path) -> None:
    """Write ``timeseries.csv``: one column per scalar or per wheel/wheelset/axis; the header
    carries the unit of each column, as ``name [unit]``."""
    cols = {"time [s]": ds["time"].values}
    for name, da in ds.data_vars.items():
        u = da.attrs.get("units", "1")
        if da.ndim == 1:
            cols[f"{name} [{u}]"] = da.values
        elif da.ndim == 2:
            dim = da.dims[1]
            for i, c in enumerate(ds[dim].values):
                cols[f"{name}_{c} [{u}]"] = da.values[:, i]
        else:  # (time, vehicle, wheel) and the like: one column per pair
            for i, c in enumerate(ds[da.dims[1]].values):
                for k, e in enumerate(ds[da.dims[2]].values):
                    cols[f"{name}_{c}_{e} [{u}]"] = da.values[:, i, k]
    header = ",".join(cols)
    arr = np.column_stack(list(cols.values()))
    np.savetxt(path, arr, delimiter=",", header=header, comments="", fmt="%.10g")
