"""The fastest constant speed at which a vehicle may cross each bump of a map.

For every bump, the answer is the highest speed of a grid (``resolution_kmh``, from the bump's
cap down to ``v_min_kmh``) at which every constraint holds over the whole pass: the car
approaching at that constant speed from rest on flat road, both axles crossing, and the
settling after (the pass ``ridechaos ride`` makes over the same bump, ``bump_road``). The
constraints are the planner's (``ridechaos.plan.PlanLimits``: peak vertical body acceleration,
tyre load above a fraction of its static value, no bump/rebound stop contact) and a shock
comfort limit at the seat, the ISO 2631-1 MTVV (``docs/av-stacks.md``).

The admissible speeds need not form an interval (over a short hump the body's acceleration can
fall as the speed rises: the wheels swallow the hump before the body follows), so the grid is
scanned from the cap downwards, a block of speeds at a time for every bump at once, and the
first admissible speed met is the answer; no bisection, which assumes an interval.

Two stages, both the real nonlinear model on the RK4 path of ``ride`` (steps split at every
knot, the same step and sample rate):

1. **Search**: one batched call per block of speeds over all bumps (``roads_kernel``). A pass
   starts 1 m before the hump (the car at rest on flat road: ``ride``'s run-in adds nothing but
   rest) and ends ``settle`` s after the rear axle has left the hump.
2. **The whole pass** at the speed found and the next grid speed up, batched as well: ``ride``'s
   own road (20 m run-in, 30 m run-out, ``settle`` s more), its run-in at rest written as rest
   instead of integrated, then ``ride``'s measures (``pass_measures``). These give the reported
   figures and the binding constraint; where they disagree with the search (a constraint
   reached in the long run-out), the whole pass decides and the scan goes on.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ridechaos.model import Vehicle
from ridechaos.plan._planner import PlanLimits
from ridechaos.units import kmh_to_ms, ms_to_kmh

_PLAN = PlanLimits()

# ISO 2631-1:1997 Annex C: "uncomfortable" starts at 0.8 m/s^2 (0.8-1.6); the limit is applied to
# the worst 1 s running r.m.s. (MTVV, clause 6.3.1) of the seat's Wk-weighted acceleration
MTVV_LIMIT = 0.8

# where a search pass starts: this far before the hump, the car at rest on flat road (m)
LEAD = 1.0

# the figures (names of ``ride --json``) the constraints read
CONSTRAINTS = ("peak_body_acceleration_g", "min_load_ratio_front", "min_load_ratio_rear",
               "travel_share_front", "travel_share_rear", "mtvv_seat")  # fmt: skip

# the search's pass: its end after the rear axle leaves the hump (s; the MTVV's window is 1 s)
# and the hump's sampling (m; a crest's interpolation error dx^2 |z''| / 8, 2 micrometres for
# a UK round-top hump); the whole pass of ``ride`` decides each answer
SEARCH_SETTLE = 1.0
SEARCH_DX = 0.02

# samples held at once by one kernel call (x 8 states x 8 bytes)
_MAX_SAMPLES = 3_000_000


@dataclass(frozen=True)
class BumpSpec:
    """One bump: an identifier, its height and length (m), a hump shape of the road library
    (``ridechaos.road.SHAPES``) and optionally the speed limit over it (km/h). Any object with
    these attributes serves (a map reader's bump record)."""

    id: str
    height_m: float
    length_m: float
    shape: str
    speed_limit_kmh: float | None = None


@dataclass(frozen=True)
class CrossingLimits:
    """What a crossing must respect.

    Parameters
    ----------
    v_max_kmh : float
        The overall cap on a crossing speed (km/h), default 50 (an urban speed limit); a bump's
        own ``speed_limit_kmh`` lowers it.
    v_min_kmh : float
        The lowest speed the scan goes down to (km/h), default 2.
    peak_accel_g, min_load_ratio, allow_stops
        The planner's constraints and defaults (``ridechaos.plan.PlanLimits``): the peak
        vertical body acceleration (0.5 g), the smallest tyre load as a fraction of the static
        one (0: no lift-off; the load must stay above it), bump/rebound stop contact (refused).
    max_mtvv : float
        Largest MTVV at the seat (m/s^2), default 0.8 (ISO 2631-1 Annex C, the lower edge of
        "uncomfortable"): no 1 s of the pass may reach it.
    seat_offset, settle, record_rate
        As ``ridechaos ride``: the seat 0.4 m ahead of the centre of mass, 2 s driven after the
        rear axle leaves the road, 500 samples per second.
    """

    v_max_kmh: float = 50.0
    v_min_kmh: float = 2.0
    peak_accel_g: float = _PLAN.peak_accel_g
    min_load_ratio: float = _PLAN.min_load_ratio
    allow_stops: bool = _PLAN.allow_stops
    max_mtvv: float = MTVV_LIMIT
    seat_offset: float = 0.4
    settle: float = 2.0
    record_rate: float = 500.0

    def __post_init__(self):
        for name in ("v_max_kmh", "v_min_kmh", "peak_accel_g", "max_mtvv", "record_rate"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {v!r}")
        if self.v_min_kmh > self.v_max_kmh:
            raise ValueError(f"v_min_kmh ({self.v_min_kmh:g}) must not exceed v_max_kmh "
                             f"({self.v_max_kmh:g})")  # fmt: skip
        if not (math.isfinite(self.min_load_ratio) and 0 <= self.min_load_ratio < 1):
            raise ValueError(f"min_load_ratio must be in [0, 1), got {self.min_load_ratio!r}")
        if not (math.isfinite(self.settle) and self.settle >= 0):
            raise ValueError(f"settle must be a finite number >= 0 s, got {self.settle!r}")
        if not math.isfinite(self.seat_offset):
            raise ValueError(f"seat_offset must be finite, got {self.seat_offset!r}")


def bump_fields(bump, index: int = 0) -> dict:
    """A bump's description, checked: ``{id, height_m, length_m, shape, speed_limit_kmh,
    slow_down_speed_kmh}``. Raises ``ValueError`` naming the bump."""
    from ridechaos.road import SHAPES, hump_shape

    bid = str(getattr(bump, "id", f"#{index}"))
    out = {"id": bid}
    for name in ("height_m", "length_m"):
        try:
            v = float(getattr(bump, name))
        except (AttributeError, TypeError, ValueError):
            raise ValueError(f"bump {bid!r}: {name} must be a number, got "
                             f"{getattr(bump, name, None)!r}") from None  # fmt: skip
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"bump {bid!r}: {name} must be a finite number > 0, got {v!r}")
        out[name] = v
    shape = getattr(bump, "shape", None)
    if shape not in SHAPES:
        raise ValueError(f"bump {bid!r}: unknown hump shape {shape!r}; allowed: "
                         f"{', '.join(SHAPES)}")  # fmt: skip
    out["shape"] = shape
    for name in ("speed_limit_kmh", "slow_down_speed_kmh"):
        v = getattr(bump, name, None)
        if v is not None:
            try:
                v = float(v)
            except (TypeError, ValueError):
                raise ValueError(f"bump {bid!r}: {name} must be a number, got {v!r}") from None
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"bump {bid!r}: {name} must be a finite number > 0 km/h, "
                                 f"got {v!r}")  # fmt: skip
        out[name] = v
    try:
        hump_shape(shape, out["height_m"], out["length_m"])
    except ValueError as exc:
        raise ValueError(f"bump {bid!r}: {exc}") from None
    return out


def bump_road(bump, dx: float | None = None):
    """The road ``ridechaos ride`` drives for one bump: ``humps(shape, height, length)`` with
    the library's defaults (one hump after 20 m of flat road, 30 m after it), the road of
    ``ride --road humps:shape=S,height=H,length=L``."""
    from ridechaos.road import humps

    b = bump if isinstance(bump, dict) else bump_fields(bump)
    return humps(shape=b["shape"], height=b["height_m"], length=b["length_m"], dx=dx)


def speed_grid(cap_kmh: float, v_min_kmh: float, resolution_kmh: float) -> np.ndarray:
    """The speeds scanned, highest first (km/h): the cap, then the multiples of the
    resolution below it, down to ``v_min_kmh``."""
    k_hi = math.floor(cap_kmh / resolution_kmh + 1e-9)
    k_lo = math.ceil(v_min_kmh / resolution_kmh - 1e-9)
    below = np.round(np.arange(k_hi, k_lo - 1, -1) * resolution_kmh, 9)
    below = below[below < cap_kmh - 1e-9]
    return np.concatenate([[cap_kmh], below])


def failures(figures: dict, limits: CrossingLimits) -> list[dict]:
    """The constraints a pass breaks, most broken first: ``{name, value, limit}`` each, with
    ``name`` a key of the figures (``status`` for a pass that left the physical range)."""
    if figures.get("status") != "ok":
        return [{"name": "status", "value": figures.get("status"), "limit": "ok", "excess": math.inf}]
    out = []
    peak = figures["peak_body_acceleration_g"]
    if peak > limits.peak_accel_g:
        out.append({"name": "peak_body_acceleration_g", "value": peak,
                    "limit": limits.peak_accel_g, "excess": peak / limits.peak_accel_g})
    for side in ("front", "rear"):
        r = figures[f"min_load_ratio_{side}"]
        if r <= limits.min_load_ratio:
            out.append({"name": f"min_load_ratio_{side}", "value": r,
                        "limit": limits.min_load_ratio,
                        "excess": (1 - r) / (1 - limits.min_load_ratio)})
    if not limits.allow_stops:
        for side in ("front", "rear"):
            share = figures.get(f"travel_share_{side}")
            if share is not None and share > 1.0:
                out.append({"name": f"travel_share_{side}", "value": share, "limit": 1.0,
                            "excess": share})
    mtvv = figures["mtvv_seat"]  # None in a search's partial figures (``_Passes.run``)
    if mtvv is not None and mtvv > limits.max_mtvv:
        out.append({"name": "mtvv_seat", "value": mtvv, "limit": limits.max_mtvv,
                    "excess": mtvv / limits.max_mtvv})
    out.sort(key=lambda f: -f["excess"])
    return out


def _public(failure: dict) -> dict:
    return {k: failure[k] for k in ("name", "value", "limit")}


class _Passes:
    """Constant-speed passes over the bumps' roads, batched over (bump, speed) pairs.

    ``whole``: ``ride``'s pass over :func:`bump_road` (its step, sample rate and run-out) and
    all of ``ride``'s measures. Otherwise the search's pass: from ``LEAD`` m before the hump to
    ``SEARCH_SETTLE`` s after the rear axle leaves it, steps of at most 1 ms (split at every
    knot), the hump sampled every ``SEARCH_DX``, and only the constraints' figures."""

    def __init__(self, bumps, vehicle: Vehicle, limits: CrossingLimits, reference: bool = False):
        from ridechaos.integrate._api import _pack_vehicles
        from ridechaos.road import RoadProfile

        self.vehicle = vehicle
        self.limits = limits
        self.roads = [bump_road(b) for b in bumps]
        self.coarse = [bump_road(b, dx=min(SEARCH_DX, b["length_m"] / 100)) for b in bumps]
        self.p1, self.fast, self.act = _pack_vehicles(vehicle, 1, None)
        self.count = 0
        # ``reference``: every pass on ``roads_kernel`` and judged whole (``_measure``), the
        # search as it was first written, which the tests hold the fast search to
        self.reference = reference
        self._weights = {}  # the Wk weighting at each FFT length met
        w_f, w_r = vehicle.static_loads
        self.lim = np.array([limits.peak_accel_g * vehicle.g, limits.min_load_ratio,
                             1.0 if vehicle.has_stops and not limits.allow_stops else 0.0,
                             w_f + vehicle.m_f * vehicle.g, w_r + vehicle.m_r * vehicle.g,
                             1.0 if vehicle.force_law == "preloaded" else 0.0,
                             limits.seat_offset])  # fmt: skip
        # every road laid along one for the model's outputs (one call for a whole batch)
        reach = vehicle.wheelbase + kmh_to_ms(limits.v_max_kmh) * limits.settle + 10.0
        self.pitch = max(r.end for r in self.roads) + reach + 10.0
        self.offset = self.pitch * np.arange(len(bumps))
        self.tables, self.joined = {}, {}
        for kind, roads in (("whole", self.roads), ("search", self.coarse)):
            n = max(r.pack().size for r in roads)
            table = np.zeros((len(roads), n))
            for k, r in enumerate(roads):
                pk = r.pack()
                table[k, : pk.size] = pk
            self.tables[kind] = table
            xs = np.concatenate([r.s + off for r, off in zip(roads, self.offset, strict=True)])
            zs = np.concatenate([r.z for r in roads])
            self.joined[kind] = RoadProfile(xs, zs, name="the bumps laid end to end")

    def _numerics(self, k: int, v: float, whole: bool):
        """The numerics of road ``k`` at ``v`` (m/s): ``(start, t_end, dt, rec_every, k0)``,
        the first ``k0`` samples (rest on the flat run-in) not integrated."""
        road = self.roads[k]
        lim = self.limits
        wb = self.vehicle.wheelbase
        dt_rec = 1.0 / lim.record_rate
        h0, h1 = float(road.s[1]), float(road.s[-2])  # the hump's span
        if whole:  # as ``road_runs``
            t_end = (max(road.end - road.start, 0.0) + wb) / v + lim.settle
            rec_every = max(1, int(math.ceil(dt_rec / min(1e-3, road.spacing / v) - 1e-9)))
        else:
            t_end = (h1 - road.start + wb) / v + min(lim.settle, SEARCH_SETTLE)
            rec_every = max(1, int(math.ceil(dt_rec / 1e-3 - 1e-9)))
        dt = dt_rec / rec_every
        k0 = max(0, int(math.floor((h0 - LEAD - road.start) / (v * dt_rec))))
        n_steps = int(math.ceil(t_end / dt - 1e-9))
        skip = k0 * rec_every
        return road.start + v * skip * dt, (n_steps - skip) * dt, dt, rec_every, k0

    def run(self, requests, whole: bool, n_fft=None) -> list[dict]:
        """Figures per request ``(road index, speed km/h)``: with ``whole`` all of ``ride``'s
        measures over its road, else the constraints' figures over the search pass.

        The search's figures of a pass that breaks one of the constraints other than the MTVV
        may be partial (``"partial": True``, no ``mtvv_seat``): enough to judge it, not to rank
        its constraints; ``n_fft`` (per request) then gives the full figures of such passes,
        their MTVV weighted at the FFT length of the batch they were first judged in
        (``"n_fft"`` of their figures)."""
        m = len(requests)
        if m == 0:
            return []
        self.count += m
        kk = np.array([r[0] for r in requests], dtype=np.int64)
        kmh = np.array([r[1] for r in requests], dtype=float)
        v = kmh_to_ms(kmh)
        num = [self._numerics(int(k), float(vv), whole) for k, vv in zip(kk, v, strict=True)]
        arg = {"kk": kk, "kmh": kmh, "v": v,
               "start": np.array([x[0] for x in num]), "t_end": np.array([x[1] for x in num]),
               "dt": np.array([x[2] for x in num]),
               "rec": np.array([x[3] for x in num], dtype=np.int64),
               "k0": np.array([x[4] for x in num], dtype=np.int64)}  # fmt: skip
        roads = self.roads if whole else self.coarse
        arg["tol"] = np.array([1e-9 * roads[int(k)].spacing for k in kk])
        arg["n_rec"] = (np.ceil(arg["t_end"] / arg["dt"] - 1e-9).astype(np.int64)
                        // arg["rec"]) + 1  # fmt: skip
        n_rec = arg["n_rec"]
        order = np.argsort(n_rec, kind="stable")
        out = [None] * m
        i = 0
        while i < m:
            j = i + 1
            while j < m and (j + 1 - i) * n_rec[order[j]] <= _MAX_SAMPLES:
                j += 1
            idx = order[i:j]
            if whole or self.reference:
                passes = self._integrate(arg, idx, whole, check=False)
                figs = self._measure(passes, kk, kmh, v, whole)
            elif n_fft is not None:
                figs = self._complete(arg, idx, n_fft)
            else:
                figs = self._search(arg, idx)
            for r, fig in figs.items():
                out[r] = fig
            i = j
        return out

    def _integrate(self, arg, idx, whole: bool, check: bool) -> list:
        """The passes ``idx`` of a request (``run``'s ``arg``): ``(r, t, s, y, status,
        stopped)`` each. ``check``: each pass may stop at its first sample that plainly breaks
        a constraint (``search_kernel``)."""
        from ridechaos.av._kernel import roads_kernel, search_kernel
        from ridechaos.integrate._api import threads_for

        kk, v, dt, rec, k0 = arg["kk"], arg["v"], arg["dt"], arg["rec"], arg["k0"]
        c = idx.size
        n = int(arg["n_rec"][idx].max())
        ht = np.empty((c, n))
        hs = np.empty((c, n))
        hv = np.empty((c, n))
        hy = np.empty((c, n, 8))
        nh = np.zeros(c, dtype=np.int64)
        final = np.full((c, 8), np.nan)
        status = np.zeros(c, dtype=np.int8)
        stopped = np.zeros(c, dtype=np.int8)
        seat = np.empty((c, n) if check else (c, 1))
        ext = np.tile([0.0, np.inf, np.inf, -np.inf, -np.inf, -np.inf, -np.inf], (c, 1))
        p = np.ascontiguousarray(np.repeat(self.p1, c, axis=0))
        table = self.tables["whole" if whole else "search"]
        common = (np.zeros((c, 8)), p, self.fast, self.act, table,
                  np.ascontiguousarray(kk[idx]), self.vehicle.wheelbase,
                  *(np.ascontiguousarray(arg[key][idx]) for key in ("start", "v", "t_end", "dt",
                                                                     "tol", "rec")),
                  ht, hs, hv, hy, nh, final, status)  # fmt: skip
        with threads_for(c):
            if self.reference:
                roads_kernel(*common)
            else:
                search_kernel(*common, check, self.lim, stopped, seat, ext)
        passes = []
        for q, r in enumerate(idx):
            nq = int(nh[q])
            t, s, y = ht[q, :nq], hs[q, :nq], hy[q, :nq]
            if whole and k0[r] > 0:  # the run-in at rest, as ``ride`` records it
                dtr = float(dt[r] * rec[r])
                tp = np.arange(k0[r]) * dtr
                t = np.concatenate([tp, t + k0[r] * dtr])
                s = np.concatenate([self.roads[int(kk[r])].start + v[r] * tp, s])
                y = np.concatenate([np.zeros((int(k0[r]), 8)), y])
            passes.append((int(r), t, s, y, int(status[q]), bool(stopped[q]),
                           seat[q, :nq] if check else None, ext[q]))  # fmt: skip
        return passes

    def _search(self, arg, idx) -> dict:
        """The search's verdicts on one batch ``idx``: ``_measure``'s, where they decide anything.

        The kernel gives each pass's constraint signals (``search_kernel``: ``pass_signals``'s
        to rounding) and stops it at its first sample that breaks a constraint other than the
        MTVV by more than ``BAND`` (a maximum or minimum over the samples kept cannot come back
        within its limit). A pass is judged on those figures where each constraint lies outside
        the band around its limit, else on ``ride``'s measures (``_constraints``); the MTVV is
        weighted only for passes that break nothing else, by the FFT length ``_measure`` gives
        the whole batch (``_fft_length``). Figures judged so are ``partial`` (right on which
        side of each limit they lie, not to the last bit): ``crossing_speeds`` takes the
        figures it reports from a full evaluation (``_complete``)."""
        from ridechaos.av._kernel import BAND

        veh, lim = self.vehicle, self.limits
        stops = veh.has_stops and not lim.allow_stops
        passes = {g[0]: g for g in self._integrate(arg, idx, False, check=True)}
        n_fft = self._fft_length(arg, passes)
        out, near, weigh = {}, [], []
        for r, g in passes.items():
            if g[4] != 0:
                out[r] = self._diverged(g, arg)
                continue
            e = g[7]
            share = (max(e[3] / veh.stop_jounce, e[5] / veh.stop_rebound),
                     max(e[4] / veh.stop_jounce, e[6] / veh.stop_rebound))  # fmt: skip
            fig = {"speed_kmh": float(arg["kmh"][r]), "status": "ok",
                   "peak_body_acceleration_g": float(e[0] / veh.g),
                   "min_load_ratio_front": float(e[1] + lim.min_load_ratio),
                   "min_load_ratio_rear": float(e[2] + lim.min_load_ratio),
                   "travel_share_front": float(share[0]) if veh.has_stops else None,
                   "travel_share_rear": float(share[1]) if veh.has_stops else None,
                   "mtvv_seat": None, "partial": True, "n_fft": n_fft}  # fmt: skip
            marks = [e[0] / self.lim[0] - 1.0, -e[1], -e[2]]
            if stops:
                marks += [share[0] - 1.0, share[1] - 1.0]
            if max(marks) > BAND:
                out[r] = fig  # broken plainly
            elif g[5] or max(marks) >= -BAND:
                near.append(g)  # (a stopped pass is broken plainly: kept for safety)
            else:
                weigh.append((g, fig))
        for (g, fig), mtvv in zip(weigh, self._mtvv([g[6] for g, _ in weigh], n_fft),
                                  strict=True):  # fmt: skip
            if abs(mtvv / lim.max_mtvv - 1.0) > BAND:
                out[g[0]] = {**fig, "mtvv_seat": mtvv}
            else:
                near.append(g)
        if near:
            redo = np.array([g[0] for g in near], dtype=np.int64)
            full = self._integrate(arg, redo, False, check=False)  # (stopped ones whole)
            figs = self._constraints([g for g in full if g[4] == 0], arg)
            seats = []
            for g in full:
                r = g[0]
                if g[4] != 0:
                    out[r] = self._diverged(g, arg)
                elif figs[r]["fails"]:
                    out[r] = {**figs[r]["figures"], "mtvv_seat": None, "partial": True,
                              "n_fft": n_fft}  # fmt: skip
                else:
                    seats.append(r)
            for r, mtvv in zip(seats, self._mtvv([figs[r]["a_seat"] for r in seats], n_fft),
                               strict=True):  # fmt: skip
                out[r] = {**figs[r]["figures"], "mtvv_seat": mtvv}
        return out

    def _complete(self, arg, idx, n_fft) -> dict:
        """The full search figures of passes ``idx``, their MTVV at the FFT lengths given."""
        passes = self._integrate(arg, idx, False, check=False)
        figs = self._constraints([g for g in passes if g[4] == 0], arg)
        out, by_length = {}, {}
        for g in passes:
            if g[4] != 0:
                out[g[0]] = self._diverged(g, arg)
            else:
                by_length.setdefault(int(n_fft[g[0]]), []).append(g[0])
        for n, rows in by_length.items():
            for r, mtvv in zip(rows, self._mtvv([figs[r]["a_seat"] for r in rows], n),
                               strict=True):  # fmt: skip
                out[r] = {**figs[r]["figures"], "mtvv_seat": mtvv}
        return out

    def _fft_length(self, arg, passes) -> int:
        """``_measure``'s FFT length for a batch of search passes: ``next_fast_len`` of twice
        the longest pass that did not diverge. The stopped passes (whose end is unknown) that
        could set it are run whole, longest first, until it is known."""
        import scipy.fft as sfft

        def fast(n):
            return sfft.next_fast_len(2 * int(n), real=True) if n > 0 else 0

        n_rec = arg["n_rec"]
        known = max((g[1].size for g in passes.values() if g[4] == 0 and not g[5]), default=0)
        open_ = sorted((r for r, g in passes.items() if g[5] and g[4] == 0),
                       key=lambda r: -n_rec[r])  # fmt: skip
        while True:
            open_ = [r for r in open_ if fast(n_rec[r]) > fast(known)]
            if not open_:
                return fast(known)
            top, open_ = np.array(open_[:8], dtype=np.int64), open_[8:]
            for g in self._integrate(arg, top, False, check=False):
                if g[4] == 0:
                    known = max(known, g[1].size)

    def _diverged(self, g, arg) -> dict:
        from ridechaos.integrate._roads import explain_divergence

        r, t, _s, y = g[:4]
        return {"speed_kmh": float(arg["kmh"][r]), "status": "diverged",
                "reason": explain_divergence(t, y, self.vehicle)}  # fmt: skip

    def _constraints(self, good, arg) -> dict:
        """Per pass of ``good``: the figures of the constraints but the MTVV (``_measure``'s)
        and whether they break one."""
        from ridechaos.comfort._road import pass_signals

        if not good:
            return {}
        veh, lim = self.vehicle, self.limits
        kk, kmh, v = arg["kk"], arg["kmh"], arg["v"]
        lens = np.array([g[1].size for g in good])
        cut = np.concatenate([[0], np.cumsum(lens)])
        y_all = np.concatenate([g[3] for g in good])
        s_all = np.concatenate([g[2] + self.offset[kk[g[0]]] for g in good])
        v_all = np.repeat(v[[g[0] for g in good]], lens)
        sig = pass_signals(y_all, s_all, v_all, veh, self.joined["search"], lim.seat_offset)
        peak = np.maximum.reduceat(np.abs(sig["a_body"]), cut[:-1]) / veh.g
        low = np.minimum.reduceat(sig["ratio"], cut[:-1], axis=0)
        d = sig["d"]
        jounce = np.maximum.reduceat(-d, cut[:-1], axis=0) / veh.stop_jounce
        rebound = np.maximum.reduceat(d, cut[:-1], axis=0) / veh.stop_rebound
        share = np.maximum(jounce, rebound)
        stops = veh.has_stops and not lim.allow_stops
        out = {}
        for q, g in enumerate(good):
            fig = {"speed_kmh": float(kmh[g[0]]), "status": "ok",
                   "peak_body_acceleration_g": float(peak[q]),
                   "min_load_ratio_front": float(low[q, 0]),
                   "min_load_ratio_rear": float(low[q, 1]),
                   "travel_share_front": float(share[q, 0]) if veh.has_stops else None,
                   "travel_share_rear": float(share[q, 1]) if veh.has_stops else None}  # fmt: skip
            fails = bool(peak[q] > lim.peak_accel_g or low[q, 0] <= lim.min_load_ratio
                         or low[q, 1] <= lim.min_load_ratio
                         or (stops and (share[q, 0] > 1.0 or share[q, 1] > 1.0)))  # fmt: skip
            out[g[0]] = {"figures": fig, "fails": fails, "a_seat": sig["a_seat"][cut[q]:cut[q + 1]]}
        return out

    def _mtvv(self, seats, n_fft: int) -> list[float]:
        """The MTVV of each of the seat's accelerations ``seats`` as ``_measure`` weighs them in
        a batch whose FFT length is ``n_fft`` (each row's transform is its own)."""
        import scipy.fft as sfft

        from ridechaos.comfort._iso2631 import weighting

        if not seats:
            return []
        fs = float(self.limits.record_rate)
        lens = [x.size for x in seats]
        good = seats
        a = np.zeros((len(good), n_fft))
        for q in range(len(good)):
            a[q, : lens[q]] = seats[q]
        w = self._weights.get(n_fft)
        if w is None:
            w = self._weights[n_fft] = weighting(np.fft.rfftfreq(n_fft, d=1.0 / fs), "Wk")
        aw = sfft.irfft(sfft.rfft(a, axis=1, workers=-1) * w, n=n_fft, axis=1, workers=-1)
        win = max(1, int(round(fs)))
        out = []
        for q in range(len(good)):
            x = aw[q, : lens[q]]
            c2 = np.concatenate([[0.0], np.cumsum(x * x)])
            out.append(float(np.sqrt(np.max(c2[win:] - c2[:-win]) / win)) if x.size > win
                       else float(np.sqrt(np.mean(x * x))))  # fmt: skip
        return out

    def _measure(self, passes, kk, kmh, v, whole) -> dict:
        import scipy.fft as sfft

        from ridechaos.comfort._iso2631 import weighting
        from ridechaos.comfort._road import pass_measures, pass_signals
        from ridechaos.integrate._roads import explain_divergence

        veh, lim = self.vehicle, self.limits
        out, good = {}, []
        for r, t, s, y, status, *_ in passes:
            if status != 0:
                out[r] = {"speed_kmh": float(kmh[r]), "status": "diverged",
                          "reason": explain_divergence(t, y, veh)}  # fmt: skip
            else:
                good.append((r, t, s, y))
        if not good:
            return out
        # the model's outputs for every pass at once, over the roads laid end to end
        lens = np.array([g[1].size for g in good])
        cut = np.concatenate([[0], np.cumsum(lens)])
        y_all = np.concatenate([g[3] for g in good])
        s_all = np.concatenate([g[2] + self.offset[kk[g[0]]] for g in good])
        v_all = np.repeat(v[[g[0] for g in good]], lens)
        sig = pass_signals(y_all, s_all, v_all, veh, self.joined["whole" if whole else "search"],
                           lim.seat_offset)  # fmt: skip
        if whole:
            for q, (r, t, s, y) in enumerate(good):
                part = {key: (val[cut[q]:cut[q + 1]] if key != "static" else val)
                        for key, val in sig.items()}  # fmt: skip
                m = pass_measures(t, y, s, v[r], veh, self.roads[int(kk[r])], lim.seat_offset,
                                  signals=part)  # fmt: skip
                out[r] = {"speed_kmh": float(kmh[r]), "status": "ok", **m}
            return out
        fs = float(self.limits.record_rate)
        peak = np.maximum.reduceat(np.abs(sig["a_body"]), cut[:-1]) / veh.g
        low = np.minimum.reduceat(sig["ratio"], cut[:-1], axis=0)
        d = sig["d"]
        jounce = np.maximum.reduceat(-d, cut[:-1], axis=0) / veh.stop_jounce
        rebound = np.maximum.reduceat(d, cut[:-1], axis=0) / veh.stop_rebound
        share = np.maximum(jounce, rebound)
        # the seat's Wk-weighted acceleration, every pass padded with zeros to one length
        # (linear filtering, as ``weighted_signal(..., pad=True)``), and its MTVV
        n_fft = sfft.next_fast_len(2 * int(lens.max()), real=True)
        a = np.zeros((len(good), n_fft))
        for q in range(len(good)):
            a[q, : lens[q]] = sig["a_seat"][cut[q]:cut[q + 1]]
        w = weighting(np.fft.rfftfreq(n_fft, d=1.0 / fs), "Wk")
        aw = sfft.irfft(sfft.rfft(a, axis=1, workers=-1) * w, n=n_fft, axis=1, workers=-1)
        win = max(1, int(round(fs)))
        for q, (r, *_rest) in enumerate(good):
            x = aw[q, : lens[q]]
            c2 = np.concatenate([[0.0], np.cumsum(x * x)])
            mtvv = (float(np.sqrt(np.max(c2[win:] - c2[:-win]) / win)) if x.size > win
                    else float(np.sqrt(np.mean(x * x))))  # fmt: skip
            out[r] = {
                "speed_kmh": float(kmh[r]), "status": "ok",
                "peak_body_acceleration_g": float(peak[q]),
                "min_load_ratio_front": float(low[q, 0]), "min_load_ratio_rear": float(low[q, 1]),
                "travel_share_front": float(share[q, 0]) if veh.has_stops else None,
                "travel_share_rear": float(share[q, 1]) if veh.has_stops else None,
                "mtvv_seat": mtvv,
            }  # fmt: skip
        return out


def crossing_speeds(bumps, vehicle: Vehicle = Vehicle(), limits: CrossingLimits = CrossingLimits(),
                    resolution_kmh: float = 0.5, coarse_kmh: float | None = 2.0, block: int = 6,
                    autoware=None, _reference: bool = False) -> list[dict]:  # fmt: skip
    """The fastest constant speed at which ``vehicle`` crosses each bump within ``limits``.

    Parameters
    ----------
    bumps : sequence of BumpSpec (or any objects with its attributes)
    vehicle : Vehicle
    limits : CrossingLimits
    resolution_kmh : float
        The grid's step (km/h), default 0.5.
    coarse_kmh : float or None
        The scan first visits every ``coarse_kmh`` of the grid (rounded to a multiple of the
        resolution; default 2), from the cap down; above the highest admissible coarse speed it
        then visits every grid speed up to the coarse speed above, from the top. An admissible
        island narrower than ``coarse_kmh`` lying wholly between two coarse speeds above the
        answer can be missed; ``None`` (or the resolution) visits every grid speed.
    block : int
        Speeds per bump in one batched round of the scan (default 6).
    autoware : AutowareParams, optional
        The line that ``autoware_kmh`` is computed with (default: Autoware's own defaults).
    _reference : bool
        Private: the search as first written (every search pass integrated whole on
        ``roads_kernel`` and judged by ``ride``'s measures), which the fast search must answer
        as, to the last bit (``tests/test_av.py``, ``benchmarks/bench_bumps.py --reference``).

    Returns
    -------
    list of dict, one per bump, in order: ``id``, ``height_m``, ``length_m``, ``shape``,
    ``speed_kmh`` (None when no scanned speed down to ``v_min_kmh`` is admissible), ``binding``
    (``{name, value, limit}``: the constraint broken at the next grid speed up, the worst one
    relative to its limit where several are, or ``speed_limit`` when the cap binds; with no
    admissible speed, the worst broken at the lowest speed), ``figures`` (``ride --json``'s row
    at that speed over :func:`bump_road`), ``autoware_kmh``, ``apollo_kmh``,
    ``speed_limit_kmh``, ``cap_kmh`` and ``search`` (the grid and how much of it was scanned).
    """
    from ridechaos.av._apollo import APOLLO_SPEED_BUMP_LIMIT
    from ridechaos.av._autoware import AutowareParams, autoware_speed

    if not (isinstance(resolution_kmh, int | float) and math.isfinite(resolution_kmh)
            and resolution_kmh > 0):  # fmt: skip
        raise ValueError(f"resolution_kmh must be a finite number > 0, got {resolution_kmh!r}")
    if coarse_kmh is not None and not (math.isfinite(coarse_kmh) and coarse_kmh > 0):
        raise ValueError(f"coarse_kmh must be a finite number > 0 or None, got {coarse_kmh!r}")
    if not (isinstance(block, int) and block >= 1):
        raise ValueError(f"block must be a whole number >= 1, got {block!r}")
    stride = 1 if coarse_kmh is None else max(1, int(round(coarse_kmh / resolution_kmh)))
    aw = AutowareParams() if autoware is None else autoware
    items = [bump_fields(b, i) for i, b in enumerate(bumps)]
    if not items:
        return []
    # equal bumps under equal caps are one case
    road_of, uniq, case_of, cases = {}, [], [], {}
    for it in items:
        rk = (it["shape"], it["height_m"], it["length_m"])
        if rk not in road_of:
            road_of[rk] = len(uniq)
            uniq.append(it)
        cap = limits.v_max_kmh
        if it["speed_limit_kmh"] is not None:
            cap = min(cap, it["speed_limit_kmh"])
        cases.setdefault((road_of[rk], cap), len(cases))
        case_of.append(cases[(road_of[rk], cap)])
    case_list = list(cases)
    n_case = len(case_list)
    grids = [speed_grid(cap, min(limits.v_min_kmh, cap), resolution_kmh) for _, cap in case_list]
    passes = _Passes(uniq, vehicle, limits, reference=_reference)
    seen = [dict() for _ in range(n_case)]  # grid index -> the search's figures
    # each case's queue: the grid indices still to visit, in order
    queue = []
    for g in grids:
        coarse = list(range(0, g.size, stride))
        if coarse[-1] != g.size - 1:
            coarse.append(g.size - 1)
        queue.append(coarse)
    phase = ["coarse"] * n_case
    best = [None] * n_case  # the admissible grid index found (a coarse one while refining)
    done = {}
    whole = {}
    while len(done) < n_case:
        reqs, who = [], []
        for c in range(n_case):
            if c in done or phase[c] == "check":
                continue
            for i in queue[c][:block]:
                if i not in seen[c]:
                    reqs.append((case_list[c][0], float(grids[c][i])))
                    who.append((c, i))
        for (c, i), fig in zip(who, passes.run(reqs, whole=False), strict=True):
            seen[c][i] = fig
        for c in range(n_case):
            if c in done or phase[c] == "check":
                continue
            head, queue[c] = queue[c][:block], queue[c][block:]
            ok = [i for i in head if not failures(seen[c][i], limits)]
            if phase[c] == "coarse" and ok:
                best[c] = ok[0]
                lo = ok[0]
                prev = max(0, lo - stride + 1) if lo > 0 else lo
                queue[c] = [i for i in range(prev, lo) if i not in seen[c]]
                phase[c] = "fine"
            elif phase[c] == "fine" and ok:
                best[c] = ok[0]
                queue[c] = []
            if not queue[c]:
                phase[c] = "check" if best[c] is not None else "none"
                if phase[c] == "none":
                    done[c] = None
        reqs, who = [], []
        for c in range(n_case):
            if phase[c] == "check" and c not in done and (c, best[c]) not in whole:
                reqs.append((case_list[c][0], float(grids[c][best[c]])))
                who.append((c, best[c]))
        for key, fig in zip(who, passes.run(reqs, whole=True), strict=True):
            whole[key] = fig
        for c in range(n_case):
            if phase[c] != "check" or c in done:
                continue
            i = best[c]
            if not failures(whole[(c, i)], limits):
                done[c] = i
            else:  # a constraint met only in the whole pass's long run-out: go on down
                seen[c][i] = whole[(c, i)]
                best[c] = None
                queue[c] = [q for q in range(i + 1, grids[c].size)]
                phase[c] = "fine"
                if not queue[c]:
                    done[c] = None
    # the binding constraint is ranked on the full figures of the search pass one grid speed up
    part = [(c, done[c] - 1) for c in range(n_case)
            if done[c] is not None and done[c] > 0 and seen[c][done[c] - 1].get("partial")]
    figs = passes.run([(case_list[c][0], float(grids[c][i])) for c, i in part], whole=False,
                      n_fft=[seen[c][i]["n_fft"] for c, i in part])  # fmt: skip
    for (c, i), fig in zip(part, figs, strict=True):
        seen[c][i] = fig
    # the lowest speed's whole pass for the bumps with no admissible speed
    low = [(c, grids[c].size - 1) for c in range(n_case) if done[c] is None]
    for key, fig in zip(low, passes.run([(case_list[c][0], float(grids[c][i]))
                                         for c, i in low], whole=True), strict=True):  # fmt: skip
        whole[key] = fig
    results = []
    for it, c in zip(items, case_of, strict=True):
        g = grids[c]
        cap = case_list[c][1]
        i = done[c]
        if i is None:
            fig = whole[(c, g.size - 1)]
            fails = failures(fig, limits)
            binding = _public(fails[0]) if fails else None
            speed = None
        else:
            fig = whole[(c, i)]
            speed = float(g[i])
            if i == 0:
                binding = {"name": "speed_limit", "value": speed, "limit": float(cap)}
            else:
                binding = _public(failures(seen[c][i - 1], limits)[0])
        slow = it.get("slow_down_speed_kmh")
        results.append({
            "id": it["id"], "height_m": it["height_m"], "length_m": it["length_m"],
            "shape": it["shape"], "speed_kmh": speed, "binding": binding, "figures": fig,
            "autoware_kmh": slow if slow is not None else autoware_speed(it["height_m"], aw),
            "apollo_kmh": float(ms_to_kmh(APOLLO_SPEED_BUMP_LIMIT)),
            "speed_limit_kmh": it["speed_limit_kmh"], "cap_kmh": float(cap),
            "search": {"from_kmh": float(g[0]), "to_kmh": float(g[-1]),
                       "step_kmh": float(resolution_kmh),
                       "coarse_step_kmh": float(stride * resolution_kmh),
                       "scanned": len(seen[c]),
                       "admissible_scanned_kmh": sorted((float(g[q]) for q, f in seen[c].items()
                                                         if not failures(f, limits)),
                                                        reverse=True)},
        })  # fmt: skip
    return results


def admissible_speeds(bump, speeds_kmh, vehicle: Vehicle = Vehicle(),
                      limits: CrossingLimits = CrossingLimits()) -> list[dict]:  # fmt: skip
    """Every speed of ``speeds_kmh`` judged over the whole pass of ``ride`` (batched): per speed
    ``{speed_kmh, admissible, failures, figures}``, to see the admissible set whole."""
    passes = _Passes([bump_fields(bump)], vehicle, limits)
    figs = passes.run([(0, float(x)) for x in speeds_kmh], whole=True)
    out = []
    for x, fig in zip(speeds_kmh, figs, strict=True):
        f = failures(fig, limits)
        out.append({"speed_kmh": float(x), "admissible": not f,
                    "failures": [_public(q) for q in f], "figures": fig})
    return out


def limits_dict(limits: CrossingLimits) -> dict:
    return asdict(limits)
