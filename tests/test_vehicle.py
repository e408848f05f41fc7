"""Vehicle runs: balances over a braking run, standstill, scenarios and the CLI's errors."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mjtire.friction import compound_path, load_branches
from mjtire.scenario import ScenarioError, load_toml
from mjtire.vehicle import COLUMNS, resolve, run_vehicle

ROOT = Path(__file__).resolve().parent.parent
SCEN = ROOT / "scenarios"
SHIPPED = ["abs_known_slip", "abs_gradient", "abs_wheel_decel", "locked_wheel", "brake_to_stop"]


def scenario(**over):
    """abs_known_slip with `table__key=value` overrides, the heat off: these tests check the quarter
    car's mechanics and balances against the branches at a fixed T0 (80 C)."""
    data = load_toml(SCEN / "abs_known_slip.toml")
    data["thermal"] = {"enabled": False}
    for key, value in over.items():
        table, _, name = key.partition("__")
        data.setdefault(table, {})[name] = value
    return data


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_scenarios_resolve(name):
    data = load_toml(SCEN / f"{name}.toml")
    assert data["kind"] == "vehicle"
    setup = resolve(data, SCEN)
    assert setup.mjcf.is_file()


class Recorder:
    def __init__(self):
        self.rows, self.closed = 0, False

    def log_step(self, t, row, data, element):
        assert set(row) == set(COLUMNS)
        self.rows += 1

    def close(self):
        self.closed = True


@pytest.fixture(scope="module")
def torque_run():
    """A constant-torque braking run from 27 m/s with a short pre-roll; 0.4 s of braking."""
    data = scenario(brake__mode="torque", brake__torque_Nm=1000.0, stop__time_s=0.4, vehicle__pre_roll_s=0.05)
    data["stop"].pop("speed_mps")
    rec, fractions = Recorder(), []
    res = run_vehicle(data, SCEN, recorder=rec, progress=fractions.append)
    return res, rec, fractions


def test_run_outputs(torque_run):
    res, rec, fractions = torque_run
    s = res.summary
    assert s["stop_reason"] == "time" and s["stop_time_s"] == pytest.approx(0.4, abs=1e-9)
    assert rec.closed and rec.rows == len(res.rows) == 400
    assert fractions[-1] == 1.0 and all(0 <= f <= 1 for f in fractions)
    assert res.columns[:10] == ["t_s", "v_c_mps", "v_R_mps", "slip", "brake_torque_Nm", "Fx_N", "Fy_N", "Fz_N",
                                "Mz_Nm", "mu_eff"]
    assert np.all(np.isfinite(res.rows))
    assert s["v0_mps"] == pytest.approx(27.0, abs=0.05)
    assert 0.5 < s["mu_eff"] < 1.3  # plausibility only; test_locked_wheel_decelerates_the_car_at_mu_hot is the reference
    assert np.allclose(res.column("brake_torque_Nm")[5:], 1000.0, rtol=1e-6)


def test_momentum_balance(torque_run):
    """M dv_c/dt = F_rim,x: the impulse of the tire force equals the change of momentum."""
    res, _, _ = torque_run
    M = res.summary["car_mass_kg"]
    dt = res.summary["timestep_s"]
    fx = res.column("Fx_N")  # one row per physics step (output_dt = timestep)
    v = res.column("v_c_mps")
    # Row k holds the force applied over step k and v_c read at the start of step k.
    impulse = float(np.sum(fx[:-1]) * dt)
    dp = M * (v[-1] - v[0])
    assert dp == pytest.approx(impulse, rel=5e-3)


def test_energy_balance(torque_run):
    """Kinetic energy lost = brake work + what the tire absorbed (its rim work), within 1 %."""
    e = torque_run[0].summary["energy"]
    assert e["kinetic_lost_J"] > 1e4
    assert e["kinetic_lost_J"] == pytest.approx(e["brake_work_J"] + e["tire_rim_work_J"], rel=0.01)
    # The tire's absorbed work: its dissipation plus a small change of stored energy.
    assert e["tire_rim_work_J"] >= 0.9 * (e["tire_friction_J"] + e["tire_body_damping_J"]) - 50.0


def test_locked_wheel_decelerates_the_car_at_mu_hot():
    """Locked from 27 m/s, the tread slides at the car's speed on the hot branch:
    M dv/dt = -mu_hot(v) F_z once the lock transient (the belt ringing on the
    rim, 79 ms decay time) has died out.  M is the MuJoCo car plus the tire's
    lattice (MODEL.md section 8: the tire's mass is in the lattice, and it
    decelerates with the car; leaving it out is a 2.2 % error).  mu_hot is read
    from the compound's branches file, not from the kernel's table."""
    data = load_toml(SCEN / "locked_wheel.toml")
    data["vehicle"]["pre_roll_s"] = 0.05
    data["stop"] = {"time_s": 0.8}
    data["thermal"] = {"enabled": False}  # T0 fixed: the branches at the scenario's temperature_C
    res = run_vehicle(data, SCEN)
    lat = res.element.tire.params.lattice
    mass = res.summary["car_mass_kg"] + lat.mass_tread_kg + lat.mass_sidewall_kg
    t, v, fz = res.column("t_s"), res.column("v_c_mps"), res.column("Fz_N")
    assert np.all(np.abs(res.column("v_R_mps")[t > 0.35]) < 0.01 * v[t > 0.35])  # locked
    branches = load_branches(compound_path(data["friction"]["compound"]))
    _, hot = branches.at(data["tire"]["temperature_C"])
    late = t > 0.35
    decel = -np.polyfit(t[late], v[late], 1)[0]
    expected = np.mean(np.interp(np.log10(v[late]), branches.log10_v, hot) * fz[late]) / mass
    assert decel == pytest.approx(expected, rel=0.02)


@pytest.mark.slow
def test_abs_known_slip_short_run():
    data = scenario(stop__speed_mps=24.0, vehicle__pre_roll_s=0.05)
    res = run_vehicle(data, SCEN)
    s = res.summary
    assert s["stop_reason"] == "speed" and s["v1_mps"] <= 24.0
    assert 0.3 < s["mu_eff"] < 1.3  # plausibility only (see the locked-wheel reference)
    assert np.all(res.column("brake_torque_Nm") >= 0)
    T = res.column("brake_command_Nm")
    steps = np.diff(T)
    assert np.all(np.isclose(steps, 0) | np.isclose(np.abs(steps), 200.0))


@pytest.mark.slow
def test_brake_to_standstill_is_finite_and_ends_at_rest():
    data = load_toml(SCEN / "brake_to_stop.toml")
    data["vehicle"]["initial_speed_mps"] = 5.0
    data["vehicle"]["pre_roll_s"] = 0.05
    data["stop"]["time_s"] = 3.0
    res = run_vehicle(data, SCEN)
    s = res.summary
    assert np.all(np.isfinite(res.rows))
    assert s["stop_reason"] == "speed", s
    assert abs(s["v1_mps"]) < 0.01
    assert s["stop_distance_m"] > 0


def test_bad_inputs_raise_scenario_errors(tmp_path):
    with pytest.raises(ScenarioError, match="abs.torque_stp_Nm"):
        resolve(scenario(abs__torque_stp_Nm=100.0), SCEN)
    with pytest.raises(ScenarioError, match="brake.mode"):
        resolve(scenario(brake__mode="anti-lock"), SCEN)
    with pytest.raises(ScenarioError, match="model.mjcf"):
        resolve(scenario(model__mjcf="nowhere/scene.xml"), SCEN)
    with pytest.raises(ScenarioError, match="abs.period_s"):
        run_vehicle(scenario(abs__period_s=0.0305, stop__speed_mps=26.9), SCEN)
    with pytest.raises(ScenarioError, match="model.body.*no body named 'front_wheel'"):
        run_vehicle(scenario(model__body="front_wheel"), SCEN)
    contact = tmp_path / "contact.xml"
    contact.write_text((ROOT / "models/quarter_car/quarter_car.xml").read_text()
                       .replace('<geom name="tire" class="tire"/>',
                                '<geom name="tire" class="tire" contype="1" conaffinity="1"/>'))
    with pytest.raises(ScenarioError, match="geom tire has native contact on"):
        run_vehicle(scenario(model__mjcf=str(contact)), SCEN)


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "mjtire.cli", *args], capture_output=True, text=True, cwd=ROOT)


def test_cli_bad_key_exits_2_with_one_line(tmp_path):
    r = _cli("run", str(SCEN / "abs_known_slip.toml"), "--out", str(tmp_path), "--set", "abs.algoritm=gradient")
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "abs.algoritm" in lines[0] and "Traceback" not in r.stderr
    r = _cli("run", str(SCEN / "abs_known_slip.toml"), "--out", str(tmp_path), "--set", "model.body=hub")
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and "hub" in r.stderr
    r = _cli("run", str(SCEN / "abs_known_slip.toml"), "--out", str(tmp_path), "--set", "model.timestep_s=0.004")
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and "model.timestep_s" in r.stderr


@pytest.mark.slow
def test_cli_writes_outputs(tmp_path):
    r = _cli("run", str(SCEN / "locked_wheel.toml"), "--out", str(tmp_path), "--set", "stop.speed_mps=25.0",
             "--set", "vehicle.pre_roll_s=0.02")
    assert r.returncode == 0, r.stderr
    s = json.loads((tmp_path / "summary.json").read_text())
    for k in ("stop_time_s", "stop_distance_m", "mu_eff", "mean_slip", "wheel_lockups", "sim_time_s", "wall_time_s", "scenario"):
        assert k in s
    assert s["wheel_lockups"] == 1
    header = (tmp_path / "timeseries.csv").read_text().splitlines()[0].split(",")
    assert header[:10] == COLUMNS[:10]


def test_mu_eff_at_lock_is_the_road_friction_not_the_rim_force():
    # A wheel locking at 50 m/s: the rim springs carry the belt's inertia (tens of kN for a few ms),
    # so -Fx/Fz on the rim overshoots far above any friction coefficient; mu_eff is the road's.
    from mjtire.scenario import read_scenario

    path = ROOT / "scenarios" / "locked_wheel.toml"
    data = read_scenario(path, ["vehicle.initial_speed_mps=50", "stop.time_s=0.25", "stop.speed_mps=5"])
    res = run_vehicle(data, path.parent)
    mu, fz = res.column("mu_eff"), res.column("Fz_N")
    assert np.allclose(mu, -res.column("road_Fx_N") / fz)
    assert res.column("slip").max() > 0.9          # it locked
    assert 0.2 < mu.max() < 1.6                      # a friction coefficient
    assert (-res.column("Fx_N") / fz).max() > 2.0    # the rim force's transient, in its own column


@pytest.mark.parametrize("scene", ["scene.xml", "scene_suspension.xml"])
def test_the_quarter_car_starts_in_static_equilibrium_on_its_tire(scene):
    """`settle_vertical` finds the vertical slides' static equilibrium: the tire carries the
    car's whole weight and the net force on each slide is below 1e-6 N (Newton from the
    model's reference pose, where the wheel just touches the road).  Started 5 cm up in the
    air instead, where Newton finds no stiffness, stepping under damping brings the wheel down
    and the same equilibrium is found from there."""
    import mujoco

    from mjtire.mujoco_element import TireElement
    from mjtire.tire import Tire
    from mjtire.vehicle import _net_force, _slide_dofs, settle_vertical, static_on_tires

    m = mujoco.MjModel.from_xml_path(str(ROOT / "models" / "quarter_car" / scene))
    d = mujoco.MjData(m)
    el = TireElement(m, d, Tire())
    zd = _slide_dofs(m, 2)
    weight = float(np.sum(m.body_mass)) * 9.81
    mujoco.mj_forward(m, d)
    settle_vertical(m, d, el)
    exact = d.qpos.copy()
    assert el.normal_load_N(d) == pytest.approx(weight, rel=1e-9)
    assert np.max(np.abs(_net_force(m, d, [el], zd))) < 1e-6
    mujoco.mj_resetData(m, d)
    d.qpos[m.jnt_qposadr[m.dof_jntid[zd[0]]]] += 0.05
    mujoco.mj_forward(m, d)
    assert not static_on_tires(m, d, [el]) and d.qpos[m.jnt_qposadr[m.dof_jntid[zd[0]]]] == 0.05
    settle_vertical(m, d, el)
    assert np.max(np.abs(d.qpos - exact)) < 1e-9
    assert el.normal_load_N(d) == pytest.approx(weight, rel=1e-9)
