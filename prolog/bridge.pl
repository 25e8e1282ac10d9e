:- module(grasper_bridge,
          [ kb_open/4,                  % +KbDir, +DomainFile, +Fresh, -Info
            kb_assert_scene/3,          % +Objects, +Target, +Gripper
            kb_plan/2,                  % +Target, -Plan
            kb_plan_chosen/2,           % +Target, -Plan
            kb_plan_operators/2,        % +PlanId, -Operators
            kb_plan_size/2,             % +PlanId, -Size
            kb_explanation/2,           % +PlanId, -View
            kb_check/4,                 % +PlanId, +Step, +Readings, -Verdict
            kb_refine/5,                % +PlanId, +Step, +Readings, +TrialId, -Refinement
            kb_preferences/1,           % -Preferences
            kb_quality/2,               % +Param, -Quality
            kb_parameters/1,            % -Parameters
            kb_rules/2                  % +Param, -Text
          ]).
:- use_module(library(error),
              [must_be/2, existence_error/2, permission_error/3, type_error/2]).
:- use_module(library(apply), [maplist/3]).
:- use_module(library(janus), [py_call/2]).
:- use_module(library(lists), [member/2, nth0/3]).
:- use_module(grasper_prolog(scene), [scene_assert/3, gripper/1]).
:- use_module(grasper_prolog(ebg), [proof_size/3]).
:- use_module(grasper_prolog(plan)).
:- use_module(grasper_prolog(params),
              [preference_intervals/3, quality_samples/5,
               quality_breakpoints/3, eval_expr/5]).
:- use_module(grasper_prolog(store)).
:- use_module(grasper_prolog(hand_eye), [hand_eye_file/2, hand_eye_open/3]).
:- use_module(grasper_prolog(repl)).
:- use_module(grasper_prolog(tune), [suspect_ranking_lines/2]).

:- dynamic kb_dir_/1.           % KbDir of the open knowledge base

/** <module> The predicates grasper/kb.py calls (the one Prolog-side bridge)

All conversions between Prolog terms and Python values live here: Python
sends lists, numbers and atoms through janus input bindings and receives
dicts (`py{...}`), lists, numbers and strings; no compound term crosses.
Identifiers cross as atoms, text as strings.  Errors are ISO error terms;
`existence_error(grasp, Target)` means no plan exists (PlanningError on the
Python side), everything else is a theory error.  A scene the geometry
cannot compute on (grasper/geometry.py raises GeometryError, or an object's
polygon is not a simple CCW one) is a refusal too: the same existence error
with the reason as its context message, `context(Pred, Why)`.
*/

theory_(grasper_domain).

%!  kb_open(+KbDir, +DomainFile, +Fresh:boolean, -Info:dict) is det.
%
%   Load the domain theory from DomainFile (once per process) and the
%   learned knowledge of KbDir, with its workcells' hand-eye offsets
%   (grasper_hand_eye); with Fresh `true` both files are set aside first.
%   Info has `learned_file` and `kept_as` (or `none`), `hand_eye_file`
%   and `hand_eye_kept_as`.
%
%   @error permission_error(load, domain_theory, DomainFile) if another
%          domain file is loaded in this process already.

kb_open(Dir, DomainFile, Fresh, py{learned_file: F, kept_as: Kept,
                                   hand_eye_file: HF, hand_eye_kept_as: HKept}) :-
    must_be(atom, Dir), must_be(atom, DomainFile), must_be(boolean, Fresh),
    load_domain_(DomainFile),
    theory_(T),
    retractall(kb_dir_(_)), assertz(kb_dir_(Dir)),
    learned_file(Dir, F0), atom_string(F0, F),
    (   Fresh == true
    ->  learned_fresh(T, Dir, Kept0), kept_(Kept0, Kept)
    ;   learned_load(T, Dir), Kept = none
    ),
    hand_eye_file(Dir, HF0), atom_string(HF0, HF),
    hand_eye_open(Dir, Fresh, HKept0), kept_(HKept0, HKept).

kept_(none, @(none)) :- !.
kept_(K, S) :- atom_string(K, S).

load_domain_(File) :-
    absolute_file_name(File, Abs, [access(read), file_type(prolog)]),
    (   current_module(grasper_domain),
        module_property(grasper_domain, file(Loaded))
    ->  (   Loaded == Abs -> true
        ;   permission_error(load, domain_theory, File)
        )
    ;   load_files(user:Abs, [if(not_loaded)])
    ).

%!  kb_assert_scene(+Objects:list, +Target:atom, +Gripper:list) is det.
%
%   Objects is a list of `[Name, Vertices]`, Vertices a list of `[X, Y]`;
%   Gripper is `[Name, OpeningMM, MaxMM, ParallelWidthMM, PerpWidthMM]`.
%
%   @error existence_error(grasp, Target), with the reason as the context
%          message, if an object's polygon is not a simple CCW one.

kb_assert_scene(Objects, Target, Gripper) :-
    must_be(list, Objects),
    maplist(object_term_, Objects, Terms),
    (   Gripper = [G, O, M, P, Q] -> true ; type_error(gripper_spec, Gripper) ),
    catch(scene_assert(Terms, Target, gripper(G, O, M, P, Q)),
          error(domain_error(simple_ccw_polygon, Name-Problem), _),
          refused_(Target, kb_assert_scene/3,
                   "~w's polygon is not a simple CCW one: ~w", [Name, Problem])).

object_term_([Name, Vs], object(Name, Vs)) :- !.
object_term_(X, _) :- type_error(object_spec, X).

%!  kb_plan(+Target:atom, -Plan:dict) is det.
%
%   Plan Target in the current scene (stored plan first, else full proof):
%   kb_plan_chosen/2's dict with `operators` (kb_plan_operators/2),
%   `proof_nodes` and `proof_depth` (kb_plan_size/2).
%
%   @error existence_error(grasp, Target) if there is no plan.

kb_plan(Target, Plan) :-
    kb_plan_chosen(Target, P0),
    kb_plan_operators(P0.plan_id, Ops),
    kb_plan_size(P0.plan_id, Size),
    Plan = P0.put(_{operators: Ops, proof_nodes: Size.nodes,
                    proof_depth: Size.depth}).

%!  kb_plan_chosen(+Target:atom, -Plan:dict) is det.
%
%   Plan Target in the current scene and say only what was chosen:
%   `plan_id`, `target`, `from_stored_plan`, `params` and `inferences`
%   (what planning took, a load-independent measure of its cost).  This is
%   what the planning path needs; the operators with their monitor texts
%   and the proof size are asked for when they are used.
%
%   @error existence_error(grasp, Target) if there is no plan.

kb_plan_chosen(Target, py{plan_id: Id, target: Target,
                          from_stored_plan: @(Stored), params: Params,
                          inferences: I}) :-
    must_be(atom, Target),
    theory_(T),
    (   gripper(G) -> true ; existence_error(gripper, scene) ),
    statistics(inferences, I0),
    (   catch(plan_goal(T, grasp_object(G, Target), Id, Stored),
              error(python_error('GeometryError', Value), _),
              geometry_refusal_(Target, Value))
    ->  statistics(inferences, I1), I is I1 - I0,
        plan_parameter_values(Id, PVs),
        params_dict_(PVs, Params)
    ;   existence_error(grasp, Target)
    ).

% The geometry could not compute on the scene (grasper.geometry raised
% GeometryError, a PlanningError): a refusal with its message as the reason.
geometry_refusal_(Target, Value) :-
    catch(py_call(str(Value), Why), _, Why = "invalid input"),
    refused_(Target, kb_plan_chosen/2, "the geometry refused the scene: ~w", [Why]).

refused_(Target, Pred, Format, Args) :-
    format(string(Why), Format, Args),
    throw(error(existence_error(grasp, Target), context(Pred, Why))).

%!  kb_plan_operators(+PlanId, -Operators:list) is det.
%
%   The operators of plan PlanId as dicts `name`, `args` and `monitor`
%   (`none` or `step`, `record`, `expectation`, `termination`,
%   `justification`, the texts for people).
%
%   @error existence_error(plan, PlanId) if there is no such plan.

kb_plan_operators(Id, Ops) :-
    must_be(atom, Id),
    plan_operators(Id, Ops0),
    foldl_index_(Ops0, 0, Ops).

%!  kb_plan_size(+PlanId, -Size:dict) is det.
%
%   `nodes` and `depth` of plan PlanId's specific proof.
%
%   @error existence_error(plan, PlanId) if there is no such plan.

kb_plan_size(Id, py{nodes: N, depth: D}) :-
    must_be(atom, Id),
    (   plan_record(Id, _, _, Proof, _, _) -> true
    ;   existence_error(plan, Id)
    ),
    proof_size(Proof, N, D).

%!  kb_explanation(+PlanId, -View:dict) is det.
%
%   The explanation of plan PlanId for people: `text` and the graph
%   (`ids`, `labels`, `edges`).  Kept out of kb_plan/2, which is on the
%   planning path; only reports and recordings need it.
%
%   @error existence_error(plan, PlanId) if there is no such plan.

kb_explanation(Id, py{text: Text, graph: py{ids: Ids, labels: Ls, edges: Es}}) :-
    must_be(atom, Id),
    (   plan_record(Id, _, _, Proof, _, _) -> true
    ;   existence_error(plan, Id)
    ),
    proof_text(Proof, Text),
    proof_graph(Proof, Ids, Ls, Es0),
    maplist(edge_, Es0, Es).

edge_(A-B, [A, B]).

foldl_index_([], _, []).
foldl_index_([op(N, A, M)|T], K, [py{name: N, args: Args, monitor: Mon}|Ds]) :-
    maplist(arg_pair_, A, Pairs), dict_pairs(Args, py, Pairs),
    monitor_dict_(M, K, Mon),
    K1 is K + 1,
    foldl_index_(T, K1, Ds).

arg_pair_(K=V, K-V).

monitor_dict_(none, _, @(none)).
monitor_dict_(monitor(Rec, Exp, Term, Just), K,
              py{step: K, record: Rs, expectation: E, termination: TT,
                 justification: J}) :-
    maplist(term_string_, Rec, Rs),
    grasper_plan:expectation_text_(Exp, E),
    grasper_plan:expectation_text_(Term, TT),
    goal_label(Just, J).

term_string_(T, S) :- format(string(S), "~w", [T]).

params_dict_(PVs, D) :-
    findall(K-V, param_kv_(PVs, K, V), Pairs),
    dict_pairs(D, py, Pairs).

% What the theory reports of each parameter (parameter_field/4), and the
% pads' centre the plan moves to (its move_to step).
param_kv_(PVs, K, V) :-
    theory_(T),
    member(P-Goal, PVs),
    catch(T:parameter_field(P, Goal, K, V0), error(existence_error(_, _), _), fail),
    (   number(V0) -> V = V0 ; format(string(V), "~w", [V0]) ).

%!  kb_check(+PlanId, +Step:integer, +Readings:list, -Verdict:dict) is det.
%
%   Readings is a list of `[Name, Value]`.  Verdict has `ok` (boolean),
%   `expectation` (text) and `step`.

kb_check(Id, Step, Readings, py{ok: @(Ok), expectation: E, step: Step}) :-
    check_step(Id, Step, Readings, Ok, E).

%!  kb_refine(+PlanId, +Step, +Readings, +TrialId, -Refinement:dict) is det.
%
%   Tune after a violated expectation of Step, post the preferences and
%   save the learned file.  Refinement has `tuning_id`, `target`,
%   `tuning_text`, `tuning_graph`, `tuned` (list of `[Param, Direction,
%   Context]`, Context the text of where the posted preference holds),
%   `preferences` (texts of the posted ones), `notes`, `learned_file`,
%   `unexplained` (boolean: no test under the justification was within
%   its error bound, so nothing was tuned; grasper_tune) and
%   `suspect_ranking` (one text per ranked test, most suspect first, when
%   the tuner had to rank them; else empty).

kb_refine(Id, Step, Readings, Trial, py{tuning_id: TId, target: Target,
                                       tuning_text: Text,
                                       tuning_graph: py{ids: Ids, labels: Ls,
                                                        edges: Es},
                                       tuned: Tuned, preferences: Prefs,
                                       notes: Notes, learned_file: File,
                                       unexplained: @(Unexplained),
                                       suspect_ranking: Ranking}) :-
    must_be(atomic, Trial),
    theory_(T),
    refine_step(Id, Step, Readings, Trial, refinement(TId, Tuning, Posted), Notes),
    (   Tuning = unexplained(_, _, _) -> Unexplained = true ; Unexplained = false ),
    suspect_ranking_lines(Tuning, Ranking),
    tuning_text(Tuning, Text),
    tuning_graph(Tuning, Ids, Ls, Es0), maplist(edge_, Es0, Es),
    (   Tuning = tuning(Tg, _, _, _) -> goal_label(Tg, Target) ; Target = "" ),
    findall([P, D, C], ( member(posted(P, D, PId), Posted),
                         pref_context_(T, P, PId, C) ), Tuned),
    findall(S, ( member(posted(P, _, PId), Posted),
                 pref_text_(T, P, PId, S) ), Prefs),
    kb_dir_(Dir),
    learned_save(T, Dir, File0), atom_string(File0, File).

% Where a posted preference holds, for people ("" for everywhere); a room
% preference holds at the candidates it prefers.
pref_context_(T, P, PId, C) :-
    (   grasper_params:room_preference(T, P, PId, Of, R)
    ->  format(string(C), "where the room of ~w > ~4g", [Of, R])
    ;   grasper_params:preference_where(T, P, PId, W),
        grasper_params:where_text(W, C0),
        split_string(C0, "", " ", [C])
    ).

pref_text_(T, P, PId, S) :-
    grasper_params:room_preference(T, P, PId, Of, R), !,
    format(string(S), "~w ~w: prefer candidates where the room of ~w > ~4g", [P, PId, Of, R]).
pref_text_(T, P, PId, S) :-
    preference_intervals(T, P, Ints),
    member(preference(PId, Lo, Hi, R, _), Ints), !,
    grasper_params:preference_where(T, P, PId, W),
    grasper_params:where_text(W, WT),
    format(string(S), "~w ~w: <~q, ~q, ~w>~s", [P, PId, Lo, Hi, R, WT]).

%!  kb_preferences(-Preferences:list) is det.
%
%   Every preference as a dict: `parameter`, `id`, `low`, `high`,
%   `relation`, `failure_point` (expression texts), `trial`,
%   `expectation`, `tuning_id` and `context` (where it holds, "" for
%   everywhere; grasper_params:where_text/2).

kb_preferences(Ps) :-
    theory_(T),
    findall(D, pref_dict_(T, D), Ps).

pref_dict_(T, py{parameter: P, id: Id, low: L, high: "", relation: increasing,
                 failure_point: L, trial: Tr, expectation: E, tuning_id: Tu,
                 context: C}) :-
    T:parameter(P, _, _, _),
    grasper_params:room_preference(T, P, Id, _, _),
    grasper_params:preference(T, P, Id, _, F, origin(trial(Tr0), expectation(E, _), tuning(Tu))),
    expr_text_(F, L),
    pref_context_(T, P, Id, C),
    term_string_(Tr0, Tr).
pref_dict_(T, py{parameter: P, id: Id, low: L, high: H, relation: R,
                 failure_point: FP, trial: Tr, expectation: E, tuning_id: Tu,
                 context: C}) :-
    T:parameter(P, _, _, _),
    preference_intervals(T, P, Ints),
    member(preference(Id, Lo, Hi, R, origin(trial(Tr0), expectation(E, _), tuning(Tu))), Ints),
    grasper_params:preference(T, P, Id, _, F, _),
    maplist(expr_text_, [Lo, Hi, F], [L, H, FP]),
    grasper_params:preference_where(T, P, Id, W),
    grasper_params:where_text(W, C0), split_string(C0, "", " ", [C]),
    term_string_(Tr0, Tr).

expr_text_(E, S) :- format(string(S), "~q", [E]).

%!  kb_quality(+Param:atom, -Quality:dict) is det.
%
%   Samples of Param's quality function in the context of the latest plan
%   (`x`, `q` lists), its breakpoints (`[Expr, X, Q]`) and `chosen`, the
%   value that plan chose (its Quantity; `none` if not a number).
%
%   @error existence_error(context, Param) if no plan gave a context yet.

kb_quality(P, py{parameter: P, x: Xs, q: Qs, breakpoints: Bs,
                 chosen: Chosen}) :-
    must_be(atom, P),
    theory_(T),
    (   T:parameter(P, _, _, _) -> true ; existence_error(parameter, P) ),
    (   latest_context_(P, Ctx) -> true ; existence_error(context, P) ),
    chosen_value_(T, P, Ctx, Chosen),
    quality_samples(T, P, Ctx, 100, Samples),
    findall(X, member(X-_, Samples), Xs),
    findall(Q, member(_-Q, Samples), Qs),
    quality_breakpoints(T, P, Breaks),
    findall([ES, X, Q], ( member(E-Q, Breaks), eval_expr(T, P, Ctx, E, X),
                          expr_text_(E, ES) ), Bs).

chosen_value_(T, P, Ctx, Chosen) :-
    copy_term(Ctx, C),
    (   T:parameter(P, _, C, Q), number(Q) -> Chosen = Q ; Chosen = @(none) ).

%!  kb_parameters(-Parameters:list) is det.
%
%   The theory's plan parameters in declaration order, each a dict with
%   `name`, `kind` (`continuous` or `discrete`) and `unit`: the theory's
%   `parameter_unit(Name, Unit)` if it declares one, else "".

kb_parameters(Ps) :-
    theory_(T),
    findall(py{name: P, kind: K, unit: U},
            ( T:parameter(P, K, _, _), parameter_unit_(T, P, U) ), Ps).

parameter_unit_(T, P, U) :-
    (   current_predicate(T:parameter_unit/2), T:parameter_unit(P, U0)
    ->  atom_string(U0, U)
    ;   U = ""
    ).

latest_context_(P, Ctx) :-
    latest_plan(Id),
    plan_parameter_values(Id, PVs),
    memberchk(P-Ctx, PVs), !.

%!  kb_rules(+Param:atom, -Text:string) is det.
%
%   The current parameter rules of Param as Prolog text.

kb_rules(P, Text) :-
    must_be(atom, P),
    theory_(T),
    rules_text(T, P, Text).
