"""The study's numbered notes on where ours differ from the thesis, and which checks they
explain.

A study file's ``[report] differences`` is free text whose notes are numbered in order,
``(1) ... (2) ...``; ``[report] explains`` maps a check's name (or a part of it) to the
note that says why ours disagree with the thesis there::

    [report]
    differences = "Why ours differ: (1) the engine ... (2) the lower seat ..."
    explains = { "low seat costs more" = 2 }

The report prints each note as its own paragraph, with an anchor (``#note-2``), and beside
each check across conditions the note that explains it, so a failed adaptation check
points at its reason instead of leaving the reader to search the notes.

A long note can lead with its short answer: the words before ``In detail:`` are printed as
the note's paragraph, the rest (the evidence, the runs that tried otherwise) folded under
it, open on a click.

>>> preamble, notes = split_notes("Why: (1) engine (2 cm here). (2) objective")
>>> preamble, [n for n, _ in notes]
('Why:', [1, 2])
>>> explaining("AS: low seat costs more", {"low seat costs more": 2})
2
>>> summary_and_detail("AP uses its arms less. In detail: three searches ...")
('AP uses its arms less.', 'three searches ...')
"""
from __future__ import annotations

import html
import re
from typing import Mapping, Optional

__all__ = ["split_notes", "summary_and_detail", "notes_html", "explaining", "note_link"]

_MARK = re.compile(r"\((\d+)\) ")
DETAIL = "In detail:"


def split_notes(text: str) -> tuple:
    """``(preamble, [(number, text), ...])``: the notes of ``text`` numbered 1, 2, ... in
    order.  Only the next number in sequence starts a note, so a "(3) " quoted inside note
    2 stays part of it."""
    notes, preamble, cut, want = [], None, 0, 1
    for m in _MARK.finditer(text):
        if int(m.group(1)) != want:
            continue
        body = text[cut:m.start()].strip()
        if preamble is None:
            preamble = body
        else:
            notes.append((want - 1, body))
        cut, want = m.end(), want + 1
    if preamble is None:
        return text.strip(), []
    notes.append((want - 1, text[cut:].strip()))
    return preamble, notes


def summary_and_detail(body: str) -> tuple:
    """``(summary, detail)``: a note's words before its first ``In detail:`` and after it
    (``""`` where it has none)."""
    head, marker, rest = body.partition(DETAIL)
    if not marker:
        return body.strip(), ""
    return head.strip(), rest.strip()


def notes_html(text: str) -> str:
    """The notes as paragraphs, each anchored ``note-<n>``, a note's detail folded under
    its summary."""
    preamble, notes = split_notes(text)
    parts = [f"<p>{html.escape(preamble)}</p>"] if preamble else []
    for n, body in notes:
        summary, detail = summary_and_detail(body)
        parts.append(f"<p id='note-{n}'><b>({n})</b> {html.escape(summary)}</p>")
        if detail:
            parts.append(f"<details><summary>In detail ({len(detail.split())} words)"
                         f"</summary><p>{html.escape(detail)}</p></details>")
    return "\n".join(parts)


def explaining(check_name: str, explains: Mapping[str, int]) -> Optional[int]:
    """The note that explains a check (the first key its name contains), None: none."""
    for part, note in explains.items():
        if part in check_name:
            return note
    return None


def note_link(note: int) -> str:
    return f"<a href='#note-{note}'>note {note}</a>"
