"""The main job as a solution strategy: optimise → size the base → verify → recalibrate.

:mod:`.main_job` is the one pure function of a case (:func:`~.main_job.design_case`,
the planar form :func:`~.main_job.design_planar`); :mod:`.robust_job` the same job for
a case with ``[uncertainty]``; :mod:`.outcome` the answer both return
(:class:`~.outcome.DesignOutcome` and its status); :mod:`.report_inputs` everything a
design report shows that is solved or simulated (:class:`~.report_inputs.ReportInputs`).
The reports render an outcome; they do not solve.
"""

__all__: list[str] = []
