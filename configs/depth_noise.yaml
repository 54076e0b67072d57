# The depth sensor's noise model (lfd.sim.depth_noise.DepthNoise): a stereo / structured-light
# RGB-D camera (RealSense D4xx, Kinect v1 style).  `lfd sim record-demo --depth-noise FILE` and the
# pour env (`depth_noise=FILE`) read it; these values are the defaults (`--depth-noise default`).
enabled: true
baseline_m: 0.05            # stereo baseline (D435: 50 mm; Kinect v1: 75 mm)
disparity_sigma_px: 0.08    # sub-pixel matching noise: sigma_z = z^2 * this / (fx * baseline)
disparity_step_px: 0.125    # disparity quantization (1/8 px); 0 for none
edge_jump_m: 0.03           # a depth discontinuity ...
edge_px: 1                  # ... loses depth this many pixels around it ...
edge_drop: 0.6              # ... with this probability (occlusion shadow, mixed pixels)
dark_luma: 0.06             # luminance (0-1) below which the pattern does not return ...
dark_drop: 0.7              # ... and depth is lost with this probability
bright_luma: 0.98           # specular highlights (saturated) ...
bright_drop: 0.5            # ... lose depth with this probability
speckle_drop: 0.005         # random holes anywhere
min_range_m: 0.2
max_range_m: 3.0
