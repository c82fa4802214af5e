"""``railslosh sweep``: the command line of the sweep (added to ``railslosh.cli``'s subparsers)."""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path
from typing import Any

from ..errors import ScenarioError
from .run import run_sweep
from .study import load_study

_TERM = {"n": 0}


def _terminate(signum: int, frame: Any) -> None:
    """SIGTERM: as Ctrl-C (KeyboardInterrupt in the main thread), once; later ones are ignored
    while the sweep writes its tables and stops its workers."""
    from ..cli import _SIGNAL

    _TERM["n"] += 1
    if _TERM["n"] == 1:
        _SIGNAL["num"] = signum  # the exit status, should it stop before the sweep's loop
        raise KeyboardInterrupt


def cmd_sweep(args: Any) -> int:
    """``railslosh sweep``: validate every case, run, write the tables; the exit code (130 after
    Ctrl-C, 143 after SIGTERM)."""
    import signal

    from ..io.outdir import check_path

    study = load_study(args.study, args.set)
    keys = set(study.override_keys())
    for item in args.set:
        k = item.split("=", 1)[0].strip()
        if k in keys:
            print(f"railslosh sweep: warning: --set {k} is overridden where the study sets it",
                  file=sys.stderr)
    if args.workers is not None and args.workers < 1:
        raise ScenarioError("--workers", args.workers, "must be >= 1")
    out = Path(args.out) if args.out else Path("runs") / study.name
    if args.dry_run:
        for c in study.cases:
            ov = ", ".join(f"{k}={v!r}" for k, v in c.overrides.items())
            print(f"{c.name}\t{c.kind}\t{ov}")
        return 0
    check_path(out)  # before anything runs
    from ..cli import _compile_notice
    from ..precompile import precompile, profile_of
    from .run import threads_per_case

    said = args.quiet  # a cold numba cache: said once; each kind of case's recorded kernels compiled on
    threads = threads_per_case(min(args.workers or os.cpu_count() or 1, max(1, len(study.cases))))
    for profile, sc in {profile_of(c.scenario, threads): c.scenario for c in study.cases}.items():  # every core
        if _compile_notice(sc, said, profile):
            said = True
            if args.scheduler is None:  # a cluster's workers have caches of their own
                precompile(profile)
    _TERM["n"] = 0
    before = signal.signal(signal.SIGTERM, _terminate)
    t0 = time.perf_counter()
    try:
        res = run_sweep(study, out, workers=args.workers, scheduler=args.scheduler,
                        progress=not args.quiet, force=args.force, overwrite=args.overwrite)
    finally:
        signal.signal(signal.SIGTERM, before)
    if not args.quiet:
        bad = [o for o in res.outcomes if o.status not in ("ok", "reused")]
        print(f"railslosh sweep: {len(res.outcomes) - len(bad)}/{len(res.outcomes)} case(s) complete "
              f"in {time.perf_counter() - t0:.1f} s; tables in {out}/sweep.csv, sweep.md", file=sys.stderr)
        for o in bad:
            print(f"railslosh sweep: {o.case.name}: {o.status}: {o.error}", file=sys.stderr)
    if res.interrupted and _TERM["n"]:
        return 128 + int(signal.SIGTERM)
    return res.exit_code


def add_parser(sub: Any) -> None:
    """Add ``railslosh sweep`` to the CLI's subparsers."""
    p = sub.add_parser("sweep", help="run a study: a grid and list of cases, in parallel")
    p.add_argument("study", help="study TOML file (see docs/sweeps.md)")
    p.add_argument("--out", help="output directory (default: runs/<study name>)")
    p.add_argument("--workers", type=int, help="local worker processes (default: CPU count)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on a Dask cluster, e.g. tcp://host:8786 (needs railslosh[dask])")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a setting of the base scenario (the sweep's own keys win)")
    p.add_argument("--force", action="store_true", help="re-run cases that are already complete")
    p.add_argument("--overwrite", action="store_true",
                   help="replace another study's or run's results in --out (only railslosh's files are removed)")
    p.add_argument("--dry-run", action="store_true", help="list the validated cases and exit")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.set_defaults(func=cmd_sweep)
