"""One overfit run outside the suite, to tune tests/overfit/test_overfit_smoke.py, an MVXNet or a
segmenter overfit: the reduced SMOKE (overfit_lib.small_smoke), MVXNet (small_mvxnet),
DeepLabv3+ (small_deeplab), or SegFormer / Swin at the overfit's size (small_segmenter) on the
overfit fixture, its matched shares and APs (IoUs) as JSON.

    python tests/overfit/overfit_trial.py --fixture DIR --iters 2000 --lr 3e-3 --scale 320 180 \
        --batch 2 --json OUT.json
    python tests/overfit/overfit_trial.py --model mvxnet --fixture DIR --iters 500 --lr 3e-3 \
        --scale 320 180 --json OUT.json
    python tests/overfit/overfit_trial.py --model deeplabv3plus --fixture DIR --iters 600 \
        --lr 0.2 --json OUT.json

``--fixture`` is an overfit fixture (overfit_lib.overfit_fixture; written there if missing).
"""
import argparse
import json
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path[:0] = [str(REPO), str(REPO / 'tests')]
# segmenter: (CPU recipe, overfit_lib reduction); SegFormer's and Swin's keep their model
SEGMENTERS = {'deeplabv3plus': ('configs/deeplabv3plus_rzdg_sim_cpu.py', 'small_deeplab'),
              'segformer': ('configs/segformer_rzdg_sim_cpu.py', 'small_segmenter'),
              'swin': ('configs/swin_rzdg_sim_cpu.py', 'small_segmenter')}


def three_anchor_sizes(reduce):
    """``reduce`` then the three-size head the recipe had on 2026-12-24: PointPillars' anchor
    sizes (pointpillars_rzdg.py: beacon, short and long barrier), each matched against every
    class (the head whose overfit matched 23 % of the beacons)."""
    def apply(cfg):
        reduce(cfg)
        from mmengine.config import Config
        sizes = Config.fromfile(str(REPO / 'configs/_base_/models/pointpillars_rzdg.py')).anchor_sizes
        head = cfg.model.pts_bbox_head
        head.anchor_generator.sizes = sizes
        head.anchor_generator.ranges = head.anchor_generator.ranges[:1] * len(sizes)
        head.assign_per_class = False
        cfg.model.train_cfg.pts.assigner = cfg.model.train_cfg.pts.assigner[:1] * len(sizes)
        return cfg
    return apply


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('--model', choices=('smoke', 'mvxnet', *SEGMENTERS), default='smoke')
    p.add_argument('--fixture', type=Path, required=True)
    p.add_argument('--work-dir', type=Path, help='default work_dirs/overfit_<model>')
    p.add_argument('--iters', type=int, default=500)
    p.add_argument('--lr', type=float, default=1e-3)
    p.add_argument('--scale', type=int, nargs=2, default=(320, 180), metavar=('W', 'H'))
    p.add_argument('--batch', type=int, default=2)
    p.add_argument('--channels', type=int, nargs=6, default=(8, 16, 32, 64, 128, 256),
                   help='SMOKE: the DLA-34 levels\' widths (default half width)')
    p.add_argument('--gn-groups', type=int, default=8)
    p.add_argument('--sparse-width', type=int, default=16,
                   help="MVXNet: the sparse encoder's first-level width (mmdet3d's 16)")
    p.add_argument('--break-labels', choices=('swap_lw',),
                   help="MVXNet: train on labels with l and w swapped (the test keeps the true ones)")
    p.add_argument('--neck-upsample', type=int, nargs=2,
                   help="MVXNet: SECONDFPN's upsample strides (default the recipe's, 2 4)")
    p.add_argument('--img-width', type=int, default=64,
                   help="MVXNet: the image ResNet-18's first-stage width and the FPN's (mmdet's 64)")
    p.add_argument('--pts-width', type=int, default=64,
                   help="MVXNet: point fusion and SECOND / SECONDFPN width (64)")
    p.add_argument('--sparse-stages', type=int, default=4, choices=(3, 4),
                   help="MVXNet: sparse encoder stages (mmdet3d's 4; 3 puts its BEV at 1/4)")
    p.add_argument('--bev-strides', type=int, nargs='+', default=(1, 2),
                   help="MVXNet: SECOND's level strides (the recipe's 1 2; the test's 2 2 2)")
    p.add_argument('--anchors', choices=('recipe', 'three_sizes'), default='recipe',
                   help="MVXNet: the recipe's beacon and mean barrier anchors, or PointPillars' "
                        "three sizes matched against every class")
    p.add_argument('--json', type=Path, required=True)
    args = p.parse_args(argv)
    import torch
    torch.set_num_threads(1)                  # as one pytest-xdist worker
    import rzdg.openmmlab  # noqa: F401
    from overfit_lib import (detections_per_gt, matched_share, overfit_fixture, run_overfit,
                             seg_overfit_frames, small_mvxnet, small_smoke)
    from rzdg.utils.io import atomic_dump_json
    from rzdg.utils.provenance import git_commit, machine_description
    if not (args.fixture / 'rzdg_infos_train.pkl').is_file():
        overfit_fixture(args.fixture)
    command = 'python tests/overfit/overfit_trial.py ' + ' '.join(sys.argv[1:] if argv is None else argv)
    work_root = args.work_dir or REPO / 'work_dirs' / f'overfit_{args.model}'
    if args.model in SEGMENTERS:
        # test_overfit_seg.py's schedule: constant lr, 10x lower for the last quarter
        import overfit_lib
        config, reduction = SEGMENTERS[args.model]
        seg_overfit_frames(args.fixture)
        name = f'{args.model}_{args.scale[0]}x{args.scale[1]}_lr{args.lr:g}_{args.iters}'
        work = work_root / name
        metrics = run_overfit(config, args.fixture, work, iterations=args.iters, lr=args.lr,
                              decay_at=0.75,
                              reduce=getattr(overfit_lib, reduction)(tuple(args.scale)))
        report = dict(command=command, commit=git_commit(REPO), machine=machine_description(),
                      fixture_seed=0, model=args.model, iters=args.iters, lr=args.lr,
                      scale=list(args.scale), train_s=metrics['train_s'],
                      iou={k: v for k, v in metrics.items() if k.startswith('IoU.')})
        atomic_dump_json(args.json, report)
        print(json.dumps(report, indent=1))
        return 0
    if args.model == 'mvxnet':
        name = (f'mvxnet_{args.scale[0]}x{args.scale[1]}_lr{args.lr:g}_{args.iters}'
                f'_s{args.sparse_width}_u{"".join(map(str, args.neck_upsample or ("recipe",)))}'
                + (f'_i{args.img_width}' if args.img_width != 64 else '')
                + (f'_p{args.pts_width}' if args.pts_width != 64 else '')
                + (f'_st{args.sparse_stages}' if args.sparse_stages != 4 else '')
                + (f'_b{"".join(map(str, args.bev_strides))}'
                   if tuple(args.bev_strides) != (1, 2) else '')
                + ('_threesizes' if args.anchors == 'three_sizes' else '')
                + (f'_{args.break_labels}' if args.break_labels else ''))
        work = work_root / name
        from overfit_lib import write_swapped_length_width
        train_ann = write_swapped_length_width(args.fixture) if args.break_labels else None
        reduce = small_mvxnet(tuple(args.scale), args.sparse_width, args.neck_upsample,
                              args.img_width, args.pts_width, args.sparse_stages,
                              tuple(args.bev_strides))
        if args.anchors == 'three_sizes':
            reduce = three_anchor_sizes(reduce)
        metrics = run_overfit('configs/mvxnet_rzdg_sim_cpu.py', args.fixture, work,
                              iterations=args.iters, lr=args.lr, cosine=True,
                              reduce=reduce, train_ann_file=train_ann)
        pred = work / 'test' / 'predictions'
        report = dict(command=command, commit=git_commit(REPO), machine=machine_description(),
                      fixture_seed=0, model='mvxnet', iters=args.iters, lr=args.lr,
                      scale=list(args.scale), sparse_width=args.sparse_width,
                      neck_upsample=args.neck_upsample, img_width=args.img_width,
                      pts_width=args.pts_width, sparse_stages=args.sparse_stages,
                      bev_strides=list(args.bev_strides), anchors=args.anchors,
                      break_labels=args.break_labels,
                      train_s=metrics['train_s'],
                      matched_iou3d_0_5=matched_share(args.fixture, pred),
                      ap40_moderate={k: v for k, v in metrics.items() if 'AP40_moderate' in k})
        atomic_dump_json(args.json, report)
        print(json.dumps(report, indent=1))
        return 0
    name = (f'smoke_{args.scale[0]}x{args.scale[1]}_b{args.batch}_lr{args.lr:g}_{args.iters}'
            f'_w{args.channels[0]}')
    work = work_root / name
    metrics = run_overfit('configs/smoke_rzdg_sim_cpu.py', args.fixture, work,
                          iterations=args.iters, lr=args.lr, cosine=True,
                          reduce=small_smoke(tuple(args.scale), args.batch,
                                             tuple(args.channels), args.gn_groups))
    pred = work / 'test' / 'predictions'
    report = dict(command=command,
                  commit=git_commit(REPO), machine=machine_description(), fixture_seed=0,
                  iters=args.iters, lr=args.lr, scale=list(args.scale), batch=args.batch,
                  channels=list(args.channels), gn_groups=args.gn_groups,
                  train_s=metrics['train_s'],
                  matched_within_0_5m=matched_share(args.fixture, pred, iou=0.5, min_score=0.3,
                                                    criterion='centre'),
                  detections_per_gt=detections_per_gt(args.fixture, pred, min_score=0.3),
                  ap40_moderate={k: v for k, v in metrics.items() if 'AP40_moderate' in k})
    atomic_dump_json(args.json, report)
    print(json.dumps(report, indent=1))
    return 0


if __name__ == '__main__':
    sys.exit(main())
