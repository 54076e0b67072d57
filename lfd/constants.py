"""Names shared across lfd: LeRobot feature keys, demo-folder file names, units.

LeRobot's own names are used where they exist (`observation.images.<cam>`, `observation.state`,
`action`).  Nothing here imports anything.
"""

# --- demo folder (see datasets/README.md) ---------------------------------------------------------
DEMO_RGB = "rgb.mp4"                 # RGB video, H.264 (yuv420p)
DEMO_DEPTH_DIR = "depth"             # depth/000000.png ... uint16 PNG, metres = value * depth_scale
DEMO_DEPTH_PATTERN = "{:06d}.png"
DEMO_CAMERA = "camera.json"          # K, width, height, fps, depth_scale, world_from_camera (4x4)
DEMO_META = "meta.json"              # task text, scene, seed, containers, material
DEMO_GROUNDTRUTH = "groundtruth.json"  # sim only: read by tests, never by policies

DEFAULT_DEPTH_SCALE = 1e-4           # metres per depth unit: 0.1 mm steps, up to 6.55 m

# --- LeRobot feature keys ------------------------------------------------------------------------
CAMERA_NAME = "front"
OBS_IMAGE = f"observation.images.{CAMERA_NAME}"
OBS_DEPTH = f"observation.depth.{CAMERA_NAME}"
OBS_STATE = "observation.state"
ACTION = "action"
OBS_HANDS = "observation.hands"      # per hand: present, grasp (X, Y, M, A), 21 keypoints (x, y) px

# observation.state layout (RGB-D demos): per container (source, then target)
CYLINDER_FIELDS = ("cx", "cy", "cz", "ax", "ay", "az", "radius", "height", "valid")
CONTAINER_ROLES = ("source", "target")
STATE_NAMES = tuple(f"{role}.{f}" for role in CONTAINER_ROLES for f in CYLINDER_FIELDS)
# action: the source's motion from frame t to t+1 (world frame): displacement (m), rotation vector (rad)
ACTION_NAMES = ("dx", "dy", "dz", "rx", "ry", "rz")
NUM_HANDS = 2
HAND_FIELDS = ("present", "X", "Y", "M", "A") + tuple(f"kp{i}.{c}" for i in range(21) for c in "xy")
HANDS_NAMES = tuple(f"hand{h}.{f}" for h in range(NUM_HANDS) for f in HAND_FIELDS)
QC_FILE = "meta/lfd_quality.json"    # per-episode quality report written by `lfd dataset build`
