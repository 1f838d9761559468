"""Write the study's final-run scenarios (thesis 3.4): studies/sts3d/stages/final/<S>.toml.

Each is the shipped solution's own scenario (results/<S>/scenario.toml) with ``[final]
hold = true`` (stsbio.scenario.final_run): effort the only term, every other measure held
at the score the solution has on it.  It starts from that solution's best, kept as
init/<S>_prefinal_best.par (copied once, so the start stays put when the final run's best
ships in results/<S>).  The scenario's own search space and start changes ([search]) and
seat ladder ([seat_lowering]) are dropped: a final run searches every parameter from the
solution as it is.  Its seats ([chair] seat_heights) and [robust] offsets stay.

    python tools/make_sts3d_final.py            # all 12
    python tools/make_sts3d_final.py AS_normal  # one
"""
from __future__ import annotations

import shutil
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parents[1] / "studies" / "sts3d"
SOLUTIONS = [f"{s}_{c}" for s in ("AC", "AS", "AP", "TP") for c in ("normal", "low", "unloaded")]
#: the search: half the population of the session-25 runs, a step a third of their last
OPTIMIZER = {"popsize": 16, "sigma": 0.01, "max_generations": 40}
HOLD_FACTOR = 10.0
HOLD_MARGIN = 0.5
HOLD_TOLERANCE = 0.02


def start_file(solution: str):
    """Where a final run starts: init/<S>_prefinal_best.par (main() copies it there)."""
    return HERE / "init" / f"{solution}_prefinal_best.par"


def final_scenario(solution: str) -> str:
    """The final-run scenario's text."""
    from stsbio.scenario import load_scenario
    from stsbio.scenario.spec import DEFAULTS
    src = HERE / "results" / solution
    start = start_file(solution)
    sc = load_scenario(src / "scenario.toml")
    sc = sc.with_changes(
        name=f"{solution}_final",
        controller={"init": f"../../init/{start.name}"},
        search=dict(DEFAULTS["search"]), seat_lowering=dict(DEFAULTS["seat_lowering"]),
        final={"hold": True, "hold_factor": HOLD_FACTOR, "hold_margin": HOLD_MARGIN,
               "hold_tolerance": HOLD_TOLERANCE}, optimizer=OPTIMIZER)
    head = (f"# {solution}_final: written by tools/make_sts3d_final.py from "
            f"results/{solution}/scenario.toml; edit that tool, not this file.\n"
            "# The thesis's final run (3.4): effort alone, every other measure held at the "
            "score the\n# shipped solution (its start) has on it.\n")
    return head + sc.to_toml()


def main(argv: list[str]) -> int:
    out = HERE / "stages" / "final"
    out.mkdir(parents=True, exist_ok=True)
    for solution in argv or SOLUTIONS:
        if solution not in SOLUTIONS:
            raise SystemExit(f"unknown solution {solution!r}; known: {', '.join(SOLUTIONS)}")
        start = start_file(solution)
        if not start.exists():   # once: the start stays put when the final run ships
            shutil.copyfile(HERE / "results" / solution / "best.par", start)
        (out / f"{solution}.toml").write_text(final_scenario(solution))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
