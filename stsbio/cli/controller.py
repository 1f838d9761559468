"""``stsbio controller describe SCENARIO [--json]``: every controller parameter and the count.

Lists each parameter of the scenario's reflex controller with its category, the sensor it
reads and that sensor's delay (Table 1), its initial value and prior (mean, std, bounds),
then the count per category and in total (the thesis's 3-D model has 1033).
"""
from __future__ import annotations

import json


def add_parser(sub) -> None:
    p = sub.add_parser("controller", help="inspect a scenario's reflex controller")
    s = p.add_subparsers(dest="action", required=True)
    d = s.add_parser("describe", help="list every parameter and the count")
    d.add_argument("scenario", help="scenario .toml file")
    d.add_argument("--json", action="store_true", help="print JSON")


def describe(scenario_path: str) -> dict:
    from ..control import ReflexController
    from ..control.layout import _Wiring
    from ..scenario import build, load_scenario
    s = build(load_scenario(scenario_path))
    t = s.template
    wiring = _Wiring(s.layout)
    ctrl = ReflexController(s.layout, t)
    reads: dict[str, tuple[str, float]] = {}
    for name, sensor, delay in ctrl.describe():
        reads.setdefault(name, (sensor, delay))
    rows = []
    for i, n in enumerate(t.names):
        sensor, delay = reads.get(n, ("", None))
        rows.append({"name": n, "category": wiring.categories.get(n, ""), "sensor": sensor,
                     "delay_ms": None if delay is None else round(delay * 1000, 3),
                     "value": float(t.value[i]), "mean": float(t.mean[i]),
                     "std": float(t.std[i]), "min": float(t.min[i]), "max": float(t.max[i])})
    return {"scenario": scenario_path, "model": s.model.name, "parameters": rows,
            "count": len(rows), "free": int(t.n_free),
            "by_category": ReflexController.parameter_breakdown(s.layout)}


def run(args) -> int:
    info = describe(args.scenario)
    if args.json:
        print(json.dumps(info, indent=2))
        return 0
    print(f"{'parameter':<40}{'category':<18}{'sensor':<7}{'delay ms':>9}{'value':>12}"
          f"{'std':>10}  bounds")
    for r in info["parameters"]:
        d = "" if r["delay_ms"] is None else f"{r['delay_ms']:g}"
        print(f"{r['name']:<40}{r['category']:<18}{r['sensor']:<7}{d:>9}{r['value']:>12.5g}"
              f"{r['std']:>10.3g}  [{r['min']:g}, {r['max']:g}]")
    print()
    for k, v in info["by_category"].items():
        print(f"{k:<24}{v:>6}")
    print(f"{'total':<24}{info['count']:>6}   ({info['free']} free)")
    return 0
