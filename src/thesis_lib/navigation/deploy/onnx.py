"""ONNX export, onnxruntime inference, FP16 emulation and latency of the DDPG actor (spec sec. 8.3, claim
C12).

The thesis (Ch. 1) deployed its trained actor "with TensorRT" on the robot; the engine, its precision
and the board are missing from the source (spec sec. 8.2, A16). The book's stand-in, spec sec. 8.3:

1. :func:`export_actor` writes the actor, in eval mode, to ONNX opset 17 with the three thesis inputs
   of sec. 5.2.4 as separate tensors, ``laser[?, 16]``, ``inv_dist[?, 1]`` and ``heading[?, 1]``, and
   one output ``cmd[?, 2]`` (v in (0, 1), omega in (-1, 1)), with a dynamic batch axis. Every
   ``Gemm -> BatchNormalization`` pair of the graph is folded into the ``Gemm`` (inference-mode BN is
   an affine map per channel), which is what TensorRT does at engine build;
2. :class:`OnnxPolicy` runs the file with onnxruntime's ``CPUExecutionProvider`` on one intra-op thread,
   the stand-in inference engine;
3. :func:`parity` is the max absolute action difference between torch and ONNX (C12: < 1e-5), on
   random states or on states the policy visits (:func:`collect_states`);
4. :func:`fp16_rounded` emulates TensorRT's FP16 mode by rounding every weight and BN statistic to
   float16 and back (optionally running the activations in half precision too);
5. :func:`latency` and :func:`latency_suite` measure p50/p95/p99 of single-state calls for torch eager,
   TorchScript (``torch.jit.trace``) and onnxruntime, to set against the 200 ms control period.

The observation is the flat 18-vector of spec sec. 3.2, split as ``[0:16]`` (ranges / 5 m),
``[16:17]`` (1/d) and ``[17:18]`` (heading / pi) before it enters the network.
"""

from __future__ import annotations

import contextlib
import copy
import tempfile
import time
import warnings
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import onnx
import onnxruntime as ort
import torch
from onnx import numpy_helper
from torch import nn

torch.set_num_threads(1)

N_LASER: int = 16
OBS_DIM: int = 18
INPUT_NAMES: tuple[str, str, str] = ("laser", "inv_dist", "heading")
OUTPUT_NAME: str = "cmd"
ENGINES: tuple[str, ...] = ("torch_eager", "torchscript", "onnxruntime")

Policy = Callable[[np.ndarray], np.ndarray]


# --- observation plumbing -----------------------------------------------------------------------------


def split_observation(obs: np.ndarray | torch.Tensor) -> tuple[Any, Any, Any]:
    """Split a batch of 18-vectors into the actor's three inputs (spec sec. 3.2, thesis sec. 5.2.4).

    Parameters
    ----------
    obs
        Array or tensor of shape ``[B, 18]`` or ``[18]``.

    Returns
    -------
    tuple
        ``(laser [B, 16], inv_dist [B, 1], heading [B, 1])``, of the input's type, float32.

    Raises
    ------
    ValueError
        If the last axis is not 18 long or the rank is not 1 or 2.
    """
    if isinstance(obs, torch.Tensor):
        tensor = obs.to(torch.float32)
        if tensor.ndim == 1:
            tensor = tensor.unsqueeze(0)
        _check_obs_shape(tuple(tensor.shape))
        return tensor[:, :N_LASER], tensor[:, N_LASER : N_LASER + 1], tensor[:, N_LASER + 1 : OBS_DIM]
    array = np.asarray(obs, dtype=np.float32)
    if array.ndim == 1:
        array = array[None, :]
    _check_obs_shape(array.shape)
    return (
        np.ascontiguousarray(array[:, :N_LASER]),
        np.ascontiguousarray(array[:, N_LASER : N_LASER + 1]),
        np.ascontiguousarray(array[:, N_LASER + 1 : OBS_DIM]),
    )


def _check_obs_shape(shape: tuple[int, ...]) -> None:
    if len(shape) != 2 or shape[1] != OBS_DIM:
        raise ValueError(
            f"obs must have shape [B, {OBS_DIM}] or [{OBS_DIM}] (spec sec. 3.2), got {list(shape)}"
        )


@contextlib.contextmanager
def _eval_mode(module: nn.Module) -> Iterator[nn.Module]:
    """Put ``module`` in eval mode for the block and restore its previous mode afterwards."""
    was_training = module.training
    module.eval()
    try:
        yield module
    finally:
        module.train(was_training)


class TorchPolicy:
    """A torch actor (eager or TorchScript) as a numpy policy ``obs [B, 18] -> actions [B, 2]``.

    The module is put in eval mode (and left there) and called under ``torch.inference_mode`` (spec
    A14: BN uses its moving statistics when acting). A 1-D observation gives a 1-D action.

    Parameters
    ----------
    module
        Anything with ``forward(laser [B, 16], inv_dist [B, 1], heading [B, 1]) -> [B, 2]``.
    """

    def __init__(self, module: nn.Module | torch.jit.ScriptModule) -> None:
        self.module = module
        self.module.eval()

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        return _torch_actions(self.module, obs)


def _torch_actions(module: nn.Module | torch.jit.ScriptModule, obs: np.ndarray) -> np.ndarray:
    """Run ``module`` on numpy observations in its current mode; 1-D in gives 1-D out."""
    single = np.ndim(obs) == 1
    laser, inv_dist, heading = split_observation(np.asarray(obs))
    with torch.inference_mode():
        out = module(torch.from_numpy(laser), torch.from_numpy(inv_dist), torch.from_numpy(heading))
    actions = out.detach().to(torch.float32).numpy()
    return actions[0] if single else actions


# --- export and onnxruntime -----------------------------------------------------------------------------


def export_actor(actor: nn.Module, path: str | Path, *, opset: int = 17, fold_batchnorm: bool = True) -> Path:
    """Export the actor, in eval mode, to an ONNX file (spec sec. 8.3, "Export").

    Parameters
    ----------
    actor
        The DDPG actor of spec sec. 5.1: ``forward(laser, inv_dist, heading) -> [B, 2]``. Its train/eval
        mode is restored after the export.
    path
        Output ``.onnx`` file; parent folders are created.
    opset
        ONNX opset, REC 17 (spec sec. 8.3); at least 13.
    fold_batchnorm
        Fold every ``Gemm -> BatchNormalization`` pair of the graph into the ``Gemm`` ("BN folds at
        export", spec sec. 8.3). ``False`` keeps the inference-mode BN nodes.

    Returns
    -------
    Path
        The written file, checked with ``onnx.checker.check_model``. Its metadata records the opset
        (``opset``) and how many BN nodes were folded (``folded_batchnorm``).

    Raises
    ------
    ValueError
        If ``opset`` is not an integer >= 13.
    """
    if not isinstance(opset, int) or isinstance(opset, bool) or opset < 13:
        raise ValueError(f"opset must be an integer >= 13 (REC 17, spec sec. 8.3), got {opset!r}")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    example = (torch.zeros(1, N_LASER), torch.ones(1, 1), torch.zeros(1, 1))
    batch = {0: "batch"}
    with _eval_mode(actor), warnings.catch_warnings():
        # The torch.export-based exporter needs onnxscript, which the project does not ship; the
        # TorchScript-based one handles this static graph and only warns that it is the legacy path.
        warnings.simplefilter("ignore", DeprecationWarning)
        warnings.simplefilter("ignore", FutureWarning)
        torch.onnx.export(
            actor,
            example,
            str(path),
            dynamo=False,
            input_names=list(INPUT_NAMES),
            output_names=[OUTPUT_NAME],
            opset_version=opset,
            do_constant_folding=True,
            dynamic_axes={name: batch for name in (*INPUT_NAMES, OUTPUT_NAME)},
        )
    model = onnx.load(str(path))
    folded = _fold_gemm_batchnorm(model) if fold_batchnorm else 0
    for key, value in (
        ("opset", str(opset)),
        ("folded_batchnorm", str(folded)),
        ("source", "thesis_lib.navigation.deploy.onnx.export_actor (spec sec. 8.3)"),
    ):
        entry = model.metadata_props.add()
        entry.key, entry.value = key, value
    onnx.checker.check_model(model, full_check=True)
    onnx.save(model, str(path))
    return path


def _fold_gemm_batchnorm(model: onnx.ModelProto) -> int:
    """Fold inference-mode ``BatchNormalization`` nodes into the ``Gemm`` that feeds them, in place.

    ``BN(x W^T + b) = x (s W)^T + s (b - mean) + beta`` with ``s = gamma / sqrt(var + eps)`` per output
    channel. Only pairs whose ``Gemm`` output feeds nothing but the BN, with constant weights, bias,
    ``alpha = beta = 1`` and ``transA = 0``, are folded. Returns the number of folded BN nodes.
    """
    graph = model.graph
    inits = {init.name: init for init in graph.initializer}
    consumers: dict[str, list[onnx.NodeProto]] = {}
    for node in graph.node:
        for name in node.input:
            consumers.setdefault(name, []).append(node)
    graph_outputs = {out.name for out in graph.output}
    producer = {out: node for node in graph.node for out in node.output}

    def attr(node: onnx.NodeProto, name: str, default: Any) -> Any:
        for item in node.attribute:
            if item.name == name:
                return onnx.helper.get_attribute_value(item)
        return default

    def constant(name: str) -> str:
        # the exporter shares identical initializers (e.g. BN gammas of 1) through Identity nodes
        while name not in inits and name in producer and producer[name].op_type == "Identity":
            name = producer[name].input[0]
        return name

    folded, remove = 0, []
    for bn in list(graph.node):
        if bn.op_type != "BatchNormalization" or len(bn.output) != 1 or attr(bn, "training_mode", 0):
            continue
        gemm = producer.get(bn.input[0])
        if (
            gemm is None
            or gemm.op_type != "Gemm"
            or len(gemm.input) < 3
            or bn.input[0] in graph_outputs
            or len(consumers.get(bn.input[0], [])) != 1
            or attr(gemm, "transA", 0)
            or attr(gemm, "alpha", 1.0) != 1.0
            or attr(gemm, "beta", 1.0) != 1.0
        ):
            continue
        names = [constant(name) for name in (gemm.input[1], gemm.input[2], *bn.input[1:5])]
        if not all(name in inits for name in names):
            continue
        weight, bias, gamma, beta, mean, var = (
            numpy_helper.to_array(inits[n]).astype(np.float64) for n in names
        )
        scale = gamma / np.sqrt(var + float(attr(bn, "epsilon", 1e-5)))
        trans_b = attr(gemm, "transB", 0)
        weight = weight * (scale[:, None] if trans_b else scale[None, :])
        bias = np.broadcast_to(bias, scale.shape) * scale + (beta - mean * scale)
        w_name, b_name = f"{gemm.name or gemm.output[0]}_bnfold_W", f"{gemm.name or gemm.output[0]}_bnfold_b"
        graph.initializer.extend(
            [
                numpy_helper.from_array(weight.astype(np.float32), w_name),
                numpy_helper.from_array(bias.astype(np.float32), b_name),
            ]
        )
        gemm.input[1], gemm.input[2] = w_name, b_name
        gemm.output[0] = bn.output[0]
        remove.append(bn)
        folded += 1
    for node in remove:
        graph.node.remove(node)
    while True:  # drop Identity nodes and initializers that nothing reads any more
        used = {name for node in graph.node for name in node.input} | graph_outputs
        dead = [node for node in graph.node if node.op_type == "Identity" and node.output[0] not in used]
        if not dead:
            break
        for node in dead:
            graph.node.remove(node)
    for init in list(graph.initializer):
        if init.name not in used:
            graph.initializer.remove(init)
    return folded


def onnx_summary(path: str | Path) -> dict[str, Any]:
    """Operator counts, inputs, outputs and metadata of an exported actor (for the book's tables)."""
    model = onnx.load(str(path))
    ops: dict[str, int] = {}
    for node in model.graph.node:
        ops[node.op_type] = ops.get(node.op_type, 0) + 1

    def dims(value: onnx.ValueInfoProto) -> list[int | str]:
        return [d.dim_param or d.dim_value for d in value.type.tensor_type.shape.dim]

    return {
        "ops": ops,
        "inputs": {v.name: dims(v) for v in model.graph.input},
        "outputs": {v.name: dims(v) for v in model.graph.output},
        "opset": max(o.version for o in model.opset_import if o.domain in ("", "ai.onnx")),
        "metadata": {p.key: p.value for p in model.metadata_props},
        "parameters": int(sum(np.prod(i.dims) for i in model.graph.initializer)),
    }


class OnnxPolicy:
    """An exported actor run by onnxruntime: ``obs [B, 18] -> actions [B, 2]`` (spec sec. 8.3).

    The session uses the ``CPUExecutionProvider`` with one intra-op and one inter-op thread (the
    project's single-thread rule) and all graph optimisations. A 1-D observation gives a 1-D action.

    Parameters
    ----------
    path
        A file written by :func:`export_actor` (inputs ``laser``, ``inv_dist``, ``heading``, output ``cmd``).

    Raises
    ------
    ValueError
        If ``path`` is not a file, or the file does not have the three named inputs and the ``cmd``
        output.
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        if not self.path.is_file():
            what = "a directory" if self.path.is_dir() else "missing"
            raise ValueError(f"OnnxPolicy needs an .onnx file written by export_actor; {self.path} is {what}")
        options = ort.SessionOptions()
        options.intra_op_num_threads = 1
        options.inter_op_num_threads = 1
        options.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
        options.graph_optimization_level = ort.GraphOptimizationLevel.ORT_ENABLE_ALL
        options.log_severity_level = 3
        self.session = ort.InferenceSession(
            str(self.path), sess_options=options, providers=["CPUExecutionProvider"]
        )
        inputs = tuple(i.name for i in self.session.get_inputs())
        outputs = tuple(o.name for o in self.session.get_outputs())
        if sorted(inputs) != sorted(INPUT_NAMES) or outputs != (OUTPUT_NAME,):
            raise ValueError(
                f"path must be an actor exported with inputs {INPUT_NAMES} and output "
                f"({OUTPUT_NAME!r},), got inputs {inputs} and outputs {outputs}"
            )

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        single = np.ndim(obs) == 1
        laser, inv_dist, heading = split_observation(np.asarray(obs))
        (actions,) = self.session.run(
            [OUTPUT_NAME], {"laser": laser, "inv_dist": inv_dist, "heading": heading}
        )
        return actions[0] if single else actions


def parity(actor: nn.Module, onnx_policy: Policy, states: np.ndarray, *, reference: str = "float32") -> float:
    """Max absolute action difference between the torch actor (eval mode) and ``onnx_policy``.

    Parameters
    ----------
    actor
        The torch actor; evaluated in eval mode, its mode is restored afterwards.
    onnx_policy
        Usually an :class:`OnnxPolicy`; any ``obs [B, 18] -> [B, 2]`` callable works.
    states
        Observations ``[B, 18]`` (spec sec. 8.3 uses 10k random and 10k on-policy states).
    reference
        ``"float32"``: the actor as it runs in torch (the C12 check); ``"float64"``: a float64 copy of
        the actor, the exact function. Against float64, torch's own float32 actor has an error of the
        same order (:func:`float32_noise_floor`): that is the scale on which to read a parity number.

    Returns
    -------
    float
        ``max |a_ref - a_onnx|`` over states and both action components (C12 asks for < 1e-5).

    Raises
    ------
    ValueError
        If ``reference`` is not ``"float32"`` or ``"float64"``, or ``states`` is not ``[B, 18]``.
    """
    if reference not in ("float32", "float64"):
        raise ValueError(f"reference must be one of ('float32', 'float64'), got {reference!r}")
    states = np.asarray(states, dtype=np.float32)
    _check_obs_shape(states.shape)
    expected = _reference_actions(actor, states, reference)
    return float(np.max(np.abs(expected - np.asarray(onnx_policy(states), dtype=np.float64))))


def _reference_actions(actor: nn.Module, states: np.ndarray, reference: str) -> np.ndarray:
    if reference == "float32":
        with _eval_mode(actor):
            return _torch_actions(actor, states).astype(np.float64)
    exact = copy.deepcopy(actor).eval().double()
    inputs = [torch.from_numpy(x).double() for x in split_observation(states)]
    with torch.inference_mode():
        return exact(*inputs).numpy()


def float32_noise_floor(actor: nn.Module, states: np.ndarray) -> float:
    """Max absolute action difference between the float32 torch actor and its float64 copy.

    The rounding error torch itself makes; a float32 engine (onnxruntime, TensorRT FP32) that sums in
    another order differs from torch by up to about twice this.
    """
    states = np.asarray(states, dtype=np.float32)
    _check_obs_shape(states.shape)
    return float(
        np.max(
            np.abs(
                _reference_actions(actor, states, "float32") - _reference_actions(actor, states, "float64")
            )
        )
    )


def collect_states(env: Any, policy: Policy, n_states: int, *, seed: int = 0) -> np.ndarray:
    """The first ``n_states`` observations of ``policy`` acting in ``env`` (the "on-policy states" of sec.
    8.3).

    Episodes run back to back: the env is reset with ``seed`` once, and without a seed after each end
    (a thesis-mode env then moves only the target after a goal, sec. 5.2.3).

    Parameters
    ----------
    env
        A gymnasium env with 18-D observations, e.g. ``MaplessNavEnv``.
    policy
        ``obs [B, 18] -> actions [B, 2]``.
    n_states
        How many observations to return, >= 1.
    seed
        Seed of the first reset.

    Returns
    -------
    np.ndarray
        ``float32[n_states, 18]``.
    """
    if not isinstance(n_states, (int, np.integer)) or n_states < 1:
        raise ValueError(f"n_states must be an integer >= 1, got {n_states!r}")
    obs, _ = env.reset(seed=seed)
    states = np.empty((n_states, OBS_DIM), dtype=np.float32)
    for i in range(n_states):
        states[i] = obs
        action = np.asarray(policy(np.asarray(obs, dtype=np.float32)[None, :])).reshape(-1)
        obs, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            obs, _ = env.reset()
    return states


# --- TensorRT FP16 emulation --------------------------------------------------------------------------


class _HalfActivations(nn.Module):
    """Runs a module in float16 (weights and activations) behind a float32 interface."""

    def __init__(self, module: nn.Module) -> None:
        super().__init__()
        self.inner = module.half()

    def forward(self, laser: torch.Tensor, inv_dist: torch.Tensor, heading: torch.Tensor) -> torch.Tensor:
        return self.inner(laser.half(), inv_dist.half(), heading.half()).float()


def fp16_rounded(actor: nn.Module, *, activations: bool = False) -> nn.Module:
    """A copy of the actor with every weight and BN statistic rounded to float16 (spec sec. 8.3, C12).

    TensorRT is not available; its FP16 mode is emulated by storing every floating-point parameter and
    buffer (BN ``running_mean``/``running_var`` included) at float16 precision, then computing in
    float32. The original actor is not changed.

    Parameters
    ----------
    actor
        The trained actor.
    activations
        ``True`` also runs the activations in float16 (torch ``half`` on CPU), the stricter reading of
        "optionally, activations" in spec sec. 8.3; the result is then a wrapper module with the same
        ``forward`` signature, returning float32.

    Returns
    -------
    nn.Module
        A deep copy in eval mode (the Actor class itself when ``activations=False``).
    """
    rounded = copy.deepcopy(actor).eval()
    with torch.no_grad():
        for tensor in (*rounded.parameters(), *rounded.buffers()):
            if tensor.is_floating_point():
                tensor.copy_(tensor.to(torch.float16).to(tensor.dtype))
    return _HalfActivations(rounded).eval() if activations else rounded


def action_deviation(actor: nn.Module, other: nn.Module | Policy, states: np.ndarray) -> dict[str, float]:
    """Max and mean absolute action difference of ``other`` from ``actor`` on ``states`` (C12).

    Returns
    -------
    dict
        ``{"max": ..., "mean": ..., "max_v": ..., "max_omega": ...}``.
    """
    states = np.asarray(states, dtype=np.float32)
    _check_obs_shape(states.shape)
    with _eval_mode(actor):
        reference = _torch_actions(actor, states).astype(np.float64)
    if isinstance(other, nn.Module):
        with _eval_mode(other):
            candidate = _torch_actions(other, states)
    else:
        candidate = other(states)
    delta = np.abs(reference - np.asarray(candidate, dtype=np.float64))
    return {
        "max": float(delta.max()),
        "mean": float(delta.mean()),
        "max_v": float(delta[:, 0].max()),
        "max_omega": float(delta[:, 1].max()),
    }


# --- latency ------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class LatencyStats:
    """Percentiles of single-state call times, in milliseconds (spec sec. 8.3, "Latency")."""

    p50_ms: float
    p95_ms: float
    p99_ms: float
    mean_ms: float
    max_ms: float
    n_calls: int

    def as_dict(self) -> dict[str, float]:
        """The fields as a plain dict."""
        return {
            "p50_ms": self.p50_ms,
            "p95_ms": self.p95_ms,
            "p99_ms": self.p99_ms,
            "mean_ms": self.mean_ms,
            "max_ms": self.max_ms,
            "n_calls": self.n_calls,
        }


def time_calls(fn: Policy, states: np.ndarray, *, n_calls: int, warmup: int) -> np.ndarray:
    """Wall-clock milliseconds of ``n_calls`` single-state calls ``fn(states[i:i+1])`` (cycling through
    ``states`` in order, after ``warmup`` untimed calls), every sample kept."""
    rows = [np.ascontiguousarray(states[i : i + 1], dtype=np.float32) for i in range(len(states))]
    for i in range(warmup):
        fn(rows[i % len(rows)])
    samples = np.empty(n_calls, dtype=np.int64)
    clock = time.perf_counter_ns
    for i in range(n_calls):
        row = rows[i % len(rows)]
        start = clock()
        fn(row)
        samples[i] = clock() - start
    return samples / 1e6


def latency(fn: Policy, states: np.ndarray, *, n_calls: int = 10_000, warmup: int = 50) -> dict[str, float]:
    """Time ``n_calls`` single-state calls ``fn(states[i:i+1])`` and return their percentiles.

    Parameters
    ----------
    fn
        A policy ``obs [1, 18] -> [1, 2]`` (numpy in, numpy out: the conversion cost is part of what a
        node pays, so it is timed).
    states
        Observations ``[B, 18]``, cycled through in order.
    n_calls
        Timed calls, REC 10,000 (spec sec. 8.3); at least 1.
    warmup
        Untimed calls first (lazy initialisation, caches); at least 0.

    Returns
    -------
    dict
        ``p50_ms``, ``p95_ms``, ``p99_ms``, ``mean_ms``, ``max_ms`` (``time.perf_counter_ns``) and
        ``n_calls``.

    Raises
    ------
    ValueError
        If ``n_calls`` < 1, ``warmup`` < 0 or ``states`` is not ``[B, 18]`` with B >= 1.
    """
    if not isinstance(n_calls, (int, np.integer)) or n_calls < 1:
        raise ValueError(f"n_calls must be an integer >= 1, got {n_calls!r}")
    if not isinstance(warmup, (int, np.integer)) or warmup < 0:
        raise ValueError(f"warmup must be an integer >= 0, got {warmup!r}")
    states = np.ascontiguousarray(states, dtype=np.float32)
    _check_obs_shape(states.shape)
    if len(states) == 0:
        raise ValueError("states must hold at least one observation, got an empty [0, 18] array")
    ms = time_calls(fn, states, n_calls=int(n_calls), warmup=int(warmup))
    p50, p95, p99 = np.percentile(ms, [50, 95, 99])
    return LatencyStats(
        float(p50), float(p95), float(p99), float(ms.mean()), float(ms.max()), int(n_calls)
    ).as_dict()


def torchscript_policy(actor: nn.Module) -> TorchPolicy:
    """The actor traced with ``torch.jit.trace`` in eval mode, as a numpy policy (spec sec. 8.3)."""
    example = (torch.zeros(1, N_LASER), torch.ones(1, 1), torch.zeros(1, 1))
    module = copy.deepcopy(actor).eval()
    with warnings.catch_warnings(), torch.no_grad():
        warnings.simplefilter(
            "ignore", DeprecationWarning
        )  # torch.jit is deprecated upstream; the spec names it
        warnings.simplefilter("ignore", FutureWarning)
        traced = torch.jit.trace(module, example, check_trace=False)
    return TorchPolicy(traced)


def latency_suite(
    actor: nn.Module,
    states: np.ndarray,
    *,
    n_calls: int = 10_000,
    warmup: int = 50,
    onnx_path: str | Path | None = None,
    engines: tuple[str, ...] = ENGINES,
    workdir: str | Path | None = None,
) -> dict[str, dict[str, float]]:
    """:func:`latency` for torch eager, TorchScript and onnxruntime on the same states (figure R12).

    Parameters
    ----------
    actor
        The torch actor (its mode is left as it was; the engines use eval-mode copies or exports).
    states
        Observations ``[B, 18]``.
    n_calls, warmup
        As in :func:`latency`, per engine.
    onnx_path
        An existing export of ``actor``; ``None`` exports to ``workdir`` (a temporary folder by default).
    engines
        A subset of ``("torch_eager", "torchscript", "onnxruntime")``.
    workdir
        Where to write the export when ``onnx_path`` is ``None``.

    Returns
    -------
    dict
        Engine name -> the :func:`latency` dict.

    Raises
    ------
    ValueError
        If ``engines`` names an unknown engine.
    """
    unknown = [e for e in engines if e not in ENGINES]
    if unknown or not engines:
        raise ValueError(f"engines must be a non-empty subset of {ENGINES}, got {engines!r}")
    torch.set_num_threads(1)
    results: dict[str, dict[str, float]] = {}
    with contextlib.ExitStack() as stack:
        if "torch_eager" in engines:
            results["torch_eager"] = latency(
                TorchPolicy(copy.deepcopy(actor).eval()), states, n_calls=n_calls, warmup=warmup
            )
        if "torchscript" in engines:
            results["torchscript"] = latency(
                torchscript_policy(actor), states, n_calls=n_calls, warmup=warmup
            )
        if "onnxruntime" in engines:
            if onnx_path is None:
                if workdir is None:
                    workdir = stack.enter_context(tempfile.TemporaryDirectory())
                onnx_path = export_actor(actor, Path(workdir) / "actor.onnx")
            results["onnxruntime"] = latency(OnnxPolicy(onnx_path), states, n_calls=n_calls, warmup=warmup)
    return results
