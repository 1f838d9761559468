"""stsbio.model_check and ``stsbio model check``."""
from __future__ import annotations

import argparse
import json
import re

import pytest

from stsbio.cli import model as model_cli
from stsbio.model_check import check_model, format_report
from stsbio.models import resolve_model_path


def _cli(argv) -> int:
    parser = argparse.ArgumentParser(prog="stsbio")
    sub = parser.add_subparsers(dest="command", required=True)
    model_cli.add_parser(sub)
    return model_cli.run(parser.parse_args(argv))


@pytest.fixture(scope="module")
def report():
    return check_model("H1120_planar")


@pytest.fixture(scope="module")
def osim_text():
    return resolve_model_path("H1120_planar").read_text()


def _broken(tmp_path, text, name="broken.osim"):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def _move_point(text: str, point: str, new_location: str) -> str:
    pat = re.compile(r'(<PathPoint name="' + re.escape(point) + r'">.*?<location>)[^<]*(<)',
                     re.S)
    out, n = pat.subn(r"\g<1>" + new_location + r"\g<2>", text, count=1)
    assert n == 1, point
    return out


def test_h1120_passes(report):
    assert report.ok, report.anomalies
    assert report.mass == pytest.approx(74.5314, abs=1e-6)
    assert report.standing_height == pytest.approx(1.80, abs=0.01)
    assert "head_top" in report.height_source
    assert len({r.muscle for r in report.moment_arms}) == 20
    spans = {(r.muscle, r.coordinate) for r in report.moment_arms}
    assert ("HAM_r", "hip_flexion_r") in spans and ("HAM_r", "knee_angle_r") in spans
    assert ("GAS_l", "ankle_angle_l") in spans and ("PSOAS_r", "lumbar_extension") in spans
    assert ("VAS_r", "hip_flexion_r") not in spans
    assert all(r.consistent for r in report.moment_arms)
    assert {f.pose for f in report.fibers} == {"standing", "seated"}
    assert all(0.5 <= f.norm_fiber_length <= 1.5 for f in report.fibers)
    assert {c.name for c in report.contacts} == {"ground_r", "ground_l", "seat"}
    assert report.unpaired_geometry == []


def test_format_report(report):
    text = format_report(report)
    assert "OK: no anomalies" in text
    for word in ("mass", "standing height", "moment arms", "normalized fiber length",
                 "contact pairs", "GMAX_r", "hip extensor", "ground_r"):
        assert word in text


def test_cli_exit_zero_and_json(capsys):
    assert _cli(["model", "check", "H1120_planar"]) == 0
    assert "OK: no anomalies" in capsys.readouterr().out
    assert _cli(["model", "check", "H1120_planar", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["ok"] is True and data["anomalies"] == []


def test_flipped_moment_arm_fails(tmp_path, osim_text, capsys):
    # move SOL_r's insertion from the heel to in front of the ankle: it dorsiflexes
    path = _broken(tmp_path, _move_point(osim_text, "SOL_r-P2", "0.15 0.031 -0.0053"))
    assert _cli(["model", "check", path]) == 1
    out = capsys.readouterr().out
    assert "SOL_r is a plantarflexor but acts as a dorsiflexor about ankle_angle_r" in out
    rep = check_model(path)
    bad = [(r.muscle, r.coordinate) for r in rep.moment_arms if not r.ok]
    assert bad == [("SOL_r", "ankle_angle_r")]


def test_sign_change_fails(tmp_path, osim_text):
    # VAS_r's tibial point behind the knee: the moment arm changes sign with knee angle
    rep = check_model(_broken(tmp_path, _move_point(osim_text, "VAS_r-P3",
                                                    "-0.04 0.025 0.0018")))
    assert not rep.ok
    assert any(a.startswith("VAS_r moment arm about knee_angle_r changes sign")
               for a in rep.anomalies)


def test_bad_tendon_slack_length_fails(tmp_path, osim_text):
    text = osim_text.replace("<tendon_slack_length>0.123</tendon_slack_length>",
                             "<tendon_slack_length>0.3</tendon_slack_length>", 1)  # VAS_r
    rep = check_model(_broken(tmp_path, text))
    assert not rep.ok
    assert any(a.startswith("VAS_r normalized fiber length") and "tendon_slack_length" in a
               for a in rep.anomalies)


def test_full_range_reports_extreme_sign_flips():
    # straight-line paths flip near the joint limits (ILIAC above ~105 deg hip flexion)
    rep = check_model("H1120_planar", n_samples=7, full_range=True)
    assert any(a.startswith("ILIAC_r moment arm about hip_flexion_r changes sign")
               for a in rep.anomalies)


def test_model_without_recipe_or_contacts(opensim_models_dir):
    rep = check_model(str(opensim_models_dir / "gait10dof18musc.osim"), n_samples=5)
    assert any("no seated-pose recipe" in n for n in rep.notes)
    assert {f.pose for f in rep.fibers} == {"standing"}
    assert rep.contacts == []
    assert "no head_top" not in rep.height_source  # falls back to a documented source
    assert rep.standing_height > 1.0


def test_registered_in_main_cli(capsys):
    from stsbio import cli
    if "model" not in cli.COMMAND_MODULES:
        pytest.skip("'model' not yet registered in stsbio.cli.COMMAND_MODULES")
    assert cli.main(["model", "check", "H1120_planar"]) == 0


def test_mcfb1_rules_for_3d_muscles():
    """3-D muscles: expected functions must hold over >= 90 % of the sampled range; the
    secondary actions of known muscles (hip rotation, shoulder rotation...) are reported
    but not judged."""
    rep = check_model("MCFB1", n_samples=7)
    assert rep.ok, rep.anomalies
    rows = {(r.muscle, r.coordinate): r for r in rep.moment_arms}
    assert rows[("GMED_r", "hip_adduction_r")].expected == -1
    assert rows[("GMED_r", "hip_adduction_r")].coverage >= 0.9
    assert rows[("DEL2_l", "arm_add_l")].expected == -1
    secondary = [r for r in rep.moment_arms if r.expected is None]
    assert secondary and any(not r.consistent for r in secondary)  # mixed, yet no anomaly
    assert ("TRIL_r", "arm_flex_r") in rows and ("VAS_r", "hip_flexion_r") not in rows


def test_coverage_below_90_percent_fails(tmp_path):
    # DEL1_r's origin moved behind the shoulder: it extends over most of the range
    text = resolve_model_path("MCFB1").read_text()
    path = _broken(tmp_path, _move_point(text, "DEL1_r-P1", "-0.045 0.282 0.15"), "m.osim")
    rep = check_model(path, n_samples=7)
    bad = [a for a in rep.anomalies if a.startswith("DEL1_r")]
    assert bad and "shoulder flexor" in bad[0]
