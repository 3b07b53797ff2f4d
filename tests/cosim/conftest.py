"""Fixtures of the master's tests: tiny pythonfmu FMUs built once per session."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))  # the helpers module beside the tests

from cosim_helpers import build_fmus  # noqa: E402


@pytest.fixture(scope="session")
def fmus(tmp_path_factory) -> dict[str, Path]:
    """``{model name: .fmu}`` of every slave in ``tests/cosim/slaves``."""
    return build_fmus(tmp_path_factory.mktemp("tiny_fmus"))
