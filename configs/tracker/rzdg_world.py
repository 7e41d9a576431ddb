# The default tracker of tools/geoloc.py (best measured by tools/benchmark_geo.py): tracking in
# the scene's ENU frame, where static objects stay put; a 2 m gate widened by 0.1 m per metre
# of range (GNSS/INS heading noise moves far detections most); measurement noise growing with
# range; 2 hits to confirm, 4 missed key frames to die; split tracklets of one object merged.
# Equal to rzdg.tracking.config.DEFAULT_TRACKER (tests/test_tracking.py checks it).
tracker = dict(
    type='RZDGTracker',
    frame='world',
    score_thr=0.2,
    use_timestamps=True,
    early_output=False,
    kf=dict(init_std=1.0, init_vel_std=0.5, process_std=0.05, process_vel_std=0.05,
            meas_std=0.1, meas_std_per_m=0.035, meas_yaw_std_rad=1.0),
    classes=dict(
        road_beacon=dict(metric='dist_3d', gate=2.0, matcher='hungarian', min_hits=2,
                         max_age=4, gate_per_m=0.1),
        barrier=dict(metric='dist_3d', gate=2.0, matcher='hungarian', min_hits=2, max_age=4,
                     gate_per_m=0.1)),
    merge=dict(dist_m=1.0, sigma_k=2.0, max_m=3.0),
)
