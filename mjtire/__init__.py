"""mjtire: B. N. J. Persson's physics-based tire model as a MuJoCo force element."""

from .params import FootprintParams, FrictionParams, LatticeParams, ParameterError, TireParams, TreadParams
from .tire import Slip, Tire, TireError, TireForce, WheelState

__all__ = ["FootprintParams", "FrictionParams", "LatticeParams", "ParameterError", "Slip", "Tire", "TireError",
           "TireForce", "TireParams", "TreadParams", "WheelState"]
__version__ = "0.1.0"
