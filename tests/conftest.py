"""Shared test helpers."""

from __future__ import annotations

import importlib.util
from collections.abc import Callable
from pathlib import Path
from types import ModuleType

import pytest

VALIDATION = Path(__file__).resolve().parents[1] / "validation"


def load_validation(name: str) -> ModuleType:
    """Import ``validation/<name>.py`` (the full-size scripts whose functions the fast tests reuse)."""
    spec = importlib.util.spec_from_file_location(name, VALIDATION / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)  # type: ignore[arg-type]
    spec.loader.exec_module(mod)  # type: ignore[union-attr]
    return mod


@pytest.fixture
def validation() -> Callable[[str], ModuleType]:
    """The loader of validation scripts, as a fixture."""
    return load_validation
