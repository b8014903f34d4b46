"""No traceback from the command line, ever: one line on stderr and an exit code for every
failure (2 the user's, 3 internal, 130 interrupted); ``--debug`` shows the traceback."""

import os
import subprocess

import pytest

from conftest import PYTHON, ROOT, run_cli

from MTMWorkbench import cli
from MTMWorkbench.cli import build_parser, main
from MTMWorkbench.errors import GeometryError

SQUARE = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0.2\nf 1 2 4\nf 1 4 3\n"


@pytest.fixture
def square(tmp_path):
    path = tmp_path / "square.obj"
    path.write_text(SQUARE)
    return path


def failing(error):
    def run(args):
        raise error
    return run


def one_line(err):
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


@pytest.mark.parametrize("error, shown", [
    (ValueError("attempt to get argmin of an empty sequence"),
     "ValueError: attempt to get argmin of an empty sequence"),
    (RuntimeError("two\nlines"), "RuntimeError: two lines"),
    (AssertionError(), "AssertionError"),
])
def test_an_unexpected_exception_is_one_line_with_exit_3(monkeypatch, capsys, square, error, shown):
    monkeypatch.setattr("MTMWorkbench.cli.flatten.run", failing(error))
    assert main(["flatten", str(square), "out.obj"]) == 3
    line = one_line(capsys.readouterr().err)
    assert line.startswith(f"internal error in flatten ({shown}, at ")
    assert line.endswith("); run with --debug for the traceback")
    assert "test_cli_errors.py" not in line  # the place is the innermost frame of the package


def test_the_place_named_is_the_innermost_frame_of_the_package(monkeypatch, capsys, square):
    def broken(*args, **kwargs):
        return [][0]  # IndexError raised here, under a frame of the package
    monkeypatch.setattr("MTMWorkbench.cli.flatten.read_scan", broken)
    assert main(["flatten", str(square), "out.obj"]) == 3
    line = one_line(capsys.readouterr().err)
    assert "(IndexError: list index out of range, at cli/flatten.py:" in line


def test_a_long_message_is_cut(monkeypatch, capsys, square):
    monkeypatch.setattr("MTMWorkbench.cli.flatten.run", failing(ValueError("x" * 5000)))
    assert main(["flatten", str(square), "out.obj"]) == 3
    assert len(one_line(capsys.readouterr().err)) < 500


@pytest.mark.parametrize("where", ["before", "after"])
def test_debug_prints_the_traceback_and_keeps_the_exit_codes(monkeypatch, capsys, square, where):
    for error, code in ((RuntimeError("boom"), 3), (GeometryError("flatten", "bad piece"), 2)):
        monkeypatch.setattr("MTMWorkbench.cli.flatten.run", failing(error))
        argv = ["flatten", str(square), "out.obj"]
        argv = ["--debug", *argv] if where == "before" else [*argv, "--debug"]
        assert main(argv) == code
        err = capsys.readouterr().err
        assert err.startswith("Traceback (most recent call last):")
        last = err.strip().splitlines()[-1]
        assert ("internal error in flatten (RuntimeError: boom" in last if code == 3
                else last == "error: flatten: bad piece")
        assert "run with --debug" not in err


def test_debug_is_read_before_or_after_the_command(square):
    parser = build_parser()
    assert parser.parse_args(["--debug", "flatten", str(square), "o.obj"]).debug
    assert parser.parse_args(["flatten", str(square), "o.obj", "--debug"]).debug
    assert not parser.parse_args(["flatten", str(square), "o.obj"]).debug


def test_user_errors_stay_one_line_with_exit_2(monkeypatch, capsys, square):
    monkeypatch.setattr("MTMWorkbench.cli.flatten.run", failing(GeometryError("stage", "problem")))
    assert main(["flatten", str(square), "out.obj"]) == 2
    assert one_line(capsys.readouterr().err) == "error: stage: problem"


def test_an_output_folder_that_is_missing_or_read_only_is_one_line(monkeypatch, capsys, square, tmp_path):
    missing = tmp_path / "no" / "such" / "folder"
    assert main(["flatten", str(square), str(missing / "flat.obj")]) == 2
    line = one_line(capsys.readouterr().err)
    assert line == f"error: {missing}: cannot write a file in this folder (No such file or directory)"
    assert not missing.exists()
    # Read-only (root writes anyway, so the refusal is simulated where it happens).
    read_only = tmp_path / "read-only"

    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied", str(read_only / ".tmp-abc123flat.obj"))
    monkeypatch.setattr("tempfile.mkstemp", refuse)
    assert main(["flatten", str(square), str(read_only / "flat.obj")]) == 2
    line = one_line(capsys.readouterr().err)
    assert line == f"error: {read_only}: cannot write a file in this folder (Permission denied)"


def test_an_output_that_is_a_folder_is_one_line(capsys, square, tmp_path):
    assert main(["flatten", str(square), str(tmp_path)]) == 2
    assert one_line(capsys.readouterr().err) == f"error: {tmp_path}: Is a directory"


def test_other_os_errors_memory_and_interrupts(monkeypatch, capsys, square):
    cases = [(OSError(28, "No space left on device"), 2, "error: flatten: No space left on device"),
             (MemoryError(), 2, "error: flatten: out of memory"),
             (KeyboardInterrupt(), 130, "interrupted")]
    for error, code, start in cases:
        monkeypatch.setattr("MTMWorkbench.cli.flatten.run", failing(error))
        assert main(["flatten", str(square), "out.obj"]) == code
        assert one_line(capsys.readouterr().err).startswith(start)
    monkeypatch.setattr("MTMWorkbench.cli.flatten.run", failing(BrokenPipeError()))
    assert main(["flatten", str(square), "out.obj"]) == cli.EXIT_BROKEN_PIPE
    assert capsys.readouterr().err == ""


def test_a_command_module_that_fails_to_import_is_one_line(monkeypatch, capsys):
    real = cli.importlib.import_module

    def broken(name, *args):
        if name == "MTMWorkbench.cli.flatten":
            raise ImportError("cannot import name 'X' from 'MTMWorkbench.core.torso'")
        return real(name, *args)
    monkeypatch.setattr(cli.importlib, "import_module", broken)
    assert main(["info", "scan.xyz"]) == 3
    assert one_line(capsys.readouterr().err).startswith(
        "internal error in startup (ImportError: cannot import name 'X'")
    assert main(["--debug", "info", "scan.xyz"]) == 3
    assert "Traceback" in capsys.readouterr().err


def test_usage_errors_still_exit_2_through_argparse(capsys):
    for argv in ([], ["info"], ["nonsense"], ["flatten", "a.obj"]):
        with pytest.raises(SystemExit) as stop:
            main(argv)
        assert stop.value.code == 2
        assert "usage:" in capsys.readouterr().err


# ----------------------------------------------------------- as a user runs it


def test_cli_user_error_and_debug_through_python_m(tmp_path, square):
    missing = tmp_path / "missing" / "flat.obj"
    result = run_cli("flatten", square, missing)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert result.stderr.strip() == (f"error: {missing.parent}: cannot write a file in this folder "
                                     "(No such file or directory)")
    closed = tmp_path / "closed.obj"
    closed.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4 3\n")
    result = run_cli("flatten", closed, tmp_path / "flat.obj")
    assert result.returncode == 2 and len(result.stderr.strip().splitlines()) == 1
    assert "closed" in result.stderr and "Traceback" not in result.stderr
    result = run_cli("flatten", closed, tmp_path / "flat.obj", "--debug")
    assert result.returncode == 2 and "Traceback (most recent call last)" in result.stderr
    result = run_cli("flatten")
    assert result.returncode == 2 and "usage:" in result.stderr


def run_cli_with_fault(tmp_path, error, *args):
    """``python3 -m MTMWorkbench ARGS`` with ``flatten``'s run replaced by one raising
    ``error`` (a sitecustomize module on PYTHONPATH patches it at start-up)."""
    hook = tmp_path / "hook"
    hook.mkdir(exist_ok=True)
    (hook / "sitecustomize.py").write_text(
        "import MTMWorkbench.cli.flatten as command\n"
        "def run(args):\n"
        f"    raise {error}\n"
        "command.run = run\n")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(hook), str(ROOT)]))
    return subprocess.run([PYTHON, "-m", "MTMWorkbench", *map(str, args)], capture_output=True,
                          text=True, cwd=ROOT, env=env, timeout=120)


def test_cli_internal_error_through_python_m(tmp_path, square):
    error = 'ValueError("attempt to get argmin of an empty sequence")'
    result = run_cli_with_fault(tmp_path, error, "flatten", square, tmp_path / "flat.obj")
    assert result.returncode == 3, result.stderr
    line = one_line(result.stderr)
    assert line.startswith("internal error in flatten (ValueError: attempt to get argmin of an "
                           "empty sequence")
    assert line.endswith("; run with --debug for the traceback")
    for debug in (["--debug", "flatten", square, tmp_path / "flat.obj"],
                  ["flatten", square, tmp_path / "flat.obj", "--debug"]):
        result = run_cli_with_fault(tmp_path, error, *debug)
        assert result.returncode == 3
        assert result.stderr.startswith("Traceback (most recent call last):")
        assert "ValueError: attempt to get argmin of an empty sequence" in result.stderr


def test_cli_stdout_closed_early_is_quiet(tmp_path, square):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    process = subprocess.Popen([PYTHON, "-m", "MTMWorkbench", "flatten", str(square),
                                str(tmp_path / "flat.obj")], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, cwd=ROOT, env=env)
    process.stdout.close()  # the reader goes away before a line is written
    err = process.stderr.read().decode()
    assert process.wait(timeout=120) == cli.EXIT_BROKEN_PIPE
    assert err == ""
