# Swin schedule: the shared AdamW 160k schedule plus mmseg's swin-tiny upernet extras: no weight
# decay on the position tables either.
_base_ = ['./seg_adamw_poly_160k.py']

optim_wrapper = dict(paramwise_cfg=dict(custom_keys=dict(
    absolute_pos_embed=dict(decay_mult=0.), relative_position_bias_table=dict(decay_mult=0.))))
# mmseg tuned lr 6e-5 for 8 GPUs x 2 images; --auto-scale-lr rescales it to the batch actually used
auto_scale_lr = dict(enable=False, base_batch_size=16)
