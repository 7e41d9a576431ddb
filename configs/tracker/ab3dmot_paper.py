# The paper's tracker: the authors' AB3DMOT settings (their public patch), in the sensor frame.
# Per class: Hungarian matching on the 3D centre distance with a 2 m gate; road beacons need
# 3 hits and survive 2 missed frames, barriers 1 hit / 1 frame; detections below 0.2 dropped.
# Equal to rzdg.tracking.config.PAPER_TRACKER (tests/test_tracking.py checks it).
tracker = dict(
    type='RZDGTracker',
    frame='sensor',
    score_thr=0.2,
    use_timestamps=False,
    early_output=True,
    kf=dict(init_std=10 ** 0.5, init_vel_std=100.0, process_std=1.0, process_vel_std=0.1,
            meas_std=1.0, meas_std_per_m=0.0, meas_yaw_std_rad=1.0),
    classes=dict(
        road_beacon=dict(metric='dist_3d', gate=2.0, matcher='hungarian', min_hits=3,
                         max_age=2),
        barrier=dict(metric='dist_3d', gate=2.0, matcher='hungarian', min_hits=1, max_age=1)),
    merge=None,
)
