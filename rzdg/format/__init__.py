"""The RZDG file format (docs/dataset_format.md), one leaf package on top of
:mod:`rzdg.structures`: the readers of every file (malformed input raises
:class:`RZDGFormatError` naming the file and line), the object classes, the box-size layouts
(:mod:`rzdg.format.boxes`), the prediction files (:mod:`rzdg.format.predictions`) and the
writer the simulator uses (:mod:`rzdg.format.writer`, which needs OpenCV: import it by name).

Needs numpy (OpenCV / Pillow only to read images), never torch or mmdet3d, so geo-localization
runs without the model stack."""
from rzdg.format.calib import format_calib, read_calib
from rzdg.format.classes import CLASSES, IGNORE_CLASS, normalize_class
from rzdg.format.errors import RZDGFormatError
from rzdg.format.geo_gt import GeoObject, read_geo_gt
from rzdg.format.labels import (LabelObject, format_label, kitti_difficulty, read_label,
                                read_track_ids)
from rzdg.format.poses import Sequence, format_pose, read_pose, read_poses, read_sequence
from rzdg.format.road import RoadModel, ZoneTruth, read_road
from rzdg.format.root import RZDGRoot, read_imageset
from rzdg.format.sensors import read_image, read_image_size, read_lidar, read_mask

__all__ = ['CLASSES', 'IGNORE_CLASS', 'GeoObject', 'LabelObject', 'RZDGFormatError', 'RZDGRoot',
           'Sequence', 'format_calib', 'format_label', 'format_pose', 'kitti_difficulty',
           'normalize_class', 'read_calib', 'read_geo_gt', 'read_image', 'read_image_size',
           'read_imageset', 'read_label', 'read_lidar', 'read_mask', 'read_pose', 'read_poses',
           'read_sequence', 'read_track_ids', 'RoadModel', 'ZoneTruth', 'read_road']
