"""The runner's control-rate planar trace of a batch of rollouts, with named accessors.

One array (n rollouts, n_w + 1 ticks, 10) holds, per tick, the world x-y of the
robot's COM, the torso's COM, the torso's x axis (its heading, not normalised)
and the two foot sites; entry j is the state after gait tick j (j = 0: the
gait start). The metrics (pengu_sim.metrics.trace_metrics), the runner's
recorded traces and the plots read it through these names, not by index.
"""
from __future__ import annotations

import numpy as np

from pengu.errors import InvalidValue

WIDTH = 10   # five x-y quantities
SIDES = ("l", "r")


class PlanarTrace:
    """Named views of a (n, T, 10) planar trace (see the module doc)."""

    __slots__ = ("data",)

    def __init__(self, data: np.ndarray):
        data = np.asarray(data)
        if data.ndim != 3 or data.shape[2] != WIDTH:
            raise InvalidValue(f"a planar trace is (n, T, {WIDTH}); got {data.shape}")
        self.data = data

    @classmethod
    def zeros(cls, n: int, n_samples: int) -> "PlanarTrace":
        return cls(np.zeros((n, n_samples, WIDTH), dtype=np.float64))

    @staticmethod
    def sensor_columns(layout) -> np.ndarray:
        """The sensordata columns (pengu_sim.sensors.SensorLayout) of the layout's 10 columns, in order."""
        starts = (layout.com, layout.torso_com, layout.torso_xaxis, layout.foot_l_pos, layout.foot_r_pos)
        return np.array([s + i for s in starts for i in (0, 1)])

    @property
    def n(self) -> int:
        return self.data.shape[0]

    @property
    def com_xy(self) -> np.ndarray:
        return self.data[:, :, 0:2]

    @property
    def torso_com_xy(self) -> np.ndarray:
        return self.data[:, :, 2:4]

    @property
    def heading_xy(self) -> np.ndarray:
        """The torso x axis projected on the floor (not normalised)."""
        return self.data[:, :, 4:6]

    def foot_xy(self, side: str) -> np.ndarray:
        if side not in SIDES:
            raise InvalidValue(f"foot side {side!r}: one of {', '.join(SIDES)}")
        return self.data[:, :, 6:8] if side == "l" else self.data[:, :, 8:10]

    def as_dict(self) -> dict[str, np.ndarray]:
        """The quantities by name (the runner's recorded trace keys)."""
        return {"com_xy": self.com_xy, "torso_com_xy": self.torso_com_xy, "heading_xy": self.heading_xy,
                "foot_l_xy": self.foot_xy("l"), "foot_r_xy": self.foot_xy("r")}
