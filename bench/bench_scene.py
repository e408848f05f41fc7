"""Benchmark: the road lookup (ray casts), the surface probes and the element's cost per MuJoCo step.

    python bench/bench_scene.py [--out bench/results/scene.json] [--steps 500]

Figures (one process, one core: NUMBA_NUM_THREADS=1 is set before numba loads),
each the best of 5 repeats (the least disturbed by other processes on a
shared machine; the 1-minute load average is recorded), in microseconds per
call or per step:

- `mj_ray_us`, `mj_multiRay_7_us`: one ray, and the element's 7 rays in one
  call, from the quarter car's wheel centre onto the heightfield road.
- per road (`plane`: the quarter car's floor, analytic fast path; `box`,
  `hfield`, `mesh`: the same flat road as a box, a heightfield and a mesh,
  found by rays; `box_surfaces`: the wet-patch scene's two boxes with a
  surface on one, the tire on the dry box; `box_surfaces_boundary`: the tire
  straddling the boundary):
  `road_query_us` (SceneRoad.query), `surface_update_us`
  (SurfaceLookup.update with its rays), `element_glue_us` (one element
  step without the tire's kernel: `_begin`, the compiled step of a call
  that takes no body step, `_finish`: kinematics, road, surfaces, the
  spin-coupling bookkeeping, wrench and output fields),
  `rays_per_step`.
- `tire_advance_us` / `tire_advance_spin_coupling_us`: the tire's advance of
  one 1 ms step without and with the spin coupling (the lead's coupling
  integrates the wheel spin inside the tire), at 27 m/s, s = 0.05, 3.53 kN.
- `mj_step_bare_us`, `mj_step_element_us` per road: a whole quarter-car step
  at 27 m/s with a 1000 N m brake (the brake actuator installed).
- `sedan_mj_step_us`: a whole step of the four-tire sedan rolling at 20 m/s.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

ROOT = Path(__file__).resolve().parent.parent
QC = ROOT / "models" / "quarter_car"

MESH_ROAD = """
<mujoco model="quarter_car mesh road">
  <include file="quarter_car.xml"/>
  <asset>
    <mesh name="road" vertex="-5 -2 -0.2  95 -2 -0.2  95 2 -0.2  -5 2 -0.2  -5 -2 0  95 -2 0  95 2 0  -5 2 0"/>
  </asset>
  <worldbody>
    <geom name="road" type="mesh" mesh="road"/>
  </worldbody>
</mujoco>
"""
BOX_ROAD = """
<mujoco model="quarter_car box road">
  <include file="quarter_car.xml"/>
  <worldbody>
    <geom name="road" type="box" size="50 2 0.1" pos="45 0 -0.1"/>
  </worldbody>
</mujoco>
"""


def _best_us(fn, n: int, repeats: int = 5) -> float:
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn(n)
        out.append((time.perf_counter() - t0) / n)
    return min(out) * 1e6


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "bench" / "results" / "scene.json"))
    ap.add_argument("--steps", type=int, default=500)
    args = ap.parse_args(argv)

    import mujoco
    import numpy as np

    from mjtire import Surface, Tire, TireElement, attach
    from mjtire import tire_call as TC
    from mjtire.brakes import Brake, find_brake
    from mjtire.io import write_json_atomic
    from mjtire.tire import SpinCoupling, WheelState

    try:
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    except (AttributeError, OSError):
        pass
    N = args.steps
    proto = Tire()
    proto.synchronize(0.0, WheelState(27.0, 0.0, 60.0, 3500.0))
    proto.advance(1e-3)  # load the kernels

    def model(kind):
        if kind == "plane":
            return mujoco.MjModel.from_xml_path(str(QC / "scene.xml"))
        if kind == "hfield":
            return mujoco.MjModel.from_xml_path(str(QC / "scene_hfield.xml"))
        if kind.startswith("box_surfaces"):
            return mujoco.MjModel.from_xml_path(str(QC / "scene_wet.xml"))
        xml = {"box": BOX_ROAD, "mesh": MESH_ROAD}[kind]
        return mujoco.MjModel.from_xml_string(xml, {"quarter_car.xml": (QC / "quarter_car.xml").read_bytes()})

    figures: dict = {"timestep_s": 1e-3, "steps": N, "roads": {}}
    R = proto.rolling_radius_m

    def bench_road(kind):
        """One road's figures into figures["roads"][kind]."""
        m = model(kind)
        d = mujoco.MjData(m)
        tire = proto.copy()
        tire.reset()
        surfaces = {"wet_patch": Surface(friction_scale=0.5)} if kind.startswith("box_surfaces") else None
        el = TireElement(m, d, tire, surfaces=surfaces)
        br = Brake(m, d, find_brake(m, el.joint_id))
        x0 = 15.0 if kind == "box_surfaces_boundary" else 5.0

        def reset():
            mujoco.mj_resetData(m, d)
            d.qpos[0] = x0
            d.qpos[1] = -360 * 9.81 / tire.params.radial_stiffness_N_per_m
            d.qvel[0], d.qvel[2] = 27.0, 0.95 * 27.0 / R
            el.reset()
            br.reset()
            mujoco.mj_forward(m, d)

        reset()
        c, a = d.xpos[el.body_id].copy(), d.xaxis[el.joint_id].copy()
        road_us = _best_us(lambda n: [el.road.query(d, c, a) for _ in range(n)], 20 * N)
        kin = el.kinematics(d)
        contact = el.contact
        tire.synchronize(0.0, WheelState(kin.v_x_mps, kin.v_y_mps, kin.omega_radps, kin.normal_load_N))
        el.surfaces.update(d, contact, kin)
        rays_surf = el.surfaces.rays
        surf_us = _best_us(lambda n: [el.surfaces.update(d, contact, kin) for _ in range(n)], 5 * N)
        tire._call[TC.C_FX:TC.C_ROAD_FY + 1] = (-1000.0, 0.0, 3500.0, 0.0, -1000.0, 0.0)  # a force to apply

        def glue(n):  # the element's step without the tire's kernel: a call of no time takes no body step
            for _ in range(n):
                args = el._begin(m, d, 0.0)
                el._step_entry(*args[:9], 0.0, *args[10:])
                el._finish(d, 0.0)

        glue_us = _best_us(glue, 5 * N)
        tire.reset()

        def step_bare(n):
            reset()
            for _ in range(n):
                mujoco.mj_step(m, d)

        bare_us = _best_us(step_bare, N)
        with el.installed(), br.installed():
            def step_el(n):
                reset()
                d.ctrl[br.actuator_id] = 1000.0
                for _ in range(n):
                    mujoco.mj_step(m, d)
            step_us = _best_us(step_el, N)
        figures["roads"][kind] = {
            "mode": el.road.mode, "rays_per_step": el.road.rays_per_query + rays_surf, "road_query_us": road_us,
            "surface_update_us": surf_us if el.surfaces.active else 0.0, "element_glue_us": glue_us,
            "mj_step_bare_us": bare_us, "mj_step_element_us": step_us}
        if kind == "hfield":
            pnt, vec = c, np.array([0.0, 0.0, -1.0])
            gid, nrm = np.zeros(1, np.int32), np.zeros(3)
            figures["mj_ray_us"] = _best_us(lambda n: [mujoco.mj_ray(m, d, pnt, vec, None, 1, el.body_id, gid, nrm)
                                                         for _ in range(n)], 20 * N)
            vecs = np.tile(vec, 7)
            g7, d7, n7 = np.zeros(7, np.int32), np.zeros(7), np.zeros(21)
            figures["mj_multiRay_7_us"] = _best_us(
                lambda n: [mujoco.mj_multiRay(m, d, pnt, vecs, None, 1, el.body_id, g7, d7, n7, 7, 1.0) for _ in range(n)],
                20 * N)

    for kind in ("plane", "box", "hfield", "mesh", "box_surfaces", "box_surfaces_boundary"):
        bench_road(kind)

    t = proto.copy()

    def adv(spin):
        def run(n):
            t.reset()
            t.synchronize(0.0, WheelState(27.0, 0.0, 0.95 * 27.0 / R, 3531.6))
            for _ in range(n):
                t.advance(1e-3, spin)
        return run

    figures["tire_advance_us"] = _best_us(adv(None), N)
    figures["tire_advance_spin_coupling_us"] = _best_us(adv(SpinCoupling(0.4, -1000.0)), N)

    m = mujoco.MjModel.from_xml_path(str(ROOT / "models" / "sedan" / "scene.xml"))
    d = mujoco.MjData(m)
    tires = attach(m, d)

    def sedan(n):
        mujoco.mj_resetDataKeyframe(m, d, 0)
        d.qvel[0] = 20.0
        tires.reset()
        tires.match_spin()
        for _ in range(n):
            mujoco.mj_step(m, d)

    with tires.installed():
        figures["sedan_mj_step_us"] = _best_us(sedan, N // 2, 3)
    figures["machine"] = {"python": sys.version.split()[0], "mujoco": mujoco.__version__, "platform": platform.platform(),
                          "processor": platform.processor() or platform.machine(), "cores_used": 1,
                          "load_average_1min": os.getloadavg()[0]}
    for k, v in figures.items():
        if k == "roads":
            for kind, row in v.items():
                print(f"{kind:22s} " + "  ".join(f"{a}={b:.4g}" if isinstance(b, float) else f"{a}={b}"
                                                 for a, b in row.items()))
        elif k != "machine":
            print(f"{k:32s} {v:.5g}" if isinstance(v, float) else f"{k:32s} {v}")
    write_json_atomic(args.out, figures)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
