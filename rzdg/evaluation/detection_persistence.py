"""How misses and false positives persist from one key frame to the next (the persistence
part of the detection-error report, :mod:`rzdg.evaluation.detection_errors`): runs of misses
per object against independent misses, how much of the TP score is the object's, and
false positives that repeat at one place in the world."""
from __future__ import annotations

from collections import Counter, defaultdict

import numpy as np
from scipy.cluster.hierarchy import fcluster, linkage

from rzdg.evaluation.detection_stats import finite_mean_or_none, mean_or_none

PERSISTENCE_RADIUS_M = 0.5


def miss_persistence(objects, positions, hit_scores, threshold, expected_hit=None) -> dict:
    """Per GT object (``scene:track id``): runs of misses over consecutive key frames of its scene
    in which it is labelled (a frame without its label ends a run), and the chance of a miss
    after a miss and after a detection. ``expected_hit`` (per GT box, e.g. its recall cell's
    :func:`cell_recall`) adds what independent misses at those chances would give: the expected
    never-detected share, and over the objects detected at least once the miss chance after a
    miss against its expectation (their excess is the persistence a range / occlusion recall
    does not explain)."""
    expected_hit = np.full(len(objects), np.nan) if expected_hit is None else expected_hit
    seen = defaultdict(list)
    for obj, pos, score, p_hit in zip(objects, positions, hit_scores, expected_hit):
        if obj is not None:
            seen[obj].append((int(pos), bool(score >= threshold), float(p_hit)))
    runs, after = Counter(), {True: [0, 0], False: [0, 0]}     # hit -> [pairs, misses next]
    never = 0
    expected_never, detected_pairs = [], []     # per object; (missed next, expected miss next)
    for track in seen.values():
        track.sort()
        never += not any(hit for _, hit, _ in track)
        expected_never.append(np.prod([1.0 - p for _, _, p in track]))
        run = 0
        for k, (pos, hit, p_hit) in enumerate(track):
            if k and pos == track[k - 1][0] + 1:
                after[track[k - 1][1]][0] += 1
                after[track[k - 1][1]][1] += not hit
                if not track[k - 1][1] and any(h for _, h, _ in track):
                    detected_pairs.append((not hit, 1.0 - p_hit))
            elif run:                                  # a gap ends the run
                runs[run] += 1
                run = 0
            if hit and run:
                runs[run] += 1
            run = 0 if hit else run + 1
        if run:
            runs[run] += 1
    lengths = np.repeat(list(runs), list(runs.values())) if runs else np.array([])
    pairs = np.array(detected_pairs, dtype=np.float64).reshape(-1, 2)
    expected = {
        'expected_never_detected': finite_mean_or_none(expected_never),
        'detected_objects': {'pairs_after_miss': len(pairs),
                             'p_miss_after_miss': mean_or_none(pairs[:, 0]),
                             'expected_p_miss_after_miss': finite_mean_or_none(pairs[:, 1])}}
    return {'objects': len(seen), 'never_detected': never / len(seen) if seen else None,
            'miss_runs': {str(k): runs[k] for k in sorted(runs)},
            'mean_miss_run': mean_or_none(lengths),
            'pairs_after_miss': after[False][0], 'pairs_after_hit': after[True][0],
            'p_miss_after_miss': after[False][1] / after[False][0] if after[False][0] else None,
            'p_miss_after_hit': after[True][1] / after[True][0] if after[True][0] else None,
            **expected}


def tp_score_object_share(objects, scores) -> dict:
    """Share of the TP scores' variance that lies between GT objects (one-way ANOVA intraclass
    correlation ICC(1) over the objects with 2+ TPs): 0, every detection scores independently;
    1, an object keeps its score."""
    by_object = defaultdict(list)
    for obj, score in zip(objects, scores):
        if obj is not None:
            by_object[obj].append(float(score))
    groups = [np.array(v) for v in by_object.values() if len(v) >= 2]
    n = sum(len(g) for g in groups)
    if len(groups) < 2 or n <= len(groups):
        return {'objects': len(groups), 'tps': n, 'object_share': None}
    grand = np.concatenate(groups).mean()
    ms_between = sum(len(g) * (g.mean() - grand) ** 2 for g in groups) / (len(groups) - 1)
    ms_within = sum(((g - g.mean()) ** 2).sum() for g in groups) / (n - len(groups))
    k = (n - sum(len(g) ** 2 for g in groups) / n) / (len(groups) - 1)   # mean group size
    icc = (ms_between - ms_within) / (ms_between + (k - 1) * ms_within) \
        if ms_between + (k - 1) * ms_within > 0 else 0.0
    return {'objects': len(groups), 'tps': n, 'object_share': float(np.clip(icc, 0.0, 1.0))}


def fp_repeats(det, frame_keys: set, cls, threshold, radius_m=PERSISTENCE_RADIUS_M) -> dict:
    """Share of the FPs of ``cls`` (score >= threshold) at a key frame that has a next key frame
    in its scene with an FP of the same class within ``radius_m`` there, in the scene's world
    (ENU) frame."""
    fp = ((det['class'] == cls) & (det['category'] != '') & (det['score'] >= threshold)
          & np.isfinite(det['world_xy'][:, 0]))
    at = defaultdict(list)
    for i in np.flatnonzero(fp):
        at[(det['scene'][i], int(det['position'][i]))].append(i)
    n = repeated = 0
    for (scene, pos), idx in at.items():
        if (scene, pos + 1) not in frame_keys:
            continue
        n += len(idx)
        nxt = at.get((scene, pos + 1), [])
        if nxt:
            dist = np.linalg.norm(det['world_xy'][idx][:, None] - det['world_xy'][nxt][None],
                                  axis=2)
            repeated += int((dist <= radius_m).any(axis=1).sum())
    return {'n': n, 'repeated': repeated / n if n else None}


PLACE_LINK_M = 1.0


def _place_labels(det, idx, by, link_m) -> np.ndarray:
    """Place label per detection of ``idx`` (one scene): its key in ``by`` (None: a place of
    its own), else single-linkage clusters at ``link_m`` of the world positions."""
    if by is not None:
        return np.unique([f'#{i}' if by[i] is None else str(by[i]) for i in idx],
                         return_inverse=True)[1]
    if len(idx) == 1:
        return np.zeros(1, int)
    return fcluster(linkage(det['world_xy'][idx], method='single'), t=link_m,
                    criterion='distance')


def fp_places(det, frame_keys: set, cls, threshold, mask, range_edges, bearing_edges,
              link_m=PLACE_LINK_M, by=None) -> dict:
    """The false positives of ``cls`` (score >= threshold) within ``mask`` as *places*: per
    scene, the detections sharing a key of ``by`` (e.g. the GT object they lie beside), else
    single-linkage clusters at ``link_m`` in the world (ENU) frame. A real detector mistakes a
    few things again and again; how many places are born per key frame, how many key frames one
    spans (first to last report), the chance it is reported at a key frame inside its span after
    its first, and the range / bearing of its first report are what a detector-error model needs
    to make as many false objects of them as the detector does."""
    fp = ((det['class'] == cls) & (det['category'] != '') & (det['score'] >= threshold)
          & np.asarray(mask, bool) & np.isfinite(det['world_xy'][:, 0]))
    spans, reported, first_range, first_bearing = [], [], [], []
    for scene in sorted({s for s in det['scene'][fp] if s is not None}):
        idx = np.flatnonzero(fp & (det['scene'] == scene))
        labels = _place_labels(det, idx, by, link_m)
        for label in np.unique(labels):
            members = idx[labels == label]
            positions = det['position'][members]
            first = members[np.argmin(positions)]
            spans.append(int(positions.max() - positions.min()) + 1)
            reported.append(len(np.unique(positions)))
            first_range.append(det['range_m'][first])
            first_bearing.append(det['bearing_deg'][first])
    spans, reported = np.array(spans, int), np.array(reported, int)
    long = spans > 1
    frames = len(frame_keys)
    return {'link_m': None if by is not None else link_m, 'n': int(fp.sum()),
            'places': len(spans), 'key_frames': frames,
            'births_per_frame': len(spans) / frames if frames else None,
            'span_frames': {str(k): int(n) for k, n in zip(*np.unique(spans, return_counts=True))},
            'mean_span_frames': mean_or_none(spans),
            'reported_in_span': float((reported[long] - 1).sum() / (spans[long] - 1).sum())
            if long.any() else None,
            'birth_range_counts': np.histogram(first_range, range_edges)[0].tolist(),
            'birth_bearing_counts': np.histogram(first_bearing, bearing_edges)[0].tolist()}
