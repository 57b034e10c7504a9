"""The project's own docs: docs/cli.md is current, and nothing points outside the repository."""

import re
from pathlib import Path

from testbed.cli_doc import REGENERATE, cli_markdown

ROOT = Path(__file__).resolve().parents[1]
#: Folders whose code, docstrings and help texts must not refer outside the repository.
CODE_DIRS = ("sinsalign", "testbed", "aircraft_scenarios", "reports", "benchmarks", "tests")
TEXT_SUFFIXES = (".py", ".toml", ".j2", ".md", ".txt", ".cfg", ".json")
# Written in pieces so that this file does not match itself.
OUTSIDE = re.compile("|".join((re.escape("DESIGN" + ".md"), re.escape(".." + "/shared"))))


def test_cli_md_is_generated_from_the_parser():
    committed = (ROOT / "docs" / "cli.md").read_text()
    assert committed == cli_markdown(), (
        f"docs/cli.md is stale (the command line changed); regenerate it with: {REGENERATE}")


def test_cli_md_covers_every_command_and_option():
    from testbed.cli import build_parser

    text = cli_markdown()
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    for name, command in sub.choices.items():
        assert f"## sins-testbed {name}\n" in text
        for action in command._actions:
            for option in action.option_strings:
                if option not in ("-h", "--help"):
                    assert f"`{option}`" in text, f"{name} {option} missing from docs/cli.md"


def _offending_lines():
    hits = []
    for folder in CODE_DIRS:
        for path in sorted((ROOT / folder).rglob("*")):
            if not path.is_file() or path.suffix not in TEXT_SUFFIXES \
                    or "__pycache__" in path.parts:
                continue
            for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
                if OUTSIDE.search(line):
                    hits.append(f"{path.relative_to(ROOT)}:{number}: {line.strip()}")
    return hits


def test_no_reference_to_files_outside_the_repository():
    hits = _offending_lines()
    assert not hits, (
        "code, docstrings and help texts must refer to docs/conventions.md (or another file "
        f"in the repository), not to the design notes outside it; {len(hits)} line(s):\n"
        + "\n".join(hits))


def test_readme_links_the_docs():
    readme = (ROOT / "README.md").read_text()
    for name in ("docs/conventions.md", "docs/architecture.md", "docs/cli.md"):
        assert f"({name})" in readme, f"README.md does not link {name}"
        assert (ROOT / name).is_file()
