"""The `grasper` command line: trials, explain, repl, emulator, compare, sweep, fleet, bench, demo.

Every subcommand has `--help`.  Heavy modules are imported only by the subcommand that
needs them, so `grasper --help` is instant.
"""

from __future__ import annotations

import argparse
import logging
import os
import sys
from pathlib import Path

from grasper import cli_types as T
from grasper.errors import GrasperError

__all__ = ["main", "build_parser"]

REPO_ROOT = Path(__file__).resolve().parent.parent
DEFAULT_KB = REPO_ROOT / "kb"
RECORDINGS = REPO_ROOT / "recordings"


def _add_run_options(p: argparse.ArgumentParser, *, trials: int) -> None:
    p.add_argument("--trials", type=T.count, default=trials, metavar="N", help="number of grasp trials (default %(default)s)")
    p.add_argument("--seed", type=T.seed, default=1, metavar="S", help="seed of the workcell and the scenes (default %(default)s)")
    p.add_argument("--kb", type=T.kb_folder, default=DEFAULT_KB, metavar="DIR",
                   help="knowledge base to read and write (default: the repo's kb/)")
    p.add_argument("--fresh", action="store_true", help="start that KB from the initial knowledge (learned files are set aside, not deleted)")
    p.add_argument("--no-learn", action="store_true", help="never refine: the paper's non-tuning runs (fixed baseline)")
    p.add_argument("--no-hand-eye", action="store_true",
                   help="neither use nor learn the workcell's camera-to-arm offset (grasper.hand_eye; by default a "
                   "learning run puts each grasped piece back and looks again to learn it)")
    p.add_argument("--pieces", type=T.pieces, default="train", metavar="train|heldout|complex|DIR",
                   help="piece set: built-in training, held-out or complex set (thin limbs, deep concavities, "
                   "spirals, near-touching parts), or a folder of PNG silhouettes / JSON polygons")
    p.add_argument("--piece-size", type=T.piece_size_mm, default=60.0, metavar="MM",
                   help=f"longest side of imported pieces, {T.MIN_PIECE_MM:g} to {T.MAX_PIECE_MM:g} (default %(default)s mm)")
    p.add_argument("--clutter", choices=T.CLUTTER, default="none", help="neighbouring pieces around the target")
    p.add_argument("--json", type=T.output_file, metavar="FILE", help="write the trial records and summary as JSON (and a learning-curve PNG beside it)")
    p.add_argument("--rerun", type=T.output_file, metavar="FILE.rrd", help="write a rerun recording of every trial")
    p.add_argument("--port", type=T.port, metavar="DEVICE", help="a real RTX on this serial port (default: the emulated arm on a pseudo-terminal); needs --images")
    p.add_argument("--images", type=T.folder, metavar="DIR", help="with --port: read camera images from this folder instead of a frame grabber")
    p.add_argument("--method", choices=("grasper", "guaranteed", "montecarlo", "tabular"), default="grasper",
                   help="the planner: GRASPER (default) or a comparison baseline of design.md section 5")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def _add_grid_options(p: argparse.ArgumentParser, *, unit: str, pieces: str) -> None:
    """The grid of a paired evaluation: seeds x trials x clutter levels x piece sets."""
    p.add_argument("--seeds", type=T.seed_list, default=(1, 2, 3, 4, 5), metavar="S,S,...",
                   help="workcell seeds (default 1,2,3,4,5)")
    p.add_argument("--trials", type=T.count, default=60, metavar="N", help=f"trials a {unit} (default %(default)s)")
    p.add_argument("--clutter", type=T.choice_list(T.CLUTTER), default=("low",), metavar="LEVEL,...",
                   help="clutter levels: none, low, high (default low)")
    p.add_argument("--pieces", type=T.piece_sets, default=("train",), metavar="SET,...",
                   help=f"{pieces}: train, heldout, complex or a folder (default train)")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="grasper",
        description="GRASPER: grasp planning that learns uncertainty tolerance from its own failures "
        "(after Bennett & DeJong). Runs on a simulated UMI RTX workcell by default.",
    )
    parser.add_argument("-v", "--verbose", action="count", default=0, help="more logging (-vv for debug)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    p = sub.add_parser("trials", help="run grasp trials with learning (the main job)",
                       description="Run grasp trials: perceive, explain, execute on the (emulated) RTX, refine on failure.")
    _add_run_options(p, trials=20)

    p = sub.add_parser("demo", help="what `make demo` runs: fresh KB, 60 trials, low clutter, recordings/demo.*",
                       description="Fresh KB, 60 learning trials on the training pieces with low clutter, fixed seed; "
                       "writes recordings/demo.rrd, recordings/demo.json and recordings/demo.png.")
    p.add_argument("--trials", type=T.count, default=60, metavar="N")
    p.add_argument("--seed", type=T.seed, default=7, metavar="S")
    p.add_argument("--kb", type=T.kb_folder, default=DEFAULT_KB, metavar="DIR",
                   help="knowledge base the demo starts fresh and learns into (default: the repo's kb/)")

    p = sub.add_parser("explain", help="plan one scene and print the proof, the chosen parameters and why")
    p.add_argument("--seed", type=T.seed, default=1, metavar="S")
    p.add_argument("--kb", type=T.kb_folder, default=DEFAULT_KB, metavar="DIR")
    p.add_argument("--pieces", type=T.pieces, default="train", metavar="train|heldout|complex|DIR")
    p.add_argument("--piece-size", type=T.piece_size_mm, default=60.0, metavar="MM")
    p.add_argument("--clutter", choices=T.CLUTTER, default="none")
    p.add_argument("--trial", type=T.index, default=0, metavar="I", help="which scene of the seeded sequence (default 0)")

    p = sub.add_parser("repl", help="SWI-Prolog toplevel with the KB loaded and Python in-process")
    p.add_argument("--kb", type=T.kb_folder, default=DEFAULT_KB, metavar="DIR")
    p.add_argument("--records", type=T.json_file, metavar="FILE.json", help="trial records to load for the helpers")

    sub.add_parser("emulator", help="run the emulated RTX controller on a pseudo-terminal and print its path",
                   add_help=False)

    p = sub.add_parser("compare", help="the paired evaluation: learning vs --no-learn (and baselines) on the same seeded scenes",
                       description="Run the same seeded scene sequence with learning and with learning off from the "
                       "initial KB (the fixed baseline), optionally with the design.md baselines, for several workcell "
                       "seeds; then the learned KBs with learning off on held-out pieces against the initial KB. "
                       "Prints the paired table (success with 95% Wilson intervals, failures by expectation and by "
                       "outcome, trials to a rolling 90%, preferences learned, tunings), writes the JSON and a plot "
                       "of the learning curves with their bands.")
    _add_grid_options(p, unit="run", pieces="piece sets to learn on")
    p.add_argument("--transfer", type=_transfer, default="heldout", metavar="SET|none",
                   help="piece set for the transfer rows, learned KB vs initial KB, no learning (default heldout)")
    p.add_argument("--transfer-trials", type=T.count, metavar="N", help="trials of a transfer run (default: --trials)")
    p.add_argument("--baselines", type=T.choice_list(T.BASELINES, allow_all=True), default=(), metavar="NAME,...|all",
                   help="also run these design.md baselines: guaranteed, montecarlo, tabular, or all")
    p.add_argument("--hand-eye-ablation", action="store_true",
                   help="also run learning that neither uses nor learns the hand-eye offset (its own row)")
    p.add_argument("--piece-size", type=T.piece_size_mm, default=60.0, metavar="MM", help="longest side of imported pieces")
    p.add_argument("--workers", type=T.workers, default=0, metavar="N", help="worker processes (default: one per core)")
    p.add_argument("--json", type=T.output_file, default=RECORDINGS / "compare.json", metavar="FILE",
                   help="the comparison document (default %(default)s); the plot is written beside it as .png")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")

    p = sub.add_parser("sweep", help="a grid of cells (seeds x clutter x pieces x methods) as Ray tasks, paired",
                       description="Run every cell of the grid (one `grasper trials` run from a fresh KB each: "
                       "workcell seed x clutter level x piece set x method) as a Ray task in a fresh worker "
                       "process, on a local Ray started here or on an existing cluster (--address). Writes one "
                       "JSON document with a `cells` list, prints the paired table and plots the learning curves.")
    _add_grid_options(p, unit="cell", pieces="piece sets")
    p.add_argument("--methods", type=T.choice_list(T.SWEEP_METHODS), default=("grasper", "fixed"),
                   metavar="NAME,...", help="grasper (learning), fixed (--no-learn from the initial KB), "
                   "guaranteed, montecarlo, tabular (default grasper,fixed)")
    p.add_argument("--piece-size", type=T.piece_size_mm, default=60.0, metavar="MM", help="longest side of imported pieces")
    p.add_argument("--workers", type=T.workers, default=0, metavar="N",
                   help="CPUs of the local Ray (default: one per core); with --address, tasks in flight (default: no cap)")
    p.add_argument("--address", type=T.ray_address, metavar="ADDR",
                   help="an existing Ray cluster, from one of its nodes (auto or HOST:6379); default: start Ray here")
    p.add_argument("--json", type=T.output_file, default=RECORDINGS / "sweep.json", metavar="FILE",
                   help="the merged document (default %(default)s); the plot is written beside it as .png")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")

    p = sub.add_parser("fleet", help="K workcells learning into one shared KB through one owner (Ray)",
                       description="Run K simulated workcells (seeds S..S+K-1: their own calibration errors and "
                       "scenes) as Ray tasks, all learning into one knowledge base owned by one Ray actor, which "
                       "plans, checks and tunes for every workcell; then the fleet's learning curve against the "
                       "first workcell alone from a fresh KB. With --repeats R, R fleets one after another (fleet r "
                       "with the seeds S+r*K..S+r*K+K-1), each from a fresh KB, and the figures over them with 95% "
                       "intervals. Runs on a local Ray started here, or on an existing cluster with --address (start "
                       "it with `ray start` from this checkout, SWI-Prolog on the PATH, on every node; see the "
                       "README's \"Sweeps on Ray\"); the KB's owner then runs on this node, where --kb is.")
    p.add_argument("--workcells", type=T.workcells, default=2, metavar="K", help="workcells (default %(default)s)")
    p.add_argument("--seed", type=T.seed, default=1, metavar="S", help="the first workcell's seed (default %(default)s)")
    p.add_argument("--trials", type=T.count, default=30, metavar="N", help="trials per workcell (default %(default)s)")
    p.add_argument("--clutter", choices=T.CLUTTER, default="low", help="neighbouring pieces (default low)")
    p.add_argument("--pieces", type=T.pieces, default="train", metavar="train|heldout|complex|DIR")
    p.add_argument("--piece-size", type=T.piece_size_mm, default=60.0, metavar="MM")
    p.add_argument("--kb", type=T.kb_folder, default=DEFAULT_KB, metavar="DIR",
                   help="the shared knowledge base (default: the repo's kb/)")
    p.add_argument("--fresh", action="store_true", help="start the shared KB from the initial knowledge")
    p.add_argument("--no-alone", action="store_true", help="skip the first workcell's run alone")
    p.add_argument("--repeats", type=_repeats, default=1, metavar="R",
                   help="fleets, each with its own seeds, for the figures over them (default %(default)s; "
                   "more than 1 needs --fresh; the first learns into --kb, the others into temporary KBs)")
    p.add_argument("--address", type=T.ray_address, metavar="ADDR",
                   help="an existing Ray cluster, from one of its nodes (auto or HOST:6379); default: start Ray here")
    p.add_argument("--json", type=T.output_file, default=RECORDINGS / "fleet.json", metavar="FILE",
                   help="the fleet's records, events and summary (default %(default)s)")

    p = sub.add_parser("bench", help="timings and learning figures against the baselines")
    p.add_argument("--quick", action="store_true", help="2 seeds, fewer trials, no baselines (a smoke run)")
    p.add_argument("--json", type=T.output_file, default=RECORDINGS / "bench.json", metavar="FILE")
    p.add_argument("--seeds", type=T.seed_list, default=(1, 2, 3, 4, 5), metavar="S,S,...",
                   help="workcell seeds of the paired evaluations (default 1,2,3,4,5)")
    p.add_argument("--workers", type=T.workers, default=0, metavar="N", help="worker processes (default: one per core)")
    return parser


def _repeats(text: str) -> int:
    """Fleets of `grasper fleet --repeats`: 1 .. 20."""
    try:
        value = int(text)
    except ValueError:
        value = 0
    if not 1 <= value <= 20:
        raise argparse.ArgumentTypeError(f"expected a number of fleets from 1 to 20, got {text!r}")
    return value


def _transfer(text: str) -> str:
    return text if text == "none" else T.pieces(text)


def _subparser(parser: argparse.ArgumentParser, command: str) -> argparse.ArgumentParser:
    for action in parser._actions:  # argparse keeps the subcommands' parsers on this action
        if isinstance(action, argparse._SubParsersAction) and command in action.choices:
            return action.choices[command]
    return parser


def _check(parser: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """Checks between arguments, as parse errors (exit status 2, the command's usage line)."""
    parser = _subparser(parser, args.command)
    if args.command == "trials":
        if args.port is not None and args.images is None:
            parser.error("argument --port: a real arm needs camera images: give --images DIR too")
        if args.images is not None and args.port is None:
            parser.error("argument --images: camera images are read only for a real arm: give --port too "
                         "(the simulated workcell renders its own)")
    if args.command == "fleet" and args.repeats > 1 and not args.fresh:
        parser.error("argument --repeats: the figures over several fleets compare learning from the initial KB: "
                     "give --fresh too")
    for name in ("json", "rerun"):
        path = getattr(args, name, None)
        kb = getattr(args, "kb", DEFAULT_KB)
        if path is not None and args.command in ("trials", "demo", "compare", "sweep", "fleet", "bench"):
            try:
                from grasper.paths import check_output_path

                check_output_path(path, option=f"--{name}", not_inside=[kb])
            except GrasperError as err:
                parser.error(f"argument --{name}: {err}")


def main(argv: list[str] | None = None) -> int:
    """Run a `grasper` command; every failure is a one-line message and a status, never a traceback.

    Status 2 for a bad argument or a run refused before it starts, 1 for a run stopped
    early, 70 for an internal error (the traceback with ``-vv``), 130 on Ctrl-C.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        if argv[:1] == ["emulator"]:
            from grasper.rtx.emulator.cli import main as emulator_main

            return emulator_main(argv[1:])
        parser = build_parser()
        args = parser.parse_args(argv)
        logging.basicConfig(level=(logging.WARNING, logging.INFO, logging.DEBUG)[min(args.verbose, 2)],
                            format="%(levelname)s %(name)s: %(message)s")
        if args.command is None:
            parser.print_help()
            return 0
        _check(parser, args)
        from grasper import commands

        return int(getattr(commands, args.command)(args))
    except KeyboardInterrupt:
        print("grasper: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `grasper ... | head`: the reader went away; say nothing more
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    except (GrasperError, OSError, ValueError) as err:
        print(f"grasper: {err}", file=sys.stderr)
        return 2
    except Exception as err:  # noqa: BLE001 - a bug: one line for the user, the traceback with -vv
        logging.getLogger("grasper").debug("internal error", exc_info=True)
        print(f"grasper: internal error: {type(err).__name__}: {err} (run with -vv for the traceback)",
              file=sys.stderr)
        return 70


if __name__ == "__main__":
    sys.exit(main())
