# MVXNet on RZDG-real. Train: python tools/train.py configs/mvxnet_rzdg_real.py
_base_ = ['./_base_/models/mvxnet_rzdg.py', './_base_/datasets/rzdg_3d_fusion.py',
          './_base_/schedules/mvxnet_rzdg.py', './_base_/default_runtime.py']
