"""Shared test data: the third-party robot descriptions the tests import."""

from __future__ import annotations

from pathlib import Path

import pytest

#: The PhantomX's URDF (its meshes beside it) among the shared robot descriptions.
PHANTOMX_URDF = Path(__file__).parents[2] / "shared/robots/phantomx/urdf/phantomx.urdf"


@pytest.fixture(scope="session")
def phantomx_urdf() -> Path:
    """The PhantomX's URDF; a test that needs it fails (never skips) when it is missing."""
    if not PHANTOMX_URDF.is_file():
        pytest.fail(f"test data missing: {PHANTOMX_URDF}")
    return PHANTOMX_URDF
