# SegFormer schedule: the shared AdamW 160k schedule plus mmseg's segformer_mit-b0 extras: no weight
# decay on the positional conv blocks, 10x lr on the decode head.
_base_ = ['./seg_adamw_poly_160k.py']

optim_wrapper = dict(paramwise_cfg=dict(custom_keys=dict(
    pos_block=dict(decay_mult=0.), head=dict(lr_mult=10.))))
# mmseg tuned lr 6e-5 for 8 GPUs x 1 image (cityscapes); --auto-scale-lr rescales it to the
# batch actually used
auto_scale_lr = dict(enable=False, base_batch_size=8)
