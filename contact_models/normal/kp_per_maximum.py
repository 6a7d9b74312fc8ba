"""One KP patch per local maximum of the normal overlap, with the continuous split/merge scheme: compiled.

:func:`kp_patches_per_maximum` (below; its docstring states the scheme) is the object path and the tested
reference of the compiled :func:`kp_per_maximum`, which gives the same patches in arrays:

* ``mp[k, :N_MP]`` per patch k (in u order): peak overlap ``MP_DELTA`` [m], peak strip ``MP_PEAK``, threshold
  ``MP_THRESHOLD`` [m], separation weight ``MP_WEIGHT``, membership-weighted ``MP_AREA`` [m^2] and
  ``MP_WIDTH`` [m], basin id ``MP_BASIN``, parent basin ``MP_PARENT`` (-1: none), ``MP_OWN_AREA``,
  ``MP_OWN_WIDTH`` (the basin's own strips, unweighted);
* ``member[k, j]``: the membership of strip j in patch k (0 outside it);
* ``L[j]``, ``cw[j]``: KP half-length and contact width of strip j.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
from scipy.ndimage import maximum_filter1d

__all__ = ["MaxPatch", "kp_patches_per_maximum", "kp_per_maximum", "MP_DELTA", "MP_PEAK", "MP_THRESHOLD", "MP_WEIGHT", "MP_AREA", "MP_WIDTH", "MP_BASIN",
           "MP_PARENT", "MP_OWN_AREA", "MP_OWN_WIDTH", "N_MP", "MAX_PEAKS"]

(MP_DELTA, MP_PEAK, MP_THRESHOLD, MP_WEIGHT, MP_AREA, MP_WIDTH, MP_BASIN, MP_PARENT, MP_OWN_AREA,
 MP_OWN_WIDTH) = range(10)
N_MP = 10
MAX_PEAKS = 8
_PEAK_WINDOW = 5


@numba.njit(cache=True)
def _smoothstep(x):  # pragma: no cover - compiled
    x = min(max(x, 0.0), 1.0)
    return x * x * (3.0 - 2.0 * x)


@numba.njit(cache=True)
def _strips(d, t_strip, radius, gamma, n, du, L, cw, La2):  # pragma: no cover - compiled
    """KP half-lengths, contact widths (edges interpolated) and 2 L w of every strip for thresholds t_strip."""
    for j in range(n):
        cg = math.cos(gamma[j])
        f = d[j] - t_strip[j]
        fp = f if f > 0.0 else 0.0
        L[j] = math.sqrt(2.0 * radius[j] / cg * fp)
        La2[j] = 2.0 * L[j] * du / cg
    for j in range(n):
        f = d[j] - t_strip[j]
        if not f > 0.0:
            cw[j] = 0.0
            continue
        fl = d[j - 1] - t_strip[j - 1] if j > 0 else -1.0
        fr = d[j + 1] - t_strip[j + 1] if j < n - 1 else -1.0
        hl = 0.5 if fl > 0.0 else min(1.0, f / (f - fl))
        hr = 0.5 if fr > 0.0 else min(1.0, f / (f - fr))
        cw[j] = du / math.cos(gamma[j]) * (hl + hr)


@numba.njit(cache=True)
def kp_per_maximum(d, radius, gamma, n, du, eps, mp, member, L, cw, La2, t_strip):  # pragma: no cover - compiled
    """KP patches of the overlap ``d[:n]`` (module docstring); returns their number (rows of mp, member)."""
    anyp = False
    for j in range(n):
        if d[j] > 0.0:
            anyp = True
            break
    if n == 0 or not anyp:
        return 0
    # candidate maxima: the largest within +-window, positive, rising from the left
    peaks = np.empty(n, dtype=np.int64)
    npk = 0
    for i in range(n):
        if not d[i] > 0.0 or (i > 0 and not d[i] > d[i - 1]):
            continue
        ok = True
        for q in range(max(0, i - _PEAK_WINDOW), min(n, i + _PEAK_WINDOW + 1)):
            if d[q] > d[i]:
                ok = False
                break
        if ok:
            peaks[npk] = i
            npk += 1
    if npk == 0:
        k = 0
        for j in range(n):
            if d[j] > d[k]:
                k = j
        peaks[0] = k
        npk = 1
    if npk == 1:  # one maximum: a plain KP patch
        p = peaks[0]
        t = (1.0 - eps) * d[p]
        for j in range(n):
            t_strip[j] = t
        _strips(d, t_strip, radius, gamma, n, du, L, cw, La2)
        area = 0.0
        width = 0.0
        for j in range(n):
            if d[j] - t > 0.0:
                member[0, j] = 1.0
                area += La2[j]
                width += cw[j]
            else:
                member[0, j] = 0.0
        if not (area > 0.0 and width > 0.0):
            return 0
        r = mp[0]
        r[MP_DELTA], r[MP_PEAK], r[MP_THRESHOLD], r[MP_WEIGHT] = d[p], p, t, 1.0
        r[MP_AREA], r[MP_WIDTH], r[MP_BASIN], r[MP_PARENT] = area, width, 0, -1
        r[MP_OWN_AREA], r[MP_OWN_WIDTH] = area, width
        return 1
    # the highest MAX_PEAKS maxima (stable order of height), then in u order
    order = peaks[:npk].copy()
    for i in range(1, npk):  # insertion sort by descending height, stable
        v = order[i]
        q = i - 1
        while q >= 0 and d[order[q]] < d[v]:
            order[q + 1] = order[q]
            q -= 1
        order[q + 1] = v
    npk = min(npk, MAX_PEAKS, member.shape[0])
    order = order[:npk]
    pk = np.sort(order)
    # basins: split at the (first) minimum of d between consecutive peaks
    bounds = np.empty(npk + 1, dtype=np.int64)
    bounds[0] = 0
    for i in range(npk - 1):
        p, q = pk[i], pk[i + 1]
        k = p
        for j in range(p, q + 1):
            if d[j] < d[k]:
                k = j
        bounds[i + 1] = k
    bounds[npk] = n
    w_of = np.ones(npk)
    par_of = np.full(npk, -1, dtype=np.int64)
    for p in order:  # prominence and parent, in descending height
        dp = d[p]
        col = -np.inf
        parent = -1
        jl = -1
        for j in range(p - 1, -1, -1):
            if d[j] > dp:
                jl = j
                break
        if jl >= 0:
            c = d[jl]
            for j in range(jl, p + 1):
                c = min(c, d[j])
            if c > col:
                col = c
                parent = _basin_at(bounds, npk, n, jl)
        jr = -1
        for j in range(p + 1, n):
            if d[j] > dp:
                jr = j
                break
        if jr >= 0:
            c = d[p]
            for j in range(p, jr + 1):
                c = min(c, d[j])
            if c > col:
                col = c
                parent = _basin_at(bounds, npk, n, jr)
        k = 0
        while pk[k] != p:
            k += 1
        if parent < 0 or parent == k:
            w_of[k] = 1.0
            par_of[k] = -1
        else:
            w_of[k] = _smoothstep((dp - max(col, 0.0)) / (eps * dp))
            par_of[k] = parent
    thr = np.zeros(npk)
    for p in order:
        k = 0
        while pk[k] != p:
            k += 1
        own = (1.0 - eps) * d[p]
        thr[k] = own if par_of[k] < 0 else w_of[k] * own + (1.0 - w_of[k]) * thr[par_of[k]]
    share = np.zeros((npk, npk))  # share[b, k]: membership of basin b's strips in patch k
    for b in range(npk):
        rem = 1.0
        cur = b
        while cur >= 0 and rem > 1e-15:
            share[b, cur] += rem * w_of[cur]
            rem *= 1.0 - w_of[cur]
            cur = par_of[cur]
    for b in range(npk):
        for j in range(bounds[b], bounds[b + 1]):
            t_strip[j] = thr[b]
    _strips(d, t_strip, radius, gamma, n, du, L, cw, La2)
    out = 0
    for k in range(npk):
        area = 0.0
        width = 0.0
        anym = False
        for b in range(npk):
            m_b = share[b, k]
            for j in range(bounds[b], bounds[b + 1]):
                on = d[j] - t_strip[j] > 0.0
                v = m_b if (on and m_b > 0.0) else 0.0
                member[out, j] = v
                if v > 0.0:
                    anym = True
                    area += v * La2[j]
                    width += v * cw[j]
        own_area = 0.0
        own_width = 0.0
        for j in range(bounds[k], bounds[k + 1]):
            if d[j] - t_strip[j] > 0.0:
                own_area += La2[j]
                own_width += cw[j]
        if not anym:
            continue
        if not (area > 0.0 and width > 0.0) and not (own_area > 0.0 and own_width > 0.0):
            continue
        r = mp[out]
        r[MP_DELTA], r[MP_PEAK], r[MP_THRESHOLD], r[MP_WEIGHT] = d[pk[k]], pk[k], thr[k], w_of[k]
        r[MP_AREA], r[MP_WIDTH], r[MP_BASIN], r[MP_PARENT] = area, width, k, par_of[k]
        r[MP_OWN_AREA], r[MP_OWN_WIDTH] = own_area, own_width
        out += 1
    return out


@numba.njit(cache=True)
def _basin_at(bounds, npk, n, j):  # pragma: no cover - compiled
    """searchsorted(bounds, j, "right") - 1, the last basin for j >= n."""
    if j >= n:
        return npk - 1
    k = 0
    while k + 1 <= npk and bounds[k + 1] <= j:
        k += 1
    return k


# -- one patch per local maximum of the normal overlap (MUBODyn-like, extended KP) ----------------
@dataclass(frozen=True, eq=False)
class MaxPatch:
    """KP patch of one local maximum of the normal overlap (see :func:`kp_patches_per_maximum`).

    Attributes
    ----------
    index : numpy.ndarray of int
        Strips (indices into the input arrays) that belong to the patch, sorted.
    weight : numpy.ndarray
        Their membership in this patch, (0, 1] (< 1 for strips shared with a neighbour).
    half_length : numpy.ndarray
        KP half-length ``L = sqrt(2 R/cos(g) (d - t))`` of those strips [m].
    strip_width : numpy.ndarray
        Contact width of those strips along the surface [m] (edge strips interpolated).
    delta : float
        Peak normal overlap of the maximum [m].
    i_peak : int
        Strip index of the peak.
    threshold : float
        Overlap level ``t`` bounding the patch [m] (``(1 - eps) delta`` for a separate patch).
    separation_weight : float
        w in [0, 1]: 1 for a separate maximum, 0 for one that has merged into its parent.
    area, width : float
        Membership-weighted area [m^2] and width [m].
    basin : int
        Id of the maximum (basins are numbered from -u to +u).
    parent : int or None
        Basin id of the higher maximum this one merges into (None for a separate one).
    own_area, own_width : float
        Area [m^2] and width [m] of the basin's own strips above its threshold, unweighted
        (for force laws that must be evaluated on whole patches, see the pipeline).
    """

    index: np.ndarray
    weight: np.ndarray
    half_length: np.ndarray
    strip_width: np.ndarray
    delta: float
    i_peak: int
    threshold: float
    separation_weight: float
    area: float
    width: float
    basin: int = 0
    parent: int | None = None
    own_area: float = 0.0
    own_width: float = 0.0

    @property
    def equivalent_ellipse(self) -> tuple[float, float]:
        """(a, b) [m] with the patch's area and width (Fig. 5a): b = W/2, a = Area/(pi b)."""
        b = 0.5 * self.width
        return self.area / (math.pi * b), b

    @property
    def virtual_penetration(self) -> float:
        """``delta - threshold`` [m] (eps delta for a separate patch)."""
        return self.delta - self.threshold


def _strip_widths(f: np.ndarray, fp: np.ndarray, on: np.ndarray, w_strip: np.ndarray) -> np.ndarray:
    """Contact width of each strip [m]: half a strip towards a neighbour in contact; towards one out of
    contact, the distance to where f crosses zero (linear interpolation, up to a whole strip)."""
    n = f.size
    fl = np.empty(n)
    fr = np.empty(n)
    fl[0], fr[-1] = -1.0, -1.0
    fl[1:], fr[:-1] = f[:-1], f[1:]
    with np.errstate(divide="ignore", invalid="ignore"):
        hl_ = np.where(fl > 0.0, 0.5, np.minimum(1.0, fp / (f - fl)))
        hr_ = np.where(fr > 0.0, 0.5, np.minimum(1.0, fp / (f - fr)))
    return np.where(on, w_strip * (hl_ + hr_), 0.0)


def _single_max_patch(d, radius, gamma, du, eps, p) -> list:
    """Fast path of :func:`kp_patches_per_maximum` for a single maximum (no hand-over)."""
    t = (1.0 - eps) * d[p]
    f = d - t
    on = f > 0.0
    idx = np.flatnonzero(on)
    cg = np.cos(gamma)
    w_strip = du / cg
    fp = np.maximum(f, 0.0)
    cw = _strip_widths(f, fp, on, w_strip)
    L = np.sqrt(2.0 * radius[idx] / cg[idx] * fp[idx])
    area = float(np.sum(2.0 * L * w_strip[idx]))
    width = float(np.sum(cw[idx]))
    if not (area > 0.0 and width > 0.0):
        return []
    return [MaxPatch(index=idx, weight=np.ones(idx.size), half_length=L, strip_width=cw[idx], delta=float(d[p]),
                     i_peak=p, threshold=float(t), separation_weight=1.0, area=area, width=width, basin=0,
                     parent=None, own_area=area, own_width=width)]


def kp_patches_per_maximum(d: np.ndarray, radius: np.ndarray, gamma: np.ndarray, du: float, eps: float = 0.55,
                           peak_window: int = 5, max_peaks: int = 8) -> list[MaxPatch]:
    """One KP patch per local maximum of the normal overlap, with continuous merge/split (extended KP).

    Parameters
    ----------
    d : numpy.ndarray
        Overlap along the rail normal per rail grid strip [m] (positive = penetration; any
        sign elsewhere, e.g. over the gaps between interference intervals).
    radius : numpy.ndarray
        Rolling radius of the wheel point of each strip [m].
    gamma : numpy.ndarray
        Contact angle of each strip [rad].
    du : float
        Rail grid step [m]; strip width along the surface is ``du / cos(gamma)``.
    eps : float
        KP virtual-penetration factor.
    peak_window : int
        A local maximum must be the largest value within +-peak_window strips (grid noise).
    max_peaks : int
        At most this many maxima (the highest) are kept; lower ones join their neighbours.

    Returns
    -------
    list of MaxPatch, ordered by position; empty patches are dropped.

    Notes
    -----
    The scheme is ours; the seed's ref. [53] could not be verified. It is continuous in the
    pose, with the one exception noted below.

    * Each maximum k (peak ``delta_k``) has a prominence: ``delta_k`` minus its key col,
      the highest of the lowest points on the paths to a higher peak. Gaps between
      interference intervals count as negative overlap, so separate intervals are simply
      prominent maxima, and their fusion (the gap closing) changes nothing.
    * The weight ``w_k = smoothstep(prominence / (eps delta_k))`` is 1 when the saddle lies
      below the maximum's own KP level ``(1 - eps) delta_k``. The patch is then exactly a
      KP patch. The weight falls to 0 as the maximum sinks into its parent (the higher
      peak behind the key col).
    * The threshold is ``t_k = w_k (1 - eps) delta_k + (1 - w_k) t_parent``. The strips of
      basin k (between the minima that separate it from its neighbours) with
      ``d > t_k`` belong to patch k with weight w_k. The rest of their weight goes to the
      parent's patch, recursively. A maximum that is born (w = 0) or dies therefore adds
      or removes nothing abruptly.
    * Two separate patches that touch at a saddle stay two patches (no regrouping). That
      is the split/merge of Fig. 4 without a jump.

    The exception: two merged maxima of exactly equal height swap parent and child.
    Continuity is then exact only for mirror-symmetric lobes.
    """
    n = d.size
    if n == 0 or not np.any(d > 0.0):
        return []
    m = max(int(peak_window), 1)
    wmax = maximum_filter1d(d, size=2 * m + 1, mode="constant", cval=-np.inf)
    cand = (d >= wmax) & (d > 0.0)
    cand[1:] &= d[1:] > d[:-1]
    peaks = np.flatnonzero(cand)
    if peaks.size == 0:
        peaks = np.array([int(np.argmax(d))])
    if peaks.size == 1:  # common case: one maximum, a plain KP patch
        return _single_max_patch(d, radius, gamma, du, eps, int(peaks[0]))
    order = peaks[np.argsort(-d[peaks], kind="stable")][:max_peaks]
    peaks = np.sort(order)
    # basins: split at the minimum of d between consecutive peaks
    bounds = [0]
    for p, q in zip(peaks[:-1], peaks[1:]):
        bounds.append(int(p + np.argmin(d[p:q + 1])))
    bounds.append(n)
    basin_of_peak = {int(p): i for i, p in enumerate(peaks)}

    def basin_at(j):
        return int(np.searchsorted(bounds, j, side="right") - 1) if j < n else len(peaks) - 1

    # prominence and parent, in descending height
    info = {}
    for p in order:
        p = int(p)
        dp = d[p]
        col, parent = -np.inf, None
        hl = np.flatnonzero(d[:p] > dp)
        if hl.size:
            jl = int(hl[-1])
            c = float(np.min(d[jl:p + 1]))
            if c > col:
                col, parent = c, basin_at(jl)
        hr = np.flatnonzero(d[p + 1:] > dp)
        if hr.size:
            jr = p + 1 + int(hr[0])
            c = float(np.min(d[p:jr + 1]))
            if c > col:
                col, parent = c, basin_at(jr)
        k = basin_of_peak[p]
        if parent is None or parent == k:
            w = 1.0
            parent = None
        else:
            w = _smoothstep((dp - max(col, 0.0)) / (eps * dp))
        info[k] = (w, parent)
    thr = {}
    for p in order:
        k = basin_of_peak[int(p)]
        w, par = info[k]
        own = (1.0 - eps) * d[int(p)]
        thr[k] = own if par is None else w * own + (1.0 - w) * thr[par]
    # membership of basin k's strips in every patch along its ancestry
    share = {}
    for k in range(len(peaks)):
        s, rem, cur = {}, 1.0, k
        while cur is not None and rem > 1e-15:
            w, par = info[cur]
            s[cur] = s.get(cur, 0.0) + rem * w
            rem *= 1.0 - w
            cur = par
        share[k] = s
    # strips: KP lengths and widths with interpolated edges
    t_strip = np.empty(n)
    for k in range(len(peaks)):
        t_strip[bounds[k]:bounds[k + 1]] = thr[k]
    f = d - t_strip
    on = f > 0.0
    cg = np.cos(gamma)
    w_strip = du / cg
    fp = np.maximum(f, 0.0)
    L = np.sqrt(2.0 * radius / cg * fp)
    cw = _strip_widths(f, fp, on, w_strip)
    La2 = 2.0 * L * w_strip
    out = []
    for k, p in enumerate(peaks):
        idx_parts, wt_parts = [], []
        for b in range(len(peaks)):
            m_b = share[b].get(k, 0.0)
            if m_b <= 0.0:
                continue
            sl = np.arange(bounds[b], bounds[b + 1])
            sl = sl[on[sl]]
            if sl.size:
                idx_parts.append(sl)
                wt_parts.append(np.full(sl.size, m_b))
        if not idx_parts:
            continue
        idx = np.concatenate(idx_parts)
        wt = np.concatenate(wt_parts)
        o = np.argsort(idx, kind="stable")
        idx, wt = idx[o], wt[o]
        area = float(np.dot(wt, La2[idx]))
        width = float(np.sum(wt * cw[idx]))
        own = np.arange(bounds[k], bounds[k + 1])
        own = own[on[own]]
        own_area = float(np.sum(La2[own]))
        own_width = float(np.sum(cw[own]))
        if not (area > 0.0 and width > 0.0) and not (own_area > 0.0 and own_width > 0.0):
            continue
        out.append(MaxPatch(index=idx, weight=wt, half_length=L[idx], strip_width=cw[idx], delta=float(d[p]),
                            i_peak=int(p), threshold=float(thr[k]), separation_weight=float(info[k][0]),
                            area=area, width=width, basin=k, parent=info[k][1], own_area=own_area,
                            own_width=own_width))
    return out
