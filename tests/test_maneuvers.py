"""Car runs (kind = "car"): the drivers, the scenario contract, and physical facts of short maneuvers."""

import math
from pathlib import Path

import numpy as np
import pytest

from mjtire.cli import main
from mjtire.drivers import (
    BrakePedal,
    CarState,
    FeedforwardFollower,
    Polyline,
    PurePursuit,
    SineDwellSteer,
    SpeedController,
    StepSteer,
    TableSteer,
    ackermann_steer,
)
from mjtire.maneuvers import WHEELS, car_columns, dlc_gates, dlc_path, resolve_car
from mjtire.scenario import apply_overrides, load_toml
from mjtire.vehicle import run_vehicle

ROOT = Path(__file__).resolve().parent.parent
SCEN = ROOT / "scenarios"
CAR_SCENARIOS = sorted(p.stem for p in SCEN.glob("car_*.toml"))
G = 9.80665
FAST = ['tires.fidelity="fast"']


def run(name, *overrides):
    data = apply_overrides(load_toml(SCEN / f"{name}.toml"), FAST + list(overrides))
    res = run_vehicle(data, SCEN)
    return res, {c: res.rows[:, i] for i, c in enumerate(res.columns)}


# -- drivers -------------------------------------------------------------------

def test_sine_with_dwell_holds_the_second_peak_and_ends_at_zero():
    s = SineDwellSteer(10.0, frequency_Hz=0.7, dwell_s=0.5, start_s=1.0)
    a = math.radians(10.0)
    assert s.update(0.9) == 0.0 and s.update(1.0 + 0.25 / 0.7) == pytest.approx(a)
    t_peak = 1.0 + 0.75 / 0.7
    for t in (t_peak, t_peak + 0.25, t_peak + 0.49):
        assert s.update(t) == pytest.approx(-a)
    assert s.end_of_steer_s == pytest.approx(1.0 + 1 / 0.7 + 0.5)
    assert s.update(s.end_of_steer_s - 1e-4) == pytest.approx(0.0, abs=1e-3)
    assert s.update(s.end_of_steer_s + 0.1) == 0.0


def test_step_and_table_profiles():
    st = StepSteer(-3.0, start_s=0.5, rise_s=0.2)
    assert st.update(0.5) == 0.0 and st.update(0.6) == pytest.approx(math.radians(-1.5))
    assert st.update(2.0) == pytest.approx(math.radians(-3.0)) and st.half_steer_s == pytest.approx(0.6)
    tb = TableSteer([0.0, 1.0, 2.0], [0.0, 4.0, 0.0])
    assert tb.update(0.5) == pytest.approx(math.radians(2.0)) and tb.update(5.0) == 0.0


def test_pure_pursuit_on_a_circle_steers_the_kinematic_angle():
    """On the circle, heading along it, pure pursuit's angle is atan(l / R) to within the chord's effect."""
    R, L = 40.0, 2.7
    phi = np.linspace(0, 2 * np.pi, 720, endpoint=False)
    pp = PurePursuit(np.column_stack([R * np.sin(phi), R * (1 - np.cos(phi))]), L, 0.0, lookahead_time_s=0.0,
                     min_lookahead_m=5.0, closed=True)
    d = pp.update(0.0, CarState(0.0, 0.0, 0.0, 15.0))
    assert d == pytest.approx(math.atan(L / R), rel=0.01)
    pm = PurePursuit(np.column_stack([R * np.sin(phi), -R * (1 - np.cos(phi))]), L, lookahead_time_s=0.0,
                     min_lookahead_m=5.0, closed=True)
    assert pm.update(0.0, CarState(0.0, 0.0, 0.0, 15.0)) == pytest.approx(-d, rel=1e-6)


def _circle(R, left=True, n=720):
    phi = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.column_stack([R * np.sin(phi), (1 if left else -1) * R * (1 - np.cos(phi))])


def test_polyline_curvature_and_heading_of_a_circle():
    R = 25.0
    pl = Polyline(_circle(R), closed=True)
    for s in (0.0, 10.0, 0.5 * pl.length_m, pl.length_m - 0.1):
        assert pl.curvature_at(s) == pytest.approx(1.0 / R, rel=1e-3)
    assert Polyline(_circle(R, left=False), closed=True).curvature_at(3.0) == pytest.approx(-1.0 / R, rel=1e-3)
    assert pl.heading_at(0.25 * pl.length_m) == pytest.approx(0.5 * math.pi, abs=0.01)


def test_feedforward_follower_steers_the_steady_state_angle_on_the_path_and_corrects_errors():
    """On the path with the path's heading: delta = (l + K_ug v^2) / R (the steady-state
    cornering equation); a car left of the path, or yawed left of it, steers less (to the right);
    the mirrored path mirrors it all."""
    R, L, v, K = 40.0, 2.7, 15.0, 2.5
    ff = FeedforwardFollower(_circle(R), L, understeer_deg_per_g=K, preview_s=0.0, closed=True)
    d0 = ff.update(0.0, CarState(0.0, 0.0, 0.0, v))
    assert d0 == pytest.approx((L + math.radians(K) / G * v * v) / R, rel=2e-3)
    ff.reset()
    assert ff.update(0.0, CarState(0.0, 0.3, 0.0, v)) == pytest.approx(d0 - 0.053 * 0.3, rel=2e-3)
    ff.reset()
    assert ff.update(0.0, CarState(0.0, 0.0, 0.02, v)) == pytest.approx(d0 - 0.053 * 14.2 * 0.02, rel=2e-3)
    fm = FeedforwardFollower(_circle(R, left=False), L, understeer_deg_per_g=K, preview_s=0.0, closed=True)
    assert fm.update(0.0, CarState(0.0, -0.3, -0.02, v)) == pytest.approx(
        -FeedforwardFollower(_circle(R), L, understeer_deg_per_g=K, preview_s=0.0, closed=True).update(
            0.0, CarState(0.0, 0.3, 0.02, v)), rel=1e-9)


def test_ackermann_geometry():
    """Full Ackermann: both front wheels' axes meet on the rear axle's line (the common turn
    centre); none: both wheels at delta; half: half-way, the inner wheel steering more; mirrored."""
    L, t, d = 2.7, 1.55, math.radians(20.0)
    left, right = ackermann_steer(d, L, t, 1.0)
    assert left > d > right
    assert L / math.tan(left) + t / 2 == pytest.approx(L / math.tan(right) - t / 2, rel=1e-12)
    assert L / math.tan(left) + t / 2 == pytest.approx(L / math.tan(d), rel=1e-12)
    assert ackermann_steer(d, L, t, 0.0) == (d, d)
    hl, hr = ackermann_steer(d, L, t, 0.5)
    assert hl == pytest.approx(0.5 * (d + left)) and hr == pytest.approx(0.5 * (d + right))
    ml, mr = ackermann_steer(-d, L, t, 1.0)
    assert (ml, mr) == (pytest.approx(-right), pytest.approx(-left))


def test_double_lane_change_line_stays_inside_the_sections_and_is_drivable():
    """The line keeps the body (half width plus half length times its heading's sine) inside
    every section with its margin, leaves straight, and needs far less lateral acceleration at
    80 km/h than the sections' centre line joined by cosines (9.5 and 13 m/s^2: beyond grip)."""
    w, margin, v = 1.755, 0.1, 22.22
    p = dlc_path(w, margin_m=margin)
    x, y = p[:, 0], p[:, 1]
    slope = np.gradient(y, x)
    for x0, x1, yl, yr in dlc_gates(w):
        sel = (x >= x0) & (x <= x1)
        ext = 0.5 * w + 2.4 * np.abs(np.sin(np.arctan(slope[sel])))
        assert np.all(y[sel] + ext <= yl - margin + 1e-6) and np.all(y[sel] - ext >= yr + margin - 1e-6)
    ay = np.abs(np.gradient(slope, x)) * v * v
    assert np.max(ay) < 7.0
    assert abs(slope[-1]) < 1e-3 and abs(y[0]) < 1e-5


def test_speed_controller_and_pedal():
    sc = SpeedController(20.0, mass_kg=1500.0, wheel_radius_m=0.3)
    assert sc.update(0.0, CarState(0, 0, 0, 18.0)) > 0 > sc.update(0.01, CarState(0, 0, 0, 22.0))
    bp = BrakePedal(1500.0, 0.3, decel_mps2=5.0, front_share=0.7, start_s=1.0, rise_s=0.0)
    c = bp.update(1.5)
    assert 2 * (c.front_Nm + c.rear_Nm) == pytest.approx(1500 * 5.0 * 0.3) and c.front_Nm / c.rear_Nm == pytest.approx(7 / 3)
    assert bp.update(0.5).front_Nm == 0.0


# -- the scenario contract -----------------------------------------------------

@pytest.mark.parametrize("name", CAR_SCENARIOS)
def test_shipped_car_scenarios_resolve(name):
    data = load_toml(SCEN / f"{name}.toml")
    assert data["kind"] == "car"
    assert resolve_car(data, SCEN).mjcf.is_file()


@pytest.mark.parametrize("override, field", [
    ("steer.foo=1", "steer.foo"),
    ("tires.xx.fidelity=\"fast\"", "tires.xx"),
    ("abs.rx.target_slip=0.1", "abs.rx"),
    ("brake.mode=\"hard\"", "brake.mode"),
    ("tires.fl.temperature_Q=3", "tires.fl.temperature_Q"),
    ("steer.kind=\"path\"", "steer.radius_m"),
])
def test_bad_car_keys_exit_2_naming_them(override, field, tmp_path, capsys):
    rc = main(["run", str(SCEN / "car_step_steer.toml"), "--out", str(tmp_path), "--set", override])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and err.startswith(f"error: {field}") and "\n" not in err and not (tmp_path / "summary.json").exists()


def test_circle_inside_the_turning_radius_cannot_start(tmp_path, capsys):
    rc = main(["run", str(SCEN / "car_steady_circle.toml"), "--out", str(tmp_path), "--set", "steer.radius_m=3.0"])
    err = capsys.readouterr().err
    assert rc == 2 and "steer.radius_m" in err and "turning radius" in err


def test_wheel_override_reaches_that_wheel_only():
    data = apply_overrides(load_toml(SCEN / "car_step_steer.toml"), ['tires.rr.temperature_C=90.0'])
    from mjtire.maneuvers import wheel_tire_params

    fl, rr = (wheel_tire_params(data["tires"], w, SCEN) for w in ("fl", "rr"))
    assert fl.friction.temperature_C == 80.0 and rr.friction.temperature_C == 90.0


# -- physics -------------------------------------------------------------------

@pytest.fixture(scope="module")
def step_pair():
    """Step steer at 15 m/s, +-2 deg, 2 s after the step (fast tires)."""
    over = ["car.initial_speed_mps=15.0", "speed.target_mps=15.0", "stop.time_s=2.5", "steer.rise_s=0.1"]
    return run("car_step_steer", *over, "steer.amplitude_deg=2.0"), run("car_step_steer", *over,
                                                                        "steer.amplitude_deg=-2.0")


def test_steady_cornering_ay_is_v_times_yaw_rate_and_loads_carry_the_weight(step_pair):
    (res, c), _ = step_pair
    assert res.columns == car_columns(heat=True)  # the heat is on by default
    late = c["t_s"] > 2.0
    ay, v, r = c["ay_mps2"][late].mean(), c["vx_mps"][late].mean(), c["yaw_rate_radps"][late].mean()
    assert ay > 1.0 and r > 0  # a left turn: positive yaw rate, lateral acceleration to the left
    assert ay == pytest.approx(v * r, rel=0.02)
    weight = res.summary["car"]["mass_kg"] * G
    loads = sum(c[f"{w}_Fz_N"][late] for w in WHEELS)
    assert loads.mean() == pytest.approx(weight, rel=0.01)
    # The start's static loads are an equilibrium solve (`static_on_tires`): the weight under the
    # sedan model's gravity (9.81 m/s^2) to its tolerance.
    static = sum(res.summary["car"]["static_wheel_loads_N"].values())
    assert static == pytest.approx(res.summary["car"]["mass_kg"] * 9.81, rel=1e-8)
    # Load transfer to the outside (right) wheels, and the front wheels slip outwards (slip angle < 0 on the left turn).
    assert c["fr_Fz_N"][late].mean() > c["fl_Fz_N"][late].mean()
    assert c["fl_slip_angle_deg"][late].mean() < 0 and c["fl_Fy_N"][late].mean() > 0


def test_a_car_whose_equilibrium_is_not_found_at_once_settles_on_the_brakes_then_finds_it(monkeypatch):
    """Where the equilibrium solve fails from the keyframe (as for a car dropped onto its
    tires), the car stands 0.3 s on its brakes and the solve starts again from there: the same
    static loads as the direct solve, to 1e-6 N."""
    import mjtire.vehicle as V

    short = ["stop.time_s=0.05"]
    direct = run("car_abs_100kmh", *short)[0].summary["car"]["static_wheel_loads_N"]
    calls = []
    solve = V.static_on_tires

    def first_fails(*args, **kw):
        calls.append(1)
        return False if len(calls) == 1 else solve(*args, **kw)

    monkeypatch.setattr(V, "static_on_tires", first_fails)
    fallback = run("car_abs_100kmh", *short)[0].summary["car"]["static_wheel_loads_N"]
    assert len(calls) == 2
    for w in WHEELS:
        assert fallback[w] == pytest.approx(direct[w], abs=1e-6)


def test_mirrored_step_steer_mirrors_the_yaw_rate(step_pair):
    (_, a), (_, b) = step_pair
    late = a["t_s"] > 1.0
    assert np.mean(b["yaw_rate_radps"][late]) == pytest.approx(-np.mean(a["yaw_rate_radps"][late]), rel=0.01)
    assert np.max(np.abs(a["yaw_rate_radps"] + b["yaw_rate_radps"])) < 0.01 * np.max(np.abs(a["yaw_rate_radps"]))


@pytest.fixture(scope="module")
def braking_pair():
    over = ["car.initial_speed_mps=12.0"]
    return run("car_abs_100kmh", *over), run("car_locked_100kmh", *over)


@pytest.mark.slow
def test_abs_stop_beats_the_locked_stop_and_not_the_friction_limit():
    """From 100 km/h (the shipped stops, fast tires, the heat on as by default: the locked flat
    spot heats past 200 C and loses grip).  From 12 m/s the two stops come out equal: the ABS
    ramps up from zero torque by 200 N m per 30 ms (about 2 m lost) and the locked tire's
    friction rises as the sliding slows."""
    from mjtire.rig import steady_state
    from mjtire.scenario import tire_params
    from mjtire.tire import Tire

    (abs_, _), (lock, _) = run("car_abs_100kmh"), run("car_locked_100kmh")
    d_abs, d_lock = abs_.summary["stop_distance_m"], lock.summary["stop_distance_m"]
    assert abs_.summary["stop_reason"] == lock.summary["stop_reason"] == "speed"
    assert abs_.summary["thermal"]["fl"]["compound"] == "passenger_wide"
    assert lock.summary["thermal"]["fl"]["final"]["surface_max_C"] > 200.0
    assert d_abs < d_lock
    # No car stops shorter than its tires' best friction allows: mu_max on the rig at the static
    # loads, on the compound the heated tires run on, at their start (the hottest tread stays below
    # 90 C in the ABS stop, and this compound grips less above 80 C).
    assert max(abs_.summary["thermal"][w]["final"]["surface_max_C"] for w in WHEELS) < 90.0
    tire = Tire(tire_params({"tire": {"preset": "passenger", "temperature_C": 80.0, "fidelity": "fast"},
                             "friction": {"compound": "passenger_wide"}}, SCEN))
    loads = abs_.summary["car"]["static_wheel_loads_N"]
    mu_max = max(steady_state(tire, 10.0, s, 0.0, load, fresh=True).mu_x
                 for load in (loads["fl"], loads["rl"]) for s in (0.02, 0.03, 0.04, 0.06, 0.08, 0.1, 0.13))
    v0 = abs_.summary["brake_start_speed_mps"]
    assert d_abs >= v0 ** 2 / (2 * mu_max * G)


def test_straight_braking_on_a_symmetric_road_keeps_its_heading(braking_pair):
    for _, c in braking_pair:
        assert np.max(np.abs(np.degrees(c["yaw_rad"]))) < 0.5
        assert c["v_mps"][-1] < 0.05


# Figures of the quarter-car scenarios from the runner before it ran every vehicle through one loop
# (main at 08642af): the reshaped runner must give the same physics.  The ABS stop's are from the
# tread scheme since 4339661 (the cold weight predicted with the guessed speed: 2.134 s, 39.504 m,
# 0.8127 before it; the locked wheel slides at a constant speed and did not move).
QUARTER_CAR_BEFORE = {"abs_known_slip": (2.120, 39.291, 0.8178), "locked_wheel": (3.461, 63.513, 0.5010)}


@pytest.mark.parametrize("name", sorted(QUARTER_CAR_BEFORE))
def test_quarter_car_results_unchanged_by_the_common_runner(name):
    data = load_toml(SCEN / f"{name}.toml")
    data["thermal"] = {"enabled": False}  # the figures were taken at a fixed T0 (80 C), before the heat
    if name == "abs_known_slip":
        data["abs"]["target_slip"] = 0.05  # the figures were taken with the paper's s*, before "auto"
    s = run_vehicle(data, SCEN).summary
    t, x, mu = QUARTER_CAR_BEFORE[name]
    assert s["stop_time_s"] == pytest.approx(t, rel=0.005)
    assert s["stop_distance_m"] == pytest.approx(x, rel=0.005)
    assert s["mu_eff"] == pytest.approx(mu, rel=0.005)


def test_a_car_with_the_heat_on_logs_each_wheels_tread_temperatures():
    res, col = run("car_abs_100kmh", "thermal.initial_C=20", "stop.time_s=0.4", "car.pre_roll_s=0.1",
                   'abs.target_slip=0.03')
    th = res.summary["thermal"]
    for w in ("fl", "fr", "rl", "rr"):
        surface = col[f"{w}_surface_C"]
        assert surface[0] == pytest.approx(20.0, abs=0.5)
        assert surface[-1] == pytest.approx(th[w]["final"]["surface_C"], abs=0.5)
        assert np.all(col[f"{w}_surface_max_C"] >= surface)
    assert col["fl_surface_max_C"][-1] > 20.0  # braking warms the front tread
