"""Pure geometry: transforms, back-projection, cylinders, rotations, crops, minimum-jerk timing (numpy in, numpy out)."""
