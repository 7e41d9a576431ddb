"""Roads, German roadwork layouts (after RSA 21) and distractors of one scene.

Layouts, all on the ego's side of the road (right-hand traffic):
- ``lane_closure``: a lane of a multi-lane carriageway is closed: a taper of road beacons from the
  lane's outer edge to its inner edge, beacons along the inner edge, transverse barriers across
  the closed lane after the taper, a row of barriers along the work area, optionally a taper back.
- ``lane_shift``: a single lane is pushed towards the oncoming lane around a work area on its right;
  beacons mark the shifted edge, barriers close off the work area; the ego follows the shift.
- ``shoulder``: work on the shoulder / verge: a short beacon taper onto the edge line, beacons
  along it, barriers along and across the work area.
- ``enclosure``: a small work pit fenced by barriers on all four sides (optional extra).
Spacings follow the RSA's order of magnitude: beacons 3-5 m apart in town tapers and 10-15 m on
motorways, 5-25 m along the work area; barriers (kinds in ``rzdg.sim.barriers``) end to end.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from shapely.geometry import LineString, Polygon

from rzdg.sim import barriers
from rzdg.sim import geometry as geo
from rzdg.sim.road import LaneSpec, Road
from rzdg.structures.lanes import lane_statuses

EGO_HALF_WIDTH_M = 0.95
CORRIDOR_HALF_WIDTH_M = 1.3      # nothing may stand this close to the ego's path

# per road kind: (taper m, taper spacing m, along spacing m, work length m, speed m/s)
_KIND = {
    'town': ((10, 25), (3, 5), (5, 10), (20, 60), (7, 12.5)),
    'rural': ((30, 60), (6, 10), (9, 18), (40, 110), (10, 16)),
    'motorway': ((60, 110), (10, 15), (12, 25), (60, 140), (14, 22)),
}
_COMPACT = ((8, 12), (3, 4), (5, 7), (8, 14))


@dataclass
class Layout:
    """A scene's world: road, objects (targets first, ids 0..n-1) and how the ego drives."""

    road: Road
    objects: list
    zone: str
    lane_d_m: float                       # offset of the ego's lane centre
    shifts: list = field(default_factory=list)   # (s_from, s_to, delta_d) lateral moves
    speed_mps: float = 10.0
    accel_mps2: float = 0.0
    weave: tuple = (0.0, 100.0)           # in-lane weaving: amplitude m, wavelength m
    # the roadwork zones' truth: kind, their objects (target ids first .. first + count - 1)
    # and the status of each lane of the ego's direction (rzdg.structures.lanes)
    zones: list = field(default_factory=list)
    s_range: tuple = (0.0, 0.0)           # arc lengths the scene's objects may lie between

    def ego_offset(self, s):
        """Lateral offset d of the ego's path at arc length s (flat at s = 0, so the ego starts
        exactly along the road's start heading)."""
        s = np.asarray(s, np.float64)
        d = np.full(s.shape, self.lane_d_m)
        for s_from, s_to, delta in self.shifts:
            d += delta * smoothstep((s - s_from) / (s_to - s_from))
        amp, wavelength = self.weave
        return d + amp * (1.0 - np.cos(2 * np.pi * s / wavelength))

    @property
    def targets(self):
        return [o for o in self.objects if o.is_target]


def smoothstep(x):
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3 - 2 * x)


def _lanes(rng, kind):
    if kind == 'town':
        return LaneSpec('town', int(rng.integers(1, 3)), 1, 3.25, 0.12, 3.0, 6.0, 0.3, 2.5)
    if kind == 'rural':
        return LaneSpec('rural', 1, 1, 3.5, 0.15, 3.0, 6.0, 0.5, 0.0)
    return LaneSpec('motorway', int(rng.integers(2, 4)), 0, 3.75, 0.3, 6.0, 12.0, 2.5, 0.0)


def _pieces(rng, kind, compact):
    """Straight start, then maybe one or two arcs (S-curve) with realistic radii."""
    radius_range = {'town': (60, 300), 'rural': (200, 800), 'motorway': (600, 1500)}[kind]
    pieces = [(rng.uniform(0, 15) if compact else rng.uniform(5, 80), 0.0)]
    if rng.random() < 0.6:
        sign = rng.choice([-1.0, 1.0])
        for _ in range(2 if rng.random() < 0.3 else 1):
            radius = rng.uniform(*radius_range)
            pieces.append((min(rng.uniform(60, 250), 2.0 * radius), sign / radius))
            sign = -sign
    return pieces


class _Placer:
    """Adds objects in priority order, dropping any that overlaps a kept one or the ego path."""

    def __init__(self, road: Road, corridor):
        self.road, self.corridor = road, corridor
        self.objects, self.polys = [], []
        self.lateral_m = []          # each kept object's offset d from the centre line
        self.centres = np.zeros((0, 2))
        self.radii = np.zeros(0)

    def add(self, cls, shape, s, d, yaw_rel_rad, rng, jitter=True):
        if jitter:
            s, d = s + rng.normal(0, 0.05), d + rng.normal(0, 0.05)
            yaw_rel_rad += np.radians(rng.normal(0, 2.0))
        xy, yaw = self.road.point(np.array([s]), np.array([d]))
        yaw = float((yaw[0] + yaw_rel_rad + np.pi) % (2 * np.pi) - np.pi)
        obj = geo.make_object(cls, shape, xy[0, 0], xy[0, 1], yaw)
        poly = footprint(obj.box)
        if poly.intersects(self.corridor):
            return None
        radius = np.hypot(obj.box[3], obj.box[4]) / 2
        near = np.hypot(*(self.centres - xy[0]).T) < self.radii + radius
        for j in np.flatnonzero(near):
            if poly.intersection(self.polys[j]).area > 1e-4:
                return None
        self.objects.append(obj)
        self.lateral_m.append(float(d))
        self.polys.append(poly)
        self.centres = np.vstack([self.centres, xy])
        self.radii = np.append(self.radii, radius)
        return obj


def footprint(box) -> Polygon:
    corners = geo.box_corners(np.array([[box[0], box[1], 0.0]]),
                              np.array([[box[3] / 2, box[4] / 2, 0.0]]), np.array([box[6]]))[0, :4]
    return Polygon(corners[:, :2])


# ---------------------------------------------------------------- roadwork layouts
def _beacon_line(place, rng, s_from, s_to, d_of_s, spacing):
    count = max(2, int(round((s_to - s_from) / spacing)) + 1)
    for s in np.linspace(s_from, s_to, count):
        place.add('road_beacon', geo.beacon_shape(rng), s, float(d_of_s(s)), np.pi / 2, rng)


def _barrier_row(place, rng, style, s_from, d, count, into=0.0):
    """Barriers of one kind end to end along the road (length axis along s). With the style's
    across share an element is turned across instead, reaching from the row into the work area
    (side ``into``, +1 or -1 in d); 0 keeps every element along."""
    kind = style.kind(rng)
    pitch = barriers.pitch_m(kind)
    for i in range(count):
        s = s_from + pitch * (i + 0.5)
        if into and style.turned(rng):
            half = barriers.LENGTH_M[kind] / 2
            place.add('barrier', barriers.SHAPES[kind](rng), s, d + into * (half + 0.25),
                      np.pi / 2, rng)
        else:
            place.add('barrier', barriers.SHAPES[kind](rng), s, d, 0.0, rng)


def _barriers_across(place, rng, style, s, d_from, d_to):
    """Transverse barriers (Querabsperrung) of one kind covering [d_from, d_to] at arc length s."""
    kind = style.kind(rng)
    width = abs(d_to - d_from)
    pitch = barriers.pitch_m(kind)
    count = max(1, int((width + 0.2) // pitch))
    step = np.sign(d_to - d_from) * width / count
    for i in range(count):
        place.add('barrier', barriers.SHAPES[kind](rng), s, d_from + step * (i + 0.5), np.pi / 2,
                  rng)


def lane_closure(place, rng, style, lanes, closed, s_zone, p, compact):
    (taper, taper_gap, along_gap, work) = p
    w = lanes.lane_width_m
    d_lo, d_hi = -(closed + 1) * w, -closed * w
    rightmost = closed == lanes.n_right - 1
    outer, inner, sigma = (d_lo, d_hi, 1.0) if rightmost else (d_hi, d_lo, -1.0)
    d_start, d_line = outer + sigma * 0.3, inner - sigma * 0.3
    l_taper, l_work = rng.uniform(*taper), rng.uniform(*work)
    s_work = s_zone + l_taper
    _beacon_line(place, rng, s_zone, s_work, lambda s: d_start + (d_line - d_start) * (
        s - s_zone) / l_taper, rng.uniform(*taper_gap))
    gap = rng.uniform(*along_gap)
    _beacon_line(place, rng, s_work + gap, s_work + l_work, lambda s: d_line, gap)
    _barriers_across(place, rng, style, s_work + gap / 2, outer + sigma * 0.05,
                     inner - sigma * 0.5)
    _barrier_row(place, rng, style, s_work + gap / 2 + 2.0, inner - sigma * 0.9,
                 int(rng.integers(2, 4) if compact else rng.integers(3, 11)), into=-sigma)
    if not compact and rng.random() < 0.6:
        l_end = 0.5 * l_taper
        _beacon_line(place, rng, s_work + l_work + gap, s_work + l_work + gap + l_end,
                     lambda s: d_line + (d_start - d_line) * (s - s_work - l_work - gap) / l_end,
                     rng.uniform(*taper_gap))
    if not compact and rng.random() < 0.5:
        _barriers_across(place, rng, style, s_work + l_work - 1.0, outer + sigma * 0.05,
                         inner - sigma * 0.5)
    return s_work + l_work


def lane_shift(place, rng, style, lanes, shift_m, s_zone, l_taper, l_work, p, compact):
    (_, taper_gap, along_gap, _) = p
    edge = lanes.d_min
    shifts = [(s_zone, s_zone + l_taper, shift_m),
              (s_zone + l_taper + l_work, s_zone + 2 * l_taper + l_work, -shift_m)]

    def line(s):
        return edge + 0.15 + sum(delta * smoothstep((s - a) / (b - a)) for a, b, delta in shifts)
    _beacon_line(place, rng, s_zone, s_zone + l_taper, line, rng.uniform(*taper_gap))
    _beacon_line(place, rng, s_zone + l_taper, s_zone + l_taper + l_work, line,
                 rng.uniform(*along_gap))
    if not compact:
        _beacon_line(place, rng, s_zone + l_taper + l_work, s_zone + 2 * l_taper + l_work, line,
                     rng.uniform(*taper_gap))
    s_work = s_zone + l_taper
    _barriers_across(place, rng, style, s_work + 1.0, edge - 0.3, edge + shift_m - 0.2)
    _barrier_row(place, rng, style, s_work + 3.0, edge + 0.2,
                 int(rng.integers(2, 4) if compact else rng.integers(3, 12)), into=1.0)
    return s_zone + 2 * l_taper + l_work


def shoulder(place, rng, style, lanes, s_zone, p, compact):
    (taper, taper_gap, along_gap, work) = p
    edge = lanes.d_min
    l_taper, l_work = 0.4 * rng.uniform(*taper), rng.uniform(*work)
    d_out, d_line = edge - lanes.shoulder_m - 0.6, edge + 0.1
    _beacon_line(place, rng, s_zone, s_zone + l_taper, lambda s: d_out + (d_line - d_out) * (
        s - s_zone) / l_taper, rng.uniform(*taper_gap))
    gap = rng.uniform(*along_gap)
    _beacon_line(place, rng, s_zone + l_taper + gap, s_zone + l_taper + l_work,
                 lambda s: d_line, gap)
    d_row = edge - rng.uniform(0.8, 1.4)
    _barriers_across(place, rng, style, s_zone + l_taper + gap / 2, d_row - 1.8, d_row + 0.1)
    _barrier_row(place, rng, style, s_zone + l_taper + gap / 2 + 2.0, d_row,
                 int(rng.integers(2, 4) if compact else rng.integers(4, 13)), into=-1.0)
    return s_zone + l_taper + l_work


def enclosure(place, rng, style, s_c, d_c):
    """A work pit fenced on all four sides by barriers of one kind."""
    kind = style.kind(rng)
    pitch = barriers.pitch_m(kind)
    nx, ny = int(rng.integers(1, 3)), int(rng.integers(1, 3))
    half_x, half_y = nx * pitch / 2 + 0.3, ny * pitch / 2 + 0.3
    for side in (-1, 1):
        for i in range(nx):
            s = s_c - nx * pitch / 2 + pitch * (i + 0.5)
            place.add('barrier', barriers.SHAPES[kind](rng), s, d_c + side * half_y, 0.0, rng)
        for j in range(ny):
            place.add('barrier', barriers.SHAPES[kind](rng), s_c + side * half_x,
                      d_c - ny * pitch / 2 + pitch * (j + 0.5), np.pi / 2, rng)
    if rng.random() < 0.7:
        place.add('road_beacon', geo.beacon_shape(rng), s_c - half_x - 1.5, d_c, np.pi / 2, rng)


# ---------------------------------------------------------------- distractors
def _every(rng, s_from, s_to, spacing, density):
    """Positions from s_from to s_to about ``spacing / density`` apart."""
    if density <= 0:
        return []
    out, s = [], s_from + rng.uniform(0, spacing / density)
    while s < s_to:
        out.append(s)
        s += rng.uniform(0.7, 1.3) * spacing / density
    return out


def distractors(place, rng, lanes, s_from, s_to, s_zone, density):
    right = lanes.d_min - lanes.shoulder_m
    left = lanes.d_max + lanes.shoulder_m
    place.add('sign', geo.sign_shape(rng), s_zone - rng.uniform(10, 40), right - 0.8, 0.0, rng)
    if lanes.kind == 'town':
        walk = lanes.sidewalk_m
        for s in _every(rng, s_from, s_to, 12.0, density):
            place.add('car', geo.car_shape(rng), s, right - 1.0, rng.choice([0.0, np.pi]), rng)
        for s in _every(rng, s_from, s_to, 32.0, density):
            place.add('street_light', geo.street_light_shape(rng, 1.0), s, right - walk + 0.4,
                      0.0, rng)
        for s in _every(rng, s_from, s_to, 40.0, density):
            place.add('street_light', geo.street_light_shape(rng, -1.0), s, left + walk - 0.4,
                      0.0, rng)
        for side, base in ((-1, right - walk), (1, left + walk)):
            for s in _every(rng, s_from, s_to, 22.0, density):
                shape = geo.building_shape(rng)
                depth = shape[0][1][1]
                place.add('building', shape, s, base + side * (rng.uniform(1, 5) + depth / 2),
                          0.0, rng)
            for s in _every(rng, s_from, s_to, 25.0, density):
                place.add('tree', geo.tree_shape(rng), s, base - side * 0.8, 0.0, rng)
    else:
        for side, base in ((-1, right), (1, left)):
            for s in _every(rng, s_from, s_to, 50.0, 1.0):
                place.add('delineator', geo.delineator_shape(rng), s, base + side * 0.6, 0.0, rng)
            if lanes.kind == 'motorway':
                for s in np.arange(s_from, s_to, 4.05):
                    place.add('guard_rail', [((0, 0, 0.55), (4.0, 0.3, 0.35), geo.mat.POLE),
                                             ((0, 0, 0.2), (0.15, 0.15, 0.4), geo.mat.POLE)],
                              s, base + side * 1.2, 0.0, rng, jitter=False)
            for s in _every(rng, s_from, s_to, 18.0, density):
                shape = geo.tree_shape(rng) if rng.random() < 0.6 else geo.bush_shape(rng)
                place.add('vegetation', shape, s, base + side * rng.uniform(3, 14), 0.0, rng)
            for s in _every(rng, s_from, s_to, 90.0, density):
                shape = geo.building_shape(rng)
                place.add('building', shape, s, base + side * rng.uniform(16, 40), 0.0, rng)


# ---------------------------------------------------------------- the scene
def make_layout(rng, start_yaw_rad: float, duration_s: float, compact: bool,
                density: float, style: barriers.BarrierStyle | None = None) -> Layout:
    """Draw road, roadwork zone(s) and distractors for a drive of ``duration_s``; the ego's
    path passes through (0, 0) at s = 0 with ENU yaw ``start_yaw_rad``."""
    kind = str(rng.choice(['town', 'rural', 'motorway'], p=[0.45, 0.3, 0.25]))
    lanes = _lanes(rng, kind)
    taper, taper_gap, along_gap, work, speed = _KIND[kind]
    params = _COMPACT if compact else (taper, taper_gap, along_gap, work)
    s_zone = rng.uniform(6, 12) if compact else rng.uniform(20, 60)
    zone, closed, lane = _choose_zone(rng, lanes)
    layout = Layout(road=None, objects=[], zone=zone, lane_d_m=lanes.lane_centre(lane),
                    speed_mps=float(rng.uniform(*speed)), accel_mps2=float(rng.normal(0, 0.15)),
                    weave=(float(rng.uniform(0, 0.12)), float(rng.uniform(60, 200))))
    travel_m = layout.speed_mps * duration_s * 1.1 + 5.0
    shift_args = None
    if zone == 'lane_shift':
        shift_m = rng.uniform(0.5, 0.9) * lanes.lane_width_m
        l_taper, l_work = rng.uniform(*params[0]), rng.uniform(*params[3])
        shift_args = (shift_m, s_zone, l_taper, l_work)
        layout.shifts = [(s_zone, s_zone + l_taper, shift_m),
                         (s_zone + l_taper + l_work, s_zone + 2 * l_taper + l_work, -shift_m)]
    d0 = float(layout.ego_offset(np.zeros(1))[0])
    normal = np.array([-np.sin(start_yaw_rad), np.cos(start_yaw_rad)])
    road = Road(-d0 * normal, start_yaw_rad, _pieces(rng, kind, compact), lanes)
    layout.road = road
    s_from, s_to = (-10.0, travel_m + 45.0) if compact else (-40.0, travel_m + 130.0)
    layout.s_range = (s_from, s_to)
    path_s = np.arange(s_from - 20, s_to + 20, 1.0)
    path_xy, _ = road.point(path_s, layout.ego_offset(path_s))
    place = _Placer(road, LineString(path_xy).buffer(CORRIDOR_HALF_WIDTH_M))
    s_end = _place_zone(place, rng, style, lanes, zone, closed, s_zone, shift_args, params,
                        compact)
    layout.zones = [dict(kind=zone, first=0, count=len(place.objects),
                         lanes=_zone_statuses(zone, lanes, closed))]
    if not compact and rng.random() < 0.5 and s_end + 15 < s_to:
        _add_enclosure(place, rng, style, lanes, layout, s_end, s_to)
    targets = place.objects[:]
    for object_id, obj in enumerate(targets):
        obj.object_id = object_id
    distractors(place, rng, lanes, s_from, s_to, s_zone, density)
    layout.objects = place.objects
    return layout


def _choose_zone(rng, lanes) -> tuple[str, int, int]:
    """The zone kind, the closed lane (-1: none) and the ego's lane (an open one)."""
    if lanes.n_right >= 2:
        zone = 'lane_closure' if rng.random() < 0.75 else 'shoulder'
    else:
        zone = 'lane_shift' if rng.random() < 0.6 else 'shoulder'
    closed = (lanes.n_right - 1 if rng.random() < 0.7 else 0) if zone == 'lane_closure' else -1
    open_lanes = [i for i in range(lanes.n_right) if i != closed]
    return zone, closed, int(rng.choice(open_lanes))


def _place_zone(place, rng, style, lanes, zone, closed, s_zone, shift_args, params,
                compact) -> float:
    """The zone's devices; returns where along the road they end."""
    if zone == 'lane_closure':
        return lane_closure(place, rng, style, lanes, closed, s_zone, params, compact)
    if zone == 'lane_shift':
        return lane_shift(place, rng, style, lanes, *shift_args, params, compact)
    return shoulder(place, rng, style, lanes, s_zone, params, compact)


def _zone_statuses(zone: str, lanes, closed: int) -> list[str]:
    """The ego direction's lane statuses under the zone as laid out: the closed lane, the
    single lane shifted left around a work area on its right, or a shoulder (all open)."""
    if zone == 'lane_closure':
        return ['closed' if k == closed else 'open' for k in range(lanes.n_right)]
    if zone == 'lane_shift':
        return ['shift-left'] * lanes.n_right
    return ['open'] * lanes.n_right


def _add_enclosure(place, rng, style, lanes, layout, s_end, s_to):
    """A work pit after the zone, with its truth: the lanes its devices' positions span (the
    rule of rzdg.structures.lanes)."""
    s_c = rng.uniform(s_end + 10, min(s_end + 50, s_to))
    d_c = lanes.lane_width_m / 2 if lanes.n_left else lanes.d_min - lanes.shoulder_m - 2.5
    first = len(place.objects)
    enclosure(place, rng, style, s_c, d_c)
    if len(place.objects) > first:
        span = place.lateral_m[first:]
        layout.zones.append(dict(kind='enclosure', first=first, count=len(place.objects) - first,
                                 lanes=lane_statuses(lanes.n_right, lanes.lane_width_m,
                                                     (min(span), max(span)))))
