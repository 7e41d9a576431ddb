# SMOKE on RZDG-Sim (pre-training for smoke_rzdg_sim2real.py).
_base_ = ['./_base_/models/smoke_rzdg.py', './_base_/datasets/rzdg_mono3d_sim.py',
          './_base_/schedules/smoke_rzdg.py', './_base_/default_runtime.py']
