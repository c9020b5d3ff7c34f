"""The study's constants, the one home of each (docs/DESIGN.md §1, §3.1): import them, never copy.

The robot's own constants (joint ranges, rates, the default gait, limits) are
generated from protocol/robot.toml into pengu.constants; these are the facts of
the study the project reproduces, shared by the analysis (pengu.analysis) and
the simulation (pengu_sim.configs). tests/protocol/test_robot_constants.py
fails on a hand copy of any of them.
"""
from __future__ import annotations

#: the robot's total mass, the same in every configuration (ballast moves, none is added)
TOTAL_MASS_KG = 2.29
#: floor to hip axis in the neutral standing pose
HIP_AXIS_HEIGHT_M = 0.150
#: the six configurations: name -> (gait, COM ratio = COM height / hip-axis height, neutral pose)
CONFIGURATIONS: dict[str, tuple[str, float]] = {
    "C1": ("U", 1.05), "C2": ("U", 1.20), "C3": ("U", 1.31),
    "C4": ("R", 1.05), "C5": ("R", 1.20), "C6": ("R", 1.31),
}
CONFIG_GAIT = {name: gait for name, (gait, _) in CONFIGURATIONS.items()}
CONFIG_COM_RATIO = {name: ratio for name, (_, ratio) in CONFIGURATIONS.items()}
#: the COM ratios, low to high (three per gait)
COM_RATIOS = tuple(sorted(set(CONFIG_COM_RATIO.values())))
#: the gait-U configuration of each COM ratio (the shipped mass models are made from them)
CONFIG_OF_RATIO = {ratio: name for name, (gait, ratio) in CONFIGURATIONS.items() if gait == "U"}
