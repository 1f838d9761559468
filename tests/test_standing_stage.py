"""The standing-balance stage: a standing start (posture) and controller states by name."""
from __future__ import annotations

import math

import numpy as np
import pytest

from stsbio.scenario import ScenarioError, load_scenario
from scenario_cases import write_short_scenario


def _spheres_low_points(model, q):
    from stsbio.measures.balance import foot_spheres
    from stsbio.spec import ContactSphereSpec
    idx, loc = foot_spheres(model)
    p = np.empty_like(loc)
    model._sys.station_positions(np.ascontiguousarray(q), idx, loc, p)
    radii = {tuple(g.location): g.radius for g in model.spec.contact_geometry
             if isinstance(g, ContactSphereSpec)}
    r = np.array([radii[tuple(x)] for x in loc])
    return p, p[:, 1] - r


def test_standing_pose_leans_forward_with_feet_flat():
    from stsbio.compile import compile_model
    from stsbio.models import resolve_model_path
    from stsbio.osim import read_osim
    from stsbio.poses import standing_pose
    spec = read_osim(str(resolve_model_path("H1120_planar")))
    m = compile_model(spec)
    com = np.empty(3)
    ahead = []
    for lean in (0.0, 3.0):
        pose = standing_pose(spec, lean_deg=lean)
        q = np.array([pose[n] for n in m.coordinate_names])
        assert pose["ankle_angle_r"] == pytest.approx(math.radians(lean))
        p, bottom = _spheres_low_points(m, q)
        assert np.abs(bottom).max() < 1e-9            # every foot sphere touches the floor
        m._sys.center_of_mass(q, com)
        ahead.append(com[0] - p[:, 0].min())
    assert ahead[1] - ahead[0] > 0.03                 # 3 deg moves the COM ~5 cm forward


def test_standing_posture_and_named_states(tmp_path):
    from stsbio.scenario import SimulationObjective
    two = load_scenario(write_short_scenario(tmp_path))
    stand = two.with_changes(pose={"posture": "standing", "lean_deg": 2.0},
                             controller={"states": ["P3"]})
    s2, s1 = SimulationObjective(two).setup, SimulationObjective(stand).setup
    m = s1.model
    q_sit = np.array([s2.initial_q[n] for n in m.coordinate_names])
    q_up = np.array([s1.initial_q[n] for n in m.coordinate_names])
    p_sit, _ = _spheres_low_points(m, q_sit)
    p_up, bottom = _spheres_low_points(m, q_up)
    assert p_up[:, 0].min() == pytest.approx(p_sit[:, 0].min(), abs=1e-9)   # same heels
    assert np.abs(bottom).max() < 1e-9
    assert s1.initial_q["knee_angle_r"] == 0.0 and s1.initial_q["pelvis_ty"] > 0.85
    names1 = list(s1.template.names)
    p2 = [n for n in s2.template.names if n.startswith("P2.")]
    assert all(n.startswith("P3.") for n in names1)
    assert sorted(n[3:] for n in names1) == sorted(n[3:] for n in p2)
    assert "P1.duration" in s2.template.names and not any("duration" in n for n in names1)
    three = two.with_changes(controller={"states": ["P1", "P2", "P3"]})
    t3 = SimulationObjective(three).template.names
    assert "P2.duration" in t3 and len(t3) == len(s2.template.names) + len(names1) + 1


@pytest.mark.parametrize("change, message", [
    ({"controller": {"states": []}}, "states"),
    ({"controller": {"states": ["P1", "P1"]}}, "distinct"),
    ({"pose": {"posture": "lying"}}, "posture"),
])
def test_bad_states_and_posture_are_named(tmp_path, change, message):
    sc = load_scenario(write_short_scenario(tmp_path))
    with pytest.raises(ScenarioError, match=message):
        sc.with_changes(**change)
