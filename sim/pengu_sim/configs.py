"""The six study configurations (docs/DESIGN.md §3) and the simulation constants.

    from pengu_sim.configs import CONFIGS
    CONFIGS["C6"]  # Config(name="C6", gait="R", com_ratio=1.31)

COM ratio = whole-robot COM height / hip-axis height in the neutral standing
pose, at a constant total mass (set by ballast height in the torso).
"""
from __future__ import annotations

from dataclasses import dataclass

from pengu import study
from pengu.constants import GAIT_CODES
from pengu.errors import InvalidValue

TOTAL_MASS_KG = study.TOTAL_MASS_KG          # docs/DESIGN.md §1, every configuration
HIP_AXIS_HEIGHT_M = study.HIP_AXIS_HEIGHT_M  # neutral standing pose, floor to hip axis
TIMESTEP_S = 0.001            # physics step (docs/DESIGN.md §3)
SETTLE_S = 2.0                # settle before the rollout (docs/DESIGN.md §3)
ROLLOUT_S = 13.0              # the deterministic rollout after the settle


@dataclass(frozen=True)
class Config:
    """One configuration: gait U (upright torso) or R (rolling), and COM ratio."""

    name: str
    gait: str          # "U" or "R"
    com_ratio: float   # COM height / hip-axis height, neutral pose

    def __post_init__(self) -> None:
        if self.gait not in GAIT_CODES:
            raise InvalidValue(f"gait {self.gait!r}: one of {', '.join(GAIT_CODES)}")
        if not 1.0 <= self.com_ratio <= 1.5:
            raise InvalidValue(f"com_ratio {self.com_ratio} outside 1.0..1.5")

    @property
    def gait_code(self) -> int:
        return GAIT_CODES[self.gait]


CONFIGS: dict[str, Config] = {name: Config(name, gait, ratio) for name, (gait, ratio) in study.CONFIGURATIONS.items()}


def get_config(config: "str | Config") -> Config:
    """A Config from its name ("C1".."C6", case-insensitive) or itself."""
    if isinstance(config, Config):
        return config
    key = str(config).upper()
    if key not in CONFIGS:
        raise InvalidValue(f"unknown configuration {config!r}; one of {', '.join(CONFIGS)}")
    return CONFIGS[key]
