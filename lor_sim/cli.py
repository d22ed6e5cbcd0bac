"""The ``lor-sim`` command line: argparse subcommands over :mod:`lor_sim.api`.

The parser is generated from :data:`lor_sim.options.COMMANDS`: each subcommand's options
are the keyword arguments of the API function it names (``record-demo`` ->
``lor_sim.api.record_demo``), with the same defaults; that function does the work and
returns the dict ``--json`` writes, with the summary printed here.  Bad input (a
malformed file, an unknown method, a negative count, an output folder that does not
exist, a GL backend that does not load) prints one line beginning ``error:`` on stderr
and exits with status 2, with no traceback and no output file written.  The API's errors
name its parameters in backticks (``jitter``, ``world='physics'``); that line names the
command's flags instead (:func:`on_command_line`).  Help texts are plain text, escaped
here for argparse's ``%`` formatting.
"""

from __future__ import annotations

import argparse
import re
import sys
from typing import Sequence

from lor_sim.options import COMMANDS, GROUPS, NO_DEFAULT

EXIT_BAD_INPUT = 2


class CLIError(Exception):
    """A user error: printed as ``error: <message>``, exit status 2."""


class _HelpFormatter(argparse.HelpFormatter):
    """Every option's help ends with its default, where it has one worth showing."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        default = action.default
        if default is None or default is argparse.SUPPRESS or action.nargs == 0 or not action.option_strings:
            return text
        shown = " ".join(map(str, default)) if isinstance(default, (list, tuple)) else default
        return f"{text} (default: {shown})"


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", _HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> None:  # one line, no usage dump
        raise CLIError(f"{self.prog}: {message}")


def _argument_type(parse):
    """``parse`` (text -> value, ``ValueError`` saying what it expected) as an argparse type."""

    def convert(text: str):
        try:
            return parse(text)
        except ValueError as err:
            raise argparse.ArgumentTypeError(str(err)) from None

    convert.__name__ = parse.__name__
    return convert


def _escaped(text: str) -> str:
    """``text`` as argparse's help, which it formats with ``%`` (``90 %`` -> ``90 %%``)."""
    return text.replace("%", "%%")


def _add(parser: argparse.ArgumentParser, option) -> None:
    if option.switch:
        parser.add_argument(option.flag, dest=option.name, help=_escaped(option.help),
                            action="store_false" if option.default else "store_true")
        return
    kwargs = {"help": _escaped(option.help), "metavar": option.metavar, "choices": option.choices,
              "nargs": option.nargs}
    if option.type is not None:
        kwargs["type"] = _argument_type(option.type)
    if not option.positional:
        default = None if option.default is NO_DEFAULT else option.default
        kwargs.update(dest=option.name, required=option.required or option.default is NO_DEFAULT,
                      default=list(default) if isinstance(default, tuple) else default)
    parser.add_argument(option.flag, **{k: v for k, v in kwargs.items() if v is not None})


def build_parser() -> argparse.ArgumentParser:
    """The ``lor-sim`` parser; each subcommand's ``handler`` names its :mod:`lor_sim.api` function."""
    parser = _Parser(prog="lor-sim", description="Learning by observation and reinforcement on the recycling game.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    groups = {}
    for name, command in COMMANDS.items():
        group, _, leaf = name.rpartition(" ")
        if group and group not in groups:
            parent = sub.add_parser(group, help=_escaped(GROUPS[group]), description=GROUPS[group])
            groups[group] = parent.add_subparsers(dest="subcommand", required=True, parser_class=_Parser)
        p = (groups[group] if group else sub).add_parser(leaf, help=_escaped(command.help),
                                                         description=command.help)
        p.set_defaults(handler=command.handler, **command.fixed)
        for option in command.options:
            _add(p, option)
    return parser


def _user_errors() -> tuple[type[BaseException], ...]:
    from lor_sim.io import OutputPathError
    from lor_sim.lor.demonstration import DemonstrationError
    from lor_sim.render.backend import GLBackendUnavailable

    return (CLIError, DemonstrationError, OutputPathError, GLBackendUnavailable, ValueError, KeyError,
            FileNotFoundError)


PARAMETER = re.compile(r"`([a-z_][a-z0-9_]*)(?:=([^`]*))?`")
"""A parameter as an API error names it: ``jitter`` or ``world='physics'`` in backticks."""


def on_command_line(message: str, command: str | None = None) -> str:
    """``message`` with each parameter it names in backticks written as the flag of ``command``'s
    option of that name (else of any command's): ``jitter`` -> ``--jitter``, ``world='physics'``
    -> ``--world physics``, ``demo=FILE`` -> ``--demo FILE``, a switch (``progress``) its flag
    alone (``--no-progress``), a positional its metavar.  A name no option has is left as it is."""
    options = {o.name: o for spec in reversed(COMMANDS.values()) for o in spec.options}
    options.update({o.name: o for o in COMMANDS[command].options} if command in COMMANDS else {})

    def flag(match: re.Match) -> str:
        option, value = options.get(match[1]), match[2]
        if option is None:
            return match[0]
        word = option.metavar if option.positional else option.flag
        if value is None or option.switch:
            return word
        if len(value) > 1 and value[0] == value[-1] and value[0] in "'\"":
            value = value[1:-1]
        return f"{word} {value}"

    return PARAMETER.sub(flag, message)


def main(argv: Sequence[str] | None = None) -> int:
    command = None
    try:
        args = vars(build_parser().parse_args(argv))
        handler = args.pop("handler")
        command = " ".join(filter(None, (args.pop("command"), args.pop("subcommand", None))))
        from lor_sim import api

        report = getattr(api, handler)(**args)
        if report.text:
            print(report.text)
    except _user_errors() as err:
        message = err.args[0] if isinstance(err, KeyError) and err.args else str(err)
        print(f"error: {' '.join(on_command_line(str(message), command).split())}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
