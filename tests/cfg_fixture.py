"""Point a real config at a test fixture and shrink only what the CPU cannot afford.

Data roots, batch size, workers, epochs/iterations and (for the LiDAR grids) the point-cloud
range change; architecture, heads, losses, pipelines and evaluators stay those of the config.
"""
from __future__ import annotations

from rzdg.utils.config import walk_config, set_data_root

CPU_RANGE = [0, -15.36, -3, 30.72, 15.36, 1]   # covers the fixture's objects (6-30 m ahead)


def retarget(cfg, root: str, iterations: int = 2):
    """Use ``root`` (an RZDG fixture with infos) everywhere; keep every object for GT sampling;
    run ``iterations`` iterations and save a checkpoint after them."""
    set_data_root(cfg, root)
    for node in walk_config(cfg._cfg_dict):
        if 'sample_groups' in node:    # tiny fixture: keep every object for GT sampling
            node['prepare'] = dict(filter_by_difficulty=[],
                                   filter_by_min_points={c: 1 for c in node['classes']})
    for name in ('train_dataloader', 'val_dataloader', 'test_dataloader'):
        loader = cfg[name]
        loader.update(batch_size=1, num_workers=0, persistent_workers=False)
    cfg.train_cfg = dict(type='IterBasedTrainLoop', max_iters=iterations,
                         val_begin=iterations + 1)   # tools/test.py evaluates instead
    cfg.param_scheduler = []
    cfg.default_hooks.checkpoint = dict(type='CheckpointHook', interval=iterations,
                                        by_epoch=False)
    cfg.default_hooks.logger = dict(type='LoggerHook', interval=1)
    cfg.log_processor = dict(type='LogProcessor', window_size=1, by_epoch=False)
    return cfg


def shrink_lidar_grid(cfg, approx_range=CPU_RANGE):
    """Smaller BEV grid, same voxel size: fewer pillars for a CPU step. The grid stays a
    multiple of 16 cells, as the sparse / SECOND backbones' strides need."""
    model = cfg.model
    voxel_layer = model.data_preprocessor.voxel_layer
    voxel = voxel_layer.voxel_size
    cell_x, cell_y = 16 * voxel[0], 16 * voxel[1]
    x_max = cell_x * round(approx_range[3] / cell_x)
    y_half = cell_y * round(approx_range[4] / cell_y)
    point_range = [0, -y_half, approx_range[2], x_max, y_half, approx_range[5]]
    voxel_layer.point_cloud_range = point_range
    for key in ('voxel_encoder', 'pts_voxel_encoder'):
        if key in model:
            model[key].point_cloud_range = point_range
    nx, ny = round(x_max / voxel[0]), round(2 * y_half / voxel[1])
    if 'middle_encoder' in model:
        model.middle_encoder.output_shape = [ny, nx]
    if 'pts_middle_encoder' in model:
        nz = round((point_range[5] - point_range[2]) / voxel[2]) + 1
        model.pts_middle_encoder.sparse_shape = [nz, ny, nx]
    head = model.get('bbox_head') or model.get('pts_bbox_head')
    head.anchor_generator.ranges = [[*point_range[:2], r[2], *point_range[3:5], r[5]]
                                    for r in head.anchor_generator.ranges]
    return cfg


def shrink_images(cfg, scale=(320, 180)):
    """Resize images to the fixture's own size instead of up-sampling them to 1280x720."""
    for node in walk_config(cfg._cfg_dict):
        if node.get('type') == 'AffineResize':
            node['img_scale'] = scale
        elif node.get('type') == 'Resize' and 'scale' in node:
            node['scale'] = scale
        elif node.get('type') == 'RandomResize':
            node['scale'] = [scale, (scale[0] * 5 // 4, scale[1] * 5 // 4)]
    return cfg


def shrink_for_cpu(cfg):
    """The CPU reductions that apply to this config's model."""
    if 'voxel_layer' in cfg.model.get('data_preprocessor', {}):
        shrink_lidar_grid(cfg)
    return shrink_images(cfg)
