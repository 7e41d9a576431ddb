# RZDG-Sim camera segmentation (6420 train / 802 val frames in the paper's CARLA set, or a set
# made by rzdg.sim): the RZDG-real recipe with the sim data root and frame size, nothing else.
_base_ = ['./rzdg_seg_real.py']

data_root = 'data/rzdg_sim/'
img_scale = (1280, 720)  # (w, h): the simulated camera, 1280x720 (paper)

# every resize of the real pipelines, now to the sim frame size
train_pipeline = [dict(step, scale=img_scale) if 'scale' in step else step
                  for step in _base_.train_pipeline]
test_pipeline = [dict(step, scale=img_scale) if 'scale' in step else step
                 for step in _base_.test_pipeline]
train_dataloader = dict(dataset=dict(data_root=data_root, pipeline=train_pipeline))
val_dataloader = dict(dataset=dict(data_root=data_root, pipeline=test_pipeline))
test_dataloader = val_dataloader
