"""Shared fixtures: every OpenFOAM test works in its own temporary case folder."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

import pytest

from pysilo import foam

#: Set by ./Alltest, which builds first: there a missing build is a failure,
#: elsewhere (a bare pytest on a machine without OpenFOAM) a skip with the reason
REQUIRE_FOAM = "PYSILO_REQUIRE_FOAM"


@pytest.fixture(scope="session")
def foam_env() -> foam.FoamEnvironment:
    """The environment ./Allsetup made: the OpenFOAM tests skip without it,
    naming why, unless PYSILO_REQUIRE_FOAM is set."""
    try:
        return foam.environment()
    except foam.FoamError as exc:
        if os.environ.get(REQUIRE_FOAM):
            raise
        pytest.skip(f"OpenFOAM test: {exc}")


@pytest.fixture
def case_dir(tmp_path: Path, foam_env: foam.FoamEnvironment, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A fresh, empty case folder, with HOME and TMPDIR inside the test's tmp."""
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    monkeypatch.setenv("TMPDIR", str(tmp_path))
    (tmp_path / "home").mkdir()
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
