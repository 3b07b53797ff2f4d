"""Test-session set-up: build the bundled FMUs into fmus/build before collection.

The system descriptions in models/systems point at fmus/build/*.fmu, so the tests that run them
(tests/cosim, tests/experiments) need fresh FMUs; building them here (about 2 s) means that they
run rather than skip on a fresh clone, and that they test the current sources.
"""

import contextlib
import io
import os

from fmus.build import main as build_fmus


def pytest_sessionstart(session):
    if os.environ.get("VAWT_SKIP_FMU_BUILD"):
        return
    log = io.StringIO()
    with contextlib.redirect_stdout(log):
        code = build_fmus([])
    if code != 0:
        raise RuntimeError(f"building the FMUs into fmus/build failed:\n{log.getvalue()}")
