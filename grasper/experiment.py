"""The learning grasp loop (design.md section 1): `grasper trials` and `make demo`.

One trial is the paper's cycle, one function a step:

    perceive -> explain -> execute (each operator monitored) -> refine on a violation

then the rig brings the arm to its rest state (:mod:`grasper.rig`), so the next trial
starts from the same state whatever this one did.  Perceive takes the overhead picture
and approximates each piece with an n-gon; explain proves ``grasp_object`` in Prolog
(stored generalized plans first); execute runs the monitored plan through the RTX
driver, Prolog checking each expectation; refine builds the qualitative tuning proof
of a violated expectation and persists what it posts.  On the simulated workcell the
simulator's ground truth *scores* the trial afterwards; it is never fed to learning.

The runner chooses the rig (:func:`open_rig`): a real arm (:mod:`grasper.rig`) or the
simulated workcell (:mod:`grasper.sim.rig`); the planner side sees the image and the
serial line, nothing else.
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

import numpy as np

from grasper.atomic import AtomicOutput
from grasper.errors import GrasperError, PlanningError, RunAbortedError
from grasper.executor import DESCENT_MAX_FORCE, Execution, Executor
from grasper.hand_eye import HandEye
from grasper.kb import KnowledgeBase, Plan, Refinement
from grasper.kb_lock import KbLease, hold_kb
from grasper.paths import PathError, check_output_path, check_writable_folder
from grasper.perception import PerceptionResult, perceive
from grasper.records import TrialRecord, results_document, write_results
from grasper.rig import Rig, RigConfig, open_real_rig
from grasper.viz.curve import plot_learning_curve, rolling_rate
from grasper.viz.recording import TrialRecorder
from grasper.viz.trial_view import log_trial
from grasper.workcell import GRIPPER_MAX_OPENING_MM

__all__ = ["RunConfig", "RunResult", "run_trials", "open_rig", "one_trial", "guarded_trial", "make_planner", "METHODS",
           "explain_scene",
           "check_outputs"]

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
    hand_eye: bool = True  # GRASPER: use (and, learning, learn) the workcell's hand-eye offset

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

    def rig(self) -> RigConfig:
        """The rig this run drives."""
        return RigConfig(seed=self.seed, pieces=self.pieces, piece_size_mm=self.piece_size_mm,
                         clutter=self.clutter, port=self.port, images=self.images,
                         first_trial=self.first_trial, serial_spacing_s=self.serial_spacing_s)


@dataclass(slots=True)
class RunResult:
    """The records of a run and the paths it wrote."""

    records: list[TrialRecord]
    preferences_learned: int
    document: dict[str, Any]
    json_path: Path | None = None
    curve_path: Path | None = None
    rerun_path: Path | None = None


@contextmanager
def open_rig(cfg: RigConfig, *, line: str = "in-process") -> Iterator[Rig]:
    """The rig a run drives: a real arm on `cfg.port`, else the simulated workcell (on `line`)."""
    if cfg.port is not None:
        with open_real_rig(cfg) as rig:
            yield rig
        return
    from grasper.sim.rig import open_simulated_rig

    with open_simulated_rig(cfg, line=line) as rig:
        yield rig


def explain_scene(*, seed: int, trial: int, kb_dir: Path, pieces: str = "train", clutter: str = "none",
                  piece_size_mm: float = 60.0) -> str:
    """`grasper explain`: the explanation report (:func:`grasper.explain.explain_picture`) of
    scene `trial` of workcell `seed`, taken with the simulated camera (nothing is executed),
    moved by the workcell's hand-eye offset if the KB holds one."""
    from grasper.explain import explain_picture
    from grasper.sim.rig import simulated_picture

    shot = simulated_picture(seed=seed, trial=trial, pieces=pieces, clutter=clutter, piece_size_mm=piece_size_mm)
    scene = (f"scene: workcell seed {seed}, trial {trial}, pieces {', '.join(shot.piece_names)} "
             f"(target {shot.target_name}), clutter {clutter}")
    return explain_picture(shot.image, shot.calibration, kb_dir, scene, workcell=RigConfig(seed=seed).workcell)


def _ms(t0: float) -> float:
    return 1000.0 * (time.perf_counter() - t0)


class _GrasperPlanner:
    """GRASPER's own planner: the knowledge base in Prolog."""

    def __init__(self, kb: KnowledgeBase) -> None:
        self.kb = kb

    def plan(self, objects: Any, target: str, gripper_opening_mm: float) -> Plan:
        self.kb.assert_scene(objects, target, gripper_opening_mm)
        return self.kb.plan(target)

    def check(self, plan: Plan, step: int, readings: dict[str, float]) -> Any:
        return self.kb.check(plan, step, readings)

    def observe(self, plan: Plan, success: bool) -> None:
        """GRASPER never learns from the scored outcome, only from violated expectations."""


def make_planner(cfg: RunConfig, kb: KnowledgeBase | None) -> Any:
    """The run's planner: GRASPER's knowledge base, or a baseline of design.md section 5."""
    if cfg.method == "grasper":
        assert kb is not None
        return _GrasperPlanner(kb)
    from grasper.baselines import make_baseline

    return make_baseline(cfg.method, cfg.seed)


# -- the cycle ------------------------------------------------------------------------------

def perceive_scene(rig: Rig, timings: dict[str, float]) -> tuple[np.ndarray, Any, PerceptionResult]:
    """Take the overhead picture (camera time) and approximate each piece with an n-gon."""
    t0 = time.perf_counter()
    image, calibration = rig.camera.capture()
    timings["capture"] = _ms(t0)  # simulator (or frame grabber) time, not planning
    t0 = time.perf_counter()
    seen = perceive(image, calibration)
    timings["perception"] = _ms(t0)
    return image, calibration, seen


def explain(planner: Any, seen: PerceptionResult, opening_mm: float, record: TrialRecord,
            timings: dict[str, float]) -> Plan | None:
    """Explain ``grasp_object`` for the perceived scene; None (the reason recorded) if refused.

    Only a refusal (no acceptable grasp) is handled here; any other error is the trial's
    error (:func:`guarded_trial`).
    """
    t0 = time.perf_counter()
    try:
        plan = planner.plan(seen.objects, seen.target, opening_mm)
    except PlanningError as err:
        record.refused, record.outcome = str(err), "refused (the planner found no acceptable grasp)"
        plan = None
    timings["explanation"] = _ms(t0)
    timings["planning"] = timings["perception"] + timings["explanation"]
    if plan is not None:
        record.params = dict(plan.params)
        record.plan = [{"operator": op.name, "args": dict(op.args),
                        "monitor": None if op.monitor is None else asdict(op.monitor)} for op in plan.operators]
        record.from_stored_plan, record.proof_nodes, record.proof_depth = (
            plan.from_stored_plan, plan.proof_nodes, plan.proof_depth)
    return plan


def execute(rig: Rig, planner: Any, plan: Plan, record: TrialRecord, timings: dict[str, float]) -> Execution:
    """Run the plan's operators, each monitored; the first violated expectation ends it."""
    t0 = time.perf_counter()
    execution = Executor(rig.arm, planner).execute(plan)
    timings["execution"] = _ms(t0)
    record.readings = [{"step": s.step, "operator": s.operator, "readings": s.readings} for s in execution.steps]
    record.violation = execution.violation
    return execution


def refine(kb: KnowledgeBase, plan: Plan, index: int, record: TrialRecord, timings: dict[str, float]) -> Refinement:
    """The qualitative tuning proof of the violated expectation; what it posts is persisted."""
    v = record.violation
    assert v is not None
    t0 = time.perf_counter()
    refinement = kb.refine(plan, v.step, v.readings, f"t{index}")
    timings["tuning"] = _ms(t0)
    contexts = refinement.contexts or ("",) * len(refinement.tuned)
    record.tuned = [{"parameter": p, "direction": d, "context": c}
                    for (p, d), c in zip(refinement.tuned, contexts, strict=True)]
    record.preferences_posted = list(refinement.preferences)
    record.tuning_proof_id = refinement.tuning_id
    record.unexplained = refinement.unexplained
    return refinement


def score(rig: Rig, record: TrialRecord) -> None:
    """The simulator scores the trial; on a real arm only the monitors can tell."""
    outcome = rig.score()
    if outcome is not None:
        record.success, record.outcome = outcome.success, outcome.reason
    else:
        record.success = record.violation is None
        record.outcome = "no expectation violated" if record.success else "expectation violated"


def look_again(rig: Rig, plan: Plan, hand_eye: HandEye, index: int, record: TrialRecord,
               timings: dict[str, float]) -> None:
    """After a grasp whose expectations all held: put the piece back, rest, look, learn the offset.

    The arm ends at rest.  A look that fails (the arm, the camera, perception) is
    recorded as the trial's ``hand_eye`` error and the trial's score stands; an error
    that ends runs (the line is gone) propagates.
    """
    t0 = time.perf_counter()
    ops = {op.name: dict(op.args) for op in plan.operators}
    try:
        grasp, descent, opening = ops["move_to"], ops["descend"], ops["open_to"]
        rig.put_back(descent["z_mm"], opening["width_mm"], int(descent.get("max_force", DESCENT_MAX_FORCE)))
        t_rest = time.perf_counter()
        rig.to_rest()  # out of the camera's view
        timings["rest"] = _ms(t_rest)
        picture = rig.look_again()
        if picture is not None:
            seen = perceive(*picture)
            record.hand_eye = hand_eye.observe(index, seen, grasp["x_mm"], grasp["y_mm"], grasp["angle_deg"])
    except Exception as err:  # noqa: BLE001 - recorded with the trial (see the docstring)
        if getattr(err, "ends_run", False):
            raise
        logger.warning("trial %d: no hand-eye look: %s: %s", index, type(err).__name__, err)
        record.hand_eye = {"error": f"{type(err).__name__}: {err}"}
        rig.recover()
    timings["hand_eye"] = _ms(t0) - timings.setdefault("rest", 0.0)  # the put-back and the look


def one_trial(index: int, cfg: RunConfig, kb: KnowledgeBase | None, planner: Any, rig: Rig,
              recorder: TrialRecorder | None = None, hand_eye: HandEye | None = None) -> TrialRecord:
    """Perceive -> explain -> execute (monitored) -> refine, scored; the arm then rests.

    With ``hand_eye`` the perceived scene is moved by the workcell's offset before it is
    explained, and in a learning run a grasp whose expectations all held is followed by
    a put-back look (:func:`look_again`) if the camera can take one (recorded frames
    cannot: then nothing is put back).
    """
    t_start = time.perf_counter()
    physics0 = rig.physics_s()
    timings: dict[str, float] = {}
    rig.new_scene(index)
    piece, scene = rig.scene(index)
    record = TrialRecord(index=index, piece=piece, scene=scene | {"clutter": cfg.clutter} if scene else {},
                         success=False, outcome="")
    image, calibration, seen = perceive_scene(rig, timings)
    if hand_eye is not None:
        seen = hand_eye.correct(seen)
    plan: Plan | None = None
    execution: Execution | None = None
    refinement: Refinement | None = None
    if seen.outcome != "ok":
        record.refused, record.outcome = f"perception: {seen.why}", f"refused ({seen.outcome})"
    else:
        # the gripper encoder at rest is an external data approximation: keep it in the physical range
        opening = min(max(rig.arm.opening_mm, 0.0), GRIPPER_MAX_OPENING_MM)
        plan = explain(planner, seen, opening, record, timings)
    if plan is not None:
        execution = execute(rig, planner, plan, record, timings)
        if record.violation is not None and cfg.learn and kb is not None:
            refinement = refine(kb, plan, index, record, timings)
        score(rig, record)
        planner.observe(plan, record.success)  # only the tabular baseline learns from outcomes
        if hand_eye is not None and cfg.learn and record.violation is None and rig.can_look_again:
            look_again(rig, plan, hand_eye, index, record, timings)  # it leaves the arm at rest
    if "rest" not in timings:
        t0 = time.perf_counter()
        rig.to_rest()
        timings["rest"] = _ms(t0)
    timings["total"] = _ms(t_start)
    if physics0 is not None:  # the simulator's physics (MuJoCo stepping) within the trial
        timings["physics"] = 1000.0 * (float(rig.physics_s() or 0.0) - physics0)
    record.timings_ms = timings
    if recorder is not None and kb is not None and plan is not None:
        _safely(f"trial {index}: the rerun view", log_trial, recorder, record, image=image,
                calibration=calibration, objects=seen.objects, plan=plan, execution=execution,
                refinement=refinement, kb=kb)
    return record


def _safely(what: str, fn: Callable[..., Any], *args: Any, **kwargs: Any) -> None:
    """Call a reporting function; its failure is logged and never turns a scored trial into an error."""
    try:
        fn(*args, **kwargs)
    except Exception as err:  # noqa: BLE001 - reporting only: the trial's record stands
        logger.warning("%s could not be written: %s: %s", what, type(err).__name__, err)


def guarded_trial(index: int, cfg: RunConfig, kb: KnowledgeBase | None, planner: Any, rig: Rig,
                  recorder: TrialRecorder | None = None, hand_eye: HandEye | None = None) -> TrialRecord:
    """:func:`one_trial`; an error inside it is recorded as the trial's own and the arm rested.

    Any error from perception, the planner, the geometry or the executor ends only its
    trial.  Errors that make further trials meaningless (``GrasperError.ends_run``: the
    serial line is gone, the KB cannot be written) propagate and end the run.
    """
    try:
        return one_trial(index, cfg, kb, planner, rig, recorder, hand_eye)
    except Exception as err:  # noqa: BLE001 - recorded, not swallowed: see the docstring
        if getattr(err, "ends_run", False):
            raise
        message = f"{type(err).__name__}: {err}"
        logger.warning("trial %d: %s", index, message)
        logger.debug("trial %d failed", index, exc_info=True)
        piece, scene = rig.scene(index)
        rig.recover()
        return TrialRecord(index=index, piece=piece, scene=scene, success=False,
                           outcome=f"error: {message}", error=message)


def check_outputs(cfg: RunConfig) -> None:
    """Refuse, before any trial, outputs the run could not write where asked (PathError).

    Each output (the JSON, the learning-curve PNG beside it, the rerun recording) must be
    a regular or new file in a writable folder, outside the KB folder, and distinct.
    """
    outputs: list[tuple[str, Path]] = []
    if cfg.json_path is not None:
        outputs += [("--json", Path(cfg.json_path)),
                    ("the learning curve beside --json", Path(cfg.json_path).with_suffix(".png"))]
    if cfg.rerun_path is not None:
        outputs.append(("--rerun", Path(cfg.rerun_path)))
    seen: dict[Path, str] = {}
    for option, path in outputs:
        p = check_output_path(path, option=option, not_inside=[cfg.kb_dir])
        if p in seen:
            raise PathError(f"{option} {p} is also {seen[p]}: give the outputs different names")
        seen[p] = option


def _open_kb(cfg: RunConfig) -> tuple[KnowledgeBase, KbLease | None]:
    """The run's KB; a run that writes it (learning, --fresh) checks it can, and holds its lock."""
    kb_dir = Path(cfg.kb_dir)
    try:
        kb_dir.mkdir(parents=True, exist_ok=True)  # a new KB folder starts from the initial theory
    except OSError as err:
        raise PathError(f"the knowledge base folder {kb_dir} cannot be created: {err.strerror}") from err
    lease = None
    if cfg.learn or cfg.fresh:
        check_writable_folder(kb_dir, replaces="learned.pl")
        lease = hold_kb(kb_dir)  # a second learner on this KB is refused here, before any trial
    try:
        return KnowledgeBase(kb_dir, fresh=cfg.fresh), lease
    except BaseException:
        if lease is not None:
            lease.release()
        raise


def run_trials(cfg: RunConfig, *, on_trial: Callable[[TrialRecord], None] | None = None) -> RunResult:
    """Run `cfg.trials` trials and write the JSON, the curve and the rerun file asked for.

    Before the first trial it refuses outputs it could not write (:func:`check_outputs`),
    a KB folder a learning run could not save into, and a KB another process is learning
    into.  The outputs are written atomically.
    """
    check_outputs(cfg)
    kb: KnowledgeBase | None = None
    lease: KbLease | None = None
    if cfg.method == "grasper":
        kb, lease = _open_kb(cfg)
    try:
        return _run(cfg, kb, on_trial)
    finally:
        if lease is not None:
            lease.release()


def _run(cfg: RunConfig, kb: KnowledgeBase | None, on_trial: Callable[[TrialRecord], None] | None) -> RunResult:
    planner = make_planner(cfg, kb)
    hand_eye = HandEye(kb, cfg.rig().workcell) if kb is not None and cfg.hand_eye else None
    rerun_out = None
    if cfg.rerun_path is not None:
        Path(cfg.rerun_path).parent.mkdir(parents=True, exist_ok=True)
        rerun_out = AtomicOutput(cfg.rerun_path, keep_suffix=True)
    recorder = (TrialRecorder(rerun_out.temp, parameters=kb.parameters() if kb is not None else ())
                if rerun_out is not None else None)
    records: list[TrialRecord] = []
    prefs_before = len(kb.preferences()) if kb is not None else 0
    progress = _progress(cfg)
    aborted: str | None = None
    try:
        with open_rig(cfg.rig()) as rig:
            for index in range(cfg.first_trial, cfg.first_trial + cfg.trials):
                try:
                    record = guarded_trial(index, cfg, kb, planner, rig, recorder, hand_eye)
                except GrasperError as err:  # ends_run: the line or the KB is gone
                    aborted = f"trial {index}: {type(err).__name__}: {err}"
                    logger.error("run stopped at %s", aborted)
                    break
                records.append(record)
                if recorder is not None:
                    if record.hand_eye is not None:
                        _safely(f"trial {index}: the rerun hand-eye offset", recorder.log_hand_eye, index,
                                record.hand_eye)
                    rate = rolling_rate([r.success for r in records])[-1]
                    _safely(f"trial {index}: the rerun outcome", recorder.log_outcome, index, record.success,
                            rate, f"trial {index} {record.piece}: {record.outcome}")
                if on_trial is not None:
                    on_trial(record)
                progress.update(1)
                progress.set_postfix_str(f"success {sum(r.success for r in records)}/{len(records)}", refresh=False)
    finally:
        progress.close()
        if recorder is not None and rerun_out is not None:
            recorder.rec.flush()  # every chunk in the temp file before it is renamed
            recorder.close()
            rerun_out.commit()  # the recording of the trials that ran, complete
    learned = len(kb.preferences()) - prefs_before if kb is not None else 0
    doc = results_document(cfg.to_json(), records, learned)
    doc["summary"]["aborted"] = aborted
    result = RunResult(records, learned, doc, rerun_path=cfg.rerun_path)
    if cfg.json_path is not None:
        result.json_path = write_results(cfg.json_path, doc)
        if records:
            result.curve_path = plot_learning_curve(records, cfg.json_path.with_suffix(".png"))
    if aborted is not None:
        raise RunAbortedError(f"the run stopped early, at {aborted}", result)
    return result


def _progress(cfg: RunConfig) -> Any:
    from tqdm import tqdm

    interactive = sys.stderr.isatty()  # in a log, a line every few seconds is enough
    return tqdm(total=cfg.trials, disable=not cfg.progress, unit="trial", desc="grasp trials",
                dynamic_ncols=True, mininterval=0.1 if interactive else 5.0)
