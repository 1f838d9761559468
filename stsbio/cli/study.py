"""``stsbio study [--study sts3d|planar|PATH] [--out DIR]``: replay a study's solutions (no
optimization) and write its report (default ``study_report/``).

``--optimize [--into DIR] [--runs N] [--scheduler ADDR] [--max-generations G]`` regenerates
the solutions first (normal seat, then low seat and knee unloading, warm-started; each
condition's chain of runs in order; resumable; wall time per condition in its folder), then
writes the report.  ``--into DIR`` does it in a copy of the study without its results, so
the shipped solutions stay as they are.
"""
from __future__ import annotations


def add_parser(sub) -> None:
    p = sub.add_parser("study", help="replay a study's solutions and write its report")
    p.add_argument("--study", default="sts3d",
                   help="a shipped study (sts3d, planar), a study folder or study.toml")
    p.add_argument("--out", default="study_report", help="report folder (study_report/)")
    p.add_argument("--optimize", action="store_true",
                   help="regenerate every solution first (hours for sts3d)")
    p.add_argument("--into", help="with --optimize: copy the study (without its results) to "
                   "this folder and optimize there, leaving the shipped solutions alone")
    p.add_argument("--runs", type=int, default=1, help="CMA-ES runs (seeds) per condition")
    p.add_argument("--scheduler", help="dask scheduler address (tcp://host:port) to evaluate "
                   "candidates on; default: a local process pool")
    p.add_argument("--max-generations", type=int, help="override the scenarios' limit")
    p.add_argument("--workers", type=int, help="local worker processes")
    p.add_argument("--serial", action="store_true", help="evaluate candidates in this process")
    p.add_argument("--no-animation", action="store_true", help="skip the GIFs (faster)")


def run(args) -> int:
    from ..study import load_study
    from ..study.batch import optimize_study
    from ..study.report import write_study_report
    study = load_study(args.study)
    if args.runs < 1:
        raise SystemExit("stsbio study: error: --runs must be >= 1")
    if args.into and not args.optimize:
        raise SystemExit("stsbio study: error: --into goes with --optimize")
    if args.optimize:
        if args.into:
            from ..study.batch import fresh_copy
            study = fresh_copy(study, args.into)
        optimize_study(study, runs=args.runs, scheduler=args.scheduler,
                       max_generations=args.max_generations, workers=args.workers,
                       evaluator="serial" if args.serial else None, command=_command(args))
    write_study_report(study, args.out, animation=not args.no_animation)
    return 0


def _command(args) -> str:
    """The ``stsbio study`` command line that these arguments mean (for command.txt)."""
    import shlex
    parts = ["stsbio", "study", "--study", args.study, "--optimize", "--runs", str(args.runs)]
    for flag, value in (("--into", args.into), ("--scheduler", args.scheduler),
                        ("--workers", args.workers),
                        ("--max-generations", args.max_generations)):
        if value is not None:
            parts += [flag, str(value)]
    if args.serial:
        parts.append("--serial")
    return " ".join(shlex.quote(p) for p in parts)
