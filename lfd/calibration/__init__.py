"""Camera calibration as a user does it: checkerboard intrinsics and the camera-to-robot transform."""
