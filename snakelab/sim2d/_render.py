"""Compiled loops of the head camera and the DVS (:mod:`snakelab.sim2d.camera`,
:mod:`snakelab.sim2d.dvs`): the same arithmetic as their numpy code, one pass per frame.

The wall-following task (thesis §6.5) renders a 128×128 event frame (Table A.5) every 50 ms
control step (Table A.2); with the numpy renderer that frame was most of the training's time.

The numpy renderer (``Camera._render_numpy``) builds the image from (W, K) ray–object arrays
and (H, W) temporaries; these kernels compute the same numbers column by column without them:

- :func:`segment_layers`: per column, the ray–segment hits (and the ray–circle hits, computed
  in numpy) nearer than ``max_depth``, the nearest ``max_layers`` of them sorted by depth (the
  numpy code's ``argpartition`` + ``argsort``). Two hits at exactly the same depth make the
  numpy order implementation-defined, so the kernel reports them and the camera renders that
  frame with the numpy code.
- :func:`fog_exponent`: the argument of the distance fog's exp per layer (the exp in numpy).
- :func:`fill_frame`: sky, floor checkerboard and the wall and cylinder layers of every column
  (occlusion, texture, cap, shading) into a float32 RGB image and a depth map; optionally the
  luminance (ITU-R BT.601, in float32 as :func:`~snakelab.sim2d.camera.luminance` computes
  it), without the image.
- :func:`polarity`: the DVS event rule on two log-intensity frames.

Every product, sum and rounding is done in the order and precision of the numpy code, so the
results are bit-identical (``tests/test_dvs_path.py`` compares them on many scenes and
poses). The transcendental functions (the fog's ``exp``, a cylinder's ``arctan2`` and ``cos``,
the DVS's ``log``) stay in numpy, on arrays of the numpy code's shapes: their implementations
can differ from the C library's in the last bit.

- :func:`ball`: the target ball over the frame (its box computed in Python, as before).
- :func:`red_mask`: the target mask of a float32 frame.
- :func:`circle_hits`: the cylinders' hits and the arguments of their angles (the arctan2 in
  numpy).

:data:`FAST` says whether the camera uses these kernels: only when numba compiles them
(``ENGINE == "numba"``); interpreted, they would be far slower than numpy. Tests set it to
``False`` to run the numpy code. Units as in :mod:`snakelab.sim2d.camera`.
"""

from __future__ import annotations

import math

import numpy as np

from snakelab._jit import ENGINE
from snakelab._jit import inline as _inline
from snakelab._jit import jit as _jit

__all__ = ["FAST", "ball", "circle_hits", "fill_frame", "fog_exponent", "polarity",
           "red_mask", "segment_layers"]

#: Use the compiled kernels (only when numba is installed); ``False``: the numpy code.
FAST = ENGINE == "numba"


@_inline
def _keep(depth, coord, index, w, kept, t, s, k):
    """Insert hit (t, s, k) into ray w's sorted list of ``kept`` hits (at most depth.shape[1]).
    Returns the new length and whether t equals a kept t (or the dropped last one)."""
    L = depth.shape[1]
    if kept == L:
        last = depth[w, L - 1]
        if t > last:
            return kept, False
        if t == last:
            return kept, True
        j = L - 1
    else:
        j = kept
        kept += 1
    while j > 0 and depth[w, j - 1] > t:
        depth[w, j] = depth[w, j - 1]
        coord[w, j] = coord[w, j - 1]
        index[w, j] = index[w, j - 1]
        j -= 1
    depth[w, j] = t
    coord[w, j] = s
    index[w, j] = k
    return kept, j > 0 and depth[w, j - 1] == t


@_jit
def segment_layers(cx, cy, dx, dy, seg, circ_t, max_depth, depth, coord, index, count):
    """Per ray w (origin (cx, cy), direction (dx[w], dy[w])), the segments and circles it hits
    at 0 < t ≤ max_depth, nearest first.

    ``circ_t`` (W, C) holds the rays' circle hits (``inf``: a miss; the numpy code's
    ``_circ_hits``). Writes depth[w, j] (t, ``inf`` past the hits), coord[w, j] (for a segment
    the position s ∈ [0, 1] along it), index[w, j] (segment k, or circle c as K + c) for the
    nearest ``depth.shape[1]`` hits, and count[w] (all hits of ray w). Returns ``True`` when
    two kept hits of a ray (or the last kept one and a dropped one) have exactly the same t
    (their order is then not defined).
    """
    W = dx.shape[0]
    K = seg.shape[0]
    C = circ_t.shape[1]
    L = depth.shape[1]
    tie = False
    for w in range(W):
        dxw = dx[w]
        dyw = dy[w]
        cnt = 0
        kept = 0
        for k in range(K):
            px = seg[k, 0]
            py = seg[k, 1]
            ex = seg[k, 2] - px
            ey = seg[k, 3] - py
            wx = px - cx
            wy = py - cy
            den = dxw * ey - dyw * ex
            inv = 1.0 / den
            t = (wx * ey - wy * ex) * inv
            s = (wx * dyw - wy * dxw) * inv
            if not (t > 0 and s >= 0 and s <= 1 and math.isfinite(inv)):
                continue
            if not t <= max_depth:                 # far (or inf): a miss
                continue
            cnt += 1
            kept, same = _keep(depth, coord, index, w, kept, t, s, k)
            tie = tie or same
        for c in range(C):
            t = circ_t[w, c]
            if not t <= max_depth:
                continue
            cnt += 1
            kept, same = _keep(depth, coord, index, w, kept, t, 0.0, K + c)
            tie = tie or same
        for j in range(kept, L):
            depth[w, j] = np.inf
            coord[w, j] = 0.0
            index[w, j] = 0
        count[w] = cnt
    return tie


@_jit
def fog_exponent(depth_l, fog_distance, out):
    """out[w, j] = −z/fog_distance for the first out.shape[1] layers (z = 1 past the hits), the
    argument of the fog's exp as the numpy code forms it."""
    W, n = out.shape
    for w in range(W):
        for j in range(n):
            z = depth_l[w, j]
            out[w, j] = -(z if math.isfinite(z) else 1.0) / fog_distance


@_inline
def _mod2(x):
    """x % 2 (Python's and numpy's remainder, sign of the divisor) for a whole number x, exactly
    and without a call to fmod: x/2 and 2·floor(x/2) are exact in binary floating point."""
    return x - 2.0 * np.floor(x * 0.5)


@_inline
def _square_integral(x):
    """∫₀ˣ q, q(x) = floor(x) mod 2 (the texture's 0/1 square wave of period 2):
    floor(x/2) + max(0, x − 2·floor(x/2) − 1)."""
    fl = np.floor(x * 0.5)
    return fl + max(0.0, x - 2.0 * fl - 1.0)


@_inline
def _square_mean(a, b):
    """The mean of q over [a, b] (a ≤ b; q at the midpoint for an empty interval)."""
    if b - a < 1e-12:
        return _mod2(np.floor(0.5 * (a + b)))
    return (_square_integral(b) - _square_integral(a)) / (b - a)


@_inline
def _segment_mean(seg, k, cx, cy, dxw, dyw, hlx, hly, length, inv_stripe):
    """The mean of the square wave along segment k over a column's footprint: the texture
    coordinate (squares) where the column's two edge rays, d ∓ (hlx, hly), meet the segment's
    line; 0.5 where an edge ray misses the line (parallel, behind) or the footprint spans more
    than 64 squares."""
    px = seg[k, 0]
    py = seg[k, 1]
    ex = seg[k, 2] - px
    ey = seg[k, 3] - py
    wx = px - cx
    wy = py - cy
    dxa = dxw - hlx
    dya = dyw - hly
    dxb = dxw + hlx
    dyb = dyw + hly
    ia = 1.0 / (dxa * ey - dya * ex)
    ib = 1.0 / (dxb * ey - dyb * ex)
    ta = (wx * ey - wy * ex) * ia
    tb = (wx * ey - wy * ex) * ib
    ua = (wx * dya - wy * dxa) * ia * length * inv_stripe
    ub = (wx * dyb - wy * dxb) * ib * length * inv_stripe
    lo = min(ua, ub)
    hi = max(ua, ub)
    if not (ta > 0 and tb > 0 and math.isfinite(lo) and math.isfinite(hi) and hi - lo <= 64.0):
        return 0.5
    return _square_mean(lo, hi)


@_inline
def _span_mean(c, z0, z1, d, hl):
    """The mean of the square wave over the range of c + z·(d ± hl) for z ∈ {z0, z1} (the
    footprint's extent along one floor axis); 0.5 where the range is not finite or spans
    more than 64 squares."""
    a0 = c + z0 * (d - hl)
    a1 = c + z0 * (d + hl)
    a2 = c + z1 * (d - hl)
    a3 = c + z1 * (d + hl)
    if not (math.isfinite(a0) and math.isfinite(a1) and math.isfinite(a2)
            and math.isfinite(a3)):
        return 0.5
    lo = min(min(a0, a1), min(a2, a3))
    hi = max(max(a0, a1), max(a2, a3))
    if not hi - lo <= 64.0:
        return 0.5
    return _square_mean(lo, hi)


@_inline
def _floor_mean(cx, cy, dxw, dyw, hlx, hly, z0, z1):
    """The mean of the floor's 1 m checkerboard (floor(x) + floor(y) mod 2) over a pixel's
    footprint: the box (aligned with the floor's squares) around the four points where the
    column's edge rays d ∓ (hlx, hly) meet the floor at the row's edge depths z0 and z1, as
    m_x + m_y − 2·m_x·m_y from the means of the two square waves."""
    mx = _span_mean(cx, z0, z1, dxw, hlx)
    my = _span_mean(cy, z0, z1, dyw, hly)
    return mx + my - 2.0 * mx * my


@_jit
def fill_frame(cx, cy, dx, dy, row_slope, n, depth_l, coord_l, index_l, fog, fog_floor,
               seg_len, seg_shade, seg_height, seg_color, circ_tex, circ_shade, circ_height,
               circ_color,
               focal, mount_height, inv_stripe, cap, texture_low, texture_step, cap_brightness,
               floor_row0, floor_z, floor_base, floor_amp, floor_tint, sky,
               label, layer, img, want_img, depth, lum, want_lum,
               area, seg, hlx, hly, half_px, floor_area, floor_near, floor_far):
    """Render one frame: sky, floor, and the first ``n`` wall layers of every column
    (:func:`segment_layers`' output; ``fog`` (W, n) the exp of :func:`fog_exponent`: the fog
    factor is fog_floor + (1 − fog_floor)·fog). A segment's texture coordinate is s·length,
    its shade per segment; a circle's (``circ_tex``, ``circ_shade``, (W, C)) per ray.

    Writes depth (H, W) (m, ``inf`` for the sky), with ``want_img`` img (H, W, 3) float32 and
    with ``want_lum`` lum (H, W) float32 (0.299 R + 0.587 G + 0.114 B in float32, from the
    float32 colours). ``label`` (H, W) int32 and ``layer`` (W, ≥ n, 6) float64 are scratch space.

    With ``area`` the wall texture is area-sampled: a pixel shows the mean of the checkerboard
    over its footprint (the box filter of a checkerboard, m_x + m_y − 2·m_x·m_y from the means
    of the two square waves), along a segment between the column's edge rays (``seg`` (K, 4)
    the segments, (hlx, hly) half a column's step of the ray direction, :func:`_segment_mean`)
    and up the wall over the row's height z·``half_px``·2; a cylinder's texture is filtered up
    only. Without it (point sampling) a pixel shows the square at its centre. With
    ``floor_area`` the floor's checkerboard is area-sampled too (:func:`_floor_mean`, between the
    row's edge depths ``floor_near``/``floor_far`` and the column's edge rays).
    """
    H = depth.shape[0]
    W = depth.shape[1]
    c0 = H / 2 - 0.5
    fmh = focal * mount_height
    l0 = np.float32(0.299)
    l1 = np.float32(0.587)
    l2 = np.float32(0.114)
    s0 = np.float32(sky[0])
    s1 = np.float32(sky[1])
    s2 = np.float32(sky[2])
    for v in range(H):
        for w in range(W):
            label[v, w] = -1
    # per column, the rows of each wall layer, nearest first: layer j shows in
    # [top_j, min(bot_j + 1, min_{i<j} top_i)) (the intervals are disjoint)
    for w in range(W):
        prev = H + 1.0
        for j in range(n):
            z = depth_l[w, j]
            if not math.isfinite(z):
                break
            k = index_l[w, j]
            K = seg_height.shape[0]
            if k < K:
                hk = seg_height[k]
            else:
                hk = circ_height[k - K]
            top = np.ceil(c0 - focal * (hk - mount_height) / z)
            bot = np.floor(c0 + fmh / z)
            stop = min(bot + 1, prev)
            prev = min(prev, top)
            a0 = int(min(max(top, 0.0), H))
            b0 = int(min(max(stop, 0.0), H))
            if a0 >= b0:
                continue
            f = fog_floor + (1.0 - fog_floor) * fog[w, j]
            if k < K:
                sf = seg_shade[k] * f
                layer[w, j, 1] = seg_color[k, 0] * sf
                layer[w, j, 2] = seg_color[k, 1] * sf
                layer[w, j, 3] = seg_color[k, 2] * sf
                if area:
                    layer[w, j, 4] = _segment_mean(seg, k, cx, cy, dx[w], dy[w], hlx, hly,
                                                   seg_len[k], inv_stripe)
                else:
                    layer[w, j, 4] = np.floor(coord_l[w, j] * seg_len[k] * inv_stripe)
            else:
                c = k - K
                sf = circ_shade[w, c] * f
                layer[w, j, 1] = circ_color[c, 0] * sf
                layer[w, j, 2] = circ_color[c, 1] * sf
                layer[w, j, 3] = circ_color[c, 2] * sf
                if area:
                    layer[w, j, 4] = _mod2(np.floor(circ_tex[w, c] * inv_stripe))
                else:
                    layer[w, j, 4] = np.floor(circ_tex[w, c] * inv_stripe)
            layer[w, j, 0] = z
            layer[w, j, 5] = hk - cap
            for v in range(a0, b0):
                label[v, w] = j
    # every pixel once, row by row
    for v in range(H):
        floor = v >= floor_row0
        if floor:
            fz = floor_z[v - floor_row0]
            fb = floor_base[v - floor_row0]
            fa = floor_amp[v - floor_row0]
        else:
            fz = fb = fa = 0.0
        rs = row_slope[v]
        for w in range(W):
            j = label[v, w]
            if j >= 0:
                z = layer[w, j, 0]
                h = mount_height + rs * z
                if area:
                    hv = h * inv_stripe
                    dv = z * half_px * inv_stripe
                    mx = layer[w, j, 4]
                    my = _square_mean(hv - dv, hv + dv)
                    checks = mx + my - 2.0 * mx * my
                else:
                    checks = _mod2(layer[w, j, 4] + np.floor(h * inv_stripe))
                pattern = checks * texture_step + texture_low
                if h > layer[w, j, 5]:
                    pattern = cap_brightness
                r = np.float32(layer[w, j, 1] * pattern)
                g = np.float32(layer[w, j, 2] * pattern)
                b = np.float32(layer[w, j, 3] * pattern)
                depth[v, w] = z
            elif floor:
                if floor_area:
                    checker = _floor_mean(cx, cy, dx[w], dy[w], hlx, hly,
                                          floor_near[v - floor_row0], floor_far[v - floor_row0])
                else:
                    checker = _mod2(np.floor(cx + fz * dx[w]) + np.floor(cy + fz * dy[w]))
                lf = fb + fa * checker
                r = np.float32(lf * floor_tint[0])
                g = np.float32(lf * floor_tint[1])
                b = np.float32(lf * floor_tint[2])
                depth[v, w] = fz
            else:
                r = s0
                g = s1
                b = s2
                depth[v, w] = np.inf
            if want_img:
                img[v, w, 0] = r
                img[v, w, 1] = g
                img[v, w, 2] = b
            if want_lum:
                lum[v, w] = r * l0 + g * l1 + b * l2


@_jit
def ball(P0, P1, P2, q, r, col_slope, row_slope, u0, u1, v0, v1, light, color, ambient, diffuse,
         img, depth):  # pragma: no cover - compiled
    """Draw the target ball into ``img`` and ``depth`` where it is nearer than what is there,
    as ``Camera._ball``'s numpy code does on the box (rows v0:v1, columns u0:u1).

    Per pixel with column slope a and row slope b: dd = 1 + a² + b², dp = P₀ + a·P₁ + b·P₂,
    disc = dp² − dd·q (q = |P|² − r²); a hit where disc > 0 at t = (dp − √disc)/dd, drawn when
    0 < t < depth; the Lambert shade of its normal ((t, t·a, t·b) − P)/r against ``light``
    (n·light summed in the order of its three terms, clipped to [0, 1]) times the float32
    ``color``. Returns the number of pixels drawn."""
    drawn = 0
    for v in range(v0, v1):
        b = row_slope[v]
        for u in range(u0, u1):
            a = col_slope[u]
            dd = 1.0 + a * a + b * b
            dp = P0 + a * P1 + b * P2
            disc = dp * dp - dd * q
            if not disc > 0:
                continue
            t = (dp - math.sqrt(disc)) / dd
            if not (t > 0 and t < depth[v, u]):
                continue
            lam = (((t - P0) / r * light[0] + (t * a - P1) / r * light[1])
                   + (t * b - P2) / r * light[2])
            lam = min(max(lam, 0.0), 1.0)
            shade = ambient + diffuse * lam
            for k in range(3):
                img[v, u, k] = np.float64(color[k]) * shade
            depth[v, u] = t
            drawn += 1
    return drawn


@_jit
def circle_hits(cx, cy, dx, dy, circ, t_out, y_arg, x_arg):  # pragma: no cover - compiled
    """The rays' first crossings of the circles, as :func:`~snakelab.sim2d.rays._circ_hits`
    computes them for one origin (cx, cy) and the (W,) directions (dx, dy), into ``t_out``
    (W, C) (inf = miss); and the arguments of the hit points' angle about each centre,
    ``y_arg`` = (cy + t·dy) − c_y and ``x_arg`` = (cx + t·dx) − c_x with t = 0 on a miss (the
    camera's arctan2 of them stays in numpy)."""
    W = dx.shape[0]
    for j in range(circ.shape[0]):
        wx = cx - circ[j, 0]
        wy = cy - circ[j, 1]
        c = wx * wx + wy * wy - circ[j, 2] * circ[j, 2]
        for w in range(W):
            a = dx[w] * dx[w] + dy[w] * dy[w]
            b = dx[w] * wx + dy[w] * wy
            disc = b * b - a * c
            sq = math.sqrt(disc) if disc >= 0 else math.nan
            t0 = (-b - sq) / a
            t1 = (-b + sq) / a
            t = t0 if t0 > 0 else t1
            hit = t if (disc >= 0 and t > 0) else math.inf
            t_out[w, j] = hit
            tt = hit if math.isfinite(hit) else 0.0
            y_arg[w, j] = cy + tt * dy[w] - circ[j, 1]
            x_arg[w, j] = cx + tt * dx[w] - circ[j, 0]


@_jit
def red_mask(img, threshold, out):  # pragma: no cover - compiled
    """out = (R > threshold) & (R > 2·max(G, B)) per pixel of a float32 (H, W, 3) image, as
    :func:`~snakelab.sim2d.camera.red_mask` computes it in numpy (in float32: ``threshold``
    given as a float32 number; a NaN channel makes the pixel False, as np.maximum's NaN does)."""
    H, W = out.shape
    for v in range(H):
        for u in range(W):
            r = np.float64(img[v, u, 0])
            g = np.float64(img[v, u, 1])
            b = np.float64(img[v, u, 2])
            out[v, u] = r > threshold and g == g and b == b and r > 2.0 * max(g, b)


@_jit
def polarity(logi, prev, threshold, events):
    """events = +1 where logi − prev > threshold, −1 where < −threshold, else 0 (int8); the
    difference in the frames' precision, ``threshold`` given in it (float32 frames: float32)."""
    H, W = logi.shape
    neg = -threshold
    for v in range(H):
        for w in range(W):
            d = logi[v, w] - prev[v, w]
            if d > threshold:
                events[v, w] = 1
            elif d < neg:
                events[v, w] = -1
            else:
                events[v, w] = 0
