"""The learning grasp loop (design.md section 1): `grasper trials` and `make demo`.

One trial: park the arm, take a picture, perceive n-gons, explain ``grasp_object`` in
Prolog (stored generalized plans first), execute the monitored plan through the RTX
driver, check each expectation in Prolog, and on a violation build the qualitative
tuning proof and persist what it posts.  On the simulated workcell the simulator's
ground truth *scores* the trial afterwards; it is never fed to learning.

The simulator is reached only here (the runner wires the pieces together); the planner
side sees the image and the serial line, nothing else.
"""

from __future__ import annotations

import logging
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from grasper.calibration import CameraCalibration
from grasper.errors import GrasperError
from grasper.executor import Executor
from grasper.kb import KnowledgeBase
from grasper.perception import PerceptionError, perceive
from grasper.records import TrialRecord, results_document, write_results
from grasper.rtx.arm import RtxArm
from grasper.viz.curve import plot_learning_curve, rolling_rate
from grasper.viz.recording import TrialRecorder
from grasper.viz.trial_view import log_trial
from grasper.workcell import GRIPPER_MAX_OPENING_MM, SAFE_HEIGHT_MM

__all__ = ["RunConfig", "RunResult", "run_trials", "Picture", "simulated_picture"]

logger = logging.getLogger(__name__)

METHODS = ("grasper", "guaranteed", "montecarlo", "tabular")  # planners a run can use


@dataclass(frozen=True, slots=True)
class RunConfig:
    """Options of `grasper trials` (design.md section 4)."""

    trials: int = 20
    seed: int = 1
    kb_dir: Path = Path("kb")
    fresh: bool = False
    learn: bool = True
    pieces: str = "train"
    piece_size_mm: float = 60.0
    clutter: str = "none"
    json_path: Path | None = None
    rerun_path: Path | None = None
    port: str | None = None
    images: Path | None = None
    progress: bool = True
    first_trial: int = 0
    serial_spacing_s: float = 0.008  # command spacing on a real port (the RTX's 8 ms rule)
    method: str = "grasper"  # or a baseline of design.md section 5: guaranteed, montecarlo, tabular

    def __post_init__(self) -> None:
        if self.trials < 1:
            raise ValueError(f"`trials` must be >= 1, got {self.trials}")
        if self.clutter not in ("none", "low", "high"):
            raise ValueError(f"`clutter` must be none, low or high, got {self.clutter!r}")
        if self.method not in METHODS:
            raise ValueError(f"`method` must be one of {', '.join(METHODS)}, got {self.method!r}")
        if self.port is not None and self.images is None:
            raise ValueError("a real arm (`port`) needs camera images (`images` folder)")

    def to_json(self) -> dict[str, Any]:
        d = asdict(self)
        return {k: (str(v) if isinstance(v, Path) else v) for k, v in d.items()}


@dataclass(slots=True)
class RunResult:
    """The records of a run and the paths it wrote."""

    records: list[TrialRecord]
    preferences_learned: int
    document: dict[str, Any]
    json_path: Path | None = None
    curve_path: Path | None = None
    rerun_path: Path | None = None


class _ImageFolderCamera:
    """A real camera stand-in: frames from a folder (a frame grabber writes into it)."""

    def __init__(self, folder: Path) -> None:
        self.frames = sorted(p for p in folder.iterdir() if p.suffix.lower() in (".png", ".pgm", ".jpg"))
        if not self.frames:
            raise PerceptionError(f"no camera images (.png/.pgm/.jpg) in {folder}")
        self.i = 0

    def capture(self) -> tuple[np.ndarray, CameraCalibration]:
        path = self.frames[self.i % len(self.frames)]
        self.i += 1
        img = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
        if img is None:
            raise PerceptionError(f"cannot read camera image {path}")
        return img, CameraCalibration.nominal()


@dataclass(slots=True)
class _Rig:
    """What a run drives: the arm, and on the simulated workcell the world and emulator."""

    arm: RtxArm
    camera: Any
    world: Any = None
    emulator: Any = None

    def next_trial(self, index: int, first: int) -> None:
        """A new scene in the same workcell; the emulator drives its new mechanism."""
        if self.world is not None and index != first:
            self.world.reset(index)
            self.emulator.attach(self.world.backend)


@contextmanager
def _rig(cfg: RunConfig) -> Iterator[_Rig]:
    """A real arm on `cfg.port` with an image folder, or the simulated workcell."""
    if cfg.port is not None:
        assert cfg.images is not None
        with RtxArm.open(cfg.port, spacing_s=cfg.serial_spacing_s) as arm:
            arm.home()
            yield _Rig(arm, _ImageFolderCamera(cfg.images))
        return
    from grasper.rtx.emulator import RtxEmulator
    from grasper.sim import Workcell
    from grasper.sim.camera import OverheadCamera

    pieces = _piece_pool(cfg.pieces, cfg.piece_size_mm)
    world = Workcell(cfg.seed, pieces=pieces, clutter=cfg.clutter, trial=cfg.first_trial)
    camera = OverheadCamera(cfg.seed)
    with RtxEmulator(world.backend) as emulator:
        # deterministic emulator: one 8 ms frame of controller time per command, so no
        # wall-clock spacing is needed and the host counts time in commands (reproducible)
        with RtxArm.open(emulator.port, spacing_s=0.0, clock="commands") as arm:
            arm.home()
            yield _Rig(arm, _SimCamera(camera, world), world, emulator)


class _SimCamera:
    def __init__(self, camera: Any, world: Any) -> None:
        self.camera, self.world = camera, world

    def capture(self) -> tuple[np.ndarray, CameraCalibration]:
        return self.camera.capture(self.world.piece_outlines_mm())


@dataclass(frozen=True, slots=True)
class Picture:
    """One camera picture of a simulated scene, with what the scene was (for reports)."""

    image: np.ndarray
    calibration: CameraCalibration
    piece_names: tuple[str, ...]
    target_name: str


def _piece_pool(pieces: str, piece_size_mm: float) -> Any:
    from grasper.sim import load_pieces

    return pieces if pieces in ("train", "heldout") else load_pieces(pieces, size_mm=piece_size_mm)


def simulated_picture(*, seed: int, trial: int, pieces: str = "train", clutter: str = "none",
                      piece_size_mm: float = 60.0) -> Picture:
    """The overhead picture of scene `trial` of simulated workcell `seed` (nothing moves)."""
    from grasper.sim import Workcell
    from grasper.sim.camera import OverheadCamera

    world = Workcell(seed, pieces=_piece_pool(pieces, piece_size_mm), clutter=clutter, trial=trial)
    image, calibration = OverheadCamera(seed).capture(world.piece_outlines_mm())
    return Picture(image, calibration, tuple(world.piece_names), world.target_name)


def _ms(t0: float) -> float:
    return 1000.0 * (time.perf_counter() - t0)


class _GrasperPlanner:
    """GRASPER's own planner: the knowledge base in Prolog."""

    def __init__(self, kb: KnowledgeBase) -> None:
        self.kb = kb

    def plan(self, objects: Any, target: str, gripper_opening_mm: float) -> Any:
        self.kb.assert_scene(objects, target, gripper_opening_mm)
        return self.kb.plan(target)

    def check(self, plan: Any, step: int, readings: dict[str, float]) -> Any:
        return self.kb.check(plan, step, readings)

    def observe(self, plan: Any, success: bool) -> None:
        """GRASPER never learns from the scored outcome, only from violated expectations."""


def _planner(cfg: RunConfig, kb: KnowledgeBase | None) -> Any:
    if cfg.method == "grasper":
        assert kb is not None
        return _GrasperPlanner(kb)
    from grasper.baselines import make_baseline

    return make_baseline(cfg.method, cfg.seed)


def _one_trial(index: int, cfg: RunConfig, kb: KnowledgeBase | None, planner: Any, rig: _Rig,
               recorder: TrialRecorder | None) -> TrialRecord:
    t_start = time.perf_counter()
    timings: dict[str, float] = {}
    rig.next_trial(index, cfg.first_trial)
    arm, world, camera = rig.arm, rig.world, rig.camera
    arm.park()
    piece = world.target_name if world is not None else f"frame{index}"
    scene = {"pieces": list(world.piece_names), "clutter": cfg.clutter} if world is not None else {}
    record = TrialRecord(index=index, piece=piece, scene=scene, success=False, outcome="")

    t0 = time.perf_counter()
    image, calibration = camera.capture()
    seen = perceive(image, calibration)
    timings["perception"] = _ms(t0)
    if seen.outcome != "ok":
        record.refused, record.outcome = f"perception: {seen.outcome}", f"refused ({seen.outcome})"
        record.timings_ms = timings | {"total": _ms(t_start)}
        return record

    t0 = time.perf_counter()
    # the encoder reading is an external data approximation: keep it in the physical range
    opening = min(max(arm.opening_mm, 0.0), GRIPPER_MAX_OPENING_MM)
    try:
        plan = planner.plan(seen.objects, seen.target, opening)
    except GrasperError as err:
        timings["explanation"] = _ms(t0)
        timings["planning"] = timings["perception"] + timings["explanation"]
        record.refused, record.outcome = str(err), "refused (the planner found no acceptable grasp)"
        record.timings_ms = timings | {"total": _ms(t_start)}
        return record
    timings["explanation"] = _ms(t0)
    timings["planning"] = timings["perception"] + timings["explanation"]
    record.params = dict(plan.params)
    record.plan = [{"operator": op.name, "args": dict(op.args),
                    "monitor": None if op.monitor is None else asdict(op.monitor)} for op in plan.operators]
    record.from_stored_plan, record.proof_nodes, record.proof_depth = (
        plan.from_stored_plan, plan.proof_nodes, plan.proof_depth)

    executor = Executor(arm, planner)
    t0 = time.perf_counter()
    execution = executor.execute(plan)
    timings["execution"] = _ms(t0)
    record.readings = [{"step": s.step, "operator": s.operator, "readings": s.readings} for s in execution.steps]
    record.violation = execution.violation

    refinement = None
    if execution.violation is not None and cfg.learn and kb is not None:
        t0 = time.perf_counter()
        v = execution.violation
        refinement = kb.refine(plan, v.step, v.readings, f"t{index}")
        timings["tuning"] = _ms(t0)
        record.tuned = [{"parameter": p, "direction": d} for p, d in refinement.tuned]
        record.preferences_posted = list(refinement.preferences)
        record.tuning_proof_id = refinement.tuning_id

    if world is not None:
        outcome = world.score()
        record.success, record.outcome = outcome.success, outcome.reason
    else:  # a real arm: only the monitors can tell
        record.success = execution.violation is None
        record.outcome = "no expectation violated" if record.success else "expectation violated"
    planner.observe(plan, record.success)  # only the tabular baseline learns from outcomes
    executor.finish()
    timings["total"] = _ms(t_start)
    record.timings_ms = timings
    if recorder is not None and kb is not None:
        log_trial(recorder, record, image=image, calibration=calibration, objects=seen.objects,
                  plan=plan, execution=execution, refinement=refinement, kb=kb)
    return record


def _recover(arm: RtxArm) -> None:
    """After an error inside a trial: rise, open and park, so the next trial can start."""
    try:
        arm.lift(SAFE_HEIGHT_MM)
        arm.open_to(GRIPPER_MAX_OPENING_MM)
        arm.park()
    except GrasperError as err:
        logger.warning("could not bring the arm back to park: %s", err)


def run_trials(cfg: RunConfig, *, on_trial: Callable[[TrialRecord], None] | None = None) -> RunResult:
    """Run `cfg.trials` trials and write the JSON, the curve and the rerun file asked for."""
    kb: KnowledgeBase | None = None
    if cfg.method == "grasper":
        Path(cfg.kb_dir).mkdir(parents=True, exist_ok=True)  # a new KB folder starts from the initial theory
        kb = KnowledgeBase(cfg.kb_dir, fresh=cfg.fresh)
    planner = _planner(cfg, kb)
    recorder = TrialRecorder(cfg.rerun_path) if cfg.rerun_path is not None else None
    records: list[TrialRecord] = []
    prefs_before = len(kb.preferences()) if kb is not None else 0
    progress = _progress(cfg)
    try:
        with _rig(cfg) as rig:
            for index in range(cfg.first_trial, cfg.first_trial + cfg.trials):
                try:
                    record = _one_trial(index, cfg, kb, planner, rig, recorder)
                except GrasperError as err:  # e.g. a target out of reach: record it, go on
                    logger.warning("trial %d: %s", index, err)
                    record = TrialRecord(index=index, piece=getattr(rig.world, "target_name", f"frame{index}"),
                                         scene={}, success=False, outcome=f"error: {err}", refused=str(err))
                    _recover(rig.arm)
                records.append(record)
                if recorder is not None:
                    rate = rolling_rate([r.success for r in records])[-1]
                    recorder.log_outcome(index, record.success, rate,
                                         f"trial {index} {record.piece}: {record.outcome}")
                if on_trial is not None:
                    on_trial(record)
                progress.update(1)
                progress.set_postfix_str(f"success {sum(r.success for r in records)}/{len(records)}", refresh=False)
    finally:
        progress.close()
        if recorder is not None:
            recorder.close()
    learned = len(kb.preferences()) - prefs_before if kb is not None else 0
    doc = results_document(cfg.to_json(), records, learned)
    result = RunResult(records, learned, doc, rerun_path=cfg.rerun_path)
    if cfg.json_path is not None:
        result.json_path = write_results(cfg.json_path, doc)
        result.curve_path = plot_learning_curve(records, cfg.json_path.with_suffix(".png"))
    return result


def _progress(cfg: RunConfig) -> Any:
    from tqdm import tqdm

    interactive = sys.stderr.isatty()  # in a log, a line every few seconds is enough
    return tqdm(total=cfg.trials, disable=not cfg.progress, unit="trial", desc="grasp trials",
                dynamic_ncols=True, mininterval=0.1 if interactive else 5.0)
