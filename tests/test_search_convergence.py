"""stsbio.study.convergence: how a solution's last CMA-ES run stopped (informational)."""
from __future__ import annotations

import json
import math

import pytest

from stsbio.study import load_study
from stsbio.study.convergence import SearchState, search_state

HISTORY_HEAD = "generation,evaluations,best,best_so_far,median,mean,sigma\n"


def _run_folder(tmp_path, bests, stop_reason, sigmas=None, window=500):
    sigmas = sigmas or [0.3 - 0.001 * i for i in range(len(bests))]
    rows = "".join(f"{i},{32 * (i + 1)},{b},{min(bests[:i + 1])},{b + 5},{b + 6},{s}\n"
                   for i, (b, s) in enumerate(zip(bests, sigmas)))
    (tmp_path / "history.csv").write_text(HISTORY_HEAD + rows)
    best_gen = min(range(len(bests)), key=bests.__getitem__)
    (tmp_path / "status.json").write_text(json.dumps(dict(
        generation=len(bests), best_generation=best_gen, stop_reason=stop_reason,
        sigma=sigmas[-1], best=min(bests))))
    study = load_study("sts3d")
    src = next(c for c in study.conditions if c.key == "TP_normal").solution / "scenario.toml"
    text = src.read_text().replace("min_progress_window = 500",
                                   f"min_progress_window = {window}")
    (tmp_path / "scenario.toml").write_text(text.replace('init = "init.par"',
                                                         f'init = "{src.parent / "init.par"}"'))
    return tmp_path


def test_a_run_stopped_while_improving_is_not_converged(tmp_path):
    bests = [100.0 - i for i in range(40)]          # 1 per generation, steadily
    st = search_state(_run_folder(tmp_path, bests, None))
    assert st.generations == 40 and st.best_generation == 39 and not st.converged
    assert st.progress_window == 30
    # the trend fell 29 over the last 30 generations, from 90 at their start
    assert st.progress == pytest.approx(29 / 90)
    text = st.describe()
    assert text.startswith("last run stopped by hand after 40 generations (best at 39)")
    assert "-32.2 %" in text and "converged: under 0.01 % over 500" in text


def test_a_run_stopped_on_min_progress_says_converged(tmp_path):
    st = search_state(_run_folder(tmp_path, [50.0] * 12, "min_progress", window=10))
    assert st.converged and st.progress == 0.0 and st.progress_window == 12
    assert st.describe().startswith("last run converged after 12 generations (best at 0, "
                                    "none better in the 11 after it)")
    assert "converged: under" not in st.describe()


def test_a_final_run_says_so(tmp_path):
    folder = _run_folder(tmp_path, [6.0, 5.9, 5.8], "max_generations")
    assert not search_state(folder).final_run
    text = (folder / "scenario.toml").read_text()
    (folder / "scenario.toml").write_text(text + "\n[final]\nhold = true\n")
    st = search_state(folder)
    assert st.final_run and st.describe().startswith(
        "final run (effort alone, every other term held), last run stopped at its generation")


def test_generation_limit_and_short_runs(tmp_path):
    st = search_state(_run_folder(tmp_path, [5.0], "max_generations"))
    assert "stopped at its generation limit after 1 generations" in st.describe()
    assert math.isnan(st.progress) and "trend" not in st.describe()


def test_a_folder_without_run_records_has_no_search_state(tmp_path):
    assert search_state(tmp_path) is None
    (tmp_path / "status.json").write_text("{not json")
    (tmp_path / "history.csv").write_text(HISTORY_HEAD)
    assert search_state(tmp_path) is None
    (tmp_path / "status.json").write_text(json.dumps(dict(generation=0, stop_reason=None)))
    assert search_state(tmp_path) is None       # no generation recorded yet


def test_the_shipped_solutions_report_how_their_runs_stopped():
    """Measured on the shipped results: none of the 12 last runs stopped on min_progress
    (each was stopped by hand or at its generation limit), which the report says."""
    study = load_study("sts3d")
    states = {c.key: search_state(c.solution) for c in study.conditions}
    assert all(isinstance(s, SearchState) for s in states.values())
    assert states["TP_normal"].generations == 60
    assert states["TP_normal"].stop_reason == "max_generations"
    assert states["AC_normal"].stop_reason == "max_generations"
    assert not any(s.converged for s in states.values())


def test_a_run_whose_scored_start_stayed_best_says_so():
    # --score-start: status.json's best_generation is -1 when no candidate beat the start
    st = SearchState(generations=40, best_generation=-1, stop_reason="max_generations",
                     sigma_start=0.0102, sigma_end=0.008, progress=0.003, progress_window=30,
                     min_progress=1e-4, min_progress_window=500)
    text = st.describe()
    assert text.startswith("last run stopped at its generation limit after 40 generations "
                           "(its start the best, none better in its 40)")
    assert "-1" not in text.split(";")[0]
