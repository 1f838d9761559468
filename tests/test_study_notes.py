"""The study's numbered notes and the checks they explain (stsbio.study.notes)."""
from __future__ import annotations

import pytest

from stsbio.study import StudyError, load_study
from stsbio.study.acceptance import Check, study_checks
from stsbio.study.definition import STRATEGIES
from stsbio.study.notes import explaining, notes_html, split_notes, summary_and_detail
from stsbio.study.report import _checks_html


def test_notes_split_in_sequence_only():
    pre, notes = split_notes("Why: (1) the engine (2 cm; see (3) below). (2) the <objective>"
                             " (1) again (3) the windows")
    assert pre == "Why:"
    assert [n for n, _ in notes] == [1, 2, 3]
    assert notes[0][1] == "the engine (2 cm; see (3) below)."   # (3) before (2): kept
    assert notes[1][1] == "the <objective> (1) again"
    assert split_notes("no numbered notes here") == ("no numbered notes here", [])
    page = notes_html("Why: (1) a < b (2) c")
    assert "<p id='note-1'><b>(1)</b> a &lt; b</p>" in page and "id='note-2'" in page
    assert page.startswith("<p>Why:</p>")


def test_a_note_leads_with_its_summary_and_folds_its_detail():
    assert summary_and_detail("short. In detail: long & more") == ("short.", "long & more")
    assert summary_and_detail("no detail here") == ("no detail here", "")
    page = notes_html("Why: (1) short one. In detail: the <runs> that tried (2) plain")
    assert "<p id='note-1'><b>(1)</b> short one.</p>" in page
    assert ("<details><summary>In detail (4 words)</summary><p>the &lt;runs&gt; that tried"
            "</p></details>") in page
    assert "<p id='note-2'><b>(2)</b> plain</p>" in page and page.count("<details>") == 1


def test_every_long_sts3d_note_leads_with_a_short_summary():
    """A reader of the report gets each note's answer in a paragraph, not a page."""
    _, notes = split_notes(load_study("sts3d").differences)
    for n, body in notes:
        summary, detail = summary_and_detail(body)
        assert len(summary.split()) <= 200, (n, len(summary.split()))
        assert detail or len(body.split()) <= 200, n


def test_explains_must_name_notes_the_text_has(tmp_path):
    def study(report):
        p = tmp_path / "study.toml"
        p.write_text(f"[report]\n{report}\n[[conditions]]\nstrategy = \"AC\"\n"
                     "condition = \"normal\"\nscenario = \"a.toml\"\nsolution = \"r\"\n")
        return p
    p = study('differences = "Why: (1) one (2) two"\nexplains = { "low seat" = 2 }')
    assert load_study(p).explains == {"low seat": 2}
    with pytest.raises(StudyError, match=r"study.toml: \[report\] explains: no note \[3\]"):
        load_study(study('differences = "Why: (1) one (2) two"\nexplains = { "low" = 3 }'))
    with pytest.raises(StudyError, match="expected a table of check name = note number"):
        load_study(study('differences = "(1) one"\nexplains = { "low" = "1" }'))
    p.write_text('report = 1\n[[conditions]]\nstrategy = "AC"\ncondition = "normal"\n'
                 'scenario = "a.toml"\nsolution = "r"\n')
    with pytest.raises(StudyError, match=r"\[report\] must be a table"):
        load_study(p)


def test_failed_checks_point_at_their_note_or_say_none_does():
    checks = [Check("AS: low seat costs more", "low > normal", False, "1607 -> 1396 J"),
              Check("AC: low seat costs more", "low > normal", True, "1669 -> 1979 J"),
              Check("AP: lowest knee load", "AP lowest", False, "AC 6.26, AP 8.07")]
    page = _checks_html(checks, {"low seat costs more": 5})
    rows = page.split("<tr")[2:]
    assert "<a href='#note-5'>note 5</a>" in rows[0] and "note 5" in rows[1]
    assert "no note explains it" in rows[2]
    assert "why" not in _checks_html(checks)      # per-solution tables: no such column


def test_every_sts3d_adaptation_check_has_its_note():
    study = load_study("sts3d")
    names = [c.name for c in study_checks({}, STRATEGIES)]
    assert len(names) == 9
    for name in names:
        note = explaining(name, study.explains)
        assert note is not None, name
        assert f"({note}) " in study.differences


def test_the_log_counts_the_checks_across_and_names_each_failure_with_its_note():
    from stsbio.study.report import _across_summary
    checks = [Check("AS: low seat costs more", "low > normal", False, "1607 -> 1396 J"),
              Check("AC: low seat costs more", "low > normal", True, "1669 -> 1979 J"),
              Check("AP: lowest knee load", "AP lowest", False, "AC 6.26, AP 8.07"),
              Check("TP: low seat costs more", "low > normal", None, "needs both solutions")]
    assert _across_summary(checks, {"low seat costs more": 5}).splitlines() == [
        "across conditions: 1 of 3 checks pass",
        "  FAIL AS: low seat costs more: 1607 -> 1396 J (why: note 5)",
        "  FAIL AP: lowest knee load: AC 6.26, AP 8.07"]
    assert _across_summary(checks[3:], {}).startswith("across conditions: no check judged")
