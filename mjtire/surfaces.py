"""Road surfaces per geom: a wet patch, mu-split, a change of road.

A `Surface` gives a road geom its own friction: a compound (a shipped name,
`mjtire.friction.COMPOUNDS`) or a branches CSV, and a friction scale that
multiplies both branches (`FrictionLaw.scaled`).  Unset fields take the
tire's own (`TireParams.friction`), so `Surface(friction_scale=0.5)` is the
tire's own rubber on a road half as grippy.  Surfaces are set by geom name,

    TireElement(model, data, tire, body="wheel", surfaces={"wet_patch": Surface(friction_scale=0.5)})

in a vehicle scenario by `[surfaces.<geom name>]` tables (`mjtire.vehicle`),
or through MJCF geom user data: with `surface_user_index=k`, a geom whose
`user` value at index k is > 0 carries that friction scale (the model needs
`<size nuser_geom="k+1"/>`; 0 means the tire's own).  Geoms without a
surface, and a fixed road plane, are the tire's own.

Each step the element finds which surface lies under the tread
(`SurfaceLookup.update`): it casts rays from the wheel centre to the ends of
each tread row's probe window in the road's tangent plane (2 x ny_tread
rays in one `mj_multiRay`); a row whose two ends lie on the same surface
takes it whole, the rows across a boundary are cast at every probe (one
more `mj_multiRay`).  The tire then
switches friction for the tread columns on the new surface
(`Tire.set_surfaces`, `Tire.set_road_surface`: each column takes the
surface of its nearest probe).  A road made of one plane, or of geoms that
all share a surface, casts nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from .friction import FrictionLaw
from .params import FrictionParams, ParameterError
from .ray_contact import probe_directions, surfaces_from_ends, surfaces_of_rows


@dataclass(frozen=True)
class Surface:
    """A road geom's friction: compound or branches_csv (None: the tire's own),
    D_m (None: the branches' or the tire's), and friction_scale (> 0) times both branches."""

    friction_scale: float = 1.0
    compound: str | None = None
    branches_csv: str | None = None
    D_m: float | None = None

    def validate(self, prefix: str = "") -> None:
        if not (isinstance(self.friction_scale, (int, float)) and not isinstance(self.friction_scale, bool)
                and math.isfinite(self.friction_scale) and self.friction_scale > 0):
            raise ParameterError(prefix + "friction_scale", f"must be a positive number, got {self.friction_scale!r}")
        if self.compound is not None and self.branches_csv is not None:
            raise ParameterError(prefix + "compound", "give compound or branches_csv, not both")

    def law(self, tire_friction: FrictionParams, own: FrictionLaw | None = None, prefix: str = "") -> FrictionLaw:
        """The FrictionLaw on this surface for a tire whose own friction is `tire_friction`."""
        self.validate(prefix)
        if self.compound is None and self.branches_csv is None and self.D_m is None:
            base = own if own is not None else FrictionLaw.from_params(tire_friction)
        else:
            if self.compound is not None:
                comp, csv = self.compound, None
            elif self.branches_csv is not None:
                comp, csv = tire_friction.compound, self.branches_csv
            else:
                comp, csv = tire_friction.compound, tire_friction.branches_csv
            p = FrictionParams(compound=comp, branches_csv=csv, D_m=self.D_m, r0_over_D=tire_friction.r0_over_D,
                               temperature_C=tire_friction.temperature_C)
            try:
                base = FrictionLaw.from_params(p)
            except ParameterError as exc:
                raise ParameterError(prefix + exc.field.split(".")[-1], exc.problem) from None
        return base if self.friction_scale == 1.0 else base.scaled(self.friction_scale)

    @classmethod
    def from_dict(cls, data: dict, prefix: str = "") -> Surface:
        known = {"friction_scale", "compound", "branches_csv", "D_m"}
        if not isinstance(data, dict):
            raise ParameterError(prefix.rstrip("."), "must be a table")
        for k in data:
            if k not in known:
                raise ParameterError(prefix + k, f"unknown key (known: {', '.join(sorted(known))})")
        s = cls(**{k: (float(v) if k in ("friction_scale", "D_m") and isinstance(v, int) and not isinstance(v, bool)
                       else v) for k, v in data.items()})
        s.validate(prefix)
        return s


class SurfaceLookup:
    """Which surface is under each tread row of one element's tire (module docstring).

    surface_of[g] is the surface index of geom g (0: the tire's own); `laws`
    the FrictionLaw per index; `ids` the last (ny_tread, N_SURFACE_PROBES)
    answer; `rays` the rays cast by the last update.
    """

    def __init__(self, model: mujoco.MjModel, tire, surfaces=None, user_index: int | None = None, road=None):
        from .mujoco_element import TireElementError

        self.model, self.tire, self.road = model, tire, road
        self.surface_of = np.zeros(model.ngeom, np.int64)
        own = tire.friction
        laws = [own]
        by_scale: dict[float, int] = {}
        for name, surf in (surfaces or {}).items():
            if isinstance(surf, dict):
                surf = Surface.from_dict(surf, f"surfaces.{name}.")
            if not isinstance(surf, Surface):
                raise TireElementError(f"surfaces.{name}: must be a mjtire.surfaces.Surface, got {type(surf).__name__}")
            g = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)
            if g < 0:
                raise TireElementError(f"surfaces.{name}: model has no geom named {name!r}")
            laws.append(surf.law(tire.params.friction, own, f"surfaces.{name}."))
            self.surface_of[g] = len(laws) - 1
        if user_index is not None:
            if not (isinstance(user_index, int) and 0 <= user_index < model.nuser_geom):
                raise TireElementError(f"surface_user_index: the model has {model.nuser_geom} user values per geom "
                                       f"(<size nuser_geom=.../>), got index {user_index!r}")
            for g in range(model.ngeom):
                scale = float(model.geom_user[g, user_index])
                if scale > 0 and self.surface_of[g] == 0:
                    if scale not in by_scale:
                        laws.append(own.scaled(scale))
                        by_scale[scale] = len(laws) - 1
                    self.surface_of[g] = by_scale[scale]
        self.laws = laws
        self.active = len(laws) > 1
        self.rays = 0
        if not self.active:
            self.api, self.ids = None, None
            return
        self.api = tire
        tire.set_surfaces(laws)
        ny = tire.params.lattice.ny_tread
        self.n_probes = int(self.api.N_SURFACE_PROBES)
        self.ids = np.zeros((ny, self.n_probes), np.int64)
        roads = np.nonzero(road.is_road)[0] if road is not None else np.arange(model.ngeom)
        self.uniform = len(set(self.surface_of[roads].tolist())) <= 1 or (road is not None and road.mode != "rays")
        n = max(2 * ny, ny * self.n_probes)
        self._vec = np.zeros(3 * n)
        self._dist = np.zeros(n)
        self._gid = np.zeros(n, np.int32)
        self._split = np.zeros(ny, np.int64)  # the rows across a boundary

    def update(self, d: mujoco.MjData, contact, kin) -> None:
        """Fill `ids` for the coming step and hand them to the tire."""
        self.rays = 0
        if not self.active or contact is None or not contact.in_contact:
            return
        ids = self.ids
        if self.uniform:
            ids.fill(self.surface_of[contact.geom_id] if contact.geom_id >= 0 else 0)
            self.api.set_road_surface(ids)
            return
        c, q, h, l = kin.centre_m, contact.point_m, kin.heading, kin.left
        xs = self.api.surface_probe_x_m(kin.normal_load_N)
        ys = self.tire.footprint.row_y_m
        cutoff = probe_directions(c, q, h, l, xs, ys, self._split[:0], True, self._vec)
        self._cast(d, c, 2 * len(ys), cutoff)
        n_split = surfaces_from_ends(self._gid, self.surface_of, ids, self._split)
        if n_split:  # rows across a boundary: every probe of all of them in one cast
            split = self._split[:n_split]
            cutoff = probe_directions(c, q, h, l, xs, ys, split, False, self._vec)
            self._cast(d, c, n_split * len(xs), cutoff)
            surfaces_of_rows(self._gid, self.surface_of, ids, split)
        self.api.set_road_surface(ids)

    def _cast(self, d, c, n: int, cutoff: float) -> None:
        """Cast n rays from the wheel centre c along self._vec into self._gid (`probe_directions`)."""
        road = self.road
        mujoco.mj_multiRay(self.model, d, np.asarray(c), self._vec[:3 * n], road._groupmask, 1, road.body_id,
                           self._gid[:n], self._dist[:n], None, n, cutoff)
        self.rays += n
