"""The report's first section: the verdict before the tables.

A reader opening the report wants to know first whether the study's solutions stand and
which of the thesis's findings they reproduce; the tables and figures below say how.  This
section is made from the same checks the tables show, so it can never disagree with them:

- how many solutions pass every check of their own, and each failed check by name (a
  condition with no solution to replay counts as failing, its state named);
- how many checks across conditions pass, and each failure with the note that explains it.

>>> import re
>>> from stsbio.study.acceptance import Check
>>> own = {"AC_low": [Check("metabolic energy", "500-2000 J", False, "2140 J")],
...        "AC_normal": [Check("metabolic energy", "500-2000 J", True, "1819 J")]}
>>> across = [Check("AC: low seat costs more", "low > normal", None, "AC_low fails")]
>>> print(re.sub("<[^>]+>", "", glance_html(own, across, {})))
At a glance1 of 2 solutions pass every check of their own: AC_low fails metabolic energy (2140 J; 500-2000 J).Across conditions: no check judged.
"""
from __future__ import annotations

import html
from typing import Mapping, Optional, Sequence

from .notes import explaining, note_link

__all__ = ["glance_html", "across_verdict"]

#: what the checks across conditions are (stsbio.study.acceptance, stsbio.study.cross_scores)
ACROSS = ("Across conditions (the thesis's adaptation findings; each solution the best on "
          "its own objective)")


def _failures(checks) -> list:
    return [c for c in checks if c.passed is False]      # informational checks: passed None


def across_verdict(across: Sequence, explains: Mapping[str, int]) -> tuple:
    """``(passed, judged, failures)`` of the checks across conditions: how many pass, how many
    were judged, and each failed check with the note that explains it (None: no note).  The
    report's verdict and the log's last lines both say this."""
    judged = [c for c in across if c.passed is not None]
    failures = [(c, explaining(c.name, explains)) for c in _failures(judged)]
    return sum(bool(c.passed) for c in judged), len(judged), failures


def _own(checks: Mapping[str, Sequence]) -> tuple:
    failing = {k: _failures(v) for k, v in checks.items()}
    passing = sum(1 for v in failing.values() if not v)
    return passing, {k: v for k, v in failing.items() if v}


def glance_html(checks: Mapping[str, Sequence], across: Sequence,
                explains: Mapping[str, int], missing: Optional[Mapping[str, str]] = None) -> str:
    """The verdict as a short list, each failure linked to its solution and to the note
    that explains it.  ``missing``: the conditions with no solution replayed, each with its
    state ("not optimized yet")."""
    missing = missing or {}
    passing, failing = _own(checks)
    why = [f"<a href='#{k}'>{k}</a> fails " + ", ".join(
               f"{html.escape(c.name)} ({html.escape(c.value)}; {html.escape(c.requirement)})"
               for c in cs) for k, cs in failing.items()]
    why += [f"<a href='#{k}'>{k}</a>: {html.escape(state)}" for k, state in missing.items()]
    items = [f"<b>{passing} of {len(checks) + len(missing)}</b> solutions pass every check "
             "of their own" + (": " + "; ".join(why) + "." if why else ".")]
    passed, judged, failures = across_verdict(across, explains)
    if judged:
        fails = [f"<li>{html.escape(c.name)}: {html.escape(c.value)}"
                 + (f" ({note_link(note)})" if note is not None else "") + "</li>"
                 for c, note in failures]
        unjudged = [f"<li>{html.escape(c.name)}: not judged ({html.escape(c.value)})</li>"
                    for c in across if c.passed is None and not c.informational]
        items.append(f"{html.escape(ACROSS)}: <b>{passed} of {judged}</b> checks pass"
                     + (f"; these fail:<ul>{''.join(fails)}</ul>" if fails else ".")
                     + (f"<ul>{''.join(unjudged)}</ul>" if unjudged else ""))
    else:
        items.append("Across conditions: no check judged.")
    return ("<h2 id='glance'>At a glance</h2><ul>"
            + "".join(f"<li>{i}</li>" for i in items) + "</ul>")
