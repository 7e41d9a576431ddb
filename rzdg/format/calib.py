"""``calib/<frame>.txt``: the camera projection, rectification and the LiDAR / IMU extrinsics."""
from __future__ import annotations

import numpy as np

from rzdg.format.errors import RZDGFormatError, parse_floats, text_fields
from rzdg.structures.frames import Calibration, invert_rigid, to_homogeneous


def read_calib(path) -> Calibration:
    """Read ``calib/<frame>.txt`` (P0, R0_rect, Tr_velo_to_cam, Tr_imu_to_velo)."""
    mats, sizes = {}, {'R0_rect': 9}
    for line_no, fields in text_fields(path):
        key = fields[0].rstrip(':')
        values = parse_floats(fields[1:], path, line_no, f'entry of {key}')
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
