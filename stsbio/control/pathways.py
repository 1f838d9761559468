"""Reflex pathways and neural latencies of the thesis's MCFB1 model (Table 1).

Table 1 of the seed thesis ("Neural latencies of monosynaptic, antagonistic and
vestibular pathways") gives, per muscle group, the monosynaptic delay, the
antagonist source groups and their delay, and the vestibular (pelvis-tilt) delay;
plus the delays of the torque-driven lumbar (35 ms) and thoracic (30 ms) joints.

Conventions
-----------
* Delays are stored in milliseconds as printed in the table (exact integers);
  ``*_delay`` properties give seconds.
* The antagonist delay is a property of the *target* group: every antagonist source
  of a target is read at the target's antagonist delay (the H1120 SCONE files do the
  same, e.g. HAM <- RF and HAM <- VAS both at 20 ms while HAM's own loop is 15 ms).
* Pathways are ipsilateral: the source of ``VAS_r``'s antagonist pathway HAM is
  ``HAM_r``.  A source group missing from a model (GMED without AMAG, say) simply
  has no pathway there.
* Muscle names are ``<GROUP>_<side>`` (``VAS_r``) or the H1120/OpenSim names listed
  in :data:`H1120_ALIASES` (``vasti_r``); the parameter names use the model's own
  muscle names, so an H1120 model gets SCONE's names (``P1.vasti_r-hamstrings_r.KL``).
"""
from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import Mapping, Optional

SIDES = ("r", "l")


@dataclass(frozen=True)
class GroupPathways:
    """Table 1 row: the pathways into one target muscle group."""

    group: str
    limb: str                     # "lower" (lower limb/torso) or "upper" (upper limb)
    mono_ms: int                  # monosynaptic delay (ms)
    antagonists: tuple[str, ...]  # antagonist source groups (ipsilateral)
    antagonist_ms: Optional[int]  # delay of all antagonist pathways (ms); None if none
    vestibular_ms: int            # pelvis-tilt (vestibular) delay (ms)

    @property
    def mono_delay(self) -> float:
        return self.mono_ms / 1000.0

    @property
    def antagonist_delay(self) -> float:
        if self.antagonist_ms is None:
            raise ValueError(f"muscle group {self.group} has no antagonist pathways")
        return self.antagonist_ms / 1000.0

    @property
    def vestibular_delay(self) -> float:
        return self.vestibular_ms / 1000.0


def _row(group, limb, mono, antagonists, anta_ms, vest):
    return GroupPathways(group, limb, mono, tuple(antagonists), anta_ms, vest)


# Thesis Table 1, row by row (lower limb/torso, then upper limb).
THESIS_TABLE1: tuple[GroupPathways, ...] = (
    _row("GMED", "lower", 10, ["AMAG"], 10, 40),
    _row("AMAG", "lower", 10, ["GMED"], 10, 40),
    _row("ILIAC", "lower", 10, ["GMAX"], 10, 40),
    _row("PSOAS", "lower", 10, ["GMAX"], 10, 40),
    _row("GMAX", "lower", 10, ["ILIAC", "PSOAS"], 10, 40),
    _row("HAM", "lower", 15, ["RF", "VAS"], 20, 45),
    _row("BFSH", "lower", 20, ["RF", "VAS"], 20, 45),
    _row("RF", "lower", 20, ["HAM", "BFSH"], 20, 45),
    _row("VAS", "lower", 20, ["HAM", "BFSH"], 20, 45),
    _row("GAS", "lower", 35, ["TA"], 35, 55),
    _row("SOL", "lower", 35, ["TA"], 35, 55),
    _row("TA", "lower", 35, ["GAS", "SOL"], 35, 55),
    _row("CORB", "upper", 10, [], None, 40),
    _row("TRIL", "upper", 10, ["BICL", "BICB", "BRACH"], 10, 40),
    _row("TRILH", "upper", 15, ["BICL", "BICB", "BRACH"], 15, 45),
    _row("BICL", "upper", 10, ["TRIL", "TRILH"], 10, 40),
    _row("BICB", "upper", 10, ["TRIL", "TRILH"], 10, 40),
    _row("BRACH", "upper", 15, ["TRIL", "TRILH"], 15, 45),
    _row("DEL1", "upper", 10, ["PECM1", "PECM2", "LATD", "SUPR", "TERM"], 10, 40),
    _row("DEL2", "upper", 10, ["PECM1", "PECM2", "LATD"], 10, 40),
    _row("DEL3", "upper", 10, ["PECM1", "PECM2", "LATD", "SUPR", "TERM"], 10, 40),
    _row("LATD", "upper", 10, ["DEL1", "DEL2", "DEL3", "SUPR"], 10, 40),
    _row("PECM1", "upper", 10, ["DEL1", "DEL2", "DEL3", "SUPR"], 10, 40),
    _row("PECM2", "upper", 10, ["DEL1", "DEL2", "DEL3", "SUPR"], 10, 40),
    _row("TERM", "upper", 10, ["DEL1", "DEL3"], 10, 40),
    _row("SUPR", "upper", 10, ["PECM1", "PECM2", "DEL1", "DEL3", "LATD"], 10, 40),
)

#: the upper-limb (arm) muscle groups of Table 1, in its order
UPPER_LIMB_GROUPS: tuple[str, ...] = tuple(r.group for r in THESIS_TABLE1 if r.limb == "upper")
#: the lower-limb groups of Table 1, in its order
LOWER_LIMB_GROUPS: tuple[str, ...] = tuple(r.group for r in THESIS_TABLE1 if r.limb == "lower")

# Torque-driven torso joints (Table 1 "Lumbar" and "Thoracic" rows), ms.
TORSO_DELAYS_MS: Mapping[str, int] = MappingProxyType({"lumbar": 35, "thoracic": 30})

# H1120 / OpenSim gait-model muscle base names -> thesis group names.
H1120_ALIASES: Mapping[str, str] = MappingProxyType({
    "iliacus": "ILIAC", "psoas": "PSOAS", "glut_max": "GMAX", "hamstrings": "HAM",
    "bifemsh": "BFSH", "rect_fem": "RF", "vasti": "VAS", "gastroc": "GAS",
    "soleus": "SOL", "tib_ant": "TA", "glut_med": "GMED", "add_mag": "AMAG",
})


def split_side(name: str) -> tuple[str, Optional[str]]:
    """``"VAS_r"`` -> ``("VAS", "r")``; a name without ``_r``/``_l`` has side None."""
    for side in SIDES:
        if name.endswith("_" + side) and len(name) > 2:
            return name[:-2], side
    return name, None


def symmetric_name(name: str) -> str:
    """The name shared by left and right in symmetric mode (side suffix removed)."""
    return split_side(name)[0]


class PathwayTable:
    """Lookup of :class:`GroupPathways` by group or by muscle name."""

    def __init__(self, rows=THESIS_TABLE1, aliases: Mapping[str, str] = H1120_ALIASES,
                 torso_delays_ms: Mapping[str, int] = TORSO_DELAYS_MS):
        self._rows = {r.group: r for r in rows}
        if len(self._rows) != len(rows):
            raise ValueError("duplicate muscle group in pathway table")
        for r in rows:
            unknown = [a for a in r.antagonists if a not in self._rows]
            if unknown:
                raise ValueError(f"group {r.group}: unknown antagonist group(s) {unknown}")
        self._aliases = dict(aliases)
        self._torso = dict(torso_delays_ms)

    @property
    def groups(self) -> tuple[str, ...]:
        return tuple(self._rows)

    def __getitem__(self, group: str) -> GroupPathways:
        return self._rows[group]

    def group_of(self, muscle: str) -> str:
        """The Table 1 group of a muscle name (``VAS_r`` or ``vasti_r`` -> ``VAS``)."""
        base, _ = split_side(muscle)
        group = self._aliases.get(base, base)
        if group not in self._rows:
            raise ValueError(
                f"muscle {muscle!r}: no reflex pathways for group {group!r}; known groups: "
                f"{', '.join(self._rows)} (or H1120 names {', '.join(self._aliases)})")
        return group

    def for_muscle(self, muscle: str) -> GroupPathways:
        return self._rows[self.group_of(muscle)]

    def antagonist_sources(self, muscle: str, muscles) -> list[str]:
        """Names (from ``muscles``) of the ipsilateral antagonist sources of ``muscle``."""
        _, side = split_side(muscle)
        wanted = set(self.for_muscle(muscle).antagonists)
        out = []
        for m in muscles:
            if m != muscle and split_side(m)[1] == side and self.group_of(m) in wanted:
                out.append(m)
        # order as in the table, not as in the model
        order = {g: i for i, g in enumerate(self.for_muscle(muscle).antagonists)}
        return sorted(out, key=lambda m: order[self.group_of(m)])

    def motor_delay(self, dof: str) -> float:
        """Delay (s) of a torso motor DOF: names containing ``lumbar`` or ``thora``."""
        if "lumbar" in dof:
            return self._torso["lumbar"] / 1000.0
        if "thora" in dof:
            return self._torso["thoracic"] / 1000.0
        raise ValueError(f"motor dof {dof!r}: no delay known (Table 1 has lumbar and "
                         "thoracic); pass motor_delays={dof: seconds} in the layout")
