"""The subpackage ``centripush.models``: the folder is mapped into the one package ``centripush``
by the build backend (``[tool.setuptools.package-dir]`` in pyproject.toml)."""

if __name__ != "centripush.models":  # imported by its folder name, e.g. from the repository root
    raise ImportError(
        f"{__name__!r} is the folder of centripush.models: import centripush.models "
        "(a second copy would hold a second copy of every class)"
    )

__all__: list[str] = []  # the subpackage exports nothing itself: import its modules
