# PointPillars on RZDG-real. Train: python tools/train.py configs/pointpillars_rzdg_real.py
_base_ = ['./_base_/models/pointpillars_rzdg.py', './_base_/datasets/rzdg_3d_lidar.py',
          './_base_/schedules/pointpillars_rzdg.py', './_base_/default_runtime.py']

train_dataloader = dict(batch_size=24)   # x 2 GPUs = the paper's 48
