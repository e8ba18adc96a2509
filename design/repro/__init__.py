"""Topics of the paper reproduction report (see :mod:`design.reproduce`).

Each module exposes ``sections() -> list[design.report_kit.Section]``.
"""
