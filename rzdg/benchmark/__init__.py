"""Benchmarks that need the OpenMMLab stack (tools/benchmark_learning.py)."""
