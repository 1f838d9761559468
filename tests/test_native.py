"""A missing compiled shim is one clear error (stsbio.native), never a bare ImportError."""
from __future__ import annotations

import sys

import pytest

import stsbio
from stsbio.cli import main
from stsbio.compile import compile_model
from stsbio.native import ShimNotBuiltError, shim
from stsbio.osim import read_osim
from stsbio.models import resolve_model_path


@pytest.fixture
def no_shim(monkeypatch):
    """Make ``stsbio._shim`` unimportable, as in a checkout that was never built."""
    monkeypatch.delattr(stsbio, "_shim", raising=False)
    monkeypatch.setitem(sys.modules, "stsbio._shim", None)


def test_shim_loads_when_built():
    assert hasattr(shim(), "System")


def test_missing_shim_names_module_and_build(no_shim):
    with pytest.raises(ShimNotBuiltError) as err:
        shim()
    text = str(err.value)
    assert "stsbio._shim" in text and "pip install" in text and "libsimbody-dev" in text
    assert isinstance(err.value, ImportError)  # callers catching ImportError still do


def test_compile_model_raises_it(no_shim):
    spec = read_osim(str(resolve_model_path("H1120_planar")))
    with pytest.raises(ShimNotBuiltError):
        compile_model(spec)


def test_study_command_fails_once_with_exit_2(no_shim, tmp_path, capsys):
    rc = main(["study", "--study", "planar", "--out", str(tmp_path / "report")])
    err = capsys.readouterr().err
    assert rc == 2
    assert err.count("error:") == 1 and "stsbio._shim" in err and "replay failed" not in err
    assert not (tmp_path / "report" / "index.html").exists()
