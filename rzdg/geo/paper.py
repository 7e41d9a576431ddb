"""The paper's local-to-global transform, equations (1)-(7), exactly as printed.

Camera coordinates: ``x`` right, ``z`` forward (metres); the ego position ``lat1``, ``lon1`` and
heading ``beta`` (compass degrees: 0 = North, clockwise) come from the GNSS/INS; the Earth is a
sphere of radius R = 6,372,800 m (destination point along a great circle, Heidenreich 1976)::

    d = sqrt(z^2 + x^2)                                                    (1)
    theta = arctan(|x| / |z|)                                              (2)
    alpha = beta - theta                                                   (3)
    lat2 = asin(sin lat1 cos(d/R) + cos lat1 sin(d/R) cos alpha)           (4)
    U = sin alpha sin(d/R) cos lat1                                        (5)
    V = cos(d/R) - sin lat1 sin lat2                                       (6)
    lon2 = lon1 + atan2(U, V)                                              (7)

Faithful means faithful to its flaws: equation (2) takes ``|x|`` (and ``|z|``), so every object
is put on the *left* of the heading (alpha = beta - theta turns counter-clockwise) and in front:
an object on the right (x > 0) is mirrored across the driving direction.  It also ignores the
camera-to-GNSS lever arm, roll and pitch, and the ellipsoid.  :func:`paper_cam_to_latlon` with
``signed=True`` keeps the side (theta = atan2(x, z), alpha = beta + theta) and is otherwise the
same; :mod:`rzdg.geo.exact` is the exact transform.
"""
from __future__ import annotations

import numpy as np

EARTH_RADIUS_M = 6_372_800.0


def paper_cam_to_latlon(x_m, z_m, lat1_deg, lon1_deg, heading_deg, signed: bool = False,
                        radius_m: float = EARTH_RADIUS_M):
    """Camera (x right, z forward) positions + ego pose -> (lat2_deg, lon2_deg), eqs. (1)-(7).

    All arguments broadcast.  ``signed=False`` is the paper as printed (side lost, see the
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
