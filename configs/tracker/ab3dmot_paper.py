# The paper's tracker: the authors' AB3DMOT settings (their public patch), in the sensor frame.
# Per class: Hungarian matching on the 3D centre distance with a 2 m gate; road beacons need
# 3 hits and survive 2 missed frames, barriers 1 hit / 1 frame; detections below 0.2 dropped.
# The values live in rzdg.tracking.config.PAPER_TRACKER; to change one, copy this file and
# override it, e.g. tracker = dict(PAPER_TRACKER, score_thr=0.3).
from rzdg.tracking.config import PAPER_TRACKER

tracker = dict(PAPER_TRACKER)
