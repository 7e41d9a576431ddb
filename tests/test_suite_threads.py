"""The suite's one-thread-per-worker rule survives mmdet3d's KITTI evaluation, whose numba
parallel kernel runs on GNU OpenMP and sets the process's OpenMP thread count to its own."""
import os

import numpy as np
import pytest
import torch


@pytest.mark.skipif(not os.environ.get('PYTEST_XDIST_WORKER'), reason='a make test worker only')
def test_kitti_evaluation_leaves_torch_on_one_thread():
    from mmdet3d.evaluation.functional.kitti_utils.eval import d3_box_overlap_kernel
    assert torch.get_num_threads() == 1
    boxes = np.array([[0, 0, 10, 1, 1, 1, 0], [0.2, 0, 10, 1, 1, 1, 0.1]], dtype=np.float64)
    bev_overlap = np.ones((2, 2))                 # intersection areas, as its caller gives them
    d3_box_overlap_kernel(boxes, boxes, bev_overlap, -1)     # numba, parallel=True
    assert bev_overlap[0, 0] == pytest.approx(1.0)           # a unit box's 3D IoU with itself
    assert torch.get_num_threads() == 1
