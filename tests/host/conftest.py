import sys
from pathlib import Path

# helpers shared by the tests here (test_bad_inputs.run, test_telemetry.write_log) import by name;
# the fake peers (fake_dxl, fake_robot) are test doubles in tests/doubles/ (tests/conftest.py)
sys.path.insert(0, str(Path(__file__).parent))
