"""Render a case template folder from `templates/` into a case folder.

Templates are OpenFOAM files with Jinja2 placeholders (`{{ name }}`,
`{% if %}`), which never clash with OpenFOAM's own `$macro` syntax. Every
placeholder must be given: a missing one is an error, not an empty string.
A file that renders to nothing but white space is left out of the case, so a
template file can exist only for the models that need it (0.orig/fluidity).
"""

from __future__ import annotations

import shutil
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import jinja2

from .foam import data_dir

TEMPLATES_DIR = data_dir("templates")


def render_case(layers: str | Path | Sequence[str | Path], case: Path, values: Mapping[str, Any]) -> Path:
    """Render the template folders `layers` into `case` (created; must be empty).

    A later layer's file replaces an earlier one's of the same path, so a case
    template only holds what differs from `templates/common`.
    """
    if isinstance(layers, (str, Path)):
        layers = [layers]
    sources = [Path(layer) if Path(layer).is_absolute() else TEMPLATES_DIR / layer for layer in layers]
    for source in sources:
        if not source.is_dir():
            raise FileNotFoundError(f"case template {source} does not exist")
    case = Path(case)
    if case.exists() and any(case.iterdir()):
        raise FileExistsError(f"case folder {case} is not empty")

    files: dict[Path, Path] = {}
    for source in sources:
        for path in sorted(source.rglob("*")):
            if path.is_file():
                files[path.relative_to(source)] = path

    env = jinja2.Environment(
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
        autoescape=False,
    )
    for relative, path in sorted(files.items()):
        target = case / relative
        try:
            text = env.from_string(path.read_text()).render(**values)
        except jinja2.UndefinedError as exc:
            raise KeyError(f"template {path}: {exc.message}") from exc
        if not text.strip():
            continue
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(text)
        shutil.copymode(path, target)
    return case


def render_page(template: str, **values: Any) -> str:
    """An HTML page from `templates/<template>`, every text escaped."""
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(TEMPLATES_DIR),
        undefined=jinja2.StrictUndefined,
        autoescape=True,
        trim_blocks=True,
        lstrip_blocks=True,
    )
    return env.get_template(template).render(**values)
