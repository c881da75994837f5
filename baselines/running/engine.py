"""One scheduler for every command that runs episodes: evaluation, comparison and sweeps.

The unit of work is one episode, a :class:`Job`: the run's configuration, the scenario, the
episode's index and seed. Episodes are independent and seeded, so any backend that runs each job
once gives the same records, bit for bit, whatever the order or the number of workers:

* :class:`LocalBackend` runs them in this process (``workers=1``) or in a pool of spawned
  processes on this machine;
* :class:`RayBackend` runs them as Ray tasks, on a local Ray or on the cluster at ``address``;
  Ray retries a task whose worker dies.

Every worker process keeps one env and policy per configuration and scenario (:func:`run_job`),
so a policy that is expensive to build (the NMPC's NLP) is built once per worker, not per episode.
"""

from __future__ import annotations

import importlib.util
import json
import multiprocessing
import os
import signal
import socket
import sys
import threading
from collections.abc import Callable, Iterator, Sequence
from dataclasses import asdict
from typing import Any, NamedTuple, Protocol

import gymnasium as gym

import mooring_gym
from baselines.controllers.policies import make_policy
from baselines.running.protocol import EvalConfig, run_episode

__all__ = [
    "BACKENDS",
    "Job",
    "JobResult",
    "LocalBackend",
    "RayBackend",
    "make_backend",
    "run_job",
    "worker_env",
]

BACKENDS = ("local", "ray")


class Job(NamedTuple):
    """One episode: ``config``'s policy in ``scenario``, episode number ``episode``, ``seed``.

    ``key`` names the run the episode belongs to (a sweep's cell), for the caller.
    """

    key: str
    config: EvalConfig
    scenario: str
    episode: int
    seed: int


class JobResult(NamedTuple):
    """A finished :class:`Job`: its record (with the host and process that ran it) and rows."""

    job: Job
    record: dict[str, Any]
    rows: list[list[Any]]


# One env and policy per configuration and scenario in each worker process.
_CACHE: dict[tuple[str, str], tuple[gym.Env, Any]] = {}


def _identity(config: EvalConfig) -> str:
    return json.dumps(asdict(config), sort_keys=True, default=list)


def _single_threaded_torch(config: EvalConfig) -> None:
    # Learned policies: one torch thread per worker, so that workers do not oversubscribe the
    # cores and the decision time is that of one core (as the NMPC's).
    if ":" in config.policy and importlib.util.find_spec("torch") is not None:
        import torch

        torch.set_num_threads(1)


def worker_env(config: EvalConfig, scenario: str, seed: int) -> tuple[gym.Env, Any]:
    """This process's env and policy of ``config`` in ``scenario`` (built once, ``seed`` first)."""
    cache_key = (_identity(config), scenario)
    if cache_key not in _CACHE:
        _single_threaded_torch(config)
        env = gym.make(mooring_gym.ENV_ID, **config.env_kwargs(scenario))
        env.reset(seed=seed)
        policy = make_policy(config.policy, env, seed=seed, **config.nmpc)
        _CACHE[cache_key] = (env, policy)
    return _CACHE[cache_key]


def run_job(job: Job) -> JobResult:
    """Run one episode in this process (its env and policy cached for the next jobs)."""
    env, policy = worker_env(job.config, job.scenario, job.seed)
    record, rows = run_episode(env, policy, job.seed)
    record["scenario"], record["episode"] = job.scenario, job.episode
    record["worker"] = {"host": socket.gethostname(), "pid": os.getpid(), "node": _ray_node()}
    return JobResult(job, record, rows)


def _ray_node() -> str | None:
    """The Ray node this process runs on, or None outside Ray."""
    if "ray" not in sys.modules:
        return None
    import ray

    return ray.get_runtime_context().get_node_id() if ray.is_initialized() else None


class Backend(Protocol):
    """Runs jobs and yields their results as they finish (in any order)."""

    def run(self, jobs: Sequence[Any], function: Callable[[Any], Any] = ...) -> Iterator[Any]:
        """``function`` of each job once (an episode by default); results as they finish."""
        ...


class LocalBackend:
    """This process (``workers=1``) or a pool of ``workers`` spawned processes."""

    def __init__(self, workers: int = 1) -> None:
        self.workers = workers

    def run(self, jobs: Sequence[Any], function: Callable[[Any], Any] = run_job) -> Iterator[Any]:
        """``function`` of each job once (an episode by default); results as they finish."""
        if not jobs:
            return
        if self.workers <= 1:
            for job in jobs:
                yield function(job)
            return
        ctx = multiprocessing.get_context("spawn")
        with _workers_ignoring_interrupts(ctx, min(self.workers, len(jobs))) as pool:
            yield from pool.imap_unordered(function, jobs)


def _workers_ignoring_interrupts(ctx: Any, workers: int) -> Any:
    """A pool whose workers ignore Ctrl-C from their first instruction.

    The terminal sends SIGINT to the whole process group; the command (the pool's parent) alone
    reports it, in one line, and stops the pool. A signal ignored when a process is spawned
    stays ignored in the new interpreter (POSIX exec; Python installs its handler only over
    the default), so the workers are started with SIGINT ignored: a worker still importing
    when the user presses Ctrl-C prints no traceback.
    """
    if threading.current_thread() is not threading.main_thread():
        return ctx.Pool(workers)
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        return ctx.Pool(workers)
    finally:
        signal.signal(signal.SIGINT, previous)


class RayBackend:
    """Ray tasks of one episode each, on a local Ray or the cluster at ``address``.

    Args:
        address: A running cluster's address (``ray start --head`` prints it), or None to start
            a local Ray with ``num_cpus``.
        num_cpus: CPUs of a local Ray (default: the machine's).
        retries: How often Ray reruns a task whose worker process died.
    """

    def __init__(
        self, address: str | None = None, num_cpus: int | None = None, retries: int = 3
    ) -> None:
        self.address, self.num_cpus, self.retries = address, num_cpus, retries

    def run(self, jobs: Sequence[Any], function: Callable[[Any], Any] = run_job) -> Iterator[Any]:
        """``function`` of each job once (an episode by default); results as they finish."""
        import ray

        if not jobs:
            return
        started = not ray.is_initialized()
        if started:
            # "local": a new Ray of this process, even where a cluster runs on this machine.
            kwargs: dict[str, Any] = {"address": self.address or "local", "log_to_driver": False}
            if self.address is None:
                kwargs["num_cpus"] = self.num_cpus
            # The workers import this package from the driver's environment (same machine or
            # the same installation on every node of a cluster).
            ray.init(**kwargs)
        try:
            remote = ray.remote(num_cpus=1, max_retries=self.retries)(function)
            pending = [remote.remote(job) for job in jobs]
            while pending:
                ready, pending = ray.wait(pending, num_returns=1)
                yield ray.get(ready[0])
        finally:
            if started:
                ray.shutdown()


def make_backend(
    name: str, workers: int = 1, address: str | None = None
) -> LocalBackend | RayBackend:
    """The backend called ``name`` (one of :data:`BACKENDS`)."""
    if name == "local":
        return LocalBackend(workers)
    if name == "ray":
        # A local Ray takes every core unless --workers limits it; a cluster has its own.
        return RayBackend(address, num_cpus=workers if address is None and workers > 1 else None)
    raise ValueError(f"backend must be one of {list(BACKENDS)}, got {name!r}")
