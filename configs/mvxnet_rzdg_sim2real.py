# Fine-tune MVXNet on RZDG-real from RZDG-Sim weights. Override the checkpoint with
#   --cfg-options load_from=work_dirs/mvxnet_rzdg_sim/epoch_40.pth
_base_ = ['./mvxnet_rzdg_real.py']

load_from = 'work_dirs/mvxnet_rzdg_sim/epoch_40.pth'
