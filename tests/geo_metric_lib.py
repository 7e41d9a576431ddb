"""GT boxes dressed as a 3D detector's predictions and an ``RZDGGeoMetric`` on them: shared
by the metric's and the geo output hook's tests."""
import pickle

import torch

from rzdg.format import CLASSES


def gt_samples(sim_root, split='val', box_type='lidar'):
    """The split's ground-truth boxes dressed up as a detector's predictions."""
    from mmdet3d.structures import CameraInstance3DBoxes, LiDARInstance3DBoxes
    with open(sim_root / f'rzdg_infos_{split}.pkl', 'rb') as f:
        infos = pickle.load(f)['data_list']
    samples = []
    for idx, info in enumerate(infos):
        inst = [i for i in info['instances'] if i['bbox_label_3d'] >= 0]
        if box_type == 'lidar':
            boxes = LiDARInstance3DBoxes(torch.tensor([i['bbox_3d_lidar'] for i in inst]))
        else:
            boxes = CameraInstance3DBoxes(torch.tensor([i['bbox_3d'] for i in inst]))
        samples.append(dict(sample_idx=idx, pred_instances_3d=dict(
            bboxes_3d=boxes, scores_3d=torch.full((len(inst),), 0.9),
            labels_3d=torch.tensor([i['bbox_label_3d'] for i in inst]))))
    return samples


def geo_metric(root, **kwargs):
    from mmdet3d.registry import METRICS
    metric = METRICS.build(dict(type='RZDGGeoMetric', data_root=str(root),
                                ann_file=str(root / 'rzdg_infos_val.pkl'), **kwargs))
    metric.dataset_meta = dict(classes=CLASSES)
    return metric
