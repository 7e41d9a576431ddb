# RZDG-Sim segmentation sized for 2 CPU cores: the sim recipe (rzdg_seg_sim.py) with a 256x512
# crop (paper 512x1024), batch 4 (paper 2 per GPU x 4-8 GPUs), 2 loader workers, and images
# evaluated at half size (640x360, paper native 1280x720); masks stay at native size.
_base_ = ['./rzdg_seg_sim.py']

img_scale = (1280, 720)
test_scale = (640, 360)   # half the native frame: a 4x cheaper whole-image forward on CPU
crop_size = (256, 512)    # a quarter of the paper's crop area; resize 0.5-2.0 as mmseg's
train_pipeline = [dict(step, crop_size=crop_size) if step['type'] == 'RandomCrop' else step
                  for step in _base_.train_pipeline]
test_pipeline = [dict(step, scale=test_scale) if step['type'] == 'Resize' else step
                 for step in _base_.test_pipeline]
train_dataloader = dict(batch_size=4, num_workers=2,
                        dataset=dict(pipeline=train_pipeline))
val_dataloader = dict(num_workers=1, dataset=dict(pipeline=test_pipeline))
test_dataloader = val_dataloader
