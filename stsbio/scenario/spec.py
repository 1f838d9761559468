"""Scenario files: what one predictive simulation (and its optimization) is made of.

A scenario is a TOML file (or the same structure as a dict, for scripted batches)::

    name = "H1120_normal"
    [model]
    file = "H1120_planar"            # a shipped model name, or a path relative to this file
    [chair]
    seat = "normal"                  # "normal" | "low"; or seat_height = 0.514 (m)
    seat_heights = [0.465, 0.44]     # optional: score each candidate on every one of these
                                     # seats (m), fitness their mean; the first is the
                                     # nominal one (the trajectory, the report's replay)
    armrests = false
    [pose]
    strategy = "AC"                  # AC | AS | AP | TP (seated initial pose)
    posture = "seated"               # or "standing": upright, the strategy's arms, feet
    lean_deg = 3.0                   # flat, leaning forward lean_deg about the ankles
    coordinates_deg = {}             # rotational coordinates set over the recipe's pose
                                     # (deg), e.g. {elbow_flex_r = 90.0}
    shank_back_deg = 0.0             # shanks turned back about the knees (knee flexed,
                                     # ankle dorsiflexed): feet drawn back under the seat
    [simulation]
    duration = 3.0                   # s
    dt = 0.001                       # s
    fall_height = 0.8                # stop when the COM is below this (m) ...
    fall_after = 1.5                 # ... after this time (s)
    [controller]
    gains = "thesis"                 # "thesis" (KL, KF; 1033 parameters in 3-D) | "H1120"
    symmetric = false
    per_side_limbs = []              # with symmetric: limbs ("upper") kept per side
    motor_feedback = "joint"         # torso PD on the joint angle | "body" (global)
    init = "init/start.par"          # initial mean/std (SCONE .par), relative to this file
    init_use_best = true             # the .par's best values are the mean (else its mean)
    use_init_std = true
    init_std_factor = 1.0
    states = ["P1", "P2"]            # controller states in sequence (one duration each
                                     # but the last is optimized)
    [search]                         # optional: which parameters are searched, and the
    states = ["P3"]                  # start's hand changes (stsbio.control.search_space)
    [robust]                         # optional: score each candidate again (on every seat)
    offsets = { "P1.duration" = [-0.01] }   # with one parameter shifted by each offset;
                                     # fitness the mean of every run
    [final]                          # optional: a final run (thesis 3.4): effort alone,
    hold = true                      # every other measure held at the start's score
    hold_factor = 10.0               # (stsbio.scenario.final_run): above it by more
    hold_margin = 0.5                # than the margin and 2 % (the tolerance) counts
    hold_tolerance = 0.02            # 10 times
    [[measures]]
    type = "PelvisHeight"
    weight = 10
    [optimizer]
    popsize = 10
    sigma = 1.0
    max_generations = 1000
    score_start = false              # true: the start point is scored too, the best until
                                     # a candidate beats it (stsbio.optimize.run)

Every key is checked; an unknown or mistyped key is an error that names the file and the
key (TOML gives no line numbers for values, the key path is what locates them).
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Optional, Union

from ..errors import StsbioError

__all__ = ["ScenarioError", "Scenario", "load_scenario", "DEFAULTS"]


class ScenarioError(StsbioError, ValueError):
    """A malformed scenario; names the file and the key."""


DEFAULTS: Mapping[str, Mapping[str, Any]] = {
    "model": {"file": None},
    "chair": {"seat": "normal", "seat_height": None, "seat_heights": None, "armrests": None,
              "armrest_height": None, "armrest_x": None, "armrest_z": None},
    "pose": {"strategy": "AC", "seat": None, "posture": "seated", "lean_deg": 3.0,
             "coordinates_deg": {}, "shank_back_deg": 0.0},
    "simulation": {"duration": 3.0, "dt": 0.001, "fall_height": 0.8, "fall_after": 1.5,
                   "joint_load_every": 10, "record_every": 1},
    "controller": {"gains": "thesis", "symmetric": False, "per_side_limbs": [],
                   "motor_feedback": "joint",
                   "motor_dofs": None, "init": None, "use_init_std": True, "init_use_best": True,
                   "init_std_factor": 1.0, "init_std_offset": 0.0, "control_step": 0.001,
                   "priors": {}, "states": ["P1", "P2"]},
    "search": {"states": [], "arm_states": [], "parameters": [], "std": {}, "arm_std": None,
               "scale": {}, "shift": {}, "quiet_arms": False, "arms_from": None, "hold_arms": False},
    "robust": {"offsets": {}},
    # stsbio.scenario.final_run: effort alone, every other measure held at the start's score
    "final": {"hold": False, "hold_factor": 10.0, "hold_margin": 0.5, "hold_tolerance": 0.02},
    # stsbio.scenario.seat_lowering: the seat lowered from [chair] seat_height to ``to``
    "seat_lowering": {"to": None, "step": 0.0005, "quorum": 0.25, "patience": 6,
                      "stand_height": 0.85, "finish_height": None},
    "optimizer": {"popsize": 10, "sigma": 1.0, "seed": 1, "max_generations": 1000,
                  "min_progress": 1e-4, "min_progress_window": 500, "max_errors": None,
                  "evaluator": "process", "workers": None, "score_start": False},
}
#: sections a file leaves out when they hold only the defaults
OPTIONAL_SECTIONS = ("search", "robust", "seat_lowering", "final")
#: keys a file leaves out when they hold their (empty) default: added after the shipped
#: scenarios were written, so those files keep their text
OPTIONAL_KEYS = ("per_side_limbs", "hold_arms", "shank_back_deg", "score_start")
_TYPES = {"duration": float, "dt": float, "fall_height": float, "fall_after": float,
          "joint_load_every": int, "record_every": int, "symmetric": bool,
          "use_init_std": bool, "init_use_best": bool, "init_std_factor": float, "init_std_offset": float,
          "control_step": float, "popsize": int, "sigma": float, "seed": int,
          "max_generations": int, "min_progress": float, "min_progress_window": int,
          "posture": str, "lean_deg": float, "shank_back_deg": float, "states": list,
          "arm_states": list,
          "per_side_limbs": list,
          "parameters": list,
          "arm_std": float, "quiet_arms": bool, "arms_from": str,
          "hold_arms": bool, "score_start": bool, "offsets": dict, "to": float, "step": float,
          "quorum": float,
          "patience": int, "stand_height": float, "finish_height": float,
          "hold": bool, "hold_factor": float, "hold_margin": float,
          "hold_tolerance": float}


@dataclass
class Scenario:
    """A checked scenario.  ``base_dir`` resolves relative paths (the file's folder)."""

    name: str
    sections: dict
    measures: list
    source: Optional[Path] = None
    base_dir: Path = field(default_factory=Path.cwd)

    def __getitem__(self, section: str) -> dict:
        return self.sections[section]

    def path(self, value: Optional[str]) -> Optional[Path]:
        """A path from the scenario, relative to its folder (None stays None)."""
        if value is None:
            return None
        p = Path(value)
        return p if p.is_absolute() else self.base_dir / p

    def with_changes(self, **sections) -> "Scenario":
        """A copy with some settings replaced: ``with_changes(chair={"seat": "low"})``."""
        raw = self.to_dict()
        for sec, values in sections.items():
            if sec == "measures":
                raw["measures"] = list(values)
            elif sec == "name":
                raw["name"] = values
            else:
                raw.setdefault(sec, {}).update(values)
        return from_dict(raw, where=str(self.source or "<scenario>"), base_dir=self.base_dir,
                         source=self.source)

    def to_dict(self) -> dict:
        out = {"name": self.name}
        out.update(copy.deepcopy(self.sections))
        out["measures"] = [dict(m) for m in self.measures]
        return out

    def to_toml(self) -> str:
        """The scenario as TOML text (what a results folder stores)."""
        lines = [f"name = {_toml_value(self.name)}"]
        for sec, values in self.sections.items():
            if sec in OPTIONAL_SECTIONS and values == DEFAULTS[sec]:
                continue
            lines += ["", f"[{sec}]"]
            for k, v in values.items():
                if v is None or (k in OPTIONAL_KEYS and v == DEFAULTS[sec][k]):
                    continue
                if isinstance(v, Mapping):
                    if v:
                        inner = ", ".join(f"{_key(kk)} = {_toml_value(vv)}" for kk, vv in v.items())
                        lines.append(f"{k} = {{ {inner} }}")
                    continue
                lines.append(f"{k} = {_toml_value(v)}")
        for m in self.measures:
            lines += ["", "[[measures]]"]
            lines += [f"{k} = {_toml_value(v)}" for k, v in m.items()]
        return "\n".join(lines) + "\n"


def _key(k: str) -> str:
    return k if k.replace("_", "").replace("-", "").isalnum() else _toml_value(k)


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int,)):
        return str(v)
    if isinstance(v, float):
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    s = str(v).replace("\\", "\\\\").replace('"', '\\"')
    return f'"{s}"'


def _check_search(sec: dict, states: list, where: str) -> None:
    import re
    for key in ("states", "arm_states"):
        bad = [x for x in sec[key] if x not in states]
        if bad:
            raise ScenarioError(f"{where}: [search] {key}: {bad} not among [controller] "
                                f"states {states}")
    for key, entry in (("std", "parameter = std"), ("scale", "regex = factor"),
                       ("shift", "regex = offset")):
        table = sec[key]
        if not isinstance(table, dict) or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) for v in table.values()):
            raise ScenarioError(f"{where}: [search] {key} = {table!r}: expected a table of "
                                f"{entry}")
        sec[key] = {k: float(v) for k, v in table.items()}
    for key in ("scale", "shift"):
        for pattern in sec[key]:
            try:
                re.compile(pattern)
            except re.error as err:
                raise ScenarioError(f"{where}: [search] {key} {pattern!r}: not a regular "
                                    f"expression: {err}") from None
    if sec["arms_from"] == "":
        raise ScenarioError(f"{where}: [search] arms_from = '': expected a .par file's path")
    if sec["arm_std"] is not None and not sec["arm_std"] > 0:
        raise ScenarioError(f"{where}: [search] arm_std must be > 0, got {sec['arm_std']}")


def load_scenario(path: Union[str, Path]) -> Scenario:
    """Read and check a scenario TOML file."""
    from ..toml_file import read_toml
    path = Path(path)
    raw = read_toml(path, ScenarioError, "scenario")
    return from_dict(raw, where=str(path), base_dir=path.resolve().parent, source=path)


def from_dict(raw: Mapping, where: str = "<scenario>", base_dir: Optional[Path] = None,
              source: Optional[Path] = None) -> Scenario:
    """Check a scenario given as a dict (the structure of the TOML file)."""
    from ..measures import make_measure
    raw = dict(raw)
    name = raw.pop("name", None) or (source.stem if source else "scenario")
    measures = raw.pop("measures", [])
    sections = {}
    for sec, defaults in DEFAULTS.items():
        given = raw.pop(sec, {})
        if not isinstance(given, Mapping):
            raise ScenarioError(f"{where}: [{sec}] must be a table")
        unknown = sorted(set(given) - set(defaults))
        if unknown:
            raise ScenarioError(f"{where}: [{sec}] unknown key(s) {unknown}; known: "
                                f"{sorted(defaults)}")
        values = copy.deepcopy(dict(defaults))
        for k, v in given.items():
            want = _TYPES.get(k)
            if want is float and isinstance(v, int) and not isinstance(v, bool):
                v = float(v)
            if v is None and defaults[k] is None:
                pass
            elif want is not None and not isinstance(v, want) or \
                    (want is int and isinstance(v, bool)):
                raise ScenarioError(f"{where}: [{sec}] {k} = {v!r}: expected "
                                    f"{want.__name__}")
            values[k] = v
        sections[sec] = values
    if raw:
        raise ScenarioError(f"{where}: unknown top-level key(s) {sorted(raw)}; known: name, "
                            f"measures, {', '.join(DEFAULTS)}")
    if sections["model"]["file"] is None:
        raise ScenarioError(f"{where}: [model] file is required")
    if not isinstance(measures, list) or not measures:
        raise ScenarioError(f"{where}: at least one [[measures]] table is required")
    first = {}   # a measure's name -> the number of the table that first used it
    for i, m in enumerate(measures):
        try:
            measure = make_measure(m)
        except (TypeError, ValueError) as err:
            raise ScenarioError(f"{where}: [[measures]] #{i + 1}: {err}") from None
        # the objective keys scores by name: a second measure of the same name would
        # silently replace the first one's score
        if measure.name in first:
            raise ScenarioError(f"{where}: [[measures]] #{i + 1}: name {measure.name!r} is "
                                f"already measure #{first[measure.name]}'s; give each "
                                "measure its own name")
        first[measure.name] = i + 1
    sim = sections["simulation"]
    for k in ("duration", "dt"):
        if not sim[k] > 0:
            raise ScenarioError(f"{where}: [simulation] {k} must be > 0, got {sim[k]}")
    c = sections["controller"]
    if c["gains"] not in ("thesis", "H1120"):
        raise ScenarioError(f"{where}: [controller] gains = {c['gains']!r}: expected "
                            "'thesis' or 'H1120'")
    if c["motor_feedback"] not in ("joint", "body"):
        raise ScenarioError(f"{where}: [controller] motor_feedback = "
                            f"{c['motor_feedback']!r}: expected 'joint' or 'body'")
    states = c["states"]
    if not states or not all(isinstance(x, str) and x for x in states) or \
            len(set(states)) != len(states):
        raise ScenarioError(f"{where}: [controller] states = {states!r}: expected a list of "
                            "distinct names")
    _check_search(sections["search"], states, where)
    offsets = sections["robust"]["offsets"]
    for k, v in offsets.items():
        if not isinstance(v, list) or not v or not all(
                isinstance(d, (int, float)) and not isinstance(d, bool) and d != 0 for d in v):
            raise ScenarioError(f"{where}: [robust] offsets {k} = {v!r}: expected a non-empty "
                                "list of non-zero offsets")
        offsets[k] = [float(d) for d in v]
    heights = sections["chair"]["seat_heights"]
    if heights is not None:
        if not isinstance(heights, list) or not heights or not all(
                isinstance(h, (int, float)) and not isinstance(h, bool) and h > 0
                for h in heights):
            raise ScenarioError(f"{where}: [chair] seat_heights = {heights!r}: expected a "
                                "non-empty list of seat heights > 0 (m)")
        if sections["chair"]["seat_height"] is not None:
            raise ScenarioError(f"{where}: [chair] seat_height and seat_heights: give one "
                                "(seat_heights' first is the nominal seat)")
        sections["chair"]["seat_heights"] = [float(h) for h in heights]
    _check_seat_lowering(sections, measures, where)
    final = sections["final"]
    if not final["hold_factor"] > 0 or not final["hold_margin"] >= 0 or \
            not final["hold_tolerance"] >= 0:
        raise ScenarioError(f"{where}: [final] hold_factor = {final['hold_factor']}, "
                            f"hold_margin = {final['hold_margin']}, hold_tolerance = "
                            f"{final['hold_tolerance']}: expected a factor > 0, a margin "
                            "and a tolerance >= 0")
    over = sections["pose"]["coordinates_deg"]
    if not isinstance(over, dict) or not all(isinstance(v, (int, float)) and
                                             not isinstance(v, bool) for v in over.values()):
        raise ScenarioError(f"{where}: [pose] coordinates_deg = {over!r}: expected a table "
                            "of coordinate = degrees")
    if sections["pose"]["posture"] not in ("seated", "standing"):
        raise ScenarioError(f"{where}: [pose] posture = {sections['pose']['posture']!r}: "
                            "expected 'seated' or 'standing'")
    return Scenario(str(name), sections, [dict(m) for m in measures], source,
                    base_dir or Path.cwd())


def _check_seat_lowering(sections, measures, where) -> None:
    low = sections["seat_lowering"]
    if low["to"] is None:
        return
    start = sections["chair"]["seat_height"]
    if start is None:
        raise ScenarioError(f"{where}: [seat_lowering] needs [chair] seat_height (the first "
                            "seat; seat_heights is for candidates scored on several at once)")
    if not 0 < low["to"] <= start:   # to == start: search on the target until one finishes
        raise ScenarioError(f"{where}: [seat_lowering] to = {low['to']}: expected a seat "
                            f"at or below [chair] seat_height = {start} m")
    if not low["step"] > 0 or not 0 < low["quorum"] <= 1 or low["patience"] < 1:
        raise ScenarioError(f"{where}: [seat_lowering] expected step > 0, 0 < quorum <= 1 "
                            f"and patience >= 1, got {low['step']}, {low['quorum']}, "
                            f"{low['patience']}")
    if sections["optimizer"]["score_start"]:
        # each generation's count of standing candidates decides the next seat: an extra
        # candidate, scored on the first seat only, would count in that quorum
        raise ScenarioError(f"{where}: [seat_lowering] does not take [optimizer] score_start "
                            "(or --score-start)")
    names = {m.get("name", m.get("type")) for m in measures}
    missing = [n for n in ("Survival", "stands_through") if n not in names]
    if missing:
        raise ScenarioError(f"{where}: [seat_lowering] reads whether a candidate stands from "
                            f"the measures Survival and stands_through; missing {missing}")
