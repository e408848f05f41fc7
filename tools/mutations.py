"""The curated physics bugs that `tools/mutation_check.py` plants, one at a time.

Each `Mutation` is a list of exact text replacements (old, new) in one file;
every `old` must occur exactly once in that file, so that the list fails
loudly when the code it targets changes (keep the patterns short).  `purpose`
names the tests written to catch it ("file::test_name", parameters ignored):
every planted bug must be caught by at least one of them.  Add a mutation with
every physics feature.
"""

from __future__ import annotations

from dataclasses import dataclass

KERNELS = "mjtire/lattice/kernels.py"
FRICTION = "mjtire/friction.py"
FOOTPRINT = "mjtire/footprint.py"
FRAME = "mjtire/wheel_frame.py"
STEP = "mjtire/element_step.py"
CALL = "mjtire/tire_call.py"
RAYS = "mjtire/ray_contact.py"
THERMAL = "mjtire/thermal.py"

COLUMNS = "test_friction_columns.py::"
LAW_COLUMNS = COLUMNS + "test_every_column_carries_the_law_at_its_speed_and_slid_distance"
MZ = "test_aligning_moment.py::"
ROWS = "test_row_loads.py::"
BINS = "test_thermal_coupling.py::test_a_ring_step_sets_each_probes_bin_from_the_ring_under_it_at_the_tires_load"


@dataclass(frozen=True)
class Mutation:
    name: str
    file: str
    edits: tuple[tuple[str, str], ...]
    purpose: tuple[str, ...]
    effect: str = ""


def _m(name, file, edits, purpose, effect=""):
    return Mutation(name, file, tuple(edits), tuple(purpose), effect)


MUTATIONS: list[Mutation] = [
    # -- the cold-hot friction law, in the kernel -------------------------------
    _m("cold-hot weight exp(+r/r0)", KERNELS,
       [("cw = math.exp(-(r[jt, k] + 0.5 * h", "cw = math.exp(+(r[jt, k] + 0.5 * h"),
        ("cw = math.exp(-(r[jt, k] + h * nu)", "cw = math.exp(+(r[jt, k] + h * nu)")],
       [LAW_COLUMNS, "test_properties.py::test_friction_never_exceeds_the_branch_maximum_times_the_load"],
       "locked mu 0.47 -> 760"),
    _m("slid distance left out of the cold weight", KERNELS,
       [("math.exp(-(r[jt, k] + 0.5 * h", "math.exp(-(0.0 * r[jt, k] + 0.5 * h"),
        ("math.exp(-(r[jt, k] + h * nu)", "math.exp(-(0.0 * r[jt, k] + h * nu)")],
       [LAW_COLUMNS], "every block on the cold branch"),
    _m("r0 doubled in the kernel", KERNELS,
       [("(nu0 + guess)) / r0)", "(nu0 + guess)) / (2.0 * r0))"), ("h * nu) / r0)", "h * nu) / (2.0 * r0))")],
       [LAW_COLUMNS, "test_regression_guards.py::test_default_tire_figure_is_where_it_was_pinned"]),
    _m("slid distance integrated twice as fast", KERNELS,
       [("r[jt, k] += h * nu if s_sch[s] == 1 else 0.5 * h * (nu0 + nu)",
         "r[jt, k] += 2.0 * (h * nu if s_sch[s] == 1 else 0.5 * h * (nu0 + nu))")],
       [LAW_COLUMNS]),
    _m("slid distance not reset when a block touches down again", KERNELS,
       [("r[jt, k] = 0.0  # a block entering", "pass  # a block entering")],
       [COLUMNS + "test_a_wheel_that_hops_lands_on_the_cold_branch"]),
    _m("slid distance kept from the last pass through the footprint", KERNELS,
       [("            r[jt, k] = 0.0  # a block entering the footprint starts cold\n", "")],
       [COLUMNS + "test_a_block_entering_the_footprint_starts_cold"]),
    _m("kernel's mu lookup interpolates backwards", FRICTION,
       [("(1.0 - cold_weight) * tables[t, 1, i + 1]\n    return (1.0 - w) * c0 + w * c1",
         "(1.0 - cold_weight) * tables[t, 1, i + 1]\n    return w * c0 + (1.0 - w) * c1")], [LAW_COLUMNS]),
    _m("friction solve's in-cell residual off the cell's line", FRICTION,
       [("mu += dmu * (z_new - z)\n        else:\n            if _step_accepted(newton, dz, cell, nu, c, kinks[t,",
         "mu += 0.5 * dmu * (z_new - z)\n        else:\n            if _step_accepted(newton, dz, cell, nu, c, kinks[t,")],
       ["test_friction.py::test_a_warm_started_solve_solves_its_equation"]),
    _m("friction pushes along the sliding", KERNELS, [("fx = -fmag * w_tx / wt", "fx = fmag * w_tx / wt")],
       [COLUMNS + "test_braking_friction_opposes_the_forward_sliding_of_the_tread"]),
    _m("friction work counted negative", KERNELS, [("out[OUT_FRICTION_WORK] += w_row", "out[OUT_FRICTION_WORK] -= w_row")],
       ["test_properties.py::test_dissipated_energy_never_decreases", "test_tire.py::test_energy_ledger_of_a_sliding_wheel"]),
    # -- the law's own tables (Python side) --------------------------------------
    _m("law's cold weight exp(+r/r0) (Python path)", FRICTION,
       [("math.exp(-ri / law.r0_m)", "math.exp(ri / law.r0_m)")],
       ["test_friction.py::test_no_slid_distance_gives_cold_branch_and_long_sliding_gives_hot"]),
    _m("cold and hot tables swapped", FRICTION,
       [("for b, branch in enumerate((cold, hot)):", "for b, branch in enumerate((hot, cold)):")],
       ["test_friction.py::test_no_slid_distance_gives_cold_branch_and_long_sliding_gives_hot",
        "test_vehicle.py::test_locked_wheel_decelerates_the_car_at_mu_hot"]),
    _m("temperature lookup weights reversed", FRICTION,
       [("w = (T_C - T[k]) / (T[k + 1] - T[k])", "w = (T[k + 1] - T_C) / (T[k + 1] - T[k])")],
       ["test_friction.py::test_between_tabulated_temperatures_the_branches_interpolate_linearly_in_t"]),
    _m("WLF shift with the wrong sign", FRICTION, [("return -C1 * dT / (C2 + dT)", "return C1 * dT / (C2 + dT)")],
       ["test_friction.py::test_ten_degrees_shift_the_cold_branch_by_about_a_decade",
        "test_friction.py::test_single_temperature_file_is_shifted_with_wlf"]),
    # -- footprint and normal load -----------------------------------------------
    _m("footprint load normalised per tread row", FOOTPRINT,
       [("    profile /= mean\n",
         "    profile /= (cover * alpha * profile.mean(axis=1) / np.mean(cover * alpha) + 1e-300)[:, None]\n")],
       [ROWS + "test_row_loads_follow_cover_length_and_pressure"], "ellipse/trapezoid rows all 333 N"),
    _m("footprint length ignores partial row cover", FOOTPRINT,
       [("np.sum(self.alpha * self.cover)", "np.sum(self.alpha * (self.cover > 0))")],
       [ROWS + "test_contact_pressure_is_the_footprint_pressure"], "pressure 33 % high on a narrow footprint"),
    _m("footprint area doubled", FOOTPRINT,
       [("return max(normal_load_N, 0.0) / pressure_Pa / area_per_L",
         "return 2.0 * max(normal_load_N, 0.0) / pressure_Pa / area_per_L")],
       [ROWS + "test_contact_pressure_is_the_footprint_pressure",
        "test_footprint.py::test_shapes_have_equal_area_and_their_own_outline"]),
    _m("column load ignores the row's cover", KERNELS,
       [("return (hi - lo) * cover * (", "return (hi - lo) * (")],
       [ROWS + "test_row_loads_follow_cover_length_and_pressure"]),
    _m("pressure profile read mirrored (exit for inlet)", KERNELS,
       [("xi = (0.5 * (lo + hi) - c_row_m) / a_row", "xi = (c_row_m - 0.5 * (lo + hi)) / a_row")],
       ["test_footprint.py::test_inlet_gradient_raises_the_pressure_at_the_leading_edge"]),
    _m("a column carries load from first touch", KERNELS,
       [("if hi - lo < 0.5 * min(pitch, 2.0 * a_row):", "if hi - lo <= 0.0:")],
       ["test_tire.py::test_stiff_body_constant_mu_agrees_with_brush_model"], "slip stiffness 2 pitch / L high"),
    _m("trapezoid longer on the wrong shoulder", FOOTPRINT,
       [("kappa = (p.trapezoid_ratio - 1.0) / (p.trapezoid_ratio + 1.0)",
         "kappa = (1.0 - p.trapezoid_ratio) / (p.trapezoid_ratio + 1.0)")],
       ["test_footprint.py::test_shapes_have_equal_area_and_their_own_outline",
        MZ + "test_braking_trapezoid_turns_towards_its_long_side"]),
    _m("ellipse rows as a parabola", FOOTPRINT, [("np.sqrt(1.0 - eta ** 2)", "(1.0 - eta ** 2)")],
       [ROWS + "test_row_loads_follow_cover_length_and_pressure",
        "test_footprint.py::test_shapes_have_equal_area_and_their_own_outline"]),
    _m("pressure map read upside down across the width", FOOTPRINT,
       [("gy = (eta + 1.0) * 0.5 * (ny - 1)", "gy = (1.0 - eta) * 0.5 * (ny - 1)")],
       ["test_footprint.py::test_pressure_map_sets_the_outline_and_the_pressure",
        ROWS + "test_row_loads_follow_cover_length_and_pressure"]),
    # -- the aligning moment -----------------------------------------------------
    _m("Mz lever arm shifted by half a body block", KERNELS,
       [("(kk0 + q + 0.5) * pitch - 0.5 * dx", "(kk0 + q + 0.5) * pitch - 1.0 * dx")],
       [MZ + "test_brush_model_pneumatic_trail_is_a_sixth_of_the_footprint_length"], "Mz at 2 deg 24.0 -> 9.0 N m"),
    _m("sign of the y Fx term of Mz flipped", KERNELS, [("x_col * fy - y_row * fx", "x_col * fy + y_row * fx")],
       [MZ + "test_sliding_trapezoid_moment_is_the_braking_force_times_the_load_centroid",
        MZ + "test_braking_trapezoid_turns_towards_its_long_side"], "trapezoid braking Mz +20.9 -> -20.9 N m"),
    _m("y Fx term of Mz dropped", KERNELS, [("x_col * fy - y_row * fx", "x_col * fy")],
       [MZ + "test_sliding_trapezoid_moment_is_the_braking_force_times_the_load_centroid",
        MZ + "test_braking_trapezoid_turns_towards_its_long_side"]),
    _m("sign of the x Fy term of Mz flipped", KERNELS, [("x_col * fy - y_row * fx", "-x_col * fy - y_row * fx")],
       [MZ + "test_brush_model_pneumatic_trail_is_a_sixth_of_the_footprint_length"]),
    _m("Mz averaged over body steps", KERNELS, [("out[OUT_MZ] /= n_tread", "out[OUT_MZ] /= n_body")],
       [MZ + "test_brush_model_pneumatic_trail_is_a_sixth_of_the_footprint_length"]),
    # -- body, rim and inertia ---------------------------------------------------
    _m("road force averaged over body steps", KERNELS, [("out[OUT_ROAD_X] /= n_tread", "out[OUT_ROAD_X] /= n_body")],
       ["test_tire.py::test_locked_wheel_slides_on_the_hot_branch"]),
    _m("one rim's springs left out of the rim force", KERNELS,
       [("# the top row, row 0's mirror\n                            rim += k_link[d, ny] * u_mid + c_link[d, ny] * v_mid",
         "# the top row, row 0's mirror\n                            rim += 0.0"),
        ("if j == ny - 1:\n                        rim += k_link[d, ny] * u_mid + c_link[d, ny] * v_mid",
         "if j == ny - 1:\n                        rim += 0.0")],
       ["test_tire.py::test_locked_wheel_slides_on_the_hot_branch",
        "test_vehicle.py::test_locked_wheel_decelerates_the_car_at_mu_hot"]),
    _m("the body's inertial force with the wrong sign", KERNELS, [("- mass[j] * a_in", "+ mass[j] * a_in")],
       ["test_vehicle.py::test_locked_wheel_decelerates_the_car_at_mu_hot"], "car decelerates as if 16 kg lighter"),
    _m("rim work counted with the wrong sign", KERNELS,
       [("out[OUT_RIM_WORK] += -rim * v_slip_x", "out[OUT_RIM_WORK] += rim * v_slip_x")],
       ["test_tire.py::test_energy_ledger_of_a_sliding_wheel", "test_vehicle.py::test_energy_balance"]),
    # -- the MuJoCo element --------------------------------------------------------
    _m("wrench applied at the wheel centre (no lever arm)", STEP,
       [("    wrench[W_POINT] = kin[KIN_CENTRE] - scale * w0\n    wrench[W_POINT + 1] = kin[KIN_CENTRE + 1] - scale * w1\n"
         "    wrench[W_POINT + 2] = kin[KIN_CENTRE + 2] - scale * w2\n",
         "    wrench[W_POINT], wrench[W_POINT + 1], wrench[W_POINT + 2] = kin[KIN_CENTRE], kin[KIN_CENTRE + 1], "
         "kin[KIN_CENTRE + 2]\n")],
       ["test_mujoco_element.py::test_braking_force_acts_backwards_and_spins_wheel_up",
        "test_readme.py::test_snippet_prints_a_braking_wheel_carrying_the_car"]),
    _m("lateral force applied to the right", STEP,
       [("= fx * hx + fy * lx + fz * nx", "= fx * hx - fy * lx + fz * nx"),
        ("= fx * hy + fy * ly + fz * ny", "= fx * hy - fy * ly + fz * ny"),
        ("= fx * hz + fy * lz + fz * nz", "= fx * hz - fy * lz + fz * nz")],
       ["test_mujoco_element.py::test_a_wheel_steered_left_is_pushed_left_and_twisted_back"]),
    _m("aligning moment applied with the wrong sign", STEP,
       [("= mz * nx, mz * ny, mz * nz", "= -mz * nx, -mz * ny, -mz * nz")],
       ["test_mujoco_element.py::test_a_wheel_steered_left_is_pushed_left_and_twisted_back"]),
    _m("spin read with the wrong sign", FRAME, [("wx * ax + wy * ay + wz * az", "-(wx * ax + wy * ay + wz * az)")],
       ["test_mujoco_element.py::test_kinematics_and_load"]),
    _m("the disc's depth on a plane without the camber's shortening (the plane path and the centre ray)",
       "mjtire/plane_contact.py",
       [("    depth = R * nw - h\n", "    depth = R - h\n")],
       ["test_ray_contact.py::test_the_ray_answer_is_the_numpy_answer_for_every_outcome"]),
    _m("a ray hitting a geom from inside counts as road", RAYS,
       [("            r = -math.inf  # hit from inside", "            r = r  # hit from inside")],
       ["test_ray_contact.py::test_the_ray_answer_is_the_numpy_answer_for_every_outcome"]),
    _m("a row across a surface boundary taken whole from its trailing end", RAYS,
       [("        if s0 == s1:\n            ids[j, :] = s0", "        if True:\n            ids[j, :] = s0")],
       ["test_ray_contact.py::test_a_row_whose_ends_lie_on_one_surface_takes_it_whole"]),
    _m("radial load from the compression of an airborne wheel", FRAME, [("comp = depth if in_contact else 0.0", "comp = depth")],
       ["test_plane_contact.py::test_the_wheel_frame_is_the_elements_kinematics"]),
    _m("a bounded plane's edge along its y read from its x half size", "mjtire/plane_contact.py",
       [("abs(_dot3(d0, d1, d2, X[1], X[4], X[7])) > size[1]", "abs(_dot3(d0, d1, d2, X[1], X[4], X[7])) > size[0]")],
       ["test_plane_contact.py::test_a_bounded_plane_ends_at_its_half_sizes_along_its_own_axes"]),
    _m("spin coupling: the tire's torque on the rim with the wrong sign", KERNELS,
       [("alpha = (spin_torque - radius * rim) / spin_inertia", "alpha = (spin_torque + radius * rim) / spin_inertia")],
       ["test_coupling.py::test_driven_rolling_settles_to_the_same_force_at_every_step"]),
    # -- the tread scheme ---------------------------------------------------------
    _m("no backward-Euler restart where a column's friction switches", KERNELS,
       [("s_sch[s] = 1 if now != contact[jt, k] else 0", "s_sch[s] = 0")],
       ["test_tread_scheme.py::test_slid_distance_and_the_cold_hot_weight_converge_at_second_order",
        "test_tread_scheme.py::test_single_slice_sliding_on_the_road_matches_the_damped_oscillator"]),
    _m("BDF2 velocity from a backward-Euler difference", KERNELS,
       [("v_p[q] = (beta1 if restart else beta0) * u1 - g_l[q]", "v_p[q] = (u1 - tu[d, l, fa + q]) / h")],
       ["test_tread_scheme.py::test_free_column_under_a_prescribed_base_motion_converges_at_second_order"]),
    _m("a mirrored row's force not counted for its mirror", KERNELS,
       [("w_row = 2.0 if mirror_of(jt, n_rows, nt) >= 0 else 1.0  # the row and its mirror",
         "w_row = 1.0")],
       ["test_mirror_rows.py::test_the_mirrored_rows_follow_the_full_tire_to_round_off"]),
    _m("the mirror rows not given the computed rows' state", KERNELS,
       [("        copy_to_mirrors(due[MIRROR_FROM], due[MIRROR_TO], due[MIRROR_WIN_LO], due[MIRROR_WIN_N], tu, tv, tu1, tv1, r,\n"
         "                        nu_prev, nu_prev2, last, contact, load, stress)\n", "")],
       ["test_mirror_rows.py::test_a_mirrored_stretch_hands_a_valid_state_to_the_full_rows"]),
    _m("the mirror rows' copy left due for the last call's columns only", KERNELS,
       [("        kk_from, kk_to = min(kk_from, due[MIRROR_FROM]), max(kk_to, due[MIRROR_TO])\n", "        pass\n")],
       ["test_mirror_rows.py::test_the_mirror_rows_copy_left_due_is_the_copy_after_every_call"]),
    _m("a mirrored body step's displacement not copied to its mirror rows", KERNELS,
       [("            mirror_body_rows(bu[d], j_end)\n", "")],
       ["test_mirror_rows.py::test_the_mirrored_rows_follow_the_full_tire_to_round_off"]),
    _m("an even load's first half of rows counted once into the body's modes", KERNELS,
       [("                s *= 2.0\n", "")],
       ["test_mirror_rows.py::test_the_mirrored_rows_follow_the_full_tire_to_round_off"]),
    _m("the mirror resumed after a stretch that broke the symmetry", CALL,
       [("    if out[K.OUT_MIRRORED] == 0.0:\n        call[C_MIRRORING] = 0.0\n", "")],
       ["test_mirror_rows.py::test_a_stretch_that_breaks_the_symmetry_ends_the_mirror_for_the_run"]),
    _m("rows mirrored over different road surfaces", KERNELS,
       [("load_grad == 0.0 and surface_mirrored(surface)", "load_grad == 0.0")],
       ["test_mirror_rows.py::test_where_the_mirror_does_not_hold_every_row_is_integrated"]),
    _m("a car's round-off yaw rate costs the mirror", CALL,
       [("                spin_n = 0.0", "                pass")],
       ["test_mirror_rows.py::test_a_cars_round_off_yaw_and_camber_keep_the_mirror"]),
    _m("the body's modes not split into even and odd ones", "mjtire/lattice/layout.py",
       [("    return np.concatenate([lam_e, lam_o]), np.hstack([even @ v_e, odd @ v_o]), ny - h",
         "    lam, Q = np.linalg.eigh(M)\n    return lam, Q, ny - h")],
       ["test_mirror_rows.py::test_the_body_solve_is_exact_and_an_even_load_needs_the_even_modes_alone"]),
    _m("the history's arrays not swapped back after an odd number of tread steps", KERNELS,
       [("        swap_window(kk_lo, n_win, nd, tu, tu1, tv, tv1, nt, nc)", "        pass")],
       ["test_tire.py::test_calls_of_an_odd_number_of_tread_steps_continue_bit_identically"]),
    _m("a copied tire shares its kernel's scratch arrays", "mjtire/tire.py",
       [("        for k in self._STATE + self._SCRATCH:", "        for k in self._STATE:")],
       ["test_mujoco_element.py::test_two_mjdata_stepped_in_two_threads_at_once_match_each_alone"],
       "harmless one at a time; two kernels at once overwrite each other's sweeps"),
    _m("a wheel's tire not reset when its MjData's time goes back", "mjtire/mujoco_element.py",
       [("        if self._t_seen is not None and t < self._t_seen:\n            self.tire.reset(t)",
         "        if False:\n            self.tire.reset(t)")],
       ["test_car.py::test_mujoco_rollout_on_two_threads_gives_each_trajectory_the_bits_of_its_own_loop"]),
    _m("the tire's load left out of the quarter car's static balance", "mjtire/vehicle.py",
       [("        force = np.array([0.0, 0.0, el.normal_load_N(d)])", "        force = np.zeros(3)")],
       ["test_vehicle.py::test_the_quarter_car_starts_in_static_equilibrium_on_its_tire"]),
    _m("a tire's friction stacks looked up without the T0 grid", "mjtire/tire.py",
       [("None if self._T_grid is None else self._T_grid.tobytes())", "None)")],
       ["test_friction.py::test_a_tires_copies_share_the_friction_stacks_it_builds_and_a_fresh_tire_builds_the_same"]),
    # -- turn slip and road surfaces ------------------------------------------------
    _m("turn slip shears the footprint instead of turning it", KERNELS,
       [("v_slip_y + omega_n * x_col", "v_slip_y - omega_n * x_col")],
       ["test_tire.py::test_a_wheel_steered_at_standstill_builds_the_bore_torque_of_a_sliding_footprint"]),
    _m("friction read from and written to the mirrored row's slot", KERNELS,
       [("                k = ka + q\n                s = column_index(q0 + q, jt, nt, nc)\n                fx = 0.0",
         "                k = ka + q\n                s = column_index(q0 + q, nt - 1 - jt, nt, nc)\n                fx = 0.0")],
       [ROWS + "test_each_tread_row_carries_its_own_friction_in_its_bottom_layer"]),
    _m("road surfaces read for the mirrored row", KERNELS,
       [("sid = surface[jt, min(", "sid = surface[surface.shape[0] - 1 - jt, min(")],
       ["test_tire.py::test_road_surfaces_switch_friction_per_column"]),
    # -- the heat ------------------------------------------------------------------
    _m("the ring's footprint cells not wrapped past its seam", THERMAL,
       [("ahead = ahead + 1 if ahead + 1 < n_cells else 0", "ahead = ahead + 1")],
       ["test_thermal.py::test_a_footprint_across_the_rings_seam_heats_as_one_away_from_it"]),
    _m("the surface out of the footprint cut off from its bulk", THERMAL,
       [("ts[i, j] = s + h * (-q_air - q_sb) / cap_s", "ts[i, j] = s + h * (-q_air) / cap_s")],
       ["test_thermal.py::test_energy_ledger_balances_while_rolling_braking_and_cooling"]),
    _m("the friction heat shared among the rows by the first row's share", THERMAL,
       [("power[i] = friction_W * share[i] if L > 0 else 0.0", "power[i] = friction_W * share[0] if L > 0 else 0.0")],
       ["test_thermal.py::test_the_heats_ring_step_is_the_rings_advance_over_the_tires_footprint"]),
    _m("the heat's footprint at its length per unit L", THERMAL,
       [("        hi[i] = hi_per_L[i] * L\n", "        hi[i] = hi_per_L[i]\n")],
       ["test_thermal.py::test_the_heats_ring_step_is_the_rings_advance_over_the_tires_footprint"]),
    _m("the heat's T0 probes at half the tire's footprint", THERMAL,
       [("    L = length_scale(call[C_LOAD], pressure_Pa, area_per_L)\n    probe_positions(",
         "    L = 0.5 * length_scale(call[C_LOAD], pressure_Pa, area_per_L)\n    probe_positions(")],
       [BINS]),
    _m("the heat's T0 bins taken with a probe out of the branches' range", THERMAL,
       [("    if worst < 0:\n        T_bin[:, :] = bins", "    if True:\n        T_bin[:, :] = bins")],
       [BINS]),
    _m("PCHIP's end slopes not kept from overshooting", "mjtire/_pchip.py",
       [("        return 3.0 * m0\n", "        return d\n")],
       ["test_friction.py::test_the_tables_pchip_is_scipys_bit_for_bit"]),
]
