"""torch.distributed for training: the world torchrun describes in the environment, the sequence shards, and
the few collectives the sharded trainer needs (gradient sum, a clip norm over shards, gathering code rows).

Every rank holds the whole (replicated) decoder and action codes; the sequence codes β are split by rank:
rank r owns sequences r, r + W, r + 2W, … (strided, so a length bucket of C-N crops is split evenly and not
handed to one rank whole). Collectives run on the backend's device: CPU tensors for gloo, CUDA for NCCL.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from datetime import timedelta

import torch
import torch.distributed as dist
from torch._utils import _flatten_dense_tensors, _unflatten_dense_tensors

from inrmotion.errors import UserError


@dataclass(frozen=True)
class World:
    rank: int = 0
    size: int = 1
    backend: str | None = None  # None: one process, no process group
    local_rank: int = 0

    @property
    def distributed(self) -> bool:
        return self.size > 1

    @property
    def comm_device(self) -> torch.device:
        return torch.device("cuda", self.local_rank) if self.backend == "nccl" else torch.device("cpu")

    def close(self, wait_for_peers: bool = False) -> None:
        """Leave the process group. ``wait_for_peers`` (a run that finished): first meet every rank at a barrier,
        so no rank tears down while another is still writing the run folder (a 2-process gloo run once aborted
        at exit, "terminate called without an active exception", while rank 0 was finishing)."""
        if self.distributed and dist.is_initialized():
            if wait_for_peers:
                dist.barrier()
            dist.destroy_process_group()


def backend_for(device: str) -> str:
    """NCCL between GPUs, gloo between CPU processes."""
    return "nccl" if torch.device(device).type == "cuda" else "gloo"


def world_from_environment(device: str = "cpu", timeout_s: float = 1800.0) -> World:
    """The world torchrun set up (RANK, WORLD_SIZE, MASTER_ADDR/PORT); one process without it."""
    size = int(os.environ.get("WORLD_SIZE", "1"))
    if size <= 1:
        return World()
    backend = backend_for(device)
    local_rank = int(os.environ.get("LOCAL_RANK", "0"))
    if backend == "nccl":
        torch.cuda.set_device(local_rank)
    dist.init_process_group(backend, timeout=timedelta(seconds=timeout_s))
    return World(dist.get_rank(), dist.get_world_size(), backend, local_rank)


@dataclass(frozen=True)
class Shard:
    """The sequences one rank owns: global ids ``rank, rank + size, …`` below ``count``."""

    rank: int
    size: int
    count: int  # sequences in the whole training set

    def __post_init__(self):
        if self.count < self.size:
            raise UserError(f"torchrun: {self.size} processes but the training set has only {self.count} "
                            f"sequences (each process needs at least one); use --nproc-per-node <= {self.count}")

    @property
    def ids(self) -> torch.Tensor:
        return torch.arange(self.rank, self.count, self.size)

    @property
    def local_count(self) -> int:
        return len(range(self.rank, self.count, self.size))

    def select(self, index: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """For global sequence ids ``index``: (positions in ``index`` this rank owns, their local code rows)."""
        pos = (index % self.size == self.rank).nonzero().squeeze(1)
        return pos, index[pos] // self.size


# ---- collectives ----------------------------------------------------------------------------------------------
def all_reduce_(tensors: list[torch.Tensor], world: World, op=dist.ReduceOp.SUM) -> None:
    """Reduce a list of tensors in place with one collective (flattened into one buffer)."""
    if not world.distributed or not tensors:
        return
    flat = _flatten_dense_tensors(tensors).to(world.comm_device)
    dist.all_reduce(flat, op=op)
    for t, r in zip(tensors, _unflatten_dense_tensors(flat.to(tensors[0].device), tensors)):
        t.copy_(r)


def all_reduce_gradients_(params: list[torch.nn.Parameter], world: World) -> None:
    """Sum the ranks' gradients of replicated parameters (each rank's loss is its share of the total)."""
    for p in params:
        if p.grad is None:  # a rank whose rows gave this parameter no gradient contributes zero
            p.grad = torch.zeros_like(p)
    all_reduce_([p.grad for p in params], world)


def clip_sharded_grad_norm_(params: list[torch.nn.Parameter], max_norm: float, world: World) -> torch.Tensor:
    """clip_grad_norm_ over parameters whose rows are spread over the ranks: the norm of the whole (gathered)
    gradient, from the sum of the ranks' squared norms; the same scale factor as torch's clip on one process."""
    local = torch.stack([p.grad.detach().square().sum() for p in params]).sum().to(torch.float64)
    total = local.reshape(1)
    all_reduce_([total], world)
    norm = total.sqrt()[0].to(params[0].grad.dtype)
    coef = torch.clamp(max_norm / (norm + 1e-6), max=1.0)
    for p in params:
        p.grad.detach().mul_(coef)
    return norm


def gather_rows(local: torch.Tensor, shard: Shard, world: World) -> torch.Tensor:
    """Every rank's rows of a sharded [n_r, ...] tensor, in global sequence order [count, ...] (on all ranks)."""
    if not world.distributed:
        return local
    rows = -(-shard.count // shard.size)  # the largest shard: all_gather needs equal sizes
    padded = torch.zeros((rows, *local.shape[1:]), dtype=local.dtype)
    padded[: local.shape[0]] = local.detach()
    parts = [torch.empty_like(padded, device=world.comm_device) for _ in range(world.size)]
    dist.all_gather(parts, padded.to(world.comm_device))
    full = torch.empty((shard.count, *local.shape[1:]), dtype=local.dtype)
    for r, part in enumerate(parts):
        n = len(range(r, shard.count, shard.size))
        full[r:: shard.size] = part[:n].cpu()
    return full


def gather_equal(t: torch.Tensor, world: World) -> list[torch.Tensor]:
    """all_gather of a tensor that has the same shape on every rank (RNG states)."""
    parts = [torch.empty_like(t, device=world.comm_device) for _ in range(world.size)]
    dist.all_gather(parts, t.to(world.comm_device))
    return [p.cpu() for p in parts]


# ---- checkpoint state: the whole set's codes in today's single-file format -------------------------------------
def _map_sequence_state(state: dict, fn) -> dict:
    """A copy of a trainer state with ``fn`` applied to every per-sequence tensor: the sequence codes (μ,
    logvar) and their Adam moments (every non-scalar tensor of the sequence optimiser's state; 'step' is a
    scalar and the same on every rank)."""
    out = dict(state)
    out["sequence_codes"] = {k: fn(v) for k, v in state["sequence_codes"].items()}
    opts = dict(state["optimisers"])
    seq = dict(opts["sequence"])
    seq["state"] = {i: {k: fn(v) if torch.is_tensor(v) and v.dim() > 0 else v for k, v in s.items()}
                    for i, s in seq["state"].items()}
    opts["sequence"] = seq
    out["optimisers"] = opts
    return out


def gather_state(state: dict, shard: Shard, world: World) -> dict:
    """A rank's trainer state (its shard of the codes) -> the whole run's state, on every rank."""
    return _map_sequence_state(state, lambda t: gather_rows(t, shard, world))


def shard_state(state: dict, shard: Shard) -> dict:
    """A whole run's state (a checkpoint from any number of processes) -> this rank's shard."""
    ids = shard.ids
    return _map_sequence_state(state, lambda t: t[ids].clone())
