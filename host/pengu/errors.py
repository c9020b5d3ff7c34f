"""One exception tree for everything a user can get wrong or a link can do.

Every error Pengu reports to a user is a `PenguError` subclass defined here,
and each class names its exit code in ``exit_code``. The CLI (pengu.cli.main)
turns any of them into one line on stderr and that code; it never shows a
traceback for these. Wrap lower-level errors with ``raise SomeError(...) from
exc``. The README's exit-code table lists every code used here (a test checks
the two against each other).

Internal errors that never reach a user stay where they are raised (for
example the XM430 emulator's ``BadPacket``, which the emulated bus counts as a
CRC error, as a real servo would stay silent).
"""
from __future__ import annotations

from typing import Any

#: A command that finished.
OK_EXIT = 0
#: Interrupted (Ctrl-C): what was done so far is kept (`pengu sim sweep` resumes).
INTERRUPTED_EXIT = 130


class PenguError(Exception):
    """Base of every error Pengu reports to a user: any other failure (a
    file that cannot be written, a simulation or analysis that cannot run)."""

    exit_code = 1


class InvalidValue(PenguError, ValueError):
    """A parameter is outside its allowed range or of the wrong kind.

    The message names the parameter, the bad value and the allowed range.
    """

    exit_code = 2


class FieldOutOfRange(InvalidValue):
    """A message field is outside its schema range (or of the wrong kind);
    pengu.protocol.codec.validate raises it (codec names it too).

    Attributes (for callers that show the value another way, e.g. degrees):
    ``message`` (schema name), ``field``, ``index`` (the nack.field index),
    ``value``, ``min``, ``max``, ``unit``, ``element`` (array index or None).
    """

    exit_code = 2

    def __init__(self, text: str, *, message: str, field: str, index: int, value: Any,
                 min: Any, max: Any, unit: str, element: int | None = None) -> None:
        super().__init__(text)
        self.message = message
        self.field = field
        self.index = index
        self.value = value
        self.min = min
        self.max = max
        self.unit = unit
        self.element = element


class LinkError(PenguError):
    """Talking to the robot (or SITL) failed."""

    exit_code = 3


class PortError(LinkError):
    """The serial port is missing, busy, or went away (unplugged mid-run)."""

    exit_code = 3


class LinkTimeout(LinkError):
    """The robot did not answer within the timeout, after all retries."""

    exit_code = 3


class BadFrame(LinkError):
    """A frame failed its CRC, length or id check (never decoded)."""

    exit_code = 3


class SchemaMismatch(LinkError):
    """Host and firmware were built from different protocol schemas.

    The message names both schema hashes.
    """

    exit_code = 4


class Nacked(LinkError):
    """The firmware refused a command; the message says which field and why."""

    exit_code = 5


class FlashError(PenguError):
    """PlatformIO is missing, offline, or the build/upload failed (`pengu flash`)."""

    exit_code = 6


class ServoError(PenguError):
    """A servo did not answer, refused a write, or reported an error (`pengu servo`)."""

    exit_code = 7


class SimError(PenguError):
    """A simulation, sweep or report could not run as asked."""

    exit_code = 1


class SweepFolderError(SimError, InvalidValue):
    """A sweep folder whose manifest is malformed (not JSON, no grid, a grid
    that cannot be read): a bad input file."""

    exit_code = 2


class AnalysisError(PenguError):
    """A trial, mass model or trial list cannot be analysed as given."""

    exit_code = 1


class TrialFileError(AnalysisError, InvalidValue):
    """An input file of the analysis (mocap, power, mass model, trial list)
    that is missing, not a regular file, or malformed (bad input)."""

    exit_code = 2


class LogFormatError(PenguError):
    """A file is not a Pengu telemetry log (bad magic or header)."""

    exit_code = 2


class SchemaError(PenguError):
    """protocol/schema.toml has something the generator does not understand
    (a malformed input file: exit 2, like every other)."""

    exit_code = 2


class StaleReadme(SchemaError):
    """protocol/README.md lacks the message-table markers."""

    exit_code = 2


class RobotConstantsError(SchemaError):
    """protocol/robot.toml has a value the loader refuses."""

    exit_code = 2


class XM430DescriptionError(SchemaError):
    """protocol/xm430.toml has a value the loader refuses."""

    exit_code = 2


class StaleMjcf(SchemaError):
    """The MJCF lacks a servo actuator the generator has to write the range of."""

    exit_code = 2
