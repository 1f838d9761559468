"""``stsbio model check MODEL [--json] [--full-range] [--samples N]``: sanity checks of a
model (mass, standing height, moment-arm signs, fiber lengths, contact pairs); exit 0 when
no anomaly is found, 1 otherwise (2 for unreadable models, via :func:`stsbio.cli.main`).

``stsbio model export MODEL --out FILE.osim [--chair normal|low|none] [--armrests]``: write
the model as an OpenSim 4 file that OpenSim 4.6 (and its GUI) loads, optionally with the
chair's seat and armrest boxes and contact pairs added (:func:`stsbio.chair.add_environment`).
stsbio-only elements (ContactBox, ContactCapsule, ContactForce) are written as ``stsbio``
XML comments, which OpenSim skips and stsbio reads back (see :mod:`stsbio.osim.writer`)."""
from __future__ import annotations

import json

from ..models import resolve_model_path


def add_parser(sub) -> None:
    p = sub.add_parser("model", help="model tools (check, export)")
    msub = p.add_subparsers(dest="model_command", required=True)
    c = msub.add_parser("check", help="check a model: mass, height, moment-arm signs, "
                                      "fiber lengths, contacts; exit 1 on anomalies")
    c.add_argument("model", help="an .osim file, or the name of a model shipped with stsbio")
    c.add_argument("--json", action="store_true", help="print machine-readable JSON")
    c.add_argument("--full-range", action="store_true",
                   help="sample moment arms over the whole joint-limit range, not the "
                        "sit-to-stand functional range")
    c.add_argument("--samples", type=int, default=13,
                   help="samples per coordinate range (default 13)")
    e = msub.add_parser("export", help="write the model as an .osim file OpenSim 4.6 loads "
                                       "(stsbio-only contact elements as XML comments)")
    e.add_argument("model", help="an .osim file, or the name of a model shipped with stsbio")
    e.add_argument("--out", required=True, help="output .osim file")
    e.add_argument("--chair", choices=("none", "normal", "low"), default="none",
                   help="add the chair (seat boxes and contact pairs; default none)")
    e.add_argument("--armrests", action="store_true", help="with --chair: add armrests")


def run(args) -> int:
    if args.model_command == "check":
        return _check(args)
    if args.model_command == "export":
        return _export(args)
    raise ValueError(f"unknown model sub-command {args.model_command!r}")  # pragma: no cover


def _check(args) -> int:
    from ..model_check import check_model, format_report, report_dict
    if args.samples < 2:
        raise SystemExit("stsbio model check: error: --samples must be at least 2")
    rep = check_model(str(resolve_model_path(args.model)), n_samples=args.samples,
                      full_range=args.full_range)
    if args.json:
        print(json.dumps(report_dict(rep), indent=2))
    else:
        print(format_report(rep))
    return 0 if rep.ok else 1


def _export(args) -> int:
    from ..chair import Chair, add_environment
    from ..osim import read_osim, write_osim
    spec = read_osim(str(resolve_model_path(args.model)))
    if args.chair != "none":
        spec = add_environment(spec, Chair.named(args.chair, armrests=args.armrests))
    elif args.armrests:
        raise SystemExit("stsbio model export: error: --armrests needs --chair normal|low")
    write_osim(spec, args.out)
    skipped = sum(1 for g in spec.contact_geometry if type(g).__name__ in ("ContactBoxSpec",
                                                                          "ContactCapsuleSpec"))
    skipped += sum(1 for f in spec.forces if type(f).__name__ == "ContactForceSpec")
    print(f"wrote {args.out}: {len(spec.bodies)} bodies, {len(spec.coordinates())} "
          f"coordinates, {len(spec.muscles())} muscles; {skipped} stsbio-only contact "
          "elements written as comments (OpenSim skips them)")
    return 0
