"""Pure geometry: transforms, back-projection, cylinders, rotations (numpy in, numpy out)."""
