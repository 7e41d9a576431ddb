# PointPillars on RZDG-Sim (pre-training for pointpillars_rzdg_sim2real.py).
_base_ = ['./_base_/models/pointpillars_rzdg.py', './_base_/datasets/rzdg_3d_lidar_sim.py',
          './_base_/schedules/pointpillars_rzdg.py', './_base_/default_runtime.py']

train_dataloader = dict(batch_size=24)
