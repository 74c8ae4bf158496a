"""The docs say what the code does: every setting is documented in docs/settings.md, and
the README's entry points exist (the scripts, the docs it links, the C loop it measures)."""

from __future__ import annotations

import re
from pathlib import Path

from crackscope.settings import Settings

ROOT = Path(__file__).resolve().parents[1]


def test_every_setting_is_in_docs_settings():
    text = (ROOT / "docs" / "settings.md").read_text()
    missing = [f"CRACKSCOPE_{name.upper()}" for name in Settings.model_fields
               if f"`CRACKSCOPE_{name.upper()}`" not in text]
    assert not missing, f"add these to docs/settings.md: {missing}"


def test_what_the_readme_links_and_names_exists():
    readme = (ROOT / "README.md").read_text()
    links = re.findall(r"\]\(((?:docs|benchmarks|scripts)/[^)#]+)", readme)
    named = re.findall(r"\b((?:scripts|benchmarks)/[\w./-]+\.(?:sh|c|py))", readme)
    assert links and named
    missing = sorted({p for p in links + named if not (ROOT / p).exists()})
    assert not missing, missing
    assert len(readme.splitlines()) <= 160
