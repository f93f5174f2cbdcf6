"""formation-testbed: distributed rigid-formation guidance on ideal and MuJoCo vehicles.

The Python API (what the command line and the sweeps call):

- :func:`load` a scenario (a YAML path, a shipped name, plain data) into a validated
  :class:`Scenario`; :func:`run` it (``out=`` writes the same files as ``testbed run``);
  :func:`compare` run directories (a :class:`Comparison` of their key metrics, overlaid figures);
- extension points: :func:`register_law`, :func:`register_vehicle`, :func:`register_tracker`
  (or entry points in the groups ``formation_testbed.laws``, ``.vehicles``, ``.trackers``).
"""

from testbed.signals import quiet_interrupt_while_importing

_imported = quiet_interrupt_while_importing()  # Ctrl-C from here on: exit 130, quietly
from testbed.api import RunResult, compare, load, run
from testbed.config.schema import Scenario
from testbed.errors import InputError, InputErrors
from testbed.output.compare import Comparison
from testbed.output.samples import Samples
from testbed.plugins import (
    LawContext,
    LawParams,
    TrackerOptions,
    register_law,
    register_tracker,
    register_vehicle,
)
from testbed.vehicles.base import KindIndex, SceneInfo, VehicleKind

_imported()


__all__ = [
    "Comparison",
    "InputError",
    "InputErrors",
    "KindIndex",
    "LawContext",
    "LawParams",
    "RunResult",
    "Samples",
    "Scenario",
    "SceneInfo",
    "TrackerOptions",
    "VehicleKind",
    "compare",
    "load",
    "register_law",
    "register_tracker",
    "register_vehicle",
    "run",
]
