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


def cannot_write(exc: OSError) -> str:
    """The one line for a write that failed (a full disk, a file-size limit, a folder that cannot
    be written): the file, or, where the error names none, Numba's kernel cache or a result."""
    where = exc.filename or "a file (a result, or Numba's kernel cache)"
    return f"cannot write {where}: {exc.strerror or exc}"
