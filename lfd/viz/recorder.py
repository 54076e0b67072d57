"""One trial to one .rrd: the cameras at reset, the policy's marks, per-step joints, TCP and
measurements, and the outcome.  Every evaluated trial of every task goes through this recorder.

    from lfd.viz.recorder import TrialRecorder
    rec = TrialRecorder("outputs/rrd/pour_0.rrd", "lfd-pour-replay")
    rec.cameras(obs)                      # pinhole, pose, RGB (and depth) of each camera
    rec.marks(policy.marks())
    rec.step(k, obs, {"material/target": 12.0}, {"target": xyz}, "replay", policy.step_marks())
    rec.close({"success": True, "reason": "ok"})

Entities: `world/cameras/<name>` (calibrated pose and pinhole; `image/rgb`, `image/depth`, 2D
marks), `world/<mark path>` (3D marks), `world/robot/tcp` and `tcp_path`, `world/truth/<name>`
(measured points), `joints/q<i>`, `<measurement>` scalars, `phase` text, `outcome` document.  A
camera on a moving base (no world pose) is logged every step at `cameras/<name>/rgb`, with the
step's 2D marks beside it (`cameras/<name>/<mark path>`: what the policy saw in that frame) and
the depth it read at `depth/<name>`.
The file is written beside its path and renamed when complete: a crash leaves no torn .rrd.
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import numpy as np

from lfd.envs import spec as S
from lfd.fileio import partial_path
from lfd.geometry.rotations import quat_z_to
from lfd.viz import marks as M


class TrialRecorder:
    def __init__(self, path: str | Path, app_id: str) -> None:
        import rerun as rr

        self.rr, self.path = rr, Path(path)
        self._tmp = partial_path(self.path)
        self.rec = rr.RecordingStream(re.sub(r"[^A-Za-z0-9_-]", "_", app_id))   # rerun's entry-name rule
        self.rec.save(str(self._tmp))
        self.rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        self._tcp: list[np.ndarray] = []
        self._moving: set[str] = set()       # cameras without a world pose, logged every step

    def cameras(self, obs: dict) -> None:
        rr, rec = self.rr, self.rec
        for name, rgb in obs[S.PIXELS].items():
            cal, base = obs[S.CAMERA][name], f"world/cameras/{name}"
            if "world_from_camera" not in cal:        # a camera on a moving base (no localisation): its frames per step
                self._moving.add(name)
                continue
            T = cal["world_from_camera"]
            rec.log(base, rr.Transform3D(translation=T[:3, 3], mat3x3=T[:3, :3]), static=True)
            rec.log(f"{base}/image", rr.Pinhole(image_from_camera=cal["K"], width=rgb.shape[1], height=rgb.shape[0],
                                                camera_xyz=rr.ViewCoordinates.RDF), static=True)
            rec.log(f"{base}/image/rgb", rr.Image(rgb).compress(jpeg_quality=90), static=True)
            if name in obs.get(S.DEPTH, {}):
                rec.log(f"{base}/image/depth", rr.DepthImage(obs[S.DEPTH][name], meter=1.0), static=True)

    def marks(self, marks: list) -> None:
        for m in marks:
            self._mark(m)

    def _mark(self, m, static: bool = True) -> None:
        rr, rec = self.rr, self.rec
        cam = getattr(m, "camera", "")
        image = f"cameras/{cam}/{getattr(m, 'path', '')}" if cam in self._moving else \
            f"world/cameras/{cam}/image/{getattr(m, 'path', '')}"
        if isinstance(m, M.Depth2D):
            rec.log(f"depth/{cam}", rr.DepthImage(np.asarray(m.depth, np.float32), meter=1.0), static=static)
            return
        if isinstance(m, M.Cylinder):
            rec.log(f"world/{m.path}", rr.Cylinders3D(lengths=[m.height], radii=[m.radius], centers=[m.center],
                                                      quaternions=[quat_z_to(m.axis)]), static=static)
        elif isinstance(m, M.Path3D):
            rec.log(f"world/{m.path}", rr.LineStrips3D([np.asarray(m.points)]), static=static)
        elif isinstance(m, M.Box2D):
            labels = [m.label] if isinstance(m.label, str) else list(m.label)
            rec.log(image, rr.Boxes2D(array=np.asarray(m.xyxy, float).reshape(-1, 4), array_format=rr.Box2DFormat.XYXY,
                                      labels=labels), static=static)
        elif isinstance(m, M.Lines2D):
            rec.log(image, rr.LineStrips2D(m.strips, colors=[m.color], radii=2.0), static=static)
        elif isinstance(m, M.Points2D):
            rec.log(image, rr.Points2D(m.points, radii=m.radius), static=static)
        elif isinstance(m, M.Text):
            rec.log(m.path, rr.TextDocument(m.text), static=static)
        else:
            raise TypeError(f"not a mark: {m!r}")

    def step(self, k: int, obs: dict, scalars: dict[str, float], points: dict[str, np.ndarray],
             phase: str = "", marks: list = ()) -> None:
        rr, rec = self.rr, self.rec
        rec.set_time("step", sequence=int(k))
        for j, v in enumerate(obs[S.AGENT_POS][:S.ARM_JOINTS]):
            rec.log(f"joints/q{j + 1}", rr.Scalars(float(v)))
        if S.EE_POSE in obs:
            tcp = obs[S.EE_POSE][:3, 3]
            self._tcp.append(tcp.copy())
            rec.log("world/robot/tcp", rr.Points3D([tcp], radii=0.006))
            rec.log("world/robot/tcp_path", rr.LineStrips3D([np.array(self._tcp)]))
        for name in self._moving:                 # JPEG only: a depth image a step would be ~0.7 MB each
            rec.log(f"cameras/{name}/rgb", rr.Image(obs[S.PIXELS][name]).compress(jpeg_quality=75))
        for name, xyz in points.items():
            rec.log(f"world/truth/{name}", rr.Points3D(np.asarray(xyz, float).reshape(-1, 3), radii=0.01,
                                                       colors=[(240, 160, 30)]))
        for name, v in scalars.items():
            rec.log(name, rr.Scalars(float(v)))
        if phase:
            rec.log("phase", rr.TextLog(phase))
        for m in marks:                           # this step's: logged at its time, replacing the last
            self._mark(m, static=False)

    def close(self, outcome: dict) -> Path:
        self.rec.log("outcome", self.rr.TextDocument(json.dumps(outcome, default=str, indent=1)), static=True)
        self.rec.flush()
        self.rec.disconnect()
        os.replace(self._tmp, self.path)
        return self.path
