"""The documentation page the code cites: every citation points to a section that exists."""
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "model.md"


def _sources():
    for folder in ("rollsweep", "tests", "scripts"):
        yield from (ROOT / folder).rglob("*.py")


def test_every_section_cited_in_the_code_exists_on_the_page():
    sections = set(re.findall(r"^## §(\d+) ", PAGE.read_text(encoding="utf-8"), flags=re.M))
    cited = {}
    for path in _sources():
        for number in re.findall(r"docs/model\.md §(\d+)", path.read_text(encoding="utf-8")):
            cited.setdefault(number, path.relative_to(ROOT))
    assert cited, "no docstring cites docs/model.md"
    missing = {n: str(p) for n, p in cited.items() if n not in sections}
    assert not missing, f"cited sections absent from docs/model.md: {missing}"


def test_nothing_cites_a_file_outside_the_repository():
    outside = "THEORY" + ".md"   # spelt in two pieces so that this file does not cite it
    offenders = [str(p.relative_to(ROOT)) for p in _sources() if outside in p.read_text(encoding="utf-8")]
    offenders += ["README.md"] if outside in (ROOT / "README.md").read_text(encoding="utf-8") else []
    assert not offenders
