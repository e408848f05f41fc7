"""Frozen dataclasses that are quick to build: the records made at every MuJoCo step."""

from __future__ import annotations

import dataclasses


def record(cls):
    """`@dataclass(frozen=True)`, with an __init__ that fills the instance's __dict__ at once.

    The dataclass's own frozen __init__ stores each field through
    object.__setattr__, about 110 ns a field; a quarter car makes eight such
    records per step (`WheelKinematics` has 18 fields), 11 us of its 250.
    This one takes the same arguments and defaults in half the time.  The
    instances are as frozen as before (assigning a field raises
    FrozenInstanceError) and compare, hash, print and `dataclasses.replace`
    alike.  Fields must be plain: no default_factory, init=False or
    __post_init__.
    """
    cls = dataclasses.dataclass(frozen=True)(cls)
    fields = dataclasses.fields(cls)
    if hasattr(cls, "__post_init__") or any(not f.init or f.default_factory is not dataclasses.MISSING
                                             for f in fields):
        raise TypeError(f"{cls.__name__}: a record's fields must be plain")
    params = ", ".join(f.name if f.default is dataclasses.MISSING else f"{f.name}=_defaults[{f.name!r}]"
                       for f in fields)
    values = ", ".join(f"{f.name!r}: {f.name}" for f in fields)
    namespace = {"_defaults": {f.name: f.default for f in fields}}
    exec(f"def __init__(self, {params}):\n    self.__dict__.update({{{values}}})\n", namespace)
    init = namespace["__init__"]
    init.__qualname__ = f"{cls.__qualname__}.__init__"
    init.__doc__ = cls.__init__.__doc__
    cls.__init__ = init
    return cls
