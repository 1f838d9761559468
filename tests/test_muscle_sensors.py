"""Reflex sensors L, V, F equal the muscle model's fiber length, velocity and force."""
from __future__ import annotations

import copy

import numpy as np
import pytest

from stsbio.control.muscle_sensors import muscle_sensors, muscle_sensors_numpy
from stsbio.muscles import (MuscleParameters, calc_muscle_dynamics,
                            equilibrium_norm_tendon_force)
from stsbio.simulation.kernels import pack_parameters


def _muscles(rigid: bool):
    from stsbio.models import resolve_model_path
    from stsbio.osim import read_osim
    mus = [copy.copy(m) for m in read_osim(str(resolve_model_path("H1120_planar"))).muscles()]
    for m in mus:
        m.ignore_tendon_compliance = rigid
    return mus


@pytest.mark.parametrize("rigid", [True, False])
@pytest.mark.parametrize("impl", [muscle_sensors, muscle_sensors_numpy])
def test_sensors_match_the_muscle_model(rigid, impl):
    mus = _muscles(rigid)
    params = MuscleParameters.from_muscles(mus)
    rng = np.random.default_rng(3)
    m = len(mus)
    lopt = np.array([x.optimal_fiber_length for x in mus])
    lts = np.array([x.tendon_slack_length for x in mus])
    fmax = np.array([x.max_isometric_force for x in mus])
    for _ in range(20):
        a = rng.uniform(0.05, 1.0, m)
        L = lts * 1.01 + lopt * rng.uniform(0.7, 1.3, m)
        V = rng.uniform(-0.5, 0.5, m) * lopt
        # a tendon force near equilibrium keeps |fiber velocity| below v_max, where the
        # sensors are the muscle model itself (beyond it the simulation clamps)
        ft = equilibrium_norm_tendon_force(params, a, L, V, strict=False) \
            * rng.uniform(0.97, 1.03, m)
        S = np.vstack([a, ft])
        out = impl(pack_parameters(params), S, L, V, np.empty((3, m)))
        d = calc_muscle_dynamics(params, a, L, V, None if rigid else ft)
        assert np.allclose(out[0], d.norm_fiber_length, rtol=1e-10)
        assert np.allclose(out[1], d.fiber_velocity / lopt, rtol=1e-8, atol=1e-10)
        assert np.allclose(out[2], d.tendon_force / fmax, rtol=1e-10)
        if not rigid:
            assert np.allclose(out[2], ft)
