# PointPillars for road beacons and barriers: mmdet3d's KITTI PointPillars with a finer pillar
# grid and two classes. Anchor sizes and heights: tools/dataset_stats.py on RZDG-Sim (see README).
_base_ = ['mmdet3d::_base_/models/pointpillars_hv_secfpn_kitti.py']

# 0.12 m pillars (KITTI: 0.16 m): a 0.25 m beacon still covers two pillars across.
voxel_size = [0.12, 0.12, 4]
# the dataset's point_cloud_range (configs/_base_/datasets/rzdg_3d_lidar.py)
pillar_range = [0, -39.36, -3, 69.12, 39.36, 1]
# [l, w, h] per anchor (dataset statistics) and the bottom height of the boxes in LiDAR z.
# Barriers come in two lengths (RSA 21 kinds): boards and guide walls 1.6-2.0 m, fence panels
# 3.45 m. One mean barrier anchor (2.14 x 0.41 x 1.29) left fences at a median best IoU of 0.39
# (boards / walls 0.59 / 0.62), and the detector found 33-43 % of fences within 30 m against
# 78 % of boards (tools/anchor_coverage.py and tools/analyze_detections.py on tuning seed 7,
# train / val split). Means of seed 7's boxes below and above 2.6 m long:
beacon_size = [0.3, 0.36, 1.03]
barrier_sizes = [[1.76, 0.44, 0.95], [3.45, 0.65, 2.0]]
anchor_sizes = [beacon_size, *barrier_sizes]
ground_z = -1.95

model = dict(
    data_preprocessor=dict(voxel_layer=dict(
        point_cloud_range=pillar_range, voxel_size=voxel_size, max_voxels=(20000, 40000))),
    # mmdet3d's PillarFeatureNet with its BN on a flat view: same weights and outputs, ~3x
    # faster pillar net on CPU (rzdg/models/pillar_encoder.py)
    voxel_encoder=dict(type='FlatBNPillarFeatureNet', voxel_size=voxel_size,
                       point_cloud_range=pillar_range),
    middle_encoder=dict(output_shape=[656, 576]),   # (y, x) = 78.72 / 0.12, 69.12 / 0.12
    bbox_head=dict(
        num_classes=2,
        # one anchor range (and assigner) per size, each matched against every class's boxes:
        # the two barrier sizes share a class, and a beacon-sized anchor never reaches the
        # thresholds on a barrier box (BEV IoU <= 0.18) nor a barrier anchor on a beacon
        assign_per_class=False,
        anchor_generator=dict(
            ranges=[[0, -39.36, ground_z, 69.12, 39.36, ground_z]] * len(anchor_sizes),
            sizes=anchor_sizes)),
    # beacons are pedestrian-sized in BEV: KITTI's pedestrian thresholds, for every size
    train_cfg=dict(assigner=[
        dict(type='Max3DIoUAssigner', iou_calculator=dict(type='mmdet3d.BboxOverlapsNearest3D'),
             pos_iou_thr=0.5, neg_iou_thr=0.35, min_pos_iou=0.35, ignore_iof_thr=-1)
    ] * len(anchor_sizes)),
    # BEV NMS at IoU 0.4, not KITTI's 0.01 (cars never overlap): barriers stand end to end
    # 0.1 m apart, so a box 0.05 m too long overlaps its neighbour's and 0.01 deleted it. The
    # shipped detector on tuning seed 7's val, mod AP3D barrier by nms_thr: 0.01 39.1, 0.1 43.2,
    # 0.25 44.2, 0.4 45.4, 0.6 42.5 (beacons 77.5 up to 0.4, 78.4 at 0.6)
    test_cfg=dict(score_thr=0.1, nms_thr=0.4, max_num=100))
