# DeepLabv3+ with a dilated ResNet-50 (ResNetV1c, output stride 8) for the 3 RZDG classes: mmseg's
# deeplabv3plus_r50-d8 model unchanged except
#   - num_classes 3 (background, road_beacon, barrier);
#   - BN instead of SyncBN, so one process (CPU or one GPU, as the paper's single RTX 4080) runs it;
#   - no ImageNet download: mmseg's 'open-mmlab://resnet50_v1c' is replaced by pretrained=None
#     (random init). To start from ImageNet weights, download them yourself and pass the local file:
#     --cfg-options model.pretrained=checkpoints/resnet50_v1c.pth
_base_ = ['mmseg::_base_/models/deeplabv3plus_r50-d8.py']

norm_cfg = dict(type='BN', requires_grad=True)
model = dict(
    pretrained=None,
    backbone=dict(norm_cfg=norm_cfg),
    decode_head=dict(num_classes=3, norm_cfg=norm_cfg),
    auxiliary_head=dict(num_classes=3, norm_cfg=norm_cfg))
