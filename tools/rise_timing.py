"""When a solution rises, and how high its pelvis is when the study starts asking.

    python tools/rise_timing.py SCENARIO PAR [--seat H] [--at 1.5] [--shift NAME=OFFSET ...]

Replays ``PAR`` (its best column) on ``SCENARIO``'s chair (or on one seat of ``H`` m) and
prints the rise's time (the pelvis mass centre 3 cm above its start), the pelvis height at
``--at`` s (the study's stand window opens at 1.5 s) and its lowest after, and the run's end.
``--shift`` replays it with a parameter moved (``P1.duration=-0.01``: the lean-to-rise
transition 10 ms earlier).  AC's seat ladder: every step's lowest pelvis after 1.5 s is
at 1.5 s itself, its rise at 1.20-1.26 s on every seat (curriculum/runs/README.md).
"""
from __future__ import annotations

import argparse

import numpy as np

RISE_UP = 0.03  # m: the pelvis this far above its start: risen


def rise_timing(scenario, values: dict, at: float = 1.5) -> dict:
    """``{"rise": s, "at": m, "lowest_after": m, "end": s}`` of one replay."""
    from stsbio.scenario import SimulationObjective
    obj = SimulationObjective(scenario)
    ev = obj.evaluate({n: values[n] for n in obj.template.names})
    rec = ev.record
    h = rec.pelvis_height
    up = np.flatnonzero(h > h[0] + RISE_UP)
    after = rec.t >= at - 1e-12
    return {"rise": float(rec.t[up[0]]) if up.size else float("nan"),
            "at": float(np.interp(at, rec.t, h)) if rec.t[-1] >= at else float("nan"),
            "lowest_after": float(np.nanmin(h[after])) if after.any() else float("nan"),
            "end": float(ev.end_time)}


def main(argv=None) -> None:
    from stsbio.control import ParameterSet
    from stsbio.scenario import load_scenario
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("scenario")
    p.add_argument("par")
    p.add_argument("--seat", type=float, help="one seat height (m) instead of the scenario's")
    p.add_argument("--at", type=float, default=1.5, help="time the pelvis height is read (s)")
    p.add_argument("--shift", action="append", default=[], metavar="NAME=OFFSET")
    a = p.parse_args(argv)
    sc = load_scenario(a.scenario)
    if a.seat is not None:
        sc = sc.with_changes(chair={"seat_heights": None, "seat_height": a.seat})
    par = ParameterSet.read_par(a.par)
    values = {n: par[n] for n in par.names}
    for s in a.shift:
        name, _, offset = s.partition("=")
        if name not in values:
            raise SystemExit(f"--shift {s}: {a.par} has no parameter {name!r}")
        values[name] += float(offset)
    r = rise_timing(sc, values, a.at)
    print(f"rise (pelvis +{RISE_UP * 100:.0f} cm) {r['rise']:.3f} s; pelvis {r['at']:.3f} m at "
          f"{a.at:g} s, lowest after {r['lowest_after']:.3f} m; ran to {r['end']:.2f} s")


if __name__ == "__main__":
    main()
