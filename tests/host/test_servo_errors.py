"""`pengu servo scan` on a bus where nothing answers: one line on stderr and
the servo exit code of pengu.errors (the README's table), not a table."""
from __future__ import annotations

import pytest
from click.testing import CliRunner

from pengu.cli.main import cli
from pengu.errors import ServoError

from fake_dxl import FakeBus


@pytest.fixture
def empty_bus():
    b = FakeBus([])
    yield b
    b.close()


def test_scan_that_finds_no_servo_is_a_servo_error(empty_bus):
    res = CliRunner().invoke(cli, ["servo", "scan", "--port", empty_bus.port, "-b", "57600"])
    lines = res.stderr.strip().splitlines()
    assert res.exit_code == ServoError.exit_code == 7, (res.exit_code, res.output)
    assert len(lines) == 1 and "no servo answered" in lines[0] and "57600 baud" in lines[0], res.stderr
    assert res.stdout == ""
