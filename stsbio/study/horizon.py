"""Whether a replayed solution keeps standing after its optimized duration.

The issue's checks look at 1.5 s to the end of the simulation (3 s).  A rise optimized over
a fixed duration owes nothing to the time after it, and CMA-ES exploits that: session 11
found every shipped solution falling, or sinking to a pelvis height of 0.76 m, within one
second after 3 s.  The report shows this beside the checks (informational, not pass/fail),
so that nobody mistakes "stands at 3 s" for a stable stance.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["PAST_WINDOW", "PastWindow", "past_window"]

PAST_WINDOW = 1.0   # s simulated past the optimized duration


@dataclass(frozen=True)
class PastWindow:
    duration: float        # s, the optimized duration
    until: float           # s, simulated up to (duration + PAST_WINDOW)
    end_time: float        # s, where the longer simulation ended
    fell: bool             # it ended early (a fall, the scenario's fall_height)
    lowest_pelvis: float   # m, the lowest pelvis height after ``duration``

    def describe(self) -> str:
        low = (f"lowest pelvis {self.lowest_pelvis:.2f} m after {self.duration:g} s"
               if math.isfinite(self.lowest_pelvis) else "")
        if self.fell:
            return f"falls at {self.end_time:.2f} s" + (f" ({low})" if low else "")
        return f"runs to {self.until:g} s" + (f", {low}" if low else "")


def past_window(rp, extra: float = PAST_WINDOW) -> PastWindow:
    """Re-simulate a :class:`~stsbio.study.replay.Replay`'s parameters ``extra`` s longer
    (its nominal seat, as the replay)."""
    from ..scenario import SimulationObjective, load_scenario
    sc = load_scenario(rp.solution.scenario)
    duration = float(sc["simulation"]["duration"])
    objective = SimulationObjective(sc.with_changes(simulation={"duration": duration + extra}))
    objective = objective.seats[0] if objective.seats else objective
    ev = objective.evaluate({n: rp.parameters[n] for n in objective.template.names})
    rec = ev.record
    after = rec.t > duration
    h = rec.pelvis_height[after]
    low = float(np.nanmin(h)) if h.size and np.isfinite(h).any() else math.nan
    return PastWindow(duration, duration + extra, float(ev.end_time),
                      bool(ev.terminated_early or ev.status != "completed"), low)
