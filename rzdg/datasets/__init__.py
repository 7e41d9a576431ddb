"""RZDG dataset readers (pure numpy) and OpenMMLab datasets."""
