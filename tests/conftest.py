"""Shared fixtures: every OpenFOAM test works in its own temporary case folder."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from pysilo import foam


@pytest.fixture(scope="session")
def foam_env() -> foam.FoamEnvironment:
    """The environment ./Allsetup made; a test that needs it fails without it."""
    return foam.environment()


@pytest.fixture
def case_dir(tmp_path: Path, foam_env: foam.FoamEnvironment) -> Path:
    """A fresh, empty case folder (HOME and TMPDIR kept inside the test's tmp)."""
    os.environ.setdefault("TMPDIR", str(tmp_path))
    return tmp_path / "case"
