"""The balance measure: seat-off detection and the mass centre outside the feet."""
from __future__ import annotations

import math

import numpy as np
import pytest

from stsbio.measures import BalanceOverFeet, MeasureInput, make_measure
from stsbio.measures.balance import foot_spheres, seat_off_time


@pytest.fixture(scope="module")
def model():
    from stsbio.compile import compile_model
    from stsbio.models import resolve_model_path
    from stsbio.osim import read_osim
    return compile_model(read_osim(str(resolve_model_path("H1120_planar"))))


def rec_of(model, t, q, seat=None, status="completed", u=None):
    k, m, n = t.size, model.n_muscles, model.n_coordinates
    z = np.zeros((k, m))
    contact = {} if seat is None else {"seat": seat}
    u = np.zeros((k, n)) if u is None else u
    return MeasureInput(model=model, t=t, q=q, u=u, excitation=z,
                        activation=z, fiber_length=z + 0.1, force=z,
                        motor_torque=np.zeros((k, 0)), contact=contact,
                        duration=float(t[-1]), status=status)


def seat_force(t, loaded):
    f = np.zeros((t.size, 3))
    f[loaded, 1] = 500.0
    return f


def test_seat_off_ignores_short_bounces_and_later_landings(model):
    t = np.arange(0, 2.0001, 0.001)
    q = np.zeros((t.size, model.n_coordinates))
    bounce = (t >= 0.5) & (t < 0.52)               # 20 ms in the air: not seat-off
    loaded = (t < 1.0) & ~bounce
    loaded |= (t >= 1.6)                           # lands back on the seat later
    assert seat_off_time(rec_of(model, t, q, seat_force(t, loaded))) == pytest.approx(1.0)
    assert math.isnan(seat_off_time(rec_of(model, t, q, seat_force(t, t >= 0))))
    assert seat_off_time(rec_of(model, t, q)) == 0.0            # no seat contact


def test_mass_centre_distance_outside_the_shrunk_foot_box(model):
    t = np.linspace(0.0, 1.0, 201)
    q = np.zeros((t.size, model.n_coordinates))
    rec = rec_of(model, t, q)
    assert BalanceOverFeet().value(rec) == 0.0                  # upright: over the feet
    # independent expectation: sphere centres and mass centre from the model
    idx, loc = foot_spheres(model)
    assert len(idx) == 4                                        # heel + toe, both feet
    p, c = np.empty_like(loc), np.empty(3)
    model._sys.station_positions(q[0], idx, loc, p)
    model._sys.center_of_mass(q[0], c)
    margin = 0.05
    behind = p[:, 0].min() + margin - c[0]
    assert behind > 0 and abs(c[2]) < p[:, 2].max() - margin   # outside in x only
    assert BalanceOverFeet(margin=margin).value(rec) == pytest.approx(behind, rel=1e-12)
    # moving the whole model leaves it unchanged
    q2 = q.copy()
    q2[:, list(model.coordinate_names).index("pelvis_tx")] = 0.7
    assert BalanceOverFeet(margin=margin).value(rec_of(model, t, q2)) == \
        pytest.approx(behind, rel=1e-9)


def test_extrapolated_mass_centre_adds_the_velocity_over_omega0(model):
    """Hof's xCoM: upright and still it is the mass centre; moving back at 0.3 m/s it lies
    0.3 / sqrt(g / l) behind it (l: mass centre above the foot spheres)."""
    from stsbio.measures.record import GRAVITY
    t = np.linspace(0.0, 1.0, 201)
    q = np.zeros((t.size, model.n_coordinates))
    still = rec_of(model, t, q)
    xcom = BalanceOverFeet(extrapolated=True)
    assert xcom.value(still) == BalanceOverFeet().value(still) == 0.0
    u = np.zeros_like(q)
    u[:, list(model.coordinate_names).index("pelvis_tx")] = -0.3   # the whole body, backwards
    idx, loc = foot_spheres(model)
    p, c = np.empty_like(loc), np.empty(3)
    model._sys.station_positions(q[0], idx, loc, p)
    model._sys.center_of_mass(q[0], c)
    ahead_of_heels = c[0] - p[:, 0].min()
    back = 0.3 * math.sqrt((c[1] - p[:, 1].mean()) / GRAVITY)
    assert back > ahead_of_heels > 0                             # xCoM behind the heels
    moving = rec_of(model, t, q, u=u)
    assert xcom.value(moving) == pytest.approx(back - ahead_of_heels, rel=1e-9)
    assert BalanceOverFeet().value(moving) == 0.0    # the mass centre itself: over the feet
    assert make_measure({"type": "BalanceOverFeet", "extrapolated": True}).extrapolated


def test_counts_only_from_seat_off(model):
    t = np.linspace(0.0, 2.0, 401)
    q = np.zeros((t.size, model.n_coordinates))
    lean = list(model.coordinate_names).index("lumbar_extension")
    q[t < 1.0, lean] = math.radians(80)            # trunk far back: mass centre behind the heels
    leaning = BalanceOverFeet().value(rec_of(model, t, q))
    assert leaning > 0.01
    seated_then_up = rec_of(model, t, q, seat_force(t, t < 1.0))
    assert BalanceOverFeet().value(seated_then_up) == 0.0
    never_up = rec_of(model, t, q, seat_force(t, t >= 0))
    assert BalanceOverFeet().value(never_up) == 0.0
    m = make_measure({"type": "BalanceOverFeet", "weight": 100.0})
    assert m.score(0.02) == pytest.approx(2.0)


def test_still_seated_counts_from_latest_seat_off(model):
    t = np.linspace(0.0, 2.0, 401)
    q = np.zeros((t.size, model.n_coordinates))
    q[:, list(model.coordinate_names).index("lumbar_extension")] = math.radians(80)
    seated = rec_of(model, t, q, seat_force(t, t >= 0))
    late = BalanceOverFeet(latest_seat_off=1.0)
    whole = BalanceOverFeet().outside(rec_of(model, t, q))[1]       # same pose throughout
    assert late.value(seated) == pytest.approx(whole[0], rel=1e-9)
    tt, _ = late.outside(seated)
    assert tt[0] == pytest.approx(1.0) and tt[-1] == pytest.approx(2.0)
    off_early = rec_of(model, t, q, seat_force(t, t < 0.5))       # left at 0.5 s: from 0.5
    assert late.outside(off_early)[0][0] == pytest.approx(0.5)


def test_seat_off_time_counts_lateness(model):
    from stsbio.measures import SeatOffTime
    t = np.arange(0, 2.0001, 0.001)
    q = np.zeros((t.size, model.n_coordinates))
    late = rec_of(model, t, q, seat_force(t, t < 1.25))
    assert SeatOffTime(latest=0.9).value(late) == pytest.approx(0.35, abs=2e-3)
    assert SeatOffTime(latest=1.5).value(late) == 0.0
    seated = rec_of(model, t, q, seat_force(t, t >= 0))         # never leaves: all of it
    assert SeatOffTime(latest=0.9).value(seated) == pytest.approx(1.1)
    m = make_measure({"type": "SeatOffTime", "latest": 0.9, "weight": 100.0})
    assert m.score(m.value(late)) == pytest.approx(35.0, abs=0.2)
