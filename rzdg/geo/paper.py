"""The paper's local-to-global transform, equations (1)-(7), from the camera's position.

Camera coordinates: ``x`` right, ``z`` forward (metres); ``lat1``, ``lon1`` are the camera's
position and ``beta`` the ego heading (compass degrees: 0 = North, clockwise) from the
GNSS/INS; the Earth is a sphere of radius R = 6,372,800 m (destination point along a great
circle, Heidenreich 1976)::

    d = sqrt(z^2 + x^2)                                                    (1)
    theta = arctan(|x| / |z|)                                              (2)
    alpha = beta - theta                                                   (3)
    lat2 = asin(sin lat1 cos(d/R) + cos lat1 sin(d/R) cos alpha)           (4)
    U = sin alpha sin(d/R) cos lat1                                        (5)
    V = cos(d/R) - sin lat1 sin lat2                                       (6)
    lon2 = lon1 + atan2(U, V)                                              (7)

Two readings of (2)-(3), the transform names of the geo config (``PAPER_TRANSFORMS``):

- ``paper``: the side of the lateral offset kept, theta = atan2(x, z), alpha = beta + theta
  (the method as it must work: the paper's own sim and real results need it);
- ``paper_printed``: ``|x|`` (and ``|z|``) as printed, which puts every object on the *left*
  of the heading (alpha = beta - theta turns counter-clockwise): an object right of the camera
  is mirrored across the driving direction.

The poses locate the GNSS/INS reference, not the camera: :func:`camera_latlon` moves them by
the calibration's lever arm (the camera in the IMU frame, x forward, y left), rotated by the
heading alone, with the same equations.  Roll, pitch, the camera's mounting yaw and the
ellipsoid stay ignored, as in the paper; :mod:`rzdg.geo.exact` is the exact transform.
"""
from __future__ import annotations

import numpy as np

EARTH_RADIUS_M = 6_372_800.0
# transform name -> whether eq. (2) keeps the side of x (see the module doc)
PAPER_TRANSFORMS = {'paper': True, 'paper_printed': False}


def paper_cam_to_latlon(x_m, z_m, lat1_deg, lon1_deg, heading_deg, signed: bool = False,
                        radius_m: float = EARTH_RADIUS_M):
    """Camera (x right, z forward) positions + the camera's lat/lon and heading ->
    (lat2_deg, lon2_deg), eqs. (1)-(7).

    All arguments broadcast.  ``signed=False`` is eq. (2) as printed (side lost, see the
    module doc); longitudes are wrapped to [-180, 180).
    """
    x = np.asarray(x_m, dtype=np.float64)
    z = np.asarray(z_m, dtype=np.float64)
    lat1 = np.radians(lat1_deg)
    beta = np.radians(heading_deg)
    d = np.sqrt(z ** 2 + x ** 2)                                         # (1)
    if signed:
        theta = np.arctan2(x, z)
        alpha = beta + theta
    else:
        # (2) as printed; arctan2 of the absolute values equals arctan(|x|/|z|) and is
        # defined at z = 0
        theta = np.arctan2(np.abs(x), np.abs(z))
        alpha = beta - theta                                             # (3)
    delta = d / radius_m
    lat2 = np.arcsin(np.sin(lat1) * np.cos(delta)
                     + np.cos(lat1) * np.sin(delta) * np.cos(alpha))     # (4)
    u = np.sin(alpha) * np.sin(delta) * np.cos(lat1)                     # (5)
    v = np.cos(delta) - np.sin(lat1) * np.sin(lat2)                      # (6)
    lon2 = np.radians(lon1_deg) + np.arctan2(u, v)                       # (7)
    lon2_deg = (np.degrees(lon2) + 180.0) % 360.0 - 180.0
    return np.degrees(lat2), lon2_deg


def camera_latlon(lat_deg, lon_deg, heading_deg, lever_arm_m):
    """The camera's (lat_deg, lon_deg): the GNSS/INS position moved by the lever arm ``(..., 3)``
    (camera in the IMU frame: x forward, y left; z, the height, is not used), rotated by the
    heading, through eqs. (1)-(7) with the side kept."""
    lever = np.asarray(lever_arm_m, dtype=np.float64)
    return paper_cam_to_latlon(-lever[..., 1], lever[..., 0], lat_deg, lon_deg, heading_deg,
                               signed=True)


def paper_rect_to_latlon(rect_m, lat_deg, lon_deg, heading_deg, lever_arm_m,
                         transform: str = 'paper'):
    """Camera-rect points ``(N, 3)`` seen from GNSS/INS poses (lat, lon, heading: (N,) or
    scalars) with the camera at ``lever_arm_m`` ((N, 3) or (3,)) -> (lat_deg, lon_deg) by one
    of ``PAPER_TRANSFORMS``."""
    if transform not in PAPER_TRANSFORMS:
        raise ValueError(f'unknown paper transform {transform!r}; expected one of '
                         f'{tuple(PAPER_TRANSFORMS)}')
    rect = np.asarray(rect_m, dtype=np.float64).reshape(-1, 3)
    lat1, lon1 = camera_latlon(lat_deg, lon_deg, heading_deg, lever_arm_m)
    return paper_cam_to_latlon(rect[:, 0], rect[:, 2], lat1, lon1, heading_deg,
                               signed=PAPER_TRANSFORMS[transform])
