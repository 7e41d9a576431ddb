"""Geo metrics: Haversine, one-to-one matching within a threshold, precision/recall/F1."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

from rzdg.format import GeoObject
from rzdg.geo.metrics import (evaluate_scene, haversine_m, match_predictions,
                              pairwise_haversine_m, prf, summarize)
from rzdg.geo.paper import EARTH_RADIUS_M

LAT0, LON0 = 48.7665, 11.4258


def north(metres, lat=LAT0, lon=LON0):
    """A point ``metres`` due north on the R = 6,372,800 m sphere (exact for Haversine)."""
    return lat + math.degrees(metres / EARTH_RADIUS_M), lon


def pred(cls, lat, lon, score=1.0):
    return SimpleNamespace(cls=cls, lat_deg=lat, lon_deg=lon, score=score)


def test_haversine_known_distances():
    # Nashville BNA -> Los Angeles LAX with R = 6372.8 km: 2887.2599506 km
    d = haversine_m(36.12, -86.67, 33.94, -118.40)
    assert d == pytest.approx(2_887_259.9506, abs=0.01)
    assert haversine_m(0.0, 0.0, 0.0, 1.0) == pytest.approx(EARTH_RADIUS_M * math.pi / 180)
    # across the antimeridian: 0.0002 degrees of longitude at the equator, not 360
    assert haversine_m(0.0, 179.9999, 0.0, -179.9999) == pytest.approx(
        EARTH_RADIUS_M * math.radians(0.0002), rel=1e-9)
    assert haversine_m(LAT0, LON0, LAT0, LON0) == 0.0
    assert haversine_m(*north(1.0), LAT0, LON0) == pytest.approx(1.0, abs=1e-9)
    assert pairwise_haversine_m([0, 0], [0, 1], [0], [0]).shape == (2, 1)


def test_threshold_is_inclusive_edge():
    gt = [(LAT0, LON0)]
    assert [m[:2] for m in match_predictions([north(0.999)], gt, 1.0)] == [(0, 0)]
    assert match_predictions([north(1.001)], gt, 1.0) == []
    assert match_predictions([north(1.4)], gt, 1.5)[0][2] == pytest.approx(1.4, abs=1e-6)


def test_one_to_one_duplicates_are_false_positives():
    gt = [(LAT0, LON0)]
    pairs = match_predictions([north(0.3), north(0.1)], gt, 1.0)
    assert [(p, g) for p, g, _ in pairs] == [(1, 0)]  # the nearer one wins
    scene = summarize({'s': ([pred('barrier', *north(0.3)), pred('barrier', *north(0.1))],
                             [GeoObject(7, 'barrier', LAT0, LON0)], [(1, 0, 0.1)])}, 1.0)
    assert (scene['tp'], scene['fp'], scene['fn']) == (1, 1, 0)
    assert scene['precision'] == 0.5 and scene['recall'] == 1.0
    assert scene['f1'] == pytest.approx(2 / 3)


def test_hungarian_vs_greedy_by_score():
    # P0 (high score) is near G0 (0.3 m) and G1 (0.8 m); P1 reaches only G0 (0.9 m)
    g0, g1 = (LAT0, LON0), north(1.1)
    p0, p1 = north(0.3), north(-0.9)
    assert pairwise_haversine_m(*np.array([p0]).T, *np.array([g1]).T)[0, 0] == \
        pytest.approx(0.8, abs=1e-6)
    hung = match_predictions([p0, p1], [g0, g1], 1.0, 'hungarian')
    assert [(p, g) for p, g, _ in hung] == [(0, 1), (1, 0)]
    greedy = match_predictions([p0, p1], [g0, g1], 1.0, 'greedy', scores=[0.9, 0.5])
    assert [(p, g) for p, g, _ in greedy] == [(0, 0)]
    # greedy ties on score: input order decides
    tie = match_predictions([north(0.5), north(0.2)], [g0], 1.0, 'greedy', scores=[0.7, 0.7])
    assert [(p, g) for p, g, _ in tie] == [(0, 0)]
    with pytest.raises(ValueError, match='unknown matcher'):
        match_predictions([p0], [g0], 1.0, 'auction')


def test_hungarian_equal_distance_tie_is_still_one_to_one():
    gts = [north(-0.5), north(0.5)]
    pairs = match_predictions([(LAT0, LON0), (LAT0, LON0)], gts, 1.0)
    assert sorted(g for _, g, _ in pairs) == [0, 1] and len({p for p, _, _ in pairs}) == 2


def test_class_aware_matching_and_per_class_metrics():
    gts = [GeoObject(1, 'road_beacon', LAT0, LON0), GeoObject(2, 'barrier', *north(20.0))]
    preds = [pred('barrier', *north(0.2)), pred('barrier', *north(20.3))]
    matches = evaluate_scene(preds, gts, 1.0)
    assert [(p, g) for p, g, _ in matches] == [(1, 1)]
    res = summarize({'s': (preds, gts, matches)}, 1.0)
    assert (res['tp'], res['fp'], res['fn']) == (1, 1, 1)
    assert res['per_class']['barrier']['tp'] == 1 and res['per_class']['barrier']['fp'] == 1
    assert res['per_class']['road_beacon']['fn'] == 1
    assert set(res['per_class']['barrier']) >= {'precision', 'recall', 'f1', 'tp', 'fp', 'fn',
                                                 'mean_error_m', 'threshold_m'}
    assert res['mean_error_m'] == pytest.approx(0.3, abs=1e-6)
    agnostic = evaluate_scene(preds, gts, 1.0, class_agnostic=True)
    assert len(agnostic) == 2


def test_prf_edge_cases():
    empty = prf(0, 0, 0)
    assert empty['precision'] == empty['recall'] == empty['f1'] == 0.0
    assert empty['mean_error_m'] is None
    r = prf(3, 1, 2, [0.1, 0.2, 0.6])
    assert r['precision'] == 0.75 and r['recall'] == 0.6
    assert r['f1'] == pytest.approx(2 * 0.75 * 0.6 / 1.35)
    assert r['median_error_m'] == pytest.approx(0.2)
