"""Rendering a walk's poses in parallel: worker processes, each with its own pybullet world.

Exploration needs the LiDAR in order; rendering the stops afterwards does not, so a job
given several cores hands batches of poses to that many workers and reads the encoded
images back in order. The images are the ones a single process renders (the renderer is
deterministic; tests/test_simulation.py compares the bytes).

A worker is `python -m vpce.world.render_workers`, not a multiprocessing child: `fork`
deadlocked with pybullet and OpenCV already loaded in the parent, and `spawn` would rerun
the Snakemake script that is the parent's `__main__`. The protocol is pickles on the
worker's stdin and stdout: first the world (arena, camera, LiDAR, lighting), then one
array of (x, y, theta) rows per batch, answered by (rgb PNGs, depth PNGs), or by
("error", traceback) after which the worker ends. An empty batch ends it too.
"""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
import traceback
from collections.abc import Iterator
from typing import BinaryIO

import numpy as np

ERROR = "error"


class RenderWorkers:
    """`processes` workers rendering one world; use as a context manager."""

    def __init__(self, world: tuple, processes: int):
        self._workers = [
            subprocess.Popen(
                [sys.executable, "-m", "vpce.world.render_workers"], stdin=subprocess.PIPE, stdout=subprocess.PIPE
            )
            for _ in range(processes)
        ]
        for worker in self._workers:
            _send(worker.stdin, world)

    def __enter__(self) -> RenderWorkers:
        return self

    def __exit__(self, *exc) -> None:
        for worker in self._workers:
            try:
                _send(worker.stdin, np.empty((0, 3)))
                worker.stdin.close()
            except (BrokenPipeError, OSError):
                pass
        for worker in self._workers:
            if worker.wait(timeout=60) is None:
                worker.kill()

    def render(self, batches: list[np.ndarray]) -> Iterator[tuple[list[bytes], list[bytes]]]:
        """The encoded images of each batch of poses, in order; batch i goes to worker
        i mod processes, at most two batches ahead of the one being read."""
        processes = len(self._workers)
        for first in range(min(2 * processes, len(batches))):
            _send(self._workers[first % processes].stdin, batches[first])
        for index in range(len(batches)):
            worker = self._workers[index % processes]
            answer = _receive(worker.stdout, index)
            if answer[0] == ERROR:
                raise RuntimeError(f"render worker {index % processes} failed on batch {index}:\n{answer[1]}")
            ahead = index + 2 * processes
            if ahead < len(batches):
                _send(worker.stdin, batches[ahead])
            yield answer


def _send(stream: BinaryIO, value) -> None:
    pickle.dump(value, stream, protocol=pickle.HIGHEST_PROTOCOL)
    stream.flush()


def _receive(stream: BinaryIO, index: int):
    try:
        return pickle.load(stream)
    except EOFError:
        message = f"a render worker ended before batch {index} (its traceback is in the job's messages)"
        raise RuntimeError(message) from None


def _serve(requests: BinaryIO, answers: BinaryIO) -> None:
    from vpce.io import encode_depth_png, encode_rgb_png
    from vpce.world.simulation import Simulator

    arena, camera, lidar, lighting = pickle.load(requests)
    with Simulator(arena, camera, lidar, lighting) as simulator:
        while len(poses := pickle.load(requests)):
            try:
                rgb_png, depth_png = [], []
                with simulator.rendering():
                    for x, y, theta in poses:
                        rgb, depth = simulator.render(float(x), float(y), float(theta))
                        rgb_png.append(encode_rgb_png(rgb))
                        depth_png.append(encode_depth_png(depth))
                _send(answers, (rgb_png, depth_png))
            except Exception:
                _send(answers, (ERROR, traceback.format_exc()))
                return


if __name__ == "__main__":
    # The answers keep the pipe; anything else written to stdout (pybullet prints its build
    # time on import) goes to stderr, where the parent job's messages go.
    answers = os.fdopen(os.dup(sys.stdout.fileno()), "wb")
    os.dup2(sys.stderr.fileno(), sys.stdout.fileno())
    _serve(sys.stdin.buffer, answers)
