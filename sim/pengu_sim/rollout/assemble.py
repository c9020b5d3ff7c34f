"""Stage 6, assemble columns: a chunk's measured and decided columns as one row set, chunks joined,
the inputs added, in the registry's order (pengu_sim.columns)."""
from __future__ import annotations

import numpy as np


def chunk_columns(books, measured: dict, decision: dict, nack: np.ndarray) -> dict[str, np.ndarray]:
    """Every column of one chunk but the inputs: the books' end records, the measured columns
    (pengu_sim.rollout.measure) and the decided ones (pengu_sim.rollout.decide)."""
    return dict(fell=books.fell, fall_time_s=books.fall_time, sim_steps=books.steps, nack=nack,
                sim_warning=books.sim_warning, fault_flags=books.fault, decided_at_s=books.decided_at_s(),
                **decision, **measured)


def join_chunks(parts: list[dict]) -> dict:
    """The chunks' columns (and traces) concatenated, row i of chunk c after those of chunk c - 1."""
    out: dict = {}
    for key in parts[0]:
        if key == "trace":
            out[key] = {k: np.concatenate([p[key][k] for p in parts]) for k in parts[0][key]}
        else:
            out[key] = np.concatenate([p[key] for p in parts])
    return out


def input_columns(cfg, mu: float, f, ph, la, ha, ho) -> dict[str, np.ndarray]:
    """The rows' inputs as columns: the configuration, the friction, the gait's parameters."""
    n = f.shape[0]
    return dict(config=np.full(n, cfg.name), gait=np.full(n, cfg.gait), com_ratio=np.full(n, cfg.com_ratio),
                mu=np.full(n, float(mu)), f_hz=f, hip_phase_deg=ph, leg_amp_deg=la, hip_amp_deg=ha,
                hip_offset_deg=ho)


def ordered(out: dict, columns, extra_columns, record: bool) -> dict:
    """out in the registry's order: the sweep's columns, the extra ones, then the trace."""
    order = list(columns) + list(extra_columns) + (["trace"] if record else [])
    missing = [c for c in order if c not in out]
    if missing:
        from pengu.errors import SimError

        raise SimError(f"the runner computed no column {', '.join(missing)} (every registered column needs one)")
    return {k: out[k] for k in order}
