"""Model components RZDG adds to mmdet3d's (registered in mmdet3d's MODELS on import)."""
from .dynamic_vfe import LookupDynamicVFE
from .pillar_encoder import FlatBNPillarFeatureNet

__all__ = ['FlatBNPillarFeatureNet', 'LookupDynamicVFE']
