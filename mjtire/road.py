"""The road under a wheel, found in the MuJoCo scene (ray casts against its geoms).

`SceneRoad(model, body_id, radius_m)` answers, for one wheel, where the road
is under it: `query(data, centre, axis)` returns a `RoadContact` (contact
point on the road, unit road normal, compression of the tire, the road geom
and its body).  One `SceneRoad` belongs to one wheel of one MjData (it keeps
the last road normal as the direction of the next cast).

What counts as road: every geom that `mj_ray` sees (rgba or material alpha
> 0) outside the wheel's own kinematic tree (the car's chassis and the
other wheels are never road), outside the excluded geom groups
(`exclude_groups`, 0-5).  Plane, box, heightfield, mesh and the other
primitives all work; a moving road body (a drum, a platform) too: its
velocity at the contact point is subtracted by the element.

The contact, for a wheel of unloaded radius R, spin axis a and centre c
(the wheel is a rigid disc for finding the road; the lattice does the rest):

1. The centre ray goes from c along the wheel's down direction
   u = -(n - (n.a) a)/|...|, n the last road normal (world +z at first):
   the direction, in the wheel plane, of the disc's lowest point over the
   road.  Its hit p0 with surface normal n0 gives the road's tangent plane;
   the compression is the disc's depth below that plane,
   depth = R |n0 - (n0.a) a| - (c - p0).n0 (R - height at zero camber),
   and the contact point is the disc's lowest point moved onto the plane.
   If n0 differs from n by more than 1e-3 rad the cast is repeated once
   along the new normal (a slope met for the first time).
2. Fan rays at +-`fan_deg` from u in the wheel plane catch what sticks up
   ahead of or behind the contact (a bump, a curb's edge): where a fan ray's
   radial compression R - dist exceeds the centre ray's, the contact is at
   its hit and the load acts along the ray towards the wheel centre (the
   effective normal of a tire enveloping an edge).  On a plane the centre
   ray always wins, so fan rays change nothing there.  A fan ray that wins
   on a surface tilted 1e-3 rad to 45 deg from n (a slope, not an edge)
   makes the cast repeat once along that surface's normal.
3. No hit within R, a hit from inside a geom, or depth <= 0: airborne
   (`in_contact` False).  A wheel over the edge of a geom falls off it.

Fast path: when the road is a single plane on a static body (the usual
floor), or the fixed plane of `plane_height_m`, the contact is computed
analytically (same result as the rays, plane extents included) without
casting.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from ._records import record
from .plane_contact import plane_hit
from .ray_contact import ANSWER_AIRBORNE, ANSWER_CENTRE, ANSWER_RECAST, all_road, fan_directions, ray_answer

_Z = np.array([0.0, 0.0, 1.0])
_MAX_RECASTS = 8  # non-road geoms (the car's own) passed through along one ray


def cross(a, b) -> np.ndarray:
    """a x b for 3-vectors (np.cross costs ~20 us a call; this ~1 us)."""
    a0, a1, a2 = a.tolist() if isinstance(a, np.ndarray) else a
    b0, b1, b2 = b.tolist() if isinstance(b, np.ndarray) else b
    return np.array((a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0))


@record
class RoadContact:
    """The road under a wheel (world frame, SI).

    in_contact: the tire touches the road; point_m: contact point on the road
    surface; normal: unit road normal (out of the road); depth_m: compression
    of the tire (> 0 in contact); height_m: distance of the wheel centre from
    the road's tangent plane along the normal; geom_id, body_id: the road
    geom and its body (-1 when airborne); rays: rays cast for this answer.
    """

    in_contact: bool
    point_m: np.ndarray
    normal: np.ndarray
    depth_m: float
    height_m: float
    geom_id: int = -1
    body_id: int = -1
    rays: int = 0


def _visible(m: mujoco.MjModel, g: int) -> bool:
    """As mj_ray decides: a geom with zero alpha (its material's, if it has one) is invisible to rays."""
    mat = int(m.geom_matid[g])
    alpha = m.mat_rgba[mat, 3] if mat >= 0 else m.geom_rgba[g, 3]
    return bool(alpha != 0)


def road_geoms(m: mujoco.MjModel, body_id: int, exclude_groups=()) -> np.ndarray:
    """Boolean mask over geoms: the candidates for the road under wheel `body_id`."""
    root = int(m.body_rootid[body_id])
    groups = np.clip(m.geom_group, 0, 5)
    mask = np.array([int(m.body_rootid[m.geom_bodyid[g]]) != root and _visible(m, g) for g in range(m.ngeom)],
                    dtype=bool)
    for grp in exclude_groups:
        mask &= groups != grp
    return mask


class SceneRoad:
    """The road under one wheel of one MjData (see the module docstring).

    model, body_id: the wheel body; radius_m: the tire's unloaded radius;
    exclude_groups: geom groups that are never road; fan_deg: angles (deg)
    of the fan rays on each side of the centre ray; plane_height_m: if
    given, the road is the fixed plane z = plane_height_m (no scene lookup).
    """

    def __init__(self, model: mujoco.MjModel, body_id: int, radius_m: float, exclude_groups=(),
                 fan_deg=(15.0, 30.0, 45.0), plane_height_m: float | None = None):
        self.model, self.body_id, self.radius_m = model, int(body_id), float(radius_m)
        self.exclude_groups = tuple(int(g) for g in exclude_groups)
        for g in self.exclude_groups:
            if not 0 <= g <= 5:
                raise ValueError(f"geom groups are 0..5, got {g}")
        self.is_road = road_geoms(model, body_id, self.exclude_groups)
        self._groupmask = np.ones(6, np.uint8)
        for g in self.exclude_groups:
            self._groupmask[g] = 0
        self.plane_height_m = None if plane_height_m is None else float(plane_height_m)
        roads = np.nonzero(self.is_road)[0]
        self.plane_geom = -1
        if self.plane_height_m is None and len(roads) == 1 and m_is_static_plane(model, int(roads[0])):
            self.plane_geom = int(roads[0])
        # The plane's half extents along its x and y (0: unbounded): a view of the model's, or none
        # for the fixed plane z = plane_height_m, whose centre and frame are kept here.
        self._plane_size = np.zeros(2)
        self._plane_body = 0
        if self.plane_geom >= 0:
            self._plane_size = model.geom_size[self.plane_geom]
            self._plane_body = int(model.geom_bodyid[self.plane_geom])
        self._fixed_xpos = np.array([[0.0, 0.0, self.plane_height_m or 0.0]])
        self._fixed_xmat = np.eye(3).reshape(1, 9)
        self.mode = "fixed_plane" if self.plane_height_m is not None else ("plane" if self.plane_geom >= 0 else "rays")
        fan = np.radians(np.asarray(fan_deg, dtype=float))
        self._fan = np.concatenate([[0.0], fan, -fan])
        self._cos_fan, self._sin_fan = np.cos(self._fan), np.sin(self._fan)
        n = len(self._fan)
        self._dirs = np.zeros(3 * n)
        self._dist = np.zeros(n)
        self._gid = np.zeros(n, np.int32)
        self._nrm = np.zeros(3 * n)
        self._one_gid = np.zeros(1, np.int32)
        self._one_nrm = np.zeros(3)
        self._plane_out = np.zeros(5)  # plane_contact's answer
        self._ray_out = np.zeros(9)  # ray_answer's
        self.reset()

    def reset(self) -> None:
        self._up = _Z.copy()

    @property
    def rays_per_query(self) -> int:
        return 0 if self.mode != "rays" else len(self._fan)

    # -- the answer --------------------------------------------------------
    def query(self, d: mujoco.MjData, centre: np.ndarray, axis: np.ndarray) -> RoadContact:
        """The contact of the wheel disc (centre, unit spin axis, world frame) with the road."""
        if self.mode == "rays":
            return self._rays(d, centre, axis)
        out = self._plane_out
        xpos, xmat, g, size = self.plane_of(d)
        if not plane_hit(centre, axis, xpos, xmat, g, size, self.radius_m, out):
            return self._airborne()
        self._up = xmat[g, 2::3].copy()
        return self.contact_on_plane(out)

    def contact_on_plane(self, hit: np.ndarray) -> RoadContact:
        """The contact on the plane from `plane_contact.plane_hit`'s answer `hit`, its
        normal the road's last (`up`)."""
        return RoadContact(True, hit[:3].copy(), self._up.copy(), float(hit[3]), float(hit[4]), self.plane_geom,
                           self._plane_body, 0)

    def plane_of(self, d: mujoco.MjData) -> tuple[np.ndarray, np.ndarray, int, np.ndarray]:
        """The plane modes' road as `plane_contact.plane_hit` takes it: (centres, frames, row, half sizes)."""
        if self.mode == "fixed_plane":
            return self._fixed_xpos, self._fixed_xmat, 0, self._plane_size
        return d.geom_xpos, d.geom_xmat, self.plane_geom, self._plane_size

    def _airborne(self, rays: int = 0) -> RoadContact:
        return RoadContact(False, np.full(3, np.nan), self._up.copy(), 0.0, math.inf, -1, -1, rays)

    def _cast(self, d, c, a, up) -> int:
        """Cast the centre and fan rays in the wheel plane (`ray_contact.fan_directions`) into
        self._dirs and its hits; returns the number of rays cast."""
        n = len(self._fan)
        dirs = self._dirs.reshape(n, 3)
        if not fan_directions(up, a, self._cos_fan, self._sin_fan, dirs):
            raise ValueError("the spin axis is along the road normal")
        m = self.model
        cutoff = 1.5 * self.radius_m
        mujoco.mj_multiRay(m, d, c, self._dirs, self._groupmask, 1, self.body_id, self._gid, self._dist, self._nrm,
                           n, cutoff)
        rays = n
        if all_road(self._gid, self.is_road):
            return rays
        for k in range(n):  # pass through the car's own geoms (same kinematic tree)
            g = int(self._gid[k])
            tries = 0
            while g >= 0 and not self.is_road[g]:
                if tries == _MAX_RECASTS:
                    g = -1
                    break
                start = float(self._dist[k]) + 1e-6
                dist = mujoco.mj_ray(m, d, c + start * dirs[k], dirs[k], self._groupmask, 1, self.body_id,
                                     self._one_gid, self._one_nrm)
                rays += 1
                tries += 1
                g = int(self._one_gid[0]) if dist >= 0 else -1
                if g >= 0:
                    self._dist[k] = start + dist
                    self._nrm[3 * k:3 * k + 3] = self._one_nrm
            self._gid[k] = g
        return rays

    def _rays(self, d, c, a) -> RoadContact:
        n = len(self._fan)
        dirs, nrm, out = self._dirs.reshape(n, 3), self._nrm.reshape(n, 3), self._ray_out
        up = self._up
        total = 0
        for attempt in range(2):
            total += self._cast(d, c, a, up)
            answer = ray_answer(c, a, self.radius_m, up, dirs, self._gid, self._dist, nrm, attempt == 0, out)
            if answer == ANSWER_RECAST:
                up = out[3:6].copy()
                continue
            if answer == ANSWER_AIRBORNE:
                break
            g = int(self._gid[int(out[8])])
            contact = RoadContact(True, out[:3].copy(), out[3:6].copy(), float(out[6]), float(out[7]), g,
                                  int(self.model.geom_bodyid[g]), total)
            if answer == ANSWER_CENTRE:
                self._up = out[3:6].copy()
            return contact
        return self._airborne(total)


def m_is_static_plane(m: mujoco.MjModel, g: int) -> bool:
    """A plane geom on a body welded to the world."""
    return int(m.geom_type[g]) == mujoco.mjtGeom.mjGEOM_PLANE and int(m.body_weldid[m.geom_bodyid[g]]) == 0


def point_velocity(m: mujoco.MjModel, d: mujoco.MjData, body_id: int, point: np.ndarray, out6: np.ndarray):
    """(linear velocity at a world point, angular velocity) of a body, world frame."""
    if body_id <= 0 or int(m.body_weldid[body_id]) == 0:
        return np.zeros(3), np.zeros(3)
    mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_XBODY, body_id, out6, 0)
    w, v = out6[:3].copy(), out6[3:].copy()
    return v + cross(w, point - d.xpos[body_id]), w
