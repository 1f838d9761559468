"""From a Scenario to the things a simulation needs: model, initial state, controller.

``build(scenario)`` returns a :class:`Setup`: the compiled model with the chair, the seated
initial state, the controller layout, its parameter template (with the scenario's ``init``
.par applied) and the measures.  Building takes a fraction of a second; an objective builds
it once per worker process.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np

from ..errors import StsbioError
from .spec import Scenario, ScenarioError

__all__ = ["Setup", "build", "model_path", "controller_layout"]

#: torso dofs that get a PD motor when the model has a CoordinateActuator on them
TORSO_DOFS = ("lumbar_extension", "thorax_extension")


@dataclass
class Setup:
    scenario: Scenario
    model: object
    initial_q: dict
    layout: object
    template: object          # ParameterSet: names, priors and initial values
    measures: list
    notes: tuple = ()         # what an optimization should say before it starts

    def initial_state(self):
        st = self.model.make_state()
        for k, v in self.initial_q.items():
            st.set_coordinate(k, v)
        return st


def model_path(scenario: Scenario) -> Path:
    from ..models import resolve_model_path
    value = scenario["model"]["file"]
    local = scenario.path(value)
    if local is not None and local.exists():
        return local
    try:
        return resolve_model_path(value)
    except FileNotFoundError as err:
        raise ScenarioError(f"{scenario.source or '<scenario>'}: [model] file: {err}") from None


def _chair(scenario: Scenario, spec):
    """The pose recipe's chair for the strategy and seat (MCFB1's AP: armrests where its
    hands rest), with the scenario's [chair] settings applied over it."""
    import dataclasses
    from ..chair import Chair
    from ..poses import default_chair
    c = scenario["chair"]
    strategy = scenario["pose"]["strategy"]
    try:
        base = default_chair(spec, strategy, c["seat"])
    except (ValueError, StsbioError):
        base = Chair.named(c["seat"])
    kw = {k: c[k] for k in ("seat_height", "armrests", "armrest_height", "armrest_x",
                            "armrest_z") if c[k] is not None}
    return dataclasses.replace(base, **kw)


def controller_layout(scenario: Scenario, model):
    from ..control import H1120_GAINS, THESIS_GAINS, ControllerLayout
    c = scenario["controller"]
    have = {getattr(f, "coordinate", None) for f in model.spec.forces
            if type(f).__name__ == "CoordinateActuatorSpec"}
    motors = c["motor_dofs"] if c["motor_dofs"] is not None else [
        d for d in TORSO_DOFS if d in have]
    chains = None
    if c["motor_feedback"] == "body":
        # the body's global (sagittal) orientation: pelvis tilt plus the joints below it
        coords = list(model.coordinate_names)
        chain = [d for d in ("pelvis_tilt",) + TORSO_DOFS if d in coords]
        chains = {d: tuple(chain[:chain.index(d) + 1]) for d in motors if d in chain}
    try:
        return ControllerLayout(
            muscles=model.muscle_names, dof_names=model.coordinate_names,
            motor_dofs=motors, symmetric=c["symmetric"], control_step=c["control_step"],
            per_side_limbs=tuple(c["per_side_limbs"]),
            gains=THESIS_GAINS if c["gains"] == "thesis" else H1120_GAINS,
            states=tuple(c["states"]),
            priors=c["priors"] or None, motor_chains=chains)
    except ValueError as err:
        raise ScenarioError(f"{scenario.source or '<scenario>'}: [controller]: {err}") from None


def _held_by_init(where, init, template, searched) -> tuple:
    """What an optimization should say of its init's std column.  ``searched``: what the
    scenario's template and ``[search]`` section would search with the template's steps.
    With ``use_init_std``, a parameter whose std in the init file is 0 is held: a .par
    written by a run that searched only some states holds every other one at 0, and a run
    started from it with every parameter meant to be searched would search only those
    (session 40 found TP_low's and AP_unloaded's later runs had searched 144 of their 1124
    parameters so).  It is SCONE's rule, but rarely what a warm start means."""
    held = searched & ~(template.std > 0)
    if not held.any():
        return ()
    return (f"{where}: [controller] init {init}: its std column is 0 for {int(held.sum())} "
            f"of the {int(searched.sum())} parameters the scenario searches (first: "
            f"{template.names[int(np.flatnonzero(held)[0])]}), so they are held; "
            "use_init_std = false searches them with the template's std",)


def _template(scenario: Scenario, layout) -> tuple:
    """``(template, notes)``: the controller's parameters with the scenario's start and
    search space applied, and what an optimization of it should say first."""
    from ..control import ParameterSet, ReflexController
    from ..control.parameters import ParameterError, split_sides
    from ..control.search_space import SearchSpace, SearchSpaceError
    t = ReflexController.parameter_template(layout)
    c = scenario["controller"]
    where = scenario.source or "<scenario>"
    search = SearchSpace.from_section(scenario["search"])
    init = scenario.path(c["init"])
    notes = ()
    try:
        if init is not None:
            if not init.exists():
                raise ScenarioError(f"{where}: [controller] init: {init}: no such file")
            arms = None
            if search.arms_from is not None:
                arms_path = scenario.path(search.arms_from)
                if not arms_path.exists():
                    raise ScenarioError(f"{where}: [search] arms_from: {arms_path}: no such file")
                arms = ParameterSet.read_par(arms_path)
            try:
                start = split_sides(ParameterSet.read_par(init), t.names)
            except ParameterError as err:
                raise ScenarioError(f"{where}: [controller] init: {init}: {err}") from None
            if arms is not None:
                try:
                    arms = split_sides(arms, t.names)
                except ParameterError as err:
                    raise ScenarioError(f"{where}: [search] arms_from: {err}") from None
            reference = t.copy()          # the template's steps, for what the init holds
            t.apply_init(search.start(start, arms),
                         use_std=c["use_init_std"],
                         std_factor=c["init_std_factor"], std_offset=c["init_std_offset"],
                         use_best_as_mean=c["init_use_best"])
        elif search.changes_start:
            raise SearchSpaceError("scale, shift, quiet_arms and arms_from change the start: give "
                                   "[controller] init")
        search.apply(t, known_states=tuple(c["states"]))
        if init is not None and c["use_init_std"]:
            search.apply(reference, known_states=tuple(c["states"]))
            notes = _held_by_init(where, init, t, reference.std > 0)
    except SearchSpaceError as err:
        raise ScenarioError(f"{where}: [search] {err}") from None
    return t, notes


def _standing_with_arms(spec, model, seated: dict, lean_deg: float) -> dict:
    """Standing where the seated pose's feet are (feet flat, leaning ``lean_deg`` forward)
    with the seated pose's arm angles (a strategy's arms: AC crossed): the start of a
    standing-balance stage, clear of the chair."""
    import numpy as np
    from ..measures.balance import foot_spheres
    from ..poses import standing_pose
    q = standing_pose(spec, lean_deg=lean_deg)
    for n, v in seated.items():
        if n.startswith(("arm_", "elbow_", "pro_sup")):
            q[n] = v
    idx, loc = foot_spheres(model)
    p = np.empty_like(loc)
    heel = []
    for pose in (seated, q):
        x = np.ascontiguousarray([pose[n] for n in model.coordinate_names], dtype=float)
        model._sys.station_positions(x, idx, loc, p)
        heel.append(p[:, 0].min())
    q["pelvis_tx"] += heel[0] - heel[1]
    return q


def _coordinates_deg(model, over: dict) -> dict:
    """``[pose] coordinates_deg`` as coordinate values (rad); only rotational coordinates."""
    kinds = dict(zip(model.coordinate_names, model.motion_types))
    out = {}
    for name, deg in over.items():
        if name not in kinds:
            raise ValueError(f"coordinates_deg: the model has no coordinate '{name}'")
        if kinds[name] != "rotational":
            raise ValueError(f"coordinates_deg: '{name}' is {kinds[name]}, not rotational")
        out[name] = math.radians(float(deg))
    return out


def build(scenario: Scenario) -> Setup:
    from ..chair import add_environment
    from ..compile import compile_model
    from ..measures import make_measure
    from ..osim import read_osim
    from ..poses import seated_pose
    spec = read_osim(str(model_path(scenario)))
    chair = _chair(scenario, spec)
    spec = add_environment(spec, chair)
    model = compile_model(spec)
    p = scenario["pose"]
    seat = p["seat"] or scenario["chair"]["seat"]
    try:
        q0 = seated_pose(spec, p["strategy"], seat, chair=chair,
                         shank_back_deg=p["shank_back_deg"])
        q0.update(_coordinates_deg(model, p["coordinates_deg"]))
        if p["posture"] == "standing":
            q0 = _standing_with_arms(spec, model, q0, p["lean_deg"])
    except (ValueError, StsbioError) as err:
        raise ScenarioError(f"{scenario.source or '<scenario>'}: [pose]: {err}") from None
    layout = controller_layout(scenario, model)
    template, notes = _template(scenario, layout)
    return Setup(scenario, model, q0, layout, template,
                 [make_measure(m) for m in scenario.measures], notes)
