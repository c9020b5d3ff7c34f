"""The shipped default mass models match the MuJoCo model (regenerate with
`python -c "from pengu_sim.mocap_export import generate_mass_models; generate_mass_models()"`)."""
from __future__ import annotations

import numpy as np
import pytest

from pengu.analysis.massmodel import load_mass_model
from pengu.study import CONFIG_COM_RATIO

TOL = 1e-5  # m and kg


@pytest.fixture(scope="module")
def generated():
    from pengu_sim.mocap_export import mass_model_from_mujoco

    return {ratio: mass_model_from_mujoco(cfg) for cfg, ratio in (("C1", 1.05), ("C2", 1.20), ("C3", 1.31))}


@pytest.mark.parametrize("ratio", [1.05, 1.20, 1.31])
def test_shipped_file_matches_the_model(generated, ratio):
    shipped, gen = load_mass_model(f"{ratio:.2f}"), generated[ratio]
    assert list(shipped.segments) == list(gen.segments)
    for name, seg in gen.segments.items():
        s = shipped.segments[name]
        assert s.mass_kg == pytest.approx(seg.mass_kg, abs=TOL), name
        assert np.allclose(s.com_m, seg.com_m, atol=TOL), name
        assert list(s.markers) == list(seg.markers), name
        assert np.allclose(s.marker_array, seg.marker_array, atol=TOL), name
    for side, fp in gen.feet.items():
        assert shipped.feet[side].segment == fp.segment
        assert np.allclose(shipped.feet[side].point_m, fp.point_m, atol=TOL)
    assert shipped.mass_kg == pytest.approx(2.29, abs=1e-6)


@pytest.mark.parametrize("config", ["C1", "C5", "C6"])
def test_mass_model_com_is_the_models_com_in_the_neutral_pose(config):
    import mujoco

    from pengu_sim.configs import HIP_AXIS_HEIGHT_M
    from pengu_sim.model import build_model, reset_neutral

    model = build_model(config, 0.5)
    data = mujoco.MjData(model)
    reset_neutral(model, data)
    mm = load_mass_model(config)
    from pengu_sim.mocap_export import SEGMENT_BODIES

    com = np.zeros(3)
    for name, seg in mm.segments.items():
        b = model.body(SEGMENT_BODIES[name][0]).id
        com += seg.mass_kg * (data.xmat[b].reshape(3, 3) @ seg.com_m + data.xpos[b])
    com /= mm.mass_kg
    assert np.allclose(com, data.subtree_com[model.body("hip_axis").id], atol=1e-6)
    assert com[2] / HIP_AXIS_HEIGHT_M == pytest.approx(CONFIG_COM_RATIO[config], abs=2e-3)
