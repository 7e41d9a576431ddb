"""Which lanes a geo-localized roadwork zone closes or shifts (WZDx ``vehicle_impact`` and
``lanes``): the zone's devices measured across the road of an HD map's road model (its centre
line and lane layout, :class:`rzdg.format.road.RoadModel`), the lanes whose centre lines their
span covers taken by the work (the rule of :mod:`rzdg.structures.lanes`, which the simulator's
truth follows too). Relative to the survey vehicle's own path nothing can be told: a lane shift
moves the vehicle with the devices, and a shoulder closure beside the right lane looks like a
closed right lane from the lane next to it; the map's road is the reference."""
from __future__ import annotations

import numpy as np

from rzdg.geo.trajectory import along_cross_m
from rzdg.structures.frames import ENUFrame
from rzdg.structures.lanes import lateral_spans, spans_lane_statuses, vehicle_impact

# Devices more than this apart across the road are separate groups (rzdg.structures.lanes): a
# false device across the road then covers no lane instead of stretching the zone's span over
# all of them. Chosen on tuning seed 7 (README "Closed lanes"); inf is the plain min..max span.
LATERAL_GAP_M = 2.5


def across_road_m(latlon, road) -> np.ndarray:
    """Signed offsets (m, left positive) of points (N, 2 lat/lon) from the road's centre line."""
    latlon = np.asarray(latlon, dtype=np.float64).reshape(-1, 2)
    local = ENUFrame(float(latlon[:, 0].mean()), float(latlon[:, 1].mean()), 0.0)
    centre = local.from_wgs84(road.centre_latlon[:, 0], road.centre_latlon[:, 1])[:, :2]
    points = local.from_wgs84(latlon[:, 0], latlon[:, 1])[:, :2]
    return along_cross_m(centre, points)[1]


def zone_lane_statuses(latlon, road, gap_m: float = LATERAL_GAP_M) -> list[str]:
    """The direction's lane statuses (left-most first) under a zone of devices at ``latlon``,
    its devices grouped across the road at ``gap_m``."""
    return spans_lane_statuses(road.lanes_right, road.lane_width_m,
                               lateral_spans(across_road_m(latlon, road), gap_m))


def wzdx_lanes(statuses) -> list[dict]:
    """WZDx ``Lane`` objects of the statuses: order 1 the left-most, general lanes."""
    return [dict(order=k + 1, type='general', status=s) for k, s in enumerate(statuses)]


def zone_impact(latlon, road) -> dict:
    """``vehicle_impact`` and ``lanes`` of a road event whose devices are at ``latlon``."""
    statuses = zone_lane_statuses(latlon, road)
    return dict(vehicle_impact=vehicle_impact(statuses), lanes=wzdx_lanes(statuses))
