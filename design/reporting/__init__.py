"""The reports room of the user's layer: render an outcome it is given.

The design report of a case (:mod:`.case_report`, its sections in
:mod:`.design_sections`, :mod:`.pareto_sections`, :mod:`.robust_sections` and
:mod:`.planar_sections`, the built base in :mod:`.hardware`; what they show is solved
once by ``problems.workflow.report_inputs``), the identification report
(:mod:`.identification`), the study report (:mod:`.study_report`), the paper
reproduction report (:mod:`.reproduce`, its topics in :mod:`.repro`), the figures
(:mod:`.figures`) and the building blocks every report is made of (:mod:`.kit`:
sections, tables and figures rendered to HTML and Markdown).
"""

__all__: list[str] = []
