# The default tracker of tools/geoloc.py (best measured by tools/benchmark_geo.py): tracking in
# the scene's ENU frame, where static objects stay put; a 2 m gate widened by 0.1 m per metre
# of range (GNSS/INS heading noise moves far detections most); measurement noise growing with
# range; 2 hits to confirm, 4 missed key frames to die; split tracklets of one object merged.
# The values live in rzdg.tracking.config.DEFAULT_TRACKER; to change one, copy this file and
# override it, e.g. tracker = dict(DEFAULT_TRACKER, score_thr=0.3).
from rzdg.tracking.config import DEFAULT_TRACKER

tracker = dict(DEFAULT_TRACKER)
