# RZDG-Sim (tools/make_sim.py), LiDAR only: the real-data settings with the sim data root.
_base_ = ['./rzdg_3d_lidar.py']

data_root = 'data/rzdg_sim/'
# sim frames hold 4.57 beacons / 3.28 barriers on average (paper)
db_sampler = dict(_base_.db_sampler, data_root=data_root,
                  info_path=data_root + 'rzdg_dbinfos_train.pkl',
                  sample_groups=dict(road_beacon=10, barrier=8))
train_pipeline = [dict(step, db_sampler=db_sampler) if step['type'] == 'ObjectSample' else step
                  for step in _base_.train_pipeline]
train_dataloader = dict(dataset=dict(dataset=dict(data_root=data_root, pipeline=train_pipeline)))
val_dataloader = dict(dataset=dict(data_root=data_root))
test_dataloader = val_dataloader
val_evaluator = [dict(metric, data_root=data_root) for metric in _base_.val_evaluator]
test_evaluator = val_evaluator
