# PerceptionConfig (lfd/perception/config.py):
#   lfd perceive --demo DIR --out tracks.parquet --config configs/perception.yaml
# Units: metres, degrees where the name says _deg, pixels where it says _px.
prompt: container
segmenter:
  backend: depth               # depth | color | mask (lfd.perception.segmentation.SEGMENTERS)
  depth:
    min_height: 0.008          # above the RANSAC table plane; below is table or its noise
    max_height: 0.6
    ransac_threshold: 0.006    # inlier band; use ~0.012 for a Kinect at 1-1.5 m
    ransac_iterations: 300
    ransac_points: 4000
    max_plane_tilt_deg: 35.0   # from world up (camera -y without extrinsics)
    refit_every: 0             # 0: fit the plane once (static camera)
    seed: 0
    table_z: null              # metres, world frame: the table's known height (a robot's table: its
                               # base's mount) instead of RANSAC, for tops that return no depth
  color:                       # HSV boxes (OpenCV: H 0-179) per prompt; aliases expand a prompt
    ranges:
      cup: [[[0, 120, 60], [6, 255, 255]], [[170, 120, 60], [179, 255, 255]], [[100, 120, 60], [130, 255, 255]]]
      bottle: [[[40, 100, 50], [85, 255, 255]]]
      bowl: [[[22, 120, 80], [34, 255, 255]]]
    aliases:
      container: [cup, bottle, bowl]
  mask:                        # <demo>/masks/<prompt>/<frame:06d>.png from an external segmenter
    dir: masks
    pattern: "{prompt}/{frame:06d}.png"
    threshold: 127             # uint8 masks: foreground >= threshold; uint16: instance ids
    invert: false
components:
  min_area_px: 300
  min_area_m2: 0.0025          # 25 cm^2: drops balls (a 40 mm ball is 12.6 cm^2)
  depth_edge: 0.03             # a depth jump this large separates objects
  max_color_distance: 30.0     # Lab (a, b) from the component's median: drops other-coloured material
  morph_open_px: 3
  merge_color_distance: 30.0   # touching pieces of one colour are one object (a rim splits a bowl)
fit:
  depth_min: 0.1
  depth_max: 5.0
  max_points: 1500             # surface fit
  max_points_enclosing: 6000
  max_enclosing_tilt_deg: 0.0  # 0: enclosing cylinder coaxial with the surface fit
  normal_step: 2
  min_scale: 0.0005            # robust scale floor; ~0.003 for a Kinect at 1-1.5 m
  max_normal_angle_deg: 60.0
  taper: true                  # bowls are frusta
  snap_margin: 0.003
  max_occluded_boundary: 0.12
  min_points: 10
tracking:
  max_jump: 0.15
  max_missing: 30
  min_track_share: 0.2
  tilt_weight: 0.1
smoothing:
  window: 9                    # centred Savitzky-Golay: zero phase
  polyorder: 2
