"""Datasets: demo folders and videos in, LeRobot v3 datasets out (written only through lerobot)."""
