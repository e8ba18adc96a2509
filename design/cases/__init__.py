"""The bundled case files (TOML) and force traces (CSV): package data, read through
:func:`centripush.design.input.case.bundled_case`."""

__all__: list[str] = []
