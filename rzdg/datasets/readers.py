"""Readers for every file of the RZDG format (docs/dataset_format.md).

They need only numpy/opencv, never mmdet3d, so geo-localization runs without the model stack.
Malformed input raises :class:`RZDGFormatError` naming the file and the 1-based line.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rzdg.structures.frames import Calibration, Pose, invert_rigid, to_homogeneous

CLASSES = ('road_beacon', 'barrier')
IGNORE_CLASS = 'DontCare'
_CLASS_ALIASES = {'roadbeacon': 'road_beacon', 'beacon': 'road_beacon', 'barrier': 'barrier'}
_SCENE_NAME = re.compile(r'^[A-Za-z0-9_\-]+$')


class RZDGFormatError(ValueError):
    """Malformed RZDG file; the message names the file and, where known, the line."""

    def __init__(self, path, message: str, line_no: int | None = None):
        where = f'{path}' if line_no is None else f'{path}:{line_no}'
        super().__init__(f'{where}: {message}')
        self.path, self.message, self.line_no = str(path), message, line_no

    def __reduce__(self):
        # picklable with its own arguments, so it crosses worker-process boundaries intact
        return type(self), (self.path, self.message, self.line_no)


def normalize_class(name: str, path='<label>', line_no=None) -> str:
    """Map 'Road beacon', 'ROAD_BEACON', 'Barrier', ... to a canonical class or 'DontCare'."""
    if name == IGNORE_CLASS:
        return IGNORE_CLASS
    key = re.sub(r'[\s_\-]+', '', name).lower()
    if key in _CLASS_ALIASES:
        return _CLASS_ALIASES[key]
    raise RZDGFormatError(path, f'unknown class {name!r} (expected one of {CLASSES} or '
                                f'{IGNORE_CLASS!r})', line_no)


def _fields(path, comments: bool = True):
    """(line_no, fields) of the non-empty lines of a text file; lines starting with '#' are
    skipped when ``comments``."""
    path = Path(path)
    if not path.is_file():
        raise RZDGFormatError(path, 'missing file')
    with open(path, encoding='ascii', errors='replace') as f:
        for line_no, line in enumerate(f, 1):
            fields = line.split()
            if fields and not (comments and fields[0].startswith('#')):
                yield line_no, fields


def _floats(fields, path, line_no, what='value'):
    try:
        values = [float(v) for v in fields]
    except ValueError as err:
        raise RZDGFormatError(path, f'non-numeric {what}: {err}', line_no) from None
    if not all(math.isfinite(v) for v in values):
        raise RZDGFormatError(path, f'NaN or infinite {what}', line_no)
    return values


# ---------------------------------------------------------------- calibration
def read_calib(path) -> Calibration:
    """Read ``calib/<frame>.txt`` (P0, R0_rect, Tr_velo_to_cam, Tr_imu_to_velo)."""
    mats, sizes = {}, {'R0_rect': 9}
    for line_no, fields in _fields(path):
        key = fields[0].rstrip(':')
        values = _floats(fields[1:], path, line_no, f'entry of {key}')
        want = sizes.get(key, 12)
        if len(values) != want:
            raise RZDGFormatError(path, f'{key} has {len(values)} numbers, expected {want}',
                                  line_no)
        mats[key] = (np.array(values).reshape(3, 3) if want == 9 else
                     np.array(values).reshape(3, 4), line_no)
    for key in ('P0', 'R0_rect', 'Tr_velo_to_cam', 'Tr_imu_to_velo'):
        if key not in mats:
            raise RZDGFormatError(path, f'missing calibration key {key}')
    imu_to_velo = to_homogeneous(mats['Tr_imu_to_velo'][0])
    if 'Tr_velo_to_imu' in mats:
        velo_to_imu, line_no = mats['Tr_velo_to_imu']
        if not np.allclose(to_homogeneous(velo_to_imu), invert_rigid(imu_to_velo), atol=1e-4):
            raise RZDGFormatError(path, 'Tr_velo_to_imu is not the inverse of Tr_imu_to_velo',
                                  line_no)
    extra = {k: v for k, (v, _) in mats.items()
             if k not in ('P0', 'R0_rect', 'Tr_velo_to_cam', 'Tr_imu_to_velo', 'Tr_velo_to_imu')}
    return Calibration(P0=mats['P0'][0], R0_rect=to_homogeneous(mats['R0_rect'][0]),
                       Tr_velo_to_cam=to_homogeneous(mats['Tr_velo_to_cam'][0]),
                       Tr_imu_to_velo=imu_to_velo, extra=extra)


def format_calib(calib: Calibration) -> str:
    """Calibration -> text of a ``calib/<frame>.txt`` file."""
    def row(name, mat):
        return name + ': ' + ' '.join(f'{v:.12e}' for v in np.asarray(mat).ravel()) + '\n'
    text = row('P0', calib.P0)
    for key, mat in sorted((calib.extra or {}).items()):
        text += row(key, mat)
    return (text + row('R0_rect', calib.R0_rect[:3, :3]) + row('Tr_velo_to_cam',
            calib.Tr_velo_to_cam[:3]) + row('Tr_imu_to_velo', calib.Tr_imu_to_velo[:3])
            + row('Tr_velo_to_imu', calib.Tr_velo_to_imu[:3]))


# ---------------------------------------------------------------- labels
@dataclass
class LabelObject:
    """One KITTI label line; location is the bottom centre in camera-rect."""

    cls: str
    truncated: float
    occluded: int
    alpha: float
    bbox2d: np.ndarray          # x1 y1 x2 y2 (pixels)
    dims_hwl: np.ndarray        # h w l (m)
    location_rect: np.ndarray   # x y z (m)
    rotation_y: float           # rad
    score: float | None = None
    line_no: int = 0

    @property
    def box_cam(self) -> np.ndarray:
        """``x y z h w l ry`` as used by :func:`rzdg.structures.frames.cam_boxes_to_lidar`."""
        return np.concatenate([self.location_rect, self.dims_hwl, [self.rotation_y]])


def read_label(path, with_score: bool | None = None) -> list[LabelObject]:
    """Read a KITTI label (15 columns) or prediction (16 columns, with score) file."""
    objects = []
    allowed = {True: (16,), False: (15,), None: (15, 16)}[with_score]
    for line_no, fields in _fields(path, comments=False):
        if len(fields) not in allowed:
            raise RZDGFormatError(path, f'{len(fields)} columns, expected '
                                        f'{" or ".join(map(str, allowed))}', line_no)
        # KITTI class names have no spaces ('Road_beacon'): a space adds a column
        cls = normalize_class(fields[0], path, line_no)
        v = _floats(fields[1:], path, line_no)
        if v[1] != int(v[1]) or not 0 <= v[1] <= 3:
            raise RZDGFormatError(path, f'occluded must be 0..3, got {fields[2]}', line_no)
        objects.append(LabelObject(
            cls=cls, truncated=v[0], occluded=int(v[1]), alpha=v[2],
            bbox2d=np.array(v[3:7]), dims_hwl=np.array(v[7:10]),
            location_rect=np.array(v[10:13]), rotation_y=v[13],
            score=v[14] if len(v) == 15 else None, line_no=line_no))
    return objects


def format_label(obj: LabelObject) -> str:
    """LabelObject -> one KITTI line (16 columns when it has a score)."""
    values = [obj.truncated, obj.occluded, obj.alpha, *obj.bbox2d, *obj.dims_hwl,
              *obj.location_rect, obj.rotation_y]
    text = obj.cls + ' ' + ' '.join(
        str(int(x)) if i == 1 else f'{x:.4f}' for i, x in enumerate(values))
    return text + (f' {obj.score:.4f}' if obj.score is not None else '') + '\n'


def kitti_difficulty(obj: LabelObject) -> int:
    """KITTI criteria as mmdet3d applies them (2D height strictly above 40/25/25 px):
    0 easy, 1 moderate, 2 hard, -1 none."""
    height = obj.bbox2d[3] - obj.bbox2d[1]
    for level, (min_h, max_occ, max_trunc) in enumerate(
            [(40, 0, 0.15), (25, 1, 0.30), (25, 2, 0.50)]):
        if height > min_h and obj.occluded <= max_occ and obj.truncated <= max_trunc:
            return level
    return -1


def read_track_ids(path, num_labels: int | None = None) -> np.ndarray:
    """Read ``track_0/<frame>.txt``: one geo object id per label line (-1 = not surveyed)."""
    ids = []
    for line_no, fields in _fields(path):
        if len(fields) != 1 or not re.fullmatch(r'-?\d+', fields[0]):
            raise RZDGFormatError(path, f'expected one integer, got {" ".join(fields)!r}',
                                  line_no)
        ids.append(int(fields[0]))
    if num_labels is not None and len(ids) != num_labels:
        raise RZDGFormatError(path, f'{len(ids)} ids for {num_labels} label lines')
    return np.array(ids, dtype=np.int64)


# ---------------------------------------------------------------- sensors
def read_lidar(path) -> np.ndarray:
    """Read ``lidar/<frame>.bin`` -> (N, 4) float32 x, y, z, intensity."""
    path = Path(path)
    if not path.is_file():
        raise RZDGFormatError(path, 'missing file')
    size = path.stat().st_size
    if size % 16:
        raise RZDGFormatError(path, f'truncated point cloud: {size} bytes is not a multiple '
                                    'of 16 (4 float32 per point)')
    points = np.fromfile(path, dtype='<f4').reshape(-1, 4)
    if not np.isfinite(points).all():
        raise RZDGFormatError(path, 'NaN or infinite coordinate')
    return points


def _read_png(path, flags):
    import cv2
    path = Path(path)
    if not path.is_file():
        raise RZDGFormatError(path, 'missing file')
    img = cv2.imread(str(path), flags)
    if img is None:
        raise RZDGFormatError(path, 'not a readable image')
    return img


def read_image(path) -> np.ndarray:
    """Read ``image_0/<frame>.png`` -> HxWx3 uint8 RGB."""
    import cv2
    img = _read_png(path, cv2.IMREAD_COLOR)
    return img[..., ::-1].copy()


def read_image_size(path, decode: bool = False) -> tuple[int, int]:
    """(height, width) of an image from its header; ``decode`` also decodes every pixel (a
    truncated PNG has a valid header)."""
    from PIL import Image, UnidentifiedImageError
    path = Path(path)
    if not path.is_file():
        raise RZDGFormatError(path, 'missing file')
    try:
        with Image.open(path) as img:
            if decode:
                img.load()
            width, height = img.size
    except (UnidentifiedImageError, OSError, SyntaxError, ValueError) as err:
        if decode:
            raise RZDGFormatError(path, f'image does not decode ({err})') from None
        if isinstance(err, UnidentifiedImageError):
            raise RZDGFormatError(path, 'not a readable image') from None
        raise
    return height, width


def read_mask(path) -> np.ndarray:
    """Read ``mask_0/<frame>.png`` -> HxW uint8 class indices (0, 1, 2 or 255)."""
    import cv2
    mask = _read_png(path, cv2.IMREAD_UNCHANGED)
    if mask.ndim != 2 or mask.dtype != np.uint8:
        raise RZDGFormatError(path, f'mask must be 8-bit single-channel, got shape '
                                    f'{mask.shape} {mask.dtype}')
    bad = ~np.isin(mask, (0, 1, 2, 255))
    if bad.any():
        y, x = np.argwhere(bad)[0]
        raise RZDGFormatError(path, f'pixel ({x}, {y}) has value {mask[y, x]}, '
                                    'expected 0, 1, 2 or 255')
    return mask


# ---------------------------------------------------------------- poses, sequences, geo truth
def _pose(fields, path, line_no) -> Pose:
    if len(fields) != 6:
        raise RZDGFormatError(path, f'{len(fields)} numbers, expected 6 '
                                    '(lat lon alt roll pitch yaw)', line_no)
    lat, lon, alt, roll, pitch, yaw = _floats(fields, path, line_no)
    if not -90 <= lat <= 90 or not -180 <= lon <= 180:
        raise RZDGFormatError(path, f'latitude/longitude out of range: {lat}, {lon}', line_no)
    return Pose(lat, lon, alt, roll, pitch, yaw % 360.0)


def read_poses(path) -> list[Pose]:
    """Read an oxts file: one ``lat lon alt roll pitch yaw`` line per frame (degrees)."""
    return [_pose(fields, path, line_no) for line_no, fields in _fields(path)]


def read_pose(path) -> Pose:
    """Read a per-frame ``oxts/<frame>.txt`` (exactly one pose)."""
    poses = read_poses(path)
    if len(poses) != 1:
        raise RZDGFormatError(path, f'{len(poses)} poses in a per-frame oxts file, expected 1')
    return poses[0]


def format_pose(pose: Pose) -> str:
    return (f'{pose.lat_deg:.10f} {pose.lon_deg:.10f} {pose.alt_m:.4f} {pose.roll_deg:.6f} '
            f'{pose.pitch_deg:.6f} {pose.yaw_deg:.6f}\n')


@dataclass
class Sequence:
    """Frames of one scene, in time order."""

    scene: str
    frame_ids: list
    timestamps_s: np.ndarray


def read_sequence(path) -> Sequence:
    """Read ``sequences/<scene>.txt`` (``frame_id timestamp_s`` lines)."""
    path = Path(path)
    scene = path.stem
    if not _SCENE_NAME.match(scene):
        raise RZDGFormatError(path, f'invalid scene name {scene!r}')
    frames, stamps = [], []
    for line_no, fields in _fields(path):
        if len(fields) != 2:
            raise RZDGFormatError(path, f'{len(fields)} columns, expected 2 '
                                        '(frame_id timestamp_s)', line_no)
        stamp = _floats(fields[1:], path, line_no, 'timestamp')[0]
        if stamps and stamp <= stamps[-1]:
            raise RZDGFormatError(path, f'timestamp {stamp} not after {stamps[-1]}', line_no)
        frames.append(fields[0])
        stamps.append(stamp)
    if not frames:
        raise RZDGFormatError(path, 'empty sequence')
    return Sequence(scene, frames, np.array(stamps))


@dataclass
class GeoObject:
    """A surveyed object: WGS84 position of its box centre (alt: bottom), degrees."""

    object_id: int
    cls: str
    lat_deg: float
    lon_deg: float
    alt_m: float | None = None


def read_geo_gt(path) -> list[GeoObject]:
    """Read ``geo_gt/<scene>.txt`` (``object_id class lat lon [alt]``)."""
    objects, seen = [], set()
    for line_no, fields in _fields(path):
        if len(fields) not in (4, 5):
            raise RZDGFormatError(path, f'{len(fields)} columns, expected 4 or 5 '
                                        '(object_id class lat lon [alt])', line_no)
        if not re.fullmatch(r'-?\d+', fields[0]):
            raise RZDGFormatError(path, f'object_id must be an integer, got {fields[0]!r}',
                                  line_no)
        obj_id = int(fields[0])
        if obj_id in seen:
            raise RZDGFormatError(path, f'duplicate object_id {obj_id}', line_no)
        seen.add(obj_id)
        cls = normalize_class(fields[1], path, line_no)
        values = _floats(fields[2:], path, line_no)
        objects.append(GeoObject(obj_id, cls, values[0], values[1],
                                 values[2] if len(values) == 3 else None))
    return objects


def read_imageset(path) -> list[str]:
    """Read ``ImageSets/<split>.txt``: one frame id per line."""
    ids = []
    for line_no, fields in _fields(path):
        if len(fields) != 1:
            raise RZDGFormatError(path, 'expected one frame id per line', line_no)
        ids.append(fields[0])
    return ids


# ---------------------------------------------------------------- the dataset root
class RZDGRoot:
    """Index of an RZDG dataset folder: splits, scenes, and per-frame file access."""

    def __init__(self, root):
        self.root = Path(root)
        if not self.root.is_dir():
            raise RZDGFormatError(self.root, 'dataset root does not exist')
        self._scenes = None
        self._scene_poses = {}
        self._frame_dirs = {}

    # ---- paths
    def frame_dir(self, frame_id: str) -> str:
        """'training' or 'testing' (looked up once per frame: every accessor asks)."""
        if frame_id in self._frame_dirs:
            return self._frame_dirs[frame_id]
        for top in ('training', 'testing'):
            if (self.root / top / 'calib' / f'{frame_id}.txt').is_file():
                self._frame_dirs[frame_id] = top
                return top
        raise RZDGFormatError(self.root / 'training' / 'calib' / f'{frame_id}.txt',
                              f'missing file (frame {frame_id} in neither training/ nor testing/)')

    def path(self, frame_id: str, kind: str) -> Path:
        """Path of one file of a frame; kind is a folder name (calib, lidar, label_0, ...)."""
        suffix = {'lidar': '.bin', 'image_0': '.png', 'mask_0': '.png'}.get(kind, '.txt')
        return self.root / self.frame_dir(frame_id) / kind / f'{frame_id}{suffix}'

    # ---- per frame
    def calib(self, frame_id):
        return read_calib(self.path(frame_id, 'calib'))

    def labels(self, frame_id):
        return read_label(self.path(frame_id, 'label_0'), with_score=False)

    def has_labels(self, frame_id) -> bool:
        return self.path(frame_id, 'label_0').is_file()

    def track_ids(self, frame_id, num_labels=None):
        path = self.path(frame_id, 'track_0')
        return read_track_ids(path, num_labels) if path.is_file() else None

    def lidar(self, frame_id):
        return read_lidar(self.path(frame_id, 'lidar'))

    def image(self, frame_id):
        return read_image(self.path(frame_id, 'image_0'))

    def image_size(self, frame_id) -> tuple[int, int]:
        return read_image_size(self.path(frame_id, 'image_0'))

    def mask(self, frame_id):
        return read_mask(self.path(frame_id, 'mask_0'))

    def pose(self, frame_id) -> Pose:
        """Per-frame oxts file, else the frame's line in its scene's ``_oxts.txt``."""
        path = self.path(frame_id, 'oxts')
        if path.is_file():
            return read_pose(path)
        scene = self.scene_of(frame_id)
        if scene is None:
            raise RZDGFormatError(path, 'missing file (and the frame is in no sequence)')
        if scene not in self._scene_poses:
            seq = self.scenes()[scene]
            pose_path = self.root / 'sequences' / f'{scene}_oxts.txt'
            poses = read_poses(pose_path)
            if len(poses) != len(seq.frame_ids):
                raise RZDGFormatError(pose_path, f'{len(poses)} poses for '
                                                 f'{len(seq.frame_ids)} frames of the scene')
            self._scene_poses[scene] = dict(zip(seq.frame_ids, poses))
        return self._scene_poses[scene][frame_id]

    # ---- splits and scenes
    def split(self, name: str) -> list[str]:
        return read_imageset(self.root / 'ImageSets' / f'{name}.txt')

    def scenes(self) -> dict[str, Sequence]:
        if self._scenes is None:
            folder = self.root / 'sequences'
            files = sorted(p for p in folder.glob('*.txt') if not p.stem.endswith('_oxts')) \
                if folder.is_dir() else []
            self._scenes = {seq.scene: seq for seq in map(read_sequence, files)}
            self._frame_scene = {f: s for s, seq in self._scenes.items() for f in seq.frame_ids}
        return self._scenes

    def scene_of(self, frame_id) -> str | None:
        self.scenes()
        return self._frame_scene.get(frame_id)

    def geo_gt(self, scene) -> list[GeoObject] | None:
        path = self.root / 'geo_gt' / f'{scene}.txt'
        return read_geo_gt(path) if path.is_file() else None

