"""How fast the fixed-step loop is, against OpenSim 4.6 and against the bare Simbody step.

    python bench/simulation_speed.py [--repeats 3] [--quick] [--no-opensim]

Everything is measured in this one run (these machines are noisy: compare the ratios).
(a) wall time per simulated second, stsbio (1 ms semi-explicit Euler) and OpenSim 4.6
    (opensim.Manager, RungeKuttaMerson at accuracy 1e-3 and 1e-5), same model, same constant
    excitation 0.1 (activation = excitation at t0), same start: 2D_gait from row 0 of the Moco
    walk reference; Rajagopal2016 from its default pose.  Times exclude model loading and
    compiling on both sides (OpenSim: Manager.integrate only; stsbio: simulate()).
(b) our full step (muscles + contact + dynamics + recording, the simulate() loop) over the
    bare shim step of the same system (Integrator.step_n with zero tensions: contacts, path
    geometry and dynamics, no Python), over Simbody's own SemiExplicitEulerIntegrator step
    of the same system (gravity, locks and couplers only), and over a Python loop of
    Integrator.step().
(c) where the time of one step goes: the fused muscle kernel (activation + DeGrooteFregly2016
    forces, without and with recording), recording of controls/contacts, a controls
    callback, the shim step, and the loop itself (the rest).
"""
from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
SHARED = Path(os.environ.get("STSBIO_SHARED", REPO.parent / "shared"))
sys.path.insert(0, str(REPO / "tests"))

EXCITATION = 0.1


def _load(name):
    from stsbio.compile import compile_model
    from stsbio.osim import read_osim
    return compile_model(read_osim(str(SHARED / "models" / "opensim" / name)))


def _start(model, name):
    from stsbio.simulation import initial_state_from_storage
    if name == "2D_gait.osim":
        return initial_state_from_storage(
            model, SHARED / "data" / "moco_2d_walk" / "referenceCoordinates.sto")
    return model.make_state()


def _initial_dict(name):
    if name != "2D_gait.osim":
        return None
    from stsbio.io import read_storage
    row = read_storage(SHARED / "data" / "moco_2d_walk" / "referenceCoordinates.sto").iloc[0]
    return {k: float(v) for k, v in row.items()}


def ours(name, duration, repeats, integ_opts):
    from stsbio.simulation import simulate
    model = _load(name)
    best = math.inf
    res = None
    for _ in range(repeats):
        state = _start(model, name)
        res = simulate(model, state, duration, controls=EXCITATION,
                       integrator_options=integ_opts)
        sim_t = res.trajectory.time[-1] - res.trajectory.time[0]
        best = min(best, res.wall_time / max(sim_t, 1e-9))
    return best, res, model


def opensim_time(name, duration, accuracy, repeats):
    """Wall seconds per simulated second of Manager.integrate (min of repeats)."""
    import opensim as osim
    from opensim_oracle import OsimOracle, _load_model, _split_state_paths
    path = str(SHARED / "models" / "opensim" / name)
    best = math.inf
    reached = duration
    for _ in range(repeats):
        model = _load_model(path, "all")
        muscles = [m.getName() for m in model.getMuscleList()]
        ctrl = osim.PrescribedController()
        for m in model.getMuscleList():
            ctrl.addActuator(m)
        for m in muscles:
            ctrl.prescribeControlForActuator(m, osim.Constant(EXCITATION))
        model.addController(ctrl)
        s0 = model.initSystem()
        helper = OsimOracle.pose_setter(model, path, s0)
        vals, spds = _split_state_paths(_initial_dict(name), None)
        if vals is not None:
            spds = {c: 0.0 for c in helper.coordinate_names}
        state = helper.set_pose(vals, spds)
        for m in model.getMuscleList():
            m.setActivation(state, EXCITATION)
        try:
            model.equilibrateMuscles(state)
        except Exception:  # noqa: BLE001
            pass
        manager = osim.Manager(model)
        manager.setIntegratorMethod(osim.Manager.IntegratorMethod_RungeKuttaMerson)
        manager.setIntegratorAccuracy(accuracy)
        state.setTime(0.0)
        manager.initialize(state)
        t0 = time.perf_counter()
        st = manager.integrate(duration)
        wall = time.perf_counter() - t0
        reached = st.getTime()
        best = min(best, wall / max(reached, 1e-9))
    return best, reached


def bare_and_breakdown(name, n_steps, integ_opts):
    """(b) and (c) on the state the benchmark run starts from."""
    from stsbio.integrator import Integrator
    from stsbio.simulation import kernels, simulate
    from stsbio.simulation.loop import _muscle_parameters
    model = _load(name)
    out = {}
    # bare shim step: step_n with zero tensions
    st = _start(model, name)
    integ = Integrator(model, st, **integ_opts)
    t0 = time.perf_counter()
    status = integ.step_n(n_steps)
    taken = max(int(round(integ.time / integ.dt)), 1)  # the start is at t = 0
    out["bare_step_n"] = (time.perf_counter() - t0) / taken
    out["bare_steps"] = taken
    out["bare_status"] = str(status.name)
    # Simbody's own SemiExplicitEulerIntegrator on the same system (gravity, locks, couplers;
    # no muscles, contacts or limit forces): the floor our step can reach
    from stsbio import _shim
    st = _start(model, name)
    out["simbody_own"] = _shim.simbody_seconds_per_step(model._sys, st.q, st.u, 1e-3, n_steps,
                                                        True, 0)
    # Python loop of Integrator.step() (zero tensions)
    st = _start(model, name)
    integ = Integrator(model, st, **integ_opts)
    step = integ.step
    taken = 0
    t0 = time.perf_counter()
    for _ in range(n_steps):
        if step():
            break
        taken += 1
    out["py_step"] = (time.perf_counter() - t0) / max(taken, 1)
    # full loop, constant excitation and a trivial controls callback
    st = _start(model, name)
    res = simulate(model, st, n_steps * 1e-3, controls=EXCITATION, integrator_options=integ_opts)
    out["full"] = res.loop_time / max(res.steps, 1)
    out["full_status"] = str(res.status)
    e = np.full(model.n_muscles, EXCITATION)
    st = _start(model, name)
    res = simulate(model, st, n_steps * 1e-3, controls=lambda t, v: e,
                   integrator_options=integ_opts)
    out["full_callback"] = res.loop_time / max(res.steps, 1)
    # kernel pieces on a live state
    st = _start(model, name)
    integ = Integrator(model, st, **integ_opts)
    params, P = _muscle_parameters(model, "DeGrooteFregly2016")
    m, n = model.n_muscles, model.n_coordinates
    S = np.vstack([np.full(m, EXCITATION), np.full(m, 0.1)])
    if not params.all_rigid:
        from stsbio.muscles import equilibrium_norm_tendon_force
        S[1] = equilibrium_norm_tendon_force(params, S[0], integ.path_length,
                                             integ.lengthening_speed, strict=False)
    T = np.zeros(m)
    rec = np.zeros((4, 1 + 2 * n + 5 * m))
    L, V, q, u = integ.path_length, integ.lengthening_speed, st.q, st.u
    reps = 20000

    def per_call(f):
        best = math.inf
        for _ in range(3):
            t0 = time.perf_counter()
            for _ in range(reps):
                f()
            best = min(best, (time.perf_counter() - t0) / reps)
        return best

    k = kernels.muscle_step
    out["kernel_norec"] = per_call(lambda: k(P, S, e, L, V, T, 0.0, rec, -1, 0.0, q, u))
    out["kernel_rec"] = per_call(lambda: k(P, S, e, L, V, T, 0.0, rec, 1, 0.0, q, u))
    kn = kernels.muscle_step_numpy
    out["kernel_numpy"] = per_call(lambda: kn(P, S, e, L, V, T, 0.0, rec, 1, 0.0, q, u))
    cf, ac = integ.contact_force, integ.actuator_control
    buf = np.zeros((4, ac.size + 2 * cf.size))

    def extra():
        buf[1, :ac.size] = ac
        buf[1, ac.size:ac.size + cf.size] = cf.reshape(-1)
        buf[1, ac.size + cf.size:] = integ.contact_point.reshape(-1)
    out["record_extra"] = per_call(extra)
    cb = (lambda t, v: e)
    out["callback"] = per_call(lambda: cb(0.0, None))
    out["timer"] = per_call(lambda: None)
    return out


def jit_times():
    """Numba compile time (empty cache) and load time (warm cache), in fresh processes."""
    code = ("import time;t=time.perf_counter();from stsbio.simulation import kernels;"
            "i=time.perf_counter()-t;print(kernels.NUMBA, i, kernels.jit_seconds())")
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, NUMBA_CACHE_DIR=tmp)
        for label in ("cold", "cached"):
            r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                               text=True, timeout=300)
            parts = r.stdout.split()
            out[label] = (parts[0] == "True", float(parts[1]), float(parts[2])) if parts \
                else (False, math.nan, math.nan)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="shorter runs (noisier)")
    ap.add_argument("--no-opensim", action="store_true")
    args = ap.parse_args(argv)
    us = 1e6
    # the Moco walk's row 0 has the left toe sphere 2.2 cm into the floor (radius 1.5 cm)
    integ_opts = {"2D_gait.osim": {"penetration_fraction": 3.0}, "Rajagopal2016.osim": {}}
    cases = [("2D_gait.osim", 0.5 if args.quick else 1.0),
             ("Rajagopal2016.osim", 0.2 if args.quick else 0.5)]
    jt = jit_times()
    print(f"numba kernel: {'yes' if jt['cold'][0] else 'NO (numpy fallback)'}; "
          f"import {jt['cold'][1]:.2f} s, JIT compile {jt['cold'][2]:.2f} s cold, "
          f"{jt['cached'][2]:.3f} s from cache")
    print(f"\n(a) wall time per simulated second (min of {args.repeats}), constant "
          f"excitation {EXCITATION}")
    print(f"{'model':<20}{'sim s':>6}{'stsbio':>10}{'OpenSim 1e-3':>14}{'ratio':>8}"
          f"{'OpenSim 1e-5':>14}{'ratio':>8}  stsbio status")
    for name, dur in cases:
        ours_s, res, model = ours(name, dur, args.repeats, integ_opts[name])
        reached = res.trajectory.time[-1]
        row = f"{name[:-5]:<20}{reached:6.2f}{ours_s:10.4f}"
        if not args.no_opensim:
            for acc in (1e-3, 1e-5):
                o, _ = opensim_time(name, dur, acc, 1 if acc == 1e-5 else args.repeats)
                row += f"{o:14.4f}{o / ours_s:7.1f}x"
        print(row + f"  {res.status} {res.message[:60]}")
    print("\n(b) step cost (1 ms steps), and (c) where it goes, µs per step")
    for name, dur in cases:
        n = 500 if args.quick else 1000
        b = bare_and_breakdown(name, n, integ_opts[name])
        tm = b["timer"]
        parts = {
            "muscle kernel (activation + DGF forces)": b["kernel_norec"] - tm,
            "recording q, u, muscles (in kernel)": b["kernel_rec"] - b["kernel_norec"],
            "recording controls, contacts": b["record_extra"] - tm,
            "shim step (Integrator.step)": b["py_step"],
        }
        rest = b["full"] - sum(parts.values())
        print(f"{name[:-5]}: full step {b['full'] * us:.1f} µs ({b['full_status']}), "
              f"with a controls callback {b['full_callback'] * us:.1f} µs; bare step_n "
              f"{b['bare_step_n'] * us:.1f} µs ({b['bare_status']} after {b['bare_steps']} "
              f"steps), Python step() loop "
              f"{b['py_step'] * us:.1f} µs")
        print(f"    Simbody's own SemiExplicitEuler step (gravity, locks, couplers) "
              f"{b['simbody_own'] * us:.1f} µs")
        print(f"    full / bare step_n = {b['full'] / b['bare_step_n']:.2f}x ; "
              f"full / Simbody's own step = {b['full'] / b['simbody_own']:.2f}x ; "
              f"full / Python step() = {b['full'] / b['py_step']:.2f}x")
        for k, v in parts.items():
            print(f"    {k:<42}{v * us:8.2f}")
        print(f"    {'loop bookkeeping (the rest)':<42}{rest * us:8.2f}")
        print(f"    {'(controls callback, when given)':<42}{(b['callback'] - tm) * us:8.2f}")
        print(f"    {'(numpy fallback kernel, for comparison)':<42}"
              f"{(b['kernel_numpy'] - tm) * us:8.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
