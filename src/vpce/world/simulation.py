"""pybullet world of an arena: an RGB-D camera and a ray-cast LiDAR on a ROSbot-like robot.

The robot itself is not a rendered body: its camera and LiDAR are virtual sensors placed
at the robot's pose, which is all the paper's data collection needs (the camera never
sees the robot). pybullet runs in DIRECT mode with the CPU TinyRenderer, so rendering
needs no GUI or GPU and is deterministic.
"""

from __future__ import annotations

import faulthandler
import math
import tempfile
import time
from collections.abc import Iterable, Iterator
from contextlib import AbstractContextManager, contextmanager
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import pybullet

from vpce.world.arena import Arena, Wall

FLOOR_THICKNESS = 0.02
TEXTURE_PIXELS = 1024
# pybullet's TinyRenderer (3.2.x) loops for ever when the eye lies in the plane of a box's
# face at some image sizes and fields of view (the walled arena from (0, -1.0) or the probe
# grid's (0.2, -0.8), both in the plane of a diagonal wall's end, looking along 3 pi / 4, at
# 288 px and up, or at 30 deg). It holds the GIL, so only faulthandler's C watchdog can stop
# it: a render that takes this long (about 10 ms is normal) ends the process with a
# traceback instead of a job that never finishes.
RENDER_TIMEOUT_S = 60.0
# Arming the watchdog around a render costs about 1 ms against the render's 10 ms, so
# within a run of renders (`Simulator.rendering`) it is re-armed at most this often: a
# render that hangs still ends the process, RENDER_TIMEOUT_S less at most this after it began.
WATCHDOG_REARM_S = 1.0
# An eye this close to a face's plane (a few float32 steps of the renderer at arena size;
# 3 to 50 nm off it still hang) is moved off it along the face's normal by EYE_NUDGE_M.
# No explored or held-out stop of the default run is that close (the nearest is 12
# micrometres away); 16 wall1_dense probe images per walled arena are in a plane.
FACE_PLANE_TOLERANCE_M = 1e-6
EYE_NUDGE_M = 1e-5


class _Watchdog:
    """faulthandler's one watchdog of the process, shared by every Simulator: armed while
    any run of renders is open (runs nest), re-armed at most every WATCHDOG_REARM_S."""

    def __init__(self) -> None:
        self.depth = 0
        self.armed_at = 0.0

    @contextmanager
    def run(self) -> Iterator[None]:
        if self.depth == 0:
            self._arm()
        self.depth += 1
        try:
            yield
        finally:
            self.depth -= 1
            if self.depth == 0:
                faulthandler.cancel_dump_traceback_later()

    def keep_alive(self) -> None:
        if time.monotonic() - self.armed_at >= WATCHDOG_REARM_S:
            self._arm()

    def _arm(self) -> None:
        faulthandler.dump_traceback_later(RENDER_TIMEOUT_S, exit=True)
        self.armed_at = time.monotonic()


_WATCHDOG = _Watchdog()


@dataclass(frozen=True)
class CameraSpec:
    width: int = 224
    height: int = 224
    hfov_deg: float = 45.0
    mount_height: float = 0.15
    near: float = 0.02
    far: float = 15.0

    @property
    def vfov_deg(self) -> float:
        """pybullet takes the vertical field of view; derive it from the horizontal one."""
        half = math.radians(self.hfov_deg) / 2
        return math.degrees(2 * math.atan(math.tan(half) * self.height / self.width))


@dataclass(frozen=True)
class LidarSpec:
    beams: int = 360
    min_range: float = 0.05
    max_range: float = 12.0
    mount_height: float = 0.2

    def angles(self) -> np.ndarray:
        """Beam directions in the world frame, beam 0 along +x."""
        return 2 * np.pi * np.arange(self.beams) / self.beams


@dataclass(frozen=True)
class Lighting:
    """The TinyRenderer's light: the direction toward it, its colour (None: pybullet's
    white), and whether bodies cast shadows (the renderer's shadow map)."""

    direction: tuple[float, float, float] = (0.3, -0.4, 1.0)
    colour: tuple[float, float, float] | None = None
    shadows: bool = False


class Simulator:
    """One arena loaded in its own pybullet DIRECT client; use as a context manager.

    `scan_threads`: threads of pybullet's batched ray test per LiDAR scan. Each ray is cast
    on its own, so the ranges are the same at any count (tested); the simulate rule gives
    the exploration its job's threads, which the render workers only use after it.
    """

    def __init__(
        self,
        arena: Arena,
        camera: CameraSpec,
        lidar: LidarSpec,
        lighting: Lighting = Lighting(),
        scan_threads: int = 1,
    ):
        if scan_threads < 1:
            raise ValueError(f"scan_threads must be at least 1, not {scan_threads}")
        self.arena, self.camera, self.lidar, self.lighting = arena, camera, lidar, lighting
        self.scan_threads = scan_threads
        self._client = pybullet.connect(pybullet.DIRECT)
        self._face_normals, self._face_offsets = wall_face_planes(arena.all_walls())
        tops = [0.0, *(wall.height for wall in arena.all_walls()), *(landmark.height for landmark in arena.landmarks)]
        self._eye_height = off_planes(camera.mount_height, tops)
        self._projection = pybullet.computeProjectionMatrixFOV(
            fov=camera.vfov_deg,
            aspect=camera.width / camera.height,
            nearVal=camera.near,
            farVal=camera.far,
            physicsClientId=self._client,
        )
        self._build()

    def __enter__(self) -> Simulator:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        if self._client is not None:
            pybullet.disconnect(self._client)
            self._client = None

    def render(self, x: float, y: float, theta: float) -> tuple[np.ndarray, np.ndarray]:
        """RGB (H, W, 3) uint8 and depth (H, W) float32 metres along the optical axis."""
        if _WATCHDOG.depth == 0:  # a render on its own is a run of one
            with self.rendering():
                return self.render(x, y, theta)
        _WATCHDOG.keep_alive()
        cam = self.camera
        eye_x, eye_y = self._off_face_planes(x, y)
        eye = [eye_x, eye_y, self._eye_height]
        target = [eye_x + math.cos(theta), eye_y + math.sin(theta), self._eye_height]
        view = pybullet.computeViewMatrix(eye, target, [0, 0, 1], physicsClientId=self._client)
        # pybullet's own white light unless a colour is given (a perturbation's).
        colour = {} if self.lighting.colour is None else {"lightColor": list(self.lighting.colour)}
        _, _, rgba, depth_buffer, _ = pybullet.getCameraImage(
            cam.width,
            cam.height,
            viewMatrix=view,
            projectionMatrix=self._projection,
            renderer=pybullet.ER_TINY_RENDERER,
            shadow=int(self.lighting.shadows),
            lightDirection=list(self.lighting.direction),
            flags=pybullet.ER_NO_SEGMENTATION_MASK,
            physicsClientId=self._client,
            **colour,
        )
        # OpenCV drops the alpha channel several times faster than a numpy copy of the slice.
        rgb = cv2.cvtColor(np.asarray(rgba, dtype=np.uint8).reshape(cam.height, cam.width, 4), cv2.COLOR_RGBA2RGB)
        depth_buffer = np.asarray(depth_buffer, dtype=np.float64).reshape(cam.height, cam.width)
        depth = cam.far * cam.near / (cam.far - (cam.far - cam.near) * depth_buffer)
        return rgb, depth.astype(np.float32)

    def rendering(self) -> AbstractContextManager[None]:
        """A run of renders under one watchdog, disarmed when the run ends, so that the
        caller's work between runs is not timed."""
        return _WATCHDOG.run()

    def _face_planes_holding(self, x: float, y: float) -> np.ndarray:
        distance = self._face_normals @ np.array([x, y]) - self._face_offsets
        return np.flatnonzero(np.abs(distance) < FACE_PLANE_TOLERANCE_M)

    def _off_face_planes(self, x: float, y: float) -> tuple[float, float]:
        """The eye's position, moved EYE_NUDGE_M along the normal of each face whose plane
        it lies in (two at a box's corner)."""
        for _ in range(3):
            holding = self._face_planes_holding(x, y)
            if not len(holding):
                return x, y
            nx, ny = self._face_normals[holding[0]]
            x, y = x + EYE_NUDGE_M * float(nx), y + EYE_NUDGE_M * float(ny)
        raise ValueError(f"the camera near ({x}, {y}) stays in a wall face's plane when moved off it")

    def scan(self, x: float, y: float) -> np.ndarray:
        """LiDAR ranges (metres) of every beam; max_range where a beam hits nothing."""
        lid = self.lidar
        directions = np.column_stack([np.cos(lid.angles()), np.sin(lid.angles())])
        origin = np.array([x, y])
        starts = origin + lid.min_range * directions
        ends = origin + lid.max_range * directions
        z = np.full((lid.beams, 1), lid.mount_height)
        hits = pybullet.rayTestBatch(
            np.hstack([starts, z]).tolist(),
            np.hstack([ends, z]).tolist(),
            numThreads=self.scan_threads,
            physicsClientId=self._client,
        )
        fractions = np.array([1.0 if h[0] < 0 else h[2] for h in hits])
        return lid.min_range + fractions * (lid.max_range - lid.min_range)

    def _build(self) -> None:
        arena = self.arena
        for wall in arena.all_walls():
            self._add_wall(wall)
        for lm in arena.landmarks:
            collision = pybullet.createCollisionShape(
                pybullet.GEOM_CYLINDER, radius=lm.radius, height=lm.height, physicsClientId=self._client
            )
            visual = pybullet.createVisualShape(
                pybullet.GEOM_CYLINDER,
                radius=lm.radius,
                length=lm.height,
                rgbaColor=list(lm.rgba),
                physicsClientId=self._client,
            )
            pybullet.createMultiBody(0, collision, visual, [*lm.position, lm.height / 2], physicsClientId=self._client)
        self._add_floor()

    def _add_wall(self, wall: Wall) -> None:
        half = [wall.length / 2, wall.thickness / 2, wall.height / 2]
        collision = pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half, physicsClientId=self._client)
        visual = pybullet.createVisualShape(
            pybullet.GEOM_BOX, halfExtents=half, rgbaColor=list(wall.rgba), physicsClientId=self._client
        )
        orientation = pybullet.getQuaternionFromEuler([0, 0, wall.yaw])
        pybullet.createMultiBody(
            0,
            collision,
            visual,
            [*wall.midpoint, wall.height / 2],
            orientation,
            physicsClientId=self._client,
        )

    def _add_floor(self) -> None:
        floor = self.arena.floor
        size = 2 * self.arena.perimeter.circumradius + 1.0
        half = [size / 2, size / 2, FLOOR_THICKNESS / 2]
        visual = pybullet.createVisualShape(
            pybullet.GEOM_BOX,
            halfExtents=half,
            rgbaColor=[1, 1, 1, 1] if floor.texture else list(floor.rgba),
            physicsClientId=self._client,
        )
        body = pybullet.createMultiBody(0, -1, visual, [0, 0, -FLOOR_THICKNESS / 2], physicsClientId=self._client)
        if floor.texture is not None:
            # pybullet reads the file when it loads it, so the folder goes at once: a process
            # killed later (a watchdog's exit, SIGKILL) leaves nothing in the temporary folder.
            with tempfile.TemporaryDirectory(prefix="vpce-texture-") as folder:
                path = Path(folder) / "floor.png"
                image = floor_texture(floor.rgba, floor.texture, size)
                cv2.imwrite(str(path), cv2.cvtColor(image, cv2.COLOR_RGB2BGR))
                texture = pybullet.loadTexture(str(path), physicsClientId=self._client)
            pybullet.changeVisualShape(body, -1, textureUniqueId=texture, physicsClientId=self._client)


def off_planes(height: float, plane_heights: list[float]) -> float:
    """The camera's height, moved EYE_NUDGE_M up where a wall's, a landmark's or the floor's
    top lies at it."""
    on = any(abs(height - plane) < FACE_PLANE_TOLERANCE_M for plane in plane_heights)
    return height + EYE_NUDGE_M if on else height


def wall_face_planes(walls: Iterable[Wall]) -> tuple[np.ndarray, np.ndarray]:
    """The planes of every wall box's four upright faces, as unit normals (F, 2) and
    offsets (F,) in the top view: a point p lies in face f where normals[f] . p = offsets[f]."""
    normals, offsets = [], []
    for wall in walls:
        start, end = np.asarray(wall.start, float), np.asarray(wall.end, float)
        along = (end - start) / np.linalg.norm(end - start)
        across = np.array([-along[1], along[0]])
        side = across @ (start + end) / 2
        normals += [along, along, across, across]
        offsets += [along @ start, along @ end, side + wall.thickness / 2, side - wall.thickness / 2]
    return np.array(normals).reshape(-1, 2), np.array(offsets)


def floor_texture(rgba, texture, size_m: float) -> np.ndarray:
    """A seeded checkerboard with pixel noise, so the floor's look changes with distance."""
    coords = (np.arange(TEXTURE_PIXELS) + 0.5) * size_m / TEXTURE_PIXELS
    tiles = (
        np.floor(coords / texture.tile).astype(int)[:, None] + np.floor(coords / texture.tile).astype(int)[None, :]
    ) % 2
    shade = 1.0 + texture.contrast * (tiles - 0.5)
    noise = np.random.default_rng(texture.seed).uniform(-1, 1, shade.shape) * texture.noise
    image = np.clip(np.asarray(rgba[:3])[None, None, :] * (shade + noise)[..., None], 0, 1)
    return (image * 255).round().astype(np.uint8)
