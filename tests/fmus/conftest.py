"""The four Python FMUs (with the status shim), built once per test session.

They are the bundled FMUs of the session (``bundled_fmus`` in tests/conftest.py, built by the
same ``vawt_fmus.build.build`` with the shim): one build serves the FMU, master and experiment
tests, instead of a second build of the same four FMUs here (about 110 s of CPU time).
"""

import pytest

from vawt_fmus.build import SLAVES


@pytest.fixture(scope="session")
def built_fmus(bundled_fmus):
    """Model name -> path of the freshly built FMU."""
    return {name: bundled_fmus / f"{name}.fmu" for name in SLAVES}
