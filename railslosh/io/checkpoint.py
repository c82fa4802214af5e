"""Restart checkpoints: ``DIR/checkpoint.npz``, for ``railslosh run SCENARIO --restart DIR``.

A checkpoint holds everything a run needs to continue bit for bit as if it had not been
stopped: the model's state (``model.checkpoint()``: the wagon integrator's persistent data,
the exchanged loads, the stop event, the slosh model's arrays and counters), the samples
recorded so far, the Simulation's iteration and wall time, the field writer's list of files,
and the scenario (as a dict and as TOML) with the railslosh version.

It is data only, so that loading it can run no code: one ``.npz`` archive (read with
``allow_pickle=False``) of numeric arrays, and in it a JSON document (``__meta__``) holding the
numbers, strings and the structure of the state, whose arrays it names. A SHA-256 checksum
over the document and every array (``__sha256__``) refuses a damaged file. A restart builds
the model from the scenario and puts the saved state into it. The file is written under a
temporary name in the same folder and renamed into place (``os.replace``), so a run killed
while writing keeps its last checkpoint.
"""

from __future__ import annotations

import hashlib
import json
import math
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .. import __version__
from ..errors import ScenarioError
from ..scenario import flatten
from .atomic import atomic_write

FILENAME = "checkpoint.npz"
FORMAT = "railslosh-checkpoint/4"
_LEGACY = "checkpoint.pkl"  # formats 1-2 were pickles: never read


# --------------------------------------------------------------------------- data trees


def _encode(obj: Any, arrays: dict[str, np.ndarray]) -> Any:
    """A JSON value for a tree of dicts, lists, tuples, numbers, strings and arrays; the
    arrays go into ``arrays`` and are named in the tree."""
    if isinstance(obj, np.ndarray | np.generic):  # first: np.float64 is a float too
        a = np.asarray(obj)
        if a.dtype.hasobject:
            raise TypeError("a checkpoint holds numeric arrays only, not object arrays")
        key = f"a{len(arrays)}"
        arrays[key] = a
        return {"$np" if isinstance(obj, np.generic) else "$nd": key}
    if obj is None or isinstance(obj, bool | int | float | str):
        return obj
    if isinstance(obj, tuple | list):
        items = [_encode(v, arrays) for v in obj]
        return {"$tuple": items} if isinstance(obj, tuple) else items
    if isinstance(obj, dict):
        return {"$dict": [[_encode(k, arrays), _encode(v, arrays)] for k, v in obj.items()]}
    raise TypeError(f"a checkpoint cannot hold a {type(obj).__name__}")


def _decode(obj: Any, arrays: dict[str, np.ndarray]) -> Any:
    """The inverse of ``_encode``."""
    if isinstance(obj, list):
        return [_decode(v, arrays) for v in obj]
    if not isinstance(obj, dict):
        return obj
    if "$nd" in obj:
        return np.array(arrays[obj["$nd"]])
    if "$np" in obj:
        return arrays[obj["$np"]][()]
    if "$tuple" in obj:
        return tuple(_decode(v, arrays) for v in obj["$tuple"])
    if "$dict" in obj:
        return {_hashable(_decode(k, arrays)): _decode(v, arrays) for k, v in obj["$dict"]}
    raise ValueError(f"unknown entry {sorted(obj)[:3]}")


def _hashable(k: Any) -> Any:
    return tuple(_hashable(x) for x in k) if isinstance(k, list | tuple) else k


def _digest(meta: bytes, arrays: dict[str, np.ndarray]) -> str:
    h = hashlib.sha256(meta)
    for k in sorted(arrays):
        a = np.ascontiguousarray(arrays[k])
        h.update(f"{k}|{a.dtype.str}|{a.shape}|".encode())
        h.update(a.tobytes())
    return h.hexdigest()


# --------------------------------------------------------------------------- the file


@dataclass
class Checkpoint:
    """A loaded checkpoint (see the module docstring): ``state`` for ``model.restore``,
    ``record`` the samples so far (``outputs.Record.arrays()``), ``fields`` the field writer's."""

    path: Path
    version: str
    time: float
    iteration: int
    scenario: dict
    state: dict
    record: dict
    wall_time: float = 0.0
    fields: dict | None = None


def write_checkpoint(path: Path, sim, scenario, record, fields=None) -> None:
    """Write the checkpoint of ``sim`` (a Simulation between two exchange steps) atomically."""
    from ..scenario import to_toml

    arrays: dict[str, np.ndarray] = {}
    doc = {"format": FORMAT, "version": __version__, "time": float(sim.time), "iteration": int(sim.iteration),
           "scenario": scenario.model_dump(), "scenario_toml": to_toml(scenario, comments=False),
           "wall_time": float(sim.elapsed),
           "state": _encode(sim.model.checkpoint(), arrays), "record": _encode(record.arrays(), arrays),
           "fields": _encode(fields.state() if fields is not None else None, arrays)}
    meta = json.dumps(doc).encode()
    arrays["__meta__"] = np.frombuffer(meta, np.uint8)
    arrays["__sha256__"] = np.frombuffer(_digest(meta, {k: v for k, v in arrays.items() if k != "__meta__"})
                                         .encode(), np.uint8)
    atomic_write(path, lambda p: np.savez(p.open("wb"), **arrays), fsync=True)


def _read(path: Path, folder: Path) -> tuple[dict, dict[str, np.ndarray]]:
    """The JSON document and the arrays of a checkpoint file (ScenarioError if unreadable)."""
    def bad(why: str) -> ScenarioError:
        return ScenarioError("--restart", str(folder), f"{FILENAME} {why}")

    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError) as exc:
        text = " ".join(str(exc).split()) or type(exc).__name__
        raise bad(f"is damaged or not a railslosh checkpoint ({type(exc).__name__}: {text[:120]})") from None
    meta, digest = arrays.pop("__meta__", None), arrays.pop("__sha256__", None)
    if meta is None or digest is None or meta.dtype != np.uint8 or digest.dtype != np.uint8:
        raise bad("is not a railslosh checkpoint")
    try:
        doc = json.loads(meta.tobytes())
    except ValueError:
        raise bad("is damaged (its document is not JSON)") from None
    fmt = doc.get("format") if isinstance(doc, dict) else None
    if not (isinstance(fmt, str) and fmt.startswith(FORMAT.split("/")[0] + "/")):
        raise bad("is not a railslosh checkpoint")
    if fmt != FORMAT:
        raise bad(f"has the checkpoint format {fmt}, this railslosh reads {FORMAT}; "
                  "checkpoints do not carry over between formats: run from the start")
    if doc.get("version") != __version__:
        raise bad(f"was written by railslosh {doc.get('version')}, this is {__version__}; "
                  "checkpoints do not carry over between versions: run from the start")
    if digest.tobytes().decode(errors="replace") != _digest(meta.tobytes(), arrays):
        raise bad("is damaged (checksum mismatch)")
    return doc, arrays


def load_checkpoint(folder: str | Path) -> Checkpoint:
    """Read ``folder/checkpoint.npz``; a missing, damaged, crafted or foreign checkpoint is a
    ScenarioError naming ``--restart``. Nothing in the file is executed."""
    folder = Path(folder)
    path = folder / FILENAME
    if not path.is_file():
        if (folder / _LEGACY).is_file():
            raise ScenarioError("--restart", str(folder), f"holds a {_LEGACY} of an older railslosh (a pickle, "
                                "which railslosh no longer reads: it could run code); run from the start")
        why = "no such directory" if not folder.is_dir() else f"no {FILENAME} in it (nothing to continue from)"
        raise ScenarioError("--restart", str(folder), why)
    doc, arrays = _read(path, folder)
    try:
        return Checkpoint(path, doc["version"], float(doc["time"]), int(doc["iteration"]), dict(doc["scenario"]),
                          _decode(doc["state"], arrays), _decode(doc["record"], arrays), float(doc["wall_time"]),
                          _decode(doc["fields"], arrays))
    except (KeyError, TypeError, ValueError) as exc:
        raise ScenarioError("--restart", str(folder), f"{FILENAME} is damaged ({type(exc).__name__}: {exc})") from None


# settings a restart may change: they do not touch the model's state or the recorded series
# (the end time, whether figures and the motion table are written, how often checkpoints are)
RESTART_FREE = ("run.end_time", "output.figures", "output.figure_format", "output.motion_table",
                "output.checkpoint_interval")


def check_restart(scenario, ck: Checkpoint) -> None:
    """The scenario of a restart must be the checkpointed one but for ``RESTART_FREE``
    (run.end_time no earlier than the checkpoint); the first difference is a ScenarioError
    naming the setting."""
    new, old = flatten(scenario.model_dump()), flatten(ck.scenario)
    for key in list(old) + [k for k in new if k not in old]:
        if key in RESTART_FREE:
            continue
        if new.get(key) != old.get(key):
            raise ScenarioError(key, new.get(key), f"differs from the checkpointed run's {old.get(key)!r} "
                                f"(on --restart only {', '.join(RESTART_FREE)} may change)")
    _check_consistent(scenario, ck)
    if int(round(scenario.run.end_time / scenario.run.exchange_step)) < ck.iteration:
        raise ScenarioError("run.end_time", scenario.run.end_time,
                            f"is before the checkpoint's time t = {ck.time:g} s")


def _check_consistent(scenario, ck: Checkpoint) -> None:
    """What a checkpoint says of itself must hold together (a file edited and its checksum
    recomputed passes the checksum): iteration >= 0, time = iteration x run.exchange_step, and
    every recorded series of one length, at most iteration + 1 samples."""
    def bad(why: str) -> ScenarioError:
        return ScenarioError("--restart", str(ck.path.parent), f"{FILENAME} {why}; run from the start")

    dt = scenario.run.exchange_step
    if ck.iteration < 0:
        raise bad(f"has the iteration {ck.iteration} (< 0)")
    if not math.isfinite(ck.time) or abs(ck.time - ck.iteration * dt) > 1e-9 * max(1.0, abs(ck.time)):
        raise bad(f"has the time t = {ck.time!r} s, not its iteration {ck.iteration} x run.exchange_step {dt:g} s")
    lengths = sorted({np.shape(v)[0] for v in (ck.record or {}).values() if isinstance(v, np.ndarray) and v.ndim})
    if len(lengths) > 1 or (lengths and not 1 <= lengths[0] <= ck.iteration + 1):
        raise bad(f"has recorded series of lengths {lengths} for {ck.iteration} exchange steps")


class CheckpointWriter:
    """Callback action (schedule: ``IterationInterval(plan.checkpoint_every)``, after the
    output and field writers): writes ``folder/checkpoint.npz``. ``final(sim)`` writes the
    last one when the run ends or is stopped between exchange steps. An earlier run's
    checkpoint in the folder stays until this run has written its own (it is replaced then)."""

    def __init__(self, folder: str | Path, scenario, record, fields=None) -> None:
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.path = self.folder / FILENAME
        self.scenario, self.record, self.fields = scenario, record, fields
        self.last_iteration: int | None = None

    def __call__(self, sim) -> None:
        # iteration 0 is not worth a checkpoint (and its restart would record t = 0 twice)
        if sim.iteration == 0 or sim.iteration == self.last_iteration:
            return
        write_checkpoint(self.path, sim, self.scenario, self.record, self.fields)
        self.last_iteration = sim.iteration

    def final(self, sim) -> None:
        """The checkpoint at the end of a run; a second Ctrl-C while writing keeps the last one."""
        try:
            self(sim)
        except KeyboardInterrupt:
            pass
