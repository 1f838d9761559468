"""What a replayed solution's fitness is made of: its effort terms against the rest.

The thesis's objective is effort with the task as constraints; ours is a weighted sum
(studies/sts3d/base.toml) in which the penalties (the GRF peak, the seat-off time, the arm
pose of a strategy, the knee load of an unloaded condition) can outweigh the effort
measures many times over.  Where they do, the search was spent on the penalties, and the
metabolic energy of Table 3 is what the solution happens to cost rather than what it
minimized; a lower seat may then cost less.  The report shows the share per solution.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["FitnessTerms", "fitness_terms"]


@dataclass(frozen=True)
class FitnessTerms:
    fitness: float
    effort: float       # the effort measures' weighted scores, summed (every seat)
    largest: tuple      # ((measure, score), ...): every term, largest first, seats summed

    @property
    def effort_share(self) -> float:
        return self.effort / self.fitness if self.fitness > 0 else math.nan

    def describe(self, n: int = 3) -> str:
        top = ", ".join(f"{k} {v:.3g}" for k, v in self.largest[:n])
        return (f"fitness {self.fitness:.4g}, of which effort {self.effort:.3g} "
                f"({100 * self.effort_share:.1f} %); largest: {top}")


def fitness_terms(rp) -> FitnessTerms:
    """The terms of a :class:`~stsbio.study.replay.Replay`'s fitness (a scenario scored on
    several seats keys its scores ``"<height>:<measure>"``; they are summed per measure).
    A final run's ([final] hold) terms are what its fitness counts: the effort, and each
    held measure's excess over its start."""
    from ..scenario.objective import measure_name
    effort_names = {m.name for m in rp.setup.measures if m.effort}
    per = {}
    for key, score in rp.evaluation.scores.items():
        name = measure_name(key)
        per[name] = per.get(name, 0.0) + float(score)
    effort = sum(v for k, v in per.items() if k in effort_names)
    largest = tuple(sorted(((k, v) for k, v in per.items() if v > 0),
                           key=lambda kv: -kv[1]))
    return FitnessTerms(float(rp.evaluation.fitness), effort, largest)
