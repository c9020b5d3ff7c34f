"""Physics backends of the rollout runner: who steps the batch of simulations.

    from pengu_sim.backends import make_batch, parse_backend
    bt = make_batch("warp:cpu", model, nsim=8, nthread=1)

- ``"mujoco"`` (default): ``mujoco.batch.Batch``, MuJoCo's C stepping on CPU
  threads (float64).
- ``"warp"``, ``"warp:<device>"``: MuJoCo Warp (``pip install -e '.[warp]'``)
  on a Warp device, ``cuda:0`` when a GPU is present, else ``cpu``;
  ``"warp:cpu"`` forces Warp's CPU device (the correctness tests use it).
  pengu_sim.backends.warp_batch has the details, docs/gpu.md what is exact.

The controller, sensor models and metrics are the runner's own in both: the
backend only steps the physics.
"""
from __future__ import annotations

BACKENDS = ("mujoco", "warp")


def parse_backend(backend: str) -> tuple[str, str | None]:
    """("mujoco" | "warp", Warp device or None) from "mujoco", "warp" or "warp:<device>"."""
    from pengu.errors import InvalidValue

    name, _, device = str(backend).partition(":")
    if name not in BACKENDS or (name == "mujoco" and device):
        raise InvalidValue(f"backend {backend!r}: one of mujoco, warp, warp:<device> (e.g. warp:cpu, warp:cuda:0)")
    return name, (device or None)


def quiet_warp(warp) -> None:
    """No start-up banner and no per-module load lines on stdout (--json output stays parseable)."""
    warp.config.log_level = getattr(warp, "LOG_WARNING", 30)
    warp.config.quiet = True         # Warp before 1.10 reads this one


def warp_missing() -> str | None:
    """Why the warp backend cannot run here (None: it can)."""
    try:
        import warp

        quiet_warp(warp)             # before mujoco_warp initialises it
        import mujoco_warp  # noqa: F401
    except ImportError as e:
        return f"mujoco-warp is not installed ({e}); pip install -e '.[warp]'"
    return None


def make_batch(backend, model, nsim: int, nthread: int = 1):
    """A batch of nsim simulations of model with the mujoco.batch.Batch calls the runner uses.

    backend: a name (parse_backend) or a factory ``f(model, nsim, nthread)`` (the GPU bench
    passes one to keep the batches it times)."""
    if callable(backend):
        return backend(model, nsim, nthread)
    name, device = parse_backend(backend)
    if name == "mujoco":
        from mujoco import batch as mjbatch

        return mjbatch.Batch(model, nsim=nsim, nthread=nthread)
    missing = warp_missing()
    if missing:
        from pengu.errors import SimError

        raise SimError(f"backend {backend!r}: {missing}")
    from pengu_sim.backends.warp_batch import WarpBatch

    return WarpBatch(model, nsim, nthread, device=device)
