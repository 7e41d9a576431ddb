# MVXNet on RZDG-Sim (pre-training for mvxnet_rzdg_sim2real.py).
_base_ = ['./_base_/models/mvxnet_rzdg.py', './_base_/datasets/rzdg_3d_fusion_sim.py',
          './_base_/schedules/mvxnet_rzdg.py', './_base_/default_runtime.py']
