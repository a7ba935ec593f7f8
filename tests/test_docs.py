"""The documentation site builds without a broken link or a missing page,
and the reference stays a reference: short pages, no measurement-log words."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
REFERENCE = [p for p in DOCS.glob("*.md")]
#: words of a measurement log, not of a reference
LOG_WORDS = ("today's", "the quiet machine", "taken back", "no longer", "superseded", "this session")


def test_mkdocs_builds_strictly(tmp_path):
    mkdocs = Path(sys.executable).with_name("mkdocs")
    if not mkdocs.exists():
        pytest.fail("mkdocs is not installed: ./Allsetup installs pysilo[test], which has it")
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    done = subprocess.run(
        [str(mkdocs), "build", "--strict", "--site-dir", str(tmp_path / "site")],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert (tmp_path / "site" / "api" / "index.html").is_file()


def test_reference_pages_are_short_and_read_as_a_reference():
    lines = {p.name: len(p.read_text().splitlines()) for p in REFERENCE}
    assert max(lines.values()) <= 250, lines
    assert sum(lines.values()) <= 1500, lines
    for page in [*REFERENCE, ROOT / "README.md"]:
        text = page.read_text().lower()
        for word in LOG_WORDS:
            assert word not in text, f"{page.name} says {word!r}"


def test_every_validation_record_says_where_it_came_from():
    records = [p for p in (DOCS / "validation").glob("*.md") if p.name != "index.md"]
    assert records
    for page in records:
        head = page.read_text()[:2000]
        for field in ("- command: `", "- commit: `", "- date: ", "- machine: "):
            assert field in head, f"{page.name} has no {field.strip('- :`')} in its header"
        assert re.search(r"- date: \d{4}-\d{2}-\d{2}", head)


def test_the_key_tables_are_the_schemas():
    # regenerate: .venv/bin/python -c "from pysilo import config; config.write_key_tables('docs/configuration.md')"
    from pysilo import config

    assert config.key_tables() in (DOCS / "configuration.md").read_text()


def test_the_documented_defaults_are_the_configurations():
    # docs/configuration.md's "Every key and its default" block, read as a
    # configuration file, is the configuration with nothing set
    import yaml

    from pysilo import config

    page = (DOCS / "configuration.md").read_text()
    block = page.split("## Every key and its default", 1)[1].split("```yaml", 1)[1].split("```", 1)[0]
    documented = config.from_mapping(yaml.safe_load(block))
    assert documented.to_mapping() == config.from_mapping({}).to_mapping()
    assert documented.scene.insert.x == documented.scene.silo.axis  # x: null, on the axis
