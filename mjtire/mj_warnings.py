"""MuJoCo's warnings as one-line errors, and no MUJOCO_LOG.TXT in the user's directory.

MuJoCo's default warning handler prints and appends to MUJOCO_LOG.TXT in the
working directory.  `collected()` replaces it (a process-wide hook, as MuJoCo's
callbacks are, restored on exit like dm_control's `callback_context`) with one
that keeps the messages; `MujocoWarnings.check(t)` raises on the first one,
naming its cause (bad position, velocity or acceleration) and the time.

    with collected() as warns:
        for ...:
            mujoco.mj_step(model, data)
            warns.check(data.time)      # raises MujocoWarning
"""

from __future__ import annotations

import contextlib
import re

import mujoco

_CAUSES = {"QPOS": "bad position", "QVEL": "bad velocity", "QACC": "bad acceleration"}


class MujocoWarning(RuntimeError):
    """MuJoCo warned during a run (the simulation went unstable)."""


def describe(message: str) -> str:
    """'Nan, Inf or huge value in QVEL at DOF 0. The simulation is unstable. Time = 0.1.' ->
    'bad velocity (Nan, Inf or huge value in QVEL at DOF 0)'."""
    text = re.sub(r"\s*Time = [-+0-9.eE]+\.?\s*$", "", message.strip())
    text = re.sub(r"\s*The simulation is unstable\.?", "", text).rstrip(". ")
    for key, cause in _CAUSES.items():
        if key in text:
            return f"{cause} ({text})"
    return text


class MujocoWarnings:
    def __init__(self):
        self.messages: list[str] = []

    def __call__(self, message: str) -> None:
        self.messages.append(str(message))

    def check(self, t_s: float) -> None:
        if self.messages:
            raise MujocoWarning(f"MuJoCo: {describe(self.messages[0])} at t = {t_s:.4f} s")


@contextlib.contextmanager
def collected():
    """Collect MuJoCo's warnings instead of printing them and writing MUJOCO_LOG.TXT."""
    warns = MujocoWarnings()
    old = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(warns)
    try:
        yield warns
    finally:
        mujoco.set_mju_user_warning(old)
