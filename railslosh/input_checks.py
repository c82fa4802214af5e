"""Schema-wide input rules behind the scenario loader (``scenario.scenario_from_dict``): one
line per bad input, naming the setting, the value and what is allowed.

- :func:`field_at` finds the schema field at an error location, through nested sections and
  lists of tables (``tank.baffles[0].x``);
- :func:`reject_bools`: ``true`` / ``false`` are not numbers (pydantic's lax mode reads them as
  1 and 0 in a float or int field), and numbers or strings are not booleans;
- :func:`message`: the one-line message of a pydantic error, with NaN and infinity named as
  such (every section refuses them: ``allow_inf_nan = False`` in the shared config);
- :func:`read_text`: a UTF-8 text file, or a one-line error for a binary or non-UTF-8 one.
"""

from __future__ import annotations

import math
import re
import types
import typing
from pathlib import Path
from typing import Any

from pydantic import BaseModel
from pydantic.fields import FieldInfo

from .errors import ScenarioError


def _members(ann: Any) -> tuple[Any, ...]:
    """The types a field annotation admits (Optional / Union unpacked, list[X] -> X kept as is)."""
    origin = typing.get_origin(ann)
    if origin is typing.Union or origin is types.UnionType:
        return tuple(a for a in typing.get_args(ann) if a is not type(None))
    return (ann,)


def _section(ann: Any) -> type[BaseModel] | None:
    """The section (model) class behind an annotation: X, X | None or list[X]."""
    for a in _members(ann):
        if typing.get_origin(a) is list:
            a = typing.get_args(a)[0]
        if isinstance(a, type) and issubclass(a, BaseModel):
            return a
    return None


def field_at(root: type[BaseModel], loc: tuple) -> tuple[type[BaseModel] | None, FieldInfo | None]:
    """(the section holding the setting at ``loc``, its field); list indices are skipped;
    (section, None) for an unknown setting, (None, None) where the path leaves the schema."""
    cls: type[BaseModel] | None = root
    f: FieldInfo | None = None
    parts = [p for p in loc if not isinstance(p, int)]
    for i, part in enumerate(parts):
        if cls is None:
            return None, None
        f = cls.model_fields.get(str(part))
        if f is None:
            return (cls, None) if i == len(parts) - 1 else (None, None)
        if i < len(parts) - 1:
            cls = _section(f.annotation)
    return cls, f


def dotted(loc: tuple) -> str:
    """``('tank', 'baffles', 0, 'x')`` -> ``tank.baffles[0].x``."""
    out = ""
    for p in loc:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out or "scenario"


def _numeric(ann: Any) -> bool:
    """True when a field takes numbers and no booleans."""
    kinds = _members(ann)
    return any(k in (int, float) for k in kinds) and bool not in kinds


def reject_bools(root: type[BaseModel], data: Any, loc: tuple = ()) -> None:
    """A ScenarioError for the first boolean given to a numeric setting anywhere in ``data``."""
    if not isinstance(data, dict):
        return
    for key, value in data.items():
        f = root.model_fields.get(str(key))
        if f is None:
            continue  # an unknown setting: pydantic's extra_forbidden names it
        here = (*loc, key)
        if isinstance(value, bool) and _numeric(f.annotation):
            raise ScenarioError(dotted(here), value, "a boolean is not a number; allowed: "
                                + (f.description or "a number"))
        if f.annotation is bool and not isinstance(value, bool):
            raise ScenarioError(dotted(here), value, "expected true or false (a number or a string is not a "
                                "boolean)" + (f"; {f.description}" if f.description else ""))
        sub = _section(f.annotation)
        if sub is None:
            continue
        if isinstance(value, dict):
            reject_bools(sub, value, here)
        elif isinstance(value, list):
            for i, item in enumerate(value):
                reject_bools(sub, item, (*here, i))


def message(root: type[BaseModel], err: dict) -> ScenarioError:
    """The one-line ScenarioError of a pydantic error dict (``ValidationError.errors()[i]``)."""
    loc = tuple(err["loc"])
    key, value = dotted(loc), err.get("input")
    section, f = field_at(root, loc)
    desc = (f.description or "") if f is not None else ""
    if err["type"] == "extra_forbidden":
        allowed = ", ".join(section.model_fields) if section is not None else ""
        return ScenarioError(key, value, f"unknown setting; allowed here: {allowed}")
    if err["type"] == "finite_number" or (isinstance(value, float) and not math.isfinite(value)):
        what = "NaN is not a number" if isinstance(value, float) and math.isnan(value) else \
            "must be finite (infinity is not a value)"
        return ScenarioError(key, value, what + (f"; allowed: {desc}" if desc else ""))
    msg = err["msg"].removeprefix("Value error, ")
    if isinstance(value, dict) and re.match(r"[a-z_]+(\.[a-z_0-9]+)+( =|:)", msg):
        # a section's own check whose message names its setting and value: not the whole section
        return ScenarioError(key, value, msg, line=msg)
    return ScenarioError(key, value, msg + (f" ({desc})" if desc else ""))


def read_text(path: str | Path, key: str, what: str = "TOML") -> str:
    """The text of a UTF-8 file; a ScenarioError naming ``key`` for a missing, unreadable,
    binary or non-UTF-8 file."""
    p = Path(path)
    if p.is_dir():
        raise ScenarioError(key, str(p), f"is a directory, not a {what} file")
    if not p.is_file():
        raise ScenarioError(key, str(p), "no such file")
    try:
        raw = p.read_bytes()
    except OSError as exc:
        raise ScenarioError(key, str(p), f"cannot be read ({exc.strerror or exc})") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ScenarioError(key, str(p), f"is not a UTF-8 text file (byte 0x{raw[exc.start]:02x} at offset "
                            f"{exc.start}); a {what} file is UTF-8 text") from None
    if "\x00" in text:
        raise ScenarioError(key, str(p), f"is a binary file (it holds NUL bytes); a {what} file is UTF-8 text")
    return text
