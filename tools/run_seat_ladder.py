"""Walk a strategy down the seat-robust ladder, one step at a time, each until it stands.

    python tools/run_seat_ladder.py TP --from 4312 --init studies/sts3d/init/TP_low_r4350_best.par
        [--to 4140] [--workers 2] [--max-generations 40]

The ladder's steps are tools/make_sts3d_scenarios.py's ROBUST_LADDERS
(stages/<S>_low_r<h>.toml, h in 0.1 mm: scored on that seat and the one above).  Below
0.435 m a step's rise still got the model up but the stand state could not hold it, and
searching every parameter for 30-100 generations found nothing that stood, while searching
the stand state alone did within 20 (TP_low_r4312, session 11).  So each step runs these,
each from the one before's best (the first from the step before's best, or ``--init``),
until one stands:

1. its stand stage (stages/<S>_low_r<h>_stand.toml: only the stand state P3 searched);
2. its rise-and-stand stage (stages/<S>_low_r<h>_risestand.toml: P2 and P3; TP_low_r4275,
   where P3 alone and then every parameter had found nothing in 40 generations each);
3. the whole step (stages/<S>_low_r<h>.toml: every parameter, the step's sigma);
   (``--again``: if it does not stand, the whole step once more from its best, with a
   fresh sigma, in results/<step>_again);
4. its shift stage, where it has one (stages/<S>_low_r<h>_vas.toml, make_sts3d_scenarios's
   LADDER_SHIFT: the whole step's best with the rise's VAS excitation raised; AC_low_r4600
   stood that way, 11 mm short before);
5. its stand stage again from the whole step's best (stages/<S>_low_r<h>_restand.toml;
   TP_low_r4200: the whole step's best did not fall, but sank to 0.748 m).

``--before risestand`` searches only the rise-and-stand stage before the whole step
(AC_low_r4525: the whole step and then its stand state fell, its rise and stand states
stood in 15 generations).  ``--whole-first`` skips 1 and 2 (AC's ladder: at 0.4825 m its
stand stage hardly moved, the stand collapsing whatever P3 did, where every parameter
stood within 20 generations).

What each stage searches is in its file: AC's steps below 0.465 m hold the crossed arms
(``[search] hold_arms``) and charge a fall in progress (capture_late), as
tools/make_sts3d_scenarios.py writes them.

The state stages' starts are written by tools/make_state_search_init.py (the trunk motors'
targets with std 0.05 rad) and run with sigma 0.5 (0.4 for TP_low_r4275's rise-and-stand
stage, which ran by hand before this tool had it).

Each run goes in chunks of ``CHUNK`` generations until its best stands on every seat (no
fall, the pelvis at least ``STAND_HEIGHT`` m from 1.5 s on: a rise that stands, if lower
than the study's 0.88 m, which the last step is then refined for), then ``EXTRA``
generations more, at most ``--max-generations``.  A step that still falls stops the ladder
(exit status 1).
Results in studies/sts3d/results/<stage name>; rerunning the same command resumes (each
run's checkpoints) and skips the steps that stand.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from make_state_search_init import state_search_init  # noqa: E402
from make_sts3d_scenarios import (LADDER_STAGES, ROBUST_LADDERS, STANDS_THROUGH,  # noqa: E402
                                  TRUNK_STDS)

STUDY = HERE.parent / "studies" / "sts3d"
CHUNK, EXTRA = 5, 4
STAND_SIGMA = 0.5
STAND_HEIGHT = 0.85


def steps(strategy: str, first: int, last: int | None = None) -> list:
    """The ladder's step names from ``first`` to ``last`` (0.1 mm; None: its last), in order."""
    if strategy not in ROBUST_LADDERS:
        raise SystemExit(f"no seat ladder for {strategy!r} (ladders: {', '.join(ROBUST_LADDERS)})")
    codes = [round(h * 10000) for h in ROBUST_LADDERS[strategy][0][1:]]
    last = codes[-1] if last is None else last
    for c in (first, last):
        if c not in codes:
            raise SystemExit(f"no ladder step r{c} (steps: {', '.join(map(str, codes))})")
    return [f"{strategy}_low_r{c}" for c in codes[codes.index(first):codes.index(last) + 1]]


def stands(measures: dict, height: float = STAND_HEIGHT) -> bool:
    """Whether a ``best_measures.json`` says the model stands on every seat it was scored on
    (keys ``"<seat>:stands_through"``, whose value is the largest shortfall of the pelvis
    below its ``min_height`` (the stage scenarios' STANDS_THROUGH) after 1.5 s, and
    ``"<seat>:Survival"``)."""
    floor = STANDS_THROUGH["min_height"]
    m = measures["measures"]
    seats = sorted({k.split(":")[0] for k in m if ":" in k}) or [""]
    key = (lambda s, n: f"{s}:{n}") if seats != [""] else (lambda s, n: n)
    return measures.get("status") == "completed" and all(
        m[key(s, "Survival")]["score"] == 0.0
        and m[key(s, "stands_through")]["value"] <= floor - height + 1e-12 for s in seats)


def until_standing(scenario, folder: Path, max_generations: int, workers: int, log=print) -> bool:
    """Optimize ``scenario`` into ``folder`` in chunks until its best stands; True if it does."""
    from stsbio.scenario import optimize_scenario
    g = 0
    while g < max_generations:
        g = min(g + CHUNK, max_generations)
        optimize_scenario(scenario, folder, [1], workers=workers, resume=True,
                          max_generations=g, progress=False)
        best = json.loads((folder / "best_measures.json").read_text())
        ok = stands(best)
        log(f"{time.strftime('%H:%M:%S')} {scenario.name}: {g} generations, best "
            f"{best['fitness']:.1f} at {best['generation']}: {'stands' if ok else 'falls'}")
        if ok:
            if best["generation"] > g - EXTRA:
                optimize_scenario(scenario, folder, [1], workers=workers, resume=True,
                                  max_generations=g + EXTRA, progress=False)
            return True
    return False


#: a step's state stages searched before the whole step, in this order, and the one
#: searched again after it (names of make_sts3d_scenarios.LADDER_STAGES)
BEFORE_WHOLE, AFTER_WHOLE = ("stand", "risestand"), ("restand",)


def _state_stages(name: str, start: Path, stages, max_generations: int, workers: int,
                  log) -> Path | None:
    """Run a step's state stages in turn, each from the one before's best; the best .par
    of the first that stands, or None."""
    from stsbio.control import ParameterSet
    from stsbio.scenario import load_scenario
    for stage_name in stages:
        stage = load_scenario(STUDY / "stages" / f"{name}_{stage_name}.toml")
        out = STUDY / "results" / stage.name
        if not (out / "checkpoint.pkl").is_file():
            state_search_init(stage, ParameterSet.read_par(start), states=LADDER_STAGES[stage_name],
                              stds=TRUNK_STDS).write_par(stage.path(stage["controller"]["init"]))
        if until_standing(stage.with_changes(optimizer={"sigma": STAND_SIGMA}), out,
                          max_generations, workers, log):
            return out / "best.par"
        start = out / "best.par"
    return None


def run_step(name: str, init: Path, max_generations: int, workers: int, log=print,
             before=BEFORE_WHOLE, again: bool = False) -> Path:
    """One ladder step from ``init``; returns the best .par that stands (SystemExit if none).
    ``before``: the state stages searched before the whole step (none: the whole step
    from ``init``); ``again``: if the whole step does not stand, search it once more from
    its best with the step's sigma (results/<step>_again) before the state stage."""
    from stsbio.scenario import load_scenario
    start = init
    if before:
        found = _state_stages(name, init, before, max_generations, workers, log)
        if found is not None:
            return found
        start = STUDY / "results" / f"{name}_{before[-1]}" / "best.par"
    whole = load_scenario(STUDY / "stages" / f"{name}.toml")
    whole = whole.with_changes(controller={"init": str(start.resolve())})
    full = STUDY / "results" / name
    if until_standing(whole, full, max_generations, workers, log):
        return full / "best.par"
    if again:
        second = STUDY / "results" / f"{name}_again"
        whole = whole.with_changes(name=f"{name}_again",
                                   controller={"init": str((full / "best.par").resolve())})
        if until_standing(whole, second, max_generations, workers, log):
            return second / "best.par"
        full = second
    shifted = STUDY / "stages" / f"{name}_vas.toml"
    if shifted.is_file():
        stage = load_scenario(shifted).with_changes(
            controller={"init": str((full / "best.par").resolve())})
        if until_standing(stage, STUDY / "results" / stage.name, max_generations, workers, log):
            return STUDY / "results" / stage.name / "best.par"
    found = _state_stages(name, full / "best.par", AFTER_WHOLE, max_generations, workers, log)
    if found is not None:
        return found
    raise SystemExit(f"{name}: no candidate stands on every seat after {max_generations} "
                     f"generations of each of its stages")


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("strategy")
    p.add_argument("--from", dest="first", type=int, required=True,
                   help="first step, seat height in 0.1 mm (4312)")
    p.add_argument("--to", dest="last", type=int,
                   help="last step (default: the ladder's last, 4140: 0.414 m, the low seat)")
    p.add_argument("--init", type=Path, required=True, help="the first step's start .par")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--max-generations", type=int, default=40)
    p.add_argument("--whole-first", action="store_true",
                   help="search every parameter first, the state stages only after (AC: its "
                        "0.4825 m stand stage moved 1516 -> 1499 in 15 generations, its "
                        "stand collapsing whatever P3 did)")
    p.add_argument("--again", action="store_true",
                   help="a whole step that does not stand is searched once more from its "
                        "best with a fresh sigma (AC_low_r4675: stuck 15 mm short for 40 "
                        "generations at sigma 0.13, it stood 36 generations after a restart "
                        "at 0.3)")
    p.add_argument("--before", type=lambda s: tuple(x for x in s.split(",") if x),
                   help="the state stages searched before the whole step, in order "
                        f"(default {','.join(BEFORE_WHOLE)}; AC_low_r4525 stood from its "
                        "rise-and-stand stage alone: --before risestand)")
    a = p.parse_args(argv)
    unknown = [s for s in a.before or () if s not in LADDER_STAGES]
    if unknown:
        p.error(f"--before: no state stage {unknown[0]!r} (stages: {', '.join(LADDER_STAGES)})")
    if a.whole_first and a.before:
        p.error("--whole-first searches no state stage before the whole step")
    if a.before is not None:
        before = a.before
    else:
        before = () if a.whole_first else BEFORE_WHOLE
    init = a.init
    for name in steps(a.strategy, a.first, a.last):
        init = run_step(name, init, a.max_generations, a.workers,
                        log=lambda s: print(s, flush=True), before=before, again=a.again)
        print(f"{name}: stands; best {init}", flush=True)


if __name__ == "__main__":
    main()
