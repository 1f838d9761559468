"""IK results as OpenSim writes them: the coordinates ``.mot`` (degrees) and the
``_ik_marker_errors.sto`` table (total_squared_error, marker_error_RMS, marker_error_max)."""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pandas as pd

from ..io.storage import write_storage
from .inverse_kinematics import IKResult

__all__ = ["ik_motion_table", "marker_errors_table", "write_ik_motion",
           "write_marker_errors", "marker_errors_path"]

_COMMENTS = ["", "Units are S.I. units (second, meters, Newtons, ...)",
             "If the header above contains a line with 'inDegrees', this indicates whether "
             "rotational values are in degrees (yes) or radians (no).", ""]


def ik_motion_table(result: IKResult) -> pd.DataFrame:
    """Coordinates per frame, rotational ones in degrees (OpenSim's IK ``.mot``)."""
    values = result.q.copy()
    rot = np.array([t == "rotational" for t in result.motion_types])
    values[:, rot] = np.rad2deg(values[:, rot])
    table = pd.DataFrame(values, columns=list(result.coordinate_names),
                         index=pd.Index(result.time, name="time"))
    table.attrs.update(name="Coordinates", in_degrees=True)
    return table


def marker_errors_table(result: IKResult) -> pd.DataFrame:
    table = pd.DataFrame({"total_squared_error": result.total_squared_error,
                          "marker_error_RMS": result.marker_error_rms,
                          "marker_error_max": result.marker_error_max},
                         index=pd.Index(result.time, name="time"))
    table.attrs.update(name="Model Marker Errors from IK", in_degrees=False)
    return table


def write_ik_motion(path: str | os.PathLike, result: IKResult) -> Path:
    return write_storage(path, ik_motion_table(result), name="Coordinates",
                         in_degrees=True, version=1, comments=_COMMENTS)


def marker_errors_path(motion_path: str | os.PathLike) -> Path:
    """Beside the motion: ``walk.mot`` -> ``walk_ik_marker_errors.sto`` (OpenSim's
    ``<tool name>_ik_marker_errors.sto``); ``walk_ik.mot`` -> ``walk_ik_marker_errors.sto``."""
    p = Path(motion_path)
    stem = p.stem[:-3] if p.stem.endswith("_ik") else p.stem
    return p.with_name(f"{stem}_ik_marker_errors.sto")


def write_marker_errors(path: str | os.PathLike, result: IKResult) -> Path:
    return write_storage(path, marker_errors_table(result),
                         name="Model Marker Errors from IK", in_degrees=False, version=1)
