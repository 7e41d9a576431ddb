"""``RZDGSegDataset``: camera images and their class-index masks for mmseg segmenters."""
from mmseg.datasets import BaseSegDataset
from mmseg.registry import DATASETS

from rzdg.format import CLASSES


@DATASETS.register_module()
class RZDGSegDataset(BaseSegDataset):
    """``training/image_0/<frame>.png`` with ``training/mask_0/<frame>.png``
    (0 background, 1 road_beacon, 2 barrier, 255 ignore); ``ann_file`` is an
    ``ImageSets/seg_<split>.txt`` list of frame ids. ``frame_stride`` keeps every n-th frame of
    the list (the CPU recipes' validations during training: a learning curve over all scenes at
    a fraction of a full validation's cost)."""

    METAINFO = {
        'classes': ('background', *CLASSES),   # mask values 0, 1, 2
        'palette': [(0, 0, 0), (255, 80, 0), (200, 0, 40)],
    }

    def __init__(self, img_suffix='.png', seg_map_suffix='.png', reduce_zero_label=False,
                 frame_stride: int = 1, **kwargs):
        if not (isinstance(frame_stride, int) and frame_stride >= 1):
            raise ValueError(f'RZDGSegDataset: frame_stride must be an integer >= 1, got '
                             f'{frame_stride!r}')
        self.frame_stride = frame_stride
        super().__init__(img_suffix=img_suffix, seg_map_suffix=seg_map_suffix,
                         reduce_zero_label=reduce_zero_label, **kwargs)

    def load_data_list(self) -> list:
        return super().load_data_list()[::self.frame_stride]
