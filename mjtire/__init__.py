"""mjtire: B. N. J. Persson's physics-based tire model as a MuJoCo force element."""

from .car import TIRE_FIELDS, TireReading, Tires, Wheel, attach
from .mujoco_element import TireElement, TireElementError
from .params import (
    PRESETS,
    FootprintParams,
    FrictionParams,
    LatticeParams,
    ParameterError,
    TireParams,
    TireSize,
    TreadParams,
    tire_from_size,
)
from .surfaces import Surface
from .tire import Slip, Tire, TireError, TireForce, WheelState

__all__ = ["PRESETS", "TIRE_FIELDS", "FootprintParams", "FrictionParams", "LatticeParams", "ParameterError", "Slip",
           "Surface", "Tire", "TireElement", "TireElementError", "TireError", "TireForce", "TireParams", "TireReading",
           "TireSize", "Tires", "TreadParams", "Wheel", "WheelState", "attach", "tire_from_size"]
__version__ = "0.1.0"
