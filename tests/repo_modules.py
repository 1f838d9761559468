"""Test helper: load a script of the repository that is not a package module (tools/,
validation/) by its path."""
from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def load(relative: str, name: str | None = None):
    """The module at REPO/``relative`` (e.g. "tools/scale_par.py"), freshly executed."""
    path = REPO / relative
    spec = importlib.util.spec_from_file_location(name or path.stem, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module      # dataclasses look their module up there
    spec.loader.exec_module(module)
    return module
