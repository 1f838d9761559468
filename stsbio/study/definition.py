"""Study definitions (``studies/<name>/study.toml``) and where the shipped studies live.

A study file::

    name = "sts3d"
    title = "MCFB1 arm strategies (thesis sections 3.3-3.6)"
    [report]
    thesis = true                      # show the thesis's Table 3 beside ours
    differences = "why: (1) ... (2) ..."  # free text the report prints, notes numbered
    explains = { "low seat costs more" = 2 }  # optional: a check (part of its name) and
                                       # the note that says why ours disagree there
    [[conditions]]
    strategy = "AC"                    # AC | AS | AP | TP
    condition = "normal"               # normal | low | unloaded
    scenario = "AC_normal.toml"        # relative to the study folder
    solution = "results/AC_normal"     # the optimization's results folder
    thesis = "AC_normal"               # optional: the thesis row it is compared with
    stages = ["stages/a.toml"]         # optional (--optimize): scenarios optimized first, in
                                       # order, each into results/<its name>
    final = "stages/b.toml"            # optional (--optimize): the scenario optimized into
                                       # `solution` (default: `scenario`), from the last
                                       # stage's best

Paths are relative to the study file's folder.  Shipped studies are found in a checkout
(``<repo>/studies``) and in an installed package (``stsbio/studies``).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional, Union

from ..errors import StsbioError

__all__ = ["StudyError", "StudyCondition", "Study", "load_study", "resolve_study",
           "shipped_studies_dir", "STRATEGIES", "CONDITIONS"]

STRATEGIES = ("AC", "AS", "AP", "TP")
CONDITIONS = ("normal", "low", "unloaded")
_CONDITION_KEYS = {"strategy", "condition", "scenario", "solution", "thesis", "stages",
                   "final"}
_REPORT_KEYS = {"thesis", "differences", "explains"}


class StudyError(StsbioError, ValueError):
    """A malformed study file; names the file and the key."""


@dataclass(frozen=True)
class StudyCondition:
    strategy: str
    condition: str
    scenario: Path
    solution: Path
    thesis: Optional[str] = None   # the thesis's row (``AC_normal``), None: none
    #: scenarios optimized, in order, before this one (``--optimize``): each into
    #: ``results/<its name>``, warm-started as its own ``init`` says; the condition then
    #: starts from the last one's best (the low seat lowered in steps)
    stages: tuple = ()
    #: the scenario optimized into ``solution`` (``--optimize``), None: ``scenario``; a chain
    #: of runs whose last one's scenario is not the condition's (a hand change before it)
    final: Optional[Path] = None

    @property
    def optimized_scenario(self) -> Path:
        return self.final or self.scenario

    @property
    def key(self) -> str:
        return f"{self.strategy}_{self.condition}"


@dataclass
class Study:
    name: str
    title: str
    root: Path
    conditions: list
    show_thesis: bool = True
    differences: str = ""
    source: Optional[Path] = None
    #: a check's name (or part of it) -> the note of ``differences`` that explains it
    explains: dict = field(default_factory=dict)
    strategies: list = field(default_factory=list)

    def __post_init__(self):
        if not self.strategies:
            seen = []
            for c in self.conditions:
                if c.strategy not in seen:
                    seen.append(c.strategy)
            self.strategies = seen

    def condition(self, strategy: str, condition: str) -> Optional[StudyCondition]:
        for c in self.conditions:
            if c.strategy == strategy and c.condition == condition:
                return c
        return None

    def ordered_for_optimization(self) -> list:
        """Normal-seat conditions first (the others warm-start from them), and each after
        every condition whose solution folder one of its runs starts from (AP_normal's
        chain from TP_normal's solution)."""
        pending = sorted(self.conditions, key=lambda c: (c.condition != "normal",
                                                         CONDITIONS.index(c.condition)
                                                         if c.condition in CONDITIONS else 9))
        folders = {c.key: c.solution.resolve() for c in pending}
        needs = {c.key: {k for k, f in folders.items() if k != c.key and any(
            f == i or f in i.parents for i in _starts(c))} for c in pending}
        order, done = [], set()
        while pending:
            ready = next((c for c in pending if needs[c.key] <= done), None)
            if ready is None:
                raise StudyError(f"{self.source}: these conditions start from each other's "
                                 f"solutions: {', '.join(c.key for c in pending)}")
            pending.remove(ready)
            order.append(ready)
            done.add(ready.key)
        return order


def _starts(c: StudyCondition) -> set:
    """The start files (``[controller] init``) of a condition's optimized scenarios."""
    from ..scenario import ScenarioError, load_scenario
    out = set()
    for path in (*c.stages, c.optimized_scenario):
        try:
            sc = load_scenario(path)
        except ScenarioError:
            continue                    # reported when it is optimized
        init = sc.path(sc["controller"]["init"])
        if init is not None:
            out.add(init.resolve())
    return out


def shipped_studies_dir() -> Path:
    """``stsbio/studies`` when installed, ``<repo>/studies`` in a checkout."""
    here = Path(__file__).resolve().parent.parent
    for candidate in (here / "studies", here.parent / "studies"):
        if candidate.is_dir():
            return candidate
    raise StudyError("stsbio's shipped studies folder (studies) is missing from this install")


def resolve_study(name_or_path: Union[str, Path]) -> Path:
    """A study.toml path: an existing file, a folder holding study.toml, or the name of a
    shipped study (``sts3d``, ``planar``)."""
    p = Path(name_or_path)
    if p.is_file():
        return p
    if p.is_dir() and (p / "study.toml").is_file():
        return p / "study.toml"
    if p.parent == Path("."):
        try:
            shipped = shipped_studies_dir() / p.name / "study.toml"
        except StudyError:
            shipped = None
        if shipped is not None and shipped.is_file():
            return shipped
    try:
        known = sorted(d.name for d in shipped_studies_dir().iterdir()
                       if (d / "study.toml").is_file())
    except StudyError:
        known = []
    raise FileNotFoundError(f"{name_or_path}: no such study file or folder, and not a shipped "
                            f"study (shipped: {', '.join(known) or 'none'})")


def load_study(name_or_path: Union[str, Path]) -> Study:
    from ..toml_file import read_toml
    path = resolve_study(name_or_path)
    raw = read_toml(path, StudyError, "study")
    root = path.resolve().parent
    unknown = sorted(set(raw) - {"name", "title", "report", "conditions"})
    if unknown:
        raise StudyError(f"{path}: unknown top-level key(s) {unknown}; known: name, title, "
                         "report, conditions")
    report = raw.get("report", {})
    if not isinstance(report, dict):
        raise StudyError(f"{path}: [report] must be a table")
    if set(report) - _REPORT_KEYS:
        raise StudyError(f"{path}: [report] unknown key(s) {sorted(set(report) - _REPORT_KEYS)}"
                         f"; known: {sorted(_REPORT_KEYS)}")
    explains = _explains(report, path)
    items = raw.get("conditions")
    if not isinstance(items, list) or not items:
        raise StudyError(f"{path}: at least one [[conditions]] table is required")
    conditions, seen = [], set()
    for i, c in enumerate(items, start=1):
        where = f"{path}: [[conditions]] #{i}"
        bad = sorted(set(c) - _CONDITION_KEYS)
        if bad:
            raise StudyError(f"{where}: unknown key(s) {bad}; known: {sorted(_CONDITION_KEYS)}")
        for k in ("strategy", "condition", "scenario", "solution"):
            if not isinstance(c.get(k), str) or not c.get(k):
                raise StudyError(f"{where}: {k} is required (a string)")
        if c["strategy"] not in STRATEGIES:
            raise StudyError(f"{where}: strategy = {c['strategy']!r}: expected one of "
                             f"{list(STRATEGIES)}")
        if c["condition"] not in CONDITIONS:
            raise StudyError(f"{where}: condition = {c['condition']!r}: expected one of "
                             f"{list(CONDITIONS)}")
        stages = c.get("stages", [])
        if not isinstance(stages, list) or not all(isinstance(x, str) and x for x in stages):
            raise StudyError(f"{where}: stages = {stages!r}: expected a list of scenario paths")
        missing = [x for x in stages if not (root / x).is_file()]
        if missing:
            raise StudyError(f"{where}: stages: no such scenario file(s) {missing}")
        final = c.get("final")
        if final is not None and (not isinstance(final, str) or not (root / final).is_file()):
            raise StudyError(f"{where}: final = {final!r}: no such scenario file")
        key = (c["strategy"], c["condition"])
        if key in seen:
            raise StudyError(f"{where}: {key[0]}_{key[1]} is listed twice")
        seen.add(key)
        conditions.append(StudyCondition(
            c["strategy"], c["condition"], root / c["scenario"], root / c["solution"],
            c.get("thesis", f"{c['strategy']}_{c['condition']}") or None,
            tuple(root / x for x in stages), root / final if final else None))
    return Study(str(raw.get("name", root.name)), str(raw.get("title", root.name)), root,
                 conditions, bool(report.get("thesis", True)),
                 str(report.get("differences", "")), path, explains=explains)


def _explains(report: dict, path: Path) -> dict:
    """``[report] explains``, each note number one the ``differences`` text has."""
    from .notes import split_notes
    explains = report.get("explains", {})
    if not isinstance(explains, dict) or not all(
            isinstance(k, str) and k and isinstance(v, int) and not isinstance(v, bool)
            for k, v in explains.items()):
        raise StudyError(f"{path}: [report] explains = {explains!r}: expected a table of "
                         "check name = note number")
    have = {n for n, _ in split_notes(str(report.get("differences", "")))[1]}
    missing = sorted({v for v in explains.values() if v not in have})
    if missing:
        raise StudyError(f"{path}: [report] explains: no note {missing} in differences "
                         f"(its notes: {sorted(have) or 'none'}; numbered '(1) ', '(2) ', ...)")
    return dict(explains)
