"""The experiment manifest (``manifest.toml``): reader and its dataclasses.

The folder layout and every key are described in :mod:`stsbio.validation.experiment`
and ``validation/README.md``.  Errors are :class:`~stsbio.io.DataFileError`
naming the manifest and the line of the offending key.
"""
from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from pathlib import Path

from ..io import DataFileError
from ..toml_file import tomllib  # tomli on Python 3.10

__all__ = ["Manifest", "Participant", "TrialFiles", "read_manifest", "key_line"]


@dataclass(frozen=True)
class TrialFiles:
    name: str
    kinematics: Path
    emg: Path | None = None
    forces: Path | None = None
    rises: tuple[int, ...] | None = None   # 1-based; None = all
    line: int = 0                          # manifest line that names it


@dataclass(frozen=True)
class Participant:
    id: str
    body_mass: float | None
    trials: tuple[TrialFiles, ...]
    line: int = 0


@dataclass(frozen=True)
class Manifest:
    path: Path
    root: Path
    name: str
    participants: tuple[Participant, ...]
    rate: float | None = None
    kinematics_columns: tuple[str, ...] | None = None
    translations: tuple[str, ...] = ()
    emg_processing: str = "raw"
    emg_channels: dict = field(default_factory=dict)
    forces_normalize: str = "body_weight"
    forces_channels: dict = field(default_factory=dict)
    pelvis_height: str = "pelvis_ty"
    lean_angle: str | None = None          # None: hip_flexion_r when present
    seat_force: str | None = "seat.force_y"
    seat_force_threshold: float = 10.0
    description: str = ""


def _line_of(lines: list[str], pattern: str, start: int = 0) -> int:
    """1-based number of the first line (from ``start``) matching ``pattern``; 0 if none."""
    rx = re.compile(pattern)
    for i in range(start, len(lines)):
        if rx.search(lines[i]):
            return i + 1
    return 0


def _key_line(lines, key: str, start: int = 0) -> int:
    return _line_of(lines, rf'^\s*"?{re.escape(key)}"?\s*=', start)


def _expect(cond: bool, message: str, path, line: int) -> None:
    if not cond:
        raise DataFileError(message, path, line)


def _str_map(value, what: str, path, line: int) -> dict:
    _expect(isinstance(value, dict) and all(isinstance(v, str) for v in value.values()),
            f"{what}: expected a table of names, e.g. {{ VL_r = \"VAS_r\" }}", path, line)
    return {str(k): v for k, v in value.items()}


def _trial(entry, root: Path, path, line: int) -> TrialFiles:
    def existing(p: Path) -> Path | None:
        return p if p.is_file() else None

    if isinstance(entry, str):
        stem = root / entry
        return TrialFiles(entry, stem.with_name(stem.name + ".mot"),
                          existing(stem.with_name(stem.name + "_emg.sto")),
                          existing(stem.with_name(stem.name + "_forces.sto")), None, line)
    _expect(isinstance(entry, dict) and isinstance(entry.get("kinematics"), str),
            "trial: expected a stem string or a table with kinematics = \"file.mot\"",
            path, line)
    unknown = set(entry) - {"name", "kinematics", "emg", "forces", "rises"}
    _expect(not unknown, f"trial: unknown keys {sorted(unknown)}; expected name, "
            "kinematics, emg, forces, rises", path, line)
    rises = entry.get("rises")
    if rises is not None:
        _expect(isinstance(rises, list) and rises and
                all(isinstance(k, int) and k >= 1 for k in rises),
                "trial rises: expected a list of 1-based rise numbers", path, line)
        rises = tuple(rises)
    opt = {k: (root / entry[k] if isinstance(entry.get(k), str) else None)
           for k in ("emg", "forces")}
    return TrialFiles(str(entry.get("name", Path(entry["kinematics"]).stem)),
                      root / entry["kinematics"], opt["emg"], opt["forces"], rises, line)


def read_manifest(path: str | os.PathLike, *, root: str | os.PathLike | None = None) -> Manifest:
    """Read ``manifest.toml`` (or the one inside a folder); ``root`` overrides
    the manifest's ``root`` (the folder that trial paths are relative to)."""
    path = Path(path)
    if path.is_dir():
        path = path / "manifest.toml"
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise DataFileError("experiment manifest not found", path) from None
    lines = text.splitlines()
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        m = re.search(r"line (\d+)", str(exc))
        raise DataFileError(f"not valid TOML: {exc}", path, int(m.group(1)) if m else 0) from None
    base = Path(root) if root is not None else path.parent / doc.get("root", ".")
    _expect(base.is_dir(), f"root folder {base} does not exist", path, _key_line(lines, "root"))

    def table(key):
        value = doc.get(key, {})
        _expect(isinstance(value, dict), f"[{key}] must be a table", path, _key_line(lines, key))
        return value

    kin, emg, forces, events = (table(k) for k in ("kinematics", "emg", "forces", "events"))

    def at(section: str, key: str) -> int:
        head = _line_of(lines, rf"^\s*\[\s*{section}\s*\]")
        return _key_line(lines, key, max(head - 1, 0)) or head
    cols = kin.get("columns")
    _expect(cols is None or (isinstance(cols, list) and all(isinstance(c, str) for c in cols)),
            "kinematics columns: expected a list of coordinate names", path,
            at("kinematics", "columns"))
    processing = emg.get("processing", "raw")
    _expect(processing in ("raw", "normalized"), f"emg processing = {processing!r}: "
            "expected \"raw\" or \"normalized\"", path, at("emg", "processing"))
    normalize = forces.get("normalize", "body_weight")
    _expect(normalize in ("body_weight", "none"), f"forces normalize = {normalize!r}: "
            "expected \"body_weight\" or \"none\"", path, at("forces", "normalize"))
    rate = doc.get("rate")
    _expect(rate is None or (isinstance(rate, (int, float)) and rate > 0),
            "rate: expected a positive number (Hz)", path, _key_line(lines, "rate"))

    people = doc.get("participants")
    _expect(isinstance(people, list) and people, "expected at least one [[participants]] "
            "table with id, body_mass and trials", path, len(lines))
    participants, pos = [], 0
    for p in people:
        pos = _line_of(lines, r"^\s*\[\[\s*participants\s*\]\]", pos) or pos
        line = _key_line(lines, "id", pos) or pos
        _expect(isinstance(p.get("id"), str), "participant: expected id = \"...\"", path, line)
        mass = p.get("body_mass")
        _expect(mass is None or (isinstance(mass, (int, float)) and mass > 0),
                f"participant {p['id']}: body_mass must be a positive number (kg)", path,
                _key_line(lines, "body_mass", pos) or line)
        trials = p.get("trials")
        _expect(isinstance(trials, list) and trials,
                f"participant {p['id']}: expected trials = [ ... ]", path, line)
        tline = _key_line(lines, "trials", pos) or line
        participants.append(Participant(
            p["id"], None if mass is None else float(mass),
            tuple(_trial(t, base, path, tline) for t in trials), line))

    lean = events.get("lean_angle")
    seat = events.get("seat_force", "seat.force_y")
    return Manifest(
        path=path, root=base, name=str(doc.get("name", path.parent.name)),
        description=str(doc.get("description", "")),
        participants=tuple(participants), rate=None if rate is None else float(rate),
        kinematics_columns=None if cols is None else tuple(cols),
        translations=tuple(kin.get("translations", ())),
        emg_processing=processing,
        emg_channels=_str_map(emg.get("channels", {}), "emg channels", path,
                              at("emg", "channels")),
        forces_normalize=normalize,
        forces_channels=_str_map(forces.get("channels", {}), "forces channels", path,
                                 at("forces", "channels")),
        pelvis_height=str(events.get("pelvis_height", "pelvis_ty")),
        lean_angle=None if lean is None else (str(lean) or ""),
        seat_force=str(seat) or None,
        seat_force_threshold=float(events.get("seat_force_threshold", 10.0)))


key_line = _key_line
