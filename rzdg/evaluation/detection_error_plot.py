"""Figure of a detection-error report (matplotlib, Agg): recall against range per class and
barrier kind, and TP / FP score histograms per class."""
from __future__ import annotations

import numpy as np

from rzdg.format import CLASSES
from rzdg.utils.io import save_figure


def plot_detection_errors(path, matching: dict, thresholds, title: str = '') -> None:
    """Write a PNG of one matching's report (``report['matchings'][name]``): recall vs range at
    the lowest (solid) and highest (dashed) score threshold, and the score histograms."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    low, high = f'{min(thresholds):g}', f'{max(thresholds):g}'
    fig, axes = plt.subplots(1, 1 + len(CLASSES), figsize=(5 * (1 + len(CLASSES)), 4))
    ax = axes[0]
    bins = list(next(iter(matching['recall'].values()))['by_range_m'])
    centres = np.arange(len(bins))
    for k, (group, table) in enumerate(matching['recall'].items()):
        if not table['all']['n']:
            continue
        for key, style in ((low, '-'), (high, '--')):
            recall = [np.nan if table['by_range_m'][b]['recall'][key] is None
                      else table['by_range_m'][b]['recall'][key] for b in bins]
            ax.plot(centres, recall, style, color=f'C{k}', marker='o', ms=3,
                    label=f'{group} (score >= {key})')
    ax.set_xticks(centres, bins, rotation=45)
    ax.set(xlabel='range (m, BEV from the LiDAR)', ylabel='recall', ylim=(0, 1.05))
    ax.legend(fontsize=6)
    edges = np.asarray(matching['score_histograms']['edges'])
    for ax, cls in zip(axes[1:], CLASSES):
        hist = matching['score_histograms'][cls]
        for kind, color in (('tp', 'tab:green'), ('fp', 'tab:red')):
            ax.stairs(hist[kind], edges, color=color, label=f'{kind.upper()} ({sum(hist[kind])})')
        ax.set(title=cls, xlabel='score', ylabel='detections')
        ax.legend(fontsize=7)
    if title:
        fig.suptitle(title, fontsize=9)
    save_figure(fig, path, dpi=90)
