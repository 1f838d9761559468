"""ParameterSet: SCONE's mean~std<min,max> syntax and .par files."""
import glob
import math
import os

import numpy as np
import pytest

from stsbio.control import ParameterError, ParameterSet, ParSpec, format_spec, parse_spec

_HERE = os.path.dirname(os.path.abspath(__file__))
_SHARED = [os.path.join(_HERE, "..", "shared"), os.path.join(_HERE, "..", "..", "shared")]
REAL_PARS = sorted({os.path.realpath(p) for root in _SHARED for p in glob.glob(
    os.path.join(root, "models", "scone_h1120_*", "data", "init_files", "*.par"))})
INF = math.inf


@pytest.mark.parametrize("text, expect", [
    ("0.5", ParSpec(0.5, 0.0)),                              # constant
    ("~0.5", ParSpec(0.5, 0.05)),                            # auto std 0.1·|mean|
    ("~0.05<-10,10>", ParSpec(0.05, 0.01, -10, 10)),          # auto std minimum 0.01
    ("~-0.55<-10,0>", ParSpec(-0.55, 0.055, -10, 0)),
    ("-0.105~0.001<-0.5,0.5>", ParSpec(-0.105, 0.001, -0.5, 0.5)),
    ("<0,1>", ParSpec(0.5, 0.25, 0, 1)),                      # centre, (max−min)/4
    ("0.2<0,1>", ParSpec(0.2, 0.25, 0, 1)),
    ("0.2~0.05[0,1]", ParSpec(0.2, 0.05, 0, 1)),
    (" 1e-2 ~ 2E-3 ( -1 , 1 ) ", ParSpec(0.01, 0.002, -1, 1)),
    ('"~0.05<-1,1>"', ParSpec(0.05, 0.01, -1, 1)),            # quoted, as in .scone files
    (3, ParSpec(3.0)),
])
def test_parse_spec(text, expect):
    got = parse_spec(text)
    assert got.mean == pytest.approx(expect.mean)
    assert got.std == pytest.approx(expect.std)
    assert (got.min, got.max) == (expect.min, expect.max)
    assert got.is_free == (expect.std > 0)


@pytest.mark.parametrize("text", ["", "abc", "0.1~", "~0.1<1,0>", "0.1<0,1]", "5<0,1>",
                                  "0.1~-0.2", "0.1<0;1>"])
def test_parse_spec_errors_name_the_parameter(text):
    with pytest.raises(ParameterError, match="P1.VAS_r.KL"):
        parse_spec(text, "P1.VAS_r.KL")


def test_format_spec_round_trips():
    for text in ["~0.2<-10,10>", "-0.105~0.001<-0.5,0.5>", "0.5", "1.5~0.3"]:
        spec, back = parse_spec(text), parse_spec(format_spec(parse_spec(text)))
        for a in ("mean", "std", "min", "max"):
            assert getattr(back, a) == pytest.approx(getattr(spec, a), rel=1e-12)


def test_parameter_set_is_an_ordered_mapping_of_values():
    ps = ParameterSet.from_specs({"b": "~1<0,2>", "a": "0.5", "c": "<0,4>"})
    assert list(ps) == ["b", "a", "c"]
    assert dict(ps) == {"b": 1.0, "a": 0.5, "c": 2.0}
    assert ps.n_free == 2 and list(ps.free) == [True, False, True]
    ps.set_values({"a": 0.7})
    assert ps["a"] == 0.7 and ps.spec("c") == ParSpec(2.0, 1.0, 0.0, 4.0)
    with pytest.raises(ParameterError, match="duplicate"):
        ParameterSet(["x", "x"], [0, 0], [1, 1], [-1, -1], [1, 1])


def test_par_round_trip_and_layout(tmp_path):
    ps = ParameterSet.from_specs({"P1.VAS_r.KL": "~0.2<-10,10>",
                                  "P1.VAS_r-pelvis_tilt.P0": "-0.105~0.001<-0.5,0.5>",
                                  "P1.duration": "0.45~0.05<0.05,2>"})
    ps.set_values(np.array([0.123456789, -1.5e-7, 0.5]))
    path = tmp_path / "best.par"
    ps.write_par(path)
    lines = path.read_text().splitlines()
    assert lines[0].startswith("P1.VAS_r.KL" + " " * (52 - len("P1.VAS_r.KL")) + "\t")
    assert lines[0].count("\t") == 4 and lines[0].endswith("\t")
    back = ParameterSet.read_par(path)
    assert back.names == ps.names
    for a in ("value", "mean", "std"):                   # round-trip floats: exact
        np.testing.assert_array_equal(getattr(back, a), getattr(ps, a))
    assert os.listdir(tmp_path) == ["best.par"]          # no temp file left behind
    ps.write_par(path, digits=8)                         # SCONE's own precision
    assert path.read_text().splitlines()[0].split("\t")[1] == "0.12345679"
    np.testing.assert_allclose(ParameterSet.read_par(path).value, ps.value, rtol=1e-7)


def test_write_par_replaces_atomically(tmp_path, monkeypatch):
    path = tmp_path / "x.par"
    ParameterSet.from_specs({"a": "~1"}).write_par(path)
    before = path.read_text()

    def boom(src, dst):
        raise OSError("disk full")
    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(OSError):
        ParameterSet.from_specs({"b": "~2"}).write_par(path)
    assert path.read_text() == before
    assert os.listdir(tmp_path) == ["x.par"]


@pytest.mark.skipif(not REAL_PARS, reason="shared SCONE models not present")
@pytest.mark.parametrize("path", REAL_PARS, ids=os.path.basename)
def test_reads_the_real_scone_par_files(path, tmp_path):
    ps = ParameterSet.read_par(path)
    assert len(ps) == 551                  # 242 per RF state, gait states, transitions
    assert sum(n.startswith("RF1.") for n in ps) == 242
    assert "transition1" in ps and "RF2.vasti_r-hamstrings_r.KL" in ps
    assert np.all(ps.std >= 0) and ps.n_free == len(ps)
    ps.write_par(tmp_path / "copy.par", digits=8)
    back = ParameterSet.read_par(tmp_path / "copy.par")
    np.testing.assert_array_equal(back.value, ps.value)    # 8 digits in, 8 digits out
    with open(path, newline="") as f:                      # the real layout, CRLF ends
        first = f.readline()
    with open(tmp_path / "copy.par", newline="") as f:
        assert f.readline() == first.replace("\r\n", "\n")


@pytest.mark.skipif(not REAL_PARS, reason="shared SCONE models not present")
def test_real_par_values():
    path = [p for p in REAL_PARS if p.endswith("NormalSeat.par")][0]
    ps = ParameterSet.read_par(path)
    i = ps.index("RF1.iliacus_r.KL")
    assert (ps.value[i], ps.mean[i], ps.std[i]) == (0.23880114, 0.23896146, 0.00010884087)
    assert ps["transition1"] == pytest.approx(0.45279126)


@pytest.mark.parametrize("content, line, what", [
    ("a\t1\t1\t0.1\nb\t1\t1\n", 2, "expected 4 fields"),
    ("a\t1\t1\t0.1\n\n# comment\nb\t1\tx\t0.1\n", 4, "not a number"),
    ("a\t1\t1\t0.1\na\t2\t2\t0.1\n", 2, "already defined on line 1"),
    ("a\t1\t1\t-0.1\n", 1, "std >= 0"),
    ("a\tnan\t1\t0.1\n", 1, "finite"),
])
def test_malformed_par_lines_name_file_and_line(tmp_path, content, line, what):
    path = tmp_path / "bad.par"
    path.write_text(content)
    with pytest.raises(ParameterError) as err:
        ParameterSet.read_par(path)
    msg = str(err.value)
    assert msg.startswith(f"{path}:{line}: ") and what in msg


def test_apply_init_takes_values_and_clips_to_bounds(tmp_path):
    template = ParameterSet.from_specs({"a": "~0.2<0,1>", "b": "~0.5<-1,1>", "c": "3"})
    init = ParameterSet(["a", "b", "zzz"], mean=[0.3, 5.0, 1], std=[0.01, 0.02, 1],
                        min=[-INF] * 3, max=[INF] * 3, value=[0.35, 4.0, 1])
    unknown = template.apply_init(init)
    assert unknown == ["zzz"]
    assert template["a"] == 0.35 and template.mean[0] == 0.3 and template.std[0] == 0.01
    assert template["b"] == 1.0 and template.mean[1] == 1.0      # clipped into <-1,1>
    assert template["c"] == 3.0 and template.std[2] == 0.0      # constants stay constant


def test_split_sides_starts_both_sides_from_the_shared_parameter():
    from stsbio.control.parameters import split_sides
    sym = ParameterSet(["P1.DEL1.C0", "P1.DEL1-PECM1.KL", "P1.VAS.C0", "P9.old"],
                       [0.2, -0.1, 0.3, 1], [0.01, 0.1, 0.02, 1], [-1, -10, -1, 0],
                       [1, 10, 1, 2], value=[0.25, -0.15, 0.35, 1])
    names = ["P1.DEL1_r.C0", "P1.DEL1_l.C0", "P1.DEL1_r-PECM1_r.KL", "P1.VAS.C0",
             "P1.TRIL_r.C0"]
    out = split_sides(sym, names)
    assert out.names == ["P1.DEL1_r.C0", "P1.DEL1_l.C0", "P1.DEL1_r-PECM1_r.KL", "P1.VAS.C0"]
    assert out["P1.DEL1_r.C0"] == out["P1.DEL1_l.C0"] == 0.25      # both sides, one start
    assert out["P1.DEL1_r-PECM1_r.KL"] == -0.15 and out["P1.VAS.C0"] == 0.35
    i = out.index("P1.DEL1_l.C0")
    assert (out.mean[i], out.std[i], out.min[i], out.max[i]) == (0.2, 0.01, -1, 1)
    again = split_sides(out, names)                 # a per-side .par for per-side arms
    assert again.names == out.names and list(again.value) == list(out.value)


def test_split_sides_refuses_per_side_values_for_a_shared_parameter():
    """A per-side .par read by a symmetric controller would start it from one side's
    values (or, SCONE-like, from the template's priors): an error instead."""
    from stsbio.control.parameters import split_sides
    sided = ParameterSet(["P1.DEL1_r.C0", "P1.DEL1_l.C0"], [0.2, 0.3], [0.01, 0.01],
                         [-1, -1], [1, 1])
    with pytest.raises(ParameterError, match=r"P1\.DEL1_r\.C0.*per-side values of "
                                             r"'P1\.DEL1\.C0'.*per_side_limbs"):
        split_sides(sided, ["P1.DEL1.C0"])
