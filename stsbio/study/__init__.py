"""The sit-to-stand study: replay the shipped solutions of a study and write its report.

A *study* (``studies/<name>/study.toml``) lists its conditions — strategy x condition, the
scenario file and the folder its optimized solution lives in — and what the report compares
with the thesis.  ``stsbio study`` replays every solution (no optimization) and writes the
report (:func:`write_study_report`); ``stsbio study --optimize`` regenerates the solutions
(:func:`optimize_study`).

>>> from stsbio.study import load_study, write_study_report
>>> study = load_study("planar")                       # doctest: +SKIP
>>> write_study_report(study, "study_report")          # doctest: +SKIP
"""
from .definition import Study, StudyCondition, StudyError, load_study, resolve_study, \
    shipped_studies_dir

__all__ = ["Study", "StudyCondition", "StudyError", "load_study", "resolve_study",
           "shipped_studies_dir", "write_study_report", "optimize_study"]


def write_study_report(*args, **kwargs):
    """See :func:`stsbio.study.report.write_study_report`."""
    from .report import write_study_report as _w
    return _w(*args, **kwargs)


def optimize_study(*args, **kwargs):
    """See :func:`stsbio.study.batch.optimize_study`."""
    from .batch import optimize_study as _o
    return _o(*args, **kwargs)
