"""Status words of results: one vocabulary per result family, each word with its message.

Every result object of centripush carries a ``status`` drawn from an enumeration built
on :class:`ResultStatus`: a ``str`` (so JSON and comparisons with plain words keep
working), whether the word means the numbers are valid (``.ok``), and the documented
message that explains it (``.message``).  A family lists its words once::

    class OrbitStatus(ResultStatus):
        OK = "ok", True, "the periodic orbit was found and is admissible"
        DETACHED = "detached", False, "the tip leaves the object in the steady cycle"
"""

from __future__ import annotations

from enum import StrEnum
from typing import Self

__all__ = ["ResultStatus"]


class ResultStatus(StrEnum):
    """Base of the status enumerations: members are ``(word, ok, message)``."""

    ok: bool  # the numbers of a result with this status are valid
    message: str  # what the status means, for users and for ``docs/``

    def __new__(cls, word: str, ok: bool = False, message: str = "") -> ResultStatus:
        member = str.__new__(cls, word)
        member._value_ = word
        member.ok = ok
        member.message = message
        return member

    @classmethod
    def of(cls, value: str) -> Self:
        """The member of ``value``: a member of this family as it is (without the
        enumeration's lookup), a word as its member; ``ValueError`` naming it otherwise."""
        if type(value) is cls:
            return value
        try:
            return cls(value)
        except ValueError:
            raise ValueError(f"unknown status {value!r}") from None

    @classmethod
    def vocabulary(cls) -> list[tuple[str, bool, str]]:
        """Every word of the family with its ``ok`` flag and message, in definition order."""
        return [(m.value, m.ok, m.message) for m in cls]
