:- module(grasper_plan,
          [ % Planning
            plan_goal/4,                % +Theory, +Goal, -PlanId, -FromStored
            plan_goal/5,                % +Theory, +Goal, +Options, -PlanId, -FromStored
            plan_record/6,              % ?PlanId, ?Theory, ?Goal, ?Proof, ?GenProof, ?FromStored
            latest_plan/1,              % -PlanId
            plan_operators/2,           % +PlanId, -Operators
            plan_parameter_values/2,    % +PlanId, -ParamValues
            % Monitors
            check_step/5,               % +PlanId, +Step, +Readings, -Ok, -Expectation
            refine_step/6,              % +PlanId, +Step, +Readings, +TrialId, -Refinement, -Notes
            % Stored generalized plans
            stored_plan/5,              % ?Theory, ?Id, ?General, ?Conditions, ?GenProof
            store_plan/5,               % +Theory, +General, +Conditions, +GenProof, -Id
            tuning_record/4,            % ?Theory, ?Id, ?TrialId, ?Tuning
            plans_reset/1,              % +Theory
            plans_snapshot/2,           % +Theory, -Clauses
            plans_restore/2             % +Theory, +Clauses
          ]).
:- use_module(library(error), [must_be/2, domain_error/2, existence_error/2]).
:- use_module(library(option), [option/3]).
:- use_module(library(apply), [maplist/3, maplist/4, foldl/4]).
:- use_module(library(lists), [member/2, nth0/3, append/3]).
:- use_module(grasper_prolog(ebg), [ebg/5, proof_goal/2, proof_children/2]).
:- use_module(grasper_prolog(gplan),
              [gplan_compile/5, gplan_apply/3, gplan_reset/1]).
:- use_module(grasper_prolog(tune), [tune/5, unexplained_summary/2]).
:- use_module(grasper_prolog(params),
              [post_preference/8, eval_expr/5, preference_intervals/3,
               failure_where/4, choice_room/5]).
:- use_module(grasper_prolog(qcalc), [test_goal/1]).

:- dynamic
    plan_/6,            % PlanId, Theory, Goal, Proof, StoredId, FromStored
    plan_summary_/2,    % PlanId, view(Operators, ParamValues)
    stored_/5,          % Theory, Id, General, Conditions, GenProof
    tuning_/4.          % Theory, TuningId, TrialId, Tuning

/** <module> Monitored plans: planning, stored plans, checking, refining

plan_goal/4 first calls the stored generalized plans of the goal, compiled
into one clause (grasper_gplan: the operational conditions of each learned
`General :- Conditions`, in proof order, sharing the steps before their
explanations differ), and only if no stored plan covers the scene does it
explain the goal in full with EBG, storing the generalization (and
recompiling).  The compiled clause visits exactly what the full explanation
would, so it chooses the same grasp with the same specific proof, and when
it finds none the goal has no proof: the scene is refused without a full
search.  Parameter conditions call the parameter rules current *now*, so
re-tuning never invalidates a stored plan.

The operator sequence is the `operator(Name, Args, Monitor)` conditions of
the plan in order; Monitor is `none` or `monitor(Record, Expectation,
Termination, Justification)`, the paper's Figure 7.  Readings are
`Name-Value` pairs with Name one of `force(zed)`, `position(zed)`,
`opening`, `opening_change`; expectations are comparisons of a reading
(lt/le/gt/ge with a threshold, or `near(Reading, Value, Tolerance)`) and
are checked here, never by the caller.

refine_step/6 handles a violated expectation: it builds the qualitative
tuning proof over the monitor's justification (grasper_tune) and posts, for
each (parameter, direction), a preference at the failure point
(grasper_params), recording its origin `origin(trial(TrialId),
expectation(Text), tuning(TuningId))` and the context it holds in (the
failure's room, grasper_params:failure_where/4).

Bookkeeping is constant per plan: plan ids come from a counter and the
record `max_plans_` back is dropped by its id when a plan is added.
*/

max_plans_(200).            % plan records kept in memory

%!  plan_goal(+Theory, +Goal, -PlanId, -FromStored:boolean) is semidet.
%
%   Plan Goal: by the stored plans if one applies, else by a full EBG
%   proof (whose generalization is then stored).  If that finds no plan
%   and the search reached a continuous parameter's fallback rules, it is
%   done again with them enabled (grasper_params:best_first/1).  Fails if
%   Goal has no proof (decided by the stored plans alone when they cover
%   the theory's alternatives for the scene, see grasper_gplan).

plan_goal(T, Goal, PlanId, FromStored) :-
    plan_goal(T, Goal, [], PlanId, FromStored).

%!  plan_goal(+Theory, +Goal, +Options, -PlanId, -FromStored:boolean) is semidet.
%
%   plan_goal/4 with Options:
%
%   @arg stored(Bool)  `false`: explain Goal in full even if a stored plan
%        applies (its generalization is stored as usual); default `true`.

plan_goal(T, Goal, Options, PlanId, FromStored) :-
    option(stored(UseStored), Options, true),
    must_be(boolean, UseStored),
    grasper_params:best_first(
        grasper_plan:plan_pass_(T, Goal, UseStored, SId, View, Proof, FromStored)),
    flag(grasper_plan_id, N, N + 1),
    N1 is N + 1,
    format(atom(PlanId), 'plan_~d', [N1]),
    assertz(plan_(PlanId, T, Goal, Proof, SId, FromStored)),
    assertz(plan_summary_(PlanId, View)),
    max_plans_(Max),
    Old is N1 - Max,
    (   Old > 0, format(atom(OldId), 'plan_~d', [Old]),
        retract(plan_(OldId, _, _, _, _, _))
    ->  retractall(plan_summary_(OldId, _))
    ;   true
    ).

% One planning pass: the stored plans, else a full explanation (stored).
% The first pass has the continuous parameters at their best values; the
% second, only if the first finds no plan, tries their fallback values too
% (grasper_params:fallback/0).
plan_pass_(T, Goal, UseStored, SId, View, Proof, FromStored) :-
    (   UseStored == true -> gplan_apply(T, Goal, Outcome) ; Outcome = none ),
    (   Outcome = plan(SId, View, Proof)
    ->  FromStored = true
    ;   ebg(T, Goal, Proof, GenProof, Conds)
    ->  FromStored = false,
        proof_goal(GenProof, General),
        store_plan(T, General, Conds, GenProof, SId),
        proof_view_(Proof, View)
    ).

% The view of a plan: its operators and parameter goals, the conditions
% of kind operator(N, A, M) and param(Name, Goal) in order (made once per
% stored plan when it is compiled, filled in by the plan's bindings).
conditions_view_(Conds, view(Ops, PVs)) :-
    view_(Conds, Ops, PVs).

view_([], [], []).
view_([C|Cs], Os, Ps) :-
    (   C = operator(N, A, M) -> Os = [op(N, A, M)|Os1], Ps = Ps1
    ;   C = param(P, G) -> Os = Os1, Ps = [P-G|Ps1]
    ;   Os = Os1, Ps = Ps1
    ),
    view_(Cs, Os1, Ps1).

% The same view of a full explanation's specific proof (its conditions
% are the leaves and parameter nodes outside parameter nodes).
proof_view_(Proof, View) :-
    phrase(proof_conditions_(Proof), Conds),
    conditions_view_(Conds, View).

proof_conditions_(node(_, _, Ps)) --> !, proof_conditions_list_(Ps).
proof_conditions_(pnode(Name, _, _, G, _)) --> !, [param(Name, G)].
proof_conditions_(all(G, _)) --> !, [G].
proof_conditions_(leaf(G)) --> [G].

proof_conditions_list_([]) --> [].
proof_conditions_list_([P|Ps]) --> proof_conditions_(P), proof_conditions_list_(Ps).

%!  plan_record(?PlanId, ?Theory, ?Goal, ?Proof, ?GenProof, ?FromStored) is nondet.
%
%   A plan made by plan_goal/4 (one of the latest 200): its specific proof
%   and the general proof of the stored plan it follows (a fresh copy).

plan_record(Id, T, G, P, GP, S) :-
    plan_(Id, T, G, P, SId, S),
    stored_(T, SId, _, _, GP0),
    copy_term(GP0, GP).

%!  latest_plan(-PlanId) is nondet.
%
%   The plans made by plan_goal/4 that are still kept, newest first.

latest_plan(Id) :-
    flag(grasper_plan_id, N, N),
    max_plans_(Max),
    Span is min(N, Max) - 1,
    between(0, Span, K), I is N - K,
    format(atom(Id), 'plan_~d', [I]),
    plan_(Id, _, _, _, _, _).

%!  store_plan(+Theory, +General, +Conditions, +GenProof, -Id) is det.
%
%   Keep a generalized plan unless a variant of it is stored already (Id
%   is then that plan's), and recompile the stored plans of its goal.

store_plan(T, General, Conds, GP, Id) :-
    (   stored_(T, Id0, G2, C2, _), G2-C2 =@= General-Conds
    ->  Id = Id0
    ;   aggregate_all(count, stored_(T, _, _, _, _), N),
        between(N, inf, K), K1 is K + 1,
        format(atom(Id), 'gplan_~d', [K1]),
        \+ stored_(T, Id, _, _, _), !,
        assertz(stored_(T, Id, General, Conds, GP)),
        compile_stored_(T, General)
    ).

% Compile the stored plans of Goal's predicate; a plan whose general proof
% no longer follows the theory is dropped (with a warning).
compile_stored_(T, Goal) :-
    functor(Goal, N, A), functor(G, N, A),
    findall(Id-GP, stored_(T, Id, G, _, GP), Plans),
    gplan_compile(T, G, Plans, grasper_plan:conditions_view_, Rejected),
    forall(member(Id, Rejected),
           ( retract(stored_(T, Id, _, _, _)),
             print_message(warning, grasper(stale_plan(Id))) )).

%!  stored_plan(?Theory, ?Id, ?General, ?Conditions, ?GenProof) is nondet.
%
%   A stored generalized plan: `General :- Conditions` applies where its
%   operational conditions hold.

stored_plan(T, Id, G, C, GP) :- stored_(T, Id, G, C, GP).

%!  plan_operators(+PlanId, -Operators:list) is det.
%
%   Operators are `op(Name, Args, Monitor)` in execution order (specific).
%
%   @error existence_error(plan, PlanId) for an unknown plan.

plan_operators(Id, Ops) :-
    plan_view_(Id, view(Ops, _)).

plan_view_(Id, View) :-
    (   plan_summary_(Id, View0) -> View = View0
    ;   existence_error(plan, Id)
    ).

plan_known_(Id, T, G, P, GP) :-
    (   plan_record(Id, T, G, P, GP, _) -> true ; existence_error(plan, Id) ).

operator_leaves_(Proof, Ops) :-
    phrase(ops_(Proof), Ops).

ops_(leaf(operator(N, A, M))) --> !, [op(N, A, M)].
ops_(P) --> { proof_children(P, Cs) }, ops_list_(Cs).
ops_list_([]) --> [].
ops_list_([C|Cs]) --> ops_(C), ops_list_(Cs).

%!  plan_parameter_values(+PlanId, -Values:list) is det.
%
%   `Param-Goal` for every parameter condition of the plan (specific).
%
%   @error existence_error(plan, PlanId) for an unknown plan.

plan_parameter_values(Id, Values) :-
    plan_view_(Id, view(_, Values)).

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

post_(T, PlanId, Origin, Tuned, P0-N0, P-N) :-
    plan_known_(PlanId, T, _, Proof, _),
    (   preference_of_(T, Proof, Tuned, Param, Dir, Rel, FP, Ctx, Where)
    ->  catch(( post_preference(T, Param, Rel, FP, Ctx, Origin, Where, PId),
                P = [posted(Param, Dir, PId)|P0], N = N0 ),
              error(domain_error(consistent_preferences, Why), _),
              ( P = P0,
                format(string(Note), "~w: ~w preference at ~q not posted: ~q",
                       [Param, Rel, FP, Why]),
                N = [Note|N0] ))
    ;   Tuned = Param-room(Of)      % the room cannot be computed at the failure
    ->  P = P0,
        format(string(Note), "~w: the room of ~w at the failure cannot be computed", [Param, Of]),
        N = [Note|N0]
    ).

% preference_of_(T, Proof, Tuned, Param, Dir, Relation, FailPoint, Ctx, Where):
% what a tuning Param-Dir posts: a preference along the quantity at the
% value the failing rule chose; for Param-room(Of), a room preference at
% Of's room at the failure (choice_room/5).
preference_of_(T, Proof, Param-room(Of), Param, increase, increasing, room(Of, Room), Ctx, none) :- !,
    once(sub_pnode_(Proof, pnode(Param, _, _, Ctx, _))),
    choice_room(T, Param, Ctx, Of, Room0),
    Room is round(Room0 * 100) / 100.
preference_of_(T, Proof, Param-Dir, Param, Dir, Rel, FP, Ctx, Where) :-
    dir_relation_(Dir, Rel),
    once(sub_pnode_(Proof, pnode(Param, _, Value, Ctx, _))),
    failure_point_(T, Param, Value, Ctx, FP),
    failure_where(T, Param, Ctx, Where).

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
    forall(retract(plan_(Id, T, _, _, _, _)), retractall(plan_summary_(Id, _))),
    retractall(stored_(T, _, _, _, _)),
    retractall(tuning_(T, _, _, _)),
    gplan_reset(T).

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
    forall(retract(plan_(Id, T, _, _, _, _)), retractall(plan_summary_(Id, _))),
    retractall(stored_(T, _, _, _, _)),
    retractall(tuning_(T, _, _, _)),
    gplan_reset(T),
    forall(member(learned_plan(Id, G, C, GP), Clauses),
           assertz(stored_(T, Id, G, C, GP))),
    forall(member(learned_tuning(Id, Tr, Tu), Clauses),
           assertz(tuning_(T, Id, Tr, Tu))),
    findall(N/A, ( stored_(T, _, G, _, _), functor(G, N, A) ), Fs0),
    sort(Fs0, Fs),
    forall(member(N/A, Fs), ( functor(G, N, A), compile_stored_(T, G) )).
