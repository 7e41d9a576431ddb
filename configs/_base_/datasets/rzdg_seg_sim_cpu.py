# RZDG-Sim segmentation sized for 2 CPU cores (the *_rzdg_sim_cpu.py segmenters): the sim data
# base with a 256x512 crop (paper 512x1024; resize 0.5-2.0 as mmseg's), object-centred half of
# the time, batch 4 (paper 2 per GPU x 4-8 GPUs) and 2 loader workers for 2 cores. Evaluation at
# the native 1280x720 frame, the centre of the training resize range (at half size a beacon is
# ~2.5 px wide, at the edge of what the training crops show).
_base_ = ['./rzdg_seg_sim.py']

crop_size = (256, 512)
# road beacons and barriers are 1.5 % of the pixels (tuning seed 7: 0.35 % / 1.12 %) and 40 % of
# random 256x512 crops hold none: the segmenters collapsed to background (#21). Half of the crops
# are placed over an object pixel (rzdg/datasets/seg_transforms.py; such a crop is 4.8 % objects
# at scale 1), the rest are the base's RandomCrop
object_crop = dict(type='ObjectCentredCrop', crop_size=crop_size, object_prob=0.5)
train_pipeline = [dict(object_crop, cat_max_ratio=step['cat_max_ratio'])
                  if step['type'] == 'RandomCrop' else step
                  for step in _base_.train_pipeline]
train_dataloader = dict(batch_size=4, num_workers=2, dataset=dict(pipeline=train_pipeline))
val_dataloader = dict(num_workers=1)
test_dataloader = val_dataloader
