"""A dataset root: its splits (``ImageSets/<split>.txt``), scenes and per-frame files."""
from __future__ import annotations

from pathlib import Path

from rzdg.format.calib import read_calib
from rzdg.format.errors import RZDGFormatError, text_fields
from rzdg.format.geo_gt import GeoObject, read_geo_gt
from rzdg.format.labels import read_label, read_track_ids
from rzdg.format.poses import Sequence, read_pose, read_poses, read_sequence
from rzdg.format.road import RoadModel, read_road
from rzdg.format.sensors import read_image, read_image_size, read_lidar, read_mask
from rzdg.structures.frames import Pose


def read_imageset(path) -> list[str]:
    """Read ``ImageSets/<split>.txt``: one frame id per line."""
    ids = []
    for line_no, fields in text_fields(path):
        if len(fields) != 1:
            raise RZDGFormatError(path, 'expected one frame id per line', line_no)
        ids.append(fields[0])
    return ids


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

    def road(self, scene) -> RoadModel | None:
        """The scene's ``road/<scene>.json`` (road model and zone truth), None without one."""
        path = self.root / 'road' / f'{scene}.json'
        return read_road(path) if path.is_file() else None
