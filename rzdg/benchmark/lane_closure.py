"""Lane-closure accuracy (#23): for every roadwork zone a scene's ``road/<scene>.json`` records,
do the lanes inferred from the geo-localized devices (:mod:`rzdg.publish.lanes`) equal its
truth? Each published zone (:func:`rzdg.geo.zones.build_zones`) stands for the true zone most
of its matched devices belong to; a true zone is right when the published zone holding most
of its devices has its lane statuses. A true zone no published zone stands for is missed."""
from __future__ import annotations

from collections import Counter

from rzdg.geo.zones import build_zones
from rzdg.publish.lanes import zone_lane_statuses
from rzdg.structures.lanes import vehicle_impact

TARGET_ACCURACY = 0.90     # the target: share of zones with every lane right


def lane_closure_rows(result, zone_link_m: float = 15.0) -> list[dict]:
    """One row per true zone of the scenes of a :class:`~rzdg.geo.run.GeoResult` that have a
    road model: scene, kind, true and inferred lane statuses and impacts, and whether right."""
    preds = result.predictions
    zones = build_zones(preds, zone_link_m)
    rows = []
    for scene, road in sorted(result.roads.items()):
        owner = {oid: k for k, z in enumerate(road.zones) for oid in z.object_ids}
        best = {}     # true zone -> (its devices in the published zone, that zone's statuses)
        for zone in (z for z in zones if z['scene'] == scene):
            votes = Counter(owner.get(preds[m].matched_gt_id) for m in zone['members']
                            if preds[m].matched_gt_id is not None)
            votes.pop(None, None)
            if not votes:
                continue
            truth, count = votes.most_common(1)[0]
            if count > best.get(truth, (0, None))[0]:
                latlon = [(preds[m].lat_deg, preds[m].lon_deg) for m in zone['members']]
                best[truth] = (count, zone_lane_statuses(latlon, road))
        for k, truth in enumerate(road.zones):
            inferred = best.get(k, (0, None))[1]
            rows.append(dict(scene=scene, kind=truth.kind, lanes=truth.lanes,
                             impact=vehicle_impact(truth.lanes), inferred=inferred,
                             inferred_impact=None if inferred is None else
                             vehicle_impact(inferred), devices=len(truth.object_ids),
                             found=best.get(k, (0, None))[0], right=inferred == truth.lanes))
    return rows


def summarize_rows(rows: list[dict]) -> dict:
    """Zones, right, missed and the accuracy, overall and per zone kind."""
    def stats(sel):
        n = len(sel)
        right = sum(r['right'] for r in sel)
        return dict(zones=n, right=right, missed=sum(r['inferred'] is None for r in sel),
                    accuracy=right / n if n else None)
    kinds = sorted({r['kind'] for r in rows})
    return dict(**stats(rows), target=TARGET_ACCURACY,
                per_kind={k: stats([r for r in rows if r['kind'] == k]) for k in kinds})


def lane_report(root, split: str = 'all', pred_dir=None, config=None) -> dict:
    """Geo-localize a split (labels, or ``pred_dir``'s predictions) and score its zones' lanes:
    the rows, their summary and the run's geo P / R / F1."""
    from rzdg.geo.run import run_geoloc
    result = run_geoloc(root, split, pred_dir, config, progress=False)
    rows = lane_closure_rows(result)
    if not result.roads:
        raise FileNotFoundError(f'{root}: no road/<scene>.json (road model and zone truth); '
                                'python tools/make_sim.py --out ROOT --road-only writes them '
                                'for a make_sim dataset')
    geo = {k: result.results[k] for k in ('precision', 'recall', 'f1')}
    return dict(rows=rows, summary=summarize_rows(rows), geo=geo)
