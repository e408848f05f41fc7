"""mjtire._jit.entry_point: the compiled steps are entered with the types numba itself gives.

`argument_type` builds the arrays' numba types from their dtype, dimensions, layout
and writeability instead of calling numba's `typeof` on each; an entry taken for a
type numba would not give would unbox the arrays wrongly (it checks only their item
size), so the types must be numba's own, for every argument the tire, the element
and the heat bind.
"""

from pathlib import Path

import mujoco
import numpy as np

from mjtire import _jit, mujoco_element, thermal
from mjtire import tire as tire_module
from mjtire._jit import argument_type, njit
from mjtire.mujoco_element import TireElement
from mjtire.thermal_setup import ThermalSetup, make_heat
from mjtire.tire import SpinCoupling, Tire, WheelState

ROOT = Path(__file__).resolve().parent.parent


def _same_types_as_numba(dispatcher, args):
    assert tuple(argument_type(dispatcher, a) for a in args) == tuple(dispatcher.typeof_pyval(a) for a in args)


@njit
def _identity(x):
    return x


def test_array_and_tuple_types_are_numbas_own():
    base = np.arange(24.0).reshape(2, 3, 4)
    frozen = base.copy()
    frozen.flags.writeable = False
    values = [base, base[:, 1, :], base.T, base[..., ::2], np.asfortranarray(base), frozen,
              np.zeros(3, np.int64), np.zeros((2, 2), np.int32), np.zeros(0), np.ones(1, bool),
              (base, frozen, 2.0), (base, base), (), ((base,), 1.5, True), 3, 2.5, True]
    _same_types_as_numba(_identity, values)


def test_the_tire_element_and_heat_steps_are_entered_with_numbas_types(monkeypatch):
    taken = []

    def checked(dispatcher, args):
        taken.append(dispatcher)
        _same_types_as_numba(dispatcher, args)
        return _jit.entry_point(dispatcher, args)
    for module in (tire_module, mujoco_element, thermal):
        monkeypatch.setattr(module, "entry_point", checked)

    tire = Tire()
    tire.synchronize(0.0, WheelState(27.0, 0.0, 0.95 * 27.0 / tire.rolling_radius_m, 3500.0))
    tire.advance(1e-3)
    tire._advance_entry = None  # taken again, for the spin-coupled call's arguments
    tire.advance(1e-3, SpinCoupling(0.9, -300.0))
    heat = make_heat(tire, ThermalSetup())
    heat.start(tire)
    for _ in range(11):  # the ring steps every 10 ms
        tire.advance(1e-3)
        heat.after_advance(tire, 1e-3)

    m = mujoco.MjModel.from_xml_path(str(ROOT / "models" / "quarter_car" / "scene.xml"))
    d = mujoco.MjData(m)
    with TireElement(m, d, Tire()).installed():
        mujoco.mj_step(m, d)
    names = [t.py_func.__name__ for t in taken]
    assert names.count("advance_call") >= 2 and {"heat_ring_step", "take_probe_bins", "element_call"} <= set(names), names
