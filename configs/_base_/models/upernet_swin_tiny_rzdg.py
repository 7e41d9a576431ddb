# UperNet with a Swin-T backbone (embed 96, depths 2-2-6-2, heads 3-6-12-24, window 7, drop path
# 0.3) for the 3 RZDG classes: mmseg's upernet_swin model (its defaults are Swin-T, as mmseg's
# swin-tiny-patch4-window7 upernet config uses them) unchanged except
#   - num_classes 3 (background, road_beacon, barrier);
#   - BN instead of SyncBN in the heads (the backbone uses LayerNorm), so one process runs it;
#   - no download: mmseg's swin-tiny config loads an ImageNet checkpoint from
#     download.openmmlab.com; here pretrained=None (random init). For ImageNet weights pass a
#     local file in mmseg's key layout (mmseg's converted swin_tiny_patch4_window7_224
#     checkpoint, or the official one run through mmseg's tools/model_converters/swin2mmseg.py):
#     --cfg-options model.pretrained=checkpoints/swin_tiny_patch4_window7_224.pth
_base_ = ['mmseg::_base_/models/upernet_swin.py']

norm_cfg = dict(type='BN', requires_grad=True)
model = dict(
    pretrained=None,
    backbone=dict(embed_dims=96, depths=[2, 2, 6, 2], num_heads=[3, 6, 12, 24], window_size=7,
                  use_abs_pos_embed=False, drop_path_rate=0.3, patch_norm=True),
    decode_head=dict(in_channels=[96, 192, 384, 768], num_classes=3, norm_cfg=norm_cfg),
    auxiliary_head=dict(in_channels=384, num_classes=3, norm_cfg=norm_cfg))
