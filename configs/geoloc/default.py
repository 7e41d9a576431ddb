# RZDG's geo-localization, the best measured by tools/benchmark_geo.py (README "Geo-localization").
# Read by tools/geoloc.py, RZDGGeoMetric, tools/demo.py and the benchmarks (rzdg/geo/config.py);
# every geo-localization setting lives here or in paper.py, nowhere else.

# AB3DMOT-style tracker: a 2 m gate (barriers 1.75 m) widened by 0.1 m per metre of range
# (GNSS/INS heading noise moves far detections most), measurement noise growing with range, 2 hits
# to confirm, 4 missed key frames to die (on every sweep both count key-frame intervals:
# rzdg.geo.config.at_sweep_rate). Barriers set end to end stand 1.7 m (boards) to 3.55 m apart,
# centre to centre: a 2 m gate let a barrier's track step onto its neighbour's detections when
# the detector missed it. On tuning seed 7 (best barrier F1, every sweep: the sweep of the
# confidence comment with `--config` a copy of this file with that gate and only its weights,
# `--visibility-weights 0.25 --consistency-weights 0`) barrier gate 2.0 / 1.75 / 1.5 gave
# 0.711 / 0.715 / 0.716 and on tuning seed 11 0.827 / 0.840 / 0.835 (key frames: seed 7
# 0.708 / 0.726 / 0.722, seed 11 0.779 / 0.788 / 0.784); a beacon gate of 1.5 m changed their
# F1 by under 0.005.
# Each frame's detections first go through a BEV NMS at IoU 0.1 per class
# (rzdg/tracking/preprocess.py): the detector's own NMS keeps overlaps up to 0.4, so that
# barriers set end to end survive, and its duplicates would be born as tracks. Chosen on tuning
# seed 7 with the confidence thresholds of 2026-12-22 (key frames, best F1 per class over
# min_confidence, all 20 scenes, by nms_iou None / 0.01 / 0.1 / 0.2 / 0.3): road_beacon 0.863 /
# 0.876 / 0.876 / 0.873 / 0.875, barrier 0.535 / 0.690 / 0.708 / 0.660 / 0.589 (with `--config`
# a copy of this file with that nms_iou; on the 46.08 m grid's predictions before: barrier
# 0.514 / 0.633 / 0.679 / 0.648 / 0.572).
tracker = dict(
    type='RZDGTracker',
    score_thr=0.2,
    use_timestamps=True,
    early_output=False,
    kf=dict(init_std=1.0, init_vel_std=0.5, process_std=0.05, process_vel_std=0.05,
            meas_std=0.1, meas_std_per_m=0.035, meas_yaw_std_rad=1.0),
    classes=dict(
        road_beacon=dict(metric='dist_3d', gate=2.0, matcher='hungarian', min_hits=2,
                         max_age=4, gate_per_m=0.1, nms_iou=0.1),
        barrier=dict(metric='dist_3d', gate=1.75, matcher='hungarian', min_hits=2, max_age=4,
                     gate_per_m=0.1, nms_iou=0.1)))
# tracklets of one static object split by a lost track are merged (rzdg/geo/merge.py)
merge = dict(dist_m=1.0, sigma_k=2.0, max_m=3.0)
# one position per tracklet: Tukey-weighted, range-dependent observation noise
fusion = dict(method='robust', sigma0_m=0.1, sigma_per_m=0.035, robust_c=4.0, min_scale=0.05,
              iterations=10)
# camera-rect -> WGS84 through the full calibration and pose; tracking in the scene's ENU frame,
# where static objects stay put
transform = dict(method='exact', tracking_frame='world')
# GNSS/INS headings (rzdg/geo/poses.py): a constant bias removed, read from the course over ground
# along chords of 5 m, then smoothed with this yaw-acceleration noise (rad^2/s^3)
headings = dict(course_bias=True, course_baseline_m=5.0, smooth_q=0.003)
# Track confidence (rzdg/geo/confidence.py): mean detection score x visibility (frames detected /
# frames the fused position was in the detector's view) x consistency (1 / reduced chi-square of
# the per-frame positions in the fusion's noise model, widened by the class's size), each to its
# weight. Objects below their class's min_confidence are neither published nor evaluated: the
# tracker keeps weak detections (recall), the evidence confirms objects (precision).
confidence = dict(
    # the detector's range, LiDAR frame: the point_cloud_range the CPU PointPillars runs on for
    # geo-localization (configs/pointpillars_rzdg_sim_cpu_geo.py), within the camera's 90-degree
    # HFOV, where its training labels are (RZDG-Sim labels only objects in the camera's view)
    fov=dict(x_min_m=0.0, x_max_m=69.12, y_max_abs_m=15.36, hfov_deg=90.0),
    # how far one object's box centres may spread besides the noise model (partial views)
    size_m=dict(road_beacon=0.3, barrier=1.0),
    # Weights and thresholds chosen on tuning seed 7 (rzdg.geo.config.GEO_TUNING_SEED; RZDG-Sim,
    # all 20 scenes: 2,000 sweeps at 10 Hz, 500 of them key frames, 254 beacons / 217 barriers,
    # none of them seen in training) from the shipped CPU PointPillars' boxes of every sweep on
    # the 69.12 m grid (the 2,254-iteration detector of learning.json, NMS at 0.4): every
    # visibility x consistency weight pair, each class's threshold the lowest of its highest
    # F1 @ 1 m, the pair of the highest mean of those F1s:
    #   D=work_dirs/tuning/data_seed7
    #   python tools/create_data.py --root $D --sweeps val train --workers 2
    #   for split in val train; do python tools/test.py configs/pointpillars_rzdg_sim_cpu_geo.py \
    #       checkpoints/pointpillars_rzdg_sim_cpu.pth --work-dir work_dirs/s7/test_$split \
    #       --data-root $D --pred-dir work_dirs/s7/predictions \
    #       --ann-file rzdg_infos_${split}_sweeps.pkl --format-only; done
    #   python tools/benchmark_geo.py --data $D --split all --pred work_dirs/s7/predictions \
    #       --sweeps --sweep-confidence --sweep-step 0.01 \
    #       --visibility-weights 0 0.125 0.25 0.5 1 --consistency-weights 0 0.25 0.5 1 \
    #       --json benchmarks/results/geo_confidence_sweep_seed7.json \
    #       --png benchmarks/results/geo_confidence_sweep_seed7.png
    # (the data: python tools/benchmark_learning.py --seed 7 --allow-tuning-seed --data-only
    # --out work_dirs/tuning). Visibility 0.25, consistency 0 again had the highest mean best F1;
    # full weight on visibility drops true barriers the detector finds in under half of the
    # frames they are in view, and consistency never helped: false tracks are as consistent as
    # true ones, so it is computed and published but weighs nothing. Thresholds:
    # road_beacon 0.35: F1 0.879 (P 0.938, R 0.827); barrier 0.29: F1 0.715 (P 0.825, R 0.631).
    # Key frames alone (without --sweeps) gave 0.876 / 0.726 at 0.34 / 0.31 (gate 2 m: 0.876 /
    # 0.708, the thresholds before); on tuning seed 11 every sweep gave 0.898 / 0.840 and key
    # frames 0.881 / 0.789 (benchmarks/results/geo_confidence_sweep_seed{7,11}{,_keyframes}.json,
    # the same commands). With no threshold both modes reach nearly the same barriers (the rows
    # at min_confidence 0: seed 7 151 / 148 of 217, seed 11 170 / 174 of 213): the barriers'
    # recall is the detector's (README, Results).
    weights=dict(score=1.0, visibility=0.25, consistency=0.0),
    min_confidence=dict(road_beacon=0.35, barrier=0.29))
