"""Slosh (cargo) models; importing this package registers every available model."""

from importlib import import_module

from .base import Loads, RigidBody, SloshModel, TankMotion, TankState, registry, rigid_loads

for _mod in ("rigid", "quasistatic", "mechanical", "cfd"):
    try:
        import_module(f"{__name__}.{_mod}")
    except ModuleNotFoundError as _exc:  # a model still being written is simply absent
        if _exc.name != f"{__name__}.{_mod}":
            raise

__all__ = ["Loads", "RigidBody", "SloshModel", "TankMotion", "TankState", "registry", "rigid_loads"]
