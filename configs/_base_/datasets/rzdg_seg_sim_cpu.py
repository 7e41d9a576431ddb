# RZDG-Sim segmentation sized for 2 CPU cores (the *_rzdg_sim_cpu.py segmenters): the sim data
# base with a 256x512 crop (paper 512x1024; resize 0.5-2.0 as mmseg's), evaluation at half the
# native frame (masks are scored at native size), batch 4 (paper 2 per GPU x 4-8 GPUs) and
# 2 loader workers for 2 cores.
_base_ = ['./rzdg_seg_sim.py']

crop_size = (256, 512)
test_scale = (640, 360)
train_pipeline = [dict(step, crop_size=crop_size) if step['type'] == 'RandomCrop' else step
                  for step in _base_.train_pipeline]
test_pipeline = [dict(step, scale=test_scale) if step['type'] == 'Resize' else step
                 for step in _base_.test_pipeline]
train_dataloader = dict(batch_size=4, num_workers=2, dataset=dict(pipeline=train_pipeline))
val_dataloader = dict(num_workers=1, dataset=dict(pipeline=test_pipeline))
test_dataloader = val_dataloader
