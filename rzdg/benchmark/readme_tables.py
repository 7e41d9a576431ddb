"""The README's result tables as markdown, from the committed artefacts in benchmarks/results/
(tools/render_readme.py writes them between the README's markers). Pure functions, no I/O."""
from __future__ import annotations

from rzdg.benchmark import report

NAMES = {'gt_boxes': 'GT boxes', 'smoke': 'SMOKE', 'pointpillars': 'PointPillars',
         'mvxnet': 'MVXNet'}
TABLE_II_HEADER = ('Table II, RZDG-Sim val, AP@0.5 (AP40)', 'easy', 'moderate', 'hard',
                   'paper (sim, moderate)')
TABLE_IV_HEADER = ('Table IV, RZDG-Sim val, geo P / R / F1 @ 1 m',
                   'default (world, robust, exact, confidence)', 'LF (exact)', 'WA (exact)',
                   'paper LF / WA (F1)')


def markdown_table(header, rows) -> str:
    """A GitHub table: one line for the header, the separator, one line per row of cells."""
    def line(cells):
        return '|' + '|'.join(f' {c} ' if c else ' ' for c in cells) + '|'
    return '\n'.join([line(header), '|' + '---|' * len(header)] + [line(r) for r in rows])


def fenced(text: str) -> str:
    """``text`` as a fenced code block, as a console table is shown in the README."""
    return f'```\n{text}\n```'


def _ap(value) -> str:
    return '-' if value is None else f'{value:.1f}'


def _prf(row: dict, bold_f1: bool = False) -> str:
    f1 = f'{row["f1"]:.3f}'
    return f'{row["precision"]:.3f} / {row["recall"]:.3f} / ' + (f'**{f1}**' if bold_f1 else f1)


def _paper_f1(value: float) -> str:
    return f'{value:.3f}'.lstrip('0')      # the paper prints .626


def _label(model: str, text: str, several: bool) -> str:
    """A row label, prefixed by the model's name when the table holds more than one."""
    return f'{NAMES[model]} {text}' if several else text


def table_ii(models: dict) -> str:
    """Table II: AP3D / APBEV easy / moderate / hard per class (moderate AP3D in bold) and the
    paper's moderate value, for each detector of learning.json's ``models``."""
    rows = list(report.detection_rows(models))
    if not rows:
        raise ValueError('no detector with AP entries (AP3D_moderate, ...) in the results')
    several = len({r[0] for r in rows}) > 1
    out = []
    for model, cls, metric, values, paper in rows:
        cells = [_ap(v) for v in values]
        if metric == 'AP3D' and values[1] is not None:
            cells[1] = f'**{cells[1]}**'
        out.append([_label(model, f'{cls} {metric}', several), *cells, f'{paper:.2f}'])
    return markdown_table(TABLE_II_HEADER, out)


def table_iv(models: dict) -> str:
    """Table IV: geo P / R / F1 at 1 m of the default pipeline, LF and WA for the GT boxes and
    each detector (its default F1 in bold), the paper's LF / WA F1, then per class rows."""
    boxes = report.geo_models(models)
    detectors = [m for m in boxes if m != 'gt_boxes']
    if not boxes:
        raise ValueError('no entry with geo rows in the results')
    out = []
    for model in boxes:
        geo, paper = models[model]['geo'], report.PAPER_GEO[model]
        label = NAMES[model] if model == 'gt_boxes' else \
            f'{NAMES[model]} (CPU, {models[model]["iterations"]:,} iterations)'
        cells = [_prf(geo[f], bold_f1=f == 'default' and model != 'gt_boxes')
                 for f in report.GEO_FUSIONS]
        out.append([label, *cells, f'{_paper_f1(paper["lf"][2])} / {_paper_f1(paper["wa"][2])}'])
    for model in detectors:
        per_class = models[model]['geo']['default']['per_class']
        label = _label(model, 'per class, default: ' + ' / '.join(report.CLASSES),
                       len(detectors) > 1)
        out.append([label, ' · '.join(_prf(per_class[c]) for c in report.CLASSES), '', '', ''])
    return markdown_table(TABLE_IV_HEADER, out)


GEO_SUITE_HEADER = ('condition (GT boxes, F1 @ 1 m: mean over seeds (min))', 'ours (default)',
                    'ours, heading bias kept', 'paper pipeline LF', 'paper pipeline WA',
                    'paper LF, headings smoothed', 'paper LF / WA, no ego-motion comp.',
                    'paper (Table V) LF / WA')
GEO_SUITE_PIPELINES = ('default', 'default_no_bias_removal', 'paper_lf', 'paper_wa',
                       'paper_lf_smoothed', ('paper_lf_no_ego', 'paper_wa_no_ego'))


def geo_suite_table(suite: dict) -> str:
    """geo.json's conditions: per pipeline the mean F1 over the seeds (its minimum), the bar
    pipeline's cell in bold when it meets the bar on every seed, and the paper's GT-box F1."""
    out = []
    for name, cond in suite['conditions'].items():
        bar = cond.get('bar') or {}
        cells = []
        for column in GEO_SUITE_PIPELINES:
            texts = []
            for pipeline in (column if isinstance(column, tuple) else (column,)):
                row = cond['summary'].get(pipeline)
                if row is None:
                    texts.append('-')
                    continue
                text = f"{row['f1_mean']:.3f} ({row['f1_min']:.3f})"
                if bar.get('pipeline') == pipeline:
                    text = f'**{text}**' if bar['met'] else f'{text}, below {bar["f1"]}'
                texts.append(text)
            cells.append(' / '.join(texts))
        paper = cond.get('paper_f1')
        out.append([f'`{name}`', *cells, '-' if not paper else
                    f"{_paper_f1(paper['lf'])} / {_paper_f1(paper['wa'])}"])
    return markdown_table(GEO_SUITE_HEADER, out)
