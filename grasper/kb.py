"""The bridge to the Prolog reasoning core: the only module that imports janus.

:class:`KnowledgeBase` loads ``prolog/`` and a knowledge-base folder (its
``domain.pl``/``parameters.pl`` if it has them, else the repository's ``kb/``,
then its learned file) and exposes planning, monitoring and refinement with
frozen dataclasses (docs/interfaces.md section 2).  Values cross as janus input
bindings, never formatted into goal strings; Prolog errors become
:class:`~grasper.errors.TheoryError` or :class:`~grasper.errors.PlanningError`.
Expectations are checked in Prolog; nothing here decides what to tune.
"""

from __future__ import annotations

import logging
import os
import weakref
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import janus_swi as janus

from grasper import workcell
from grasper.errors import LearnedSaveError, PlanningError, TheoryError
from grasper.kb_guard import set_aside_files
from grasper.kb_lock import KbLease, hold_kb

__all__ = [
    "KnowledgeBase",
    "Plan",
    "Operator",
    "Monitor",
    "Verdict",
    "Refinement",
    "Preference",
    "QualityFunction",
    "Parameter",
    "ProofGraph",
]

logger = logging.getLogger(__name__)

_REPO = Path(__file__).resolve().parent.parent
_PROLOG_LOADER = _REPO / "prolog" / "grasper.pl"
_REPO_KB = _REPO / "kb"
_GRIPPER_NAME = "g"  # the one gripper of the workcell, as named in the scene facts
_SAVE_CONTEXT = ":(grasper_kb_io,/(kb_save,3))"  # the context of a failed save's error, canonical


class ObjectLike(Protocol):
    """What assert_scene needs of a perceived object (perception's ObjectFacts)."""

    @property
    def name(self) -> str: ...

    @property
    def vertices_mm(self) -> Sequence[Sequence[float]]: ...


@dataclass(frozen=True, slots=True)
class ProofGraph:
    """A proof as a directed graph: node ids, their labels, (parent, child) edges."""

    node_ids: tuple[str, ...]
    labels: tuple[str, ...]
    edges: tuple[tuple[str, str], ...]

    def __post_init__(self) -> None:
        if len(self.node_ids) != len(self.labels):
            raise ValueError(f"`labels` must match `node_ids`, got {len(self.labels)}")


@dataclass(frozen=True, slots=True)
class Monitor:
    """A monitored action (paper Figure 7)."""

    step: int
    record: tuple[str, ...]
    expectation: str
    termination: str
    justification: str


@dataclass(frozen=True, slots=True)
class Operator:
    """One plan step: name, arguments (mm / deg / s) and its monitor, if any."""

    name: str
    args: dict[str, float]
    monitor: Monitor | None


@dataclass(frozen=True, slots=True)
class Plan:
    """A monitored grasp plan and the explanation behind it.

    Planning returns as soon as the plan is chosen; ``operators`` (with their monitors'
    texts), ``proof_nodes`` and ``proof_depth`` are fetched from the knowledge base the
    first time they are read, and kept.  The knowledge base keeps the latest 200 plans.
    """

    plan_id: str
    target: str
    params: dict[str, Any]
    from_stored_plan: bool
    _details: _PlanDetails = field(repr=False, compare=False)
    inferences: int = 0  # Prolog inferences planning took (load-independent cost)

    @property
    def operators(self) -> tuple[Operator, ...]:
        """The plan's steps in execution order, each with its monitor (if any)."""
        return self._details.operators(self.plan_id)

    @property
    def proof_nodes(self) -> int:
        """Nodes of the plan's specific proof."""
        return self._details.size(self.plan_id)[0]

    @property
    def proof_depth(self) -> int:
        """Depth of the plan's specific proof (a single leaf has depth 1)."""
        return self._details.size(self.plan_id)[1]


class _PlanDetails:
    """What a Plan fetches from Prolog on first use (operators, proof size), kept."""

    __slots__ = ("_operators", "_size")

    def __init__(self) -> None:
        self._operators: tuple[Operator, ...] | None = None
        self._size: tuple[int, int] | None = None

    def operators(self, plan_id: str) -> tuple[Operator, ...]:
        if self._operators is None:
            ops = _call("grasper_bridge:kb_plan_operators(Id, Ops)", {"Id": plan_id})["Ops"]
            self._operators = tuple(_operator(o) for o in ops)
        return self._operators

    def size(self, plan_id: str) -> tuple[int, int]:
        if self._size is None:
            d = _call("grasper_bridge:kb_plan_size(Id, S)", {"Id": plan_id})["S"]
            self._size = (int(d["nodes"]), int(d["depth"]))
        return self._size


@dataclass(frozen=True, slots=True)
class Verdict:
    """Whether a step's expectation held for the readings."""

    ok: bool
    expectation: str
    step: int


@dataclass(frozen=True, slots=True)
class Refinement:
    """The outcome of tuning after a violated expectation (already persisted).

    ``unexplained`` is true when PS_up of the justification could not be proved and no
    test under it was within the error bound of its data approximations: nothing was
    tuned (``tuned == ()``, ``tuning_id is None``) and ``notes`` says why.
    ``suspect_ranking`` has one line per test the tuner ranked (margin, error bound,
    margin/bound, most suspect first) whenever it had to rank them; else it is empty.
    ``contexts`` gives, for each entry of ``tuned``, the context its preference holds in
    ("" everywhere; e.g. "where L_high - L_low =< 40 (tight)").
    """

    tuning_id: str | None
    target: str
    tuning_proof_text: str
    tuning_proof_graph: ProofGraph
    tuned: tuple[tuple[str, str], ...]
    preferences: tuple[str, ...]
    notes: tuple[str, ...]
    learned_file: Path
    unexplained: bool = False
    suspect_ranking: tuple[str, ...] = ()
    contexts: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class Preference:
    """A learned preference <low, high, relation> with its origin and the context it holds in
    (``context``: "" everywhere, else e.g. "where L_high - L_low =< 40 (tight)")."""

    parameter: str
    id: str
    low: str
    high: str
    relation: str
    failure_point: str
    trial: str
    expectation: str
    tuning_id: str
    context: str = ""


@dataclass(frozen=True, slots=True)
class QualityFunction:
    """Samples of a parameter's quality function in the latest plan's context."""

    parameter: str
    x: tuple[float, ...]
    quality: tuple[float, ...]
    breakpoints: tuple[tuple[str, float, float], ...]
    chosen: float | None = None  # the value the latest plan chose (its quantity)


@dataclass(frozen=True, slots=True)
class Parameter:
    """A plan parameter the theory declares (``parameter/4``, unit from ``parameter_unit/2``)."""

    name: str
    kind: str  # continuous or discrete
    unit: str  # "" if the theory declares none


_loaded_prolog = False


def _ensure_prolog_loaded() -> None:
    global _loaded_prolog
    if not _loaded_prolog:
        os.environ.setdefault("PYTHONPATH", str(_REPO))
        janus.consult(str(_PROLOG_LOADER))
        _loaded_prolog = True


def _call(goal: str, inputs: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Run a constant goal string with inputs; map Prolog errors to ours."""
    try:
        result = janus.query_once(goal, dict(inputs or {}))
    except janus.PrologError as err:
        message = str(err)
        if "existence_error(grasp" in repr(err) or "No grasp exists" in message:
            raise PlanningError(message) from err
        raise TheoryError(message) from err
    if not result.get("truth", False):
        raise TheoryError(f"knowledge base goal failed: {goal.split('(')[0]}")
    return result


def _graph(d: Mapping[str, Any]) -> ProofGraph:
    return ProofGraph(
        node_ids=tuple(d["ids"]),
        labels=tuple(d["labels"]),
        edges=tuple((a, b) for a, b in d["edges"]),
    )


def _operator(d: Mapping[str, Any]) -> Operator:
    m = d["monitor"]
    monitor = None
    if m is not None:
        monitor = Monitor(
            step=int(m["step"]),
            record=tuple(m["record"]),
            expectation=m["expectation"],
            termination=m["termination"],
            justification=m["justification"],
        )
    return Operator(name=d["name"], args={k: float(v) for k, v in d["args"].items()}, monitor=monitor)


def _readings(readings: Mapping[str, float]) -> list[list[Any]]:
    return [[str(k), float(v)] for k, v in readings.items()]


def _fingerprint(path: Path) -> tuple[int, int, int, int] | None:
    """What changes when another process replaces the learned file (None: no file)."""
    try:
        st = path.stat()
    except OSError:
        return None
    return (st.st_dev, st.st_ino, st.st_mtime_ns, st.st_size)


class KnowledgeBase:
    """GRASPER's knowledge base: domain theory, parameters, learned knowledge.

    Args:
        kb_dir: folder of the knowledge base; learned knowledge is read from and
            written to ``kb_dir/learned.pl``.  Its own ``domain.pl`` is used if
            present, else the repository's ``kb/domain.pl``.
        fresh: set the learned file aside (renamed ``learned.pl.bak-<time>``,
            never deleted) and start from the initial knowledge.

    Writing (``fresh``, :meth:`refine`) takes the folder's learner lock
    (:mod:`grasper.kb_lock`) and keeps it while this object lives: a second process
    learning into the same KB is refused.  :meth:`refine` also refuses to save over a
    learned file another process wrote after this one read it.  ``set_aside`` lists
    learned files that did not load and were set aside since the last save (logged
    as a warning).
    """

    def __init__(self, kb_dir: Path, fresh: bool = False) -> None:
        self.kb_dir = Path(kb_dir).resolve()
        if not self.kb_dir.is_dir():
            raise ValueError(f"`kb_dir` must be an existing folder, got {kb_dir!s}")
        own = self.kb_dir / "domain.pl"
        self.domain_file = own if own.exists() else _REPO_KB / "domain.pl"
        _ensure_prolog_loaded()
        self._lease: KbLease | None = None
        if fresh:
            self._hold()
        info = self._open(fresh)
        self.learned_file = Path(info["learned_file"])
        self.kept_as = None if info["kept_as"] is None else Path(info["kept_as"])
        logger.info("knowledge base %s (learned file %s, fresh=%s)", self.kb_dir, self.learned_file, fresh)
        self.set_aside = tuple(set_aside_files(self.learned_file))
        for path in self.set_aside:
            logger.warning("a learned file that did not load was set aside: %s (repair it and rename it "
                           "to %s to use it again)", path, self.learned_file.name)

    def _hold(self) -> None:
        """Take the learner's lock for as long as this object lives (KbBusyError if taken)."""
        if self._lease is None:
            self._lease = hold_kb(self.kb_dir)
            weakref.finalize(self, self._lease.release)

    def _open(self, fresh: bool) -> dict[str, Any]:
        """Load the theory and the learned file (set aside first if ``fresh``)."""
        info = _call(
            "grasper_bridge:kb_open(Dir, Domain, Fresh, Info)",
            {"Dir": str(self.kb_dir), "Domain": str(self.domain_file), "Fresh": "true" if fresh else "false"},
        )["Info"]
        self._seen = _fingerprint(Path(info["learned_file"]))
        return dict(info)

    def assert_scene(
        self, objects: Sequence[ObjectLike], target: str, gripper_opening_mm: float
    ) -> None:
        """Replace the scene facts: the perceived n-gons, the target, the gripper."""
        objs = [[o.name, [[float(x), float(y)] for x, y in o.vertices_mm]] for o in objects]
        gripper = [
            _GRIPPER_NAME,
            float(gripper_opening_mm),
            workcell.GRIPPER_MAX_OPENING_MM,
            workcell.PAD_WIDTH_MM,
            workcell.PAD_THICKNESS_MM,
        ]
        _call(
            "grasper_bridge:kb_assert_scene(Objects, Target, Gripper)",
            {"Objects": objs, "Target": target, "Gripper": gripper},
        )

    def plan(self, target: str) -> Plan:
        """Plan a grasp of ``target`` (stored generalized plan first, else a full proof).

        Raises:
            PlanningError: no grasp exists in the current scene.
        """
        d = _call("grasper_bridge:kb_plan_chosen(Target, Plan)", {"Target": target})["Plan"]
        return Plan(
            plan_id=d["plan_id"],
            target=d["target"],
            params=dict(d["params"]),
            from_stored_plan=bool(d["from_stored_plan"]),
            _details=_PlanDetails(),
            inferences=int(d["inferences"]),
        )

    def explanation(self, plan: Plan) -> tuple[str, ProofGraph]:
        """The plan's explanation for people: its text and its graph (not on the planning path)."""
        d = _call("grasper_bridge:kb_explanation(Id, V)", {"Id": plan.plan_id})["V"]
        return str(d["text"]), _graph(d["graph"])

    def check(self, plan: Plan, step: int, readings: Mapping[str, float]) -> Verdict:
        """Check step ``step``'s expectation (in Prolog) against the readings."""
        d = _call(
            "grasper_bridge:kb_check(Id, Step, Readings, V)",
            {"Id": plan.plan_id, "Step": int(step), "Readings": _readings(readings)},
        )["V"]
        return Verdict(ok=bool(d["ok"]), expectation=d["expectation"], step=int(d["step"]))

    def refine(
        self, plan: Plan, step: int, readings: Mapping[str, float], trial_id: str | int
    ) -> Refinement:
        """Tune after step ``step``'s expectation was violated; persist what was learned.

        Raises:
            LearnedSaveError: the learned file could not be written, or another process
                wrote it since it was read; the message says what was not saved (the
                file keeps what was saved before).
            KbBusyError: another process is learning into this KB.
        """
        try:
            self._hold()
        except OSError as err:  # the folder cannot be opened for its lock
            raise LearnedSaveError(f"nothing of trial {trial_id} could be saved: the knowledge base "
                                   f"folder {self.kb_dir} cannot be locked: {err}") from err
        d = self._refine_held(plan, step, readings, str(trial_id))
        return Refinement(
            tuning_id=None if d["tuning_id"] == "none" else d["tuning_id"],
            target=d["target"],
            tuning_proof_text=d["tuning_text"],
            tuning_proof_graph=_graph(d["tuning_graph"]),
            tuned=tuple((p, dr) for p, dr, _ in d["tuned"]),
            contexts=tuple(str(c) for _, _, c in d["tuned"]),
            preferences=tuple(d["preferences"]),
            notes=tuple(d["notes"]),
            learned_file=Path(d["learned_file"]),
            unexplained=bool(d["unexplained"]),
            suspect_ranking=tuple(str(line) for line in d["suspect_ranking"]),
        )

    def _refine_held(self, plan: Plan, step: int, readings: Mapping[str, float], trial: str) -> Any:
        if _fingerprint(self.learned_file) != self._seen:
            now = ("it is gone" if not os.path.lexists(self.learned_file)
                   else "it is no regular file now" if not self.learned_file.is_file()
                   else "another process wrote it")
            raise LearnedSaveError(f"nothing of trial {trial} was saved: {self.learned_file} changed after "
                                   f"this process read it ({now}), and saving would overwrite that; run "
                                   "again to go on from what it holds")
        try:
            d = _call(
                "grasper_bridge:kb_refine(Id, Step, Readings, Trial, R)",
                {"Id": plan.plan_id, "Step": int(step), "Readings": _readings(readings), "Trial": trial},
            )["R"]
        except TheoryError as err:
            if _SAVE_CONTEXT in repr(err.__cause__):
                raise LearnedSaveError(self._not_saved(trial, err)) from err
            raise
        self._seen = _fingerprint(self.learned_file)
        return d

    def _not_saved(self, trial: str, err: TheoryError) -> str:
        prefs = [f"{p.parameter} {p.relation} from {p.low} to {p.high} ({p.id})"
                 for p in self.preferences() if p.trial == trial]
        what = f"the preferences {'; '.join(prefs)} and the tuning" if prefs else "the tuning record"
        return (f"{what} of trial {trial} could not be saved to {self.learned_file}: {err}. "
                f"{self.learned_file.name} keeps what was saved before")

    def hand_eye_looks(self, workcell: str) -> list[tuple[int, float, float]]:
        """The put-back looks this KB holds for ``workcell`` (:mod:`grasper.hand_eye`), as
        ``(trial, axis_deg, offset_mm)`` in the order they were taken."""
        d = _call("atom_string(_W, W), findall([_T, _A, _M], grasper_hand_eye:hand_eye_look(_W, _T, _A, _M), Ls)",
                  {"W": str(workcell)})
        return [(int(t), float(a), float(m)) for t, a, m in d["Ls"]]

    def save_hand_eye(self, workcell: str, looks: Sequence[tuple[int, float, float]],
                      offset: tuple[float, float, int]) -> Path:
        """Make ``looks`` and ``offset`` ``(dx_mm, dy_mm, used)`` ``workcell``'s and write the
        KB's ``hand_eye.pl`` (atomically).

        Raises:
            LearnedSaveError: the file could not be written (it keeps what it held).
        """
        rows = [[int(t), float(a), float(m)] for t, a, m in looks]
        dx, dy, used = offset
        try:
            self._hold()
            d = _call("grasper_hand_eye:hand_eye_record(Dir, W, Looks, [Dx, Dy, N], File)",
                      {"Dir": str(self.kb_dir), "W": str(workcell), "Looks": rows,
                       "Dx": float(dx), "Dy": float(dy), "N": int(used)})
        except (TheoryError, OSError) as err:
            raise LearnedSaveError(f"the hand-eye look of workcell {workcell} could not be saved to "
                                   f"{self.kb_dir / 'hand_eye.pl'}: {err}; the file keeps what it held") from err
        return Path(d["File"])

    def preferences(self) -> list[Preference]:
        """Every learned preference with its origin."""
        ps = _call("grasper_bridge:kb_preferences(Ps)")["Ps"]
        return [Preference(**{k: str(v) for k, v in p.items()}) for p in ps]

    def quality_function(self, param: str) -> QualityFunction:
        """Samples of ``param``'s quality function in the latest plan's context."""
        d = _call("grasper_bridge:kb_quality(P, Q)", {"P": param})["Q"]
        return QualityFunction(
            parameter=d["parameter"],
            x=tuple(float(x) for x in d["x"]),
            quality=tuple(float(q) for q in d["q"]),
            breakpoints=tuple((str(e), float(x), float(q)) for e, x, q in d["breakpoints"]),
            chosen=None if d["chosen"] is None else float(d["chosen"]),
        )

    def parameters(self) -> list[Parameter]:
        """The theory's plan parameters, in declaration order."""
        ps = _call("grasper_bridge:kb_parameters(Ps)")["Ps"]
        return [Parameter(name=str(p["name"]), kind=str(p["kind"]), unit=str(p["unit"]))
                for p in ps]

    def toplevel(self, records: Mapping[str, Any] | None = None) -> None:
        """Run SWI-Prolog's interactive toplevel in this process (``grasper repl``).

        ``records`` is a ``--json`` results document; its trials become
        ``grasper_toplevel:trial_record/5`` facts for the ``trials/0`` shortcut.
        """
        for t in (records or {}).get("trials", []):
            v = t.get("violation")
            tuned = [f"{x['parameter']}:{x['direction']}" for x in t.get("tuned", [])]
            _call("assertz(grasper_toplevel:trial_record(I, P, S, V, T))",
                  {"I": int(t["index"]), "P": str(t["piece"]), "S": "true" if t["success"] else "false",
                   "V": "none" if v is None else str(v["expectation"]), "T": tuned})
        _call("use_module(grasper_prolog(toplevel)), help_grasper")
        janus.query_once("prolog")

    def rules_text(self, param: str) -> str:
        """The current parameter rules of ``param`` as Prolog text."""
        return str(_call("grasper_bridge:kb_rules(P, T)", {"P": param})["T"])


def reasoning_bench(scenes: int = 30) -> dict[str, Any]:
    """Prolog-side figures (prolog/bench.pl): proof sizes, full vs stored plan, tuning ms.

    It resets the loaded theory's parameters and stored plans: run it in a process of
    its own after opening a throw-away :class:`KnowledgeBase`.
    """
    _ensure_prolog_loaded()
    janus.consult(str(_REPO / "prolog" / "bench.pl"))
    r = _call("grasper_bench:bench([scenes(N)], R)", {"N": int(scenes)})["R"]
    return {str(k): v for k, v in r.items()}
