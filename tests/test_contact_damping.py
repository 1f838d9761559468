"""Hunt-Crossley damping over a fixed step: linearly implicit, so a light loaded body stays
stable at 1 ms where explicit damping (b·dt/m_eff > 2) would diverge, and it matches a
fine-step reference."""
from __future__ import annotations

import numpy as np
import pytest

from stsbio.compile import compile_model
from stsbio.integrator import Integrator, StepStatus
from stsbio.spec import ContactForceSpec, ContactSphereSpec

from test_contact import free_body_spec, hyfydy_depth

E, R, MASS = 1.747e7, 0.03, 0.2


def drop(dt, dissipation, gravity=2000.0, seconds=0.25, y0=R + 0.01):
    ball = ContactSphereSpec("ball", "body", R)
    f = ContactForceSpec("c", ["ball"], ["floor"], E, dissipation)
    m = compile_model(free_body_spec([ball], [f], mass=MASS, inertia=(2e-4,) * 3, y0=y0,
                                     gravity=(0.0, -gravity, 0.0)))
    st = m.make_state()
    integ = Integrator(m, st, dt=dt)
    force, height = [], []
    for _ in range(int(round(seconds / dt))):
        assert integ.step() == StepStatus.OK, integ.status_message
        force.append(integ.contact_force[0, 1])
        height.append(st.get_coordinate("ty"))
    return np.array(force), np.array(height)


def test_light_loaded_body_is_stable_and_settles_at_the_hertz_depth():
    # weight 400 N on 0.2 kg: b = 1.5 c F = 3000 N s/m with c = 5, b dt / m = 15 at 1 ms
    force, height = drop(1e-3, 5.0)
    w = MASS * 2000.0
    tail = force[-50:]
    assert tail.mean() == pytest.approx(w, rel=1e-3)
    assert tail.std() < 1e-3 * w
    assert R - height[-1] == pytest.approx(hyfydy_depth(w, E, R), rel=1e-3)


def test_loading_transient_matches_a_fine_step_reference():
    """Put down at rest: the overshoot at 1 ms (omega·dt ~ 1.4 for this light, stiff
    contact) follows a 20 µs reference: peak force within 5 %, lowest point within 1 mm,
    and the same equilibrium."""
    coarse, hc = drop(1e-3, 1.0, y0=R)
    fine, hf = drop(2e-5, 1.0, y0=R)
    assert coarse.max() == pytest.approx(fine.max(), rel=0.05)
    assert hc.min() == pytest.approx(hf.min(), abs=1e-3)
    assert np.abs(coarse[-50:] - fine[49::50][-50:]).max() < 1e-3 * MASS * 2000.0
