"""Errors a user can cause. The CLI prints them as one line and exits 2."""

from __future__ import annotations


class UserInputError(ValueError):
    """Bad input from a user: a scenario field, a CLI argument or a parameter.

    ``field`` is the dotted path of what was wrong (for example
    ``robots.tsr.m1``); the message says what was expected.
    """

    def __init__(self, field: str, expected: str) -> None:
        super().__init__(f"{field}: {expected}")
        self.field = field
        self.expected = expected


class ScenarioError(UserInputError):
    """A scenario file or override that does not fit the schema."""
