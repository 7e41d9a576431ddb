# RZDG-Sim (tools/make_sim.py), LiDAR + camera: the real-data settings with the sim data root.
_base_ = ['./rzdg_3d_fusion.py']

data_root = 'data/rzdg_sim/'
train_dataloader = dict(dataset=dict(dataset=dict(data_root=data_root)))
val_dataloader = dict(dataset=dict(data_root=data_root))
test_dataloader = val_dataloader
val_evaluator = [dict(metric, data_root=data_root) for metric in _base_.val_evaluator]
test_evaluator = val_evaluator
