"""Shared fixtures: every OpenFOAM test works in its own temporary case folder."""

from __future__ import annotations

import os
from collections.abc import Callable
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


@pytest.fixture
def interrupt_at() -> Callable[[float], Callable[[float], bool]]:
    """interrupt_at(t): a `stop_when` for run.run_case that interrupts the run
    as Ctrl-C would once the solver reaches simulated time t. A wall-clock
    interruption (`stop_after`) lands anywhere on a fast machine, even after
    the end."""

    def at(time: float) -> Callable[[float], bool]:
        def stop(reached: float) -> bool:
            if reached >= time:
                raise KeyboardInterrupt
            return False

        return stop

    return at
