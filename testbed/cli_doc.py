"""``docs/cli.md``, generated from the argument parser (:func:`testbed.cli.build_parser`).

Regenerate after any change to the command line::

    python -m testbed.cli_doc docs/cli.md

``tests/test_docs.py`` fails when the committed file differs from :func:`cli_markdown`.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from testbed.cli import build_parser

__all__ = ["cli_markdown", "main"]

#: Width of the usage lines (fixed, so the text does not depend on the terminal).
USAGE_WIDTH = 92
REGENERATE = "python -m testbed.cli_doc docs/cli.md"


def _subcommands(parser):
    """(name, help, sub-parser) of every sub-command, in the order they were added."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            helps = {a.dest: a.help for a in action._choices_actions}
            return [(name, helps.get(name, ""), sub) for name, sub in action.choices.items()]
    return []


def _usage(parser):
    formatter = argparse.HelpFormatter(parser.prog, width=USAGE_WIDTH)
    formatter.add_usage(parser.usage, parser._actions, parser._mutually_exclusive_groups)
    return formatter.format_help().strip()


def _expand(text, action, prog):
    """A help string with argparse's ``%(name)s`` fields filled in, as ``--help`` shows it."""
    if not text:
        return ""
    params = {k: v for k, v in vars(action).items() if v is not argparse.SUPPRESS}
    params["prog"] = prog
    for key, value in list(params.items()):
        if hasattr(value, "__name__"):
            params[key] = value.__name__
    if params.get("choices") is not None:
        params["choices"] = ", ".join(str(c) for c in params["choices"])
    return text % params


def _cell(text):
    return " ".join(str(text).split()).replace("|", "\\|")


def _name(action):
    if action.option_strings:
        return ", ".join(f"`{o}`" for o in action.option_strings)
    return f"`{action.metavar or action.dest}`"


def _value(action):
    if not action.option_strings:
        return "positional"
    if action.nargs == 0:
        return "flag"
    if action.choices is not None:
        return " \\| ".join(f"`{c}`" for c in action.choices)
    return f"`{action.metavar or action.dest.upper()}`"


def _default(action):
    if action.required:
        return "required"
    if action.nargs == 0 or action.default in (None, argparse.SUPPRESS):
        return ""
    return f"`{action.default}`"


def _arguments_table(parser):
    rows = ["| argument | value | default | description |", "|---|---|---|---|"]
    for action in parser._actions:
        if isinstance(action, (argparse._HelpAction, argparse._SubParsersAction)):
            continue
        rows.append(f"| {_name(action)} | {_value(action)} | {_default(action)} | "
                    f"{_cell(_expand(action.help, action, parser.prog))} |")
    return rows if len(rows) > 2 else ["No arguments."]


def cli_markdown(parser=None):
    """The text of ``docs/cli.md``.

    Parameters
    ----------
    parser : argparse.ArgumentParser, optional
        Default :func:`testbed.cli.build_parser`.

    Returns
    -------
    str
        Markdown: the program's description, a table of the sub-commands, then per
        sub-command its usage line and a table of its arguments (value, default, help).
    """
    parser = build_parser() if parser is None else parser
    commands = _subcommands(parser)
    lines = ["# Command line", "",
             f"<!-- Generated from testbed.cli.build_parser(); do not edit. "
             f"Regenerate: {REGENERATE} -->", "",
             _cell(parser.description or ""), "",
             "```", _usage(parser), "```", "",
             "Every command also takes `-h` / `--help`.", "",
             "| command | does |", "|---|---|"]
    lines += [f"| [`{name}`](#{parser.prog}-{name}) | {_cell(text)} |"
              for name, text, _ in commands]
    lines.append("")
    for name, text, sub in commands:
        lines += [f"## {parser.prog} {name}", "", _cell(text), "",
                  "```", _usage(sub), "```", ""]
        if sub.description:
            lines += [_cell(sub.description), ""]
        lines += _arguments_table(sub) + [""]
    return "\n".join(lines)


def main(argv=None):
    """Write :func:`cli_markdown` to the path given (standard output without one)."""
    argv = sys.argv[1:] if argv is None else argv
    text = cli_markdown()
    if argv:
        Path(argv[0]).write_text(text)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
