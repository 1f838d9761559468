"""The fixed-step simulation loop: physics identities, muscle bookkeeping, failures."""
from __future__ import annotations

import copy
import time

import numpy as np
import pytest

from stsbio.compile import compile_model
from stsbio.dynamics import mass_matrix
from stsbio.kinematics import center_of_mass
from stsbio.models import resolve_model_path
from stsbio.muscles import (MuscleParameters, calc_muscle_dynamics, compliant_tendon,
                            degroote_fregly_2016_activation_derivative,
                            equilibrium_norm_tendon_force, rigid_tendon_force)
from stsbio.osim import read_osim
from stsbio.paths import path_lengths
from stsbio.simulation import SimulationStatus, initial_state_from_storage, simulate
from stsbio.simulation import kernels


@pytest.fixture(scope="module")
def pendulum():
    return compile_model(read_osim(str(resolve_model_path("double_pendulum"))))


@pytest.fixture(scope="module")
def gait_spec(model_path):
    return read_osim(str(model_path("2D_gait.osim")))


@pytest.fixture(scope="module")
def gait2d(gait_spec):
    return compile_model(gait_spec)


# row 0 of the Moco walk has the left toe sphere (radius 15 mm) 22 mm into the floor
WALK = {"penetration_fraction": 3.0}


@pytest.fixture(scope="module")
def walk_start(shared_data_dir):
    return shared_data_dir / "moco_2d_walk" / "referenceCoordinates.sto"


def _variant(spec, **muscle_fields):
    s = copy.deepcopy(spec)
    for m in s.muscles():
        for k, v in muscle_fields.items():
            setattr(m, k, v)
    return compile_model(s)


class Recorder:
    """controls callback that keeps what the loop showed it at every step."""

    def __init__(self, excitation):
        self.excitation = excitation
        self.t, self.L, self.V, self.a, self.ft = [], [], [], [], []

    def __call__(self, t, view):
        self.t.append(t)
        self.L.append(view.path_length.copy())
        self.V.append(view.lengthening_speed.copy())
        self.a.append(view.activation.copy())
        self.ft.append(view.norm_tendon_force.copy())
        e = self.excitation(t) if callable(self.excitation) else self.excitation
        return np.full(view.model.n_muscles, e)


# ---------------------------------------------------------------- mechanics
def test_pendulum_energy_is_conserved(pendulum):
    state = pendulum.make_state()
    g = 9.80665 * pendulum.total_mass

    def energy(s):
        return 0.5 * s.u @ mass_matrix(pendulum, s) @ s.u + g * center_of_mass(pendulum, s)[1]

    e0 = energy(state)
    res = simulate(pendulum, state, 2.0)
    assert res.status == SimulationStatus.COMPLETED and res.ok and res.steps == 2000
    tr = res.trajectory
    assert len(tr) == 2001 and tr.time[-1] == pytest.approx(2.0, abs=1e-12)
    # the state was advanced in place and is the last row
    np.testing.assert_array_equal(state.q, tr.get(pendulum.coordinate_names)[-1])
    assert state.time == pytest.approx(2.0, abs=1e-9)
    energies = []
    probe = pendulum.make_state()
    for k in range(0, len(tr), 50):
        probe.q = [tr[c][k] for c in pendulum.coordinate_names]
        probe.u = [tr[c + ".speed"][k] for c in pendulum.coordinate_names]
        energies.append(energy(probe))
    # semi-explicit Euler is symplectic: the energy error stays O(dt), it does not drift
    assert np.max(np.abs(np.array(energies) - e0)) < 0.02 * abs(g * 1.5)
    # the mass center channels are the model's mass center at the recorded pose
    np.testing.assert_allclose([tr["com.x"][-1], tr["com.y"][-1], tr["com.z"][-1]],
                               center_of_mass(pendulum, state), atol=1e-12)


def test_record_every_duration_and_zero_duration(pendulum):
    res = simulate(pendulum, pendulum.make_state(), 0.0105, dt=1e-3, record_every=3)
    assert res.steps == 10  # never past the duration
    np.testing.assert_allclose(res.trajectory.time, [0, 0.003, 0.006, 0.009, 0.010],
                               atol=1e-12)
    res = simulate(pendulum, pendulum.make_state(), 0.0)
    assert res.status == SimulationStatus.COMPLETED and len(res.trajectory) == 1


def test_bad_arguments(pendulum, gait2d):
    s = pendulum.make_state()
    for kw in (dict(dt=0.0), dict(dt=float("nan")), dict(record_every=0)):
        with pytest.raises(ValueError):
            simulate(pendulum, s, 0.01, **kw)
    with pytest.raises(ValueError):
        simulate(pendulum, s, -1.0)
    g = gait2d.make_state()
    with pytest.raises(ValueError, match="expected a callable, a number or 18"):
        simulate(gait2d, g, 0.01, controls=np.zeros(3))
    with pytest.raises(ValueError, match="muscles the model does not have"):
        simulate(gait2d, g, 0.01, controls={"nope": 1.0})
    with pytest.raises(ValueError, match="muscle_model"):
        simulate(gait2d, g, 0.01, muscle_model="Thelen2003")
    with pytest.raises(ValueError, match=r"returned shape \(2,\)"):
        simulate(gait2d, g, 0.01, controls=lambda t, v: np.zeros(2))


# ------------------------------------------------------------------ muscles
def test_rigid_muscles_activation_and_forces(gait2d, walk_start):
    state = initial_state_from_storage(gait2d, walk_start)
    rec = Recorder(lambda t: 0.8 if t < 0.02 else 0.02)
    res = simulate(gait2d, state, 0.04, controls=rec, initial_activation=0.05,
                   integrator_options=WALK)
    assert res.ok, res.message
    tr = res.trajectory
    params = MuscleParameters.from_muscles(gait2d.spec.muscles())
    names = gait2d.muscle_names
    act = tr.get([m + ".activation" for m in names])
    exc = tr.get([m + ".excitation" for m in names])
    # activation: explicit Euler of OpenSim's DeGrooteFregly2016 form, exactly
    a = np.full(len(names), 0.05)
    for k in range(len(tr) - 1):
        np.testing.assert_allclose(act[k], a, rtol=1e-13, atol=1e-15)
        a = a + 1e-3 * degroote_fregly_2016_activation_derivative(
            a, exc[k], params.activation_time_constant, params.deactivation_time_constant)
    assert np.all(exc[:20] == 0.8) and np.all(exc[21:] == 0.02)
    # the loop showed the controller the states it recorded
    np.testing.assert_allclose(np.array(rec.a)[:len(tr) - 1], act[:-1], rtol=0, atol=0)
    np.testing.assert_allclose(rec.t, tr.time[:len(rec.t)], atol=1e-15)
    L = np.array(rec.L)
    np.testing.assert_allclose(L, tr.get([m + ".mtu_length" for m in names]), rtol=1e-15)
    # tensions: the DeGrooteFregly2016 rigid-tendon force of (a, L, V)
    T = rigid_tendon_force(params, act, L, np.array(rec.V))
    np.testing.assert_allclose(tr.get([m + ".tendon_force" for m in names]), T,
                               rtol=1e-10, atol=1e-9)
    lm = np.sqrt((L - params.tendon_slack_length) ** 2 + params.square_fiber_width)
    np.testing.assert_allclose(tr.get([m + ".fiber_length" for m in names]), lm, rtol=1e-13)
    # path lengths across the boundary: the integrator's equal stsbio.paths' at the pose
    probe = gait2d.make_state()
    for k in (0, len(tr) - 1):
        probe.q = tr.get(gait2d.coordinate_names)[k]
        np.testing.assert_allclose(path_lengths(gait2d, probe), L[k], rtol=1e-12)


def test_ignore_activation_dynamics(gait_spec, walk_start):
    model = _variant(gait_spec, ignore_activation_dynamics=True)
    state = initial_state_from_storage(model, walk_start)
    res = simulate(model, state, 0.02, controls=lambda t, v: np.full(18, 0.3 + 10 * t),
                   integrator_options=WALK)
    assert res.ok
    tr = res.trajectory
    act = tr.get([m + ".activation" for m in model.muscle_names])
    np.testing.assert_allclose(act, tr.get([m + ".excitation" for m in model.muscle_names]),
                               rtol=0, atol=0)
    np.testing.assert_allclose(act[:, 0], 0.3 + 10 * tr.time, atol=1e-12)


def test_compliant_tendons(gait_spec, walk_start):
    model = _variant(gait_spec, ignore_tendon_compliance=False)
    params = MuscleParameters.from_muscles(model.spec.muscles())
    assert params.all_compliant
    state = initial_state_from_storage(model, walk_start)
    rec = Recorder(0.1)
    res = simulate(model, state, 0.05, controls=rec, initial_activation=0.1,
                   integrator_options=WALK)
    assert res.ok, res.message
    ft = np.array(rec.ft)
    L, V, a = np.array(rec.L), np.array(rec.V), np.array(rec.a)
    # starts in muscle-tendon equilibrium, as OpenSim's equilibrateMuscles
    np.testing.assert_allclose(ft[0], equilibrium_norm_tendon_force(params, a[0], L[0], V[0],
                                                                    strict=False), rtol=1e-12)
    # the state follows its explicit-form rate g by linearly implicit Euler (the slope of g
    # is a 1e-6 forward difference, so rounding differs between implementations at ~1e-12)
    dyn = compliant_tendon(params, a, ft, L, V)
    np.testing.assert_allclose(ft[1:], ft[:-1] + 1e-3 * _implicit_rate(params, a, ft, L, V)[:-1],
                               rtol=1e-11, atol=1e-14)
    tr = res.trajectory
    names = model.muscle_names
    assert len(rec.t) == len(tr)  # called at every step and for the final row
    np.testing.assert_allclose(tr.get([m + ".tendon_force" for m in names]),
                               dyn.tendon_force, rtol=1e-13)
    np.testing.assert_allclose(tr.get([m + ".fiber_length" for m in names]),
                               dyn.fiber_length, rtol=1e-12)
    assert np.all(np.isfinite(tr.values))


def _implicit_rate(p, a, ft, L, V, dt=1e-3):
    """g / max(1, 1 - dt g'), g the compliant tendon's rate, g' its forward difference."""
    g = compliant_tendon(p, a, ft, L, V).norm_tendon_force_derivative
    g1 = compliant_tendon(p, a, ft + kernels.FD_STEP, L, V).norm_tendon_force_derivative
    den = 1.0 - dt * (g1 - g) / kernels.FD_STEP
    return g / np.where(den > 1.0, den, 1.0)


def test_implicit_tendon_update_is_stable(model_path):
    """Rajagopal2016's tendons at 1 ms, pulled off equilibrium, settle back onto it."""
    spec = read_osim(str(model_path("Rajagopal2016.osim")))
    p = MuscleParameters.from_muscles(spec.muscles())
    L = p.tendon_slack_length * 1.02 + p.optimal_fiber_length
    V = np.zeros(p.n_muscles)
    a = np.full(p.n_muscles, 0.1)
    ft = equilibrium_norm_tendon_force(p, a, L, V, strict=False) * 1.5  # off equilibrium
    P = kernels.pack_parameters(p)
    S = np.vstack([a, ft])
    rec = np.zeros((1, 1 + 5 * p.n_muscles))
    T = np.zeros(p.n_muscles)
    for _ in range(200):
        assert kernels.muscle_step(P, S, a, L, V, T, 1e-3, rec, -1, 0.0, np.zeros(0),
                                   np.zeros(0)) == 0
    eq = equilibrium_norm_tendon_force(p, a, L, V, strict=False)
    comp = ~p.ignore_tendon_compliance
    np.testing.assert_allclose(S[1][comp], eq[comp], rtol=1e-3, atol=1e-4)


def test_kernels_match_the_muscle_module(model_path):
    spec = read_osim(str(model_path("Rajagopal2016.osim")))
    p = MuscleParameters.from_muscles(spec.muscles())
    assert not p.all_rigid and not p.all_compliant
    m = p.n_muscles
    rng = np.random.default_rng(3)
    L = p.tendon_slack_length + p.optimal_fiber_length * rng.uniform(0.6, 1.4, m)
    V = rng.uniform(-0.05, 0.05, m)
    a, e = rng.uniform(0.05, 0.9, m), rng.uniform(0.0, 1.0, m)
    ft = equilibrium_norm_tendon_force(p, a, L, V, strict=False)
    ref = calc_muscle_dynamics(p, a, L, V, ft)
    q, u = np.arange(4.0), -np.arange(4.0)
    P = kernels.pack_parameters(p)
    outs = []
    for fn in (kernels.muscle_step, kernels.muscle_step_numpy):
        S = np.vstack([a, ft])
        T = np.zeros(m)
        rec = np.zeros((2, 1 + 2 * 4 + 5 * m))
        assert fn(P, S, e, L, V, T, 1e-3, rec, 1, 0.25, q, u) == 0
        np.testing.assert_allclose(T, ref.tendon_force, rtol=1e-12, atol=1e-10)
        o = 1 + 8
        np.testing.assert_array_equal(rec[1, :o], np.r_[0.25, q, u])
        np.testing.assert_array_equal(rec[1, o:o + m], e)
        np.testing.assert_allclose(rec[1, o + 3 * m:o + 4 * m], ref.fiber_length, rtol=1e-13)
        np.testing.assert_allclose(
            S[1], np.where(p.ignore_tendon_compliance, ref.norm_tendon_force,
                           ft + 1e-3 * _implicit_rate(p, a, ft, L, V)), rtol=1e-12)
        np.testing.assert_allclose(
            S[0], a + 1e-3 * degroote_fregly_2016_activation_derivative(
                a, e, p.activation_time_constant, p.deactivation_time_constant), rtol=1e-14)
        outs.append((T.copy(), S.copy(), rec.copy()))
    for x, y in zip(*outs):
        np.testing.assert_allclose(x, y, rtol=1e-14, atol=1e-12)


def test_numpy_fallback_gives_the_same_run(gait2d, walk_start, monkeypatch):
    if not kernels.NUMBA:
        pytest.skip("numba not installed: the numpy kernel is the only one")
    runs = []
    for fn in (kernels.muscle_step, kernels.muscle_step_numpy):
        monkeypatch.setattr(kernels, "muscle_step", fn)
        state = initial_state_from_storage(gait2d, walk_start)
        runs.append(simulate(gait2d, state, 0.03, controls=0.1,
                             integrator_options=WALK).trajectory.values)
    # equal to rounding at first; the stiff toe contact then amplifies last-bit differences
    np.testing.assert_allclose(runs[0][:20], runs[1][:20], rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(runs[0], runs[1], rtol=1e-7, atol=1e-7)


# --------------------------------------------------------- callbacks, stops
def test_terminate_and_actuator_controls(gait2d, walk_start):
    state = initial_state_from_storage(gait2d, walk_start)
    n_act = len(gait2d.actuator_names)

    def controls(t, view):
        view.actuator_control[:] = 0.5
        return np.full(18, 0.1)

    res = simulate(gait2d, state, 1.0, controls=controls,
                   terminate=lambda t, v: "enough" if t >= 0.0299 else False,
                   integrator_options=WALK)
    assert res.status == SimulationStatus.TERMINATED and res.message == "enough"
    assert res.ok and res.steps == 30
    tr = res.trajectory
    assert tr.time[-1] == pytest.approx(0.03, abs=1e-12) and len(tr) == 31
    for a in gait2d.actuator_names:
        assert np.all(tr[a + ".control"] == 0.5)
    assert n_act == len([c for c in tr.channels if c.endswith(".control")])


def test_contact_channels(gait2d, walk_start):
    state = initial_state_from_storage(gait2d, walk_start)
    tr = simulate(gait2d, state, 0.1, controls=0.1, integrator_options=WALK).trajectory
    names = gait2d.contact_names
    assert len(names) == 4
    fy = tr.get([c + ".force_y" for c in names])
    assert np.all(np.isfinite(fy)) and fy.sum(axis=1).max() > 100  # the feet touch ground
    py = tr.get([c + ".point_y" for c in names])
    assert np.all(np.abs(py[fy.sum(axis=1) > 1]) < 0.05)


def test_blow_up_stops_cleanly(pendulum):
    def controls(t, view):
        if t > 0.05:
            view.generalized_force[:] = 1e30
        return np.zeros(0)

    t0 = time.perf_counter()
    res = simulate(pendulum, pendulum.make_state(), 5.0, controls=controls)
    assert time.perf_counter() - t0 < 10
    assert res.status in (SimulationStatus.BLOWUP, SimulationStatus.NAN)
    assert not res.ok and res.message
    tr = res.trajectory
    assert 0.05 <= tr.time[-1] < 0.2 and len(tr) == res.steps + 1 or len(tr) == res.steps
    assert np.all(np.isfinite(tr.values))  # only good states were kept
    np.testing.assert_allclose(np.diff(tr.time), 1e-3, atol=1e-12)


def test_muscle_nan_stops_with_the_muscle_named(gait_spec, walk_start):
    # a controller that hands one muscle a NaN excitation poisons its activation and force
    # (zero activation of a compliant tendon no longer does: the kernel clamps the implied
    # fiber velocity to the force-velocity curve's range)
    model = _variant(gait_spec, ignore_tendon_compliance=False)
    state = initial_state_from_storage(model, walk_start)
    bad = np.full(model.n_muscles, 0.1)
    bad[3] = np.nan

    def controls(t, view):
        return bad if t > 0.02 else np.full(model.n_muscles, 0.1)

    res = simulate(model, state, 0.1, controls=controls, integrator_options=WALK)
    assert res.status == SimulationStatus.NAN
    assert "force is not finite" in res.message
    assert any(f"'{m}'" in res.message for m in model.muscle_names)
    assert len(res.trajectory) >= 1


def test_default_penetration_bound_lets_2d_gait_start_from_the_moco_walk(tmp_path, walk_start,
                                                                         model_path):
    """Row 0 of the Moco walk has 2D_gait's toe sphere (r = 15 mm) 22 mm into the floor: the
    default blow-up bound must not stop it at step 0 (simulate() and `stsbio simulate`)."""
    from stsbio.cli import main
    from stsbio.integrator import Integrator

    assert Integrator.__init__.__kwdefaults__["penetration_fraction"] >= 2.0
    out = tmp_path / "walk.sto"
    code = main(["simulate", str(model_path("2D_gait.osim")), "--initial", str(walk_start), "--duration", "0.05",
                 "--out", str(out), "--quiet"])
    assert code == 0
    from stsbio.io import read_storage
    assert read_storage(out).index[-1] == pytest.approx(0.05)
