"""RZDG datasets for OpenMMLab (detection and segmentation), their info files, checks and
scene reading for the geo pipeline; the file format itself is :mod:`rzdg.format`."""
