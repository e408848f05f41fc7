"""Shared tire builders for the physics tests (each call builds a fresh Tire: no state is shared)."""

import dataclasses as dc

import numpy as np
import pytest

from mjtire import Tire, TireParams
from mjtire.friction import Branches

BRUSH_MU = 0.9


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

