"""Output directories owned by one run or sweep at a time (``--out`` of ``railslosh run`` and
``railslosh sweep``).

- :func:`check_path`, before anything runs: ``--out`` may not be the root, a top-level
  directory (``/tmp``, ``/home``) or anything under a system directory (``/proc``, ``/usr``,
  ...); it may not be a file or lie below one, and its nearest existing folder must be
  writable.
- :class:`OutputDir`, once the scenario is validated: creates the folder and takes its lock,
  ``DIR/.railslosh.lock``, an OS file lock (``fcntl.flock``) held for the whole run, with the
  holder's process id written inside. A second run or sweep into the folder exits with a
  ScenarioError naming that process. The kernel drops the lock when its process ends, however
  it ends, so a killed run leaves no stale lock.
- A folder holding another run's or sweep's results is refused unless ``overwrite``; then
  those results, and only railslosh's own files (:data:`RUN_FILES`, the figures and fields it
  writes, a sweep's tables, cases and report), are removed first. A run's old checkpoint stays
  until the new run has written its own (``io/checkpoint.py``: the writer replaces it then).
"""

from __future__ import annotations

import contextlib
import datetime
import json
import os
import sys
from pathlib import Path

from ..errors import ScenarioError

LOCK = ".railslosh.lock"
#: the files of a run directory (io/results.py, the checkpoint, a sweep case's extras)
RUN_FILES = ("summary.json", "timeseries.nc", "timeseries.csv", "scenario.toml", "tank_motion.csv",
             "error.txt", "case.json", "oneway_base.toml", "oneway_cfd.toml")
#: a train's per-wagon motion tables (io/oneway.py)
RUN_PATTERNS = ("tank_motion_[0-9][0-9]*.csv",)
#: checkpoint names, this version's and the formats before and after it
CHECKPOINTS = ("checkpoint.pkl", "checkpoint.npz", "checkpoint.h5")
#: sub-folders a run writes, with the patterns of the files railslosh puts there
RUN_SUBDIRS = {"figures": ("*.png", "*.pdf", "*.svg"),
               "fields": ("*.vti", "*.vtr", "*.vts", "*.vtu", "*.vtp", "*.pvd")}
SWEEP_FILES = ("sweep.csv", "sweep.md", "sweep.json")
REPORT_FILES = ("report.md", "table2.md", "table2.csv", "viscosity.md", "viscosity.csv", "fig*.png")
#: no results go into these or below them
SYSTEM_DIRS = ("/proc", "/sys", "/dev", "/boot", "/etc", "/bin", "/sbin", "/lib", "/lib32", "/lib64",
               "/libx32", "/usr", "/snap", "/var/lib", "/var/run", "/run/lock")


def checkpoint_names() -> tuple[str, ...]:
    """Every checkpoint file name a run directory may hold (io/checkpoint.FILENAME first)."""
    try:
        from .checkpoint import FILENAME
    except ImportError:  # pragma: no cover - the module is always there
        return CHECKPOINTS
    return (FILENAME,) + tuple(n for n in CHECKPOINTS if n != FILENAME)


def check_path(path: str | Path, key: str = "--out") -> Path:
    """``path`` as an absolute folder that results may go to; a ScenarioError naming ``key``
    when it is (or is under) a system directory, is a file, or cannot be created or written.
    Creates nothing."""
    p = Path(path).expanduser()
    try:
        res = p.resolve()
    except (OSError, RuntimeError) as exc:  # a symlink loop
        raise ScenarioError(key, str(path), f"cannot resolve the path ({exc})") from None
    text = res.as_posix()
    if res == Path(res.anchor):
        raise ScenarioError(key, str(path), "is the root directory; give a folder of your own, e.g. runs/case1")
    for d in SYSTEM_DIRS:
        if text == d or text.startswith(d + "/"):
            raise ScenarioError(key, str(path), f"is under the system directory {d}; give a folder of your own")
    if len(res.parts) == 2:
        raise ScenarioError(key, str(path), f"is the top-level directory {text}; give a folder below it, "
                            f"e.g. {text}/case1")
    if res.exists() and not res.is_dir():
        raise ScenarioError(key, str(path), "is a file, not a directory; give a folder (created if missing)")
    anc = res
    while not anc.exists():
        anc = anc.parent
    if not anc.is_dir():
        raise ScenarioError(key, str(path), f"cannot be created: {anc} is a file")
    if not os.access(anc, os.W_OK | os.X_OK):
        what = "is not writable" if anc == res else f"cannot be created: {anc} is not writable"
        raise ScenarioError(key, str(path), f"{what} (permission denied)")
    return res


def run_results(folder: Path) -> list[str]:
    """The names of a run's result files (and sub-folders with railslosh files) in ``folder``."""
    names = [n for n in RUN_FILES + checkpoint_names() if (folder / n).is_file()]
    names += [f"{d}/" for d, pats in RUN_SUBDIRS.items() if _matches(folder / d, pats)]
    return names


def refuse_results(folder: Path, key: str, what: str) -> None:
    """A ScenarioError naming ``key`` when ``folder`` holds a run's or a sweep's results: ``what``
    (a report, a comparison) goes into a folder of its own."""
    found = run_results(folder) + sweep_results(folder) if folder.is_dir() else []
    if found:
        raise ScenarioError(key, str(folder), f"holds the results of a run or sweep ({', '.join(found[:4])}); "
                            f"{what} goes into a folder of its own: choose another directory")


def sweep_results(folder: Path) -> list[str]:
    """The names of a sweep's files in ``folder`` (its tables and ``cases/``)."""
    names = [n for n in SWEEP_FILES if (folder / n).is_file()]
    cases = folder / "cases"
    if cases.is_dir() and any(run_results(c) for c in cases.iterdir() if c.is_dir()):
        names.append("cases/")
    return names


def _matches(folder: Path, patterns: tuple[str, ...]) -> list[Path]:
    if not folder.is_dir():
        return []
    return sorted({p for pat in patterns for p in folder.glob(pat) if p.is_file()})


def _unlink(path: Path) -> None:
    for p in (path, path.with_name(path.name + ".part")):
        p.unlink(missing_ok=True)


def _rmdir_if_empty(folder: Path) -> None:
    with contextlib.suppress(OSError):
        folder.rmdir()


def remove_results(folder: Path, keep: tuple[str, ...] = ()) -> None:
    """Remove railslosh's files from ``folder`` (a run's or a sweep's), none of anyone else's;
    the names in ``keep`` stay."""
    for n in RUN_FILES + checkpoint_names() + SWEEP_FILES:
        if n not in keep:
            _unlink(folder / n)
    for p in _matches(folder, RUN_PATTERNS):
        _unlink(p)
    for d, pats in RUN_SUBDIRS.items():
        for p in _matches(folder / d, pats):
            _unlink(p)
        _rmdir_if_empty(folder / d)
    cases = folder / "cases"
    if cases.is_dir():
        for c in cases.iterdir():
            if c.is_dir() and not c.is_symlink():
                remove_results(c)
                _rmdir_if_empty(c)
        _rmdir_if_empty(cases)
    report = folder / "report"
    for p in _matches(report, REPORT_FILES):
        _unlink(p)
    _rmdir_if_empty(report)


def _sweep_name(folder: Path) -> str | None:
    """The study name recorded in ``folder/sweep.json``; None when it cannot be read."""
    try:
        meta = json.loads((folder / "sweep.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    name = meta.get("name") if isinstance(meta, dict) else None
    return name if isinstance(name, str) else None


class OutputDir:
    """A results folder claimed by this process (see the module docstring): ``claim()`` or
    ``with OutputDir(...) as od``. ``kind`` is 'run' or 'sweep'; ``study``: the sweep's study
    name (its earlier results in the folder are its own and are resumed); ``own``: the folder
    is this run's own (``--restart DIR`` into DIR)."""

    def __init__(self, path: str | Path, kind: str = "run", overwrite: bool = False,
                 study: str | None = None, own: bool = False, key: str = "--out") -> None:
        self.path = check_path(path, key)
        self.kind, self.overwrite, self.study, self.own, self.key = kind, overwrite, study, own, key
        self._fd: int | None = None
        self._created = False

    # ------------------------------------------------------------------ lock
    def _error(self, allowed: str) -> ScenarioError:
        return ScenarioError(self.key, str(self.path), allowed)

    def _lock(self) -> None:
        import fcntl

        lock = self.path / LOCK
        while True:
            fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = os.read(fd, 4096).decode("utf-8", "replace").split("\n")
                os.close(fd)
                pid = holder[0] or "unknown"
                what = f"{holder[1]}, since {holder[2]}" if len(holder) > 2 else "another railslosh process"
                raise self._error(f"is in use by railslosh process {pid} ({what}); wait for it to end "
                                  "or choose another directory") from None
            try:  # the holder before us may have removed the file after we opened it
                same = os.stat(lock).st_ino == os.fstat(fd).st_ino
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)
        stamp = datetime.datetime.now().astimezone().isoformat(timespec="seconds")
        cmd = " ".join(["railslosh", *sys.argv[1:]]) if sys.argv and sys.argv[0] else "railslosh"
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n{cmd.replace(chr(10), ' ')}\n{stamp}\n".encode())
        self._fd = fd

    # ------------------------------------------------------------------ claim
    def claim(self) -> OutputDir:
        """Create the folder, take its lock, check (or, with ``overwrite``, remove) earlier
        results; a ScenarioError naming ``--out`` otherwise, with nothing left behind."""
        try:
            self._created = not self.path.exists()
            self.path.mkdir(parents=True, exist_ok=True)
            self._lock()
        except ScenarioError:
            self._cleanup()
            raise
        except OSError as exc:
            self._cleanup()
            raise self._error(f"cannot be written ({exc.strerror or exc})") from None
        try:
            self._check_results()
        except BaseException:
            self.release()
            raise
        return self

    def _check_results(self) -> None:
        p = self.path
        runs, sweeps = run_results(p), sweep_results(p)
        if self.kind == "sweep":
            mine = bool(sweeps) and not runs and self.study is not None and _sweep_name(p) == self.study
        else:
            mine = self.own
        if mine or not (runs or sweeps):
            return
        if not self.overwrite:
            if runs:
                whose = "another run"
            else:
                name = _sweep_name(p)
                whose = f"the sweep '{name}'" if name else "another sweep"
            found = ", ".join((runs + sweeps)[:5])
            raise self._error(f"holds the results of {whose} ({found}); pass --overwrite to replace them "
                              "(only railslosh's files are removed) or choose another directory")
        keep = checkpoint_names() if self.kind == "run" else ()
        remove_results(p, keep=keep)

    def release(self) -> None:
        """Drop the lock (the lock file is removed first, while held)."""
        if self._fd is not None:
            with contextlib.suppress(OSError):
                (self.path / LOCK).unlink()
            os.close(self._fd)
            self._fd = None
        self._cleanup()

    def _cleanup(self) -> None:
        if self._created:  # a folder this claim created and nothing was written to
            _rmdir_if_empty(self.path)

    def __enter__(self) -> OutputDir:
        return self.claim()

    def __exit__(self, *exc: object) -> None:
        self.release()
