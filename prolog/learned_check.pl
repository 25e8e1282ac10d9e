:- module(grasper_learned_check,
          [ % One clause of a learned file
            learned_clause_check/2,     % +Theory, +Clause
            learned_goal_check/3,       % +Theory, +Where, +Goal
            % The clauses together
            learned_set_problem/4       % +Theory, +LinedClauses, -Line, -Message
          ]).
:- use_module(library(error), [must_be/2]).
:- use_module(library(apply), [maplist/2, foldl/4]).
:- use_module(library(lists), [member/2, append/3]).
:- use_module(library(ordsets), [ord_memberchk/2]).
:- use_module(library(pairs), [pairs_keys/2]).

/** <module> A learned file is data: what it may call, and what it may say

A learned file (grasper_store) is read back into the theory; its parameter
rules and generalized plans are then *proved*, goal by goal.  So every goal
it holds is checked before it is used: learned_goal_check/3 accepts only

  - a goal the theory defines: the head of one of its rules, a parameter
    goal (its parameter/4 declarations), or an operational leaf
    (`Theory:operational/1`: scene facts, thresholds, the foreign geometry
    predicates, operators, and the calculation and test predicates of
    grasper_qcalc);
  - `all(Generator, Goal)` with an operational Generator and a Goal as here;
  - in a plan's conditions, `param(Name, Goal)` for a declared parameter;
  - the one mechanism goal regenerated rules use,
    `grasper_params:best_of(Theory, Param, Q, Candidate, Pieces)`, for a
    discrete parameter of the same theory, its candidate goal and a list of
    numeric `X-Quality` pieces; or best_of/6 with a room preference
    `room(Of, Threshold, Goals, Room)`: Of a continuous parameter, a number
    Threshold, Goals goals as here and Room a variable;
  - in a parameter rule, `grasper_params:fallback` (the test that starts a
    continuous parameter's fallback rules).

A room preference (`learned_preference(P, Id, increasing, room(Of, R), O)`)
is accepted for a discrete P and a continuous Of, R a number.

Any other module-qualified goal, a variable goal or an unknown predicate is
refused.  Arguments are data: variables, atoms, finite numbers of at most
1e12 in magnitude (no arithmetic expressions, no big integers), or lists of
those; an operator leaf must be an instance of an operator goal of the
theory's rules whose variables stand for such data.

learned_clause_check/2 checks one clause of each kind grasper_store writes
(`learned_preference/5`, `learned_context/3`, `learned_order/2`,
`learned_generation/2`, `learned_rule/5`, `learned_plan/4`,
`learned_tuning/3`) and refuses any other.  learned_set_problem/4 checks the clauses together (the consistency
of what was learned): no id twice, every `learned_order` names exactly the
preferences of its parameter, every preference names a tuning the file
holds, every context names a preference of its parameter (once),
regenerated rules only for parameters with preferences, no
preference twice (the same relation, failure point and context), no preference whose interval is empty by construction
(increasing at `l_high`, decreasing at `l_low`), and, where failure points
and bounds are numbers (discrete parameters), the order of grasper_params
(by value, increasing before decreasing) and every failure point within the
bounds.  These hold for every file grasper_store writes: post_preference/7
refuses a preference that would break them.  Expression
failure points depend on the context of their posting, which the file does
not hold; they are checked only as expressions (grasper_params syntax, the
parameter's own context quantities).
*/

% The largest magnitude of a number in a learned clause (mm, deg, s, counts).
max_learned_number(1.0e12).
% The operators of parameter expressions (grasper_params:compile_expr/6).
expression_operator_(+).
expression_operator_(-).
expression_operator_(*).
expression_operator_(min).
expression_operator_(max).
expression_operator_(mid).

                 /*******************************
                 *          ONE CLAUSE          *
                 *******************************/

%!  learned_clause_check(+Theory, +Clause) is det.
%
%   Clause is one a learned file of Theory may hold (see the module doc).
%
%   @error domain_error(Kind, Culprit) with context
%          `context(grasper_learned_check:learned_clause_check/2, Why)` (Why a
%          string saying what is wrong) otherwise; Kind names what Culprit
%          should have been (learned_clause, learned_goal, parameter, ...).

learned_clause_check(T, Clause) :-
    must_be(atom, T),
    (   var(Clause)
    ->  reject_(learned_clause, Clause, "a variable is not a clause")
    ;   clause_check_(Clause, T)
    ).

clause_check_(learned_preference(P, Id, R, F, O), T) :- !,
    parameter_(T, P), id_(Id),
    (   memberchk(R, [increasing, decreasing]) -> true
    ;   reject_(relation, R, "a preference is increasing or decreasing")
    ),
    (   nonvar(F), F = room(Of, Room)
    ->  (   R == increasing, T:parameter(P, discrete, _, _), atom(Of),
            T:parameter(Of, continuous, _, _), learned_number_(Room)
        ->  true
        ;   reject_(room_preference, F,
                    "a room preference is increasing, of a discrete parameter, at room(Param, Number) of a continuous one")
        )
    ;   expression_(T, P, F)
    ),
    origin_(O).
clause_check_(learned_context(P, Id, W), T) :- !,
    parameter_(T, P), id_(Id),
    (   nonvar(W), W = where(room, Rel, B), memberchk(Rel, [=<, >]),
        number(B), B >= 0, B =< 1.0e12
    ->  true
    ;   reject_(preference_context, W,
                "a context is where(room, =< or >, Bound) with a number Bound >= 0")
    ).
clause_check_(learned_order(P, Ids), T) :- !,
    parameter_(T, P),
    (   is_list(Ids) -> maplist(id_, Ids)
    ;   reject_(list, Ids, "an order is a list of preference ids")
    ).
clause_check_(learned_generation(P, N), T) :- !,
    parameter_(T, P),
    (   integer(N), between(0, 1000000000, N) -> true
    ;   reject_(generation, N, "a rule generation is an integer in 0..10^9")
    ).
clause_check_(learned_rule(P, Id, H, B, V), T) :- !,
    parameter_(T, P), id_(Id),
    T:parameter(P, _, H0, _),
    (   H =@= H0 -> true
    ;   reject_(parameter_rule_head, H,
                "a rule's head is its parameter's goal with fresh variables")
    ),
    goal_list_(T, rule, B),
    (   V == quantity -> true ; expression_(T, P, V) ).
clause_check_(learned_plan(Id, G, Conds, GP), T) :- !,
    id_(Id),
    (   callable(G), rule_head_(T, G), plain_args_(G) -> true
    ;   reject_(learned_plan_goal, G, "a plan's goal is a head of the theory's rules")
    ),
    goal_list_(T, plan, Conds),
    general_proof_(T, GP, Root, Leaves),
    (   Root == G, Leaves == Conds -> true
    ;   reject_(learned_plan, Id,
                "its general proof does not prove its goal from its conditions")
    ).
clause_check_(learned_tuning(Id, Trial, Tuning), _) :- !,
    id_(Id),
    (   atomic(Trial) -> true
    ;   reject_(trial, Trial, "a trial id is atomic")
    ),
    (   nonvar(Tuning), Tuning = tuning(_, _, Tuned, _), is_list(Tuned) -> true
    ;   reject_(tuning, Tuning, "a tuning record is tuning(Goal, Proof, Tuned, Notes)")
    ).
clause_check_(Clause, _) :-
    reject_(learned_clause, Clause,
            "not a clause of a learned file (learned_preference/5, learned_context/3, learned_order/2, learned_generation/2, learned_rule/5, learned_plan/4, learned_tuning/3)").

reject_(Kind, Culprit, Why) :-
    throw(error(domain_error(Kind, Culprit),
                context(grasper_learned_check:learned_clause_check/2, Why))).

parameter_(T, P) :-
    (   atom(P), T:parameter(P, _, _, _) -> true
    ;   reject_(parameter, P, "not a parameter the theory declares")
    ).

id_(Id) :-
    (   atom(Id) -> true
    ;   reject_(learned_id, Id, "an id is an atom")
    ).

origin_(O) :-
    (   nonvar(O),
        O = origin(trial(Trial), expectation(Text, Readings), tuning(TId)),
        atomic(Trial), string(Text), atom(TId),
        is_list(Readings), maplist(reading_, Readings)
    ->  true
    ;   reject_(origin, O,
                "an origin is origin(trial(T), expectation(Text, Readings), tuning(Id)), each reading [Name, Value] or Name-Value")
    ).

reading_(R) :-
    nonvar(R),
    (   R = [Name, V] -> true ; R = Name-V ),
    atom(Name), learned_number_(V).

% expression_(+Theory, +Param, +Expr): Expr is a parameter expression.
expression_(T, P, E) :-
    (   expression_ok_(E, T, P) -> true
    ;   reject_(parameter_expression, E,
                "expressions are numbers, l_low, l_high, ctx(Q) of the parameter's context quantities, and +, -, *, min, max, mid of expressions")
    ).

expression_ok_(E, _, _) :- var(E), !, fail.
expression_ok_(E, _, _) :- number(E), !, learned_number_(E).
expression_ok_(l_low, _, _) :- !.
expression_ok_(l_high, _, _) :- !.
expression_ok_(ctx(Q), T, P) :- !,
    atom(Q), once(T:context_quantity(P, _, Q, _, _)).
expression_ok_(E, T, P) :-
    compound(E), compound_name_arguments(E, Op, [A, B]),
    expression_operator_(Op),
    expression_ok_(A, T, P), expression_ok_(B, T, P).

learned_number_(X) :-
    number(X),
    \+ ( float(X), ( float_class(X, nan) ; float_class(X, infinite) ) ),
    max_learned_number(Max),
    abs(X) =< Max.

% The general proof of a plan: its root goal and its leaves in order, as
% conditions (leaf(G) gives G, param(N, G) gives param(N, G)).
general_proof_(T, GP, Root, Leaves) :-
    (   proof_leaves_(GP, T, Root, Leaves, []) -> true
    ;   reject_(general_proof, GP,
                "a general proof is node(RuleId, Goal, Proofs), leaf(Goal) or param(Name, Goal), with the theory's rule ids")
    ).

proof_leaves_(P, _, _, _, _) :- var(P), !, fail.
proof_leaves_(leaf(G), _, G, [G|L], L) :- !.
proof_leaves_(param(N, G), _, G, [param(N, G)|L], L) :- !.
proof_leaves_(node(Id, G, Ps), T, G, L0, L) :-
    atom(Id), callable(G), is_list(Ps),
    once(T:rule(Id, _, _)),
    foldl(child_leaves_(T), Ps, L0, L).

child_leaves_(T, P, L0, L) :- proof_leaves_(P, T, _, L0, L).

                 /*******************************
                 *             GOALS            *
                 *******************************/

%!  learned_goal_check(+Theory, +Where, +Goal) is det.
%
%   Goal may be proved as part of a learned parameter rule (Where `rule`)
%   or as a condition of a learned plan (Where `plan`) of Theory: it names
%   a predicate of the theory, or one of the forms listed in the module doc,
%   and its arguments are data.
%
%   @error domain_error(learned_goal, Goal) with context
%          `context(grasper_learned_check:learned_clause_check/2, Why)`.

learned_goal_check(T, Where, G) :-
    must_be(atom, T),
    must_be(oneof([rule, plan]), Where),
    (   goal_problem_(G, T, Where, Why)
    ->  reject_(learned_goal, G, Why)
    ;   true
    ).

goal_list_(T, Where, Goals) :-
    (   is_list(Goals) -> maplist(learned_goal_check(T, Where), Goals)
    ;   reject_(list, Goals, "a body or a list of conditions is a list of goals")
    ).

% goal_problem_(+Goal, +Theory, +Where, -Why) succeeds if Goal is refused.
goal_problem_(G, _, _, "a variable goal would call whatever it is bound to") :-
    var(G), !.
goal_problem_(G, _, _, "not a goal") :-
    \+ callable(G), !.
goal_problem_(param(P, PG), T, Where, Why) :- !,
    (   Where \== plan
    ->  Why = "param/2 wraps a parameter goal in a plan's conditions only"
    ;   atom(P), T:parameter(P, _, H0, _), callable(PG), same_functor_(PG, H0),
        plain_args_(PG)
    ->  fail
    ;   Why = "param(Name, Goal) needs a declared parameter and its goal"
    ).
goal_problem_(all(Gen, G), T, Where, Why) :- !,
    (   callable(Gen), Gen \= _:_, operational_(T, Gen), plain_args_(Gen)
    ->  (   G = param(_, _)
        ->  Why = "all/2 cannot hold a param/2 goal"
        ;   goal_problem_(G, T, Where, Why)
        )
    ;   Why = "the generator of all/2 is an operational goal of the theory"
    ).
goal_problem_(M:G, _, rule, _) :- M == grasper_params, G == fallback, !,
    fail.
goal_problem_(M:G, T, _, Why) :- !,
    (   best_of_ok_(M:G, T)
    ->  fail
    ;   Why = "a module-qualified goal other than grasper_params:best_of/5 or /6 of a discrete parameter of this theory, or grasper_params:fallback in a rule"
    ).
goal_problem_(G, T, _, Why) :-
    (   functor(G, operator, 3), operational_(T, G)
    ->  \+ operator_ok_(T, G),
        Why = "an operator step that is not an instance of the theory's operator steps with data for its variables"
    ;   theory_goal_(T, G)
    ->  \+ plain_args_(G),
        Why = "arguments of learned goals are variables, atoms, finite numbers or lists of those"
    ;   Why = "not a predicate of the theory (a rule head, a parameter goal or an operational leaf)"
    ).

theory_goal_(T, G) :- rule_head_(T, G), !.
theory_goal_(T, G) :- parameter_goal_(T, G), !.
theory_goal_(T, G) :- operational_(T, G).

same_functor_(G, H) :-
    functor(G, N, A), functor(H, N, A).

rule_head_(T, G) :-
    functor(G, N, A), functor(H, N, A),
    \+ \+ catch(T:rule(_, H, _), _, fail).

parameter_goal_(T, G) :-
    \+ \+ ( T:parameter(_, _, H, _), same_functor_(G, H) ).

operational_(T, G) :-
    \+ \+ catch(T:operational(G), _, fail).

plain_args_(G) :-
    G =.. [_|Args],
    maplist(plain_, Args).

plain_(X) :- var(X), !.
plain_(X) :- atom(X), !.
plain_(X) :- number(X), !, learned_number_(X).
plain_(X) :- is_list(X), maplist(plain_, X).

% An operator leaf is an instance of an operator goal in one of the theory's
% rule bodies, its variables standing for data.
operator_ok_(T, G) :-
    \+ \+ ( catch(T:rule(_, _, Body), _, fail),
            member(O, Body), compound(O), O = operator(_, _, _),
            subsumes_term(O, G),
            term_variables(O, Vs),
            O = G,
            maplist(plain_, Vs) ).

best_of_ok_(grasper_params:best_of(T1, P, Q, Cand, Pieces, Room), T) :- !,
    best_of_ok_(grasper_params:best_of(T1, P, Q, Cand, Pieces), T),
    (   nonvar(Room), Room = room(Of, Thr, Goals, R), var(R),
        atom(Of), T:parameter(Of, continuous, _, _), learned_number_(Thr),
        is_list(Goals), \+ ( member(G, Goals), goal_problem_(G, T, rule, _) )
    ->  true
    ;   fail
    ).
best_of_ok_(grasper_params:best_of(T1, P, _Q, Cand, Pieces), T) :-
    T1 == T,
    atom(P), T:parameter(P, discrete, _, _),
    callable(Cand), Cand \= _:_,
    once(T:parameter_candidates(P, _, C0)),
    same_functor_(Cand, C0),
    plain_args_(Cand),
    is_list(Pieces),
    maplist(piece_, Pieces).

piece_(P) :- nonvar(P), P = X-Q, learned_number_(X), learned_number_(Q).

                 /*******************************
                 *        THE SET OF CLAUSES    *
                 *******************************/

%!  learned_set_problem(+Theory, +LinedClauses:list, -Line:integer,
%!                      -Message:string) is semidet.
%
%   LinedClauses (`Line-Clause`, each clause already accepted by
%   learned_clause_check/2) do not fit together: Message says why and Line
%   is the line of the clause at fault.  Fails if they are consistent (see
%   the module doc for what is checked).  Linear in the number of clauses
%   but for sorting.

learned_set_problem(T, Lined, Line, Message) :-
    must_be(atom, T),
    must_be(list, Lined),
    set_index_(Lined, Index),
    set_problem_(T, Lined, Index, Line, Message),
    !.

% The sorted keys the checks look up.
set_index_(Lined, index(Prefs, Tunings, Ordered, PrefParams)) :-
    findall(P-Id, member(_-learned_preference(P, Id, _, _, _), Lined), Ps0),
    sort(Ps0, Prefs),
    findall(Id, member(_-learned_tuning(Id, _, _), Lined), Ts0),
    sort(Ts0, Tunings),
    findall(P-Id, ( member(_-learned_order(P, Ids), Lined), member(Id, Ids) ),
            Os0),
    sort(Os0, Ordered),
    pairs_keys(Prefs, PPs0), sort(PPs0, PrefParams).

set_problem_(_, Lined, _, Line, Message) :-
    id_kind_(Kind, Pattern, Id),
    findall(Id-L, member(L-Pattern, Lined), Pairs0),
    keysort(Pairs0, Pairs),
    append(_, [Id1-L1, Id2-L2|_], Pairs), Id1 == Id2,
    !,
    Line is max(L1, L2), First is min(L1, L2),
    format(string(Message), "~w id ~q is used twice (lines ~d and ~d)",
           [Kind, Id1, First, Line]).
set_problem_(_, Lined, index(Prefs, _, _, _), Line, Message) :-
    member(Line-learned_context(P, Id, _), Lined),
    \+ ord_memberchk(P-Id, Prefs),
    !,
    format(string(Message),
           "learned_context of ~w names ~q, which is no preference of ~w",
           [P, Id, P]).
set_problem_(_, Lined, index(Prefs, _, _, _), Line, Message) :-
    member(Line-learned_order(P, Ids), Lined),
    member(Id, Ids),
    \+ ord_memberchk(P-Id, Prefs),
    !,
    format(string(Message),
           "learned_order of ~w names ~q, which is no preference of ~w",
           [P, Id, P]).
set_problem_(_, Lined, _, Line, Message) :-
    member(Line-learned_order(P, Ids), Lined),
    msort(Ids, Sorted),
    append(_, [Id, Id2|_], Sorted), Id == Id2,
    !,
    format(string(Message), "learned_order of ~w names ~q twice", [P, Id]).
set_problem_(_, Lined, index(_, _, Ordered, _), Line, Message) :-
    member(Line-learned_preference(P, Id, _, _, _), Lined),
    \+ ord_memberchk(P-Id, Ordered),
    !,
    format(string(Message),
           "preference ~q of ~w is in no learned_order of ~w", [Id, P, P]).
set_problem_(_, Lined, index(_, Tunings, _, _), Line, Message) :-
    member(Line-learned_preference(_, Id, _, _, origin(_, _, tuning(TId))),
           Lined),
    \+ ord_memberchk(TId, Tunings),
    !,
    format(string(Message),
           "preference ~q names tuning ~q, which the file does not hold",
           [Id, TId]).
set_problem_(_, Lined, index(_, _, _, PrefParams), Line, Message) :-
    member(Line-learned_rule(P, Id, _, _, _), Lined),
    \+ ord_memberchk(P, PrefParams),
    !,
    format(string(Message),
           "rule ~q of ~w without any preference of ~w (rules are regenerated from preferences)",
           [Id, P, P]).
set_problem_(_, Lined, _, Line, Message) :-
    member(Line-learned_preference(P, Id, R, F, _), Lined),
    empty_by_construction_(R, F),
    !,
    format(string(Message),
           "preference ~q of ~w is ~w at ~w: its interval is empty",
           [Id, P, R, F]).
set_problem_(_, Lined, _, Line, Message) :-
    findall(k(P, R, F, W)-(L-Id),
            ( member(L-learned_preference(P, Id, R, F, _), Lined),
              (   memberchk(_-learned_context(P, Id, W0), Lined) -> W = W0 ; W = none ) ),
            Keyed0),
    keysort(Keyed0, Keyed),
    append(_, [K1-(L1-Id1), K2-(L2-Id2)|_], Keyed), K1 =@= K2,
    !,
    K1 = k(P, R, F, _),
    Line is max(L1, L2),
    format(string(Message),
           "preferences ~q and ~q are the same ~w preference of ~w at ~q",
           [Id1, Id2, R, P, F]).
set_problem_(T, Lined, _, Line, Message) :-
    member(Line-learned_order(P, Ids), Lined),
    numeric_problem_(T, P, Ids, Lined, Message),
    !.

id_kind_(preference, learned_preference(_, Id, _, _, _), Id).
id_kind_(rule, learned_rule(_, Id, _, _, _), Id).
id_kind_(plan, learned_plan(Id, _, _, _), Id).
id_kind_(tuning, learned_tuning(Id, _, _), Id).
id_kind_('learned_order parameter', learned_order(Id, _), Id).
id_kind_('learned_context preference', learned_context(_, Id, _), Id).
id_kind_('learned_generation parameter', learned_generation(Id, _), Id).

empty_by_construction_(increasing, l_high).
empty_by_construction_(decreasing, l_low).

% Where failure points and bounds are numbers: every failure point within
% the bounds, and the order of grasper_params (by value, increasing before
% decreasing at the same value).
numeric_problem_(T, P, Ids, Lined, Message) :-
    once(T:parameter_bounds(P, _, Lo, Hi)), number(Lo), number(Hi),
    findall(Id-R-F, ( member(Id, Ids),
                      memberchk(_-learned_preference(P, Id, R, F, _), Lined),
                      F \= room(_, _) ),
            Points),
    forall(member(_-_-F, Points), number(F)),
    (   member(Id-_-F, Points), \+ ( F >= Lo, F =< Hi )
    ->  format(string(Message),
               "preference ~q of ~w is at ~w, outside the bounds ~w..~w",
               [Id, P, F, Lo, Hi])
    ;   append(_, [_-R1-F1, Id2-R2-F2|_], Points),
        rank_(R1, K1), rank_(R2, K2),
        (   F1 > F2 -> true ; F1 =:= F2, K1 > K2 )
    ->  format(string(Message),
               "learned_order of ~w puts ~q (~w at ~w) after a preference at ~w",
               [P, Id2, R2, F2, F1])
    ).

rank_(increasing, 0).
rank_(decreasing, 1).
