"""The README says what the code does."""

import re

from helpers import REPO


def test_every_test_the_security_section_cites_exists():
    """Does each test named in the README's security table exist in tests/?"""
    readme = (REPO / "README.md").read_text()
    section = readme[readme.index("## Security"):]
    cited = set(re.findall(r"`(test_\w+)`", section))
    defined = set()
    for path in (REPO / "tests").rglob("test_*.py"):
        defined |= set(re.findall(r"^def (test_\w+)", path.read_text(), re.MULTILINE))
    assert cited, "the security section cites no test"
    assert sorted(cited - defined) == []


def test_quickstart_has_two_commands_and_ci_runs_them():
    """Does the Quickstart hold exactly two commands, and does .ci/run read them from it?"""
    readme = (REPO / "README.md").read_text()
    block = readme[readme.index("## Quickstart"):].split("```bash\n", 1)[1].split("```", 1)[0]
    assert len(block.strip().splitlines()) == 2
    assert "README.md" in (REPO / ".ci" / "run").read_text()
