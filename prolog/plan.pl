:- module(grasper_plan,
          [ % Planning
            plan_goal/4,                % +Theory, +Goal, -PlanId, -FromStored
            plan_record/6,              % ?PlanId, ?Theory, ?Goal, ?Proof, ?GenProof, ?FromStored
            plan_operators/2,           % +PlanId, -Operators
            plan_parameter_values/2,    % +PlanId, -ParamValues
            % Monitors
            check_step/5,               % +PlanId, +Step, +Readings, -Ok, -Expectation
            refine_step/6,              % +PlanId, +Step, +Readings, +TrialId, -Refinement, -Notes
            % Stored generalized plans
            stored_plan/5,              % ?Theory, ?Id, ?General, ?Conditions, ?GenProof
            store_plan/4,               % +Theory, +General, +Conditions, +GenProof
            tuning_record/4,            % ?Theory, ?Id, ?TrialId, ?Tuning
            plans_reset/1,              % +Theory
            plans_snapshot/2,           % +Theory, -Clauses
            plans_restore/2             % +Theory, +Clauses
          ]).
:- use_module(library(error), [must_be/2, domain_error/2, existence_error/2]).
:- use_module(library(apply), [maplist/3, maplist/4, foldl/4]).
:- use_module(library(lists), [member/2, nth0/3, append/3]).
:- use_module(grasper_prolog(ebg),
              [ebg/5, prove_condition/3, proof_goal/2, proof_children/2]).
:- use_module(grasper_prolog(tune), [tune/5, unexplained_summary/2]).
:- use_module(grasper_prolog(params),
              [post_preference/7, eval_expr/5, preference_intervals/3]).
:- use_module(grasper_prolog(qcalc), [test_goal/1]).

:- dynamic
    plan_/6,            % PlanId, Theory, Goal, Proof, GenProof, FromStored
    stored_/5,          % Theory, Id, General, Conditions, GenProof
    tuning_/4,          % Theory, TuningId, TrialId, Tuning
    plan_counter_/1.    % N

/** <module> Monitored plans: planning, stored plans, checking, refining

plan_goal/4 first tries the stored generalized plans (each `General :-
Conditions` learned by EBG, with its general proof) and only then a full EBG
proof, whose generalization it stores.  Applying a stored plan proves its
conditions in order (parameter conditions call the parameter rules current
*now*, so re-tuning never invalidates a stored plan) and rebuilds the
specific proof from the stored general proof.

The operator sequence is the `operator(Name, Args, Monitor)` leaves of the
proof in order; Monitor is `none` or `monitor(Record, Expectation,
Termination, Justification)`, the paper's Figure 7.  Readings are
`Name-Value` pairs with Name one of `force(zed)`, `position(zed)`,
`opening`, `opening_change`; expectations are comparisons of a reading
(lt/le/gt/ge with a threshold, or `near(Reading, Value, Tolerance)`) and
are checked here, never by the caller.

refine_step/6 handles a violated expectation: it builds the qualitative
tuning proof over the monitor's justification (grasper_tune) and posts, for
each (parameter, direction), a preference at the failure point
(grasper_params), recording its origin `origin(trial(TrialId),
expectation(Text), tuning(TuningId))`.
*/

plan_counter_(0).
max_plans_(200).            % plan records kept in memory

%!  plan_goal(+Theory, +Goal, -PlanId, -FromStored:boolean) is semidet.
%
%   Plan Goal: a stored plan if one applies, else a full EBG proof (whose
%   generalization is then stored).  Fails if Goal has no proof.

plan_goal(T, Goal, PlanId, FromStored) :-
    (   apply_stored_(T, Goal, Proof, GenProof)
    ->  FromStored = true
    ;   ebg(T, Goal, Proof, GenProof, Conds)
    ->  FromStored = false,
        generalized_goal_(GenProof, General),
        store_plan(T, General, Conds, GenProof)
    ;   fail
    ),
    new_plan_id_(PlanId),
    assertz(plan_(PlanId, T, Goal, Proof, GenProof, FromStored)),
    prune_plans_.

generalized_goal_(GP, G) :- proof_goal(GP, G).

new_plan_id_(Id) :-
    retract(plan_counter_(N0)), N is N0 + 1, assertz(plan_counter_(N)),
    format(atom(Id), 'plan_~d', [N]).

prune_plans_ :-
    max_plans_(Max),
    aggregate_all(count, plan_(_, _, _, _, _, _), N),
    (   N > Max, once(retract(plan_(_, _, _, _, _, _))) -> true ; true ).

%!  plan_record(?PlanId, ?Theory, ?Goal, ?Proof, ?GenProof, ?FromStored) is nondet.
%
%   A plan made by plan_goal/4.

plan_record(Id, T, G, P, GP, S) :- plan_(Id, T, G, P, GP, S).

apply_stored_(T, Goal, Proof, GenProof) :-
    stored_(T, _, General, Conds, GP),
    copy_term(General-Conds-GP, Goal-Conds1-GP1),
    maplist(prove_condition(T), Conds1, LeafProofs),
    rebuild_(GP1, Proof, LeafProofs, []), !,
    copy_term(General-GP, _-GenProof).

rebuild_(node(Id, G, Cs), node(Id, G, Ps), L0, L) :- !,
    foldl(rebuild_fold_, Cs, Ps, L0, L).
rebuild_(_, P, [P|L], L).

rebuild_fold_(C, P, L0, L) :- rebuild_(C, P, L0, L).

%!  store_plan(+Theory, +General, +Conditions, +GenProof) is det.
%
%   Keep a generalized plan unless a variant of it is stored already.

store_plan(T, General, Conds, GP) :-
    (   stored_(T, _, G2, C2, _), G2-C2 =@= General-Conds
    ->  true
    ;   aggregate_all(count, stored_(T, _, _, _, _), N), N1 is N + 1,
        format(atom(Id), 'gplan_~d', [N1]),
        assertz(stored_(T, Id, General, Conds, GP))
    ).

%!  stored_plan(?Theory, ?Id, ?General, ?Conditions, ?GenProof) is nondet.
%
%   A stored generalized plan.

stored_plan(T, Id, G, C, GP) :- stored_(T, Id, G, C, GP).

%!  plan_operators(+PlanId, -Operators:list) is det.
%
%   Operators are `op(Name, Args, Monitor)` in execution order (specific).
%
%   @error existence_error(plan, PlanId) for an unknown plan.

plan_operators(Id, Ops) :-
    plan_known_(Id, _, _, Proof, _),
    operator_leaves_(Proof, Ops).

plan_known_(Id, T, G, P, GP) :-
    (   plan_(Id, T, G, P, GP, _) -> true ; existence_error(plan, Id) ).

operator_leaves_(Proof, Ops) :-
    phrase(ops_(Proof), Ops).

ops_(leaf(operator(N, A, M))) --> !, [op(N, A, M)].
ops_(P) --> { proof_children(P, Cs) }, ops_list_(Cs).
ops_list_([]) --> [].
ops_list_([C|Cs]) --> ops_(C), ops_list_(Cs).

%!  plan_parameter_values(+PlanId, -Values:list) is det.
%
%   `Param-Goal` for every parameter goal of the plan (specific).

plan_parameter_values(Id, Values) :-
    plan_known_(Id, _, _, Proof, _),
    findall(P-G, sub_pnode_(Proof, pnode(P, _, _, G, _)), Values).

sub_pnode_(P, P) :- P = pnode(_, _, _, _, _).
sub_pnode_(P, S) :- proof_children(P, Cs), member(C, Cs), sub_pnode_(C, S).

                 /*******************************
                 *           MONITORS           *
                 *******************************/

%!  check_step(+PlanId, +Step:integer, +Readings:list, -Ok:boolean,
%!             -Expectation:string) is det.
%
%   Check the expectation of operator Step (0-based) against Readings
%   (`Name-Value`); Ok is `true` for an operator without a monitor.
%
%   @error existence_error(plan, PlanId), existence_error(step, Step).
%   @error existence_error(reading, Name) if a needed reading is missing.
%   @error domain_error(reading_name, Name) for an unknown reading name.

check_step(Id, Step, Readings, Ok, Text) :-
    step_monitor_(Id, Step, Monitor),
    (   Monitor = monitor(_, Exp, _, _)
    ->  readings_(Readings, Rs),
        expectation_text_(Exp, Text),
        (   expectation_holds_(Exp, Rs) -> Ok = true ; Ok = false )
    ;   Ok = true, Text = "none"
    ).

step_monitor_(Id, Step, Monitor) :-
    must_be(nonneg, Step),
    plan_operators(Id, Ops),
    (   nth0(Step, Ops, op(_, _, Monitor)) -> true
    ;   existence_error(step, Step)
    ).

readings_(Readings, Rs) :-
    must_be(list, Readings),
    maplist(reading_, Readings, Rs).

reading_(Name-V, R-V) :- !,
    (   reading_name_(R, Name) -> true ; domain_error(reading_name, Name) ),
    must_be(number, V).
reading_([Name, V], R) :- !, reading_(Name-V, R).
reading_(X, _) :- domain_error(reading, X).

reading_name_(force(zed), 'force(zed)').
reading_name_(position(zed), 'position(zed)').
reading_name_(opening, opening).
reading_name_(opening_change, opening_change).

reading_value_(R, Rs, V) :-
    (   memberchk(R-V, Rs) -> true
    ;   reading_name_(R, Name), existence_error(reading, Name)
    ).

expectation_holds_(near(R, Target, Tol), Rs) :- !,
    reading_value_(R, Rs, V),
    abs(V - Target) =< Tol.
expectation_holds_(Exp, Rs) :-
    test_goal(Exp), Exp =.. [F, R, Limit],
    reading_value_(R, Rs, V),
    Test =.. [F, V, Limit],
    call(grasper_qcalc:Test).

expectation_text_(near(R, T, Tol), S) :- !,
    format(string(S), "|~w - ~4g| =< ~w", [R, T, Tol]).
expectation_text_(Exp, S) :-
    Exp =.. [F, R, L], op_text_(F, Op), !,
    format(string(S), "~w ~w ~w", [R, Op, L]).
expectation_text_(Exp, S) :- format(string(S), "~q", [Exp]).

op_text_(lt, <).
op_text_(le, =<).
op_text_(gt, >).
op_text_(ge, >=).

%!  refine_step(+PlanId, +Step, +Readings, +TrialId, -Refinement, -Notes) is det.
%
%   Refinement is `refinement(TuningId, Tuning, Posted)` with Tuning from
%   grasper_tune:tune/5 (or `none` if no parameter can be tuned) and Posted
%   the list of `posted(Param, Direction, PrefId)`; Notes lists strings
%   about preferences that could not be posted (inconsistent ones).  An
%   *unexplained* failure (Tuning `unexplained(Goal, Ranking, Values)`: no
%   test under the justification is within its error bound, see
%   grasper_tune) tunes nothing, posts nothing and keeps no tuning record
%   (TuningId `none`); its one note starts with "unexplained:" and names
%   the closest test, its margin and its bound.
%
%   @error domain_error(violated_expectation, Step) if the expectation holds.

refine_step(Id, Step, Readings, Trial, refinement(TId, Tuning, Posted), Notes) :-
    check_step(Id, Step, Readings, Ok, Text),
    (   Ok == false -> true ; domain_error(violated_expectation, Step) ),
    plan_known_(Id, T, _, Proof, GenProof),
    operator_leaves_(GenProof, GenOps),
    nth0(Step, GenOps, op(_, _, monitor(_, _, _, Just))),
    (   tune(T, Proof, GenProof, Just, Tuning0)
    ->  Tuning = Tuning0,
        (   Tuning = unexplained(_, _, _)
        ->  TId = none, Posted = [],
            unexplained_summary(Tuning, Summary),
            string_concat("unexplained: ", Summary, Note),
            Notes = [Note]
        ;   new_tuning_id_(T, TId),
            assertz(tuning_(T, TId, Trial, Tuning)),
            Tuning = tuning(_, _, Tuned, _),
            Origin = origin(trial(Trial), expectation(Text, Readings), tuning(TId)),
            foldl(post_(T, Id, Origin), Tuned, []-[], Posted-Notes)
        )
    ;   Tuning = none, TId = none, Posted = [],
        Notes = ["no tunable parameter supports the violated expectation"]
    ).

new_tuning_id_(T, Id) :-
    aggregate_all(count, tuning_(T, _, _, _), N), N1 is N + 1,
    format(atom(Id), 'tuning_~d', [N1]).

post_(T, PlanId, Origin, Param-Dir, P0-N0, P-N) :-
    dir_relation_(Dir, Rel),
    plan_known_(PlanId, T, _, Proof, _),
    once(sub_pnode_(Proof, pnode(Param, _, Value, Ctx, _))),
    failure_point_(T, Param, Value, Ctx, FP),
    catch(( post_preference(T, Param, Rel, FP, Ctx, Origin, PId),
            P = [posted(Param, Dir, PId)|P0], N = N0 ),
          error(domain_error(consistent_preferences, Why), _),
          ( P = P0,
            format(string(Note), "~w: ~w preference at ~q not posted: ~q",
                   [Param, Rel, FP, Why]),
            N = [Note|N0] )).

dir_relation_(increase, increasing).
dir_relation_(decrease, decreasing).

failure_point_(T, Param, Value, Ctx, FP) :-
    T:parameter(Param, _, Tmpl, Q),
    copy_term(Tmpl-Q, Ctx-QV),
    (   Value == quantity
    ->  FP = QV
    ;   eval_expr(T, Param, Ctx, Value, EV),
        D is QV - EV,
        (   abs(D) =< 1.0e-6 -> FP = Value
        ;   DR is round(D * 100) / 100, FP = Value + DR
        )
    ).

%!  tuning_record(?Theory, ?Id, ?TrialId, ?Tuning) is nondet.
%
%   A tuning proof made by refine_step/6.

tuning_record(T, Id, Trial, Tuning) :- tuning_(T, Id, Trial, Tuning).

                 /*******************************
                 *             STATE            *
                 *******************************/

%!  plans_reset(+Theory) is det.
%
%   Forget plans, stored generalized plans and tuning records of Theory.

plans_reset(T) :-
    retractall(plan_(_, T, _, _, _, _)),
    retractall(stored_(T, _, _, _, _)),
    retractall(tuning_(T, _, _, _)).

%!  plans_snapshot(+Theory, -Clauses:list) is det.
%
%   `learned_plan(Id, General, Conditions, GenProof)` and
%   `learned_tuning(Id, TrialId, Tuning)` clauses for a learned file.

plans_snapshot(T, Clauses) :-
    findall(learned_plan(Id, G, C, GP), stored_(T, Id, G, C, GP), Ps),
    findall(learned_tuning(Id, Tr, Tu), tuning_(T, Id, Tr, Tu), Ts),
    append(Ps, Ts, Clauses).

%!  plans_restore(+Theory, +Clauses:list) is det.
%
%   Replace the stored plans and tuning records by those in Clauses.

plans_restore(T, Clauses) :-
    retractall(stored_(T, _, _, _, _)),
    retractall(tuning_(T, _, _, _)),
    forall(member(learned_plan(Id, G, C, GP), Clauses),
           assertz(stored_(T, Id, G, C, GP))),
    forall(member(learned_tuning(Id, Tr, Tu), Clauses),
           assertz(tuning_(T, Id, Tr, Tu))).
