"""The compiled episode loop (numba, cached on disk): :func:`episode` and its helpers.

Each helper is the compiled twin of a single-path function and performs its IEEE operations
in the same order (no fast-math, so LLVM neither reorders nor fuses them): ``_sense`` of
:meth:`.world.World.sense_one` with :func:`._scalar.cast_one` and
:meth:`..robot.ir.IRResponse.many`, ``_surroundings`` of :func:`._scalar.surroundings_one`,
``_track`` of :func:`._geometry.track`, ``_arc_step`` of :func:`..robot.kinematics.arc_step`,
``_row`` of :meth:`._geometry.Grid.row`.  The rows of the state and constant arrays are
named below; :mod:`._compiled` fills them and calls :func:`episode`, which runs the P system
with :func:`..psystem._flat.enps_step` (its one implementation, shared with the engine's
compiled loop).  numba checks a cached function against its own file only, so the episode
loop, which inlines the step, is keyed on the step's file as well (:func:`_keyed_episode`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pytest_enps.psystem._flat import SOURCE_KEY, enps_step, jit

__all__ = ["enps_step", "episode"]

# What :func:`episode` returns.
PASS, OFF, STUCK, TIMEOUT, ERROR, NEED_OOB, NEED_NOISE, COLLIDED, NEED_CONTACT = range(1, 10)
# Rows of ``fst``, the float state kept between calls, and of ``ist``, the integer one.
X, Y, C, S, PROG, LAT, MIN_CLEAR, BEST, PENDING_CLEAR, RAW_LEFT, RAW_RIGHT, FRAC_IN = range(12)
(SEG, BEST_STEP, K, PENDING, PENDING_NEAR, NOISE_BASE, N_SEEN, STARTED, MAY_TOUCH,
 CONTACT_IN) = range(10)  # fmt: skip
# What ``ist[PENDING]`` says the loop waits for from Python.
AWAIT_OOB, AWAIT_CONTACT = 1, 2
# Rows of ``params`` (floats) and ``iparams`` (ints), the episode's constants.
(P_R, P_VMAX, P_HALF_WIDTH, P_TOL, P_GOAL, P_STUCK_DIST, P_DT, P_SENSE_REACH, P_RAY_REACH,
 P_COS_PITCH, P_WHEEL_R, P_AXLE, P_IR_RANGE, P_NO_HIT_VALUE, P_NO_HIT_SIGMA, P_NOISE_SCALE,
 P_SENSOR_GAIN, P_SENSOR_BIAS, P_STUCK_VALUE, P_LEFT_GAIN, P_RIGHT_GAIN, P_MAX_READING,
 P_CONTACT_MARGIN) = range(23)  # fmt: skip
(I_MAX_STEPS, I_STUCK_STEPS, I_WINDOW, I_TERMS, I_NOISE, I_RECORD, I_CONVERSION, I_LEFT,
 I_RIGHT, I_SCALED_NOISE, I_GAIN_BIAS, I_STUCK_SENSOR, I_WHEEL_GAINS) = range(13)  # fmt: skip
# Rows of ``solids``, one column per obstacle: kind (0 box, 1 cylinder), centre x, y, the
# box's axis (cos, sin), its half length and half width (a cylinder's radius twice).
BOX, CYLINDER = 0.0, 1.0

F = NDArray[np.float64]
I = NDArray[np.int64]  # noqa: E741
B = NDArray[np.bool_]


@jit
def _project(
    wx: float, wy: float, ex: float, ey: float, ee: float
) -> tuple[float, float]:  # pragma: no cover
    """For a point at (wx, wy) from a segment's start, the segment's direction (ex, ey) and
    |e|²: the clamped parameter of the nearest point and the squared distance to it
    (:func:`._geometry.project`)."""
    u = (wx * ex + wy * ey) / ee
    if u < 0.0:
        u = 0.0
    elif u > 1.0:
        u = 1.0
    qx = wx - u * ex
    qy = wy - u * ey
    return u, qx * qx + qy * qy


@jit
def _row(gf: F, keys: I, x: float, y: float) -> int:  # pragma: no cover - compiled
    """Grid row of (x, y); ``len(keys)`` (the empty row) off the grid or where nothing is."""
    fx = np.floor((x - gf[0]) / gf[2])
    fy = np.floor((y - gf[1]) / gf[2])
    empty = len(keys)
    if 0.0 <= fx < gf[3] and 0.0 <= fy < gf[4]:
        key = np.int64(fx) * np.int64(gf[4]) + np.int64(fy)
        at = np.searchsorted(keys, key)
        if at < empty and keys[at] == key:
            return int(at)
    return empty


@jit
def _surroundings(
    segs: F, table: I, count: I, row: int, px: float, py: float, reach: float, seen: I
) -> tuple[float, int, bool]:  # pragma: no cover - compiled
    """Distance to the nearest border among the row's segments; the ones within ``reach``
    are written to ``seen`` (in the row's order), their number returned second; third,
    whether the row lists an obstacle's side (where the single path asks for contact)."""
    reach2 = reach * reach
    nearest = math.inf
    n_seen = 0
    solid = False
    for q in range(count[row]):
        i = table[row, q]
        _, d2 = _project(px - segs[0, i], py - segs[1, i], segs[2, i], segs[3, i], segs[4, i])
        if segs[6, i] != 0.0:
            if d2 < nearest:
                nearest = d2
        else:
            solid = True
        if d2 <= reach2:
            seen[n_seen] = i
            n_seen += 1
    return math.sqrt(nearest), n_seen, solid


@jit
def _may_touch(solids: F, px: float, py: float, r: float, margin: float) -> bool:
    """Might a body of radius ``r`` at (px, py) touch an obstacle: is it within ``r`` +
    ``margin`` of one's outline, or inside it?  Conservative by ``margin`` (far above
    rounding), so where it says no, pymunk's contact test says no too; where it says yes,
    the loop asks pymunk (:meth:`.world.World.collides`) for the single path's answer."""
    for o in range(solids.shape[1]):
        wx = px - solids[1, o]
        wy = py - solids[2, o]
        if solids[0, o] == CYLINDER:
            reach = r + solids[5, o] + margin
            if wx * wx + wy * wy <= reach * reach:
                return True
            continue
        along = abs(wx * solids[3, o] + wy * solids[4, o]) - solids[5, o]
        across = abs(wy * solids[3, o] - wx * solids[4, o]) - solids[6, o]
        along = along if along > 0.0 else 0.0
        across = across if across > 0.0 else 0.0
        reach = r + margin
        if along * along + across * across <= reach * reach:
            return True
    return False


@jit
def _sense(
    segs: F, seen: I, n_seen: int, frames: F, ir_table: F, params: F, x: float, y: float,
    c: float, s: float, noise: F, k_row: int, has_noise: bool, scaled: bool, out: F,
) -> None:  # fmt: skip  # pragma: no cover - compiled
    """The healthy readings of every sensor into ``out`` (noise row ``k_row`` when
    ``has_noise``, times the noise scale when ``scaled``: :meth:`..robot.faults.Faults.noise`)."""
    n = frames.shape[1]
    top = params[P_IR_RANGE]
    scale = params[P_NOISE_SCALE]
    if n_seen == 0:  # IRResponse.far
        for m in range(n):
            if has_noise:
                draw = scale * noise[k_row, m] if scaled else noise[k_row, m]
                out[m] = params[P_NO_HIT_VALUE] * (1.0 + params[P_NO_HIT_SIGMA] * draw)
            else:
                out[m] = params[P_NO_HIT_VALUE]
        return
    reach = params[P_RAY_REACH]
    cos_pitch = params[P_COS_PITCH]
    margin = 1e-6
    dd = ir_table[0]
    for m in range(n):
        fx = frames[0, m]
        fy = frames[1, m]
        fc = frames[2, m]
        fs = frames[3, m]
        ox = x + (c * fx - s * fy)
        oy = y + (s * fx + c * fy)
        dx = c * fc - s * fs
        dy = s * fc + c * fs
        tx = ox + reach * dx
        ty = oy + reach * dy
        if ox < tx:
            x_lo, x_hi = ox, tx
        else:
            x_lo, x_hi = tx, ox
        if oy < ty:
            y_lo, y_hi = oy, ty
        else:
            y_lo, y_hi = ty, oy
        x_lo -= margin
        x_hi += margin
        y_lo -= margin
        y_hi += margin
        best = math.inf
        factor = 1.0
        for q in range(n_seen):
            i = seen[q]
            if segs[7, i] > x_hi or segs[8, i] < x_lo or segs[9, i] > y_hi or segs[10, i] < y_lo:
                continue
            ex = segs[2, i]
            ey = segs[3, i]
            den = dx * ey - dy * ex
            if den == 0.0:
                continue
            inv = 1.0 / den
            wx = segs[0, i] - ox
            wy = segs[1, i] - oy
            t = (wx * ey - wy * ex) * inv
            if not t >= 0.0 or not t < best:
                continue
            u = (wx * dy - wy * dx) * inv
            if u >= 0.0 and u <= 1.0:
                best = t
                factor = segs[5, i]
        distance = best / (factor * cos_pitch)
        d = distance if distance < top else top  # IRResponse.many
        if d < 0.0:
            d = 0.0
        j = np.searchsorted(dd, d, side="right") - 1
        value = ir_table[1, j] + (d - dd[j]) * ir_table[3, j]
        if has_noise:
            sigma = ir_table[2, j] + (d - dd[j]) * ir_table[4, j]
            draw = scale * noise[k_row, m] if scaled else noise[k_row, m]
            value = value * (1.0 + sigma * draw)
        out[m] = value


@jit
def _misread(out: F, params: F, gain_bias: bool, stuck: int) -> None:  # pragma: no cover
    """:meth:`..robot.faults.Faults.readings` in place: gain·reading + bias clipped to the
    readings' range (as ``min(max(·, 0), 4095)`` picks), then the stuck sensor's value."""
    if gain_bias:
        gain, bias, top = params[P_SENSOR_GAIN], params[P_SENSOR_BIAS], params[P_MAX_READING]
        for m in range(len(out)):
            value = gain * out[m] + bias
            if value < 0.0:  # max(value, 0.0) keeps value unless 0.0 > value
                value = 0.0
            if top < value:
                value = top
            out[m] = value
    if stuck >= 0:
        out[stuck] = params[P_STUCK_VALUE]


@jit
def _clamp(value: float, limit: float) -> float:  # pragma: no cover - compiled
    """``min(max(value, -limit), limit)`` as Python's min and max pick (nan stays nan)."""
    if -limit > value:
        value = -limit
    if limit < value:
        value = limit
    return value


@jit
def _track(
    spine: F, i: int, x: float, y: float, window: int
) -> tuple[int, float, float]:  # pragma: no cover - compiled
    best_j = i
    best_d2 = math.inf
    best_u = 0.0
    lo = max(i - window, 0)
    hi = min(i + window, spine.shape[1] - 1)
    for j in range(lo, hi + 1):
        u, d2 = _project(x - spine[0, j], y - spine[1, j], spine[2, j], spine[3, j], spine[4, j])
        if d2 < best_d2:
            best_j, best_d2, best_u = j, d2, u
    cross = spine[2, best_j] * (y - spine[1, best_j]) - spine[3, best_j] * (x - spine[0, best_j])
    lateral = math.copysign(math.sqrt(best_d2), cross)
    return best_j, spine[5, best_j] + best_u * spine[6, best_j], lateral


@jit
def _arc_step(
    x: float, y: float, c: float, s: float, left: float, right: float, params: F, terms: int,
    sin_c: F, cos_c: F,
) -> tuple[float, float, float, float]:  # fmt: skip  # pragma: no cover - compiled
    dt = params[P_DT]
    v = params[P_WHEEL_R] * (left + right) * 0.5
    omega = params[P_WHEEL_R] * (right - left) / params[P_AXLE]
    a = omega * dt
    a2 = a * a
    s_over = sin_c[terms - 1] + 0.0 * a2
    c_acc = cos_c[terms - 1] + 0.0 * a2
    for q in range(terms - 2, -1, -1):
        s_over = s_over * a2 + sin_c[q]
        c_acc = c_acc * a2 + cos_c[q]
    c_over = a * c_acc
    cos_a = 1.0 - a * c_over
    sin_a = a * s_over
    forward = v * dt * s_over
    sideways = v * dt * c_over
    x = x + (c * forward - s * sideways)
    y = y + (s * forward + c * sideways)
    c2 = c * cos_a - s * sin_a
    s2 = s * cos_a + c * sin_a
    k = 1.5 - 0.5 * (c2 * c2 + s2 * s2)
    return x, y, c2 * k, s2 * k


@jit
def _convert(reading: float, conversion: int, edges: F, bins: F) -> float:  # pragma: no cover
    if conversion == 0:
        return reading
    d = float(bins[np.searchsorted(edges, reading, side="left")])
    if conversion == 1:
        return d
    return 0.06 - d if d > 0.0 else 0.0


def _keyed_episode(step_key: int) -> Any:
    """:func:`episode`, compiled with ``step_key`` (:data:`..psystem._flat.SOURCE_KEY`) in its
    closure: numba's cache index hashes a function's closure, not the files of the functions
    it inlines, so a change to the step's file changes this key and leaves the cached episode
    loop, stale, unused."""

    @jit
    def episode(
        v: F, ints: I, layout: I, consts: F, shares: F, produced: F, active: B, stack: F, segs: F,
        grid_f: F, keys: I, table: I, count: I, spine: F, frames: F, ir_table: F, sin_c: F,
        cos_c: F, edges: F, bins: F, columns: I, in_slots: I, params: F, iparams: I, solids: F,
        fst: F, ist: I, seen: I, noise: F, trace: F, reads: F, wheels: F, variables: F, before: F,
    ) -> int:  # fmt: skip  # pragma: no cover - compiled
        """Run the episode on from the state in ``fst``/``ist`` until a verdict, or until it needs
        Python (the OOB fraction of this step's pose, pymunk's contact test, or more noise rows);
        returns why it stopped.

        The robot's faults apply where :func:`.episode.resume` applies them: the noise scale and
        the misreadings to what it senses, the wheel gains after the motors' clamp.  Where the
        single path asks pymunk whether the body touches an obstacle (a step whose grid cell
        lists an obstacle's side), the loop does when :func:`_may_touch` says it might.

        ``before`` holds the P system's state at the start of the last step: on ERROR (a value of
        the state, not only a motor's, stopped being finite) Python names the failing program."""
        if step_key < 0:  # never (the key is a digest): it is read only to be in the closure
            return ERROR
        x, y, c, s = fst[X], fst[Y], fst[C], fst[S]
        prog, lat, min_clear, best = fst[PROG], fst[LAT], fst[MIN_CLEAR], fst[BEST]
        seg, best_step, k, n_seen = ist[SEG], ist[BEST_STEP], ist[K], ist[N_SEEN]
        r, vmax, half_width = params[P_R], params[P_VMAX], params[P_HALF_WIDTH]
        tolerance, goal, reach = params[P_TOL], params[P_GOAL], params[P_SENSE_REACH]
        max_steps, stuck_steps = iparams[I_MAX_STEPS], iparams[I_STUCK_STEPS]
        window, terms, conversion = iparams[I_WINDOW], iparams[I_TERMS], iparams[I_CONVERSION]
        has_noise, record = iparams[I_NOISE] != 0, iparams[I_RECORD] != 0
        left_slot, right_slot = iparams[I_LEFT], iparams[I_RIGHT]
        scaled, gain_bias = iparams[I_SCALED_NOISE] != 0, iparams[I_GAIN_BIAS] != 0
        stuck_sensor, wheel_gains = iparams[I_STUCK_SENSOR], iparams[I_WHEEL_GAINS] != 0
        misreads = gain_bias or stuck_sensor >= 0
        margin = params[P_CONTACT_MARGIN]
        if ist[STARTED] == 0:  # the first call: what the robot sees from its start
            row = _row(grid_f, keys, x, y)
            n_seen = 0
            if count[row] > 0:
                _, n_seen, _ = _surroundings(segs, table, count, row, x, y, reach, seen)
            ist[STARTED] = 1
        pending = ist[PENDING]
        status = 0
        clearance, frac, may_touch = 0.0, 0.0, False
        while True:
            if pending == AWAIT_CONTACT:  # pymunk answered: the step's pose is judged on
                pending = 0
                ist[PENDING] = 0
                if ist[CONTACT_IN] != 0:
                    status = COLLIDED
                    break
            else:
                if pending == AWAIT_OOB:  # this step's pose touched a border: Python gave its OOB
                    pending = 0
                    ist[PENDING] = 0
                    clearance = fst[PENDING_CLEAR]
                    frac = fst[FRAC_IN]
                    if ist[PENDING_NEAR] != 0 and not frac > 1e-12:  # max(frac, 1e-12) by a border
                        frac = 1e-12
                    may_touch = ist[MAY_TOUCH] != 0
                else:
                    if has_noise and k - ist[NOISE_BASE] >= noise.shape[0]:
                        status = NEED_NOISE
                        break
                    out = reads[k]
                    row_k = k - ist[NOISE_BASE]
                    _sense(segs, seen, n_seen, frames, ir_table, params, x, y, c, s, noise, row_k,
                           has_noise, scaled, out)  # fmt: skip
                    if misreads:
                        _misread(out, params, gain_bias, stuck_sensor)
                    for q in range(len(in_slots)):
                        v[in_slots[q]] = _convert(out[columns[q]], conversion, edges, bins)
                    before[:] = v
                    enps_step(v, ints, layout, consts, shares, produced, active, stack)
                    k += 1
                    if record:
                        variables[k - 1] = v
                    left = v[left_slot]
                    right = v[right_slot]
                    finite = True
                    for q in range(len(v)):
                        if not math.isfinite(v[q]):
                            finite = False
                            break
                    if not finite:
                        wheels[k - 1, 0] = math.nan
                        wheels[k - 1, 1] = math.nan
                        trace[k, 0], trace[k, 1], trace[k, 2], trace[k, 3] = x, y, c, s
                        trace[k, 4], trace[k, 5] = lat, 0.0
                        fst[RAW_LEFT], fst[RAW_RIGHT] = left, right
                        status = ERROR
                        break
                    left = _clamp(left, vmax)
                    right = _clamp(right, vmax)
                    if wheel_gains:  # Faults.wheels: the gains, then the motors' limit again
                        left = _clamp(params[P_LEFT_GAIN] * left, vmax)
                        right = _clamp(params[P_RIGHT_GAIN] * right, vmax)
                    wheels[k - 1, 0] = left
                    wheels[k - 1, 1] = right
                    x, y, c, s = _arc_step(x, y, c, s, left, right, params, terms, sin_c, cos_c)
                    seg, prog, lat = _track(spine, seg, x, y, window)
                    row = _row(grid_f, keys, x, y)
                    near = count[row] > 0
                    may_touch = False
                    if near:
                        border, n_seen, solid = _surroundings(
                            segs, table, count, row, x, y, reach, seen
                        )
                        clearance = border - r
                        may_touch = solid and _may_touch(solids, x, y, r, margin)
                    else:
                        clearance = half_width - abs(lat) - r
                        n_seen = 0
                    if clearance < 0.0:
                        fst[PENDING_CLEAR] = clearance
                        ist[PENDING] = AWAIT_OOB
                        ist[PENDING_NEAR] = 1 if near else 0
                        ist[MAY_TOUCH] = 1 if may_touch else 0
                        status = NEED_OOB
                        break
                    frac = 0.0
                trace[k, 0], trace[k, 1], trace[k, 2], trace[k, 3] = x, y, c, s
                trace[k, 4], trace[k, 5] = lat, frac
                if clearance < min_clear:
                    min_clear = clearance
                if frac > tolerance:
                    status = OFF
                    break
                if may_touch:
                    ist[PENDING] = AWAIT_CONTACT
                    status = NEED_CONTACT
                    break
            if prog >= goal:
                status = PASS
                break
            if prog > best + params[P_STUCK_DIST]:
                best = prog
                best_step = k
            elif k - best_step >= stuck_steps:
                status = STUCK
                break
            if k >= max_steps:
                status = TIMEOUT
                break
        fst[X], fst[Y], fst[C], fst[S] = x, y, c, s
        fst[PROG], fst[LAT], fst[MIN_CLEAR], fst[BEST] = prog, lat, min_clear, best
        ist[SEG], ist[BEST_STEP], ist[K], ist[N_SEEN] = seg, best_step, k, n_seen
        return status

    return episode


episode = _keyed_episode(SOURCE_KEY)


@jit
def grid_pairs(
    pax: F, pay: F, pex: F, pey: F, pee: F, reach: F, owner: I, x0: float, y0: float, h: float,
    ny: int, n: int, span: int, out: I,
) -> int:  # fmt: skip  # pragma: no cover - compiled
    """:meth:`._geometry.Grid.build`'s cell test for every segment piece: each cell of the
    (2·span + 1)² window around the piece's start whose centre lies within the piece's reach
    gives the pair ``cell·(n + 1) + owner`` (written to ``out``; their number is returned).
    The same operations as the vectorised form, so the same cells."""
    m = 0
    for p in range(len(pax)):
        cx0 = np.int64(np.floor((pax[p] - x0) / h))
        cy0 = np.int64(np.floor((pay[p] - y0) / h))
        r2 = reach[p] * reach[p]
        ax, ay, ex, ey, ee = pax[p], pay[p], pex[p], pey[p], pee[p]
        for dx in range(-span, span + 1):
            cx = cx0 + dx
            wx = (x0 + (cx + 0.5) * h) - ax
            for dy in range(-span, span + 1):
                cy = cy0 + dy
                wy = (y0 + (cy + 0.5) * h) - ay
                if _project(wx, wy, ex, ey, ee)[1] <= r2:
                    out[m] = (cx * ny + cy) * (n + 1) + owner[p]
                    m += 1
    return m


@jit
def grid_cells(
    pairs: I, n: int, cells: int, dummy: int
) -> tuple[I, I, NDArray[np.int32], NDArray[np.int32]]:  # pragma: no cover - compiled
    """The table :meth:`._geometry.Grid.build` makes of :func:`grid_pairs`' ``pairs``, without
    sorting them: the ``cells`` of the grid are counted densely, and since pieces come in
    segment order, each cell receives its segments in increasing order and a repeat is
    always its last entry.  Returns ``keys`` (occupied cells, increasing), ``count`` (one
    more row, 0: the empty row), ``table`` and its entries row after row: what sorting the
    unique pairs gives.  A pair off the grid (never, with Grid.build's padding) makes
    ``keys`` empty: the caller then sorts."""
    last = np.full(cells, -1, dtype=np.int64)
    per_cell = np.zeros(cells, dtype=np.int64)
    unique = np.empty(len(pairs), dtype=np.bool_)
    for q in range(len(pairs)):
        cell, seg = pairs[q] // (n + 1), pairs[q] % (n + 1)
        if cell < 0 or cell >= cells:
            empty = np.zeros(0, dtype=np.int64)
            return empty, empty, np.zeros((0, 0), np.int32), np.zeros(0, np.int32)
        unique[q] = last[cell] != seg
        if unique[q]:
            last[cell] = seg
            per_cell[cell] += 1
    row_of = np.full(cells, -1, dtype=np.int64)
    rows = 0
    widest = 1
    for c in range(cells):
        if per_cell[c] > 0:
            row_of[c] = rows
            rows += 1
            widest = max(widest, per_cell[c])
    keys = np.empty(rows, dtype=np.int64)
    count = np.zeros(rows + 1, dtype=np.int64)
    for c in range(cells):
        if row_of[c] >= 0:
            keys[row_of[c]] = c
            count[row_of[c]] = per_cell[c]
    table = np.full((rows + 1, widest), dummy, dtype=np.int32)
    fill = np.zeros(rows, dtype=np.int64)
    for q in range(len(pairs)):  # in order: each cell's segments stay increasing
        if unique[q]:
            row = row_of[pairs[q] // (n + 1)]
            table[row, fill[row]] = pairs[q] % (n + 1)
            fill[row] += 1
    flat = np.empty(int(np.sum(count)), dtype=np.int32)
    at = 0
    for row in range(rows):
        for k in range(count[row]):
            flat[at] = table[row, k]
            at += 1
    return keys, count, table, flat
