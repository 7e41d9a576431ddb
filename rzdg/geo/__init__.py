"""Geo-localization of the RZDG pipeline: tracklets -> WGS84 positions -> evaluation.

Pure numpy / scipy / filterpy / pyproj / shapely (matplotlib for maps); no torch or mmdet3d.
"""
from rzdg.geo.config import DEFAULT_CONFIG, GEO_TUNING_SEED, PAPER_CONFIG, load_geoloc_config
from rzdg.geo.exact import SceneFrame, cam_to_wgs84
from rzdg.geo.fusion import FUSIONS, TRANSFORMS, FusionParams, fuse_tracklet
from rzdg.geo.metrics import haversine_m, match_predictions, prf
from rzdg.geo.paper import EARTH_RADIUS_M, paper_cam_to_latlon
from rzdg.geo.pipeline import (GeoPrediction, GeoRun, SceneTracks, evaluate, fuse_scene,
                               geolocalize_split, load_scene, localize_scene, run_geoloc,
                               track_scene, tracker_inputs, write_geo_outputs)

__all__ = ['DEFAULT_CONFIG', 'EARTH_RADIUS_M', 'GEO_TUNING_SEED', 'FUSIONS', 'FusionParams',
           'GeoPrediction', 'GeoRun', 'SceneFrame', 'SceneTracks', 'TRANSFORMS', 'cam_to_wgs84',
           'evaluate', 'fuse_scene', 'fuse_tracklet', 'geolocalize_split', 'haversine_m',
           'load_scene', 'localize_scene', 'load_geoloc_config', 'match_predictions',
           'paper_cam_to_latlon', 'PAPER_CONFIG', 'prf', 'run_geoloc', 'track_scene',
           'tracker_inputs', 'write_geo_outputs']
