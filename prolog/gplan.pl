:- module(grasper_gplan,
          [ % Compiled generalized plans
            gplan_compile/5,            % +Theory, +Goal, +Plans, :View, -Rejected
            gplan_apply/3,              % +Theory, +Goal, -Outcome
            gplan_clause/3,             % +Theory, +Goal, -Clause
            gplan_reset/1,              % +Theory
            % Compiled theory goals
            compiled_goal/4             % +Theory, +Goal, -Call, -Proof
          ]).
:- use_module(library(apply), [maplist/3, include/3, exclude/3, partition/4, foldl/6]).
:- use_module(library(lists), [append/3, member/2, reverse/2]).
:- use_module(library(error), [domain_error/2]).
:- use_module(grasper_prolog(ebg), [prove/3]).

:- meta_predicate gplan_compile(+, +, +, 2, -).

:- dynamic
    trie_/3,            % Theory, Goal, Result        (the compiled plans of Goal)
    trie_plans_/3,      % Theory, Name/Arity, PlanIds
    param_code_/4,      % Theory, Param, Goal, Proof  (the current parameter rules)
    param_version_/3,   % Theory, Param, Stamp        (the rules param_code_ was made from)
    compiled_/3.        % Theory, Name, Arity         (theory predicates compiled)

/** <module> Generalized plans compiled to Prolog clauses

The classic result of explanation-based generalization is a new rule: the
operational conditions of the generalized explanation as the body of an
ordinary clause, indexed on its goal and called directly.  gplan_compile/5
makes that clause for the generalized plans of a goal (grasper_plan stores
them, each with the general proof EBG gave), and gplan_apply/3 calls it.

**Several plans, one clause.**  Plans whose explanations differ in structure
(different rules at some step) share the steps before the first difference;
the clause is their *trie*: the steps in proof order, and where the rules of
a goal differ, a disjunction over the theory's rules for that goal *in the
theory's order*.  A rule no stored plan used is a *hole*: if its body and
the rest of the goals after it can be proved (by the meta-interpreter), the
clause answers `uncovered(RuleId)` there, and the caller explains the goal in
full (and stores the new plan); if they cannot, the search goes on, as the
full search would.  So the clause visits exactly what the full, depth-first
explanation visits, in the same order:

  - it chooses what a full explanation chooses (the first proof), with the
    same specific proof, whenever it answers a plan;
  - if it fails, the full explanation fails too: a scene with no grasp is
    refused without a full search.

A plan that no longer applies costs only its own steps up to the first that
fails, where the full search would try it too; the steps shared with the
plan that applies are run once.  A stored plan whose general proof no
longer follows the theory (a rule it used is gone) is left out.

**Conditions.**  Each step runs its goal as the meta-interpreter would:
operational leaves as `call(Theory:Goal)`, `Module:Goal` leaves as such,
`all(Gen, Goal)` for every solution of Gen, parameter goals by the
parameter rules current *now* (refreshed before each call: a regenerated
rule set is recompiled), rule steps by unifying the goal with the rule's
head.  Goals the explanation kept whole (parameter rule bodies, the bodies
of `all/2`, the candidates a discrete parameter's `best_of/5` or `best_of/6`
enumerates and a room preference's goals) call the theory compiled clause
by clause, every rule in order, so they too visit what the meta-interpreter
visits (an `all/2` ends at its first failing instance, as the
meta-interpreter's does).  Operationality and parameter goals
are decided on a goal's functor when compiling (the theory must not make
them depend on arguments), and rules are told apart by their ids.

**Compiling is partial evaluation, nothing else.**  A goal with one rule is
unfolded into its body; an operational leaf defined by one static clause of
arithmetic (the calculation and test predicates, threshold facts) into that
clause; unifications are made while compiling where that cannot change
what an earlier goal sees (no variable of an earlier `all/2`, parameter or
`Module:Goal` condition is bound or aliased, and not below a rule step with
alternatives); arithmetic is compiled inline.  The clause builds the
specific proof tree (`leaf/1`, `node/3`, `pnode/5`, `all/2` of grasper_ebg)
as it goes, the same tree the full explanation gives, so nothing has to be
re-proved afterwards.

```
?- gplan_apply(grasper_domain, grasp_object(g, o1), plan(Id, View, Proof)).
```
*/

                 /*******************************
                 *        COMPILED PLANS        *
                 *******************************/

%!  gplan_compile(+Theory, +Goal, +Plans:list, :View, -Rejected:list) is det.
%
%   Make the clause of the generalized plans of Goal's predicate: Plans is
%   a list of `Id-GenProof` (the general proof EBG gave for each), all of a
%   goal of Goal's name and arity.  `call(View, Conditions, V)` is run once
%   per plan when compiling, on its (general) conditions in proof order;
%   the term V it gives, filled in by the plan's bindings, is what
%   gplan_apply/3 answers for that plan (e.g. its operators, so nothing is
%   searched afterwards).  Rejected lists the ids of the plans whose
%   general proof does not follow the theory (a rule it no longer has, a
%   step of another kind), which are left out.  Replaces any previous
%   clause; with no plans left the goal has no compiled plans.

gplan_compile(T, Goal, Plans, View, Rejected) :-
    functor(Goal, N, A), functor(G, N, A),
    retractall(trie_(T, G, _)),
    retractall(trie_plans_(T, N/A, _)),
    maplist(plan_events_, Plans, Paths0),
    partition(path_follows_theory_(T, G), Paths0, Paths, Bad),
    findall(Id, member(Id-_, Bad), Rejected),
    (   Paths == [] -> true
    ;   gen_(T, View, free, [g(G, Top)], Paths, [], Top, R, Code),
        assert_code_((trie_(T, G, R) :- Code)),
        findall(Id, member(Id-_, Paths), Ids),
        assertz(trie_plans_(T, N/A, Ids))
    ).

plan_events_(Id-GP, Id-Events) :-
    phrase(events_(GP), Events).

events_(node(Id, _, Cs)) --> !, [step(Id)], events_list_(Cs).
events_(leaf(all(_, _))) --> !, [all].
events_(leaf(_)) --> !, [leaf].
events_(param(Name, _)) --> [param(Name)].

events_list_([]) --> [].
events_list_([C|Cs]) --> events_(C), events_list_(Cs).

% The events of a plan, run on the resolvent [Goal] with the theory as it
% is now, use every event and end with nothing left to prove.
path_follows_theory_(T, G, _-Events) :-
    \+ \+ follows_(Events, T, [G]).

follows_([], _, []).
follows_([E|Es], T, [G|Gs]) :-
    goal_kind_(T, G, Kind),
    follows_kind_(Kind, E, T, G, Gs, Gs1),
    follows_(Es, T, Gs1).

follows_kind_(module, leaf, _, _, Gs, Gs).
follows_kind_(operational, leaf, _, _, Gs, Gs).
follows_kind_(all, all, _, _, Gs, Gs).
follows_kind_(param(Name), param(Name), _, _, Gs, Gs).
follows_kind_(rule, step(Id), T, G, Gs, Gs1) :-
    T:rule(Id, H, B), \+ H \= G, !,
    G = H,
    append(B, Gs, Gs1).

%!  gplan_apply(+Theory, +Goal, -Outcome) is semidet.
%
%   Call the compiled plans of Goal (its parameter rules refreshed first).
%   Outcome is `plan(PlanId, View, Proof)` (the view of gplan_compile/5
%   and the specific proof of the plan that applies), `uncovered(RuleId)` (a rule no
%   plan covers may lead to a proof: explain Goal in full) or `none` (Goal
%   has no compiled plans).  Fails if Goal has no proof.

gplan_apply(T, Goal, Outcome) :-
    functor(Goal, N, A),
    (   trie_plans_(T, N/A, _)
    ->  refresh_params_(T),
        once(trie_(T, Goal, Outcome))
    ;   Outcome = none
    ).

%!  gplan_clause(+Theory, +Goal, -Clause) is semidet.
%
%   Clause is the compiled clause of Goal's plans, `Head :- Body` with
%   Head `trie_(Theory, Goal, Result)`, for people (and tests).  Fails if
%   Goal has no compiled plans.

gplan_clause(T, Goal, (trie_(T, Goal, R) :- Body)) :-
    clause(trie_(T, Goal, R), Body).

%!  gplan_reset(+Theory) is det.
%
%   Forget every compiled plan, parameter rule and theory goal of Theory.

gplan_reset(T) :-
    retractall(trie_(T, _, _)),
    retractall(trie_plans_(T, _, _)),
    retractall(param_code_(T, _, _, _)),
    retractall(param_version_(T, _, _)),
    forall(retract(compiled_(T, N, A)),
           ( compiled_name_(T, N, CN), A1 is A + 1, functor(H, CN, A1),
             retractall(H) )).

% gen_(+T, +View, +Mode, +Items, +Paths, +Conds0, +Top, -Result, -Code):
% the code that runs the resolvent Items (g(Goal, ProofVar) pairs,
% leftmost first) along the plans' Paths (Id-Events, the events still to
% come), collecting the conditions in reverse in Conds0; Top is the root
% proof.  Mode is `free` until the first rule step with alternatives
% (unifications are then made while compiling, where that cannot change
% what an earlier condition sees, see unify_code_/5) and `branch` below it
% (every unification at run time: the branches share the goals).
gen_(_, View, _, [], Paths, Acc, Top, R, R = plan(Id, V, Top)) :- !,
    Paths = [Id-_|_],
    reverse(Acc, Conds),
    call(View, Conds, V).
gen_(T, View, Mode, [g(G, P)|Items], Paths, Acc, Top, R, Code) :-
    goal_kind_(T, G, Kind),
    gen_goal_(Kind, T, View, Mode, G, P, Items, Paths, Acc, Top, R, Code).

gen_goal_(module, T, View, Mode, G, P, Items, Paths, Acc, Top, R, Code) :-
    next_events_(Paths, leaf, Paths1),
    meta_goal_(T, G, G1),
    proof_code_(Mode, P, leaf(G), PC),
    gen_(T, View, Mode, Items, Paths1, [G|Acc], Top, R, Code0),
    conj_([G1, PC, Code0], Code).
gen_goal_(all, T, View, Mode, G, P, Items, Paths, Acc, Top, R, Code) :-
    next_events_(Paths, all, Paths1),
    all_code_(T, G, P, [], AllCode, PC0),
    proof_code_(Mode, P, PC0, PC),
    gen_(T, View, Mode, Items, Paths1, [G|Acc], Top, R, Code0),
    conj_([AllCode, PC, Code0], Code).
gen_goal_(operational, T, View, Mode, G, P, Items, Paths, Acc, Top, R, Code) :-
    next_events_(Paths, leaf, Paths1),
    guard_vars_(Acc, Guard),
    leaf_code_(T, Mode, Guard, G, Call),
    proof_code_(Mode, P, leaf(G), PC),
    gen_(T, View, Mode, Items, Paths1, [G|Acc], Top, R, Code0),
    conj_([Call, PC, Code0], Code).
gen_goal_(param(Name), T, View, Mode, G, P, Items, Paths, Acc, Top, R,
          (grasper_gplan:param_code_(T, Name, G, P), Code)) :-
    next_events_(Paths, param(Name), Paths1),
    gen_(T, View, Mode, Items, Paths1, [param(Name, G)|Acc], Top, R, Code).
gen_goal_(rule, T, View, Mode, G, P, Items, Paths, Acc, Top, R, Code) :-
    findall(Id-(H:-B), ( T:rule(Id, H, B), \+ H \= G ), Alts),
    (   Alts = [_], Mode == free -> Mode1 = free ; Mode1 = branch ),
    maplist(alt_code_(T, View, Mode1, G, P, Items, Paths, Acc, Top, R), Alts, Codes),
    disjunction_(Codes, Code).

alt_code_(T, View, Mode, G, P, Items, Paths, Acc, Top, R, Id-(H:-B), Code) :-
    include(next_is_(step(Id)), Paths, Mine),
    (   Mine == []
    ->  maplist(item_goal_, Items, Rest),
        Code = grasper_gplan:hole_(T, Id, G, Rest, R)
    ;   next_events_(Mine, step(Id), Mine1),
        guard_vars_(Acc, Guard),
        unify_code_(Mode, Guard, G, H, UC),
        maplist(body_item_, B, BItems, Ps),
        proof_code_(Mode, P, node(Id, G, Ps), PC),
        append(BItems, Items, Items1),
        gen_(T, View, Mode, Items1, Mine1, Acc, Top, R, Code0),
        conj_([UC, PC, Code0], Code)
    ).

% The variables of the earlier conditions that are not plain operational
% leaves (all/2, parameter goals, Module:Goal): binding them while
% compiling could change what those conditions do.
guard_vars_(Acc, Vars) :-
    include(guarded_condition_, Acc, Gs),
    term_variables(Gs, Vars).

guarded_condition_(all(_, _)).
guarded_condition_(param(_, _)).
guarded_condition_(_:_).

% unify_code_(+Mode, +Guard, ?X, ?Y, -Code): X = Y now if Mode is free and
% it leaves the Guard variables distinct and unbound (Code `true`), else
% at run time.
unify_code_(free, Guard, X, Y, true) :-
    \+ \+ ( X = Y, distinct_vars_(Guard) ), !,
    X = Y.
unify_code_(_, _, X, Y, (X = Y)).

distinct_vars_(Vs) :-
    maplist(var, Vs),
    sort(Vs, Set), length(Vs, N), length(Set, N).

% A proof variable is bound while compiling, except below a rule step with
% alternatives (where the branches share it).
proof_code_(free, P, T, true) :- !, P = T.
proof_code_(branch, P, T, (P = T)).

conj_(Codes, Code) :-
    exclude(==(true), Codes, Cs),
    conjunction_(Cs, Code).


body_item_(G, g(G, P), P).

item_goal_(g(G, _), G).

next_is_(E, _-[E|_]).

next_events_(Paths, E, Paths1) :-
    maplist(next_event_(E), Paths, Paths1).

next_event_(E, Id-Events, Id-Rest) :-
    (   Events = [E|Rest] -> true ; domain_error(compilable_plan, Id) ).

disjunction_([C], C) :- !.
disjunction_([C|Cs], (C ; D)) :- disjunction_(Cs, D).

% The kinds of goal, in the order the meta-interpreter tells them apart.
goal_kind_(_, G, module) :- G = _:_, !.
goal_kind_(_, G, all) :- G = all(_, _), !.
goal_kind_(T, G, operational) :- T:operational(G), !.
goal_kind_(T, G, param(Name)) :- T:parameter(Name, _, G, _), !.
goal_kind_(_, _, rule).

% hole_(+T, +RuleId, +Goal, +Rest, -Result): a rule no plan covers; if it
% may lead to a proof, stop with uncovered(RuleId), else fail (the search
% goes on as the full one would).
hole_(T, Id, G, Rest, uncovered(Id)) :-
    \+ \+ ( T:rule(Id, H, B), G = H,
            append(B, Rest, Goals),
            prove_all_(Goals, T) ).

prove_all_([], _).
prove_all_([G|Gs], T) :- prove(T, G, _), prove_all_(Gs, T).

                 /*******************************
                 *      PARAMETER RULES         *
                 *******************************/

% The compiled parameter rules are remade when the rule set changed (a
% preference was posted, the state was reset or restored); parameter_rule/6
% generates the initial rules on first use.
refresh_params_(T) :-
    forall(T:parameter(P, _, _, _), refresh_param_(T, P)).

refresh_param_(T, P) :-
    grasper_params:rules_stamp(T, P, Stamp),
    (   param_version_(T, P, Stamp)
    ->  true
    ;   retractall(param_code_(T, P, _, _)),
        retractall(param_version_(T, P, _)),
        forall(grasper_params:parameter_rule(T, P, Id, H, B, V),
               ( body_code_(T, free, B, Ps, [], [], _, Code),
                 assert_code_((param_code_(T, P, H, pnode(P, Id, V, H, Ps)) :- Code)) )),
        assertz(param_version_(T, P, Stamp))
    ).

                 /*******************************
                 *     COMPILED THEORY GOALS    *
                 *******************************/

%!  compiled_goal(+Theory, +Goal, -Call, -Proof) is det.
%
%   Call proves the theory goal Goal as the meta-interpreter's prove/3
%   does, compiled (every rule of the theory, in order), and binds Proof to
%   the same specific proof.

compiled_goal(T, G, Call, P) :-
    goal_code_(T, free, G, P, [], [], _, Call).

% goal_code_(+T, +Mode, +G, ?P, +Unfolding, +Guard0, -Guard, -Code):
% Unfolding lists the predicates whose one rule is being unfolded (so
% recursion is called); Guard0/Guard the variables of the earlier goals
% that are not plain operational leaves (see unify_code_/5).  Proof terms
% are bound while compiling: they are local to the clause.
goal_code_(T, Mode, G, P, U, Gd0, Gd, Code) :-
    goal_kind_(T, G, Kind),
    kind_code_(Kind, T, Mode, G, P, U, Gd0, Gd, Code).

kind_code_(module, T, _, G, leaf(G), _, Gd0, Gd, G1) :-
    meta_goal_(T, G, G1),
    guarded_(G, Gd0, Gd).
kind_code_(all, T, _, G, P, U, Gd0, Gd, Code) :-
    all_code_(T, G, P, U, Code, P),
    guarded_(G, Gd0, Gd).
kind_code_(operational, T, Mode, G, leaf(G), _, Gd, Gd, Code) :-
    leaf_code_(T, Mode, Gd, G, Code).
kind_code_(param(Name), T, _, G, P, _, Gd0, Gd,
           grasper_params:distinct_values(T, Name, G,
                                          grasper_gplan:param_code_(T, Name, G, P))) :-
    guarded_(G, Gd0, Gd).
kind_code_(rule, T, Mode, G, P, U, Gd0, Gd, Code) :-
    functor(G, N, A),
    (   \+ memberchk(N/A, U),
        findall(Id-(H:-B), ( T:rule(Id, H, B), \+ H \= G ), [Id-(H:-B)])
    ->  unify_code_(Mode, Gd0, G, H, UC),           % one rule: unfolded
        P = node(Id, G, Ps),
        body_code_(T, Mode, B, Ps, [N/A|U], Gd0, Gd, BodyCode),
        conj_([UC, BodyCode], Code)
    ;   rule_call_(T, G, P, Code),
        Gd = Gd0
    ).

guarded_(G, Gd0, Gd) :-
    term_variables(G, Vs),
    append(Gd0, Vs, Gd).

% The call of the compiled predicate of a rule-defined goal.
rule_call_(T, G, P, grasper_gplan:Call) :-
    functor(G, N, A),
    ensure_compiled_(T, N, A),
    compiled_name_(T, N, CN),
    G =.. [_|Args], append(Args, [P], Args1),
    Call =.. [CN|Args1].

body_code_(T, Mode, B, Ps, U, Gd0, Gd, Code) :-
    foldl(body_goal_code_(T, Mode, U), B, Ps, Codes, Gd0, Gd),
    conj_(Codes, Code).

body_goal_code_(T, Mode, U, G, P, Code, Gd0, Gd) :-
    goal_code_(T, Mode, G, P, U, Gd0, Gd, Code).

conjunction_([], true).
conjunction_([C], C) :- !.
conjunction_([C|Cs], (C, D)) :- conjunction_(Cs, D).

% all(Gen, G): G for every solution of Gen, each proved once; the proof is
% prove/3's all(all(Gen, G), Instances).  Inside, unifications are made at
% run time (the instances share the goal's other variables).  The first
% instance that fails ends the enumeration (the cut is local to findall/3's
% goal), so a failing all/2 costs only the instances up to it.
all_code_(T, all(Gen, G), _, U,
          ( findall(I, ( T:Gen,
                         (   Call -> I = node(instance, Gen, [leaf(Gen), GP])
                         ;   !, I = failed
                         ) ), Is),
            \+ memberchk(failed, Is) ),
          all(all(Gen, G), Is)) :-
    goal_code_(T, branch, G, GP, U, [], _, Call).

% A Module:Goal leaf whose argument is a theory goal the meta-interpreter
% proves (a discrete parameter's candidates) gets that goal compiled.
% A best_of/6's room goals (theory goals too) are compiled the same way.
meta_goal_(T, grasper_params:best_of(T0, P, Q, Cand, Pieces),
           grasper_params:best_of(T0, P, Q, Call, Pieces)) :- !,
    candidate_call_(T, Cand, Call).
meta_goal_(T, grasper_params:best_of(T0, P, Q, Cand, Pieces, room(Of, Thr, Goals, R)),
           grasper_params:best_of(T0, P, Q, Call, Pieces, room(Of, Thr, Calls, R))) :- !,
    candidate_call_(T, Cand, Call),
    maplist(room_goal_call_(T), Goals, Calls).
meta_goal_(_, G, G).

candidate_call_(T, Cand, Call) :-
    (   goal_kind_(T, Cand, rule)
    ->  rule_call_(T, Cand, _, Call)
    ;   compiled_goal(T, Cand, Call0, _),
        Call = grasper_gplan:call_compiled_(Call0)
    ).

% A room goal runs after its candidate is chosen, so its unifications are
% made at run time (branch mode), like an all/2 body's.
room_goal_call_(T, G, grasper_gplan:call_compiled_(Code)) :-
    goal_code_(T, branch, G, _, [], [], _, Code).

call_compiled_(Call) :- call(Call).

% An operational leaf defined by one static clause of arithmetic (a
% calculation, a test, a threshold fact, axis_direction/3) is unfolded
% into that clause's unification and arithmetic; any other is called as
% the meta-interpreter calls it, Theory:Goal.
leaf_code_(T, Mode, Guard, G, Code) :-
    functor(G, N, A), functor(G0, N, A),
    (   predicate_property(T:G0, number_of_clauses(1)),
        \+ predicate_property(T:G0, dynamic),
        \+ predicate_property(T:G0, multifile),
        clause(T:G0, Body, _),
        arithmetic_body_(Body)
    ->  unify_code_(Mode, Guard, G, G0, UC),
        conj_([UC, Body], Code)
    ;   Code = T:G
    ).

arithmetic_body_(true).
arithmetic_body_((A, B)) :- arithmetic_body_(A), arithmetic_body_(B).
arithmetic_body_(G) :-
    compound(G), functor(G, N, 2),
    memberchk(N, [is, <, >, =<, >=, =:=, =\=, =]).

% Compiled clauses are asserted with arithmetic compiled inline.
assert_code_(Clause) :-
    current_prolog_flag(optimise, Opt),
    setup_call_cleanup(set_prolog_flag(optimise, true),
                       assertz(Clause),
                       set_prolog_flag(optimise, Opt)).

compiled_name_(T, N, CN) :- format(atom(CN), '~w:~w', [T, N]).

ensure_compiled_(T, N, A) :-
    (   compiled_(T, N, A)
    ->  true
    ;   assertz(compiled_(T, N, A)),
        compiled_name_(T, N, CN),
        A1 is A + 1,
        dynamic(grasper_gplan:CN/A1),
        functor(G, N, A),
        forall(T:rule(Id, G, B),
               ( G =.. [_|Args], append(Args, [node(Id, G, Ps)], Args1),
                 Head =.. [CN|Args1],
                 body_code_(T, free, B, Ps, [N/A], [], _, Code),
                 assert_code_((Head :- Code)) ))
    ).
