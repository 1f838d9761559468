"""Inverse kinematics (stsbio.inverse): task sets, synthetic recovery, OpenSim oracle."""
from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest

from stsbio.compile import compile_model
from stsbio.io import read_storage, read_trc
from stsbio.io.errors import DataFileError, DataFileWarning
from stsbio.io.trc import MarkerTable
from stsbio.kinematics import marker_positions
from stsbio.models import resolve_model_path
from stsbio.osim import read_osim
from stsbio.spec import MarkerSpec
from stsbio.inverse import IKTaskSet, inverse_kinematics, read_ik_tasks
from stsbio.inverse.ik_output import ik_motion_table, write_ik_motion

GAIT10 = "data/opensim_gait10"
WALK3D = "data/opensim_walk3d"


# ------------------------------------------------------------------ helpers
def _h1120_with_markers(lock: str | None = None):
    """The shipped planar sit-to-stand model with three markers per body."""
    spec = read_osim(resolve_model_path("H1120_planar"))
    offsets = [(0.05, 0.02, 0.04), (-0.04, -0.15, -0.05), (0.02, -0.3, 0.06)]
    spec.markers = [MarkerSpec(f"{b.name}_{k}", b.name, o)
                    for b in spec.bodies for k, o in enumerate(offsets)]
    if lock:
        for c in spec.coordinates():
            if c.name == lock:
                c.locked = True
    return compile_model(spec)


def _known_motion(model, n=60):
    t = np.linspace(0.0, 1.2, n)
    q = np.tile(model.default_q, (n, 1))
    rng = np.random.default_rng(3)
    for j, name in enumerate(model.coordinate_names):
        amp = 0.3 if model.motion_types[j] == "rotational" else 0.2
        q[:, j] += amp * np.sin(2 * np.pi * (0.4 + 0.3 * rng.random()) * t + rng.random())
    lo, hi = np.asarray(model.coordinate_ranges).T
    return t, np.clip(q, lo + 1e-3, hi - 1e-3)


def _markers_of(model, t, q) -> MarkerTable:
    s = model.make_state()
    xyz = np.empty((len(t), model.n_markers, 3))
    for k in range(len(t)):
        s.q = q[k]
        xyz[k] = marker_positions(model, s)
    return MarkerTable(t, model.marker_names, xyz * 1000.0, units="mm")


def _angles_deg(model, q):
    out = np.array(q, dtype=float)
    rot = [m in ("rotational", "coupled") for m in model.motion_types]
    out[:, rot] = np.rad2deg(out[:, rot])
    trans = [m == "translational" for m in model.motion_types]
    return out, np.array(rot), np.array(trans)


# --------------------------------------------------------------- task sets
def test_task_set_reads_weights_and_skips_unapplied(shared_dir):
    tasks = read_ik_tasks(shared_dir / GAIT10 / "gait10_walk_Setup_IK.xml")
    assert tasks.marker_weights["Top.Head"] == 3.0
    assert tasks.marker_weights["Sternum"] == 1.0
    assert "R.Knee.Lat" in tasks.ignored and "R.Knee.Lat" not in tasks.marker_weights
    assert len(tasks.marker_weights) == 31


def test_task_set_errors_name_file_and_line(tmp_path):
    bad = tmp_path / "tasks.xml"
    bad.write_text("<IKTaskSet><objects>\n<IKMarkerTask name='A'>\n"
                   "<weight>heavy</weight></IKMarkerTask></objects></IKTaskSet>")
    with pytest.raises(DataFileError, match=r"tasks.xml:3: .*weight: expected a number"):
        read_ik_tasks(bad)
    bad.write_text("<IKTaskSet><objects><IKMarkerTask name='A'>")
    with pytest.raises(DataFileError, match=r"tasks.xml:1: not well-formed"):
        read_ik_tasks(bad)


# ------------------------------------------------------------ synthetic motion
def test_synthetic_markers_recover_the_motion():
    model = _h1120_with_markers()
    t, q = _known_motion(model)
    result = inverse_kinematics(model, _markers_of(model, t, q))
    got, rot, trans = _angles_deg(model, result.q)
    want, _, _ = _angles_deg(model, q)
    rms = np.sqrt(np.mean((got - want) ** 2, axis=0))
    assert rms[rot].max() < 0.1, dict(zip(model.coordinate_names, rms))
    assert rms[trans].max() < 1e-4  # m
    assert result.marker_error_rms.max() < 1e-6
    table = ik_motion_table(result)
    assert table.attrs["in_degrees"] and np.allclose(
        table["knee_angle_r"], np.rad2deg(q[:, model.coordinate("knee_angle_r")]), atol=0.1)


def test_marker_gaps_are_skipped_per_frame_and_reported():
    model = _h1120_with_markers()
    t, q = _known_motion(model, n=30)
    markers = _markers_of(model, t, q)
    j = markers.names.index("tibia_r_1")
    markers.xyz[5:12, j, :] = np.nan
    with pytest.warns(DataFileWarning, match=r"tibia_r_1 \(7 frames\)"):
        result = inverse_kinematics(model, markers)
    assert result.skipped == {"tibia_r_1": 7}
    k = result.marker_names.index("tibia_r_1")
    assert np.isnan(result.marker_errors[5:12, k]).all()
    assert np.isfinite(result.marker_errors[:5, k]).all()
    got, rot, _ = _angles_deg(model, result.q)
    want, _, _ = _angles_deg(model, q)
    assert np.abs(got - want)[:, rot].max() < 0.1


def test_locked_coordinate_stays_at_default_and_clamped_stays_in_range():
    model = _h1120_with_markers(lock="lumbar_extension")
    t, q = _known_motion(model, n=10)
    result = inverse_kinematics(model, _markers_of(model, t, q))
    j = model.coordinate("lumbar_extension")
    assert np.allclose(result.q[:, j], model.default_q[j], atol=0, rtol=0)
    # clamp the right knee to a range that excludes the motion: it sits on the bound
    spec = read_osim(resolve_model_path("H1120_planar"))
    spec.markers = list(model.spec.markers)
    for c in spec.coordinates():
        if c.name == "knee_angle_r":
            c.clamped, c.range = True, (-0.3, 0.1)
    clamped = compile_model(spec)
    res = inverse_kinematics(clamped, _markers_of(model, t, q))
    k = clamped.coordinate("knee_angle_r")
    assert res.q[:, k].min() >= -0.3 - 1e-12 and res.q[:, k].max() <= 0.1 + 1e-12
    assert np.isclose(res.q[:, k], -0.3).any() or np.isclose(res.q[:, k], 0.1).any()


def test_coordinate_task_pulls_an_unobserved_coordinate(tmp_path):
    model = _h1120_with_markers()
    t, q = _known_motion(model, n=5)
    markers = _markers_of(model, t, q)
    keep = [i for i, n in enumerate(markers.names) if not n.startswith("thorax")]
    markers = dataclasses.replace(markers, names=tuple(markers.names[i] for i in keep),
                                  xyz=markers.xyz[:, keep])
    tasks = IKTaskSet(marker_weights={n: 1.0 for n in markers.names})
    from stsbio.inverse import IKCoordinateTask
    tasks.coordinate_tasks = [IKCoordinateTask("thorax_extension", 1.0, "manual_value", 12.0)]
    result = inverse_kinematics(model, markers, tasks)
    j = model.coordinate("thorax_extension")
    assert np.allclose(np.rad2deg(result.q[:, j]), 12.0, atol=1e-4)


def test_no_common_marker_is_a_clear_error():
    model = _h1120_with_markers()
    markers = MarkerTable([0.0, 0.01], ("X",), np.zeros((2, 1, 3)), units="m",
                          source="lab.trc")
    with pytest.raises(DataFileError, match=r"lab.trc: no marker of the model"):
        inverse_kinematics(model, markers)


# ------------------------------------------------------------- OpenSim oracle
def _opensim_ik(model_file, trc, tasks_xml, t0, t1, out_dir, accuracy=1e-5):
    import opensim as osim
    osim.Logger.setLevelString("off")
    tool = osim.InverseKinematicsTool()
    tool.setName("oracle")
    model = osim.Model(str(model_file))  # the tool keeps a pointer: keep the objects alive
    task_set = osim.IKTaskSet(str(tasks_xml))
    tool.setModel(model)
    tool.setMarkerDataFileName(str(trc))
    tool.set_IKTaskSet(task_set)
    tool.setStartTime(t0)
    tool.setEndTime(t1)
    tool.set_accuracy(accuracy)
    tool.set_report_errors(True)
    tool.setResultsDir(str(out_dir))
    tool.setOutputMotionFileName(str(out_dir / "oracle_ik.mot"))
    assert tool.run()
    return (read_storage(out_dir / "oracle_ik.mot"),
            read_storage(out_dir / "oracle_ik_marker_errors.sto"))


def _compare(model, result, motion):
    """Per-coordinate RMS difference: degrees (rotational, coupled) or mm."""
    out = {}
    for j, name in enumerate(model.coordinate_names):
        ref = motion[name].to_numpy()
        ours = result.q[:, j]
        if model.motion_types[j] == "rotational":
            ours = np.rad2deg(ours)
        elif model.motion_types[j] == "coupled":
            ref, ours = np.rad2deg(ref), np.rad2deg(ours)
        else:
            ref, ours = ref * 1e3, ours * 1e3
        out[name] = float(np.sqrt(np.mean((ours - ref) ** 2)))
    return out


@pytest.mark.oracle
def test_gait10_matches_opensim_ik(shared_dir, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    d = shared_dir / GAIT10
    tasks_xml = tmp_path / "tasks.xml"
    from lxml import etree
    setup = etree.parse(str(d / "gait10_walk_Setup_IK.xml"))
    doc = etree.Element("OpenSimDocument", Version="30000")
    doc.append(setup.find(".//IKTaskSet"))
    etree.ElementTree(doc).write(str(tasks_xml))
    motion, errors = _opensim_ik(d / "subject01.osim", d / "example_gait10_subject01_walk.trc",
                                 tasks_xml, 0.4, 1.0, tmp_path)
    model = compile_model(read_osim(d / "subject01.osim"))
    result = inverse_kinematics(model, read_trc(d / "example_gait10_subject01_walk.trc"),
                                read_ik_tasks(tasks_xml), time_range=(0.4, 1.0))
    assert len(result.time) == len(motion) == 37
    rms = _compare(model, result, motion)
    assert max(rms.values()) < 0.1, rms  # measured 0.01 deg / mm
    diff = result.marker_error_rms - errors["marker_error_RMS"].to_numpy()
    assert np.abs(diff).max() < 1e-4  # 0.1 mm; RMS error itself is ~36 mm
    path = write_ik_motion(tmp_path / "ours.mot", result)
    import opensim as osim
    back = osim.TimeSeriesTable(str(path))
    assert back.getNumRows() == 37 and back.getTableMetaDataAsString("inDegrees") == "yes"


@pytest.mark.oracle
def test_walk3d_matches_opensim_ik(shared_dir, tmp_path, monkeypatch):
    """At OpenSim's default accuracy (1e-5) the Assembler stops before the weakly
    observed forearm rotations (pro_sup) converge; our fit reaches a lower cost in every
    frame.  At accuracy 1e-8 OpenSim converges to our solution."""
    monkeypatch.chdir(tmp_path)
    d = shared_dir / WALK3D
    tasks = d / "ik_tasks_walk.xml"
    trc = d / "markers_walk.trc"
    model = compile_model(read_osim(d / "subject_walk_scaled.osim"))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataFileWarning)  # the *Ground markers are absent
        result = inverse_kinematics(model, read_trc(trc), read_ik_tasks(tasks),
                                    time_range=(0.5, 0.6))
    _, default_errors = _opensim_ik(d / "subject_walk_scaled.osim", trc, tasks, 0.5, 0.6,
                                    tmp_path)
    assert len(result.marker_names) == 24
    excess = result.marker_error_rms - default_errors["marker_error_RMS"].to_numpy()
    assert excess.max() < 1e-5  # never more than 0.01 mm above OpenSim's
    tight, _ = _opensim_ik(d / "subject_walk_scaled.osim", trc, tasks, 0.5, 0.6, tmp_path,
                           accuracy=1e-8)
    rms = _compare(model, result, tight)
    assert max(rms.values()) < 0.5, rms  # measured <= 0.1 deg over the whole trial
    assert np.median(list(rms.values())) < 0.02
