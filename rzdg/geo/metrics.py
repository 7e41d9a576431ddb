"""Geo-localization metrics (the paper's): Haversine distance on a sphere of R = 6,372,800 m,
one-to-one matching of predictions to surveyed objects, TP when the distance is <= a threshold
(1 m in the paper), precision / recall / F1 overall and per class, error statistics of the TPs.
"""
from __future__ import annotations

from collections import defaultdict

import numpy as np

from rzdg.format import CLASSES
from rzdg.geo.paper import EARTH_RADIUS_M
from rzdg.tracking.association import match

MATCHERS = ('hungarian', 'greedy')


def haversine_m(lat1_deg, lon1_deg, lat2_deg, lon2_deg, radius_m: float = EARTH_RADIUS_M):
    """Great-circle distance (m) by the Haversine formula; arguments broadcast."""
    phi1, phi2 = np.radians(lat1_deg), np.radians(lat2_deg)
    dphi = phi1 - phi2
    dlmb = np.radians(np.asarray(lon1_deg, np.float64) - np.asarray(lon2_deg, np.float64))
    a = np.sin(dphi / 2) ** 2 + np.cos(phi1) * np.cos(phi2) * np.sin(dlmb / 2) ** 2
    a = np.clip(a, 0.0, 1.0)
    return radius_m * 2 * np.arctan2(np.sqrt(a), np.sqrt(1 - a))


def pairwise_haversine_m(lat_a, lon_a, lat_b, lon_b) -> np.ndarray:
    """(N, M) distances between two sets of points."""
    lat_a, lon_a = np.asarray(lat_a, np.float64), np.asarray(lon_a, np.float64)
    lat_b, lon_b = np.asarray(lat_b, np.float64), np.asarray(lon_b, np.float64)
    return haversine_m(lat_a[:, None], lon_a[:, None], lat_b[None, :], lon_b[None, :])


def match_predictions(pred_latlon, gt_latlon, threshold_m: float = 1.0,
                      matcher: str = 'hungarian', scores=None):
    """One-to-one matches within ``threshold_m`` (inclusive): list of (pred, gt, distance).

    ``hungarian``: the most matches, then the least total distance.  ``greedy``: predictions in
    descending score (ties: input order) each take the nearest free ground truth.
    """
    pred = np.asarray(pred_latlon, np.float64).reshape(-1, 2)
    gt = np.asarray(gt_latlon, np.float64).reshape(-1, 2)
    if len(pred) == 0 or len(gt) == 0:
        if matcher not in MATCHERS:
            raise ValueError(f'unknown matcher {matcher!r}; expected one of {MATCHERS}')
        return []
    dist = pairwise_haversine_m(pred[:, 0], pred[:, 1], gt[:, 0], gt[:, 1])
    if matcher == 'hungarian':
        pairs, _, _ = match(dist, threshold_m, 'hungarian')
        return [(int(p), int(g), float(dist[p, g])) for p, g in pairs]
    if matcher != 'greedy':
        raise ValueError(f'unknown matcher {matcher!r}; expected one of {MATCHERS}')
    scores = np.ones(len(pred)) if scores is None else np.asarray(scores, np.float64)
    free = np.ones(len(gt), dtype=bool)
    out = []
    for p in np.argsort(-scores, kind='stable'):
        cand = np.flatnonzero(free & (dist[p] <= threshold_m))
        if len(cand):
            g = cand[np.argmin(dist[p, cand])]
            free[g] = False
            out.append((int(p), int(g), float(dist[p, g])))
    return sorted(out)


def prf(tp: int, fp: int, fn: int, errors=()) -> dict:
    """Counts -> precision, recall, F1 (0 where undefined) and TP error statistics."""
    precision = tp / (tp + fp) if tp + fp else 0.0
    recall = tp / (tp + fn) if tp + fn else 0.0
    f1 = 2 * precision * recall / (precision + recall) if precision + recall else 0.0
    errors = np.asarray(errors, dtype=np.float64)
    return dict(precision=precision, recall=recall, f1=f1, tp=int(tp), fp=int(fp), fn=int(fn),
                mean_error_m=float(errors.mean()) if len(errors) else None,
                median_error_m=float(np.median(errors)) if len(errors) else None,
                max_error_m=float(errors.max()) if len(errors) else None)


def evaluate_scene(preds, gts, threshold_m: float = 1.0, matcher: str = 'hungarian',
                   class_agnostic: bool = False):
    """Match one scene's predictions (objects with ``cls``, ``lat_deg``, ``lon_deg``,
    ``score``) to its ground truth (``GeoObject``s).  Returns a list of (pred index, gt index,
    distance) over all classes; a TP needs the same class unless ``class_agnostic``."""
    groups = [None] if class_agnostic else sorted({p.cls for p in preds} | {g.cls for g in gts})
    out = []
    for cls in groups:
        pi = [i for i, p in enumerate(preds) if cls is None or p.cls == cls]
        gi = [i for i, g in enumerate(gts) if cls is None or g.cls == cls]
        pairs = match_predictions([(preds[i].lat_deg, preds[i].lon_deg) for i in pi],
                                  [(gts[i].lat_deg, gts[i].lon_deg) for i in gi], threshold_m,
                                  matcher, [preds[i].score for i in pi])
        out += [(pi[p], gi[g], d) for p, g, d in pairs]
    return sorted(out)


def summarize(per_scene: dict, threshold_m: float) -> dict:
    """``{scene: (preds, gts, matches)}`` -> overall, per-class and per-scene metrics."""
    counts = defaultdict(lambda: dict(tp=0, fp=0, fn=0, errors=[]))
    for cls in CLASSES:
        counts[cls]
    scenes = {}
    for scene, (preds, gts, matches) in per_scene.items():
        matched_p = {p: d for p, _, d in matches}
        matched_g = {g for _, g, _ in matches}
        sc = dict(tp=0, fp=0, fn=0, errors=[])
        for i, p in enumerate(preds):
            key = 'tp' if i in matched_p else 'fp'
            for bucket in (counts[p.cls], sc, counts[None]):
                bucket[key] += 1
                if key == 'tp':
                    bucket['errors'].append(matched_p[i])
        for j, g in enumerate(gts):
            if j not in matched_g:
                for bucket in (counts[g.cls], sc, counts[None]):
                    bucket['fn'] += 1
        scenes[scene] = dict(prf(sc['tp'], sc['fp'], sc['fn'], sc['errors']),
                             num_gt=len(gts), num_pred=len(preds))
    total = counts[None]
    result = prf(total['tp'], total['fp'], total['fn'], total['errors'])
    result['threshold_m'] = float(threshold_m)
    result['per_class'] = {
        cls: dict(prf(c['tp'], c['fp'], c['fn'], c['errors']), threshold_m=float(threshold_m))
        for cls, c in sorted(counts.items(), key=lambda kv: str(kv[0])) if cls is not None}
    result['per_scene'] = scenes
    return result


def evaluate(predictions: dict, ground_truth: dict, threshold_m: float = 1.0,
             matcher: str = 'hungarian', class_agnostic: bool = False) -> dict:
    """``{scene: [GeoPrediction]}`` vs ``{scene: [GeoObject]}`` (scenes without ground truth
    are left out) -> metrics; also fills each prediction's ``matched_gt_id`` / ``error_m``."""
    per_scene = {}
    for scene, gts in ground_truth.items():
        if gts is None:
            continue
        preds = predictions.get(scene, [])
        matches = evaluate_scene(preds, gts, threshold_m, matcher, class_agnostic)
        for p, g, d in matches:
            preds[p].matched_gt_id, preds[p].error_m = gts[g].object_id, d
        per_scene[scene] = (preds, gts, matches)
    return summarize(per_scene, threshold_m)


ERROR_COLUMNS = {'mean_error_m': 'mean_m', 'median_error_m': 'median_m', 'max_error_m': 'max_m'}


def prf_header(errors=('mean_error_m',), counts: bool = True) -> str:
    """The header of :func:`format_prf`'s columns."""
    cells = [f'{h:>9s}' for h in ('precision', 'recall', 'F1')]
    cells += [f'{h:>5s}' for h in ('TP', 'FP', 'FN')] if counts else []
    return ' '.join(cells + [f'{ERROR_COLUMNS[k]:>9s}' for k in errors])


def format_prf(row: dict, errors=('mean_error_m',), counts: bool = True) -> str:
    """One plain-text row of P / R / F1 (3 decimals), TP / FP / FN and the ``errors`` columns
    in metres ('-' where undefined): the one row format of the tools' geo tables."""
    cells = [f'{row[k]:9.3f}' for k in ('precision', 'recall', 'f1')]
    cells += [f'{row[k]:5d}' for k in ('tp', 'fp', 'fn')] if counts else []
    cells += ['-'.rjust(9) if row.get(k) is None else f'{row[k]:9.3f}' for k in errors]
    return ' '.join(cells)
