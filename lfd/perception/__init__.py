"""Perception: segmentation, connected components, cylinders, trajectories and hand keypoints."""
