# SMOKE on RZDG-real. Train: python tools/train.py configs/smoke_rzdg_real.py
_base_ = ['./_base_/models/smoke_rzdg.py', './_base_/datasets/rzdg_mono3d.py',
          './_base_/schedules/smoke_rzdg.py', './_base_/default_runtime.py']
