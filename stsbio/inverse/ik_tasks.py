"""IK task sets: marker weights and coordinate tasks, as OpenSim's ``IKTaskSet`` XML.

Reads a bare ``<IKTaskSet>`` document or an ``<InverseKinematicsTool>`` setup file that
holds one.  OpenSim's semantics, which :func:`stsbio.inverse.inverse_kinematics`
follows:

* only markers with an ``IKMarkerTask`` whose ``apply`` is true are tracked, with that
  task's ``weight``; markers of the model and the marker file without a task are ignored.
  Without any task set, every marker in both the model and the file is tracked with
  weight 1.
* an applied ``IKCoordinateTask`` pulls its coordinate towards a reference value:
  ``default_value`` (the model's default), ``manual_value`` (the task's ``value``, in
  degrees for rotational coordinates as the OpenSim GUI writes it) or ``from_file``
  (a column of the tool's ``coordinate_file``).
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

from lxml import etree

from ..io.errors import DataFileError

__all__ = ["IKCoordinateTask", "IKTaskSet", "read_ik_tasks"]

VALUE_TYPES = ("default_value", "manual_value", "from_file")


@dataclass
class IKCoordinateTask:
    name: str
    weight: float = 1.0
    value_type: str = "default_value"
    value: float = 0.0  # manual_value: degrees (rotational) or metres, as in the XML
    line: int = 0


@dataclass
class IKTaskSet:
    """Applied tasks only.  ``marker_weights`` maps marker name -> weight; ``ignored``
    lists markers whose task has ``apply`` false (kept for reports)."""

    marker_weights: dict[str, float] = field(default_factory=dict)
    coordinate_tasks: list[IKCoordinateTask] = field(default_factory=list)
    ignored: list[str] = field(default_factory=list)
    coordinate_file: str = ""
    source: str = ""


def _bool(elem, tag: str, default: bool, path) -> bool:
    node = elem.find(tag)
    if node is None or node.text is None or not node.text.strip():
        return default
    text = node.text.strip().lower()
    if text in ("true", "1", "yes"):
        return True
    if text in ("false", "0", "no"):
        return False
    raise DataFileError(f"{elem.tag}[@name='{elem.get('name')}']/{tag}: expected true or "
                        f"false, found {node.text.strip()!r}", path, node.sourceline)


def _float(elem, tag: str, default: float, path) -> float:
    node = elem.find(tag)
    if node is None or node.text is None or not node.text.strip():
        return default
    try:
        return float(node.text.strip())
    except ValueError:
        raise DataFileError(f"{elem.tag}[@name='{elem.get('name')}']/{tag}: expected a "
                            f"number, found {node.text.strip()!r}", path,
                            node.sourceline) from None


def read_ik_tasks(path: str | os.PathLike) -> IKTaskSet:
    """Parse an IK task set (bare ``IKTaskSet`` or inside an ``InverseKinematicsTool``)."""
    path = Path(path)
    if not path.is_file():
        raise DataFileError("no such IK task-set file", path)
    try:
        tree = etree.parse(str(path), etree.XMLParser(remove_comments=True))
    except etree.XMLSyntaxError as err:
        raise DataFileError(f"not well-formed XML: {err.msg}", path, err.lineno) from None
    root = tree.getroot()
    sets = [root] if root.tag == "IKTaskSet" else list(root.iter("IKTaskSet"))
    if not sets:
        raise DataFileError("no <IKTaskSet> element (expected an IK task set or an "
                            "InverseKinematicsTool setup file)", path, root.sourceline)
    tasks = IKTaskSet(source=str(path))
    coord_file = root.find(".//coordinate_file")
    if coord_file is not None and coord_file.text and coord_file.text.strip() not in (
            "", "Unassigned"):
        tasks.coordinate_file = str((path.parent / coord_file.text.strip()).resolve())
    objects = sets[0].find("objects")
    for elem in (objects if objects is not None else []):
        if not isinstance(elem.tag, str):
            continue
        name = elem.get("name")
        if elem.tag not in ("IKMarkerTask", "IKCoordinateTask"):
            raise DataFileError(f"IKTaskSet/objects/{elem.tag}: unknown task type (expected "
                                f"IKMarkerTask or IKCoordinateTask)", path, elem.sourceline)
        if not name:
            raise DataFileError(f"IKTaskSet/objects/{elem.tag}: task without a name",
                                path, elem.sourceline)
        apply = _bool(elem, "apply", True, path)
        weight = _float(elem, "weight", 1.0, path)
        if weight < 0:
            raise DataFileError(f"{elem.tag}[@name='{name}']/weight: must be >= 0, found "
                                f"{weight}", path, elem.sourceline)
        if elem.tag == "IKMarkerTask":
            if apply:
                tasks.marker_weights[name] = weight
            else:
                tasks.ignored.append(name)
            continue
        if not apply:
            tasks.ignored.append(name)
            continue
        vt = (elem.findtext("value_type") or "default_value").strip()
        if vt not in VALUE_TYPES:
            raise DataFileError(f"IKCoordinateTask[@name='{name}']/value_type: expected one "
                                f"of {', '.join(VALUE_TYPES)}, found {vt!r}", path,
                                elem.sourceline)
        tasks.coordinate_tasks.append(IKCoordinateTask(
            name, weight, vt, _float(elem, "value", 0.0, path), elem.sourceline or 0))
    return tasks
