"""Benchmarks: ratios measured in one run (``python -m bench``); never timed assertions in tests."""
