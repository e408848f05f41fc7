"""Shared tire builders for the physics tests (each call builds a fresh Tire: no state is shared)."""

import dataclasses as dc
import os

import numpy as np
import pytest

from mjtire import Tire, TireParams
from mjtire.friction import Branches

BRUSH_MU = 0.9


@pytest.fixture(scope="session", autouse=True)
def _own_cache_dir(tmp_path_factory):
    """The tests (and the CLI runs they start) keep mjtire's disk cache (mjtire.slip_target)
    in a directory of their own, never in the user's."""
    old = os.environ.get("MJTIRE_CACHE_DIR")
    os.environ["MJTIRE_CACHE_DIR"] = str(tmp_path_factory.mktemp("mjtire_cache"))
    yield
    if old is None:
        os.environ.pop("MJTIRE_CACHE_DIR", None)
    else:
        os.environ["MJTIRE_CACHE_DIR"] = old


@pytest.fixture(scope="session")
def brush_tire(tmp_path_factory):
    """make() -> the brush model's tire: a carcass 1000 times stiffer than the default,
    a constant friction coefficient BRUSH_MU (both branches flat) and an elastic tread
    (Kelvin-Voigt damping would add tau v_R to every bristle's lever)."""
    x = np.linspace(-8.0, 2.0, 11)
    flat = np.full((1, len(x)), BRUSH_MU)
    path = tmp_path_factory.mktemp("brush") / "flat.csv"
    Branches(np.array([80.0]), x, flat, flat, D_m=0.005).to_csv(path)
    p = TireParams()
    stiff = {f.name: getattr(p.lattice, f.name) * 1e3 for f in dc.fields(p.lattice) if f.name.endswith("_N_per_m")}
    params = p.replace(lattice=dc.replace(p.lattice, **stiff), friction=dc.replace(p.friction, branches_csv=str(path)),
                       tread=dc.replace(p.tread, damping_s=1e-6))
    return lambda: Tire(params)

