"""Command line: ``python3 -m MTMWorkbench <command> ...``.

Each sub-command is a module of this package with ``HELP`` (one line),
``add_arguments(parser)`` and ``run(args) -> int``; adding a module to ``COMMANDS``
is all it takes to add a command. Errors a user can fix (:class:`MTMError`) print one
line on stderr and exit with code 2, never a traceback.
"""

import argparse
import importlib
import sys

from MTMWorkbench import __version__
from MTMWorkbench.errors import MTMError

COMMANDS = ("info", "measure", "sections", "landmarks", "pieces", "mesh", "flatten", "run")

EXIT_USER_ERROR = 2


def build_parser():
    parser = argparse.ArgumentParser(
        prog="python3 -m MTMWorkbench",
        description="Made-to-measure garment prototype patterns from 3D body scans.",
    )
    parser.add_argument("--version", action="version", version=f"MTM Workbench {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name in COMMANDS:
        try:
            module = importlib.import_module(f"MTMWorkbench.cli.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"MTMWorkbench.cli.{name}":
                raise
            continue  # a command still being written is simply not offered
        command = sub.add_parser(name, help=module.HELP, description=module.HELP)
        module.add_arguments(command)
        command.set_defaults(run=module.run)
    return parser


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.run(args) or 0)
    except MTMError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_USER_ERROR
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
