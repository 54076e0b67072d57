"""lfd: learning from demonstration, from demo videos to LeRobot datasets and simulated evaluation."""

__version__ = "0.1.0"
