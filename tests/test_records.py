"""`mjtire._records.record`: a frozen dataclass with a quicker __init__, otherwise the same."""

import dataclasses
import pickle

import pytest

from mjtire._records import record
from mjtire.tire import WheelState


@record
class _R:
    a: float
    b: tuple = (1.0, 2.0)
    c: float | None = None


def test_a_record_is_built_compared_and_frozen_as_a_frozen_dataclass():
    r = _R(1.0, c=3.0)
    assert (r.a, r.b, r.c) == (1.0, (1.0, 2.0), 3.0)
    assert r == _R(1.0, (1.0, 2.0), 3.0) and hash(r) == hash(_R(1.0, (1.0, 2.0), 3.0)) and r != _R(2.0)
    assert repr(r) == "_R(a=1.0, b=(1.0, 2.0), c=3.0)"
    assert dataclasses.replace(r, a=5.0) == _R(5.0, c=3.0) and dataclasses.asdict(r)["c"] == 3.0
    assert pickle.loads(pickle.dumps(WheelState(3.0, 1.0))) == WheelState(3.0, 1.0)  # worker processes send them
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.a = 2.0
    with pytest.raises(TypeError):
        _R()  # a is required
    with pytest.raises(TypeError):
        _R(1.0, d=2.0)


def test_a_record_refuses_fields_it_could_not_build():
    with pytest.raises(TypeError, match="plain"):
        @record
        class _F:
            a: list = dataclasses.field(default_factory=list)
    with pytest.raises(TypeError, match="plain"):
        @record
        class _P:
            a: float

            def __post_init__(self):
                pass


def test_the_wheel_state_keeps_its_signature_and_defaults():
    w = WheelState(3.0, normal_load_N=2000.0)
    assert (w.vx_mps, w.vy_mps, w.omega_radps, w.normal_load_N, w.spin_radps, w.camber_rad) == (3.0, 0, 0, 2000.0, 0, 0)
    assert w == dataclasses.replace(WheelState(3.0), normal_load_N=2000.0)
