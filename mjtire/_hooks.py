"""Process-global MuJoCo callbacks shared by every mjtire object, dispatched per MjData.

MuJoCo's callbacks (`mjcb_passive`, `mjcb_act_bias`, `mjcb_sensor`) serve
every model and every MjData of the process.  A `Hook` installs one
dispatcher for a callback while anything is registered on it, looks up
the objects registered for the calling MjData in a weak registry (so
several MjData and several wheels never interfere), chains to the callback
that was set before it, and restores that one when the last object
unregisters (the style of dm_control's `callback_context`).  Compile
models before installing: MuJoCo's compiler fails while a Python callback
is installed.
"""

from __future__ import annotations

import contextlib
import weakref

import mujoco


class Hook:
    """One MuJoCo callback slot (name: "passive", "act_bias" or "sensor")."""

    def __init__(self, name: str, dispatch):
        self.name = name
        self._get = getattr(mujoco, f"get_mjcb_{name}")
        self._set = getattr(mujoco, f"set_mjcb_{name}")
        self.registry: weakref.WeakKeyDictionary[mujoco.MjData, list] = weakref.WeakKeyDictionary()
        self.previous = None
        self._count = 0
        self.dispatch = dispatch(self)

    def register(self, data: mujoco.MjData, obj) -> None:
        if self._count == 0:
            current = self._get()
            self.previous = None if current is self.dispatch else current
            self._set(self.dispatch)
        self._count += 1
        self.registry.setdefault(data, []).append(obj)

    def unregister(self, data: mujoco.MjData, obj) -> None:
        lst = self.registry.get(data, [])
        if obj in lst:
            lst.remove(obj)
        if not lst:
            self.registry.pop(data, None)
        self._count -= 1
        if self._count == 0:
            if self._get() is self.dispatch:
                self._set(self.previous)
            self.previous = None

    def objects(self, data: mujoco.MjData) -> list:
        return list(self.registry.get(data, ()))


class Installable:
    """`installed()` and `is_installed` for objects with install()/uninstall() and `_installed`."""

    _installed = False

    @contextlib.contextmanager
    def installed(self):
        """`with obj.installed(): mj_step(...)`; uninstalls even on error."""
        self.install()
        try:
            yield self
        finally:
            self.uninstall()

    @property
    def is_installed(self) -> bool:
        return self._installed
