"""The report's verdict first (stsbio.study.glance): made from the checks, never apart."""
from __future__ import annotations

from stsbio.study.acceptance import Check
from stsbio.study.glance import glance_html

OWN = {"AC_normal": [Check("stands", "0.88 m", True, "0.90 m"),
                     Check("search converged", "", None, "no", informational=True)],
       "AC_low": [Check("stands", "0.88 m", True, "0.89 m"),
                  Check("metabolic energy", "500-2000 J", False, "2140 J")]}
ACROSS = [Check("AC: low seat costs more", "low > normal", None, "AC_low is not a solution"),
          Check("AS: low seat costs more", "low > normal", True, "1712 -> 1889 J"),
          Check("AP: low seat costs more", "low > normal", False, "1771 -> 1717 J"),
          Check("AP: lowest knee load", "AP lowest", False, "AC 6.26, AP 8.03")]


def test_the_verdict_counts_and_links_every_failure_to_its_solution_and_note():
    page = glance_html(OWN, ACROSS, {"low seat costs more": 5})
    assert page.startswith("<h2 id='glance'>At a glance</h2>")
    assert ("<b>1 of 2</b> solutions pass every check of their own: <a href='#AC_low'>AC_low"
            "</a> fails metabolic energy (2140 J; 500-2000 J).") in page
    assert "<b>1 of 3</b> checks pass; these fail:" in page          # the informational: none
    assert "<li>AP: low seat costs more: 1771 -&gt; 1717 J (<a href='#note-5'>note 5</a>)" in page
    assert "<li>AP: lowest knee load: AC 6.26, AP 8.03</li>" in page   # no note: no link
    assert "<li>AC: low seat costs more: not judged (AC_low is not a solution)</li>" in page
    everything_passes = glance_html({"AC_normal": OWN["AC_normal"]}, ACROSS[1:2], {})
    assert "every check of their own.</li>" in everything_passes
    assert "checks pass.</li>" in everything_passes and "fail" not in everything_passes


def test_a_condition_without_a_solution_counts_and_says_why():
    page = glance_html({}, [], {}, {"AC_low": "not optimized yet"})
    assert ("<b>0 of 1</b> solutions pass every check of their own: <a href='#AC_low'>AC_low"
            "</a>: not optimized yet.") in page
    assert "Across conditions: no check judged." in page
