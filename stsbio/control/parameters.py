"""Optimizable parameters: SCONE's ``mean~std<min,max>`` syntax and ``.par`` files.

A :class:`ParameterSet` is an ordered list of named parameters, each with a prior
(``mean``, ``std``, ``min``, ``max``) and a current ``value`` (the best value of a
``.par`` file, or the mean of a fresh template).  It is a ``Mapping[str, float]``
from name to value, so it can be handed to :class:`~stsbio.control.ReflexController`
directly.

SCONE syntax (as SCONE's optimizer library, spot, reads it):

==================  ===========================================================
``0.5``             constant 0.5 (std 0: not optimized)
``~0.5``            mean 0.5, std = max(0.1·|mean|, 0.01)
``0.5~0.02``        mean 0.5, std 0.02
``<0,1>``           mean 0.5 (centre), std = (max − min)/4
``0.2<0,1>``        mean 0.2, std = (max − min)/4
``~0.2<0,1>``       mean 0.2, std 0.02 (auto), bounds [0, 1]
``0.2~0.05<0,1>``   everything explicit; ``[a,b]`` and ``(a,b)`` work like ``<a,b>``
==================  ===========================================================

``.par`` files (what SCONE writes and reads as ``init { file = ... }``): one parameter
a line, ``name <TAB> best <TAB> mean <TAB> std``; SCONE pads the name with spaces to
52 characters and ends lines with a tab (and CRLF on Windows).  The reader accepts any
whitespace between fields, blank lines and ``#`` comments; the writer produces SCONE's
layout with ``\\n`` line ends and round-trip floats (or SCONE's 8 digits).
Bounds are not stored in ``.par`` files.
"""
from __future__ import annotations

import math
import os
import re
from types import MappingProxyType
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Iterable, Iterator, Union

import numpy as np

from ..atomic import atomic_write_text
from ..errors import StsbioError

AUTO_STD_FACTOR = 0.1
AUTO_STD_MINIMUM = 0.01
PAR_NAME_WIDTH = 52

_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_SPEC_RE = re.compile(
    rf"^\s*(?P<mean>{_NUM})?\s*(?:~\s*(?P<std>{_NUM}))?\s*"
    rf"(?:(?P<open>[<\[(])\s*(?P<min>{_NUM})\s*,\s*(?P<max>{_NUM})\s*(?P<close>[>\])]))?\s*$")
_CLOSE: Mapping = MappingProxyType({"<": ">", "[": "]", "(": ")"})


class ParameterError(StsbioError, ValueError):
    """A malformed parameter spec or ``.par`` file; names the file and line."""


@dataclass(frozen=True)
class ParSpec:
    """One parsed prior.  ``std == 0`` means a constant (not optimized)."""

    mean: float
    std: float = 0.0
    min: float = -math.inf
    max: float = math.inf

    @property
    def is_free(self) -> bool:
        return self.std > 0


def parse_spec(text: Union[str, float, int], name: str = "") -> ParSpec:
    """Parse SCONE's ``mean~std<min,max>`` (see the module docstring for the rules)."""
    if isinstance(text, (int, float)):
        return ParSpec(float(text))
    what = f"parameter {name!r}: " if name else ""
    m = _SPEC_RE.match(str(text).strip().strip('"'))
    if not m or not any(m.group(g) for g in ("mean", "std", "min")):
        raise ParameterError(f"{what}cannot parse {text!r}; expected mean~std<min,max> "
                             "(e.g. '~0.2<-10,10>', '0.5~0.01<0,1>')")
    if m.group("open") and _CLOSE[m.group("open")] != m.group("close"):
        raise ParameterError(f"{what}{text!r}: bracket {m.group('open')} closed by "
                             f"{m.group('close')}")
    mean = float(m.group("mean")) if m.group("mean") else None
    std = float(m.group("std")) if m.group("std") else None
    lo = float(m.group("min")) if m.group("min") else -math.inf
    hi = float(m.group("max")) if m.group("max") else math.inf
    if lo >= hi:
        raise ParameterError(f"{what}{text!r}: min >= max")
    if mean is None and std is not None:          # "~v": v is the mean, std automatic
        mean, std = std, max(AUTO_STD_FACTOR * abs(std), AUTO_STD_MINIMUM)
    elif std is not None and std < 0:
        raise ParameterError(f"{what}{text!r}: negative std")
    bounded = math.isfinite(lo) and math.isfinite(hi)
    if mean is None:
        mean = lo + (hi - lo) / 2                 # "<a,b>": centre
    if std is None:
        std = (hi - lo) / 4 if bounded else 0.0   # "v<a,b>" or constant "v"
    if not lo <= mean <= hi:
        raise ParameterError(f"{what}{text!r}: mean {mean} outside [{lo}, {hi}]")
    return ParSpec(mean, std, lo, hi)


def format_spec(spec: ParSpec) -> str:
    """The SCONE string of a prior (inverse of :func:`parse_spec` up to float repr)."""
    s = f"{spec.mean:.8g}"
    if spec.std > 0:
        s += f"~{spec.std:.8g}"
    if math.isfinite(spec.min) or math.isfinite(spec.max):
        s += f"<{spec.min:.8g},{spec.max:.8g}>"
    return s


class ParameterSet(Mapping):
    """Ordered named parameters with priors and values; ``Mapping[name, value]``."""

    def __init__(self, names: Iterable[str] = (), mean=(), std=(), min=(), max=(),
                 value=None):
        self.names = list(names)
        n = len(self.names)
        self.mean = np.asarray(mean, dtype=float).reshape(n)
        self.std = np.asarray(std, dtype=float).reshape(n)
        self.min = np.asarray(min, dtype=float).reshape(n)
        self.max = np.asarray(max, dtype=float).reshape(n)
        self.value = (self.mean.copy() if value is None
                      else np.asarray(value, dtype=float).reshape(n).copy())
        self._index = {nm: i for i, nm in enumerate(self.names)}
        if len(self._index) != n:
            dup = sorted({x for x in self.names if self.names.count(x) > 1})
            raise ParameterError(f"duplicate parameter name(s): {dup}")

    # ------------------------------------------------------------- construction
    @classmethod
    def from_specs(cls, specs: Mapping[str, Union[str, float, ParSpec]]) -> "ParameterSet":
        """From ``{name: "mean~std<min,max>"}`` (order kept)."""
        parsed = [s if isinstance(s, ParSpec) else parse_spec(s, name)
                  for name, s in specs.items()]
        return cls(list(specs), [p.mean for p in parsed], [p.std for p in parsed],
                   [p.min for p in parsed], [p.max for p in parsed])

    def copy(self) -> "ParameterSet":
        """An independent copy (no array is shared with this set)."""
        return ParameterSet(self.names, self.mean.copy(), self.std.copy(), self.min.copy(),
                            self.max.copy(), self.value)

    # ------------------------------------------------------------------ Mapping
    def __getitem__(self, name: str) -> float:
        return float(self.value[self._index[name]])

    def __iter__(self) -> Iterator[str]:
        return iter(self.names)

    def __len__(self) -> int:
        return len(self.names)

    def __contains__(self, name) -> bool:
        return name in self._index

    def index(self, name: str) -> int:
        return self._index[name]

    def spec(self, name: str) -> ParSpec:
        i = self._index[name]
        return ParSpec(float(self.mean[i]), float(self.std[i]), float(self.min[i]),
                       float(self.max[i]))

    @property
    def free(self) -> np.ndarray:
        """Mask of the optimized parameters (std > 0)."""
        return self.std > 0

    @property
    def n_free(self) -> int:
        return int(np.count_nonzero(self.free))

    def set_values(self, values: Union[Mapping[str, float], np.ndarray]) -> None:
        """Set values from a full vector (in order) or from a name->value mapping."""
        if isinstance(values, Mapping):
            for k, v in values.items():
                self.value[self._index[k]] = v
        else:
            self.value[:] = np.asarray(values, dtype=float).reshape(len(self.names))

    def apply_init(self, init: "ParameterSet", use_std: bool = True,
                   std_factor: float = 1.0, std_offset: float = 0.0,
                   use_best_as_mean: bool = False) -> list[str]:
        """Take value, mean (and std) from ``init`` (e.g. a ``.par`` file) for the names
        both share, clipping into this set's bounds.  Returns the names of ``init`` that
        this set does not have (SCONE ignores them too)."""
        unknown = []
        for j, name in enumerate(init.names):
            i = self._index.get(name)
            if i is None:
                unknown.append(name)
                continue
            lo, hi = self.min[i], self.max[i]
            self.value[i] = np.clip(init.value[j], lo, hi)
            src = init.value[j] if use_best_as_mean else init.mean[j]
            self.mean[i] = np.clip(src, lo, hi)
            if use_std and self.std[i] > 0:
                self.std[i] = std_factor * init.std[j] + std_offset
        return unknown

    def __repr__(self) -> str:
        return f"ParameterSet({len(self)} parameters, {self.n_free} free)"

    # ---------------------------------------------------------------- .par files
    @classmethod
    def read_par(cls, path: Union[str, os.PathLike]) -> "ParameterSet":
        """Read a SCONE ``.par`` file (``name best mean std``); bounds are ±inf."""
        path = os.fspath(path)
        names, best, mean, std = [], [], [], []
        seen: dict[str, int] = {}
        with open(path, "r", encoding="utf-8", newline=None) as f:
            for lineno, raw in enumerate(f, start=1):
                line = raw.split("#", 1)[0].strip()
                if not line:
                    continue
                fields = line.split()
                where = f"{path}:{lineno}"
                if len(fields) != 4:
                    raise ParameterError(
                        f"{where}: expected 4 fields 'name best mean std', got "
                        f"{len(fields)}: {raw.rstrip()!r}")
                name = fields[0]
                try:
                    b, m, s = (float(x) for x in fields[1:])
                except ValueError:
                    raise ParameterError(f"{where}: parameter {name!r}: not a number in "
                                         f"{' '.join(fields[1:])!r}") from None
                if not all(math.isfinite(v) for v in (b, m, s)) or s < 0:
                    raise ParameterError(f"{where}: parameter {name!r}: values must be "
                                         "finite and std >= 0")
                if name in seen:
                    raise ParameterError(f"{where}: parameter {name!r} already defined "
                                         f"on line {seen[name]}")
                seen[name] = lineno
                names.append(name)
                best.append(b)
                mean.append(m)
                std.append(s)
        n = len(names)
        return cls(names, mean, std, np.full(n, -np.inf), np.full(n, np.inf), best)

    def write_par(self, path: Union[str, os.PathLike], free_only: bool = False,
                  digits: Union[int, None] = None) -> None:
        """Write SCONE's ``.par`` layout atomically (temp file, then ``os.replace``).

        ``digits=None`` writes round-trip floats (reading the file back gives the same
        numbers bit for bit); ``digits=8`` writes what SCONE writes (``%.8g``)."""
        path = os.fspath(path)

        def num(x: float) -> str:
            return repr(float(x)) if digits is None else f"{x:.{digits}g}"
        lines = []
        for i, name in enumerate(self.names):
            if free_only and not self.std[i] > 0:
                continue
            lines.append(f"{name:<{PAR_NAME_WIDTH}}\t{num(self.value[i])}\t"
                         f"{num(self.mean[i])}\t{num(self.std[i])}\t\n")
        atomic_write_text(path, "".join(lines))


def merge(*sets: ParameterSet) -> ParameterSet:
    """Concatenate parameter sets (e.g. two controllers); names must be distinct."""
    if not sets:
        return ParameterSet()
    cat = [np.concatenate([getattr(s, a) for s in sets])
           for a in ("mean", "std", "min", "max", "value")]
    return ParameterSet([n for s in sets for n in s.names], *cat[:4], value=cat[4])


#: a muscle's side suffix inside a parameter name (``P1.DEL1_r-PECM1_r.KL``)
_SIDE_IN_NAME = re.compile(r"_[rl](?=[.-])")


def split_sides(par: ParameterSet, names: Iterable[str]) -> ParameterSet:
    """``par`` for a controller with parameters ``names``: each name's value and prior
    from ``par``, or, where ``par`` lacks it, from its side-free name, so that a symmetric
    controller's ``P1.DEL1.C0`` starts both ``P1.DEL1_r.C0`` and ``P1.DEL1_l.C0`` of one
    with per-side arms (:attr:`~stsbio.control.layout.ControllerLayout.per_side_limbs`)
    and the two start from the same motion.  Names neither way in ``par`` are left out, as
    are ``par``'s names that are not in ``names``.  Per-side values of a parameter that
    ``names`` holds shared (a per-side .par for a symmetric controller) raise
    :class:`ParameterError`: taking one side would be a silent wrong start."""
    names = list(names)
    have = set(names)
    lost = [n for n in par.names if n not in have and _SIDE_IN_NAME.sub("", n) in have]
    if lost:
        raise ParameterError(f"{lost[0]!r} (and {len(lost) - 1} more) are per-side values of "
                             f"{_SIDE_IN_NAME.sub('', lost[0])!r}, which this controller "
                             "shares between the sides: give it per_side_limbs")
    idx = []
    for n in names:
        src = n if n in par else _SIDE_IN_NAME.sub("", n)
        if src in par:
            idx.append((n, par.index(src)))
    j = np.array([i for _, i in idx], dtype=int)
    return ParameterSet([n for n, _ in idx], par.mean[j], par.std[j], par.min[j], par.max[j],
                        value=par.value[j])
