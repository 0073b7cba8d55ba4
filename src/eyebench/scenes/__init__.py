"""Synthetic scenes: robots, cameras, work-pieces, calibration targets and noise."""
