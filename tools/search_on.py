"""Set up a search on from a shipped solution: the 3-D study's "search on" and "stage" runs.

    python tools/search_on.py studies/sts3d/results/AP_normal OUT \
        [--name AP_normal_chatter] [--measure ActivationChatter:chatter:10000] \
        [--measure PelvisHeight:rise_through:1000:min_height=0.925,start_time=1.55] \
        [--popsize 32] [--sigma 0.01] [--max-generations 60] [--start PAR]

It writes OUT/scenario.toml: the results folder's scenario with its ``[search]`` section
dropped (every parameter searched, the arms too, each with the template's step:
``use_init_std = false``, since a best.par holds at std 0 whatever its run held, and
TP_low's and AP_unloaded's searches on until session 40 searched only their rise state so),
its controller started from OUT/start.par (a copy of the folder's best.par, or of
``--start``: the objective searched on from a stage's best), the optimizer's population, step and
generation limit set, and each ``--measure TYPE:NAME:WEIGHT[:KEY=VALUE,...]`` added as a
term (a shaping stage, such as session 36's reflex-chatter stage; the options are the
measure's own keys).  Every other measure is kept as it is.
OUT/command.txt gets the exact ``stsbio optimize`` command that runs it, resumable; run it
from OUT.  The recipe was done by hand before (curriculum/runs/README.md), where an edit of
one weight once changed another's.
"""
from __future__ import annotations

import argparse
import shlex
import shutil
import sys
from pathlib import Path

from stsbio.atomic import atomic_write_text
from stsbio.measures import make_measure
from stsbio.scenario import load_scenario
from stsbio.scenario.spec import DEFAULTS


def _option_value(text: str):
    """A measure option's value: ``true``/``false`` a bool, a number where it reads as one,
    else the text (a list-valued option, such as ``muscles``, is not written this way)."""
    if text in ("true", "false"):
        return text == "true"
    try:
        return float(text)
    except ValueError:
        return text


def measure_spec(text: str) -> dict:
    """``TYPE:NAME:WEIGHT[:KEY=VALUE,...]`` as a measure table (the options are the
    measure's own keys, e.g. ``PelvisHeight:rise_through:1000:min_height=0.925,start_time=1.55``)."""
    parts = text.split(":")
    try:
        if len(parts) not in (3, 4) or not all(parts[:2]):
            raise ValueError
        spec = {"type": parts[0], "name": parts[1], "weight": float(parts[2])}
        for item in (parts[3].split(",") if len(parts) == 4 else ()):
            key, sep, value = item.partition("=")
            if not sep or not key or not value or key in spec:
                raise ValueError
            spec[key] = _option_value(value)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected TYPE:NAME:WEIGHT[:KEY=VALUE,...], got {text!r}") from None
    try:
        make_measure(spec)                  # an unknown type or key fails here, not in the run
    except (TypeError, ValueError) as e:
        raise argparse.ArgumentTypeError(f"{text!r}: {e}") from None
    return spec


def search_on_scenario(results: Path, name: str, measures: list[dict], popsize: int,
                       sigma: float, max_generations: int):
    """The scenario of a search on from ``results`` (a results folder), as text."""
    sc = load_scenario(results / "scenario.toml")
    taken = {m["name"] for m in sc.measures if "name" in m}
    for m in measures:
        if m["name"] in taken:
            raise SystemExit(f"{results / 'scenario.toml'}: already has a measure named "
                             f"{m['name']!r}")
    optimizer = {"popsize": popsize, "sigma": sigma, "max_generations": max_generations}
    out = sc.with_changes(name=name, search=DEFAULTS["search"],
                          controller={"init": "start.par", "use_init_std": False},
                          optimizer=optimizer,
                          measures=[*sc.measures, *measures])
    return out.to_toml()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("results", type=Path, help="a results folder (scenario.toml, best.par)")
    ap.add_argument("out", type=Path, help="the new run's folder (made; must not hold a scenario)")
    ap.add_argument("--name", help="the scenario's name (default: <folder>_searched_on)")
    ap.add_argument("--measure", type=measure_spec, action="append", default=[],
                    help="a term to add, TYPE:NAME:WEIGHT[:KEY=VALUE,...] (repeatable)")
    ap.add_argument("--popsize", type=int, default=32)
    ap.add_argument("--sigma", type=float, default=0.01)
    ap.add_argument("--max-generations", type=int, default=60)
    ap.add_argument("--start", type=Path, help="the start (default: the folder's best.par)")
    args = ap.parse_args(argv)
    best = args.start or args.results / "best.par"
    if not best.is_file():
        raise SystemExit(f"{best}: no such file (a results folder has best.par)")
    if (args.out / "scenario.toml").exists():
        raise SystemExit(f"{args.out / 'scenario.toml'}: exists; choose a new folder")
    name = args.name or f"{args.results.name}_searched_on"
    text = search_on_scenario(args.results, name, args.measure, args.popsize, args.sigma,
                              args.max_generations)
    args.out.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(best, args.out / "start.par")
    atomic_write_text(args.out / "scenario.toml", text)
    command = ["python", "-m", "stsbio", "optimize", "scenario.toml", "--out", "run",
               "--seeds", "1", "--workers", "2", "--resume", "--popsize", str(args.popsize),
               "--sigma", str(args.sigma), "--max-generations", str(args.max_generations),
               "--init", "start.par", "--score-start"]
    atomic_write_text(args.out / "command.txt",
                      f"# {args.results}'s objective from {best} (start.par), in this folder:\n"
                      f"{shlex.join(command)}\n")
    print(f"{args.out / 'scenario.toml'}: {name}; run it: cd {args.out} && {shlex.join(command)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
