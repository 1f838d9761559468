"""``stsbio model export``: OpenSim 4.6 loads the exported MCFB1 and H1120_planar (with and
without the chair), and its mass matrix and muscle lengths agree with stsbio's (the engine
tests' tolerances: mass matrix 1e-6 relative, path lengths 1e-9 m)."""
from __future__ import annotations

import argparse

import numpy as np
import pytest

from engine_cases import rel_err, state_from
from stsbio.cli import model as model_cli
from stsbio.compile import compile_model
from stsbio.dynamics import mass_matrix
from stsbio.osim import read_osim
from stsbio.paths import path_lengths
from stsbio.poses import seated_pose, standing_pose

pytestmark = pytest.mark.oracle


def _export(argv) -> int:
    parser = argparse.ArgumentParser(prog="stsbio")
    sub = parser.add_subparsers(dest="command", required=True)
    model_cli.add_parser(sub)
    return model_cli.run(parser.parse_args(["model", "export"] + argv))


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    d = tmp_path_factory.mktemp("export")
    out = {}
    for name, extra in (("MCFB1", []), ("MCFB1_chair", ["--chair", "low", "--armrests"]),
                        ("H1120_planar", [])):
        path = d / f"{name}.osim"
        assert _export([name.split("_chair")[0], "--out", str(path)] + extra) == 0
        out[name] = path
    return out


@pytest.mark.parametrize("name,n_coords,n_muscles", [("MCFB1", 26, 52),
                                                     ("MCFB1_chair", 26, 52),
                                                     ("H1120_planar", 11, 20)])
def test_opensim_agrees(exported, oracle, name, n_coords, n_muscles):
    path = exported[name]
    spec = read_osim(str(path))
    model = compile_model(spec)
    ref = oracle(str(path))
    assert len(ref.coordinate_names) == n_coords and len(ref.muscle_names) == n_muscles
    assert ref.total_mass() == pytest.approx(model.total_mass, rel=1e-12)
    base = name.split("_chair")[0]
    poses = [standing_pose(spec), seated_pose(base, "AC" if base == "MCFB1" else "AS")]
    if base == "MCFB1":
        poses.append(seated_pose(base, "TP", "low"))
    poses += ref.random_poses(3, seed=5)
    worst_m, worst_l = 0.0, 0.0
    for q in poses:
        st = state_from(model, q)
        M = mass_matrix(model, st)
        names, Mr = ref.mass_matrix(q)
        order = [names.index(n) for n in model.coordinate_names]
        worst_m = max(worst_m, rel_err(M, Mr[np.ix_(order, order)]))
        L = path_lengths(model, st)
        Lr = ref.path_lengths(q)
        worst_l = max(worst_l, max(abs(L[i] - Lr[n]) for i, n in enumerate(model.muscle_names)))
    assert worst_m <= 1e-6
    assert worst_l <= 1e-9


def test_export_skips_stsbio_only_elements(exported):
    import opensim
    text = exported["MCFB1_chair"].read_text()
    assert "<!--stsbio <ContactCapsule" in text and "<!--stsbio <ContactBox" in text
    assert "<!--stsbio <ContactForce" in text
    m = opensim.Model(str(exported["MCFB1_chair"]))
    m.initSystem()
    names = [m.getContactGeometrySet().get(i).getName()
             for i in range(m.getContactGeometrySet().getSize())]
    assert "butt" in names and "floor" in names and "wrist_r" in names  # spheres, floor
    assert "thigh_r" not in names and "chair_seat" not in names  # capsules, boxes skipped
    # stsbio reads its own elements back
    spec = read_osim(str(exported["MCFB1_chair"]))
    assert {"thigh_r", "chair_seat", "chair_armrest_l"} <= {g.name for g in
                                                             spec.contact_geometry}


def test_export_armrests_need_a_chair(tmp_path):
    with pytest.raises(SystemExit, match="--chair"):
        _export(["MCFB1", "--out", str(tmp_path / "x.osim"), "--armrests"])
