# The paper's geo-localization: the authors' AB3DMOT settings (their public patch) in the sensor
# frame with AB3DMOT's ego-motion compensation from the poses, last-frame fusion, the paper's
# local->global transform (eqs. (1)-(7) from the camera, side kept), raw GNSS/INS headings; what
# it does not name (the fusions' noise model) is default.py's.
# `tools/geoloc.py --config configs/geoloc/paper.py --fusion wa` gives its other fusion,
# `--transform paper_printed` the |x| of eq. (2) as printed (objects right of the car mirrored).
_base_ = ['./default.py']

# Per class: Hungarian matching on the 3D centre distance with a 2 m gate; road beacons need
# 3 hits and survive 2 missed frames, barriers 1 hit / 1 frame; detections below 0.2 dropped.
# ego_motion_compensation: AB3DMOT's KITTI setting `ego_com: true` (the authors' tracker reads the
# pose file): tracks predicted in the previous LiDAR frame are moved into the current one by the
# ego motion between the two poses before association (rzdg/tracking/tracker.py); without it,
# static objects jump several metres between 2-2.5 Hz key frames, past the 2 m gate.
tracker = dict(
    _delete_=True,
    type='RZDGTracker',
    score_thr=0.2,
    use_timestamps=False,
    early_output=True,
    ego_motion_compensation=True,
    kf=dict(init_std=10 ** 0.5, init_vel_std=100.0, process_std=1.0, process_vel_std=0.1,
            meas_std=1.0, meas_std_per_m=0.0, meas_yaw_std_rad=1.0),
    classes=dict(
        road_beacon=dict(metric='dist_3d', gate=2.0, matcher='hungarian', min_hits=3,
                         max_age=2),
        barrier=dict(metric='dist_3d', gate=2.0, matcher='hungarian', min_hits=1, max_age=1)))
merge = None
fusion = dict(method='lf')
# lat1/lon1 at the camera: the pose plus the calibration's lever arm rotated by the heading
transform = dict(method='paper', tracking_frame='sensor')
headings = dict(smooth_q=0.0, course_bias=False)
# the paper publishes every confirmed track: confidences are reported, nothing is dropped
confidence = dict(min_confidence=None)
