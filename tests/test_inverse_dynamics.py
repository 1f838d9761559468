"""Inverse dynamics with external loads (stsbio.inverse): identities and OpenSim oracle."""
from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
import pytest

from stsbio.compile import compile_model
from stsbio.io import read_external_loads, read_storage, read_trc
from stsbio.io.errors import DataFileError, DataFileWarning
from stsbio.io.external_loads import ExternalForce, ExternalLoads
from stsbio.kinematics import center_of_mass
from stsbio.models import resolve_model_path
from stsbio.osim import read_osim
from stsbio.inverse import (inverse_kinematics, read_ik_tasks, run_inverse_dynamics,
                            write_generalized_forces)
from stsbio.inverse.ik_output import write_ik_motion
from stsbio.inverse.splines import CoordinateSplines, lowpass_iir, pad_reflect

WALK3D = "data/opensim_walk3d"


def _opensim_lowpass_loop(T, fc, sig):
    """Signal::LowpassIIR transcribed loop for loop (the reference)."""
    n = len(sig)
    wa = np.tan(2 * np.pi * fc * T / 2)
    wa2, wa3 = wa * wa, wa ** 3
    d = (wa + 1) * (wa * wa + wa + 1)
    a = [wa3 / d, 3 * wa3 / d, 3 * wa3 / d, wa3 / d]
    b = [1, (3 * wa3 + 2 * wa2 - 2 * wa - 3) / d, (3 * wa3 - 2 * wa2 - 2 * wa + 3) / d,
         (wa - 1) * (wa2 - wa + 1) / d]

    def once(x):
        f = np.zeros(n)
        f[:4] = x[:4]
        for i in range(3, n):
            f[i] = (a[0] * x[i] + a[1] * x[i - 1] + a[2] * x[i - 2] + a[3] * x[i - 3]
                    - b[1] * f[i - 1] - b[2] * f[i - 2] - b[3] * f[i - 3])
        return f
    return once(once(sig)[::-1])[::-1]


def test_lowpass_and_pad_follow_opensim():
    sig = np.random.default_rng(0).standard_normal(300).cumsum()
    assert np.abs(lowpass_iir(sig, 0.01, 6.0) - _opensim_lowpass_loop(0.01, 6.0, sig)).max() < 1e-10
    x = np.arange(6.0) ** 2
    assert pad_reflect(x, 2).tolist() == [-4, -1, 0, 1, 4, 9, 16, 25, 34, 41]


def test_quintic_spline_derivatives():
    t = np.linspace(0, 2, 201)
    s = CoordinateSplines(t, np.sin(3 * t)[:, None])
    tt = t[20:-20]
    assert np.abs(s(tt, 1)[:, 0] - 3 * np.cos(3 * tt)).max() < 1e-6
    assert np.abs(s(tt, 2)[:, 0] + 9 * np.sin(3 * tt)).max() < 1e-4
    # a 6 Hz filter passes a 1 Hz motion almost untouched, kills 20 Hz
    f = CoordinateSplines(t, (np.sin(2 * np.pi * t) + 0.1 * np.sin(40 * np.pi * t))[:, None], 6.0)
    assert np.abs(f(tt)[:, 0] - np.sin(2 * np.pi * tt)).max() < 0.01


def _h1120():
    return compile_model(read_osim(resolve_model_path("H1120_planar")))


def _static_table(model, n=20):
    t = np.linspace(0, 0.19, n)
    cols = {c: np.full(n, model.default_q[j]) for j, c in enumerate(model.coordinate_names)}
    table = pd.DataFrame(cols, index=pd.Index(t, name="time"))
    table.attrs.update(in_degrees=False, source="static.mot")
    return table


def test_weight_applied_at_the_com_cancels_the_root_residuals():
    """At rest, a force equal to the weight at the whole-body mass centre (applied to
    the pelvis) leaves nothing for the pelvis translations and tilt to carry."""
    model = _h1120()
    com = center_of_mass(model, model.make_state())
    table = _static_table(model)
    t = table.index.to_numpy()
    w = -model.total_mass * np.asarray(model.gravity)
    data = pd.DataFrame({"f_vx": w[0], "f_vy": w[1], "f_vz": w[2], "f_px": com[0],
                         "f_py": com[1], "f_pz": com[2]}, index=pd.Index(t, name="time"))
    loads = ExternalLoads("l", (ExternalForce("f", "pelvis", "f_v", "f_p"),), data)
    with_load = run_inverse_dynamics(model, table, loads)
    without = run_inverse_dynamics(model, table)
    assert abs(without["pelvis_ty_force"]).min() > 100  # the weight, otherwise
    for root in ("pelvis_tx_force", "pelvis_ty_force", "pelvis_tilt_moment"):
        assert np.abs(with_load[root]).max() < 1e-5 * model.total_mass, root
    # a free torque about z adds exactly itself to the pelvis tilt moment
    data2 = data.assign(f_tx=0.0, f_ty=0.0, f_tz=7.5)
    loads2 = ExternalLoads("l", (ExternalForce("f", "pelvis", "f_v", "f_p", "f_t"),), data2)
    tilt = run_inverse_dynamics(model, table, loads2)["pelvis_tilt_moment"]
    assert np.allclose(tilt, -7.5, atol=1e-6)


def test_bad_input_is_named():
    model = _h1120()
    table = _static_table(model)
    table.iloc[3, 2] = np.nan
    with pytest.raises(DataFileError, match=r"static.mot: column 'pelvis_ty' has NaN at "
                                            r"time 0.03 s \(row 4\)"):
        run_inverse_dynamics(model, table)
    empty = pd.DataFrame({"foo": np.zeros(10)}, index=pd.Index(np.arange(10) * 0.01))
    empty.attrs["source"] = "foo.mot"
    with pytest.raises(DataFileError, match="foo.mot: no column names a coordinate"):
        run_inverse_dynamics(model, empty)
    short = pd.DataFrame({"f_vx": [0.0] * 4, "f_vy": 0.0, "f_vz": 0.0},
                         index=pd.Index([0.0, 0.01, 0.02, 0.03], name="time"))
    loads = ExternalLoads("l", (ExternalForce("f", "pelvis", "f_v"),), short, datafile="grf.mot")
    with pytest.raises(DataFileError, match=r"grf.mot: external loads span 0 to 0.03 s"):
        run_inverse_dynamics(model, _static_table(model), loads)
    loads = ExternalLoads("l", (ExternalForce("f", "hand", "f_v"),), short, source="x.xml")
    with pytest.raises(DataFileError, match="x.xml: ExternalForce 'f': applied_to_body 'hand'"):
        run_inverse_dynamics(model, _static_table(model)[:6], loads)
    with pytest.raises(DataFileError, match="static.mot: 5 rows: inverse dynamics needs at least 6"):
        run_inverse_dynamics(model, _static_table(model, n=5))


def _opensim_id(model_file, coords, loads_xml, t0, t1, cutoff, out_dir):
    import opensim as osim
    osim.Logger.setLevelString("off")
    model = osim.Model(str(model_file))
    tool = osim.InverseDynamicsTool()
    tool.setModel(model)
    tool.setCoordinatesFileName(str(coords))
    tool.setExternalLoadsFileName(str(loads_xml))
    tool.setLowpassCutoffFrequency(cutoff)
    tool.setStartTime(t0)
    tool.setEndTime(t1)
    excluded = osim.ArrayStr()
    excluded.append("Muscles")
    tool.setExcludedForces(excluded)
    tool.setResultsDir(str(out_dir))
    tool.setOutputGenForceFileName("oracle_id.sto")
    assert tool.run()
    return read_storage(out_dir / "oracle_id.sto")


@pytest.mark.oracle
@pytest.mark.parametrize("cutoff", [6.0, -1.0])
def test_walk3d_matches_opensim_id(shared_dir, tmp_path, monkeypatch, cutoff):
    """Our IK of the walk markers (0.3-1.0 s) + the GRF, through our ID and OpenSim's
    InverseDynamicsTool: every generalized force within 0.1 % of its peak (measured
    ~1e-6 %)."""
    monkeypatch.chdir(tmp_path)
    d = shared_dir / WALK3D
    model_file = d / "subject_walk_scaled.osim"
    model = compile_model(read_osim(model_file))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataFileWarning)
        ik = inverse_kinematics(model, read_trc(d / "markers_walk.trc"),
                                read_ik_tasks(d / "ik_tasks_walk.xml"), time_range=(0.3, 1.0))
    coords = write_ik_motion(tmp_path / "walk_ik.mot", ik)
    ref = _opensim_id(model_file, coords, d / "grf_walk.xml", 0.5, 0.8, cutoff, tmp_path)
    ours = run_inverse_dynamics(model, read_storage(coords),
                                read_external_loads(d / "grf_walk.xml"),
                                lowpass_cutoff=cutoff if cutoff >= 0 else None,
                                time_range=(0.5, 0.8))
    assert len(ours) == len(ref) == 31
    assert np.allclose(ours.index, ref.index)
    worst = {}
    for c in ours.columns:
        peak = np.abs(ref[c]).max()
        worst[c] = 100 * np.abs(ours[c].to_numpy() - ref[c].to_numpy()).max() / peak
    assert max(worst.values()) < 0.1, sorted(worst.items(), key=lambda kv: -kv[1])[:3]
    assert np.abs(ref["knee_angle_r_moment"]).max() > 20  # a real, loaded stance
    path = write_generalized_forces(tmp_path / "ours.sto", ours)
    back = read_storage(path)
    assert list(back.columns) == list(ours.columns)
    assert back.attrs["name"] == "Inverse Dynamics Generalized Forces"
