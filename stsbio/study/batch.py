"""``stsbio study --optimize``: regenerate a study's solutions from scratch, as a batch.

Normal-seat conditions run first; the low-seat and knee-unloading ones warm-start from
``results/<S>_normal/best.par`` (their scenario's ``init``), and a condition runs after every
one whose solution its runs start from.  A condition's ``stages`` (the low seat lowered in
steps; the chain of runs that made a shipped solution, tools/make_sts3d_chains.py) run
before it, each into ``results/<stage name>`` with its own ``[optimizer]`` settings, and the
condition's ``final`` scenario (default: its ``scenario``) starts from the last one's best.
Each folder gets ``command.txt`` (the command, appended per session) and ``wall_time``
(seconds, summed over sessions); rerunning the same command resumes from the checkpoints,
and a finished condition or stage is skipped.
"""
from __future__ import annotations

import json
import shlex
import socket
import sys
import time
from datetime import datetime
from pathlib import Path
from typing import Callable, Optional

from ..atomic import atomic_path, atomic_write_text
from .definition import StudyError

__all__ = ["optimize_study", "fresh_copy"]


def _finished(folder: Path, runs: int) -> bool:
    folders = [folder] if runs == 1 else [folder / f"seed_{k}" for k in range(1, runs + 1)]
    for f in folders:
        try:
            if json.loads((f / "status.json").read_text()).get("state") != "finished":
                return False
        except (OSError, ValueError):
            return False
    return True


def _wall(folder: Path) -> float:
    try:
        return float((folder / "wall_time").read_text().split()[0])
    except (OSError, ValueError, IndexError):
        return 0.0


def _need_init(sc, path, c) -> None:
    init = sc.path(sc["controller"]["init"])
    if init is not None and not init.exists():
        raise StudyError(f"{path}: [controller] init {init} does not exist: "
                         f"optimize {c.strategy}_normal first")


def optimize_study(study, *, runs: int = 1, scheduler: Optional[str] = None,
                   max_generations: Optional[int] = None, workers: Optional[int] = None,
                   evaluator: Optional[str] = None, progress: bool = True,
                   conditions=None, log: Optional[Callable[[str], None]] = print,
                   command: Optional[str] = None) -> dict:
    """Optimize every condition (or those keyed in ``conditions``); returns key -> seconds."""
    from ..scenario import load_scenario, optimize_scenario
    say = log or (lambda s: None)
    cmd = command or " ".join(shlex.quote(a) for a in sys.argv)
    walls = {}
    # a dask address ("tcp://host:port") or a local evaluator name
    kw = {"evaluator": scheduler or evaluator} if (scheduler or evaluator) else {}

    def run(sc, folder: Path) -> float:
        folder.mkdir(parents=True, exist_ok=True)
        stamp = datetime.now().isoformat(timespec="seconds")
        with open(folder / "command.txt", "a", encoding="utf-8") as f:
            f.write(f"{stamp} {socket.gethostname()}: {cmd}\n")
        t0 = time.perf_counter()
        optimize_scenario(sc, folder, seeds=tuple(range(1, runs + 1)), workers=workers,
                          resume=True, max_generations=max_generations,
                          progress=progress, **kw)
        spent = time.perf_counter() - t0
        total = _wall(folder) + spent
        atomic_write_text(folder / "wall_time", f"{total:.1f} s (this session {spent:.1f} s)\n")
        if runs > 1:
            _promote_best(folder, runs)
        return spent

    for c in study.ordered_for_optimization():
        if conditions is not None and c.key not in conditions:
            continue
        folder = c.solution
        if _finished(folder, runs):
            say(f"{c.key}: finished earlier, skipped ({folder})")
            continue
        sc = load_scenario(c.optimized_scenario)
        last = None
        for path in c.stages:
            st = load_scenario(path)
            sfolder = study.root / "results" / st.name
            last = sfolder
            if _finished(sfolder, runs):
                say(f"{c.key}: stage {st.name} finished earlier, skipped ({sfolder})")
                continue
            _need_init(st, path, c)
            say(f"{c.key}: stage {st.name}: optimizing into {sfolder}")
            walls[st.name] = run(st, sfolder)
        if last is not None:
            sc = sc.with_changes(controller={"init": str(last / "best.par")})
        _need_init(sc, c.optimized_scenario, c)
        say(f"{c.key}: optimizing into {folder}")
        walls[c.key] = run(sc, folder)
        say(f"{c.key}: {walls[c.key]:.0f} s this session, {_wall(folder):.0f} s in all")
    return walls


def fresh_copy(study, into) -> object:
    """The study's definition copied to ``into`` without its ``results/`` (scenarios,
    stages, start files), loaded: ``stsbio study --optimize --into DIR`` regenerates the
    solutions there from scratch and leaves the shipped ones alone.  A folder that already
    holds a copy of this study is reused (its runs resume)."""
    import shutil
    from .definition import load_study
    into = Path(into)
    target = into / study.source.name
    if target.is_file():
        copy = load_study(target)
        if copy.name != study.name:
            raise StudyError(f"{into}: holds the study {copy.name!r}, not {study.name!r}")
        return copy
    if into.exists() and any(into.iterdir()):
        raise StudyError(f"{into}: not empty and not a copy of the study {study.name!r}")
    shutil.copytree(study.root, into, dirs_exist_ok=True,
                    ignore=lambda d, names: ["results"] if Path(d) == study.root else [])
    return load_study(target)


def _promote_best(folder: Path, runs: int) -> None:
    """Copy the best seed's best.par to the condition folder (what warm starts read)."""
    import shutil
    from .replay import find_solution
    sol = find_solution(folder)
    if sol is not None and sol.folder != folder:
        with atomic_path(folder / "best.par") as tmp:
            shutil.copyfile(sol.par, tmp)

