"""Map of predictions vs ground truth (matplotlib, Agg): one panel per scene in local metres."""
from __future__ import annotations

import numpy as np

from rzdg.structures.frames import ENUFrame
from rzdg.utils.io import save_figure

_COLORS = {'road_beacon': 'tab:orange', 'barrier': 'tab:red'}


def plot_map(path, predictions, ground_truth: dict, zones=None, trajectories=None,
             threshold_m: float = 1.0, title: str | None = None, max_panels: int = 12):
    """Write a PNG: ground truth (circles of the TP radius), predictions (crosses; TP lines),
    zone polygons and the ego trajectory, per scene (the first ``max_panels`` scenes)."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    scenes = sorted({p.scene for p in predictions} |
                    {s for s, g in ground_truth.items() if g})[:max_panels]
    cols = min(3, max(1, len(scenes)))
    rows = max(1, -(-len(scenes) // cols))
    fig, axes = plt.subplots(rows, cols, figsize=(6 * cols, 5 * rows), squeeze=False)
    for ax in axes.ravel()[len(scenes):]:
        ax.axis('off')
    for ax, scene in zip(axes.ravel(), scenes):
        _scene_panel(ax, scene, predictions, ground_truth, zones, trajectories, threshold_m)
    if title:
        fig.suptitle(title)
    save_figure(fig, path, dpi=110)


def _scene_panel(ax, scene, predictions, ground_truth, zones, trajectories, threshold_m):
    """One scene's panel of :func:`plot_map`, in metres east / north of its first object."""
    from matplotlib.patches import Circle
    preds = [p for p in predictions if p.scene == scene]
    gts = ground_truth.get(scene) or []
    ref = (gts[0].lat_deg, gts[0].lon_deg) if gts else (preds[0].lat_deg, preds[0].lon_deg)
    local = ENUFrame(ref[0], ref[1], 0.0)

    def xy(lat, lon):
        return local.from_wgs84(np.atleast_1d(lat), np.atleast_1d(lon))[:, :2]

    traj = (trajectories or {}).get(scene)
    if traj is not None and len(traj):
        t = xy(traj[:, 0], traj[:, 1])
        ax.plot(t[:, 0], t[:, 1], '-', color='0.6', lw=1, label='ego')
    for z in zones or []:
        if z['scene'] == scene:
            ring = xy(z['polygon_lonlat'][:, 1], z['polygon_lonlat'][:, 0])
            ax.fill(ring[:, 0], ring[:, 1], color='tab:blue', alpha=0.15, lw=0)
    gt_xy = {}
    for g in gts:
        p = xy(g.lat_deg, g.lon_deg)[0]
        gt_xy[g.object_id] = p
        ax.add_patch(Circle(p, threshold_m, fill=False, color='tab:green', lw=0.8))
    if gts:
        g_arr = np.array(list(gt_xy.values()))
        ax.plot(g_arr[:, 0], g_arr[:, 1], '.', color='tab:green', ms=3, label='ground truth')
    for cls, color in _COLORS.items():
        sel = [p for p in preds if p.cls == cls]
        if sel:
            p_xy = xy([p.lat_deg for p in sel], [p.lon_deg for p in sel])
            ax.plot(p_xy[:, 0], p_xy[:, 1], 'x', color=color, ms=5, label=cls)
            for p, q in zip(sel, p_xy):
                if p.matched_gt_id is not None and p.matched_gt_id in gt_xy:
                    g = gt_xy[p.matched_gt_id]
                    ax.plot([q[0], g[0]], [q[1], g[1]], '-', color='k', lw=0.6)
    tp = sum(p.matched_gt_id is not None for p in preds)
    ax.set_title(f'{scene}: {tp} TP / {len(preds)} pred / {len(gts)} GT', fontsize=9)
    ax.set_xlabel('east (m)')
    ax.set_ylabel('north (m)')
    ax.set_aspect('equal', adjustable='datalim')
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc='best')
