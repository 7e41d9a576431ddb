"""The paper's Tables II-IV (RZDG-Sim rows, paper.md) next to the learning benchmark's."""
from __future__ import annotations

from rzdg.benchmark.learning import LEVELS
from rzdg.format import CLASSES

# paper, sim: moderate AP3D / APBEV at IoU 0.5 per class (Table II)
PAPER_DET = {
    'smoke': {'AP3D': (0.46, 0.53), 'APBEV': (0.67, 1.55)},
    'pointpillars': {'AP3D': (95.29, 74.35), 'APBEV': (95.35, 74.20)},
    'mvxnet': {'AP3D': (97.30, 74.46), 'APBEV': (97.30, 74.46)},
}
# paper, sim: IoU / Acc per class and mIoU / mAcc (Table III)
PAPER_SEG = {
    'deeplabv3plus': {'barrier': (89.38, 94.29), 'road_beacon': (91.63, 96.06),
                      'mIoU': 83.52, 'mAcc': 89.21},
    'swin': {'barrier': (89.84, 94.76), 'road_beacon': (91.85, 96.35),
             'mIoU': 83.98, 'mAcc': 88.54},
    'segformer': {'barrier': (77.68, 85.57), 'road_beacon': (85.35, 92.54),
                  'mIoU': 71.87, 'mAcc': 77.56},
}
# paper, sim: geo-localization P / R / F1 at 1 m (Table IV)
PAPER_GEO = {
    'gt_boxes': {'wa': (.769, .769, .769), 'lf': (.173, .173, .173)},
    'smoke': {'wa': (.218, .521, .304), 'lf': (.125, .303, .175)},
    'pointpillars': {'wa': (.515, .809, .626), 'lf': (.133, .205, .160)},
    'mvxnet': {'wa': (.615, .745, .665), 'lf': (.162, .211, .180)},
}
# the paper's datasets (paper.md / the issue tracker): objects and mask pixels per frame
PAPER_DATA = {
    'real': {'road_beacon': {'objects_per_frame': 2.68, 'mask_px_per_frame': 11600},
             'barrier': {'objects_per_frame': 6.51, 'mask_px_per_frame': 81000}},
    'sim (CARLA)': {'road_beacon': {'objects_per_frame': 4.57},
                    'barrier': {'objects_per_frame': 3.28}},
}


def mask_px_per_object(row: dict):
    """Mask pixels per object of a class's figures: measured, or per frame over objects per
    frame (the paper's figures); None without masks."""
    value = row.get('mask_px_per_object')
    if value is None and row.get('mask_px_per_frame') and row.get('objects_per_frame'):
        value = row['mask_px_per_frame'] / row['objects_per_frame']
    return value
DETECTORS = ('smoke', 'pointpillars', 'mvxnet')
GEO_FUSIONS = ('default', 'lf', 'wa')   # the default pipeline, the paper's LF and WA


def _f(value, digits=2):
    return '   -  ' if value is None else f'{value:6.{digits}f}'


def detection_rows(summary: dict):
    """Table II's rows, shared by the text and the README tables: (model, class, metric,
    (easy, moderate, hard), the paper's moderate value) for each detector in ``summary``."""
    for model in DETECTORS:
        if model not in summary:
            continue
        for ci, cls in enumerate(CLASSES):
            for metric in ('AP3D', 'APBEV'):
                values = tuple(summary[model].get(f'{metric}_{lv}', {}).get(cls)
                               for lv in LEVELS)
                yield model, cls, metric, values, PAPER_DET[model][metric][ci]


def geo_models(summary: dict) -> list:
    """Table IV's boxes (GT boxes first, then the detectors) that have ``geo`` rows."""
    return [m for m in ('gt_boxes',) + DETECTORS if summary.get(m, {}).get('geo')]


def table_detection(summary: dict) -> str:
    lines = ['Table II (RZDG-Sim val): AP@0.5 (AP40) easy / moderate / hard; paper: moderate',
             f'{"model":13s}{"class":12s}{"metric":7s}{"easy":>7s}{"mod":>7s}{"hard":>7s}'
             f'{"paper":>8s}']
    for model, cls, metric, values, paper in detection_rows(summary):
        lines.append(f'{model:13s}{cls:12s}{metric:7s}'
                     + ''.join(f'{_f(v, 1):>7s}' for v in values) + f'{paper:8.2f}')
    return '\n'.join(lines)


def table_segmentation(summary: dict) -> str:
    lines = ['Table III (RZDG-Sim val): IoU / Acc (%); paper in brackets']
    for model in ('deeplabv3plus', 'swin', 'segformer'):
        if model not in summary:
            continue
        ours, paper = summary[model], PAPER_SEG[model]
        cells = [f'{c} {_f(ours["per_class"][c]["IoU"], 1)} / {_f(ours["per_class"][c]["Acc"], 1)}'
                 f' ({paper[c][0]:.1f} / {paper[c][1]:.1f})' for c in CLASSES]
        cells.append(f'mIoU / mAcc {_f(ours.get("mIoU"), 1)} / {_f(ours.get("mAcc"), 1)} '
                     f'({paper["mIoU"]:.1f} / {paper["mAcc"]:.1f})')
        lines.append(f'{model:14s}' + '   '.join(cells))
    return '\n'.join(lines)


def prf_slashes(row: dict) -> str:
    """``P / R / F1`` at 3 decimals, the summaries' and README's geo cell."""
    return f'{row["precision"]:.3f} / {row["recall"]:.3f} / {row["f1"]:.3f}'


def table_geo(summary: dict) -> str:
    lines = ['Table IV (RZDG-Sim val): geo-localization P / R / F1 at 1 m; paper in brackets',
             f'{"boxes":14s}{"fusion":9s}{"ours":>20s}   {"paper":>18s}']
    for model in geo_models(summary):
        for fusion in GEO_FUSIONS:
            row = summary[model]['geo'][fusion]
            ours = prf_slashes(row)
            paper = PAPER_GEO[model].get(fusion)
            paper = ' / '.join(f'{v:.3f}' for v in paper) if paper else '-'
            lines.append(f'{model:14s}{fusion:9s}{ours:>20s}   {paper:>18s}')
    return '\n'.join(lines)


def format_tables(summary: dict) -> str:
    tables = ((table_detection(summary), 2), (table_segmentation(summary), 1),
              (table_geo(summary), 2))
    parts = [t for t, header in tables if t.count('\n') >= header]   # skip tables without rows
    timing = [f'{m}: {e["iterations"]} iterations in {e["train_minutes"]:.1f} min, '
              f'{_f(e.get("ms_per_frame"), 1).strip()} ms per frame'
              for m, e in summary.items() if 'train_minutes' in e]
    return '\n\n'.join(p for p in parts + ['\n'.join(timing)] if p.strip())
