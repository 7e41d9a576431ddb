"""Roadwork zones and GeoJSON output.

Objects of one zone are grouped by single-linkage distance (an object within ``link_m`` of any
object of a zone joins it).  A zone's polygon follows its layout instead of spanning it: the
minimum spanning tree of its objects, each edge buffered by ``buffer_m`` (``method='mst'``), or
a tight shapely concave hull, buffered (``'concave'``).  A convex hull would swallow the lane
beside an L- or curve-shaped zone, the over-extension the paper points out.
"""
from __future__ import annotations

from collections import Counter

import numpy as np
import shapely
from scipy.cluster.hierarchy import fcluster, linkage
from scipy.sparse.csgraph import minimum_spanning_tree
from scipy.spatial.distance import pdist, squareform
from shapely.geometry import LineString, MultiPoint, Point
from shapely.ops import unary_union

from rzdg.structures.frames import ENUFrame

ZONE_METHODS = ('mst', 'concave')


def cluster_single_linkage(points_xy, link_m: float) -> np.ndarray:
    """(N, 2) metric points -> zone label per point (0..K-1, in order of first appearance)."""
    pts = np.asarray(points_xy, dtype=np.float64).reshape(-1, 2)
    if len(pts) == 0:
        return np.zeros(0, dtype=np.int64)
    if len(pts) == 1:
        return np.zeros(1, dtype=np.int64)
    raw = fcluster(linkage(pts, method='single'), t=link_m, criterion='distance')
    _, first, inverse = np.unique(raw, return_index=True, return_inverse=True)
    order = np.argsort(np.argsort(first))
    return order[inverse].astype(np.int64)


def zone_polygon(points_xy, buffer_m: float = 1.0, method: str = 'mst',
                 concave_ratio: float = 0.2):
    """Polygon around one zone's (N, 2) metric points; returns (polygon, MST length in m)."""
    pts = np.asarray(points_xy, dtype=np.float64).reshape(-1, 2)
    if len(pts) == 1:
        return Point(pts[0]).buffer(buffer_m), 0.0
    mst = minimum_spanning_tree(squareform(pdist(pts))).tocoo()
    length = float(mst.data.sum())
    if method == 'mst':
        edges = [LineString([pts[i], pts[j]]) for i, j in zip(mst.row, mst.col)]
        geom = unary_union(edges).buffer(buffer_m)
    elif method == 'concave':
        geom = shapely.concave_hull(MultiPoint(pts), ratio=concave_ratio).buffer(buffer_m)
    else:
        raise ValueError(f'unknown zone method {method!r}; expected one of {ZONE_METHODS}')
    return geom, length


def build_zones(predictions, link_m: float = 15.0, buffer_m: float = 1.0,
                method: str = 'mst') -> list[dict]:
    """Group predictions (``scene``, ``cls``, ``lat_deg``, ``lon_deg``) into zones, per scene.

    Returns dicts with ``scene``, ``zone_id``, ``members`` (prediction indices), ``classes``,
    ``polygon_lonlat`` ((K, 2) exterior ring), ``area_m2``, ``length_m``.
    """
    zones = []
    scenes = sorted({p.scene for p in predictions})
    for scene in scenes:
        idx = [i for i, p in enumerate(predictions) if p.scene == scene]
        lat = np.array([predictions[i].lat_deg for i in idx])
        lon = np.array([predictions[i].lon_deg for i in idx])
        local = ENUFrame(lat[0], lon[0], 0.0)
        xy = local.from_wgs84(lat, lon)[:, :2]
        labels = cluster_single_linkage(xy, link_m)
        for zone in range(labels.max() + 1 if len(labels) else 0):
            members = [idx[k] for k in np.flatnonzero(labels == zone)]
            geom, length = zone_polygon(xy[labels == zone], buffer_m, method)
            ring = np.asarray(geom.exterior.coords) if geom.geom_type == 'Polygon' else \
                np.asarray(geom.convex_hull.exterior.coords)
            r_lat, r_lon, _ = local.to_wgs84(np.column_stack([ring, np.zeros(len(ring))]))
            zones.append(dict(scene=scene, zone_id=len([z for z in zones if z['scene'] == scene]),
                              members=members,
                              classes=dict(Counter(predictions[m].cls for m in members)),
                              polygon_lonlat=np.column_stack([r_lon, r_lat]),
                              area_m2=float(geom.area), length_m=length))
    return zones


def to_geojson(predictions, zones=None, ground_truth=None) -> dict:
    """GeoJSON FeatureCollection (RFC 7946, lon/lat order) of predicted objects, zone polygons
    and, optionally, ground-truth points (``{scene: [GeoObject]}``)."""
    features = []
    for p in predictions:
        features.append(dict(
            type='Feature', geometry=dict(type='Point', coordinates=[p.lon_deg, p.lat_deg]),
            properties=dict(kind='object', **p.properties())))
    for z in zones or []:
        ring = [[float(x), float(y)] for x, y in z['polygon_lonlat']]
        features.append(dict(
            type='Feature', geometry=dict(type='Polygon', coordinates=[ring]),
            properties=dict(kind='zone', scene=z['scene'], zone_id=z['zone_id'],
                            num_objects=len(z['members']), classes=z['classes'],
                            track_ids=[predictions[m].track_id for m in z['members']],
                            area_m2=round(z['area_m2'], 2), length_m=round(z['length_m'], 2))))
    for scene, objects in sorted((ground_truth or {}).items()):
        for g in objects:
            features.append(dict(
                type='Feature', geometry=dict(type='Point', coordinates=[g.lon_deg, g.lat_deg]),
                properties=dict(kind='ground_truth', scene=scene, object_id=g.object_id,
                                **{'class': g.cls})))
    return dict(type='FeatureCollection', features=features)
