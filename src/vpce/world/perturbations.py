"""Real-world perturbations of what the robot sees (the paper's Future Work: "perceptual
noise, changes in lighting and occlusion, and imperfect actuation"), each with a strength.

Two kinds. An *image* perturbation changes a rendered or recorded RGB image (uint8, H x W x
3) and works on any source. A *render* perturbation changes the world or the pose and needs
the simulator: the light, the landmarks, or where the robot really is. Strength 0 is the
unperturbed image or world (tested), and strengths grow with the perturbation.
`PERTURBATIONS` says what each strength means. Randomness comes from the `rng` given
(a seeded stream per perturbation, drawn again at each strength), so a perturbed set is
reproducible.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import cv2
import numpy as np
import pandas as pd

from vpce.world.arena import Arena
from vpce.world.recordings import nearest_heading
from vpce.world.simulation import Lighting

IMAGE = "image"
RENDER = "render"
# The default light's elevation above the horizon, degrees: LOWERED_LIGHT lowers it by a strength.
DEFAULT_LIGHT_ELEVATION_DEG = math.degrees(math.atan2(Lighting().direction[2], math.hypot(*Lighting().direction[:2])))
# name -> (kind, what a strength is).
PERTURBATIONS = {
    "brightness": (IMAGE, "added to every pixel, as a share of full scale (255)"),
    "contrast": (IMAGE, "share of the contrast removed: each pixel moves toward the image mean by it"),
    "gaussian_noise": (IMAGE, "sd of added Gaussian noise per pixel and channel, as a share of full scale"),
    "shot_noise": (IMAGE, "photon (Poisson) noise: relative sd at full scale, i.e. 1 / sqrt(photons at 255)"),
    "blur": (IMAGE, "sd of a Gaussian blur, in pixels"),
    "occlusion": (IMAGE, "share of the image hidden by one mid-grey square at a seeded place"),
    "light_direction": (RENDER, "degrees the light direction is turned about the vertical axis"),
    "light_elevation": (
        RENDER,
        "degrees the light is lowered toward the horizon from its default elevation, no shadows "
        f"(`shadows` less this is the shadow map's doing); less than {DEFAULT_LIGHT_ELEVATION_DEG:.1f} deg",
    ),
    "shadows": (
        RENDER,
        "degrees the light is lowered toward the horizon from its default elevation, bodies casting "
        f"shadows (none at strength 0); less than the default elevation, {DEFAULT_LIGHT_ELEVATION_DEG:.1f} deg",
    ),
    "light_colour": (RENDER, "warm tint: share of the blue taken out of the white light (half of it of the green)"),
    "landmark_recoloured": (RENDER, "number of landmarks (seeded choice) painted the perimeter's colour"),
    "landmark_removed": (RENDER, "number of landmarks (seeded choice) removed"),
    "position_jitter": (RENDER, "sd of the position error, metres: the image is taken where the robot really is"),
    "heading_jitter": (RENDER, "sd of the heading error, degrees"),
}
# Perturbations whose strength is a share (of the contrast, of the image, of the blue): at most 1.
SHARES = ("contrast", "occlusion", "light_colour")
# Perturbations that lower the light by their strength (degrees): below the horizon is none.
LOWERED_LIGHT = ("light_elevation", "shadows")
GREY = 127.5


def kind_of(name: str) -> str:
    if name not in PERTURBATIONS:
        raise ValueError(f"unknown perturbation {name!r}; known: {sorted(PERTURBATIONS)}")
    return PERTURBATIONS[name][0]


def perturb_image(name: str, rgb: np.ndarray, strength: float, rng: np.random.Generator) -> np.ndarray:
    """One image perturbed (a new uint8 array); strength 0 returns an equal copy."""
    if kind_of(name) != IMAGE:
        raise ValueError(f"{name!r} changes the world, not the image: it needs the simulator")
    if strength < 0:
        raise ValueError(f"{name}: strength must be >= 0, got {strength}")
    if strength == 0:
        return rgb.copy()
    image = rgb.astype(np.float64)
    if name == "brightness":
        image = image + 255.0 * strength
    elif name == "contrast":
        image = image.mean() + (1.0 - min(strength, 1.0)) * (image - image.mean())
    elif name == "gaussian_noise":
        image = image + rng.normal(0.0, 255.0 * strength, size=image.shape)
    elif name == "shot_noise":
        photons_at_full_scale = 1.0 / strength**2
        image = rng.poisson(image / 255.0 * photons_at_full_scale) * (255.0 / photons_at_full_scale)
    elif name == "blur":
        image = cv2.GaussianBlur(image, (0, 0), sigmaX=strength, sigmaY=strength, borderType=cv2.BORDER_REFLECT)
    elif name == "occlusion":
        # The corner is the same share of the free range at every strength, so a larger
        # square covers a smaller one drawn from the same stream.
        height, width = image.shape[:2]
        side = min(round(math.sqrt(min(strength, 1.0) * height * width)), height, width)
        top_share, left_share = rng.random(2)
        top = min(int(top_share * (height - side + 1)), height - side)
        left = min(int(left_share * (width - side + 1)), width - side)
        image[top : top + side, left : left + side] = GREY
    return np.clip(np.rint(image), 0, 255).astype(np.uint8)


def lowered_light(direction: tuple[float, float, float], degrees: float) -> tuple[float, float, float]:
    """`direction` lowered toward the horizon by `degrees`, its azimuth and length kept."""
    x, y, z = direction
    horizontal, length = math.hypot(x, y), math.sqrt(x * x + y * y + z * z)
    elevation = math.atan2(z, horizontal) - math.radians(degrees)
    if not 0 < elevation < math.pi / 2:
        raise ValueError(f"lowering the light by {degrees} deg leaves it at or below the horizon")
    azimuth = math.atan2(y, x)
    return (
        length * math.cos(elevation) * math.cos(azimuth),
        length * math.cos(elevation) * math.sin(azimuth),
        length * math.sin(elevation),
    )


@dataclass(frozen=True)
class RenderSetting:
    """What a render perturbation changes: the arena, the light and the poses rendered."""

    arena: Arena
    lighting: Lighting
    poses: pd.DataFrame


def render_setting(
    name: str, strength: float, arena: Arena, poses: pd.DataFrame, collision_radius: float, rng: np.random.Generator
) -> RenderSetting:
    """The world and poses of a render perturbation at `strength` (strength 0: as they were).

    Pose jitter keeps the robot where it could be: an error that would take it within
    `collision_radius` of anything is halved until it does not (at most ten times, then
    dropped). The rendered pose is the true one: `x`, `y`, `theta` and `heading` of the
    returned poses say where the robot really was.
    """
    if kind_of(name) != RENDER:
        raise ValueError(f"{name!r} changes the image: use perturb_image")
    if strength < 0:
        raise ValueError(f"{name}: strength must be >= 0, got {strength}")
    lighting, poses = Lighting(), poses.copy()
    if name == "light_direction":
        x, y, z = lighting.direction
        turn = math.radians(strength)
        lighting = Lighting(
            direction=(x * math.cos(turn) - y * math.sin(turn), x * math.sin(turn) + y * math.cos(turn), z)
        )
    elif name in LOWERED_LIGHT and strength > 0:
        lighting = Lighting(direction=lowered_light(lighting.direction, strength), shadows=name == "shadows")
    elif name == "light_colour" and strength > 0:
        share = min(strength, 1.0)
        lighting = Lighting(colour=(1.0, 1.0 - share / 2, 1.0 - share))
    elif name in ("landmark_recoloured", "landmark_removed"):
        count = int(strength)
        if count != strength or count > len(arena.landmarks):
            raise ValueError(
                f"{name}: strength {strength} must be a whole number of landmarks, at most the "
                f"{len(arena.landmarks)} of arena {arena.name!r}"
            )
        chosen = set(rng.permutation(len(arena.landmarks))[:count].tolist())
        if name == "landmark_removed":
            landmarks = tuple(m for i, m in enumerate(arena.landmarks) if i not in chosen)
        else:
            grey = arena.perimeter.rgba
            landmarks = tuple(replace(m, rgba=grey) if i in chosen else m for i, m in enumerate(arena.landmarks))
        arena = replace(arena, landmarks=landmarks)
    elif name == "position_jitter":
        xy = poses[["x", "y"]].to_numpy(dtype=np.float64)
        offset = rng.normal(0.0, strength, size=xy.shape)
        for _ in range(10):
            blocked = arena.clearance_at(xy + offset) < collision_radius
            if not blocked.any():
                break
            offset[blocked] /= 2
        offset[arena.clearance_at(xy + offset) < collision_radius] = 0.0
        poses["x"], poses["y"] = xy[:, 0] + offset[:, 0], xy[:, 1] + offset[:, 1]
    elif name == "heading_jitter":
        theta = poses["theta"].to_numpy(dtype=np.float64) + np.radians(rng.normal(0.0, strength, size=len(poses)))
        poses["theta"] = np.mod(theta, 2 * math.pi)
        poses["heading"] = nearest_heading(poses["theta"].to_numpy())
    return RenderSetting(arena=arena, lighting=lighting, poses=poses)
