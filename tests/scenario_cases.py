"""A short planar scenario for tests that need a real (but quick) sit-to-stand objective."""
from __future__ import annotations

from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
INIT = REPO / "studies" / "planar" / "init" / "H1120_sts_init.par"

SHORT = """
name = "short"
[model]
file = "H1120_planar"
[simulation]
duration = {duration}
[controller]
gains = "H1120"
symmetric = true
motor_feedback = "body"
init = "{init}"
use_init_std = false
[[measures]]
type = "PelvisHeight"
start_time = 0.0
weight = 10
[[measures]]
type = "CubedMuscleActivation"
weight = 1
[[measures]]
type = "Wang2012"
weight = 0.001
[optimizer]
popsize = 4
max_generations = 2
"""




def write_short_scenario(folder: Path, duration: float = 0.15, name: str = "short.toml") -> Path:
    """``folder/name``: H1120_planar, the planar study's initial guess, ``duration`` s."""
    p = Path(folder) / name
    p.write_text(SHORT.format(init=INIT, duration=duration))
    return p
