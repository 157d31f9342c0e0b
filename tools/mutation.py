#!/usr/bin/env python3
"""Mutation testing with the team's own list of plausible bugs.

Each mutant is one textual change to one file of ``src/ridechaos`` (a wrong sign, a forgotten
factor, a swapped pair, a comparison off by one), the kind of bug that compiles, runs and gives
plausible numbers. For each, the repository is copied, the change applied, and the test suite
run against the copy; a mutant is *killed* when a test fails, *survived* when the suite passes.
Every mutant must be killed; ``docs/testing.md`` lists them and the test that kills each.

    python tools/mutation.py                 # every mutant, the default test selection
    python tools/mutation.py --list          # the list, nothing run
    python tools/mutation.py --only M03 M17  # some of them
    python tools/mutation.py --full          # the whole default suite for each (slow)

Numba caches compiled kernels by source file, but does not notice an edit to a function
inlined from another module. So a mutant of a file with Numba kernels runs with an empty cache;
mutants of pure-Python files share one cache, warmed by the unmutated copy (the copy keeps the
files' modification times, so the cache is valid for every file the mutant leaves alone).
Exit status: 0 when every mutant is killed, 1 when one survived, 2 on a bad list or option.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PKG = "src/ridechaos"

# The default selection: the tests that guard physics and conclusions, fastest first; -x stops
# at the first failure, so a killed mutant costs little.
DEFAULT_TESTS = [
    "tests/test_physics.py", "tests/test_classifier.py", "tests/test_model.py",
    "tests/test_documented.py", "tests/test_road_speed.py", "tests/test_integrate.py",
    "tests/test_comfort.py", "tests/test_analysis.py", "tests/test_orbits.py",
    "tests/test_tangent.py", "tests/test_cli.py", "tests/test_cli_analysis.py",
    "tests/test_cli_edges.py", "tests/test_config.py", "tests/test_roads.py",
    "tests/test_vehicle.py", "tests/test_plan.py", "tests/test_basins.py",
    "tests/test_explore_units.py", "tests/test_nonsmooth_orbits.py", "tests/test_normal_form.py",
    "tests/test_maps.py", "tests/test_plan_optimal.py",
]  # fmt: skip


@dataclass(frozen=True)
class Mutant:
    id: str
    area: str
    path: str  # relative to src/ridechaos
    old: str
    new: str
    bug: str


MUTANTS = [
    # -- model: the equations ------------------------------------------------------------------
    Mutant("M01", "model", "model/_equations.py", "uni = p[L.UNILATERAL, j] > 0.0",
           "uni = False", "tyres pull as well as push (no lift-off)"),
    Mutant("M02", "model", "model/_equations.py",
           "c_f = c_fu if dd_f > 0.0 else c_fd",
           "c_f = c_fd if dd_f > 0.0 else c_fu",
           "front damper's rebound and compression rates swapped"),
    Mutant("M03", "model", "model/_equations.py",
           "c_r = c_ru if dd_r > 0.0 else c_rd",
           "c_r = c_fu if dd_r > 0.0 else c_rd",
           "rear damper takes the front's rebound rate (equal by default)"),
    Mutant("M04", "model", "model/_equations.py", "d_r = y0 + l_r * sth - y6",
           "d_r = y0 - l_r * sth - y6", "pitch moves the rear suspension point the wrong way"),
    Mutant("M05", "model", "model/_equations.py", "a_th = cth * (l_f * f_f - l_r * f_r)",
           "a_th = (l_f * f_f - l_r * f_r)", "pitch equation without the cos(theta) lever arm"),
    Mutant("M06", "model", "model/_equations.py",
           "pt_f = p[L.K_F1, j] * _spow(tc_f, p[L.N_F1, j], fast, 1) - p[L.C_F1, j] * ed_f",
           "pt_f = p[L.K_F1, j] * _spow(tc_f, p[L.N_F1, j], fast, 1) + p[L.C_F1, j] * ed_f",
           "front tyre damping with the wrong sign"),
    Mutant("M07", "model", "model/_equations.py", "f_f -= (p[g0, j] * y0",
           "f_f += (p[g0, j] * y0", "front active force with the wrong sign"),
    Mutant("M08", "model", "model/_equations.py", "return math.copysign(ax**n, x)",
           "return ax**n", "general power law loses the sign of the deflection"),
    Mutant("M09", "model", "model/_equations.py", "a_f = (f_f + pt_f) * p[L.INV_MF, j] - g",
           "a_f = (f_f + pt_f) * p[L.INV_MF, j]", "no gravity on the front wheel"),
    Mutant("M10", "model", "model/_params.py",
           "p[L.X_LIMIT], p[L.THETA_LIMIT] = self.x_max, self.theta_max",
           "p[L.X_LIMIT], p[L.THETA_LIMIT] = self.x_max, self.theta_max + 0.1",
           "pitch limit beyond the range where the polynomial sin/cos are exact"),
    Mutant("M11", "model", "model/_params.py", "t_f = ((w_f + self.m_f * self.g) / self.k_f1)",
           "t_f = ((w_f) / self.k_f1)", "front tyre preload forgets the wheel's own weight"),
    Mutant("M12", "model", "model/_params.py",
           "return self.m_b * self.g * self.l_r / wb, self.m_b * self.g * self.l_f / wb",
           "return self.m_b * self.g * self.l_f / wb, self.m_b * self.g * self.l_r / wb",
           "static axle loads swapped front / rear"),
    # -- road ----------------------------------------------------------------------------------
    Mutant("M13", "road", "road/_humps.py", "kr, z0, slope, s0 = piece(mid - wheelbase)",
           "kr, z0, slope, s0 = piece(mid + wheelbase)",
           "constant-speed table: rear axle leads the front (the paper's t + dt)"),
    Mutant("M14", "road", "road/_humps.py", "        lo = start + j * ds",
           "        lo = j * ds", "constant-speed table ignores the start position"),
    Mutant("M15", "road", "integrate/_strobe.py", "    if nh >= 0 and m >= nh:",
           "    if nh >= 0 and m > nh:", "constant-speed kernel: one hump too many"),
    Mutant("M16", "road", "road/_pieces.py", "        return h, -h / a, base + s1 - a",
           "        return h, -h / a, base + s1", "falling ramp starts at the wrong place"),
    # -- integrate -----------------------------------------------------------------------------
    Mutant("M17", "integrate", "model/_equations.py",
           "y1 + h6 * (a1 + 2.0 * (a2 + a3) + a4),\n        y2 + h6 * (y3 + 2.0 * (u3 + w3) + q3),"
           "\n        y3 + h6 * (b1 + 2.0 * (b2 + b3) + b4),\n        y4 + h6 * (y5 + 2.0 * (u5 + w5)"
           " + q5),\n        y5 + h6 * (c1 + 2.0 * (c2 + c3) + c4),\n        y6 + h6 * (y7 + 2.0 * "
           "(u7 + w7) + q7),\n        y7 + h6 * (d1 + 2.0 * (d2 + d3) + d4),\n    )",
           "y1 + h6 * (a1 + 2.0 * a2 + a3 + a4) * 1.0,\n        y2 + h6 * (y3 + 2.0 * (u3 + w3) + "
           "q3),\n        y3 + h6 * (b1 + 2.0 * (b2 + b3) + b4),\n        y4 + h6 * (y5 + 2.0 * "
           "(u5 + w5) + q5),\n        y5 + h6 * (c1 + 2.0 * (c2 + c3) + c4),\n        y6 + h6 * "
           "(y7 + 2.0 * (u7 + w7) + q7),\n        y7 + h6 * (d1 + 2.0 * (d2 + d3) + d4),\n    )",
           "RK4 weights wrong in one component (of rk4_step)"),
    Mutant("M18", "integrate", "integrate/_path.py", "            cr += wheelbase",
           "            cr += 0.0", "variable-speed path splits rear steps at the wrong place"),
    # -- analysis ------------------------------------------------------------------------------
    Mutant("M19", "analysis", "analysis/_bifurcation.py",
           "period_s = road.period / np.atleast_1d(", "period_s = 1.0 / np.atleast_1d(",
           "Lyapunov time base T = 1/v instead of L_p/v"),
    Mutant("M20", "analysis", "analysis/_classify.py", "    if lle > band:",
           "    if lle > band and period == 0:", "a periodic-looking section overrides chaos"),
    Mutant("M21", "analysis", "analysis/_classify.py",
           "band = max(th.z * (stderr if np.isfinite(stderr) else np.inf), floor)",
           "band = min(th.z * (stderr if np.isfinite(stderr) else np.inf), floor)",
           "exponent band takes the smaller of uncertainty and floor"),
    Mutant("M22", "analysis", "analysis/_classify.py", "    converged = drift < th.tol",
           "    converged = True", "section drift ignored: a ringing transient passes as periodic"),
    Mutant("M23", "analysis", "analysis/_classify.py", "    running = np.cumsum(ls, axis=1) / elapsed",
           "    running = np.cumsum(ls, axis=1) / elapsed[:, -1:]",
           "running exponent divided by the whole record's time"),
    # -- comfort -------------------------------------------------------------------------------
    Mutant("M24", "comfort", "comfort/_ride.py", 'windows.sort(key=lambda w: w["a_v_mean"])',
           'windows.sort(key=lambda w: -w["a_v_mean"])', "advice windows ranked worst first"),
    Mutant("M25", "comfort", "comfort/_ride.py", "lift = np.mean(load <= 0.0, axis=0)",
           "lift = np.mean(load < 0.0, axis=0)", "lift-off counted only where the load is negative"),
    Mutant("M26", "comfort", "comfort/_iso2631.py", "return float((np.sum(aw**4) / fs) ** 0.25)",
           "return float((np.sum(aw**2) / fs) ** 0.5)", "VDV computed as an r.m.s. dose"),
    # -- cli -----------------------------------------------------------------------------------
    Mutant("M27", "cli", "cli/_main.py",
           "        click.echo(f\"ridechaos: error: {text}\", err=True)\n        return 2",
           "        click.echo(f\"ridechaos: error: {text}\", err=True)\n        return 1",
           "bad values exit 1 instead of 2"),
    # -- orbits ----------------------------------------------------------------------------------
    Mutant("M29", "orbits", "analysis/_splitmap.py",
           "        return m + h / 6.0 * (dk1 + 2 * dk2 + 2 * dk3 + dk4), tr",
           "        return m + h / 6.0 * (dk1 + dk2 + 2 * dk3 + dk4), tr",
           "tangent of the RK4 map with a wrong stage weight"),
    Mutant("M30", "orbits", "integrate/_jacobian.py",
           "jr[1, 2] += -sth * (l_f * f_f - l_r * f_r) * inv_j",
           "jr[1, 2] += sth * (l_f * f_f - l_r * f_r) * inv_j",
           "half-car Jacobian: the pitch lever's derivative with the wrong sign"),
    Mutant("M31", "orbits", "analysis/_orbits.py", "fold = float(np.real(np.prod(1.0 - mu)))",
           "fold = float(np.real(np.prod(1.0 + mu)))", "fold test function looks for mu = -1"),
    Mutant("M32", "road", "road/_pieces.py",
           "return zs[i], (zs[i + 1] - zs[i]) / (xs[i + 1] - xs[i]), xs[i]",
           "return zs[i], (zs[i + 1] - zs[i]) / (xs[i + 1] - xs[i]), xs[i + 1]",
           "profile road: the piece measured from its end knot"),
    Mutant("M33", "road", "road/_pieces.py", "j = np.searchsorted(xs, s + tol, side=\"right\")",
           "j = np.searchsorted(xs, s + tol, side=\"right\") + 1",
           "profile road: every other knot skipped as a corner"),
    Mutant("M34", "road", "road/_shapes.py", "amp = np.sqrt(2.0 * var)", "amp = np.sqrt(var)",
           "ISO 8608: a cosine's amplitude from its variance without the factor 2"),
    Mutant("M35", "road", "road/_envelope.py",
           "cam = np.sqrt(np.maximum(radius**2 - xi**2, 0.0)) - radius",
           "cam = np.sqrt(np.maximum(radius**2 - 2 * xi**2, 0.0)) - radius",
           "rigid disc drawn as an ellipse of half the length"),
    Mutant("M36", "comfort", "comfort/_iso2631.py", "return float(np.sqrt(np.max(c[k:] - c[:-k]) / k))",
           "return float(np.sqrt(np.max(c[k:] - c[:-k]) / (k + 1)))",
           "MTVV's running mean divided by one sample too many"),
    Mutant("M37", "model", "model/_equations.py", "        return _stop_table(p, j, over_r)",
           "        return -_stop_table(p, j, over_r)", "rebound stop pushes instead of pulling"),
    Mutant("M38", "model", "model/_params.py", "m = PchipInterpolator(x, f).derivative()(x)",
           "m = np.gradient(f, x)", "stop table by central differences (overshoots, not monotone)"),
    Mutant("M39", "cli", "cli/_options.py", "        if given(fld.name) or name == \"paper\":",
           "        if True:", "--vehicle preset overridden by the paper's flag defaults"),
    Mutant("M40", "integrate", "integrate/_path.py", "if act and _stop_crossed(p, y, r):",
           "if False and _stop_crossed(p, y, r):", "steps not split where a stop engages"),
    Mutant("M41", "plan", "plan/_planner.py",
           "        ok &= np.abs(vj**2 - vi**2) / (2 * ds[k]) <= a_max * (1 + 1e-9)\n",
           "", "planner ignores the acceleration limit between stretches"),
    Mutant("M42", "plan", "plan/_planner.py", "    tau = 2 * a_max / jerk_max",
           "    tau = a_max / jerk_max", "jerk smoothing over half the window it needs"),
    Mutant("M43", "orbits", "integrate/_jacobian.py", "        ks_f += stop_stiffness(p, j, d_f)",
           "        ks_f += 0.0 * stop_stiffness(p, j, d_f)",
           "orbit Jacobian without the front stop's stiffness"),
    Mutant("M44", "analysis", "analysis/_basins.py",
           "    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den",
           "    half = z * math.sqrt(p * (1 - p) / n) / den", "basin fractions' interval: the "
           "plain Wald width in the Wilson centre"),
    Mutant("M45", "analysis", "analysis/_lyapunov.py",
           "            if np.isfinite(est[k]) and err[k] < rel * abs(est[k]):",
           "            if np.isfinite(est[k]) and err[k] < rel:",
           "extended exponent: absolute instead of relative convergence"),
    Mutant("M46", "analysis", "analysis/_bifurcation.py",
           "        parts.append(run_strobe(v[:n_ok], vehicle, shifted, one_period,",
           "        parts.append(run_strobe(v[:n_ok], vehicle, road, one_period,",
           "quasi-static reading: the orbit started before the rear axle is on the humps"),
    Mutant("M47", "analysis", "analysis/_bifurcation.py",
           "            if not maxmod[i] < 1.0:", "            if not maxmod[i] < 1.5:",
           "quasi-static reading rides on an orbit that lost stability"),
    Mutant("M48", "analysis", "analysis/_switching.py", "    e = np.real(vecs[:, k])",
           "    e = np.real(vecs[:, 1 - k])",
           "branch switching along the other multiplier's eigenvector"),
    Mutant("M49", "analysis", "analysis/_curves.py",
           "        return rk4_map_with_tangent(family(p, q), y, 0.0, period_of(p, q), steps, "
           "n)[:2]",
           "        return rk4_map_with_tangent(family(p, q), y, 0.0, period_of(p, start), steps, "
           "n)[:2]",
           "two-parameter continuation: the forcing period frozen at the start"),
    Mutant("M50", "analysis", "analysis/_halfcar_orbits.py",
           "        if parameter == \"hump-height\":\n            hm = base.with_hump_height(p)\n"
           "        else:\n            hm = HalfCarMap(",
           "        if parameter == \"hump-height\":\n            hm = base\n"
           "        else:\n            hm = HalfCarMap(",
           "half-car bifurcation curve: the hump height not passed to the map"),
    Mutant("M51", "orbits", "integrate/_tangent.py", "                if split and nsw < MAX_SPLITS:",
           "                if False and split and nsw < MAX_SPLITS:",
           "orbit kernel: steps not cut at the switching instants"),
    Mutant("M52", "orbits", "integrate/_tangent.py",
           "                                tt[q, cc] += da[q] * r_prev[cc]",
           "                                tt[q, cc] += 0.0 * da[q] * r_prev[cc]",
           "tangent through a crossing: the next sub-step's moving start left out (no saltation)"),
    Mutant("M53", "orbits", "integrate/_tangent.py",
           "t4 = _stage_side(p, i, fast, act, ys, zfb, zfd, zrb, zrd, to, jr, k4, d4, -eps, yn)[4]",
           "t4 = _stage_side(p, i, fast, act, ys, zfb, zfd, zrb, zrd, to, jr, k4, d4, eps, yn)[4]",
           "the last stage before a switch seen from the far side"),
    Mutant("M54", "analysis", "analysis/_bifurcation.py",
           "hmap = HalfCarMap(vehicle, road, numerics, split=False)",
           "hmap = HalfCarMap(vehicle, road, numerics, split=True)",
           "quasi-static reading: the orbit of another map than the one simulated"),
    Mutant("M55", "orbits", "analysis/_orbits.py", "        if ev == ev_a:\n            lo, lo_x",
           "        if ev != ev_a:\n            lo, lo_x",
           "grazing bisection keeps the wrong half"),
    Mutant("M56", "orbits", "integrate/_switches.py",
           "    if act:\n        g[6] = -d_f - p[L.STOP_JOUNCE, i]",
           "    if False:\n        g[6] = -d_f - p[L.STOP_JOUNCE, i]",
           "orbit kernel: a stop's engagement is not a switch"),
    Mutant("M57", "orbits", "analysis/_halfcar_orbits.py",
           "ev_2n, events_2n = _halfcar_evaluators(parameter, vehicle, road, numerics, speed, 2 * n)",
           "ev_2n, events_2n = _halfcar_evaluators(parameter, vehicle, road, numerics, speed, n)",
           "half-car branch switching continues the period-n map"),
    Mutant("M58", "integrate", "integrate/_strobe.py",
           "                    m = n + 1 - first[w, j]",
           "                    m = n + 1 - first[0, j]",
           "several transients in one run: every window's exponents from the first window's periods"),
    Mutant("M59", "analysis", "analysis/_bifurcation.py",
           "        y0 = np.where(ok[:, None], part[1], 0.0)",
           "        y0 = np.where(ok[:, None], part[1][::-1], 0.0)",
           "sequential chains in lockstep: each chain continues from the other's state"),
    Mutant("M60", "analysis", "integrate/_strobe.py", "    nl = SPECTRUM_LANES\n", "    nl = 8\n",
           "Lyapunov spectrum: the last shadow lane is never advanced"),
    Mutant("M61", "integrate", "integrate/_strobe.py",
           "    return i // 2 if i % 2 == 0 else n - 1 - i // 2\n", "    return i // 2\n",
           "constant-speed kernel: blocks paired wrong, some run twice and some never"),
    Mutant("M62", "orbits", "analysis/_halfcar_orbits.py",
           "                    r[key][idx[ok]] = val[ok]\n", "                    pass\n",
           "orbit refinement: the finer map's orbit computed and then dropped"),
    Mutant("M63", "integrate", "model/_equations.py",
           "        v1 + h6 * (va1 + 2.0 * (va2 + va3) + va4),\n",
           "        v1 + h6 * (va1 + 2.0 * va2 + va3 + va4) * 1.0,\n",
           "Lyapunov tangent: RK4 weights wrong in one component of the tangent step"),
    Mutant("M64", "integrate", "model/_equations.py",
           "    vp_f = vp_f if on_f else 0.0\n", "    vp_f = vp_f\n",
           "Lyapunov tangent: a lifted front tyre keeps its stiffness in the tangent"),
    Mutant("M65", "integrate", "integrate/_strobe.py", "                if lyap:\n",
           "                if False:\n",
           "common-path kernel: the Lyapunov tangent is never advanced"),
    Mutant("M66", "integrate", "integrate/_api.py",
           "            None if fast and not act else True)",
           "            None)",
           "every vehicle runs the common path: other exponents, stops and active forces ignored"),
    Mutant("M28", "cli", "cli/_simulate.py", "        v = kmh_to_ms(speed)\n        # the arrays",
           "        v = speed\n        # the arrays", "simulate takes km/h for m/s"),
    Mutant("M67", "explore", "explore/_compute.py",
           "    span = max(1.1 * spread, MIN_SPAN_TOLERANCES * tolerance)\n",
           "    span = 1.1 * spread\n",
           "explorer: the Poincaré map autoscales to rounding noise again"),
    Mutant("M68", "explore", "explore/_files.py",
           'rows.append(f"{float(x)!r},{c},{float(y)!r}")', 'rows.append(f"{x!r},{c},{y!r}")',
           "explorer: the window CSV writes np.float64(...) instead of numbers"),
    Mutant("M69", "explore", "cli/_explore.py", "            if key not in allowed:\n",
           "            if key not in allowed and False:\n",
           "explore --config: a key the explorer does not take is dropped without a word"),
    Mutant("M70", "explore", "cli/_explore.py", "    _resolve(host)\n", "",
           "explore --host: an unresolvable name reaches the socket calls"),
    Mutant("M71", "explore", "explore/_compute.py",
           "    return max(d for d in range(1, max(1, n // samples_per_period) + 1) if n % d == 0)\n",
           "    return n // samples_per_period if n % samples_per_period == 0 else 1\n",
           "explorer: steps per period not a multiple of 32 keep every step (no thinning)"),
    Mutant("M72", "cli", "reproduce/_speed.py",
           'exponents=(e["lle"][:1], e["uncertainty"][:1]))', "exponents=None)",
           "analyze reports and cites the short record's exponent beside an extended one"),
    Mutant("M73", "cli", "cli/_common.py", "    if not count <= max_points:\n",
           "    if False:\n", "a speed grid of any size is allocated before it is checked"),
    Mutant("M74", "road", "road/_shapes.py",
           "    if not (math.isfinite(spacing) and spacing > 0):  # one hump",
           "    if False:  # one hump", "one hump accepts a negative or zero spacing"),
    Mutant("M75", "cli", "cli/_options.py",
           "                kwargs[param.name] = converted\n",
           "                kwargs[param.name] = converted if table in MODEL_TABLES else "
           "kwargs[param.name]\n",
           "config: a command's own table is read and its values dropped (plan's v_min, ds)"),
    Mutant("M76", "cli", "cli/_options.py",
           '                refuse(f"{what}{hint}; allowed in [{table}]: {\', \'.join(keys)}")\n',
           "                continue\n", "config: an unknown or misplaced key is ignored in silence"),
    Mutant("M77", "cli", "cli/_options.py",
           'if src is None or src.name != "COMMANDLINE":  # a flag',
           "if True:  # a flag", "config: the file's value wins over a flag on the command line"),
    Mutant("M78", "orbits", "analysis/_splitmap.py", "            m = m_fixed + np.outer(b, dhs)\n",
           "            m = m_fixed\n",
           "generic tangent: the crossing time's dependence on the state dropped (first-order "
           "multipliers where a stage falls beyond a kink)"),
    Mutant("M79", "orbits", "analysis/_splitmap.py",
           "                m = ry @ m + np.outer(rt, tau)\n", "                m = m + 0.0 * ry\n",
           "impact: the tangent crosses the reset without its derivative"),
    Mutant("M80", "orbits", "analysis/_normal_form.py", "        sign = 1.0\n",
           "        sign = -1.0\n", "criticality: a period doubling's sign convention reversed"),
    Mutant("M81", "orbits", "analysis/_normal_form.py",
           "        d = np.exp(-1j * theta) / 2 * (t1 + t2 + t3)\n",
           "        d = np.exp(-1j * theta) / 2 * (t1 + t2)\n",
           "criticality: the torus coefficient loses its B(qbar, (e^2itheta - A)^-1 B(q, q)) term"),
    Mutant("M82", "orbits", "analysis/_splitmap.py", "            counts[k] += 1\n",
           "            pass\n", "generic orbits: crossings never counted, no event signature"),
    Mutant("M83", "orbits", "analysis/_splitmap.py",
           "            earlier = [j for j in _crossed(g0, gs, n_sw, entered) if j != k]\n",
           "            earlier = []\n",
           "split map: a surface crossed before the step's first located crossing is missed"),
    Mutant("M84", "orbits", "analysis/_splitmap.py",
           "                near = [j for j in near if _may_reach(g0[j], gm[j], g1[j])]\n",
           "                near = []\n",
           "split map: an impact within one step (no sign change at its ends) is missed"),
    Mutant("M85", "orbits", "analysis/_splitmap.py",
           "    tr4 = (np.trace(j4) if on_switch[1] is None\n",
           "    tr4 = (np.trace(j4) if True\n",
           "Liouville quadrature: a stage beyond a kink brings the far side's trace"),
    # -- av: bump crossing speeds --------------------------------------------------------------
    Mutant("M90", "av", "av/_bumps.py", "    out.sort(key=lambda f: -f[\"excess\"])\n", "",
           "binding constraint: the first one checked, not the most broken one"),
    Mutant("M91", "av", "av/_autoware.py",
           "w = np.clip((h - params.min_height) / (params.max_height - params.min_height), 0.0, 1.0)",
           "w = (h - params.min_height) / (params.max_height - params.min_height)",
           "Autoware's line not clamped outside its heights"),
    Mutant("M92", "av", "av/_autoware.py", "res.x if res.fun <= best[0] else",
           "res.x if False else", "Autoware fit: breakpoints never refined beyond the data's heights"),
    Mutant("M93", "av", "av/_bumps.py", "        queue.append(coarse)\n",
           "        queue.append(coarse[::-1])\n",
           "crossing-speed scan from the lowest speed up: the top of the first admissible run, "
           "not the highest admissible speed of a non-interval set"),
    Mutant("M94", "av", "av/_bumps.py", "cap = min(cap, it[\"speed_limit_kmh\"])", "cap = cap",
           "a bump's speed limit ignored"),
    Mutant("M86", "maps", "maps/_geometry.py",
           "            s0, s1 = s[i] + ta * seg, s[i] + tb * seg\n",
           "            s0, s1 = s[i], s[i] + tb * seg\n",
           "bump on a lanelet: the entry taken at the start of its centreline segment"),
    Mutant("M87", "maps", "maps/_projection.py",
           "- math.sin(p) * math.sin(q) * d[1] + math.cos(p) * d[2]",
           "- math.sin(p) * math.sin(q) * d[1] + d[2]",
           "lat/lon projection: north loses the cos(latitude) of its polar-axis term"),
    Mutant("M88", "maps", "maps/_lanelet.py",
           "        first = [k for k in range(len(ids)) if n_pred[k] == 0]\n",
           "        first = [k for k in range(len(ids)) if k not in successor]\n",
           "lanelet chain: started from the lanelet with no successor, not the one with no predecessor"),
    Mutant("M89", "maps", "maps/_write.py",
           "    if re.search(key, body):\n",
           "    if False:\n",
           "map with speeds: a second slow_down_speed tag added beside an existing one"),
    Mutant("M104", "maps", "maps/_route.py",
           '"route_s_m": float(s0[k] + b.s_m)', '"route_s_m": float(b.s_m)',
           "route: a bump placed by its lanelet's coordinate, not the route's"),
    # -- av: the stacks' bump rules, and the motion sickness dose ----------------------------
    Mutant("M100", "comfort", "comfort/_iso2631.py",
           '"Wf": (0.08, 0.63, np.inf, 0.25, 0.86,', '"Wf": (0.08, 0.63, np.inf, 0.5, 0.86,',
           "Wf: the acceleration-velocity transition at 0.5 Hz, not 0.25 Hz"),
    Mutant("M101", "av", "av/_compare.py", "        z0 = b.start - st.margin_before\n",
           "        z0 = b.start\n", "stack zones: the margin before the bump dropped"),
    Mutant("M102", "av", "av/_compare.py", "    half = 0.5 * (1.0 / j1 + 1.0 / j2)\n",
           "    j1 = j2 = 1e6\n    half = 0.5 * (1.0 / j1 + 1.0 / j2)\n",
           "stack profile: the jerk limit ignored in the S-curve (acceleration steps)"),
    Mutant("M103", "comfort", "comfort/_iso2631.py",
           "aw = np.fft.irfft(np.fft.rfft(a, n=n) * weighting(f, \"Wf\"), n=n)",
           "aw = np.fft.irfft(np.fft.rfft(a, n=n), n=n)",
           "MSDV of a padded record without the Wf weighting"),
    Mutant("M95", "plan", "plan/_planner.py",
           "    hist = simulate_history(prof, vehicle, road, Numerics(), decimate=1)\n",
           "    hist = simulate_history(prof, vehicle, road, Numerics(), decimate=2)\n",
           "final check decimated again: a constraint touched between recorded steps passes"),
    Mutant("M96", "plan", "plan/_planner.py",
           "        got = refine_plan(road, vehicle, limits, t, vs, time_weight, v0,\n",
           "        got = None and refine_plan(road, vehicle, limits, t, vs, time_weight, v0,\n",
           "planner: the refinement on the real pass skipped (the coarse grid's plan returned)"),
    Mutant("M97", "cli", "cli/_plan.py",
           '    for name, c in fin["constraints"].items():\n',
           '    for name, c in list(fin["constraints"].items())[:-1]:\n',
           "plan --evaluate: one constraint left out of the report"),
    Mutant("M98", "cli", "cli/_plan.py",
           "                w.writerow([repr(float(tt)), repr(float(vv))])\n",
           '                w.writerow([f"{tt:.6g}", f"{vv:.6g}"])\n',
           "speed_table.csv rounded to 6 digits: re-driven, it gives another J"),
    Mutant("M99", "plan", "plan/_compare.py",
           "    v0 = None if v_start is None else kmh_to_ms(v_start)\n", "    v0 = None\n",
           "comparison: the constant-speed rows ignore --v-start"),
    Mutant("M105", "maps", "cli/_plan.py", 'route, res["t"], res["v"], s=res["s"], a=res["a_x"])))',
           'route, res["t"], res["v"], s=None, a=res["a_x"])))',
           "plan --map: the trajectory's positions integrated again instead of the plan's own"),
]  # fmt: skip


def _ignore(_dir, names):
    skip = {"__pycache__", ".git", ".ci-venv", "ridechaos-out", ".pytest_cache", ".hypothesis",
            "build", "dist", ".nbcache"}  # fmt: skip
    return [n for n in names if n in skip or n.endswith(".egg-info")]


def _copy_repo(dest: Path, source: Path = ROOT) -> None:
    if dest.exists():
        shutil.rmtree(dest)
    shutil.copytree(source, dest, ignore=_ignore, copy_function=shutil.copy2)


def _apply(work: Path, m: Mutant) -> None:
    f = work / PKG / m.path
    text = f.read_text()
    n = text.count(m.old)
    if n != 1:
        raise SystemExit(f"mutation.py: mutant {m.id} does not apply: its text occurs {n} times "
                         f"in {PKG}/{m.path} (update the list)")  # fmt: skip
    f.write_text(text.replace(m.old, m.new))


def _has_kernels(work: Path, m: Mutant) -> bool:
    return "nb.njit" in (work / PKG / m.path).read_text()


def _run(work: Path, tests: list[str], cache: Path, extra: list[str],
         timeout: float | None = None) -> tuple[int, str]:  # fmt: skip
    """Run pytest on the copy; ``(-1, output)`` when it ran past ``timeout`` (a mutant that
    makes the code loop for ever is killed by the time limit, as mutmut does)."""
    env = dict(os.environ, PYTHONPATH=str(work / "src"), NUMBA_CACHE_DIR=str(cache),
               PYTHONDONTWRITEBYTECODE="1")  # fmt: skip
    cmd = [sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider", *extra, *tests]
    proc = subprocess.Popen(cmd, cwd=work, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, start_new_session=True)  # fmt: skip
    try:
        out, _ = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, 9)
        out, _ = proc.communicate()
        return -1, out or ""
    return proc.returncode, out


def _check_import(work: Path, cache: Path) -> None:
    env = dict(os.environ, PYTHONPATH=str(work / "src"), NUMBA_CACHE_DIR=str(cache))
    out = subprocess.run([sys.executable, "-c", "import ridechaos; print(ridechaos.__file__)"],
                         cwd=work, env=env, capture_output=True, text=True)  # fmt: skip
    if not out.stdout.strip().startswith(str(work)):
        raise SystemExit("mutation.py: the copy's ridechaos is not the one imported "
                         f"({out.stdout.strip() or out.stderr.strip()})")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--list", action="store_true", help="print the mutants and exit")
    ap.add_argument("--check", action="store_true",
                    help="check that every mutant still applies to the source, run nothing")
    ap.add_argument("--only", nargs="+", metavar="ID", help="run only these mutants")
    ap.add_argument("--full", action="store_true", help="run the whole default suite per mutant")
    ap.add_argument("--tests", nargs="+", help="test paths to run instead of the default selection")
    ap.add_argument("--workdir", type=Path, help="where the copies go (default: a temp folder)")
    ap.add_argument("--timeout", type=float, default=None,
                    help="seconds a mutant's run may take (default: 3 x the unmutated run + 120)")
    args = ap.parse_args(argv)
    ids = [m.id for m in MUTANTS]
    assert len(set(ids)) == len(ids), "duplicate mutant ids"
    chosen = MUTANTS
    if args.only:
        unknown = sorted(set(args.only) - set(ids))
        if unknown:
            print(f"mutation.py: unknown mutant(s) {', '.join(unknown)}; known: {ids[0]}..{ids[-1]}",
                  file=sys.stderr)  # fmt: skip
            return 2
        chosen = [m for m in MUTANTS if m.id in args.only]
    if args.check:
        bad = [f"{m.id} ({PKG}/{m.path}: found {(ROOT / PKG / m.path).read_text().count(m.old)}x)"
               for m in chosen if (ROOT / PKG / m.path).read_text().count(m.old) != 1]
        if bad:
            print("mutation.py: these mutants no longer apply: " + ", ".join(bad), file=sys.stderr)
            return 2
        print(f"all {len(chosen)} mutants apply")
        return 0
    if args.list:
        for m in chosen:
            print(f"{m.id}  {m.area:9s}  {m.path:26s}  {m.bug}")
        return 0
    tests = ["tests"] if args.full else (args.tests or DEFAULT_TESTS)
    base = args.workdir or Path(tempfile.mkdtemp(prefix="ridechaos-mutation-"))
    base.mkdir(parents=True, exist_ok=True)
    work, shared, pristine = base / "work", base / "cache-shared", base / "pristine"
    # one snapshot of the tree at the start: edits made while the run goes on do not leak in
    _copy_repo(pristine)
    # the unmutated copy must pass, or every mutant would look killed
    _copy_repo(work, pristine)
    _check_import(work, shared)
    t0 = time.perf_counter()
    rc, out = _run(work, tests, shared, [])
    if rc != 0:
        print(out[-3000:])
        print("mutation.py: the unmutated copy fails its tests; fix that first", file=sys.stderr)
        return 2
    base_time = time.perf_counter() - t0
    limit = args.timeout or 3 * base_time + 120
    print(f"baseline: tests pass on the unmutated copy ({base_time:.0f} s); "
          f"a mutant may take {limit:.0f} s", flush=True)  # fmt: skip
    survived = []
    for m in chosen:
        _copy_repo(work, pristine)
        _apply(work, m)
        cache = shared
        if _has_kernels(work, m):
            cache = base / f"cache-{m.id}"
            shutil.rmtree(cache, ignore_errors=True)
        t0 = time.perf_counter()
        rc, out = _run(work, tests, cache, [], timeout=limit)
        dt = time.perf_counter() - t0
        if cache is not shared:
            shutil.rmtree(cache, ignore_errors=True)
        failed = re.findall(r"^(?:FAILED|ERROR) (\S+)", out, flags=re.M)
        if rc == 0:
            verdict = "SURVIVED"
            survived.append(m.id)
        elif rc == 5:
            verdict = "NO TESTS"
            survived.append(m.id)
        elif rc == -1:
            verdict = "killed"
            failed = [f"the time limit ({limit:.0f} s): the mutant makes the code hang"]
        else:
            verdict = "killed"
        by = failed[0] if failed else ""
        print(f"{m.id}  {verdict:8s}  {dt:5.0f} s  {m.bug}" + (f"\n      by {by}" if by else ""),
              flush=True)  # fmt: skip
    print(f"\n{len(chosen) - len(survived)} of {len(chosen)} killed"
          + (f"; survived: {', '.join(survived)}" if survived else ""))  # fmt: skip
    if not args.workdir:
        shutil.rmtree(base, ignore_errors=True)
    return 1 if survived else 0


if __name__ == "__main__":
    sys.exit(main())
