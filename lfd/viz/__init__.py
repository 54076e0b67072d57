"""Rerun logging: dataset episodes and evaluation trials as .rrd recordings."""
