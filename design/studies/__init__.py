"""The bundled study files (TOML): package data, read through
:func:`centripush.design.input.study_file.bundled_study`."""

__all__: list[str] = []
