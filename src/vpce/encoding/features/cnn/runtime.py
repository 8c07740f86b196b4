"""Running the CNN fast and reproducibly on the machine at hand: bf16 where it is native,
ONNX Runtime for fp32 on the CPU, torch's thread pools, glibc's allocator, deterministic
cuDNN."""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import logging
import sys

import torch

log = logging.getLogger("vpce.features")


def _cpu_flags() -> set[str]:
    try:
        with open("/proc/cpuinfo", encoding="ascii", errors="replace") as f:
            for line in f:
                if line.startswith("flags"):
                    return set(line.split(":", 1)[1].split())
    except OSError:
        pass
    return set()


def bf16_supported(device: torch.device | str = "cpu") -> bool:
    """Whether bfloat16 autocast runs natively (fast) on ``device``."""
    device = torch.device(device)
    if device.type == "cuda":
        return bool(torch.cuda.is_available() and torch.cuda.is_bf16_supported())
    if device.type != "cpu" or not torch.backends.mkldnn.is_available():
        return False
    return bool({"amx_bf16", "avx512_bf16"} & _cpu_flags())


def resolve_precision(requested: str, device: torch.device) -> str:
    """``auto`` -> bf16 where native on ``device``, else fp32; a forced bf16 without native
    support is kept, with a warning (emulated and slow)."""
    native = bf16_supported(device)
    if requested == "auto":
        return "bf16" if native else "fp32"
    if requested == "bf16" and not native:
        log.warning("bf16 requested on %s without native bf16 support: emulated and slow", device)
    return requested


def resolve_runtime(requested: str, device: torch.device, precision: str) -> str:
    """``auto`` -> ONNX Runtime for fp32 on the CPU (about twice torch's eager speed there),
    torch for bf16 autocast and CUDA; a forced ``onnxruntime`` anywhere else is refused."""
    fp32_on_cpu = device.type == "cpu" and precision == "fp32"
    if requested == "auto":
        return "onnxruntime" if fp32_on_cpu else "torch"
    if requested == "onnxruntime" and not fp32_on_cpu:
        raise ValueError(
            f"option 'runtime' is 'onnxruntime', which runs fp32 on the CPU, but the CNN would run "
            f"{precision} on {device.type}: set 'precision' to fp32 and 'device' to cpu, or 'runtime' to torch"
        )
    return requested


def resolve_device(requested: str) -> torch.device:
    if requested == "cuda" and not torch.cuda.is_available():
        raise ValueError("option 'device' is 'cuda' but torch.cuda.is_available() is false")
    return torch.device("cuda" if requested == "cuda" or (requested == "auto" and torch.cuda.is_available()) else "cpu")


def set_threads(threads: int | None) -> None:
    if threads is None:
        return
    threads = int(threads)
    if threads < 1:
        raise ValueError(f"threads must be >= 1, got {threads}")
    if torch.get_num_threads() != threads:
        torch.set_num_threads(threads)
    if torch.get_num_interop_threads() != threads:
        try:
            torch.set_num_interop_threads(threads)
        except RuntimeError:  # only allowed once, before any inter-op parallel work
            log.debug("torch inter-op threads already fixed at %d", torch.get_num_interop_threads())


_MALLOC_TUNED: bool | None = None


def tune_cpu_allocator() -> bool:
    """Stop glibc malloc from returning large blocks to the OS after every use (once per process).

    CNN activations of a batch are tens of MB; by default glibc serves such blocks with
    ``mmap`` and unmaps them on ``free``, so every forward pass page-faults all its
    activation memory afresh (on the 2-core development machine about half of the CPU
    time, as system time). This sets ``M_MMAP_MAX = 0`` (no mmap-served blocks),
    ``M_TRIM_THRESHOLD = 1 GiB`` and ``M_TOP_PAD = 64 MiB`` with ``mallopt``: the process
    keeps and reuses its peak heap. It affects the whole process, which is why it is an
    option (``tune_malloc``). Returns whether the tuning is in effect (False off glibc).
    """
    global _MALLOC_TUNED
    if _MALLOC_TUNED is not None:
        return _MALLOC_TUNED
    _MALLOC_TUNED = False
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        mallopt = libc.mallopt
    except (OSError, AttributeError):  # not glibc (e.g. musl)
        return False
    mallopt.argtypes = [ctypes.c_int, ctypes.c_int]
    mallopt.restype = ctypes.c_int
    m_trim_threshold, m_top_pad, m_mmap_max = -1, -2, -4
    ok = mallopt(m_mmap_max, 0) == 1
    ok = mallopt(m_trim_threshold, 1 << 30) == 1 and ok
    ok = mallopt(m_top_pad, 64 << 20) == 1 and ok
    _MALLOC_TUNED = bool(ok)
    log.info("glibc malloc tuned for CNN inference (mmap off, trim threshold 1 GiB): %s", _MALLOC_TUNED)
    return _MALLOC_TUNED


def allocator_tuned() -> bool:
    """Whether `tune_cpu_allocator` has taken effect in this process."""
    return bool(_MALLOC_TUNED)


@contextlib.contextmanager
def flags_set(target, **values):
    """Set attributes of `target` (torch's backend flags) for the block, then restore them."""
    saved = {name: getattr(target, name) for name in values}
    for name, value in values.items():
        setattr(target, name, value)
    try:
        yield
    finally:
        for name, value in saved.items():
            setattr(target, name, value)


def deterministic_cudnn():
    """cuDNN with benchmarking off and deterministic algorithms; other flags untouched."""
    return flags_set(torch.backends.cudnn, benchmark=False, deterministic=True)


def no_tf32() -> contextlib.ExitStack:
    """Full float32 on CUDA: torch lets cuDNN convolutions (and may let matmuls) run in TF32,
    10-bit mantissas, unless told not to; `precision: fp32` is the reference mode."""
    stack = contextlib.ExitStack()
    stack.enter_context(flags_set(torch.backends.cudnn, allow_tf32=False))
    stack.enter_context(flags_set(torch.backends.cuda.matmul, allow_tf32=False))
    return stack


def inference_context(device: torch.device, precision: str) -> contextlib.ExitStack:
    """inference_mode, deterministic cuDNN on CUDA (in full float32 for fp32), bf16 autocast
    when `precision` is bf16."""
    stack = contextlib.ExitStack()
    stack.enter_context(torch.inference_mode())
    if device.type == "cuda":
        stack.enter_context(deterministic_cudnn())
        if precision == "fp32":
            stack.enter_context(no_tf32())
    if precision == "bf16":
        stack.enter_context(torch.autocast(device_type=device.type, dtype=torch.bfloat16))
    return stack
