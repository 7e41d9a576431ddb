"""RZDG's zones and objects as WZDx v4.2 feeds for map users: a Work Zone Feed (one work-zone
road event per zone, its devices as a LineString in the direction of travel) and a Device Feed
(one location marker per geo-localized object).

What a survey vehicle cannot know (publisher, road names, when the work starts and ends, the
lanes' state) comes from :class:`WZDxOptions`, with documented defaults.  Ids are UUIDs derived
from content (uuid5), so one run's feeds name the same zones and devices as the next run's.
Both feeds are checked against the specification (:mod:`rzdg.publish.wzdx_spec`) before they
are written, atomically.
"""
from __future__ import annotations

import logging
import uuid
from collections import Counter
from dataclasses import dataclass, replace
from datetime import datetime, timedelta, timezone

import numpy as np

from rzdg.geo.trajectory import along_cross_m, compass_direction, heading_deg
from rzdg.publish.wzdx_spec import (ENUMS, WZDX_VERSION, check_device_feed,
                                    check_work_zone_feed)
from rzdg.structures.frames import ENUFrame

logger = logging.getLogger(__name__)

#: namespace of RZDG's uuid5 ids (a fixed random UUID: ids stay stable across runs)
RZDG_NAMESPACE = uuid.UUID('aa20669f-5043-4f1c-a628-c575f85db29d')
#: what an RZDG object marks: channelizing devices, WZDx's "delineator"
MARKED_LOCATION_TYPE = 'delineator'
#: the zone's ends come from the channelizing devices the vehicle saw
LOCATION_METHOD = 'channel-device-method'


class WZDxInputError(ValueError):
    """A zone or object that cannot become a WZDx feature; the message names the field."""


@dataclass(frozen=True)
class WZDxOptions:
    """What goes into the feeds that the sensor cannot know.

    ``publisher``: FeedInfo.publisher; ``organization_name``: the FeedDataSource's;
    ``data_source_id``: None gives uuid5 of the organization name; ``road_names``: every road
    event's and device's (the vehicle reads no road names); ``update_date``: the feed's
    generation time (None: now, UTC); ``start_date``: when the work zone starts (None: the
    update date, the survey saw it in place then); ``valid_hours``: ``end_date`` is that long
    after the start; ``start_date_verified`` / ``end_date_verified``: whether someone confirmed
    the work started / ended (a drive-by sees devices, not work); ``vehicle_impact``: every road
    event's (WZDx VehicleImpact); ``device_status``: every device's (FieldDeviceStatus).
    Positions are never "verified": WZDx reserves that for a GPS-equipped device at the point.
    """

    publisher: str = 'RZDG'
    organization_name: str = 'RZDG roadwork-zone survey'
    data_source_id: str | None = None
    road_names: tuple[str, ...] = ('unknown',)
    update_date: datetime | str | None = None
    start_date: datetime | str | None = None
    valid_hours: float = 24.0
    start_date_verified: bool = False
    end_date_verified: bool = False
    vehicle_impact: str = 'unknown'
    device_status: str = 'ok'

    def __post_init__(self):
        if isinstance(self.road_names, str):
            object.__setattr__(self, 'road_names', (self.road_names,))
        for name in ('update_date', 'start_date'):     # refused here, before any work
            if getattr(self, name) is not None:
                object.__setattr__(self, name, _utc(getattr(self, name), name))
        if not self.road_names or not all(isinstance(r, str) and r for r in self.road_names):
            raise WZDxInputError(f'road_names: expected one or more names, got '
                                 f'{self.road_names!r}')
        if not self.valid_hours > 0:
            raise WZDxInputError(f'valid_hours: must be > 0, got {self.valid_hours}')
        if self.vehicle_impact not in ENUMS['VehicleImpact']:
            raise WZDxInputError(f'vehicle_impact: {self.vehicle_impact!r} is not one of '
                                 f'{", ".join(ENUMS["VehicleImpact"])}')
        if self.device_status not in ENUMS['FieldDeviceStatus']:
            raise WZDxInputError(f'device_status: {self.device_status!r} is not one of '
                                 f'{", ".join(ENUMS["FieldDeviceStatus"])}')

    @classmethod
    def from_dict(cls, options: dict | WZDxOptions | None) -> WZDxOptions:
        if isinstance(options, cls):
            return options
        options = dict(options or {})
        unknown = set(options) - set(cls.__dataclass_fields__)
        if unknown:
            raise WZDxInputError(f'unknown WZDx option(s) {sorted(unknown)}; expected '
                                 f'{sorted(cls.__dataclass_fields__)}')
        if isinstance(options.get('road_names'), list):
            options['road_names'] = tuple(options['road_names'])
        return cls(**options)

    def source_id(self) -> str:
        return self.data_source_id or str(uuid.uuid5(RZDG_NAMESPACE, self.organization_name))

    def resolved(self, now: datetime | None = None) -> WZDxOptions:
        """The options with both dates fixed (``update_date`` now if unset) as UTC datetimes."""
        update = self.update_date or (now or datetime.now(timezone.utc)).replace(microsecond=0)
        return replace(self, update_date=update, start_date=self.start_date or update)


def _utc(value, name: str) -> datetime:
    """A datetime or RFC 3339 / ISO 8601 string -> aware UTC datetime (naive: taken as UTC)."""
    if isinstance(value, str):
        try:
            value = datetime.fromisoformat(value.strip().replace('Z', '+00:00'))
        except ValueError:
            raise WZDxInputError(f'{name}: {value!r} is not an RFC 3339 date-time') from None
    if not isinstance(value, datetime):
        raise WZDxInputError(f'{name}: expected a date-time, got {value!r}')
    if value.tzinfo is None:
        value = value.replace(tzinfo=timezone.utc)
    return value.astimezone(timezone.utc)


def rfc3339(stamp: datetime) -> str:
    """UTC date-time as WZDx writes it: ``2026-12-17T11:43:29Z``."""
    return stamp.astimezone(timezone.utc).strftime('%Y-%m-%dT%H:%M:%SZ')


def _uuid(*parts) -> str:
    return str(uuid.uuid5(RZDG_NAMESPACE, '|'.join(str(p) for p in parts)))


def device_id(pred, source_id: str) -> str:
    """Stable id of one localized object: its source, scene, track, class and position."""
    return _uuid('device', source_id, pred.scene, pred.track_id, pred.cls,
                 f'{pred.lat_deg:.7f}', f'{pred.lon_deg:.7f}')


@dataclass
class ZoneGeometry:
    """A zone's devices in the direction of travel and the WZDx direction of that travel."""

    members: list[int]          # prediction indices, first device to last along the trajectory
    coordinates: list[list[float]]   # [lon, lat] of each, consecutive repeats dropped
    direction: str
    along_m: np.ndarray         # distance of each member along the ego trajectory
    cross_m: np.ndarray         # its offset across the trajectory, left positive


def zone_geometry(zone: dict, predictions, trajectory_latlon) -> ZoneGeometry:
    """Order a zone's devices by their projection onto the ego trajectory (``(M, 2)`` lat/lon
    of the scene's key frames) and map the heading of travel there to a WZDx direction."""
    name = f'zone {zone.get("zone_id")} of scene {zone.get("scene")}'
    members = list(zone.get('members', ()))
    if not members:
        raise WZDxInputError(f'geometry: {name} has no devices')
    lat = np.array([predictions[m].lat_deg for m in members])
    lon = np.array([predictions[m].lon_deg for m in members])
    positions = np.unique(np.round(np.column_stack([lat, lon]), 9), axis=0)
    if len(positions) < 2:
        raise WZDxInputError(
            f'direction: {name} has {len(members)} device(s) at one point: no LineString '
            'geometry and no direction of travel along it')
    local = ENUFrame(float(lat.mean()), float(lon.mean()), 0.0)
    traj = np.asarray(trajectory_latlon, dtype=np.float64).reshape(-1, 2)
    traj_xy = local.from_wgs84(traj[:, 0], traj[:, 1])[:, :2]
    try:
        along, cross = along_cross_m(traj_xy, local.from_wgs84(lat, lon)[:, :2])
        heading = heading_deg(traj_xy, float(np.median(along)))
    except ValueError as err:
        raise WZDxInputError(f'direction: {name}: {err}') from None
    order = np.argsort(along, kind='stable')
    coords = []
    for k in order:
        point = [float(lon[k]), float(lat[k])]
        if not coords or coords[-1] != point:
            coords.append(point)
    return ZoneGeometry([members[k] for k in order], coords, compass_direction(heading),
                        along[order], cross[order])


def road_event(zone: dict, predictions, geometry: ZoneGeometry, options: WZDxOptions,
               road=None) -> dict:
    """One WZDx RoadEventFeature (work-zone) of a zone; ``options`` resolved. With the
    scene's ``road`` model (:class:`rzdg.format.road.RoadModel`) its ``vehicle_impact`` and
    ``lanes`` are inferred (:mod:`rzdg.publish.lanes`), else ``options.vehicle_impact``."""
    source = options.source_id()
    devices = [device_id(predictions[m], source) for m in geometry.members]
    classes = Counter(predictions[m].cls for m in geometry.members)
    summary = ', '.join(f'{n} {cls}' for cls, n in sorted(classes.items()))
    props = dict(
        core_details=dict(
            event_type='work-zone', data_source_id=source, road_names=list(options.road_names),
            direction=geometry.direction, name=f'{zone["scene"]} zone {zone["zone_id"]}',
            description=f'{summary} along {zone.get("length_m", 0.0):.1f} m, geo-localized '
                        'by RZDG from a survey drive',
            update_date=rfc3339(options.update_date)),
        start_date=rfc3339(options.start_date),
        end_date=rfc3339(options.start_date + timedelta(hours=options.valid_hours)),
        is_start_date_verified=bool(options.start_date_verified),
        is_end_date_verified=bool(options.end_date_verified),
        is_start_position_verified=False, is_end_position_verified=False,
        location_method=LOCATION_METHOD, vehicle_impact=options.vehicle_impact,
        rzdg_scene=zone['scene'], rzdg_zone_id=int(zone['zone_id']),
        rzdg_num_devices=len(devices), rzdg_device_ids=devices)
    if road is not None:
        from rzdg.publish.lanes import zone_impact
        props.update(zone_impact([(predictions[m].lat_deg, predictions[m].lon_deg)
                                  for m in geometry.members], road))
    return dict(id=_uuid('road-event', source, zone['scene'], *sorted(devices)), type='Feature',
                properties=props, geometry=dict(type='LineString',
                                                coordinates=geometry.coordinates))


def device_feature(pred, options: WZDxOptions, road_event_id: str | None = None,
                   direction: str | None = None) -> dict:
    """One WZDx FieldDeviceFeature (location marker, a delineator) of a localized object;
    RZDG's class, confidence and position sigma as ``rzdg_*`` properties (WZDx has no
    accuracy field)."""
    source = options.source_id()
    core = dict(device_type='location-marker', data_source_id=source,
                device_status=options.device_status, update_date=rfc3339(options.update_date),
                has_automatic_location=False, road_names=list(options.road_names),
                name=f'{pred.cls} {pred.track_id}',
                description=f'{pred.cls} geo-localized by RZDG (scene {pred.scene}, track '
                            f'{pred.track_id})')
    marked = dict(type=MARKED_LOCATION_TYPE)
    if road_event_id is not None:
        core['road_event_ids'] = [road_event_id]
        marked['road_event_id'] = road_event_id
    if direction is not None:
        core['road_direction'] = direction
    return dict(id=device_id(pred, source), type='Feature',
                properties=dict(core_details=core, marked_locations=[marked],
                                rzdg_class=pred.cls, rzdg_confidence=round(pred.confidence, 4),
                                rzdg_sigma_m=round(pred.sigma_m, 4), rzdg_scene=pred.scene,
                                rzdg_track_id=pred.track_id),
                geometry=dict(type='Point', coordinates=[pred.lon_deg, pred.lat_deg]))


def _feed_info(options: WZDxOptions) -> dict:
    return dict(publisher=options.publisher, version=WZDX_VERSION,
                update_date=rfc3339(options.update_date),
                data_sources=[dict(data_source_id=options.source_id(),
                                   organization_name=options.organization_name,
                                   update_date=rfc3339(options.update_date))])


@dataclass
class WZDxFeeds:
    """Both feeds of one run, and the zones left out of the Work Zone Feed (with why)."""

    work_zone_feed: dict
    device_feed: dict
    skipped_zones: list[str]


def build_feeds(predictions, zones, trajectories: dict, options=None,
                strict: bool = False, roads: dict | None = None) -> WZDxFeeds:
    """Work Zone Feed and Device Feed of a run: ``predictions`` ([GeoPrediction]), ``zones``
    (:func:`rzdg.geo.zones.build_zones` of them), ``trajectories`` (``{scene: (M, 2) lat/lon}``
    of the ego's key frames).  A zone that cannot be a road event (one device, or all at one
    point) raises with ``strict``, else is left out with a log line; its devices stay in the
    Device Feed, linked to no road event.  ``roads``: ``{scene: RoadModel}`` of the scenes an HD
    map covers, whose zones get their closed / shifted lanes.  Both feeds are validated."""
    options = WZDxOptions.from_dict(options).resolved()
    events, link, skipped = [], {}, []
    for zone in zones:
        try:
            if zone['scene'] not in trajectories:
                raise WZDxInputError(f'direction: no ego trajectory of scene {zone["scene"]}')
            geometry = zone_geometry(zone, predictions, trajectories[zone['scene']])
        except WZDxInputError as err:
            if strict:
                raise
            skipped.append(str(err))
            logger.info('WZDx: road event left out: %s', err)
            continue
        event = road_event(zone, predictions, geometry, options,
                           (roads or {}).get(zone['scene']))
        events.append(event)
        link.update({m: (event['id'], geometry.direction) for m in geometry.members})
    devices = [device_feature(p, options, *link.get(i, (None, None)))
               for i, p in enumerate(predictions)]
    feeds = WZDxFeeds(
        dict(feed_info=_feed_info(options), type='FeatureCollection', features=events),
        dict(feed_info=_feed_info(options), type='FeatureCollection', features=devices),
        skipped)
    check_work_zone_feed(feeds.work_zone_feed)
    check_device_feed(feeds.device_feed)
    return feeds


def write_feeds(feeds: WZDxFeeds, work_zone_path=None, device_path=None) -> None:
    """Validate, then write the feeds given a path atomically (GeoJSON)."""
    from rzdg.utils.io import atomic_dump_json
    check_work_zone_feed(feeds.work_zone_feed)
    check_device_feed(feeds.device_feed)
    if work_zone_path:
        atomic_dump_json(work_zone_path, feeds.work_zone_feed)
    if device_path:
        atomic_dump_json(device_path, feeds.device_feed)
