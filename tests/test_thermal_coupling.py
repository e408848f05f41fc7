"""The tread's T0 field: each column's friction law at its ring cell's surface temperature (issue #13)."""

import math
from pathlib import Path

import numpy as np
import pytest

from mjtire.friction import compound_path, load_branches
from mjtire.params import FrictionParams, TireParams
from mjtire.thermal import ThermalError, ThermalRangeError, TireHeat
from mjtire.tire import Tire, WheelState

V, LOAD = 27.0, 3500.0
SCEN = Path(__file__).resolve().parent.parent / "scenarios"


def drive(tire, n, slip=0.05, angle_deg=0.0, heat=None, v=V, dt=1e-3):
    """n steps of dt at braking slip `slip` and slip angle `angle_deg`; the rim forces (N)."""
    fx, fy = np.empty(n), np.empty(n)
    vy = v * math.tan(math.radians(angle_deg))
    for k in range(n):
        tire.synchronize(tire.t, WheelState(v, vy, v * (1.0 - slip) / tire.rolling_radius_m, LOAD))
        f = tire.advance(dt)
        if heat is not None:
            heat.after_advance(tire, dt)
        fx[k], fy[k] = f.fx_N, f.fy_N
    return fx, fy


def tire_at(T_C=80.0):
    return Tire(TireParams(friction=FrictionParams(temperature_C=T_C)))


def test_the_field_at_the_tires_own_temperature_is_bit_identical_to_no_field():
    """The families are rebuilt from the branches: the node at T0 is the tire's own table, and
    the kernel's index road * n_T + bin lands on it for every column."""
    plain, field = tire_at(), tire_at()
    field.enable_temperature_field(np.arange(60.0, 100.5, 1.0))
    assert np.all(field._T_bin == 20)
    for tire in (plain, field):
        drive(tire, 40, slip=0.0)
    a, b = drive(plain, 150, slip=0.08, angle_deg=3.0), drive(field, 150, slip=0.08, angle_deg=3.0)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


def test_an_uncoupled_heat_model_leaves_the_tire_bit_identical():
    plain, heated = tire_at(), tire_at()
    heat = TireHeat.for_tire(heated, air_C=20.0, road_C=20.0)
    a, b = drive(plain, 200, slip=0.1), drive(heated, 200, slip=0.1, heat=heat)
    assert np.array_equal(a[0], b[0]) and heat.temperatures_C()["surface_C"] != 80.0


def test_a_bin_is_the_law_at_that_temperature():
    """Setting every probe to the 100 C node gives the tire whose T0 is 100 C, bit for bit."""
    hot, field = tire_at(100.0), tire_at(80.0)
    field.enable_temperature_field(np.arange(60.0, 100.5, 1.0))
    field.set_temperature_bins(np.full(field._T_bin.shape, 40))
    a, b = drive(hot, 150, slip=0.1), drive(field, 150, slip=0.1)
    assert np.array_equal(a[0], b[0])


def test_negligible_heat_input_stays_within_half_a_percent():
    """Air and road at the start temperature, near free rolling: the tread warms by far less than
    a bin, and the force is today's within 0.5 %."""
    plain, coupled = tire_at(), tire_at()
    heat = TireHeat.for_tire(coupled, air_C=80.0, road_C=80.0)
    heat.couple(coupled)
    a, _ = drive(plain, 300, slip=0.01)
    b, _ = drive(coupled, 300, slip=0.01, heat=heat)
    late = slice(150, None)
    assert abs(heat.temperatures_C()["surface_max_C"] - 80.0) < 0.5
    assert np.mean(b[late]) == pytest.approx(np.mean(a[late]), rel=5e-3)


def test_a_hot_tread_moves_mu_the_way_the_branches_give_at_its_sliding_speed():
    """A locked wheel slides at v: its footprint's friction is mu_hot(v, T0) (slid far beyond r0).
    The branches' temperature shift is a shift in log v: T0 above T_ref acts like a slower slide,
    so where mu_hot rises with v (below its peak) a hotter tread grips less, above it more.  The
    direction at v comes from the branches file itself; the tire's locked mu must follow it as
    its ring heats (from 80 C, with air and road at 80 C)."""
    v = 10.0
    branches = load_branches(compound_path("passenger"))
    plain, coupled = tire_at(), tire_at()
    heat = TireHeat.for_tire(coupled, air_C=80.0, road_C=80.0, step_s=0.005)
    heat.couple(coupled)
    n = 250
    a, _ = drive(plain, n, slip=1.0, v=v)
    b, _ = drive(coupled, n, slip=1.0, v=v, heat=heat)
    T_hot = heat.ring.surface_at(coupled.params.lattice.ny_tread // 2, np.array([0.0]))[0]
    assert T_hot > 85.0  # the footprint's cells heated
    x = math.log10(v)
    mu = lambda T: float(np.interp(x, branches.log10_v, branches.at(T)[1]))  # noqa: E731
    expected = np.sign(mu(T_hot) - mu(80.0))
    late = slice(n - 50, None)
    assert expected != 0 and np.sign(np.mean(-b[late]) - np.mean(-a[late])) == expected


def test_leaving_the_branches_range_is_refused_naming_temperature_row_and_range():
    tire = tire_at()
    heat = TireHeat.for_tire(tire, air_C=80.0, road_C=80.0)
    heat.couple(tire)
    heat.ring.surface_C[2] = 101.5
    with pytest.raises(ThermalRangeError) as exc:
        heat.update_friction(tire)
    text = str(exc.value)
    assert "101.5 C" in text and "row 2" in text and "60..100 C" in text
    with pytest.raises(ValueError, match="outside its branches"):
        tire_at().enable_temperature_field(np.arange(40.0, 100.5, 1.0))


@pytest.mark.parametrize("T_C", [-10.5, 300.5])
def test_the_wide_compound_is_refused_just_outside_its_table(T_C):
    """passenger_wide tabulates -10..300 C: a surface half a degree beyond either end stops the
    tire with the temperature and the range; at the ends themselves it runs."""
    tire = Tire(TireParams(friction=FrictionParams(compound="passenger_wide", temperature_C=20.0)))
    heat = TireHeat.for_tire(tire, initial_C=20.0, air_C=20.0, road_C=20.0)
    heat.couple(tire)
    assert heat.temperature_range_C == (-10.0, 300.0)
    heat.ring.surface_C[1] = math.copysign(1.0, T_C) * (abs(T_C) - 0.5)
    heat.update_friction(tire)
    heat.ring.surface_C[1] = T_C
    with pytest.raises(ThermalRangeError, match=rf"{T_C:.1f} C in tread row 1 .*-10\.\.300 C"):
        heat.update_friction(tire)


def test_a_single_temperature_table_cannot_be_coupled(tmp_path):
    csv = tmp_path / "one.csv"
    csv.write_text("# D_m = 0.01\nT_C,v_mps,mu_cold,mu_hot\n80,1e-6,0.5,0.5\n80,1e-3,0.9,0.8\n80,1,1.2,0.6\n")
    tire = Tire(TireParams(friction=FrictionParams(branches_csv=str(csv))))
    with pytest.raises(ThermalError, match="two or more temperatures"):
        TireHeat.for_tire(tire).couple(tire)


def test_road_surfaces_keep_their_ids_under_the_field():
    """A wet patch (scale 0.5) under the field: the kernel's index is road * n_T + bin, and its
    law is the scaled family (the scale survives the rebuild at each temperature)."""
    tire = tire_at()
    tire.set_surfaces([tire.friction, tire.friction.scaled(0.5)])
    tire.enable_temperature_field(np.arange(60.0, 100.5, 1.0))
    ids = np.ones_like(tire._road_ids)
    tire.set_road_surface(ids)
    assert np.all(tire._surface == 41 + 20)
    assert np.array_equal(tire._tables[61], tire.friction.scaled(0.5).table)
    assert np.array_equal(tire._tables[20], tire.friction.table)


@pytest.mark.slow
def test_quarter_car_heat_balances_the_tires_work_and_reports_its_temperatures():
    """ABS on the quarter car with the heat on: the ring's ledger (stored + lost to air, road and
    rim, + the road's share of the friction heat) adds up to the tire's friction and damping work
    since t = 0 within 1 %, and summary.json gives the initial and final temperatures."""
    from mjtire.scenario import load_toml
    from mjtire.vehicle import run_vehicle

    data = load_toml(SCEN / "abs_known_slip.toml")
    data["vehicle"]["pre_roll_s"] = 0.05
    data["stop"] = {"speed_mps": 24.0, "time_s": 1.0}
    data["abs"]["target_slip"] = 0.03  # skip the auto sweep
    data["thermal"]["initial_C"] = 20.0  # the heat is on by default; from 20 C
    res = run_vehicle(data, SCEN)
    th = res.summary["thermal"]
    L, work = th["ledger_J"], th["tire_work_J"]
    heat_in = L["friction_to_rubber_J"] + L["friction_to_road_J"] + L["damping_J"]
    assert work["friction_J"] > 100.0
    assert heat_in == pytest.approx(work["friction_J"] + work["body_damping_J"], rel=0.01)
    out = L["stored_change_J"] + L["to_air_J"] + L["to_road_J"] + L["to_rim_J"]
    assert out == pytest.approx(L["friction_to_rubber_J"] + L["damping_J"], rel=0.01)
    assert th["initial"]["surface_C"] == 20.0 and th["final"]["surface_C"] > 20.0
    assert th["compound"] == "passenger_wide"  # the scenario's "passenger" is tabulated at 60-100 C only
    assert set(th["final"]) >= {"surface_C", "bulk_C", "carcass_C", "gas_C"}
    # The timeseries carries the temperatures: the surface warms from 20 C, its hottest cell leads it.
    col = {n: res.rows[:, i] for i, n in enumerate(res.columns)}
    assert col["surface_C"][0] == pytest.approx(20.0, abs=0.5) and col["surface_C"][-1] > col["surface_C"][0]
    assert np.all(col["surface_max_C"] >= col["surface_C"])
    assert col["surface_C"][-1] == pytest.approx(th["final"]["surface_C"], abs=0.5)


def _tilted_compound(path, per_K):
    """A branches CSV: passenger_wide's 80 C branches at every temperature, times 1 + per_K (T - 80 C),
    so that a hotter tread grips less (per_K < 0) or more (> 0) at every sliding speed."""
    from mjtire.friction import Branches

    b = load_branches(compound_path("passenger_wide"))
    cold, hot = b.at(80.0)
    T = np.array([0.0, 80.0, 160.0, 240.0, 300.0])
    f = 1.0 + per_K * (T - 80.0)
    Branches(T, b.log10_v, cold[None] * f[:, None], hot[None] * f[:, None], D_m=b.D_m, source="test").to_csv(path)
    return str(path)


@pytest.mark.slow
def test_the_hysteresis_loops_falling_half_lies_below_the_rising_one_when_heat_lowers_grip(tmp_path):
    """The mechanism of the indoor mu-slip hysteresis: the rising half's friction work heats the
    tread's surface, and the falling half slides on the hotter rubber.  Slip 0 -> 1 -> 0 in 1 s at
    27 m/s from 80 C, on a compound that grips less when hotter at every speed: the falling half lies
    below the rising one by more than it does with the heat off (the loop's own transient), and on
    the mirror compound (hotter grips more) above it.  Nothing here is tuned: only the sign of
    d mu / dT is given."""
    from mjtire.scenario import load_toml
    from mjtire.transient import loop_figures, run_transient, spec_from_dict

    def loop_gap(per_K, heat):
        data = load_toml(SCEN / "hysteresis.toml")
        data["transient"]["times_s"] = [0.0, 0.5, 1.0]
        data["friction"] = {"branches_csv": _tilted_compound(tmp_path / f"c{per_K:+g}.csv", per_K)}
        data["thermal"] = {"enabled": heat, "initial_C": 80.0}
        rows, summary = run_transient(spec_from_dict(data, SCEN))
        if heat:
            assert summary["thermal"]["final"]["surface_max_C"] > 100.0  # the footprint's material heated
        return loop_figures(rows)["mean_down_minus_up"]

    off = loop_gap(-0.004, False)
    assert loop_gap(-0.004, False) == off  # the same run twice (the comparison below is not noise)
    less, more = loop_gap(-0.004, True), loop_gap(+0.004, True)
    assert less < off - 0.01 and less < 0.0
    assert more > off + 0.01


def test_probe_bins_take_the_nearest_grid_node_of_the_cell_under_each_probe():
    """The compiled lookup against its definition: the cell under a probe is where the ring has
    turned it (ThermalRing.surface_at), its temperature rounded to the nearest node of the grid;
    a probe out of range is reported, the one furthest out."""
    from mjtire.thermal import probe_bins

    rng = np.random.default_rng(3)
    surface = rng.uniform(20.0, 140.0, (6, 72))
    x = np.linspace(-0.12, 0.12, 16)
    for psi in (0.0, 1.3, 6.2):
        ang = (psi + x / 0.316) % (2.0 * np.pi)
        T = surface[:, np.minimum((ang / (2.0 * np.pi) * 72).astype(np.int64), 71)]
        bins = np.empty((6, 16), np.int64)
        assert probe_bins(surface, psi, x, 0.316, -10.0, 300.0, -10.0, 1.0, 311, bins) == -1
        assert np.array_equal(bins, np.clip(np.rint(T + 10.0).astype(np.int64), 0, 310))
        worst = probe_bins(surface, psi, x, 0.316, 30.0, 120.0, -10.0, 1.0, 311, bins)
        assert worst == int(np.argmax(np.maximum(30.0 - T, T - 120.0)))


def test_a_ring_step_sets_each_probes_bin_from_the_ring_under_it_at_the_tires_load():
    """The heat's update after a ring step (one compiled call) against its definition: each
    probe at the tire's load (`Tire.surface_probe_x_m`) takes the grid node nearest to the
    surface of the ring cell under it (`ThermalRing.surface_at`), and the kernels' table ids
    follow; a probe outside the branches' range leaves the tire's bins as they were."""
    tire = tire_at()
    heat = TireHeat.for_tire(tire, air_C=80.0, road_C=80.0)
    heat.couple(tire)
    heat.ring.surface_C[:] = np.random.default_rng(5).uniform(65.0, 95.0, heat.ring.surface_C.shape)
    drive(tire, 10, slip=0.1, heat=heat)  # one ring step
    x, grid = tire.surface_probe_x_m(), tire.temperature_grid_C
    T = np.array([heat.ring.surface_at(i, x) for i in range(tire.params.lattice.ny_tread)])
    assert np.ptp(T) > 2.0 * (grid[1] - grid[0])  # the probes see more than one node
    expected = np.clip(np.rint((T - grid[0]) / (grid[1] - grid[0])).astype(np.int64), 0, len(grid) - 1)
    assert np.array_equal(tire.temperature_bins, expected)
    assert np.array_equal(tire._surface, tire._road_ids * len(grid) + expected)
    before = tire.temperature_bins
    heat.ring.surface_C[1, :] = 150.0
    with pytest.raises(ThermalRangeError):
        heat.update_friction(tire)
    assert np.array_equal(tire.temperature_bins, before)
