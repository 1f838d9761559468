"""Wang2012 metabolics: term by term against hand-computed values, and a passive run."""
from __future__ import annotations

import math

import numpy as np
import pytest

from stsbio.measures import Wang2012, muscle_mass, wang2012_rates
from stsbio.measures.wang2012 import BASAL_RATE, MUSCLE_DENSITY, SPECIFIC_TENSION


def test_muscle_mass_is_volume_times_density():
    # F_max 1000 N at 0.25 MPa is 4e-3 m^2; times l_opt 0.1 m = 4e-4 m^3; times 1059.7 kg/m^3
    assert muscle_mass(1000.0, 0.1) == pytest.approx(4e-4 * 1059.7, rel=1e-12)
    assert SPECIFIC_TENSION == 0.25e6 and MUSCLE_DENSITY == 1059.7


@pytest.mark.parametrize("u,a,ln,v,F,lam", [
    (0.5, 0.3, 0.8, -0.2, 400.0, 0.5),
    (1.0, 1.0, 1.2, -0.05, 1200.0, 0.3),
    (0.01, 0.05, 0.4, 0.1, 20.0, 0.6),      # lengthening: no shortening heat, no work
    (0.2, 0.2, 1.6, 0.0, 0.0, 0.5),         # beyond 1.5 l_opt: no maintenance heat
])
def test_rates_term_by_term(u, a, ln, v, F, lam):
    m = 0.5
    h = math.pi / 2
    act = m * (40 * lam * math.sin(h * u) + 133 * (1 - lam) * (1 - math.cos(h * u)))
    g = 0.5 if ln < 0.5 else ln if ln < 1 else (3 - 2 * ln) if ln < 1.5 else 0.0
    main = m * g * (74 * lam * math.sin(h * a) + 111 * (1 - lam) * (1 - math.cos(h * a)))
    short = 0.25 * F * -v if v < 0 else 0.0
    work = F * -v if v < 0 else 0.0
    r = wang2012_rates(u, a, ln, v, F, m, lam)
    assert float(r["activation"]) == pytest.approx(act, rel=1e-12)
    assert float(r["maintenance"]) == pytest.approx(main, rel=1e-12, abs=1e-15)
    assert float(r["shortening"]) == pytest.approx(short, rel=1e-12, abs=1e-15)
    assert float(r["work"]) == pytest.approx(work, rel=1e-12, abs=1e-15)


def test_maintenance_length_factor_is_continuous_and_piecewise():
    ln = np.array([0.2, 0.5, 0.75, 1.0, 1.25, 1.5, 1.7])
    r = wang2012_rates(0.0, 1.0, ln, 0.0, 0.0, 1.0, 1.0)["maintenance"]
    assert np.allclose(r / 74.0, [0.5, 0.5, 0.75, 1.0, 0.5, 0.0, 0.0])


class _Rec:
    """A hand-made MeasureInput: one muscle held in a fixed state for 2 s."""

    def __init__(self, u, a, ln, v, F, lopt=0.1, fmax=1000.0, body_mass=70.0):
        from types import SimpleNamespace
        self.t = np.linspace(0.0, 2.0, 201)
        k = self.t.size
        self.excitation = np.full((k, 1), u)
        self.activation = np.full((k, 1), a)
        self.fiber_length = np.full((k, 1), ln * lopt)
        self.fiber_velocity = np.full((k, 1), v)
        self.force = np.full((k, 1), F)
        self.duration = 2.0
        self.body_mass = body_mass
        mus = [SimpleNamespace(max_isometric_force=fmax, optimal_fiber_length=lopt)]
        self.model = SimpleNamespace(spec=SimpleNamespace(muscles=lambda: mus))

    def window(self, a, b):
        return (self.t >= a) & (self.t <= b)


def test_measure_integrates_rates_and_basal_over_the_window():
    rec = _Rec(0.5, 0.3, 0.8, -0.2, 400.0)
    m = muscle_mass(1000.0, 0.1)
    r = {k: float(v) for k, v in wang2012_rates(0.5, 0.3, 0.8, -0.2, 400.0, m).items()}
    b = Wang2012().breakdown(rec)
    for k in r:
        assert b[k] == pytest.approx(2.0 * r[k], rel=1e-9)
    assert b["basal"] == pytest.approx(BASAL_RATE * 70.0 * 2.0)
    assert b["total"] == pytest.approx(sum(2.0 * x for x in r.values()) + BASAL_RATE * 140.0)
    half = Wang2012(start_time=1.0).breakdown(rec)
    assert half["total"] == pytest.approx(b["total"] / 2, rel=1e-9)
    assert Wang2012(per_kg=True).value(rec) == pytest.approx(b["total"] / 70.0)
    assert Wang2012(include_basal=False).value(rec) == pytest.approx(b["total"] - b["basal"])


def _seated_h1120(duration: float, excitation: float):
    """H1120 simulated ``duration`` s at a constant excitation, the pelvis and trunk locked in
    the seated pose (a passive H1120 cannot stay on a chair: its single seat sphere lets the
    pelvis roll off, and a passive trunk swings between its joint limits), so the legs, feet
    on the floor, settle: ``(model, record)``."""
    from stsbio.chair import Chair, add_environment
    from stsbio.compile import compile_model
    from stsbio.measures import MeasureInput
    from stsbio.models import resolve_model_path
    from stsbio.osim import read_osim
    from stsbio.poses import seated_pose
    from stsbio.simulation import simulate
    spec = add_environment(read_osim(str(resolve_model_path("H1120_planar"))), Chair())
    pose = seated_pose(spec)
    for c in spec.coordinates():
        if c.name.startswith(("pelvis", "lumbar", "thorax")):
            c.locked, c.default_value = True, pose[c.name]
    model = compile_model(spec)
    st = model.make_state()
    for k, v in pose.items():
        st.set_coordinate(k, v)
    res = simulate(model, st, duration, controls=excitation)
    assert res.status == "completed", res.message
    return model, MeasureInput.from_result(model, res, duration)


def test_passive_three_seconds_is_basal_plus_small_muscle_terms():
    """A 3 s simulation at minimal excitation (0.01): the energy is the basal
    1.51 W/kg · M · 3 s plus muscle terms that are a small fraction of it."""
    _, rec = _seated_h1120(3.0, 0.01)
    b = Wang2012().breakdown(rec)
    basal = BASAL_RATE * rec.body_mass * 3.0
    assert b["basal"] == pytest.approx(basal, rel=1e-9)
    muscles = b["total"] - b["basal"]
    assert 0.0 < muscles < 0.25 * basal, b


def test_work_term_can_use_the_active_fiber_force():
    """SCONE's work term: max(0, -F_active v); the shortening heat keeps the tendon force."""
    r = wang2012_rates(0.5, 0.3, 0.8, -0.2, 400.0, 0.5, 0.5, work_force=300.0)
    assert float(r["work"]) == pytest.approx(300.0 * 0.2, rel=1e-12)
    assert float(r["shortening"]) == pytest.approx(0.25 * 400.0 * 0.2, rel=1e-12)
    assert float(wang2012_rates(0.5, 0.3, 0.8, -0.2, 400.0, 0.5, work_force=-5.0)["work"]) == 0.0
    rec = _Rec(0.5, 0.3, 0.8, -0.2, 400.0)
    rec.active_fiber_force = np.full_like(rec.force, 300.0)
    tendon, active = Wang2012().breakdown(rec), Wang2012(work_force="active").breakdown(rec)
    assert tendon["work"] == pytest.approx(2.0 * 400.0 * 0.2, rel=1e-9)
    assert active["work"] == pytest.approx(2.0 * 300.0 * 0.2, rel=1e-9)
    assert active["total"] - tendon["total"] == pytest.approx(-2.0 * 100.0 * 0.2, rel=1e-9)
    with pytest.raises(ValueError, match=r"'Wang2012'.*work_force 'fiber'"):
        Wang2012(work_force="fiber")


def test_active_fiber_force_of_a_simulation_is_a_fl_fv_fmax():
    """The record's active fiber force (tendon force over cos(pennation) less the passive
    fiber force, as the compliant-tendon kernel balanced it) against F_max a f_L f_V at the
    recorded activation, fiber length and (differentiated) fiber velocity: 0.6 s of the
    seated H1120 at excitation 0.3."""
    from stsbio.muscles import MuscleParameters, calc_fiber_force
    model, rec = _seated_h1120(0.6, 0.3)
    p = MuscleParameters.from_muscles(model.spec.muscles())
    expected, _, _ = calc_fiber_force(p, rec.activation, rec.fiber_length / p.optimal_fiber_length,
                                      rec.fiber_velocity / p.max_contraction_velocity_mps)
    after = rec.t > 0.1
    err = np.abs(rec.active_fiber_force - expected)[after] / expected[after].max(axis=0)
    assert expected[after].min() > 10.0
    assert np.median(err) < 0.01, np.median(err)
    assert np.all(rec.active_fiber_force[after] <= rec.force[after] / 0.5)
    # at little passive force the two work terms differ by pennation alone (the fiber's
    # force exceeds the tendon's by 1 / cos): a few per cent
    tendon = Wang2012().breakdown(rec)["work"]
    active = Wang2012(work_force="active").breakdown(rec)["work"]
    assert active == pytest.approx(tendon, rel=0.05) and active != tendon
