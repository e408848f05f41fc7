"""mjtire: B. N. J. Persson's physics-based tire model as a MuJoCo force element."""

import importlib

from .params import (
    PRESETS,
    FootprintParams,
    FrictionParams,
    LatticeParams,
    ParameterError,
    TireParams,
    TireSize,
    TreadParams,
    fast_tire,
    tire_from_size,
)
from .tire import Slip, Tire, TireError, TireForce, WheelState

# The MuJoCo side loads on first use (PEP 562): a sweep, a fit or a plot never imports mujoco.
_LAZY = {"TIRE_FIELDS": "car", "TireReading": "car", "Tires": "car", "Wheel": "car", "attach": "car",
         "TireElement": "mujoco_element", "TireElementError": "mujoco_element", "Surface": "surfaces"}


def __getattr__(name: str):
    if name in _LAZY:
        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


__all__ = ["PRESETS", "TIRE_FIELDS", "FootprintParams", "FrictionParams", "LatticeParams", "ParameterError", "Slip",
           "Surface", "Tire", "TireElement", "TireElementError", "TireError", "TireForce", "TireParams", "TireReading",
           "TireSize", "Tires", "TreadParams", "Wheel", "WheelState", "attach", "fast_tire", "tire_from_size"]
__version__ = "0.1.0"
