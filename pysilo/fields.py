"""Reading a case's fields and geometry (through foamlib)."""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import numpy as np
from foamlib import FoamFieldFile
from numpy.typing import NDArray

from . import foam


def times(case: Path) -> list[str]:
    """The case's time folders (0 included), in time order."""
    found = []
    for path in Path(case).iterdir():
        if not path.is_dir():
            continue
        try:
            value = float(path.name)
        except ValueError:
            continue
        found.append((value, path.name))
    return [name for _, name in sorted(found)]


def latest_time(case: Path) -> str:
    all_times = times(case)
    if not all_times:
        raise FileNotFoundError(f"{case} has no time folders")
    return all_times[-1]


def complete_field_times(case: Path, fields: tuple[str, ...] = ("U", "p_rgh", "alpha.granular")) -> list[str]:
    """Time folders holding every one of `fields` (a hard kill can leave one half-written)."""
    return [t for t in times(case) if all((Path(case) / t / f).is_file() for f in fields)]


def read_field(case: Path, name: str, time: str) -> NDArray[np.float64]:
    """The internal field `name` at `time`: shape (cells,) or (cells, 3)."""
    path = Path(case) / time / name
    if not path.is_file():
        raise FileNotFoundError(f"field {path} does not exist")
    values = FoamFieldFile(path).internal_field
    n_cells = cell_count(case)
    array = np.asarray(values, dtype=float)
    if array.ndim == 0:
        array = np.full(n_cells, float(array))
    elif array.ndim == 1 and array.shape[0] == 3 and n_cells != 3:
        array = np.tile(array, (n_cells, 1))
    return array


def write_internal_field(case: Path, name: str, time: str, values: NDArray[np.float64]) -> None:
    """Replace the internal field of an existing field file (boundaries kept)."""
    path = Path(case) / time / name
    if not path.is_file():
        raise FileNotFoundError(f"field {path} does not exist")
    FoamFieldFile(path).internal_field = np.asarray(values, dtype=float)


def cell_centres(case: Path) -> NDArray[np.float64]:
    """Cell centres, shape (cells, 3)."""
    return _mesh_field(case, "writeCellCentres", "C", extras=("Cx", "Cy", "Cz"))


def cell_volumes(case: Path) -> NDArray[np.float64]:
    """Cell volumes, shape (cells,)."""
    return _mesh_field(case, "writeCellVolumes", "V")


def _mesh_field(case: Path, function: str, name: str, extras: tuple[str, ...] = ()) -> NDArray[np.float64]:
    """A geometric field written once by `postProcess -func function`, kept in constant/."""
    case = Path(case)
    path = case / "constant" / name
    if not path.is_file():
        foam.run(
            ["postProcess", "-func", function, "-time", "0", "-noFunctionObjects"],
            case,
            log_name=function,
        )
        (case / "0" / name).replace(path)
        for extra in extras:
            (case / "0" / extra).unlink(missing_ok=True)
    return np.asarray(FoamFieldFile(path).internal_field, dtype=float)


def function_object_table(case: Path, name: str) -> NDArray[np.float64]:
    """A function object's .dat rows over all restarts, in time order.

    A restarted run writes a new table from its start time; where two
    tables hold the same time the later run's row is kept.
    """
    files = sorted((Path(case) / "postProcessing" / name).rglob("*.dat"))
    if not files:
        raise FileNotFoundError(f"{case}/postProcessing/{name} has no table: has the case run?")
    # a table the solver has only begun (its header, no row yet) is skipped
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="loadtxt: input contained no data")
        tables = [np.loadtxt(f, comments="#", ndmin=2) for f in files]
    tables = [rows for rows in tables if rows.size]
    if not tables:
        raise FileNotFoundError(f"{case}/postProcessing/{name} has no rows yet: has the case run?")
    rows = np.concatenate(tables)
    rows = rows[np.argsort(rows[:, 0], kind="stable")]
    _, last = np.unique(rows[::-1, 0], return_index=True)
    return rows[::-1][last]


def cell_count(case: Path) -> int:
    """The cells of a meshed case, from the header of its owner list (read
    alone: the list itself can hold millions of labels)."""
    with open(Path(case) / "constant" / "polyMesh" / "owner", "rb") as owner:
        header = owner.read(2000).decode("ascii", errors="replace")
    found = re.search(r"nCells:\s*(\d+)", header)
    if not found:
        raise ValueError(f"cannot read the cell count from {case}/constant/polyMesh/owner")
    return int(found.group(1))


def grain_mass_table(case: Path, rho_granular: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(t, M(t)) over all restarts: the grainMass function object where the
    bulk density varies (dilatancy), else grainVolume times `rho_granular`;
    FileNotFoundError before the first step has written either."""
    try:
        rows = function_object_table(case, "grainMass")
        return rows[:, 0], rows[:, 1]
    except FileNotFoundError:
        rows = function_object_table(case, "grainVolume")
    return rows[:, 0], rows[:, 1] * rho_granular


def binned_outflow(
    t: NDArray[np.float64], mass: NDArray[np.float64], edges: NDArray[np.float64], width: float
) -> NDArray[np.float64]:
    """The outflow rate -dM/dt of a mass history (t, M) in each bin between
    consecutive `edges`, `width` apart."""
    return -np.diff(np.interp(edges, t, mass)) / width


def crossing(coordinate: NDArray[np.float64], size: NDArray[np.float64], plane: float) -> NDArray[np.bool_]:
    """The cells a plane at `plane` crosses, from their centres' `coordinate`
    and sizes along it; half-open, so that a plane on a face between two
    layers (or on a mirror plane) is in the layer below it only."""
    low, high = coordinate - 0.5 * size, coordinate + 0.5 * size
    return (low < plane - 1e-9 * size) & (plane <= high + 1e-9 * size)
