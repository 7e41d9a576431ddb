"""Sweep of the confidence threshold: geo P / R / F1 @ 1 m per class against the minimum
confidence an object needs to be published, from one localization of every object.

Matching is per class, so a class's F1 depends on its own threshold only: one sweep with the
same threshold for every class gives each class's curve, and the best threshold per class
(the lowest one of the highest F1, which keeps the most recall).  :func:`sweep_weights` does it
for each combination of the confidence terms' weights, recombining every candidate's confidence
from its stored terms.  Choose thresholds and weights on a tuning seed's data
(:data:`rzdg.geo.config.GEO_TUNING_SEED`), never on evaluation data.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from rzdg.geo.confidence import combine
from rzdg.geo.metrics import evaluate

METRIC_KEYS = ('precision', 'recall', 'f1', 'tp', 'fp', 'fn')


def _counts(result: dict) -> dict:
    return {k: result[k] for k in METRIC_KEYS}


def sweep_min_confidence(candidates: dict, ground_truth: dict, thresholds,
                         threshold_m: float = 1.0) -> dict:
    """``candidates`` ``{scene: [GeoPrediction]}`` (unfiltered, with confidences), ground
    truth ``{scene: [GeoObject]}`` -> ``rows`` (per threshold: overall and per-class metrics)
    and ``best`` (per class: the threshold of its highest F1 and its metrics)."""
    rows = []
    for thr in np.asarray(thresholds, dtype=np.float64).tolist():
        kept = {s: [replace(p, matched_gt_id=None, error_m=None) for p in preds
                    if p.confidence >= thr] for s, preds in candidates.items()}
        res = evaluate(kept, ground_truth, threshold_m)
        rows.append(dict(min_confidence=round(thr, 6), all=_counts(res),
                         per_class={c: _counts(r) for c, r in res['per_class'].items()}))
    best = {}
    for cls in (rows[0]['per_class'] if rows else {}):
        f1 = np.array([r['per_class'][cls]['f1'] for r in rows])
        k = int(np.flatnonzero(f1 == f1.max())[0])
        best[cls] = dict(min_confidence=rows[k]['min_confidence'], **rows[k]['per_class'][cls])
    return dict(threshold_m=float(threshold_m), rows=rows, best=best)


def reweighted(candidates: dict, weights: dict) -> dict:
    """The candidates with their confidence recombined from their terms under ``weights``."""
    return {s: [replace(p, confidence=combine(dict(score=p.score, visibility=p.visibility,
                                                   consistency=p.consistency), weights))
                for p in preds] for s, preds in candidates.items()}


def sweep_weights(candidates: dict, ground_truth: dict, weight_grid, thresholds,
                  threshold_m: float = 1.0) -> dict:
    """The threshold sweep for each weights dict of ``weight_grid`` -> ``grid`` (per
    combination: its weights, each class's best threshold and metrics, ``mean_best_f1`` over the
    classes with objects or candidates), ``best_weights`` (the highest mean, the first in the grid on ties) and the full
    sweep of that combination (``rows``, ``best``). One threshold per class is chosen after the
    weights, so the combination is scored by its classes' best F1s."""
    grid, sweeps = [], []
    for weights in weight_grid:
        sweep = sweep_min_confidence(reweighted(candidates, weights), ground_truth, thresholds,
                                     threshold_m)
        # classes with neither objects nor candidates have nothing to weigh
        f1s = [b['f1'] for b in sweep['best'].values() if b['tp'] + b['fp'] + b['fn']]
        grid.append(dict(weights=dict(weights), best=sweep['best'],
                         mean_best_f1=float(np.mean(f1s)) if f1s else 0.0))
        sweeps.append(sweep)
    if not grid:
        raise ValueError('weight_grid is empty')
    k = int(np.argmax([g['mean_best_f1'] for g in grid]))
    return dict(grid=grid, best_weights=grid[k]['weights'], **sweeps[k])


def plot_sweep(path, sweep: dict, title: str | None = None):
    """PNG (matplotlib Agg): F1 (solid), precision and recall (thin) against the minimum
    confidence, one colour per class, the best threshold of each class marked."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    from rzdg.utils.io import save_figure
    thr = [r['min_confidence'] for r in sweep['rows']]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for k, (cls, best) in enumerate(sweep['best'].items()):
        color = f'C{k}'
        per = [r['per_class'][cls] for r in sweep['rows']]
        ax.plot(thr, [p['f1'] for p in per], color=color, lw=2, label=f'{cls} F1')
        ax.plot(thr, [p['precision'] for p in per], color=color, lw=0.8, ls='--',
                label=f'{cls} precision')
        ax.plot(thr, [p['recall'] for p in per], color=color, lw=0.8, ls=':',
                label=f'{cls} recall')
        ax.plot([best['min_confidence']], [best['f1']], 'o', color=color)
        ax.annotate(f"{best['f1']:.3f} @ {best['min_confidence']:.2f}",
                    (best['min_confidence'], best['f1']), textcoords='offset points',
                    xytext=(5, 5), color=color)
    ax.set(xlabel='minimum confidence', ylabel=f"at {sweep['threshold_m']:g} m",
           ylim=(0, 1.02), xlim=(min(thr, default=0), max(thr, default=1)))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    if title:
        ax.set_title(title, fontsize=9)
    save_figure(fig, path, dpi=110)
