"""Cross-scores: each solution scored on its sibling conditions' objectives.

A comparison between conditions (does knee unloading lower the knee load?) means something
only if each condition's solution is the best we have for that condition's objective.  The
normal-seat and knee-unloading conditions of a strategy share their chair and initial pose,
so each one's solution can be replayed under the other's objective.  Where a sibling's
solution scores better on a condition's objective than the condition's own solution, the
own search stopped short of what is known, and the difference between the two conditions
is partly the searches' luck rather than the condition (CMA-ES warm starts, thesis 3.4:
"subsequent optimizations were performed with the best previous result").

Conditions whose chair or initial pose differ (the lower seat) are not cross-scored: a rise
made for one seat falls from the other, which says nothing about either search.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["CrossScore", "cross_scores", "cross_checks", "CHECK_NAME"]

#: the name of a condition's cross-score check, after "<strategy>_<condition>: "
CHECK_NAME = "best of its strategy's solutions on its objective"


@dataclass(frozen=True)
class CrossScore:
    strategy: str
    objective: str        # the condition whose objective scores (its solution's scenario)
    solution: str         # the condition whose solution is scored
    own_fitness: float    # the objective's own solution's fitness
    fitness: float        # the other solution's fitness on it (NaN: not scored, see status)
    status: str           # how the other solution's simulation ended

    @property
    def beats_own(self) -> bool:
        return self.fitness < self.own_fitness


def _comparable(a, b) -> bool:
    """Same model, chair and initial pose: one solution's rise starts where the other's does."""
    return all(a.sections.get(s) == b.sections.get(s) for s in ("chair", "pose", "model"))


def cross_scores(replays: dict, strategies) -> list:
    """``replays``: ``"AC_normal"`` -> :class:`~stsbio.study.replay.Replay`.  Every ordered
    pair of one strategy's replayed conditions with a comparable scenario is scored, with
    the scenario and parameter values each replay ran with."""
    from ..scenario import SimulationObjective
    out = []
    for s in strategies:
        own = {k: rp for k, rp in replays.items() if rp.condition.strategy == s}
        scen = {k: rp.setup.scenario for k, rp in own.items()}
        for k, rp in own.items():
            others = [j for j in own if j != k and _comparable(scen[k], scen[j])]
            if not others:
                continue
            objective = SimulationObjective(scen[k])
            names = objective.template.names
            for j in others:
                par = own[j].parameters
                missing = sum(1 for n in names if n not in par)
                if missing:   # another controller layout: not scored, and the check says so
                    fitness, status = math.nan, f"lacks {missing} of the objective's parameters"
                else:
                    ev = objective.evaluate({n: float(par[n]) for n in names})
                    fitness, status = float(ev.fitness), str(ev.status)
                out.append(CrossScore(s, rp.condition.condition, own[j].condition.condition,
                                      float(rp.evaluation.fitness), fitness, status))
    return out


def cross_checks(scores) -> list:
    """One check per scored objective: no sibling's solution scores better on it."""
    from .acceptance import Check
    by = {}
    for x in scores:
        by.setdefault((x.strategy, x.objective), []).append(x)
    out = []
    for (s, cond), xs in by.items():
        value = "; ".join(f"{x.strategy}_{x.solution}'s solution "
                          + (f"{x.fitness:.4g}" if math.isfinite(x.fitness) else x.status)
                          + f" against its own {x.own_fitness:.4g}" for x in xs)
        beaten = any(x.beats_own for x in xs)
        unscored = any(not math.isfinite(x.fitness) for x in xs)
        out.append(Check(f"{s}_{cond}: {CHECK_NAME}",
                         "no sibling condition's solution (same chair and pose) scores "
                         "better on this condition's objective",
                         False if beaten else (None if unscored else True), value))
    return out
