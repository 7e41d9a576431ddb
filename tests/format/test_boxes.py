"""The box-size layouts: label h w l, mmdet3d camera l h w, checked against mmdet3d's own boxes."""
import numpy as np

from rzdg.format.boxes import (camera_box_to_label, camera_dims_to_label,
                                   label_dims_to_camera, label_to_camera_box)


def test_label_and_camera_layouts_round_trip():
    hwl = np.array([1.29, 0.41, 2.14])                # a barrier: h w l
    assert label_dims_to_camera(hwl).tolist() == [2.14, 1.29, 0.41]     # l h w
    assert camera_dims_to_label(label_dims_to_camera(hwl)).tolist() == hwl.tolist()
    many = np.random.default_rng(0).uniform(0.1, 3, (5, 3))
    assert np.array_equal(camera_dims_to_label(label_dims_to_camera(many)), many)
    box = label_to_camera_box([1.0, 1.6, 20.0], hwl, 0.3)
    loc, dims, ry = camera_box_to_label(box)
    assert loc.tolist() == [1.0, 1.6, 20.0] and dims.tolist() == hwl.tolist() and ry == 0.3


def test_camera_box_means_what_mmdet3d_reads():
    from mmdet3d.structures import CameraInstance3DBoxes
    hwl = [1.29, 0.41, 2.14]
    box = CameraInstance3DBoxes(label_to_camera_box([1.0, 1.6, 20.0], hwl, 0.0)[None])
    assert np.isclose(float(box.height[0]), 1.29)          # mmdet3d's height: the label's h
    # yaw 0: the box's length runs along camera x, its width along camera z
    corners = box.corners[0].numpy()
    assert np.isclose(np.ptp(corners[:, 0]), 2.14) and np.isclose(np.ptp(corners[:, 2]), 0.41)
    assert np.isclose(corners[:, 1].max(), 1.6)            # bottom centre at y = 1.6 (y down)
