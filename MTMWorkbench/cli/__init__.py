"""Command line: ``python3 -m MTMWorkbench <command> ...``.

Each sub-command is a module of this package with ``HELP`` (one line),
``add_arguments(parser)`` and ``run(args) -> int``; adding a module to ``COMMANDS``
is all it takes to add a command.

No traceback, ever, unless asked for with ``--debug`` (before or after the command):
every failure is one line on stderr.

=====  ==================================================================================
exit   what
=====  ==================================================================================
0      done
1      ``batch`` only: the batch ran, and some of its scans failed (their rows say why)
2      an error the user can fix: bad input (:class:`MTMError`, ``error: <where>: <problem>``),
       a file or folder that cannot be written or read (``OSError``), too little memory,
       or a usage error (argparse)
3      an internal error (a bug): ``internal error in <command> (<type>: <message>, at
       <file>:<line>); run with --debug for the traceback``
130    interrupted (Ctrl-C)
141    stdout closed early (``... | head``): nothing more is said
=====  ==================================================================================

With ``--debug`` the full traceback is printed before the line; the exit codes stay.
"""

import argparse
import importlib
import os
import sys
import traceback

from MTMWorkbench import __version__
from MTMWorkbench.errors import MTMError

COMMANDS = ("info", "measure", "sections", "landmarks", "pieces", "mesh", "flatten", "run", "diagnose", "batch")

EXIT_USER_ERROR = 2
EXIT_INTERNAL_ERROR = 3
EXIT_INTERRUPTED = 130
EXIT_BROKEN_PIPE = 141
# atomic_write's temporary file next to an output (MTMWorkbench.core.atomic)
_TEMPORARY_PREFIX = ".tmp-"
_PACKAGE_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
_LONGEST_MESSAGE = 300
DEBUG_HELP = "on an error, print the full traceback too (exit codes unchanged)"


def build_parser():
    parser = argparse.ArgumentParser(
        prog="python3 -m MTMWorkbench",
        description="Made-to-measure garment prototype patterns from 3D body scans.",
    )
    parser.add_argument("--version", action="version", version=f"MTM Workbench {__version__}")
    parser.add_argument("--debug", action="store_true", help=DEBUG_HELP)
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
        # also after the command; SUPPRESS keeps a --debug given before it
        command.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help=DEBUG_HELP)
        command.set_defaults(run=module.run)
    return parser


def main(argv=None):
    """Run one command; its exit code (see the module's table). Never raises, apart from
    argparse's SystemExit (usage errors, ``--help``, ``--version``)."""
    argv = sys.argv[1:] if argv is None else [str(a) for a in argv]
    debug = "--debug" in argv  # until the parser has read it (it may fail to build)
    command = "startup"
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        debug, command = args.debug, args.command
        return int(args.run(args) or 0)
    except MTMError as exc:
        return _fail(f"error: {exc}", EXIT_USER_ERROR, debug)
    except KeyboardInterrupt:
        return _fail("interrupted", EXIT_INTERRUPTED, debug)
    except BrokenPipeError:
        # the reader of stdout has gone (``| head``): quietly stop, and keep Python from
        # complaining when it flushes stdout at exit
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
            os.close(devnull)
        except (OSError, ValueError):  # stdout is no file (captured, replaced)
            pass
        return EXIT_BROKEN_PIPE
    except OSError as exc:
        return _fail(f"error: {_os_error_line(exc, command)}", EXIT_USER_ERROR, debug)
    except MemoryError:
        return _fail(f"error: {command}: out of memory (the input is too large for this machine, "
                     "or other programs hold the memory)", EXIT_USER_ERROR, debug)
    except Exception as exc:  # noqa: BLE001 - the one place every unexpected error ends
        return _fail(_internal_error_line(exc, command), EXIT_INTERNAL_ERROR, debug,
                     hint=" run with --debug for the traceback")


def _fail(line, code, debug, hint=""):
    """Print the traceback (with --debug) and the one line; return the exit code."""
    if debug:
        traceback.print_exc(file=sys.stderr)
        hint = ""
    print(line + (";" + hint if hint else ""), file=sys.stderr)
    return code


def _one_line(text):
    text = " ".join(str(text).split())
    return text if len(text) <= _LONGEST_MESSAGE else text[:_LONGEST_MESSAGE - 3] + "..."


def _os_error_line(exc, command):
    """``<file>: <reason>`` for an OSError (``<command>: <reason>`` when it names no file),
    naming the folder where an atomic write's temporary file could not be made (a missing
    or read-only output folder)."""
    reason = exc.strerror or _one_line(exc) or type(exc).__name__
    name = exc.filename2 if exc.filename2 is not None else exc.filename
    if name is None:
        return _one_line(f"{command}: {reason}")
    name = os.fsdecode(name) if isinstance(name, (str, bytes, os.PathLike)) else str(name)
    folder, base = os.path.split(name)
    if base.startswith(_TEMPORARY_PREFIX):
        return _one_line(f"{folder or '.'}: cannot write a file in this folder ({reason})")
    return _one_line(f"{name}: {reason}")


def _internal_error_line(exc, command):
    """``internal error in <command> (<type>: <message>, at <file>:<line>)``: the place
    is the innermost frame in this package."""
    what = type(exc).__name__
    message = _one_line(exc)
    if message:
        what += f": {message}"
    place = None
    for frame in traceback.extract_tb(exc.__traceback__):
        if os.path.abspath(frame.filename).startswith(_PACKAGE_DIR + os.sep):
            place = f"{os.path.relpath(frame.filename, _PACKAGE_DIR)}:{frame.lineno}"
    if place:
        what += f", at {place}"
    return f"internal error in {command} ({what})"
