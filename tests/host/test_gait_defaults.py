"""The CLI's gait defaults are the firmware's own (firmware/include/pengu/gait.h kDefaultGait)."""
import math

import pytest

from pengu import _shim as shim
from pengu.cli.gait import GAIT_OPTIONS


@pytest.mark.parametrize("option", sorted(GAIT_OPTIONS))
def test_cli_default_is_the_firmware_default(option):
    field, unit, default = GAIT_OPTIONS[option]
    si = math.radians(default) if unit == "deg" else default
    assert si == pytest.approx(shim.DEFAULT_GAIT[field], abs=1e-6), option
