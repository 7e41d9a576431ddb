# Fine-tune SMOKE on RZDG-real from RZDG-Sim weights. Override the checkpoint with
#   --cfg-options load_from=work_dirs/smoke_rzdg_sim/epoch_72.pth
_base_ = ['./smoke_rzdg_real.py']

load_from = 'work_dirs/smoke_rzdg_sim/epoch_72.pth'
