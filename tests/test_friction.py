"""The cold-hot law and the branches: limits, shapes, files."""

import math

import numpy as np
import pytest

from mjtire._pchip import pchip
from mjtire.friction import SLIDING_TOL, Branches, FrictionLaw, compound_path, load_branches, placeholder_branches, sliding_speed
from mjtire.params import FrictionParams, ParameterError, TireParams


@pytest.fixture(scope="module")
def law():
    return FrictionLaw.from_params(FrictionParams(compound="placeholder"))


def test_no_slid_distance_gives_cold_branch_and_long_sliding_gives_hot(law):
    v = np.logspace(-6, 1.5, 40)
    b = placeholder_branches()
    cold, hot = b.at(80.0)
    x = np.log10(v)
    assert np.allclose(law.mu(v, 0.0), np.interp(x, b.log10_v, cold), atol=2e-3)
    assert np.allclose(law.mu(v, 1e3 * law.r0_m), np.interp(x, b.log10_v, hot), atol=2e-3)
    # In between it is the exp(-r / r0) mixture of the file's branches (not of law.mu itself).
    for r_over_r0 in (0.5, 1.0, 3.0):
        w = math.exp(-r_over_r0)
        mixture = w * np.interp(x, b.log10_v, cold) + (1 - w) * np.interp(x, b.log10_v, hot)
        assert np.allclose(law.mu(v, r_over_r0 * law.r0_m), mixture, atol=2e-3)


def test_placeholder_has_the_published_shape():
    b = placeholder_branches()
    cold, hot = b.at(80.0)
    x = b.log10_v
    assert np.all(hot <= cold + 1e-12)
    slow = x < -3.0
    assert np.allclose(hot[slow], cold[slow], rtol=1e-3)
    assert np.all(hot[x > -2.0] < 0.97 * cold[x > -2.0])
    i = int(np.argmax(hot))
    assert 1.05 < hot[i] < 1.15 and 0.015 < 10 ** x[i] < 0.06


def test_ten_degrees_shift_the_cold_branch_by_about_a_decade():
    b = placeholder_branches()
    c80, _ = b.at(80.0)
    c90, _ = b.at(90.0)
    x = b.log10_v
    peak80, peak90 = x[np.argmax(c80)], x[np.argmax(c90)]
    assert 0.7 < peak90 - peak80 < 1.3


def test_friction_vanishes_linearly_at_standstill(law):
    v = np.array([1e-12, 1e-11, 1e-10])
    mu = law.mu(v, 0.0)
    assert np.allclose(mu / v, mu[0] / v[0], rtol=1e-9)
    assert law.mu(0.0, 0.0) == 0.0


@pytest.mark.parametrize("w", [1e-9, 1e-4, 0.05, 1.0, 30.0])
@pytest.mark.parametrize("c", [1e-3, 0.5, 5.0])
def test_implicit_sliding_speed_solves_its_equation(law, w, c):
    nu = sliding_speed(w, c, 0.4, law.table[None], 0, law.log10v_min, law.dlog10v, law.kink[None], 0.0)
    assert 0.0 <= nu <= w
    mu = 0.4 * law.mu(nu, 0.0) + 0.6 * law.mu(nu, np.inf)
    assert abs(nu + c * mu - w) <= SLIDING_TOL * w


@pytest.mark.parametrize("w", [1e-4, 0.05, 1.0, 30.0])
@pytest.mark.parametrize("c", [1e-3, 0.5, 5.0])
@pytest.mark.parametrize("off", [0.7, 0.98, 0.999, 1.001, 1.02, 1.5])
def test_a_warm_started_solve_solves_its_equation(law, w, c, off):
    """As in the kernels: the guess is near the root (last steps' speeds), so Newton's steps stay
    within a table cell, where the solve takes the residual from the cell's line."""
    args = (0.4, law.table[None], 0, law.log10v_min, law.dlog10v, law.kink[None])
    root = sliding_speed(w, c, *args, 0.0)
    nu = sliding_speed(w, c, *args, root * off)
    mu = 0.4 * law.mu(nu, 0.0) + 0.6 * law.mu(nu, np.inf)
    assert abs(nu + c * mu - w) <= SLIDING_TOL * w


def test_sliding_speed_flags_non_finite_input(law):
    assert sliding_speed(math.nan, 1.0, 0.5, law.table[None], 0, law.log10v_min, law.dlog10v, law.kink[None],
                         0.0) == -1.0


def test_csv_round_trip_and_temperature_interpolation(tmp_path):
    b = placeholder_branches()
    path = tmp_path / "b.csv"
    b.to_csv(path)
    b2 = load_branches(path)
    assert b2.D_m == b.D_m
    assert np.allclose(b2.mu_cold, b.mu_cold, atol=1e-6)
    c70, h70 = b2.at(70.0)
    c60, h60 = b2.at(60.0)
    c80, h80 = b2.at(80.0)
    assert np.allclose(c70, 0.5 * (c60 + c80))


def test_between_tabulated_temperatures_the_branches_interpolate_linearly_in_t():
    """65 C lies a quarter of the way from the 60 C block to the 80 C block (unequal weights:
    a swapped weight would show, which the 70 C midpoint of the round-trip test cannot)."""
    b = placeholder_branches()
    i60, i80 = list(b.temperatures_C).index(60.0), list(b.temperatures_C).index(80.0)
    cold, hot = b.at(65.0)
    assert np.allclose(cold, 0.75 * b.mu_cold[i60] + 0.25 * b.mu_cold[i80], rtol=1e-12)
    assert np.allclose(hot, 0.75 * b.mu_hot[i60] + 0.25 * b.mu_hot[i80], rtol=1e-12)
    assert not np.allclose(b.mu_cold[i60], b.mu_cold[i80], rtol=0.05)  # the blocks differ


@pytest.mark.parametrize("compound, scale", [("passenger_wide", 1.0), ("passenger_wide", 0.6), ("passenger_p", 1.0)])
def test_a_temperature_family_built_at_once_is_the_laws_built_one_by_one(compound, scale):
    """`at_temperatures` (the T0 field's family, resampled in one go) against `at_temperature`
    at each node: the same tables, kinks, r0 and temperatures, bit for bit."""
    law = FrictionLaw.from_params(FrictionParams(compound=compound)).scaled(scale)
    lo, hi = law.temperature_range_C()
    grid = np.linspace(max(lo, 20.0), min(hi, 140.0), 13)
    for one, family in zip([law.at_temperature(T) for T in grid], law.at_temperatures(grid), strict=True):
        assert np.array_equal(one.table, family.table) and np.array_equal(one.kink, family.kink)
        assert (one.r0_m, one.D_m, one.temperature_C, one.scale) == (family.r0_m, family.D_m, family.temperature_C,
                                                                     family.scale)
        assert one.p_tables is None and family.p_tables is None or np.array_equal(one.p_tables, family.p_tables)


@pytest.mark.parametrize("scale", [1.0, 0.6])
def test_a_tires_temperature_field_holds_the_families_laws(scale):
    """What `Tire.enable_temperature_field` stacks for the kernel from `tables_at_temperatures`
    (no law built per node) equals the stack of `at_temperature`'s laws, bit for bit, for the
    tire's own law and a scaled road surface (a wet patch)."""
    from mjtire.tire import Tire

    tire = Tire(TireParams(friction=FrictionParams(compound="passenger_wide")))
    tire.set_surfaces([tire.friction, tire.friction.scaled(scale)])
    grid = np.arange(60.0, 101.0, 1.0)
    tire.enable_temperature_field(grid)
    laws = [law.at_temperature(T) for law in tire.surfaces for T in grid]
    assert tire._tables.shape == (2 * len(grid), 2, laws[0].table.shape[1]) and tire._tables.flags["C_CONTIGUOUS"]
    assert np.array_equal(tire._tables, np.stack([law.table for law in laws]))
    assert np.array_equal(tire._kinks, np.stack([law.kink for law in laws]))
    assert np.array_equal(tire._r0s, [law.r0_m for law in laws])
    assert tire.friction.scaled(0.5).tables_at_temperatures(grid)[0].shape == (len(grid), 2, laws[0].table.shape[1])
    assert FrictionLaw.from_params(FrictionParams(compound="passenger_p")).tables_at_temperatures(grid) is None


@pytest.mark.parametrize("compound", ["passenger_wide", "passenger"])
def test_the_branches_at_many_temperatures_are_each_ones_bit_for_bit(compound):
    """`Branches.at_each` (a T0 field's tables blended at once) equals `at` one temperature at
    a time, ends of the range included, for tables over 47 and over 5 temperatures; a
    temperature outside the table's range gets `at`'s error."""
    b = load_branches(compound_path(compound))
    assert len(b.temperatures_C) > 1 and b.pressures_Pa is None  # the blended path, not `at` per element
    lo, hi = float(b.temperatures_C[0]), float(b.temperatures_C[-1])
    T = [lo, hi, 0.5 * (lo + hi), lo + 0.123, hi - 1e-9]
    one = [b.at(t) for t in T]
    cold, hot = b.at_each(T)
    assert np.array_equal(cold, np.array([c for c, _ in one])) and np.array_equal(hot, np.array([h for _, h in one]))
    for bad in (hi + 1.0, float("nan")):
        with pytest.raises(ParameterError, match="outside the friction branches' range"):
            b.at_each([lo, bad])


def test_a_branches_file_is_parsed_once_and_read_afresh_when_edited(tmp_path):
    """`load_branches` shares one read-only Branches per text; the same path with an edited text
    (the same size, at once) gives the new table."""
    p = tmp_path / "b.csv"
    p.write_text("T_C,v_mps,mu_cold,mu_hot\n80,0.001,1.0,0.9\n80,1.0,1.2,0.8\n")
    a, b = load_branches(p), load_branches(p)
    assert a is b and not a.mu_cold.flags.writeable
    with pytest.raises(ValueError):
        a.mu_cold[0, 0] = 2.0
    p.write_text("T_C,v_mps,mu_cold,mu_hot\n80,0.001,1.0,0.9\n80,1.0,1.3,0.8\n")
    assert load_branches(p).mu_cold[0, 1] == 1.3 and a.mu_cold[0, 1] == 1.2


def test_a_tires_copies_share_the_friction_stacks_it_builds_and_a_fresh_tire_builds_the_same():
    """A car's four tires are copies of one: the first to enable a T0 field builds its stacks and
    the others take them (the same arrays); a tire built anew gets equal ones; another grid or
    other laws build their own, and at most four sets are kept."""
    from mjtire.tire import Tire

    params = TireParams(friction=FrictionParams(compound="passenger_wide"))
    template = Tire(params)
    a, b = template.copy(), template.copy()
    grid = np.arange(60.0, 101.0, 1.0)
    a.enable_temperature_field(grid)
    b.enable_temperature_field(grid)
    assert b._tables is a._tables and b._kinks is a._kinks and template._T_grid is None
    fresh = Tire(params)
    fresh.enable_temperature_field(grid)
    assert fresh._tables is not a._tables and np.array_equal(fresh._tables, a._tables)
    b.enable_temperature_field(grid[:-10])
    assert b._tables.shape[0] == len(grid) - 10 and a._tables.shape[0] == len(grid)
    for scale in (0.9, 0.8, 0.7, 0.6):
        b.set_surfaces([b.friction, b.friction.scaled(scale)])
    assert len(b._stacks) <= 4 and b._tables.shape[0] == 2 * (len(grid) - 10)


def test_single_temperature_file_is_shifted_with_wlf(tmp_path):
    x = np.linspace(-8, 1.7, 50)
    cold = 1.0 + 0.1 * x
    b = Branches(np.array([80.0]), x, cold[None, :], 0.9 * cold[None, :], D_m=0.005, wlf_C1=10.0, wlf_C2=100.0)
    c90, _ = b.at(90.0)
    shift = -10.0 * 10 / 110
    assert np.allclose(c90[5:-5], (1.0 + 0.1 * (x + shift))[5:-5])


@pytest.mark.parametrize("text, fragment", [
    ("T_C,v,mu_cold,mu_hot\n80,1,1,1\n", "header"),
    ("T_C,v_mps,mu_cold,mu_hot\n80,abc,1,1\n", ":2:"),
    ("T_C,v_mps,mu_cold,mu_hot\n80,-1,1,1\n", "v > 0"),
    ("T_C,v_mps,mu_cold,mu_hot\n80,2,1,1\n80,1,1,1\n", "increase"),
])
def test_bad_branches_file_names_the_problem(tmp_path, text, fragment):
    p = tmp_path / "bad.csv"
    p.write_text(text)
    with pytest.raises(ParameterError) as err:
        load_branches(p)
    assert err.value.field == "friction.branches_csv" and fragment in str(err.value)


@pytest.mark.parametrize("compound", ["passenger", "passenger_p", "placeholder"])
def test_the_fast_csv_reader_reads_what_the_line_checker_reads(compound):
    """numpy's parse of a shipped compound equals the line-by-line one, bit for bit, meta included."""
    from mjtire.friction import _parse_checked, _parse_fast, compound_path

    path = compound_path(compound)
    text = path.read_text()
    (m1, h1, d1), (m2, h2, d2) = _parse_fast(text), _parse_checked(path, text)
    assert (m1, h1) == (m2, h2) and d1.shape == d2.shape and np.array_equal(d1, d2)


@pytest.mark.parametrize("line", ["80,1,1,1 # note", "80,1,1", "80,1,-1,1", "80,1,1,nan", "80,1,1,1,"])
def test_the_fast_csv_reader_leaves_a_bad_line_to_the_line_checker(tmp_path, line):
    """A line the checker refuses is refused by the fast reader too (None), so that the error
    names it: a trailing comment, a missing or negative mu, a NaN, an extra comma."""
    from mjtire.friction import _parse_fast

    text = f"# D_m = 0.005\nT_C,v_mps,mu_cold,mu_hot\n80,0.5,1,1\n{line}\n"
    assert _parse_fast(text) is None
    p = tmp_path / "bad.csv"
    p.write_text(text)
    with pytest.raises(ParameterError, match=":4:"):
        load_branches(p)


def test_parameter_errors_survive_pickling():
    """Worker processes report them to the CLI (concurrent.futures pickles exceptions)."""
    import pickle

    err = pickle.loads(pickle.dumps(ParameterError("tire.dt_s", "too coarse")))
    assert (err.field, err.problem, str(err)) == ("tire.dt_s", "too coarse", "tire.dt_s: too coarse")


def test_the_default_compound_is_the_theory_one():
    law = FrictionLaw.from_params(FrictionParams(compound="passenger"))
    v = np.logspace(-4, 1, 200)
    hot = law.mu(v, np.inf)
    assert 1.0 < hot.max() < 1.2 and 0.01 < v[np.argmax(hot)] < 0.1
    # D = 7.77 mm from the theory run (docs/theory.md): a band around that value,
    # copied from the run; MODEL.md's typical range is 1-10 mm.
    assert 0.005 < law.D_m < 0.01


def _pchip_cases():
    """Nodes and values where PCHIP's branches all show: monotone runs, extrema, flat
    pieces (exact zero slopes), two nodes, several rows along either axis."""
    rng = np.random.default_rng(7)
    for trial in range(400):
        x = np.unique(rng.uniform(-5.0, 3.0, int(rng.integers(2, 30))))
        if len(x) < 2:
            continue
        shape, axis = [((len(x),), 0), ((3, len(x)), -1), ((len(x), 4), 0)][trial % 3]
        y = rng.normal(size=shape)
        if trial % 4 == 0:
            y = np.cumsum(np.abs(y), axis=axis)
        if trial % 5 == 0:
            y = np.round(y, 1)
        yield x, y, axis
    for name in ("passenger", "passenger_wide", "passenger_p"):
        b = load_branches(compound_path(name))
        yield b.log10_v, b.mu_cold, -1
        yield b.log10_v, b.mu_hot, -1


def test_the_tables_pchip_is_scipys_bit_for_bit():
    """The tables are resampled by mjtire's numpy PCHIP (scipy.interpolate's import
    cost a third of a second of every run): it must be scipy's PchipInterpolator to
    the bit, inside the nodes, on them and beyond them (the end pieces)."""
    from scipy.interpolate import PchipInterpolator

    n = 0
    for x, y, axis in _pchip_cases():
        x_new = np.concatenate([np.linspace(x[0] - 0.5, x[-1] + 0.5, 41), x])
        want = PchipInterpolator(x, y, axis=axis)(x_new)
        got = pchip(x, y, x_new, axis)
        assert got.shape == want.shape and np.array_equal(got, want), (x, y, axis)
        n += 1
    assert n > 300
    with pytest.raises(ValueError, match="increase strictly"):
        pchip([0.0, 1.0, 1.0], [0.0, 1.0, 2.0], [0.5])
