"""KITTI AP (2D, BEV, 3D, AOS; 11 and 40 recall points) on the CPU, for any class table.

mmdet3d's ``kitti_eval`` hard-codes KITTI's classes and overlaps and computes rotated IoU with
numba.cuda. Here mmdet3d's own evaluation functions (``eval_class``, ``do_eval``,
``calculate_iou_partly``, ``_prepare_data`` and the numba CPU kernels they call:
``compute_statistics_jit``, ``fused_compute_statistics``, ``get_thresholds``,
``d3_box_overlap_kernel``) run unchanged, re-bound to a namespace in which three globals are
replaced: ``clean_data`` (class table and difficulty criteria of a :class:`KittiProtocol`),
``bev_box_overlap`` and ``d3_box_overlap`` (CPU IoU of :mod:`rzdg.evaluation.rotated_iou`), and
``gc`` (its explicit full collection is skipped).
mmdet3d's module itself is not modified.
"""
from __future__ import annotations

import re
import types
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np

from rzdg.evaluation.rotated_iou import bev_overlap_cpu, box3d_overlap_cpu

DIFFICULTIES = ('easy', 'moderate', 'hard')
EVAL_TYPES = ('bbox', 'bev', '3d', 'aos')
DONT_CARE = 'DontCare'


def class_key(name) -> str:
    """Name used to compare classes: 'Road beacon', 'road_beacon', 'ROAD-BEACON' are one class."""
    return re.sub(r'[\s_\-]+', '', str(name)).lower()


@dataclass(frozen=True)
class EvalClassSpec:
    """One evaluated class.

    ``min_overlaps``: one ``(bbox, bev, 3d)`` IoU threshold triple per overlap setting.
    ``neighbours``: GT classes that are neither missed nor matched for this class (KITTI: a Car
    detector is not penalised on Vans).
    """

    name: str
    min_overlaps: tuple[tuple[float, float, float], ...]
    neighbours: tuple[str, ...] = ()


@dataclass(frozen=True)
class KittiProtocol:
    """Class table, IoU thresholds and difficulty criteria of a KITTI-style evaluation.

    ``overlap_names`` name the overlap settings in the result keys ('' adds no suffix).
    ``min_height_px`` / ``max_occlusion`` / ``max_truncation``: per difficulty (easy, moderate,
    hard) the KITTI criteria on the GT 2D box height, occlusion level and truncation.
    """

    name: str
    classes: tuple[EvalClassSpec, ...]
    overlap_names: tuple[str, ...]
    mean_name: str = 'Overall'
    min_height_px: tuple[float, float, float] = (40, 25, 25)
    max_occlusion: tuple[int, int, int] = (0, 1, 2)
    max_truncation: tuple[float, float, float] = (0.15, 0.30, 0.50)

    def __post_init__(self):
        for spec in self.classes:
            if len(spec.min_overlaps) != len(self.overlap_names) or any(
                    len(triple) != 3 for triple in spec.min_overlaps):
                raise ValueError(f'{self.name}: class {spec.name!r} needs one (bbox, bev, 3d) '
                                 f'overlap triple per setting {self.overlap_names}')
        keys = [class_key(spec.name) for spec in self.classes]
        if len(set(keys)) != len(keys):
            raise ValueError(f'{self.name}: duplicate class names {keys}')

    @property
    def class_names(self) -> tuple[str, ...]:
        return tuple(spec.name for spec in self.classes)

    def class_index(self, name_or_index) -> int:
        """Index in :attr:`classes` of a class given by (any spelling of) its name or index."""
        if isinstance(name_or_index, (int, np.integer)):
            if not 0 <= name_or_index < len(self.classes):
                raise ValueError(f'{self.name}: class index {name_or_index} out of range')
            return int(name_or_index)
        key = class_key(name_or_index)
        for idx, spec in enumerate(self.classes):
            if class_key(spec.name) == key:
                return idx
        raise ValueError(f'{self.name} evaluation has no class {name_or_index!r}; '
                         f'it knows {self.class_names}')

    def min_overlap_array(self, class_indices) -> np.ndarray:
        """[num_overlap_settings, 3 (bbox, bev, 3d), num_classes], as mmdet3d's do_eval wants."""
        table = np.array([self.classes[idx].min_overlaps for idx in class_indices],
                         dtype=np.float64)   # [class, setting, metric]
        return np.ascontiguousarray(table.transpose(1, 2, 0))

    def with_min_overlap(self, iou: float) -> 'KittiProtocol':
        """Same protocol with a single overlap setting: ``iou`` for 2D, BEV and 3D."""
        if not 0.0 < iou < 1.0:
            raise ValueError(f'min overlap must be in (0, 1), got {iou}')
        classes = tuple(replace(spec, min_overlaps=((iou, iou, iou),)) for spec in self.classes)
        return replace(self, classes=classes, overlap_names=('',))


def _kitti_class(name, strict, loose, neighbours=()):
    return EvalClassSpec(name, (strict, loose), tuple(neighbours))


# Index order and thresholds are those of mmdet3d's kitti_eval (0 Car, 1 Pedestrian, ...).
KITTI_PROTOCOL = KittiProtocol(
    name='KITTI',
    classes=(
        _kitti_class('Car', (0.7, 0.7, 0.7), (0.7, 0.5, 0.5), ('Van',)),
        _kitti_class('Pedestrian', (0.5, 0.5, 0.5), (0.5, 0.25, 0.25), ('Person_sitting',)),
        _kitti_class('Cyclist', (0.5, 0.5, 0.5), (0.5, 0.25, 0.25)),
        _kitti_class('Van', (0.7, 0.7, 0.7), (0.7, 0.5, 0.5)),
        _kitti_class('Person_sitting', (0.5, 0.5, 0.5), (0.5, 0.25, 0.25)),
    ),
    overlap_names=('strict', 'loose'))

# The paper's protocol: AP at IoU 0.5 (2D, BEV, 3D), KITTI difficulty criteria, no neighbours.
RZDG_PROTOCOL = KittiProtocol(
    name='RZDG',
    classes=(EvalClassSpec('road_beacon', ((0.5, 0.5, 0.5),)),
             EvalClassSpec('barrier', ((0.5, 0.5, 0.5),))),
    overlap_names=('',),
    mean_name='mAP')

PROTOCOLS = {'kitti': KITTI_PROTOCOL, 'rzdg': RZDG_PROTOCOL}


def get_protocol(protocol) -> KittiProtocol:
    """A :class:`KittiProtocol`, or its name ('rzdg', 'kitti')."""
    if isinstance(protocol, KittiProtocol):
        return protocol
    if str(protocol).lower() not in PROTOCOLS:
        raise ValueError(f'unknown protocol {protocol!r}; expected one of {sorted(PROTOCOLS)}')
    return PROTOCOLS[str(protocol).lower()]


# ---------------------------------------------------------------- mmdet3d, re-bound
def _make_clean_data(protocol: KittiProtocol):
    """mmdet3d's ``clean_data`` contract for this protocol's classes and criteria.

    Returns ``(num_valid_gt, ignored_gt, ignored_dt, dontcare_boxes)``: GT 0 = counts, 1 = ignored
    (neighbour class, or too small / occluded / truncated for the difficulty), -1 = other class;
    detection 1 = shorter than the difficulty's minimum 2D height, 0 = this class, -1 = other.
    Comparisons (<= for GT height, < for detections) are those of the KITTI devkit.
    """
    keys = [class_key(spec.name) for spec in protocol.classes]
    neighbours = [frozenset(class_key(n) for n in spec.neighbours) for spec in protocol.classes]
    dont_care = class_key(DONT_CARE)

    def clean_data(gt_anno, dt_anno, current_class, difficulty):
        target, near = keys[current_class], neighbours[current_class]
        gt_names = [class_key(n) for n in gt_anno['name']]
        gt_boxes = np.asarray(gt_anno['bbox'], dtype=np.float64).reshape(-1, 4)
        is_target = np.array([n == target for n in gt_names], dtype=bool)
        is_near = np.array([n in near for n in gt_names], dtype=bool)
        too_hard = ((np.asarray(gt_anno['occluded']) > protocol.max_occlusion[difficulty])
                    | (np.asarray(gt_anno['truncated']) > protocol.max_truncation[difficulty])
                    | (gt_boxes[:, 3] - gt_boxes[:, 1] <= protocol.min_height_px[difficulty]))
        ignored_gt = np.full(len(gt_names), -1, dtype=np.int64)
        ignored_gt[is_near | (is_target & too_hard)] = 1
        ignored_gt[is_target & ~too_hard] = 0
        dc_boxes = [gt_boxes[i] for i, n in enumerate(gt_names) if n == dont_care]

        dt_boxes = np.asarray(dt_anno['bbox'], dtype=np.float64).reshape(-1, 4)
        dt_is_target = np.array([class_key(n) == target for n in dt_anno['name']], dtype=bool)
        small = np.abs(dt_boxes[:, 3] - dt_boxes[:, 1]) < protocol.min_height_px[difficulty]
        ignored_dt = np.where(small, 1, np.where(dt_is_target, 0, -1)).astype(np.int64)
        return (int(np.sum(ignored_gt == 0)), ignored_gt.tolist(), ignored_dt.tolist(),
                dc_boxes)

    return clean_data


_REBOUND = ('calculate_iou_partly', '_prepare_data', 'eval_class', 'do_eval')
_REPLACED = ('clean_data', 'bev_box_overlap', 'd3_box_overlap')
_NUMBA_KERNELS = ('get_thresholds', 'image_box_overlap', 'd3_box_overlap_kernel',
                  'compute_statistics_jit', 'fused_compute_statistics')


def _cache_numba_kernels(module):
    """Keep mmdet3d's compiled CPU kernels on disk (numba's cache next to eval.py): compiling
    them takes 10-20 s per process on a small machine, every evaluation would pay it."""
    for name in _NUMBA_KERNELS:
        kernel = getattr(module, name, None)
        if kernel is not None and hasattr(kernel, 'enable_caching'):
            try:
                kernel.enable_caching()
            except RuntimeError:   # no writable cache location: compile in memory as before
                pass


@lru_cache(maxsize=None)
def _cpu_eval_functions(protocol: KittiProtocol) -> types.SimpleNamespace:
    """mmdet3d's eval functions, re-bound to a copy of their module namespace with the CPU IoU
    and this protocol's ``clean_data``."""
    from mmdet3d.evaluation.functional.kitti_utils import eval as mm_eval

    missing = [n for n in _REBOUND + _REPLACED + ('get_mAP11', 'get_mAP40')
               if not callable(getattr(mm_eval, n, None))]
    if missing:
        raise ImportError(f'{mm_eval.__file__} lacks {missing}: this mmdet3d version is not the '
                          'one rzdg.evaluation.kitti_cpu was written for (1.4.0)')
    _cache_numba_kernels(mm_eval)
    namespace = dict(vars(mm_eval))
    namespace.update(clean_data=_make_clean_data(protocol), bev_box_overlap=bev_overlap_cpu,
                     d3_box_overlap=box3d_overlap_cpu,
                     # eval_class ends with a full gc.collect(): 0.4 s per call in a process
                     # holding torch, for temporaries that reference counting frees anyway
                     gc=types.SimpleNamespace(collect=lambda *args: 0))
    for name in _REBOUND:
        func = getattr(mm_eval, name)
        rebound = types.FunctionType(func.__code__, namespace, func.__name__, func.__defaults__,
                                     func.__closure__)
        rebound.__kwdefaults__ = func.__kwdefaults__
        rebound.__doc__ = func.__doc__
        namespace[name] = rebound
    return types.SimpleNamespace(**{n: namespace[n] for n in _REBOUND + _REPLACED})


def eval_class_cpu(gt_annos, dt_annos, current_classes, difficultys, metric, min_overlaps,
                   compute_aos=False, num_parts=200, protocol=KITTI_PROTOCOL):
    """mmdet3d's ``eval_class`` (same arguments; class indices refer to ``protocol``) on CPU."""
    fn = _cpu_eval_functions(get_protocol(protocol)).eval_class
    return fn(gt_annos, dt_annos, current_classes, difficultys, metric, min_overlaps,
              compute_aos, num_parts)


def do_eval_cpu(gt_annos, dt_annos, current_classes, min_overlaps,
                eval_types=('bbox', 'bev', '3d'), protocol=KITTI_PROTOCOL):
    """mmdet3d's ``do_eval`` on CPU: (AP11 bbox, bev, 3d, aos, AP40 bbox, bev, 3d, aos), each
    [num_class, num_difficulty, num_overlap_setting] in percent, or None if not evaluated."""
    fn = _cpu_eval_functions(get_protocol(protocol)).do_eval
    return fn(gt_annos, dt_annos, list(current_classes), np.asarray(min_overlaps, np.float64),
              list(eval_types))


# ---------------------------------------------------------------- high level
_ANNO_SHAPES = {'truncated': (-1,), 'occluded': (-1,), 'alpha': (-1,), 'bbox': (-1, 4),
                'dimensions': (-1, 3), 'location': (-1, 3), 'rotation_y': (-1,), 'score': (-1,)}


def normalize_annos(annos, where: str) -> list[dict]:
    """KITTI anno dicts with float64 arrays of consistent shapes (lists, float32 welcome), so
    mmdet3d's numba kernels compile once and every frame concatenates cleanly."""
    out = []
    for i, anno in enumerate(annos):
        if 'name' not in anno:
            raise ValueError(f'{where}[{i}]: anno has no "name"')
        fixed = {'name': np.asarray(anno['name'], dtype=str).reshape(-1)}
        for key, shape in _ANNO_SHAPES.items():
            if key in anno:
                fixed[key] = np.asarray(anno[key], dtype=np.float64).reshape(shape)
                if len(fixed[key]) != len(fixed['name']):
                    raise ValueError(f'{where}[{i}]: {len(fixed[key])} values of {key!r} for '
                                     f'{len(fixed["name"])} objects')
        out.append({**anno, **fixed})
    return out


def _alpha_is_valid(gt_annos, dt_annos) -> bool:
    """mmdet3d's rule for computing AOS: some prediction has alpha != -10, and some GT frame's
    first object does."""
    pred = any(np.any(np.asarray(a['alpha'], dtype=np.float64) != -10) for a in dt_annos)
    gt = any(len(a['alpha']) and float(np.asarray(a['alpha'])[0]) != -10 for a in gt_annos)
    return bool(pred and gt)


def kitti_eval_cpu(gt_annos, dt_annos, classes, protocol='rzdg',
                   eval_types=('bbox', 'bev', '3d')) -> tuple[str, dict[str, float]]:
    """KITTI evaluation on CPU. Returns a printable table and a dict of AP values in percent.

    ``gt_annos`` / ``dt_annos``: one KITTI anno dict per frame (mmdet3d's format: ``name``,
    ``truncated``, ``occluded``, ``alpha``, ``bbox`` (x1 y1 x2 y2 px), ``dimensions`` (l h w m),
    ``location`` (bottom centre, camera-rect), ``rotation_y`` (rad); ``score`` for predictions).
    ``classes``: names (any spelling) or indices of ``protocol``'s classes to evaluate.
    AOS is added when ``bbox`` is evaluated and alphas are valid (mmdet3d's rule).

    Keys: ``{P}/{class}_{3D|BEV|2D|AOS}_AP{11|40}_{easy|moderate|hard}[_{setting}]`` and the mean
    over the evaluated classes at the first overlap setting, ``{P}/{mean}_{type}_AP{n}_{diff}``
    (P = protocol name, e.g. ``RZDG/road_beacon_3D_AP40_moderate``, ``RZDG/mAP_BEV_AP40_hard``).
    A class without GT has AP 0 and counts in the mean, as in mmdet3d.
    """
    protocol = get_protocol(protocol)
    eval_types = _checked_eval_types(eval_types, gt_annos, dt_annos)
    if isinstance(classes, (str, int, np.integer)):
        classes = [classes]
    class_idx = [protocol.class_index(c) for c in classes]
    if 'bbox' in eval_types and 'aos' not in eval_types and _alpha_is_valid(gt_annos, dt_annos):
        eval_types.append('aos')

    min_overlaps = protocol.min_overlap_array(class_idx)
    ap = do_eval_cpu(normalize_annos(gt_annos, 'gt_annos'), normalize_annos(dt_annos, 'dt_annos'),
                     class_idx, min_overlaps, eval_types, protocol=protocol)
    by_points = {11: dict(zip(('2D', 'BEV', '3D', 'AOS'), ap[:4])),
                 40: dict(zip(('2D', 'BEV', '3D', 'AOS'), ap[4:]))}
    names = [protocol.classes[i].name for i in class_idx]
    return _ap_table(by_points, names, min_overlaps, protocol)


def _checked_eval_types(eval_types, gt_annos, dt_annos) -> list:
    """The evaluation types as a list, after the arguments' checks."""
    eval_types = [t for t in eval_types]
    unknown = sorted(set(eval_types) - set(EVAL_TYPES))
    if not eval_types or unknown:
        raise ValueError(f'eval_types must be a non-empty subset of {EVAL_TYPES}, got '
                         f'{eval_types}')
    if 'aos' in eval_types and 'bbox' not in eval_types:
        raise ValueError("evaluating 'aos' needs 'bbox'")
    if len(gt_annos) != len(dt_annos):
        raise ValueError(f'{len(gt_annos)} GT frames but {len(dt_annos)} prediction frames')
    if len(gt_annos) == 0:
        raise ValueError('nothing to evaluate: no frames')
    return eval_types


def _ap_table(by_points: dict, names, min_overlaps, protocol) -> tuple[str, dict[str, float]]:
    """The printable table and the ``{key: AP}`` dict of :func:`kitti_eval_cpu`."""
    results, lines = {}, []
    for n_pts, tables in by_points.items():
        tables = {k: v for k, v in tables.items() if v is not None}
        for j, cname in enumerate(names):
            for k, setting in enumerate(protocol.overlap_names):
                tag = '' if not setting else f'_{setting}'
                iou = ', '.join(f'{x:.2f}' for x in min_overlaps[k, :, j])
                lines.append(f'{cname} AP{n_pts}@{iou} (bbox, bev, 3d){tag}:')
                for kind in ('2D', 'BEV', '3D', 'AOS'):
                    if kind in tables:
                        vals = tables[kind][j, :, k]
                        lines.append(f'  {kind:<4} ' + ', '.join(f'{v:.4f}' for v in vals))
                        for d, diff in enumerate(DIFFICULTIES):
                            results[f'{protocol.name}/{cname}_{kind}_AP{n_pts}_{diff}{tag}'] = \
                                float(vals[d])
        lines.append(f'{protocol.mean_name} AP{n_pts} ({", ".join(DIFFICULTIES)}):')
        for kind in ('2D', 'BEV', '3D', 'AOS'):
            if kind in tables:
                means = tables[kind][:, :, 0].mean(axis=0)
                lines.append(f'  {kind:<4} ' + ', '.join(f'{v:.4f}' for v in means))
                for d, diff in enumerate(DIFFICULTIES):
                    results[f'{protocol.name}/{protocol.mean_name}_{kind}_AP{n_pts}_{diff}'] = \
                        float(means[d])
    return '\n'.join(lines) + '\n', results
