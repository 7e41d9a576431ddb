# MVXNet CPU recipe tested without camera evidence: every image replaced by the recipe's mean
# (rzdg.datasets.transforms.BlankImage, normalised to zero) after loading; points, calibration
# and weights unchanged. Testing a checkpoint with this config and with mvxnet_rzdg_sim_cpu.py
# measures what the image branch adds (README, Results):
#   python tools/test.py configs/mvxnet_rzdg_sim_cpu_no_image.py CKPT --work-dir WORK
_base_ = ['./mvxnet_rzdg_sim_cpu.py']

test_pipeline = [
    step for load in _base_.test_pipeline
    for step in ([load, dict(type='BlankImage')] if load['type'] == 'LoadImageFromFile'
                 else [load])]
val_dataloader = dict(dataset=dict(pipeline=test_pipeline))
test_dataloader = val_dataloader
