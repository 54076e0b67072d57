"""Object detector: backend interface and registry (base.py), the backends (libre.py, tiny.py),
loading and training through them (backends.py), data cards, metrics, evaluation and plots.

This file imports nothing, so light modules (config, data, metrics) load without torch;
lfd.models.detector.backends imports every backend.
"""
