"""The input room of the user's layer: files → validated objects, and nothing solved.

Case files (:mod:`.case`, the planar form in :mod:`.planar_case`, the ``[uncertainty]``
table in :mod:`.uncertainty`), study files (:mod:`.study_file`), force traces
(:mod:`.trace`), the byte-level reader every one of them uses (:mod:`.files`) and the
commented templates of ``centripush new`` (:mod:`.templates`, written by
:mod:`.toml_text`).  Every failure is one ``FILE: KEY: REASON`` line.
"""

__all__: list[str] = []
