"""The learning benchmark's parts (tools/benchmark_learning.py; its training and pictures need
the OpenMMLab stack) and its tables: text (report) and the README's (readme_tables)."""
