# HandsConfig (lfd/perception/hands.py): `lfd hands IMAGE_OR_VIDEO --out F.json --config configs/hands.yaml`
model_path: null               # null: $LFD_HAND_MODEL, else the lfd cache (`lfd models fetch hands`)
num_hands: 2
min_detection_confidence: 0.5  # MediaPipe's defaults
min_presence_confidence: 0.5
min_tracking_confidence: 0.5
rescue: true                   # images: second pass on tiles / brightened copies when none is found
rescue_confidence: 0.7
video_width: 640               # detection width for video frames; keypoints stay in original pixels
max_gap_frames: 15             # a lost hand keeps its id this many frames
search_every: 2                # videos: with no hand in view, look every n-th frame (1 = every frame)
smoothing:
  enabled: true
  max_lag_frames: 1.0          # One-Euro min_cutoff = fps / (2 pi max_lag_frames)
  beta_px: 0.02                # per px/s
  beta_m: 20.0                 # per m/s
  d_cutoff: 1.0                # Hz
