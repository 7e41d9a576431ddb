"""Detection-to-track association: cost matrices, gating and one-to-one matchers.

Boxes are ``(x, y, z_bottom, l, w, h, yaw)`` in a z-up frame.  Every metric is turned into a
cost where lower is better (``dist_3d``: centre distance in metres; ``m_dis``: the centre
distance in standard deviations of the track's predicted position plus the detection's
range-dependent noise, AB3DMOT's Mahalanobis option; ``iou_3d`` / ``giou_3d``: minus the 3D
(G)IoU), and a gate is the worst cost a match may have.
"""
from __future__ import annotations

import numpy as np
import shapely
from scipy.optimize import linear_sum_assignment
from scipy.spatial.distance import cdist

from rzdg.structures.frames import lidar_box_corners

METRICS = ('dist_3d', 'm_dis', 'iou_3d', 'giou_3d')
MATCHERS = ('hungarian', 'greedy')


def _centres(boxes) -> np.ndarray:
    boxes = np.asarray(boxes, dtype=np.float64).reshape(-1, 7)
    out = boxes[:, :3].copy()
    out[:, 2] += boxes[:, 5] / 2
    return out


def dist_3d(boxes_a, boxes_b) -> np.ndarray:
    """(N, M) Euclidean distances between box centres (m)."""
    return cdist(_centres(boxes_a), _centres(boxes_b))


def mahalanobis_3d(boxes_a, var_a, boxes_b, var_b) -> np.ndarray:
    """(N, M) centre distances in sigmas; ``var_a`` (N,) isotropic variances of ``boxes_a``
    (m^2), ``var_b`` (M, 3) per-axis variances of ``boxes_b``."""
    diff = _centres(boxes_a)[:, None, :] - _centres(boxes_b)[None, :, :]
    var = np.asarray(var_a, np.float64).reshape(-1, 1, 1) + \
        np.asarray(var_b, np.float64).reshape(1, -1, 3)
    return np.sqrt((diff ** 2 / var).sum(-1))


def _bev_polygons(boxes) -> np.ndarray:
    corners = lidar_box_corners(np.asarray(boxes, dtype=np.float64).reshape(-1, 7))[:, :4, :2]
    return shapely.polygons(corners)


def bev_iou(boxes_a, boxes_b) -> np.ndarray:
    """(N, M) IoU of the rotated footprints seen from above (via shapely)."""
    a = np.asarray(boxes_a, dtype=np.float64).reshape(-1, 7)
    b = np.asarray(boxes_b, dtype=np.float64).reshape(-1, 7)
    if len(a) == 0 or len(b) == 0:
        return np.zeros((len(a), len(b)))
    inter = shapely.area(shapely.intersection(*_bev_pairs(a, b)))
    union = (a[:, 3] * a[:, 4])[:, None] + (b[:, 3] * b[:, 4])[None, :] - inter
    return inter / np.maximum(union, 1e-12)


def _bev_pairs(a, b):
    """The footprints of ``a`` (N, 1) and ``b`` (1, M), broadcasting to every pair."""
    return _bev_polygons(a)[:, None], _bev_polygons(b)[None, :]


def iou_3d(boxes_a, boxes_b, generalized: bool = False) -> np.ndarray:
    """(N, M) 3D IoU of rotated boxes (BEV polygon overlap x vertical overlap, via shapely).

    ``generalized``: 3D GIoU, IoU - (C - U) / C with C the convex hull of both BEV footprints
    times their joint vertical extent (as in AB3DMOT).
    """
    a = np.asarray(boxes_a, dtype=np.float64).reshape(-1, 7)
    b = np.asarray(boxes_b, dtype=np.float64).reshape(-1, 7)
    if len(a) == 0 or len(b) == 0:
        return np.zeros((len(a), len(b)))
    pa, pb = _bev_pairs(a, b)
    inter_area = shapely.area(shapely.intersection(pa, pb))
    a_bot, a_top = a[:, 2:3], a[:, 2:3] + a[:, 5:6]
    b_bot, b_top = b[None, :, 2], b[None, :, 2] + b[None, :, 5]
    overlap_h = np.clip(np.minimum(a_top, b_top) - np.maximum(a_bot, b_bot), 0, None)
    inter = inter_area * overlap_h
    vol_a = (a[:, 3] * a[:, 4] * a[:, 5])[:, None]
    vol_b = (b[:, 3] * b[:, 4] * b[:, 5])[None, :]
    union = vol_a + vol_b - inter
    iou = inter / np.maximum(union, 1e-12)
    if not generalized:
        return iou
    hull_area = shapely.area(shapely.convex_hull(shapely.union(pa, pb)))
    hull_h = np.maximum(a_top, b_top) - np.minimum(a_bot, b_bot)
    hull = np.maximum(hull_area * hull_h, 1e-12)
    return iou - (hull - union) / hull


def cost_matrix(metric: str, dets, trks, det_var=None, trk_var=None) -> np.ndarray:
    """(N dets, M tracks) cost, lower is better; ``m_dis`` needs the variances (see
    :func:`mahalanobis_3d`)."""
    if metric == 'dist_3d':
        return dist_3d(dets, trks)
    if metric == 'm_dis':
        if det_var is None or trk_var is None:
            raise ValueError('m_dis needs detection and track variances')
        return mahalanobis_3d(dets, det_var, trks, trk_var)
    if metric == 'iou_3d':
        return -iou_3d(dets, trks)
    if metric == 'giou_3d':
        return -iou_3d(dets, trks, generalized=True)
    raise ValueError(f'unknown association metric {metric!r}; expected one of {METRICS}')


def gate_to_cost(metric: str, gate):
    """Gate as configured (max distance in m or sigmas, or min (G)IoU) -> max allowed cost."""
    if metric not in METRICS:
        raise ValueError(f'unknown association metric {metric!r}; expected one of {METRICS}')
    return gate if metric in ('dist_3d', 'm_dis') else -np.asarray(gate, dtype=np.float64)


def assign(cost, allowed, matcher: str = 'hungarian'):
    """(rows, cols) of a one-to-one assignment using only ``allowed`` pairs (see :func:`match`;
    rows ascending)."""
    n, m = cost.shape
    rows = cols = np.zeros(0, dtype=np.int64)
    if n and m and allowed.any():
        if matcher == 'hungarian':
            # any disallowed pair costs more than all allowed pairs together: a larger set of
            # allowed matches always wins, then the cheaper one
            big = (np.abs(cost[allowed]).sum() + 1.0) * (min(n, m) + 1)
            rows, cols = linear_sum_assignment(np.where(allowed, cost, big))
            ok = allowed[rows, cols]
            rows, cols = rows[ok], cols[ok]  # sorted by row
        elif matcher == 'greedy':
            rr, cc = np.nonzero(allowed)
            used_r, used_c, pairs = set(), set(), []
            for k in np.lexsort((cc, rr, cost[rr, cc])).tolist():
                r, c = int(rr[k]), int(cc[k])
                if r not in used_r and c not in used_c:
                    used_r.add(r)
                    used_c.add(c)
                    pairs.append((r, c))
            pairs.sort()
            if pairs:
                rows, cols = (np.array(v, dtype=np.int64) for v in zip(*pairs))
        else:
            raise ValueError(f'unknown matcher {matcher!r}; expected one of {MATCHERS}')
    return rows, cols


def match(cost, max_cost, matcher: str = 'hungarian'):
    """One-to-one assignment of rows to columns with ``cost <= max_cost`` (scalar or per row).

    Hungarian maximises the number of gated matches, then minimises their total cost; greedy
    takes the cheapest remaining pair first (ties: lower row, then lower column index).
    Returns ``(matches (K, 2) int array of (row, col), unmatched_rows, unmatched_cols)``.
    """
    cost = np.asarray(cost, dtype=np.float64)
    n, m = cost.shape
    if matcher not in MATCHERS:
        raise ValueError(f'unknown matcher {matcher!r}; expected one of {MATCHERS}')
    thr = np.asarray(max_cost, dtype=np.float64)
    allowed = cost <= (thr[:, None] if thr.ndim == 1 else thr)
    rows, cols = assign(cost, allowed, matcher)
    free_r, free_c = np.ones(n, dtype=bool), np.ones(m, dtype=bool)
    free_r[rows], free_c[cols] = False, False
    matches = np.column_stack([rows, cols]).astype(np.int64).reshape(-1, 2)
    return matches, np.flatnonzero(free_r), np.flatnonzero(free_c)
