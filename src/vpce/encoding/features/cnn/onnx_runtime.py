"""The CNN in ONNX Runtime: the same network and weights, about twice torch's eager fp32
speed on a CPU (EfficientNet-Lite0, 224 px, 2 threads: `benchmarks/bench_cnn_runtime.py`).

The network is exported in memory with torch's TorchScript-based exporter (`dynamo=False`:
no onnxscript, about 1.4 s at 224 px), so no model file is written or shipped. Its outputs
differ from torch's by rounding (up to 7e-5 on features of magnitude up to 6); they did not
change with 1 or 2 threads or with the batch size (tested), and may with the CPU type.
"""

from __future__ import annotations

import io
import warnings

import numpy as np
import torch
from torch import nn

OPSET = 17
INPUT, OUTPUT = "images", "features"


def export_onnx(model: nn.Module, input_size: int) -> bytes:
    """The ONNX graph of `model` (in eval mode) for NCHW float32 batches of any size."""
    example = torch.zeros(1, 3, input_size, input_size)
    buffer = io.BytesIO()
    with warnings.catch_warnings(), torch.no_grad():
        # The exporter says it is the legacy one and which constants it does not fold; a
        # tracer warning (a shape frozen into the graph, say the batch size) is an error.
        warnings.filterwarnings("ignore", message=".*legacy TorchScript-based ONNX export")
        warnings.filterwarnings("ignore", message=".*feature will be removed")
        warnings.filterwarnings("ignore", message="Constant folding")
        warnings.simplefilter("error", torch.jit.TracerWarning)
        torch.onnx.export(
            model,
            (example,),
            buffer,
            input_names=[INPUT],
            output_names=[OUTPUT],
            dynamic_axes={INPUT: {0: "batch"}, OUTPUT: {0: "batch"}},
            opset_version=OPSET,
            dynamo=False,
        )
    return buffer.getvalue()


def inference_session(graph: bytes, threads: int):
    """A CPU session on `threads` intra-op threads. Idle threads do not spin: a job's
    threads are what it asked for, and spinning would take CPU from the jobs beside it."""
    import onnxruntime

    options = onnxruntime.SessionOptions()
    options.intra_op_num_threads = threads
    options.inter_op_num_threads = 1
    options.execution_mode = onnxruntime.ExecutionMode.ORT_SEQUENTIAL
    options.graph_optimization_level = onnxruntime.GraphOptimizationLevel.ORT_ENABLE_ALL
    options.add_session_config_entry("session.intra_op.allow_spinning", "0")
    options.log_severity_level = 3  # errors only
    return onnxruntime.InferenceSession(graph, options, providers=["CPUExecutionProvider"])


def run(session, batch: torch.Tensor) -> np.ndarray:
    """Features of one preprocessed batch (any memory format), float32."""
    x = np.ascontiguousarray(batch.detach().cpu().numpy(), dtype=np.float32)
    return session.run([OUTPUT], {INPUT: x})[0]


def version() -> str:
    import onnxruntime

    return onnxruntime.__version__
