"""Mission files: the documented name of the input layer's public functions (docs/api.md).

The code lives in :mod:`lhvts.input`; this module only re-exports its public names so that
``from lhvts.io.mission import load_mission`` keeps working."""

from lhvts.input import *            # noqa: F401,F403
from lhvts.input import __all__      # noqa: F401
