# SegFormer with a MiT-B0 backbone and the all-MLP head for the 3 RZDG classes: mmseg's
# segformer_mit-b0 model unchanged except
#   - num_classes 3 (background, road_beacon, barrier);
#   - BN instead of SyncBN in the head, so one process runs it;
#   - no download: mmseg's segformer configs load mit_b0 ImageNet weights from
#     download.openmmlab.com; here pretrained=None (random init). For ImageNet weights pass a local
#     file in mmseg's key layout (mmseg's converted mit_b0 checkpoint, or the official one run
#     through mmseg's tools/model_converters/mit2mmseg.py):
#     --cfg-options model.pretrained=checkpoints/mit_b0.pth
_base_ = ['mmseg::_base_/models/segformer_mit-b0.py']

norm_cfg = dict(type='BN', requires_grad=True)
model = dict(
    pretrained=None,
    decode_head=dict(num_classes=3, norm_cfg=norm_cfg))
