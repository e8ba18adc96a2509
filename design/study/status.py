"""The status words of a study run (``RunSummary.status``, ``study --json``).

A leaf module, outside ``design.study``, so that the JSON reference
(``design.input.json_keys``), which the study's table and report read, can name these words
without importing the study package.
"""

from __future__ import annotations

from centripush.models.status import ResultStatus

__all__ = ["StudyStatus"]


class StudyStatus(ResultStatus):
    """Status words of a study run (:attr:`RunSummary.status`, ``study --json``)."""

    OK = "ok", True, "every point was computed and its outputs are valid"
    FAILURES = (
        "failures",
        False,
        "every point has a row, but some failed (counts per status; the rows say why)",
    )
