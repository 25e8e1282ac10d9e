"""Requirements 3, 4 and 5: bad arguments, unusable outputs and KBs, refused up front.

Each case runs the `grasper` command line (in process) on a KB holding real learned
knowledge and asserts: a non-zero status, a one-line message saying what is wrong and
no traceback, that no trial ran, and that nothing learned was lost or changed.
"""

from __future__ import annotations

import os
import subprocess
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

from grasper.cli import main
from tests.faults.conftest import assert_nothing_lost, learned_bytes


def run_cli(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    try:
        code = main(argv)
    except SystemExit as err:  # argparse reports a bad argument by exiting with status 2
        code = int(err.code or 0)
    out, err = capsys.readouterr()
    return code, out, err


@contextmanager
def unwritable(folder: Path) -> Iterator[Path]:
    """Make ``folder`` one this process cannot create files in (chmod, or chattr +i as root)."""
    if os.geteuid() != 0:
        folder.chmod(0o555)
        try:
            yield folder
        finally:
            folder.chmod(0o755)
        return
    if subprocess.run(["chattr", "+i", str(folder)], capture_output=True).returncode != 0:
        pytest.skip("root without chattr +i: no way to make a folder unwritable")
    try:
        yield folder
    finally:
        subprocess.run(["chattr", "-i", str(folder)], check=True)


# (case id, arguments after the command; {kb} is the learned KB, {tmp} a scratch folder,
#  the status, a piece of the message)
TRIALS_CASES = [
    ("trials-zero", ["--trials", "0"], 2, "--trials: expected a whole number of trials from 1"),
    ("trials-negative", ["--trials", "-1"], 2, "--trials: expected a whole number of trials from 1"),
    ("trials-not-a-number", ["--trials", "ten"], 2, "--trials: expected a whole number of trials"),
    ("trials-too-many", ["--trials", "1000000000"], 2, "--trials: expected a whole number of trials"),
    ("seed-negative", ["--seed", "-3"], 2, "--seed: expected a seed from 0"),
    ("seed-too-large", ["--seed", str(2**40)], 2, "--seed: expected a seed from 0"),
    ("piece-size-zero", ["--piece-size", "0"], 2, "--piece-size: expected a size from 10 to 150 mm"),
    ("piece-size-nan", ["--piece-size", "nan"], 2, "--piece-size: expected a size"),
    ("piece-size-inf", ["--piece-size", "inf"], 2, "--piece-size: expected a size"),
    ("piece-size-1e300", ["--piece-size", "1e300"], 2, "--piece-size: expected a size"),
    ("port-without-images", ["--port", "/dev/ttyUSB0"], 2, "--port: a real arm needs camera images"),
    ("images-without-port", ["--images", "{tmp}"], 2, "--images: camera images are read only for a real arm"),
    ("port-empty", ["--port", "", "--images", "{tmp}"], 2, "--port: expected a serial device"),
    ("images-missing", ["--port", "/dev/ttyUSB0", "--images", "{tmp}/none"], 2, "--images: "),
    ("rerun-at-a-folder", ["--rerun", "{tmp}"], 2, "--rerun: '{tmp}' is a folder"),
    ("json-at-a-folder", ["--json", "{tmp}"], 2, "--json: '{tmp}' is a folder"),
    ("json-at-a-device", ["--json", "/dev/null"], 2, "--json: '/dev/null' is a character device"),
    ("json-over-the-learned-file", ["--json", "{kb}/learned.pl"], 2, "inside the knowledge base folder"),
    ("rerun-inside-the-kb", ["--rerun", "{kb}/run.rrd"], 2, "inside the knowledge base folder"),
    ("json-at-a-symlink", ["--json", "{tmp}/link.json"], 2, "is a symbolic link"),
    ("json-png-is-the-json", ["--json", "{tmp}/out.png"], 2, "is also --json"),
    ("rerun-is-the-json", ["--json", "{tmp}/out.json", "--rerun", "{tmp}/out.json"], 2, "is also --json"),
    ("rerun-is-the-png", ["--json", "{tmp}/out.json", "--rerun", "{tmp}/out.png"], 2, "is also the learning curve"),
    ("json-under-a-file", ["--json", "{tmp}/afile/out.json"], 2, "is not a folder"),
    ("kb-is-a-file", ["--kb", "{tmp}/afile"], 2, "--kb: '{tmp}/afile' is a file"),
    ("kb-under-a-file", ["--kb", "{tmp}/afile/kb"], 2, "is not a folder"),
    ("pieces-missing-folder", ["--pieces", "{tmp}/none"], 2, "--pieces: '{tmp}/none' is missing"),
    ("pieces-a-file", ["--pieces", "{tmp}/afile"], 2, "--pieces: "),
    ("clutter-unknown", ["--clutter", "mud"], 2, "--clutter: invalid choice"),
    ("method-unknown", ["--method", "magic"], 2, "--method: invalid choice"),
]


@pytest.mark.parametrize(("case", "args", "status", "says"), TRIALS_CASES, ids=[c[0] for c in TRIALS_CASES])
def test_trials_refuses_bad_input_before_any_trial(learned_kb: Path, tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str], case: str,
                                                   args: list[str], status: int, says: str) -> None:
    scratch = tmp_path / "scratch"
    scratch.mkdir()
    (scratch / "afile").write_text("not a folder")
    (scratch / "real.json").write_text("{}")
    (scratch / "link.json").symlink_to(scratch / "real.json")
    subst = {"{kb}": str(learned_kb), "{tmp}": str(scratch)}
    argv = ["trials", "--kb", str(learned_kb), "--no-progress"]
    for a in args:
        for k, v in subst.items():
            a = a.replace(k, v)
        argv.append(a)
    for k, v in subst.items():
        says = says.replace(k, v)
    before = learned_bytes(learned_kb)
    code, out, err = run_cli(argv, capsys)
    assert code == status, (out, err)
    assert says in err, err
    assert "Traceback" not in err and "Traceback" not in out
    assert "success by window" not in out  # no trial ran
    assert learned_bytes(learned_kb) == before
    assert (scratch / "real.json").read_text() == "{}" and (scratch / "link.json").is_symlink()


OTHER_CASES = [
    ("explain-trial-negative", ["explain", "--trial", "-1"], "--trial: expected a scene index"),
    ("explain-seed-not-a-number", ["explain", "--seed", "x"], "--seed: expected a seed"),
    ("explain-piece-size-nan", ["explain", "--piece-size", "nan"], "--piece-size: expected a size"),
    ("compare-seeds-empty", ["compare", "--seeds", ","], "--seeds: expected comma-separated seeds"),
    ("compare-seeds-twice", ["compare", "--seeds", "1,1"], "--seeds: a seed is given twice"),
    ("compare-baseline-unknown", ["compare", "--baselines", "oracle"], "--baselines: expected comma-separated names"),
    ("compare-clutter-unknown", ["compare", "--clutter", "low,mud"], "--clutter: expected comma-separated names"),
    ("compare-workers-negative", ["compare", "--workers", "-1"], "--workers: expected a number of workers"),
    ("compare-transfer-trials-zero", ["compare", "--transfer-trials", "0"], "--transfer-trials: expected"),
    ("compare-transfer-missing", ["compare", "--transfer", "{tmp}/none"], "--transfer: "),
    ("compare-json-at-a-folder", ["compare", "--json", "{tmp}"], "--json: '{tmp}' is a folder"),
    ("bench-seeds-not-numbers", ["bench", "--seeds", "a,b"], "--seeds: expected a seed"),
    ("bench-json-at-a-device", ["bench", "--json", "/dev/zero"], "is a character device"),
    ("repl-records-missing", ["repl", "--records", "{tmp}/none.json"], "--records: cannot read"),
    ("repl-records-not-json", ["repl", "--records", "{tmp}/afile"], "--records: '{tmp}/afile' is not JSON"),
    ("demo-trials-zero", ["demo", "--trials", "0"], "--trials: expected a whole number of trials"),
    ("demo-kb-is-a-file", ["demo", "--kb", "{tmp}/afile"], "--kb: "),
]


@pytest.mark.parametrize(("case", "args", "says"), OTHER_CASES, ids=[c[0] for c in OTHER_CASES])
def test_every_command_checks_its_arguments_where_they_are_parsed(learned_kb: Path, tmp_path: Path,
                                                                  capsys: pytest.CaptureFixture[str],
                                                                  case: str, args: list[str], says: str) -> None:
    (tmp_path / "afile").write_text("not JSON, not a folder")
    argv = [a.replace("{tmp}", str(tmp_path)) for a in args]
    before = learned_bytes(learned_kb)
    code, out, err = run_cli(argv, capsys)
    assert code == 2, (out, err)
    assert says.replace("{tmp}", str(tmp_path)) in err, err
    assert "Traceback" not in err
    assert learned_bytes(learned_kb) == before


def test_an_unwritable_kb_fails_a_learning_run_before_its_first_trial(
        learned_kb: Path, capsys: pytest.CaptureFixture[str]) -> None:
    before = learned_bytes(learned_kb)
    with unwritable(learned_kb):
        code, out, err = run_cli(["trials", "--trials", "3", "--kb", str(learned_kb), "--no-progress"], capsys)
    assert code == 2
    assert f"the knowledge base folder {learned_kb} cannot be written" in err and "--no-learn" in err, err
    assert "success by window" not in out and "Traceback" not in err
    assert learned_bytes(learned_kb) == before


def test_an_output_in_an_unwritable_folder_is_refused_up_front(
        learned_kb: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    before = learned_bytes(learned_kb)
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    with unwritable(out_dir):
        code, out, err = run_cli(["trials", "--kb", str(learned_kb), "--json", str(out_dir / "out.json")], capsys)
    assert code == 2
    assert f"--json {out_dir / 'out.json'}: the folder {out_dir} cannot be written" in err, err
    assert learned_bytes(learned_kb) == before


def test_a_learned_file_that_does_not_load_fails_the_run_with_its_line(
        learned_kb: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = learned_kb / "learned.pl"
    text = path.read_text().replace("learned_generation(opening_width, 1)",
                                    "learned_generation(opening_width, one)")
    path.write_text(text)
    line = next(i for i, x in enumerate(text.splitlines(), 1)
                if x.startswith("learned_generation(opening_width, one)"))
    before = learned_bytes(learned_kb)
    code, out, err = run_cli(["trials", "--kb", str(learned_kb), "--no-progress"], capsys)
    assert code == 2
    assert f"learned.pl:{line}: the validator rejected learned_generation(opening_width,one)" in err, err
    assert "The file was kept as" in err and "Traceback" not in err
    assert_nothing_lost(before, learned_kb)


def test_a_learned_file_that_is_a_folder_fails_the_run_with_a_message(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "learned.pl").mkdir()
    code, out, err = run_cli(["trials", "--kb", str(tmp_path), "--no-progress"], capsys)
    assert code == 2
    assert "is a folder, not a regular file" in err and "Traceback" not in err
    assert (tmp_path / "learned.pl").is_dir()
