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
(_ERROR, traceback) after which the worker ends. An empty batch, or the end of its stdin,
ends it too. Batch i goes to worker i mod processes; a feeder thread per worker writes its
requests, so the parent never blocks writing to a worker that is itself blocked writing
an answer the parent has not read yet.
"""

from __future__ import annotations

import logging
import os
import pickle
import subprocess
import sys
import threading
import traceback
from collections.abc import Iterable, Iterator
from typing import TYPE_CHECKING, BinaryIO

import numpy as np

from vpce.io import encode_depth_png, encode_rgb_png

if TYPE_CHECKING:  # pybullet is imported in a worker only after its stdout is set aside
    from vpce.world.simulation import Simulator

log = logging.getLogger("vpce.world.render_workers")

_ERROR = "error"
# Each worker renders on one core: its BLAS, OpenMP and OpenCV pools stay at one thread.
_ONE_THREAD = {name: "1" for name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}


class RenderWorkers:
    """`processes` workers rendering one world; use as a context manager. Leaving it on an
    error (or when its consumer stops early) kills the workers; otherwise they end cleanly."""

    def __init__(self, world: tuple, processes: int):
        self._world = world
        self._workers: list[subprocess.Popen] = []
        self._feeders: list[threading.Thread] = []
        try:
            for _ in range(processes):
                self._workers.append(
                    subprocess.Popen(
                        [sys.executable, "-m", "vpce.world.render_workers"],
                        stdin=subprocess.PIPE,
                        stdout=subprocess.PIPE,
                        env=os.environ | _ONE_THREAD,
                    )
                )
        except BaseException:
            self._kill()
            raise

    def __enter__(self) -> RenderWorkers:
        return self

    def __exit__(self, kind, *_) -> None:
        if kind is not None:
            self._kill()
            return
        for feeder in self._feeders:
            feeder.join()
        for worker in self._workers:
            worker.stdout.close()
            try:
                worker.wait(timeout=60)
            except subprocess.TimeoutExpired:
                worker.kill()
                worker.wait()

    def render(self, batches: list[np.ndarray]) -> Iterator[tuple[list[bytes], list[bytes]]]:
        """The encoded images of each batch of (x, y, theta) rows, in order."""
        processes = len(self._workers)
        ends = np.cumsum([len(batch) for batch in batches])
        images = [(end - len(batch), end - 1) for batch, end in zip(batches, ends, strict=True)]
        for number, worker in enumerate(self._workers):
            own = range(number, len(batches), processes)
            requests = [self._world] + [batches[index] for index in own] + [np.empty((0, 3))]
            ranges = [None] + [(number, *images[index]) for index in own] + [None]
            feeder = threading.Thread(target=_feed, args=(worker.stdin, requests, ranges), daemon=True)
            feeder.start()
            self._feeders.append(feeder)
        for index in range(len(batches)):
            number = index % processes
            answer = _receive(self._workers[number], number, index, images[index])
            if answer[0] == _ERROR:
                raise RuntimeError(f"render worker {number} failed on batch {index}:\n{answer[1]}")
            yield answer

    def _kill(self) -> None:
        for worker in self._workers:
            worker.kill()
        for worker in self._workers:
            worker.wait()
            for stream in (worker.stdin, worker.stdout):
                try:
                    stream.close()
                except OSError:
                    pass  # a request half-written to a killed worker


def _feed(stream: BinaryIO, requests: list, ranges: list) -> None:
    """Write a worker's requests in order; a worker that ended stops its feeder quietly (the
    reader reports it)."""
    try:
        for request, images in zip(requests, ranges, strict=True):
            if images is not None:
                log.info("render worker %d: images %d-%d queued", *images)
            pickle.dump(request, stream, protocol=pickle.HIGHEST_PROTOCOL)
            stream.flush()
        stream.close()
    except (BrokenPipeError, OSError, ValueError):
        pass


def _receive(worker: subprocess.Popen, number: int, index: int, images: tuple[int, int]):
    try:
        return pickle.load(worker.stdout)
    except (EOFError, pickle.UnpicklingError, OSError) as error:
        code = worker.wait()
        raise RuntimeError(
            f"render worker {number} ended (exit code {code}) before answering batch {index}, images "
            f"{images[0]}-{images[1]} ({type(error).__name__}; its traceback is in the job's messages)"
        ) from None


def encoded_images(simulator: Simulator, poses: Iterable) -> tuple[list[bytes], list[bytes]]:
    """One batch of (x, y, theta) rendered in this process and PNG-encoded (RGB, depth): a
    worker's loop, and that of a job that renders alone."""
    rgb_png, depth_png = [], []
    with simulator.rendering():
        for x, y, theta in poses:
            rgb, depth = simulator.render(float(x), float(y), float(theta))
            rgb_png.append(encode_rgb_png(rgb))
            depth_png.append(encode_depth_png(depth))
    return rgb_png, depth_png


def _serve(requests: BinaryIO, answers: BinaryIO) -> None:
    import cv2

    from vpce.world.simulation import Simulator

    cv2.setNumThreads(1)
    try:
        arena, camera, lidar, lighting = pickle.load(requests)
        with Simulator(arena, camera, lidar, lighting) as simulator:
            while len(poses := pickle.load(requests)):
                try:
                    answer = encoded_images(simulator, poses)
                except Exception:
                    answer = (_ERROR, traceback.format_exc())
                pickle.dump(answer, answers, protocol=pickle.HIGHEST_PROTOCOL)
                answers.flush()
                if answer[0] == _ERROR:
                    return
    except (EOFError, BrokenPipeError):
        return  # the parent ended the run early: nothing to report


if __name__ == "__main__":
    # The answers keep the pipe; anything else written to stdout (pybullet prints its build
    # time on import) goes to stderr, where the parent job's messages go.
    answers = os.fdopen(os.dup(sys.stdout.fileno()), "wb")
    os.dup2(sys.stderr.fileno(), sys.stdout.fileno())
    _serve(sys.stdin.buffer, answers)
