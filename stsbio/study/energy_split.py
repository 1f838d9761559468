"""Where a rise's metabolic energy goes: Table 3's energy split by muscle group.

The thesis explains its lower seat's higher cost by the gluteus maximus and the vasti
(Figure 7: both plateau at full activation near seat-off).  Ours splits the same Wang2012
energy (from the initial position to the end of the rise, basal included, SCONE's work
term) into:

* the **extensors** that lift the body: VAS and GMAX;
* the **co-contracting** group: HAM, RF and TA, which chatter through the lean
  (:mod:`stsbio.study.chatter`) at a cost per second that hardly depends on the seat, so
  their energy follows the motion's duration;
* the **arms** (the thesis's upper-limb muscles, Table A3), the **other** muscles and the
  **basal** rate.

Comparing two conditions then says which part of a difference is the rise's work and which
its length: a low-seat rise that is shorter can cost less overall while its extensors cost
more, as the thesis found.

>>> sorted(GROUPS)
['arms', 'co-contracting', 'extensors']
"""
from __future__ import annotations

from dataclasses import dataclass

import pandas as pd

__all__ = ["EnergySplit", "energy_split", "energy_split_frame", "energy_split_html", "GROUPS",
           "ORDER"]

#: muscle groups by name without the side suffix (MCFB1's names, thesis Tables A1-A3)
GROUPS = {
    "extensors": ("VAS", "GMAX"),
    "co-contracting": ("HAM", "RF", "TA"),
    "arms": ("CORB", "TRIL", "TRILH", "BICL", "BICB", "BRACH", "DEL1", "DEL2", "DEL3",
             "LATD", "PECM1", "PECM2", "TERM", "SUPR"),
}
#: the columns of a split, in the report's order
ORDER = ("extensors", "co-contracting", "arms", "other", "basal")


@dataclass(frozen=True)
class EnergySplit:
    duration_s: float
    energy_J: dict           # ORDER -> J; they sum to total_J

    @property
    def total_J(self) -> float:
        return sum(self.energy_J.values())

    def rate_W(self, group: str) -> float:
        return self.energy_J[group] / self.duration_s if self.duration_s > 0 else float("nan")


def _base(name: str) -> str:
    return name[:-2] if name.endswith(("_r", "_l")) else name


def energy_split(rec, start: float, stop: float) -> EnergySplit:
    """The Wang2012 energy of a record (:class:`~stsbio.measures.MeasureInput`) over
    ``start..stop`` (s), split by :data:`GROUPS`."""
    from ..measures import Wang2012
    from .analysis import TABLE3_WORK_FORCE
    per, basal = Wang2012(start_time=start, stop_time=stop,
                          work_force=TABLE3_WORK_FORCE).per_muscle(rec)
    out = dict.fromkeys(ORDER, 0.0)
    member = {m: g for g, ms in GROUPS.items() for m in ms}
    for name, e in zip(rec.model.muscle_names, per):
        out[member.get(_base(name), "other")] += float(e)
    out["basal"] = float(basal)
    return EnergySplit(float(min(stop, rec.duration) - start), out)


def energy_split_frame(splits: dict) -> pd.DataFrame:
    """One row per solution (``splits``: key -> :class:`EnergySplit`), J and W."""
    return pd.DataFrame([dict(solution=k, motion_s=sp.duration_s,
                              **{f"{g}_J": sp.energy_J[g] for g in ORDER},
                              total_J=sp.total_J,
                              co_contracting_W=sp.rate_W("co-contracting"))
                         for k, sp in splits.items()])


def energy_split_html(splits: dict) -> list:
    """The report's section: a heading, what the groups are, and the table."""
    if not splits:
        return []
    head = "".join(f"<th>{g} (J)</th>" for g in ORDER)
    rows = "".join(
        f"<tr><td>{k}</td><td>{sp.duration_s:.2f}</td>"
        + "".join(f"<td>{sp.energy_J[g]:.0f}</td>" for g in ORDER)
        + f"<td>{sp.total_J:.0f}</td><td>{sp.rate_W('co-contracting'):.0f}</td></tr>"
        for k, sp in splits.items())
    return ["<h3>Where the rise's energy goes</h3>",
            "<p>Table 3's metabolic energy split by muscle group: the extensors that lift the "
            "body (VAS, GMAX), the co-contracting group that chatters through the lean (HAM, "
            "RF, TA; its cost per second barely depends on the seat, so its energy follows "
            "the motion's duration), the arms, the other muscles and the basal rate "
            "(stsbio.study.energy_split; <a href='energy_split.csv'>energy_split.csv</a>).</p>"
            f"<table><tr><th>solution</th><th>motion (s)</th>{head}<th>total (J)</th>"
            f"<th>co-contracting (W)</th></tr>{rows}</table>"]
