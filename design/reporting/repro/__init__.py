"""Topics of the paper reproduction report (see :mod:`design.reporting.reproduce`).

Each module exposes ``sections() -> list[design.reporting.kit.Section]``.
"""

__all__: list[str] = []
