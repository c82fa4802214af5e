"""Exceptions with one-line, user-facing messages."""

from __future__ import annotations


class ScenarioError(ValueError):
    """Bad input: names the setting, the value given and what is allowed (CLI exit 2)."""

    def __init__(self, key: str, value: object, allowed: str, line: str | None = None) -> None:
        """``line``: the whole message, where ``allowed`` already names the setting and value."""
        self.key, self.value, self.allowed = key, value, allowed
        super().__init__(line if line is not None else f"{key} = {value!r}: {allowed}")


class NumericalError(RuntimeError):
    """Numerical trouble (NaN, CFL runaway, solver failure): says what, when and what to do."""

    def __init__(self, what: str, t: float, advice: str) -> None:
        self.what, self.t, self.advice = what, t, advice
        super().__init__(f"{what} at t = {t:.6g} s; {advice}")
