:- module(grasper_params,
          [ % Parameter rules
            parameter_rule/6,           % +Theory, ?Param, ?Id, ?Head, ?Body, ?Value
            rules_stamp/3,              % +Theory, +Param, -Stamp
            regenerate_rules/2,         % +Theory, +Param
            fallback/0,
            with_fallbacks/1,           % :Goal
            best_first/1,               % :Goal
            distinct_values/4,          % +Theory, +Param, +Goal, :Call
            % Preferences
            post_preference/7,          % +Theory, +Param, +Relation, +FailPoint, +Context, +Origin, -Id
            post_preference/8,          % +Theory, +Param, +Relation, +FailPoint, +Context, +Origin, +Where, -Id
            preference/6,               % ?Theory, ?Param, ?Id, ?Relation, ?FailPoint, ?Origin
            preference_where/4,         % ?Theory, ?Param, ?Id, ?Where
            failure_where/4,            % +Theory, +Param, +Context, -Where
            room_bound/3,               % +Theory, +Param, -Bound
            where_text/2,               % +Where, -Text
            preference_intervals/3,     % +Theory, +Param, -Intervals
            % Quality functions
            quality_breakpoints/3,      % +Theory, +Param, -Breaks
            quality_samples/5,          % +Theory, +Param, +Context, +N, -Samples
            eval_expr/5,                % +Theory, +Param, +Context, +Expr, -Value
            compile_expr/6,             % +Theory, +Param, +Head, +Expr, -Value, -Goals
            best_of/5,                  % +Theory, +Param, ?Quantity, +Candidate, +Pieces
            best_of/6,                  % +Theory, +Param, ?Quantity, +Candidate, +Pieces, +Room
            room_preference/5,          % ?Theory, ?Param, ?Id, ?Of, ?Room
            choice_room/5,              % +Theory, +Discrete, +Context, +Param, -Room
            % State
            params_reset/1,             % +Theory
            params_snapshot/2,          % +Theory, -Clauses
            params_restore/2            % +Theory, +Clauses
          ]).
:- use_module(library(error),
              [must_be/2, domain_error/2, existence_error/2]).
:- use_module(library(apply), [maplist/2, maplist/3, foldl/4, partition/4]).
:- use_module(library(lists),
              [append/3, append/2, nth1/3, last/2, max_list/2, member/2,
               reverse/2, subtract/3]).
:- use_module(library(pairs), [pairs_values/2]).
:- use_module(library(solution_sequences), [distinct/2]).

:- meta_predicate with_fallbacks(0), best_first(0), distinct_values(+, +, +, 0).

:- dynamic
    rule_/6,                % Theory, Param, Id, Head, Body, ValueExpr
    pref_/6,                % Theory, Param, Id, Relation, FailExpr, Origin
    order_/3,               % Theory, Param, Ids (ordered along the dimension)
    where_/4,               % Theory, Param, Id, Where (the context it holds in)
    generation_/3,          % Theory, Param, N (rule generation counter)
    stamp_/3,               % Theory, Param, Stamp (names the current rule set)
    choice_memo_/3.         % Scope, Key, Value (best_first/1's choice memo)

/** <module> Plan parameters: preferences, quality functions, parameter rules

A theory declares each plan parameter (paper section 3):

  - parameter(Name, Kind, Goal, Quantity): Kind is `continuous` or
    `discrete`; Goal is the consequent of its rules (e.g.
    `chosen_opening_width(G, X, Y, A, O, W)`) and Quantity the variable of
    Goal holding the value along the parameter's dimension;
  - parameter_bounds(Name, Goal, Low, High): L_low(C) and L_high(C) as
    expressions (below) over the context, i.e. Goal's inputs;
  - context_quantity(Name, Goal, QName, V, Body): the context quantity
    `ctx(QName)` is V computed by the theory goals Body; `ctx(current)`,
    if declared, is the value the world is in now (the current opening);
  - parameter_candidates(Name, Goal, Candidate) (discrete only): Candidate
    enumerates the legal choices, binding Quantity.

*Expressions* are numbers, `l_low`, `l_high`, `ctx(Q)`, `A+B`, `A-B`, `A*B`,
`min(A,B)`, `max(A,B)` and `mid(A,B)`; compile_expr/6 turns one into calls of
the named calculation predicates, so a generated rule is an ordinary Horn
clause of the theory.

*Preferences* `<V_low(C), V_high(C), increasing|decreasing>` are posted at a
failure point (post_preference/7).  An increasing preference has its failure
point as V_low, a decreasing one as V_high.  **Shared-bound rule** for the
other bound: an increasing preference extends up to the next preference's
failure point if that one is increasing, to L_high(C) if it is the last, and
to the *midpoint of the two failure points* if the next is decreasing; a
decreasing preference mirrors this downwards.  A later failure between two
failure points narrows the shared bound: it becomes the midpoint of the two
nearest failure points on either side.  Preferences keep the order they had
in the context where they were posted (the paper's assumption of a stable
ordering).  A set is consistent when, in the posting context, every bound
lies in [L_low, L_high], the breakpoints are in order and the new interval
is not empty; post_preference/7 refuses anything else.

*Contexts* (the paper's C in L_low(D(q), C) and V(C)).  A preference
holds in the context it was learned in.  The context of a failure is how
much room the parameter had: R = L_high(C) - L_low(C), against the error
bound B of R, the sum of the error bounds of L_high and L_low propagated
from the theory's data_approximation_bound/3 declarations through the
context quantities' goals (room_bound/3).  Where R =< B the theory cannot
tell the two bounds apart (a *tight* context: e.g. the opening beside a
neighbour, whose clearance is within the sensing error of the object's
width); where R > B it can (a *roomy* one: the same piece alone).
failure_where/4 gives `where(room, =<, B)` or `where(room, >, B)` for a
failure context (none if B is 0: an exact room has a single context);
post_preference/8 records it with the preference, and the rules are then
generated per context: each rule's body starts with the test of its
context (`le(R, B)` or `gt(R, B)` on the computed room), followed by the
rules of that context's quality function, made from the preferences that
hold there (those of that context and those posted without one).  So
"open wide" learned on isolated pieces and "open to the midpoint" learned
beside neighbours coexist.  Consistency is checked within the new
preference's context.

*Quality function*: 0 at L_low, rising by 1 across each increasing interval,
falling by 1 across each decreasing one, flat elsewhere (piecewise linear).
Its potential maxima are breakpoints, so the argmax is a breakpoint
expression found without numbers.  *Parameter rules* are regenerated from it:
a single peak E gives one rule computing E and checking L_low =< E =< L_high
(the form of the paper's Figure 11); a flat maximal region [Ea, Eb] gives
three rules choosing the point nearest `ctx(current)` (below, within, above;
the paper's Figure 6 is the "below" rule of the initial flat function).  The
first maximal region is used when several tie.  A discrete parameter gets one
rule calling best_of/5: the legal candidate of highest quality, ties in
enumeration order, the next best on backtracking.

*Fallback rules* (continuous parameters).  After the rules of the maximal
region come one rule for each other breakpoint of the quality function,
best first (ties in order along the dimension), each starting with
fallback/0.  A preference is not a rule: where no plan has every continuous
parameter at its best value (the best shift moves the pads onto a limb the
theory rules out, say), the planner tries again with the fallbacks enabled
(best_first/1, grasper_plan:plan_goal/5) rather than refuse a scene it
could grasp with a value it likes less; only if the first search reached a
fallback rule, since one that never did would only repeat itself.  A value
a fallback gives that an earlier rule of the same goal gave already is
skipped (distinct_values/4).
The first pass never sees a fallback, so wherever it finds a plan, that is
the plan the preferences alone choose.

The failure point of a continuous parameter is the value expression of the
rule that chose the failing value (so it is general: `l_low` for the initial
minimum-opening rule), plus the offset `+ D` only if the chosen value
differs from that expression in the failure context by more than 1e-6 mm.
For a discrete parameter it is the chosen candidate's quantity (a number:
the dimension, e.g. degrees between faces, does not depend on context).

*Room preferences* (discrete parameters only).  Where the theory declares
that choosing a candidate of discrete D sets up continuous P's context
(`choice_setting/5`), a preference `increasing` at `room(P, R)` says:
prefer the candidates at which P has more room than R (L_high - L_low of
P there, the parameters in between at their initial values); a larger R
posted later supersedes it.  Its rule
tries D's candidates best first among those with room above the largest
such R, then the others roomiest first (best_of/6), so a roomier
candidate is preferred but a tight one is still tried when no other
works.  Room preferences are kept in the parameter's order but are not
part of its quality function along the quantity.
*/

                 /*******************************
                 *        PARAMETER RULES       *
                 *******************************/

%!  parameter_rule(+Theory, ?Param, ?Id, ?Head, ?Body, ?Value) is nondet.
%
%   The current rules of Param: `Head :- Body` chooses the parameter value;
%   Value is the expression of the value chosen (the failure point if it
%   fails).  Rules are generated from the preferences on first use.

parameter_rule(T, P, Id, H, B, V) :-
    T:parameter(P, _, _, _),
    (   rule_(T, P, _, _, _, _) -> true ; regenerate_rules(T, P) ),
    rule_(T, P, Id, H, B, V).

%!  rules_stamp(+Theory, +Param, -Stamp:atom) is det.
%
%   Stamp names Param's current rule set (the variant_sha1/2 of its rules,
%   made once after each change): equal stamps, equal rules up to
%   variables.  A caller that compiled the rules can tell in one lookup
%   whether they are still the ones it compiled.

rules_stamp(T, P, S) :-
    (   rule_(T, P, _, _, _, _) -> true ; regenerate_rules(T, P) ),
    (   stamp_(T, P, S0)
    ->  S = S0
    ;   findall(r(Id, H, B, V), rule_(T, P, Id, H, B, V), Rules),
        variant_sha1(Rules, S),
        assertz(stamp_(T, P, S))
    ).

%!  fallback is semidet.
%
%   True only inside with_fallbacks/1.  The fallback rules of a continuous
%   parameter (the breakpoints of its quality function outside the maximal
%   region, see the module doc) start with it, so a planner tries them
%   only after no plan has every continuous parameter at its best value.
%   Outside with_fallbacks/1 it fails, noting that a fallback was asked
%   for (best_first/1).

fallback :-
    (   fallback_pass_
    ->  true
    ;   nb_setval(grasper_fallback_asked, true),
        fail
    ).

fallback_pass_ :- nb_current(grasper_fallback_pass, true).

%!  with_fallbacks(:Goal) is semidet.
%
%   Call Goal once with the fallback rules enabled.

with_fallbacks(G) :-
    setup_call_cleanup(nb_setval(grasper_fallback_pass, true),
                       once(G),
                       nb_setval(grasper_fallback_pass, false)).

%!  best_first(:Goal) is semidet.
%
%   Call Goal once with the continuous parameters at their best values;
%   if that fails and the search asked for a fallback rule on the way
%   (fallback/0 failed), call Goal once more with_fallbacks/1.  A search
%   that never reached a parameter with fallbacks would only repeat
%   itself, so a scene refused before any is refused after one pass.
%
%   Both passes share one *choice memo*: a discrete parameter's ranked
%   candidates and their rooms (best_of/5, best_of/6) are computed once per
%   call, for the scene does not change within it.

best_first(G) :-
    flag(grasper_choice_scope, S, S + 1),
    (   nb_current(grasper_choice_scope, S0) -> true ; S0 = none ),
    setup_call_cleanup(nb_setval(grasper_choice_scope, S),
                       best_first_(G),
                       ( nb_setval(grasper_choice_scope, S0),
                         retractall(choice_memo_(S, _, _)) )).

best_first_(G) :-
    nb_setval(grasper_fallback_asked, false),
    (   once(G)
    ->  true
    ;   nb_current(grasper_fallback_asked, true),
        with_fallbacks(G)
    ).

% memo_scope_(-S): the choice memo of the best_first/1 call running now.
memo_scope_(S) :- nb_current(grasper_choice_scope, S), S \== none.

%!  distinct_values(+Theory, +Param, +Goal, :Call) is nondet.
%
%   Call (which proves Param's goal Goal by its rules), skipping a value of
%   a continuous parameter it gave before (to 1e-6) when fallbacks are
%   enabled: a fallback rule whose value equals the best one in this
%   context would only repeat the search below it.

distinct_values(T, P, G, Call) :-
    (   fallback_pass_,
        T:parameter(P, continuous, G0, Q),
        G0 = G
    ->  distinct(K, ( call(Call), K is round(Q * 1.0e6) ))
    ;   call(Call)
    ).

%!  regenerate_rules(+Theory, +Param) is det.
%
%   Replace the rules of Param by rules choosing a potential maximum of its
%   current quality function (see the module doc).
%
%   @error existence_error(parameter, Param) if Theory declares no Param.

regenerate_rules(T, P) :-
    declared_(T, P, Kind, Head, Q),
    retractall(rule_(T, P, _, _, _, _)),
    retractall(stamp_(T, P, _)),
    next_generation_(T, P, Gen),
    (   where_(T, P, _, _), room_bound(T, P, RB)
    ->  findall(R, ( member(Rel, [=<, >]),
                     rule_copy_(Head, Q, H1, Q1),
                     rules_for_(Kind, T, P, where(room, Rel, RB), H1, Q1, Rs0),
                     member(R0, Rs0), guarded_(T, P, Rel, RB, R0, R) ), Rules)
    ;   rules_for_(Kind, T, P, none, Head, Q, Rules)
    ),
    forall(nth1(K, Rules, rule(H, B, V)),
           ( format(atom(Id), 'r_~w_~w_~w', [P, Gen, K]),
             assertz(rule_(T, P, Id, H, B, V)) )).

declared_(T, P, Kind, Head, Q) :-
    must_be(atom, P),
    (   T:parameter(P, Kind, Head, Q) -> true
    ;   existence_error(parameter, P)
    ).

next_generation_(T, P, G) :-
    (   retract(generation_(T, P, G0)) -> G is G0 + 1 ; G = 0 ),
    assertz(generation_(T, P, G)).

% guarded_(T, P, Rel, B, Rule0, Rule): Rule0 with the test of its context
% (the room L_high - L_low compared with its bound B) first.
guarded_(T, P, Rel, B, rule(H, Body0, V), rule(H, Body, V)) :-
    compile_expr(T, P, H, l_high - l_low, Room, Goals),
    (   Rel == (=<) -> Test = le(Room, B) ; Test = gt(Room, B) ),
    (   Body0 = [M|Body1], M == grasper_params:fallback   % first: cheap to fail
    ->  append([[M], Goals, [Test|Body1]], Body)
    ;   append(Goals, [Test|Body0], Body)
    ).

rules_for_(discrete, T, P, Where, Head, Q, [rule(Head, [Best], quantity)]) :-
    T:parameter_candidates(P, Head, Cand),
    where_breakpoints_(T, P, Where, Breaks),
    eval_breaks_(T, P, Head, Breaks, Pieces),
    (   aggregate_all(max(R), room_preference(T, P, _, _, R), Thr),
        room_preference(T, P, _, Of, Thr)
    ->  room_goals_(T, P, Head, Of, Room, Goals),
        Best = grasper_params:best_of(T, P, Q, Cand, Pieces,
                                      room(Of, Thr, Goals, Room))
    ;   Best = grasper_params:best_of(T, P, Q, Cand, Pieces)
    ).

rules_for_(continuous, T, P, Where, Head, Q, Rules) :-
    where_breakpoints_(T, P, Where, Breaks),
    max_region_(Breaks, Ea, Eb),
    (   Ea == Eb
    ->  Best = [Rule], peak_rule_(T, P, Head, Q, Ea, Rule)
    ;   plateau_rules_(T, P, Head, Q, Ea, Eb, Best)
    ),
    fallback_rules_(T, P, Head, Q, Breaks, Fallbacks),
    append(Best, Fallbacks, Rules).

% fallback_rules_(T, P, Head, W, Breaks, Rules): a rule for each breakpoint
% outside the maximal region, best first (ties in order along the
% dimension), each starting with fallback/0: tried only in the second
% planning pass.
fallback_rules_(T, P, Head, W, Breaks, Rules) :-
    pairs_values(Breaks, Fs),
    max_list(Fs, Max),
    append(Before, [E0-Max|Rest], Breaks), !,
    region_(Rest, Max, Region, After),
    append(Before, After, Out),
    findall(NF-E, ( nth1(I, Out, E-F), NF is -F,
                    \+ ( member(E1, [E0|Region]), E1 == E ),
                    \+ ( nth1(J, Out, E2-_), J < I, E2 == E ) ), Keyed),
    keysort(Keyed, Sorted),
    findall(rule(H, [grasper_params:fallback|B], E),
            ( member(_-E, Sorted),
              rule_copy_(Head, W, H, W1),
              peak_rule_(T, P, H, W1, E, rule(H, B, E)) ), Rules).

% region_(Breaks, Max, Region, After): the breakpoints at Max that follow
% the first one, and what comes after them.
region_([E-F|Rest], Max, [E|Region], After) :- F =:= Max, !,
    region_(Rest, Max, Region, After).
region_(After, _, [], After).

% room_goals_(T, D, Head, P, Room, Goals): Goals compute P's room at the
% candidate of D in Head (choice_setting/5 and P's bounds).
room_goals_(T, D, Head, P, Room, Goals) :-
    T:choice_setting(D, Head, P, Ctx, Setting), !,
    compile_expr(T, P, Ctx, l_high - l_low, Room, RoomGoals),
    append(Setting, RoomGoals, Goals).

peak_rule_(T, P, Head, W, E, rule(Head, Body, E)) :-
    compile_value_(T, P, Head, E, W, G1),
    (   E == l_low -> G2 = []
    ;   compile_expr(T, P, Head, l_low, Lo, GL), append(GL, [le(Lo, W)], G2)
    ),
    (   E == l_high -> G3 = []
    ;   compile_expr(T, P, Head, l_high, Hi, GH), append(GH, [le(W, Hi)], G3)
    ),
    append([G1, G2, G3], Body).

plateau_rules_(T, P, Head, W, Ea, Eb, Rules) :-
    (   copy_term(Head, H0), T:context_quantity(P, H0, current, _, _)
    ->  Rules = [Below, Within, Above],
        rule_copy_(Head, W, Hb, Wb),
        compile_expr(T, P, Hb, ctx(current), Cb, GCb),
        compile_value_(T, P, Hb, Ea, Wb, GWb),
        compile_expr(T, P, Hb, Eb, Hib, GHb),
        append([GCb, GWb, GHb, [le(Wb, Hib), lt(Cb, Wb)]], BB),
        Below = rule(Hb, BB, Ea),
        rule_copy_(Head, W, Hw, Ww),
        compile_expr(T, P, Hw, ctx(current), Cw, GCw),
        compile_expr(T, P, Hw, Ea, Low, GLw),
        compile_expr(T, P, Hw, Eb, High, GHw),
        append([GCw, GLw, GHw, [le(Low, Cw), le(Cw, High), same(Cw, Ww)]], BW),
        Within = rule(Hw, BW, ctx(current)),
        rule_copy_(Head, W, Ha, Wa),
        compile_expr(T, P, Ha, ctx(current), Ca, GCa),
        compile_value_(T, P, Ha, Eb, Wa, GWa),
        compile_expr(T, P, Ha, Ea, Loa, GLa),
        append([GCa, GWa, GLa, [le(Loa, Wa), lt(Wa, Ca)]], BA),
        Above = rule(Ha, BA, Eb)
    ;   Rules = [Rule], peak_rule_(T, P, Head, W, Ea, Rule)
    ).

rule_copy_(Head, W, H, W1) :- copy_term(Head-W, H-W1).

% compile_value_(T, P, Head, E, W, Goals): Goals compute the rule's value W
% (a variable of Head) as E through a calculation, so a head keeps fresh
% variables even when E is a number (a bound such as 0).
compile_value_(T, P, Head, E, W, Goals) :-
    compile_expr(T, P, Head, E, V, G0),
    append(G0, [same(V, W)], Goals).

                 /*******************************
                 *          EXPRESSIONS         *
                 *******************************/

%!  compile_expr(+Theory, +Param, +Head, +Expr, -Value, -Goals:list) is det.
%
%   Goals (theory goals and calculation predicates) compute Value = Expr in
%   the context given by Head, Param's rule consequent.
%
%   @error domain_error(parameter_expression, Expr) for anything else.

compile_expr(T, P, Head, E, V, Goals) :-
    compile_(E, T, P, Head, V, Goals, []).

compile_(E, _, _, _, V, G, G) :- number(E), !, V = E.
compile_(l_low, T, P, H, V, G0, G) :- !,
    bounds_(T, P, H, Lo, _), compile_(Lo, T, P, H, V, G0, G).
compile_(l_high, T, P, H, V, G0, G) :- !,
    bounds_(T, P, H, _, Hi), compile_(Hi, T, P, H, V, G0, G).
compile_(ctx(Q), T, P, H, V, G0, G) :- !,
    (   T:context_quantity(P, H, Q, V, Body) -> append(Body, G, G0)
    ;   existence_error(context_quantity, P-Q)
    ).
compile_(E, T, P, H, V, G0, G) :-
    op_(E, A, B, Calc, V, VA, VB), !,
    compile_(A, T, P, H, VA, G0, G1),
    compile_(B, T, P, H, VB, G1, [Calc|G]).
compile_(E, _, _, _, _, _, _) :-
    domain_error(parameter_expression, E).

op_(A+B, A, B, sum(VA, VB, V), V, VA, VB).
op_(A-B, A, B, dif(VA, VB, V), V, VA, VB).
op_(A*B, A, B, times(VA, VB, V), V, VA, VB).
op_(min(A, B), A, B, min(VA, VB, V), V, VA, VB).
op_(max(A, B), A, B, max(VA, VB, V), V, VA, VB).
op_(mid(A, B), A, B, mid(VA, VB, V), V, VA, VB).

bounds_(T, P, H, Lo, Hi) :-
    (   T:parameter_bounds(P, H, Lo, Hi) -> true
    ;   existence_error(parameter_bounds, P)
    ).

%!  eval_expr(+Theory, +Param, +Context, +Expr, -Value:number) is semidet.
%
%   Value of Expr in Context (Param's rule consequent with its inputs bound).
%   Fails if the context quantities cannot be computed there.

eval_expr(T, P, Ctx, E, V) :-
    copy_term(Ctx, C),
    compile_expr(T, P, C, E, V, Goals),
    maplist(call_goal_(T), Goals), !.

call_goal_(T, G) :- grasper_ebg:holds(T, G).

                 /*******************************
                 *          PREFERENCES         *
                 *******************************/

%!  preference(?Theory, ?Param, ?Id, ?Relation, ?FailPoint, ?Origin) is nondet.
%
%   A posted preference: its failure point expression and where it came from.

preference(T, P, Id, R, F, O) :- pref_(T, P, Id, R, F, O).

%!  post_preference(+Theory, +Param, +Relation, +FailPoint, +Context,
%!                  +Origin, -Id) is det.
%
%   Add a preference with the failure point FailPoint (an expression) and
%   Relation `increasing` or `decreasing`, placed by its value in Context
%   (Param's rule consequent as instantiated at the failure), then
%   regenerate Param's rules.  Nothing changes if it is refused.
%
%   @error existence_error(parameter, Param) for an undeclared parameter.
%   @error domain_error(oneof([increasing,decreasing]), Relation).
%   @error domain_error(consistent_preferences, Param-Why) if the new set
%          would not be consistent in Context (see the module doc), or if
%          Param has a preference with the same relation and failure point
%          already (Why `already_known(Id)`: a learner that re-read what
%          another process learned meanwhile posts it only once).

post_preference(T, P, R, F, Ctx, Origin, Id) :-
    post_preference(T, P, R, F, Ctx, Origin, none, Id).

%!  post_preference(+Theory, +Param, +Relation, +FailPoint, +Context,
%!                  +Origin, +Where, -Id) is det.
%
%   As post_preference/7, the preference holding only where Where says
%   (`none`: everywhere; else a term of failure_where/4).  It is known
%   already if one with the same relation, failure point and Where exists.
%   FailPoint `room(Of, R)` posts a room preference of a discrete Param
%   (increasing, Where `none`; see the module doc): known already if one
%   with a room of at least R exists, else it supersedes the others.

post_preference(T, P, R, F, _Ctx, Origin, Where, Id) :-
    nonvar(F), F = room(Of, Room), !,
    declared_(T, P, Kind, _, _),
    (   Kind == discrete, R == increasing, Where == none, number(Room),
        current_predicate(T:choice_setting/5),
        \+ \+ T:choice_setting(P, _, Of, _, _)
    ->  true
    ;   domain_error(room_preference, P-room(Of, Room))
    ),
    (   room_preference(T, P, Known, Of, R0), R0 >= Room
    ->  domain_error(consistent_preferences, P-already_known(Known))
    ;   true
    ),
    % it supersedes the smaller room preferences of the same parameter (only
    % the largest room is used), so the learned file keeps one
    findall(Old, room_preference(T, P, Old, Of, _), Olds),
    forall(member(Old, Olds), retract(pref_(T, P, Old, _, _, _))),
    room_pref_id_(T, P, Origin, Id),
    ( retract(order_(T, P, Ids0)) -> true ; Ids0 = [] ),
    subtract(Ids0, Olds, Ids1),
    append(Ids1, [Id], Ids),
    assertz(order_(T, P, Ids)),
    assertz(pref_(T, P, Id, R, F, Origin)),
    regenerate_rules(T, P).
post_preference(T, P, R, F, Ctx, Origin, Where, Id) :-
    declared_(T, P, _, _, _),
    (   memberchk(R, [increasing, decreasing]) -> true
    ;   domain_error(oneof([increasing, decreasing]), R)
    ),
    (   Where == none -> true
    ;   Where = where(room, Rel, B), memberchk(Rel, [=<, >]), number(B) -> true
    ;   domain_error(preference_context, Where)
    ),
    (   eval_expr(T, P, Ctx, F, FV) -> true
    ;   domain_error(consistent_preferences, P-cannot_evaluate(F))
    ),
    (   pref_(T, P, Known, R, F0, _), F0 =@= F, where_of_(T, P, Known, Where)
    ->  domain_error(consistent_preferences, P-already_known(Known))
    ;   true
    ),
    new_pref_id_(T, P, Id),
    ( order_(T, P, Ids0) -> true ; Ids0 = [] ),
    insert_pref_(T, P, Ctx, Ids0, Id-R-FV, Ids),
    assertz(pref_(T, P, Id, R, F, Origin)),
    (   Where == none -> true ; assertz(where_(T, P, Id, Where)) ),
    retractall(order_(T, P, _)), assertz(order_(T, P, Ids)),
    catch(( check_consistent_(T, P, Ctx, Id, Where) -> Ok = true ; Ok = false ),
          E, Ok = error(E)),
    (   Ok == true
    ->  regenerate_rules(T, P)
    ;   retract(pref_(T, P, Id, R, F, Origin)),
        retractall(where_(T, P, Id, _)),
        retractall(order_(T, P, _)), assertz(order_(T, P, Ids0)),
        (   Ok = error(Err) -> throw(Err)
        ;   domain_error(consistent_preferences, P-inconsistent)
        )
    ).

where_of_(T, P, Id, W) :- ( where_(T, P, Id, W0) -> W = W0 ; W = none ).

%!  preference_where(?Theory, ?Param, ?Id, ?Where) is nondet.
%
%   Preference Id of Param holds where Where says (`none`: everywhere).

preference_where(T, P, Id, W) :-
    pref_(T, P, Id, _, _, _),
    where_of_(T, P, Id, W).

%!  where_text(+Where, -Text:string) is det.
%
%   Where for people: "" for `none`, else e.g. " where L_high - L_low =< 40
%   (tight)".

where_text(none, "") :- !.
where_text(where(room, Rel, B), Text) :-
    (   Rel == (=<) -> Kind = tight ; Kind = roomy ),
    format(string(Text), " where L_high - L_low ~w ~4g (~w)", [Rel, B, Kind]).

%!  failure_where(+Theory, +Param, +Context, -Where) is det.
%
%   The context class of a failure of Param in Context (its rule
%   consequent as instantiated there): `where(room, =<, B)` (tight) or
%   `where(room, >, B)` (roomy), B the error bound of the room
%   (room_bound/3); `none` if B is 0 or the room cannot be computed.

failure_where(T, P, Ctx, W) :-
    (   room_bound(T, P, B), B > 0,
        eval_expr(T, P, Ctx, l_high - l_low, Room)
    ->  ( Room =< B -> W = where(room, =<, B) ; W = where(room, >, B) )
    ;   W = none
    ).

%!  room_bound(+Theory, +Param, -Bound:number) is det.
%
%   The error bound of L_high - L_low: the bounds of the two sides added
%   (sensed apart), each side as uncertain as its worst data-approximate
%   input, carried through the calculation predicates (times by a
%   constant scales it, half halves it; sum, dif, min, max, mid keep the
%   larger).  A context quantity's inputs are the outputs of its goals
%   that the theory declares data-approximate, with their declared bounds;
%   an undeclared bound counts as 0.

room_bound(T, P, B) :-
    declared_(T, P, _, Head0, _),
    copy_term(Head0, Head),
    bounds_(T, P, Head, Lo, Hi),
    expr_bound_(T, P, Head, Lo, BL),
    expr_bound_(T, P, Head, Hi, BH),
    B is BL + BH.

expr_bound_(_, _, _, E, 0) :- number(E), !.
expr_bound_(T, P, H, l_low, B) :- !, bounds_(T, P, H, Lo, _), expr_bound_(T, P, H, Lo, B).
expr_bound_(T, P, H, l_high, B) :- !, bounds_(T, P, H, _, Hi), expr_bound_(T, P, H, Hi, B).
expr_bound_(T, P, H, ctx(Q), B) :- !,
    (   copy_term(H, H1), T:context_quantity(P, H1, Q, V, Body)
    ->  foldl(goal_bound_(T), Body, [], Known),
        var_bound_(V, Known, B)
    ;   B = 0
    ).
expr_bound_(T, P, H, E, B) :-
    (   E =.. [Op, X, Y], memberchk(Op, [+, -, min, max, mid])
    ->  expr_bound_(T, P, H, X, BX), expr_bound_(T, P, H, Y, BY), B is max(BX, BY)
    ;   E = X * Y, number(Y) -> expr_bound_(T, P, H, X, BX), B is abs(Y) * BX
    ;   E = X * Y, number(X) -> expr_bound_(T, P, H, Y, BY), B is abs(X) * BY
    ;   B = 0
    ).

% goal_bound_(+T, +Goal, +Known0, -Known): Known maps variables to bounds.
goal_bound_(T, G, K0, K) :-
    (   grasper_qcalc:calculation_goal(G)
    ->  calc_bound_(G, K0, Out, B), K = [Out-B|K0]
    ;   % findall copies its template: collect argument positions, then pair
        % them with G's own variables
        findall(I-B, ( arg(I, G, V), var(V),
                       catch(T:data_approximate(G, Q), _, fail), Q == V,
                       (   catch(T:data_approximation_bound(G, V, B0), _, fail),
                           number(B0) -> B = B0 ; B = 0 ) ),
                IBs),
        foldl(arg_bound_(G), IBs, K0, K)
    ).

arg_bound_(G, I-B, K0, [V-B|K0]) :- arg(I, G, V).

calc_bound_(G, K, Out, B) :-
    (   G = times(X, Y, Out)
    ->  (   number(Y) -> var_bound_(X, K, BX), B is abs(Y) * BX
        ;   number(X) -> var_bound_(Y, K, BY), B is abs(X) * BY
        ;   var_bound_(X, K, BX), var_bound_(Y, K, BY), B is max(BX, BY)
        )
    ;   G = half(X, Out) -> var_bound_(X, K, BX), B is BX / 2
    ;   G =.. [_, X, Out], var(Out) -> var_bound_(X, K, B)
    ;   G =.. [_, X, Y, Out] -> var_bound_(X, K, BX), var_bound_(Y, K, BY), B is max(BX, BY)
    ;   Out = _, B = 0
    ).

var_bound_(V, K, B) :-
    (   number(V) -> B = 0
    ;   member(V0-B0, K), V0 == V -> B = B0
    ;   B = 0
    ).

new_pref_id_(T, P, Id) :-
    aggregate_all(count, pref_(T, P, _, _, _, _), N0),
    between(N0, inf, N), N1 is N + 1,
    format(atom(Id), '~w_pref_~w', [P, N1]),
    \+ pref_(T, P, Id, _, _, _), !.

% Room preferences (not along the quantity) keep their places after the others.
insert_pref_(T, P, Ctx, Ids0, New, Ids) :-
    partition(is_room_pref_(T, P), Ids0, Rooms, Ids1),
    maplist(keyed_(T, P, Ctx), Ids1, Keyed0),
    New = Id-R-V,
    rel_rank_(R, RR),
    append(Keyed0, [(V-RR)-Id], Keyed),
    msort_stable_(Keyed, Sorted),
    pairs_values(Sorted, Ids2),
    append(Ids2, Rooms, Ids).

is_room_pref_(T, P, Id) :- room_preference(T, P, Id, _, _).

% A room preference is named after its trial (ids of superseded ones are
% not reused).
room_pref_id_(T, P, Origin, Id) :-
    (   nonvar(Origin), Origin = origin(trial(Tr), _, _), atomic(Tr),
        format(atom(Id), '~w_room_~w', [P, Tr]),
        \+ pref_(T, P, Id, _, _, _)
    ->  true
    ;   new_pref_id_(T, P, Id)
    ).

keyed_(T, P, Ctx, Id, (V-RR)-Id) :-
    pref_(T, P, Id, R, F, _),
    rel_rank_(R, RR),
    (   eval_expr(T, P, Ctx, F, V) -> true ; V = 0 ).

rel_rank_(increasing, 0).
rel_rank_(decreasing, 1).

msort_stable_(Pairs, Sorted) :- keysort(Pairs, Sorted).

check_consistent_(T, P, Ctx, NewId, Where) :-
    where_intervals_(T, P, Where, Ints),
    where_breakpoints_(T, P, Where, Breaks),
    eval_breaks_(T, P, Ctx, Breaks, Pieces),
    (   ordered_(Pieces) -> true
    ;   domain_error(consistent_preferences, P-out_of_order(Pieces))
    ),
    memberchk(preference(NewId, Lo, Hi, _, _), Ints),
    eval_expr(T, P, Ctx, Lo, LoV), eval_expr(T, P, Ctx, Hi, HiV),
    (   HiV - LoV > 1.0e-6 -> true
    ;   domain_error(consistent_preferences, P-empty_interval(LoV, HiV))
    ).

ordered_([]).
ordered_([_]).
ordered_([X1-_, X2-F|T]) :- X1 =< X2 + 1.0e-9, ordered_([X2-F|T]).

%!  preference_intervals(+Theory, +Param, -Intervals:list) is det.
%
%   Intervals lists `preference(Id, Low, High, Relation, Origin)` in order,
%   Low and High being expressions (the shared-bound rule of the module doc).

preference_intervals(T, P, Ints) :-
    (   where_(T, P, _, _)
    ->  ( order_(T, P, Ids) -> true ; Ids = [] ),
        findall(W, ( member(W0, [=<, >]), room_bound(T, P, B), W = where(room, W0, B) ), Ws),
        findall(I, ( member(Id, Ids),
                     where_of_(T, P, Id, W),
                     (   W == none -> Ws = [W1|_] ; W1 = W ),
                     where_intervals_(T, P, W1, Is),
                     member(I, Is), arg(1, I, Id) ), Ints)
    ;   where_intervals_(T, P, none, Ints)
    ).

% The intervals of the preferences that hold where Where says: those of
% that context and those posted without one (all of them for `none`).
where_intervals_(T, P, Where, Ints) :-
    ( order_(T, P, Ids) -> true ; Ids = [] ),
    findall(p(Id, R, F, O), ( member(Id, Ids), pref_(T, P, Id, R, F, O),
                              F \= room(_, _),
                              holds_where_(T, P, Id, Where) ), Ps),
    intervals_(Ps, none, Ints).

holds_where_(_, _, _, none) :- !.
holds_where_(T, P, Id, Where) :-
    where_of_(T, P, Id, W),
    ( W == none -> true ; W == Where ).

intervals_([], _, []).
intervals_([p(Id, R, F, O)|Ps], Prev, [preference(Id, Lo, Hi, R, O)|Is]) :-
    (   R == increasing
    ->  Lo = F,
        (   Ps = [p(_, increasing, F2, _)|_] -> Hi = F2
        ;   Ps = [p(_, decreasing, F2, _)|_] -> Hi = mid(F, F2)
        ;   Hi = l_high
        )
    ;   Hi = F,
        (   Prev = p(_, decreasing, F0, _) -> Lo = F0
        ;   Prev = p(_, increasing, F0, _) -> Lo = mid(F0, F)
        ;   Lo = l_low
        )
    ),
    intervals_(Ps, p(Id, R, F, O), Is).

                 /*******************************
                 *       QUALITY FUNCTIONS      *
                 *******************************/

%!  quality_breakpoints(+Theory, +Param, -Breaks:list) is det.
%
%   Breaks is the quality function as `Expr-Quality` breakpoints from
%   `l_low` to `l_high` (integer qualities, linear in between).

quality_breakpoints(T, P, Breaks) :-
    where_breakpoints_(T, P, none, Breaks).

where_breakpoints_(T, P, Where, Breaks) :-
    where_intervals_(T, P, Where, Ints),
    foldl(break_, Ints, [l_low-0]-0, Rev-F),
    Rev = [Last-_|_],
    (   Last == l_high -> Rev1 = Rev ; Rev1 = [l_high-F|Rev] ),
    reverse(Rev1, Breaks).

break_(preference(_, Lo, Hi, R, _), Acc0-F0, Acc-F) :-
    Acc0 = [Last-_|_],
    (   Lo == Last -> Acc1 = Acc0 ; Acc1 = [Lo-F0|Acc0] ),
    (   R == increasing -> F is F0 + 1 ; F is F0 - 1 ),
    Acc = [Hi-F|Acc1].

max_region_(Breaks, Ea, Eb) :-
    pairs_values(Breaks, Fs),
    max_list(Fs, Max),
    append(_, [Ea-Max|Rest], Breaks), !,
    run_end_(Rest, Max, Ea, Eb).

run_end_([E-F|Rest], Max, _, Eb) :- F =:= Max, !, run_end_(Rest, Max, E, Eb).
run_end_(_, _, E, E).

eval_breaks_(T, P, Ctx, Breaks, Pieces) :-
    maplist(eval_break_(T, P, Ctx), Breaks, Pieces).

eval_break_(T, P, Ctx, E-F, V-F) :-
    (   eval_expr(T, P, Ctx, E, V) -> true
    ;   domain_error(consistent_preferences, P-cannot_evaluate(E))
    ).

%!  quality_samples(+Theory, +Param, +Context, +N:integer, -Samples) is det.
%
%   Samples are N+1 `X-Quality` points evenly spaced from L_low to L_high in
%   Context, for plotting.

quality_samples(T, P, Ctx, N, Samples) :-
    must_be(positive_integer, N),
    quality_breakpoints(T, P, Breaks),
    eval_breaks_(T, P, Ctx, Breaks, Pieces),
    Pieces = [X0-_|_], last(Pieces, X1-_),
    findall(X-Q, ( between(0, N, K), X is X0 + (X1 - X0) * K / N,
                   piece_value_(Pieces, X, Q) ), Samples).

piece_value_([_-F], _, F) :- !.
piece_value_([X1-F1, X2-F2|T], X, Q) :-
    (   X =< X2
    ->  (   X2 - X1 > 1.0e-12
        ->  Q is F1 + (F2 - F1) * (max(X, X1) - X1) / (X2 - X1)
        ;   Q = F2
        )
    ;   piece_value_([X2-F2|T], X, Q)
    ).

%!  best_of(+Theory, +Param, ?Quantity, +Candidate, +Pieces) is nondet.
%
%   Discrete choice: enumerate the solutions of Candidate (proved in
%   Theory), score each by the quality function Pieces at Quantity and bind
%   Candidate to them best first (ties keep enumeration order).

best_of(T, _P, Q, Cand, Pieces) :-
    ranked_(T, Q, Cand, Pieces, _, Sorted),
    member(_-(Q-Cand), Sorted).

% ranked_(T, Q, Cand, Extra, -Key, Sorted): the solutions Q-Cand of Cand as
% NegQuality-(Q-Cand) of the quality function Pieces, best first (ties in
% enumeration order); Key names the call (Extra holds the rest of it) in
% the choice memo.
ranked_(T, Q, Cand, Pieces, Key, Sorted) :-
    ranked_(T, Q, Cand, Pieces, Pieces, Key, Sorted).

ranked_(T, Q, Cand, Pieces, Extra, Key, Sorted) :-
    (   memo_scope_(S)
    ->  variant_sha1(Q-Cand-Extra, Key),
        (   choice_memo_(S, Key, ranked(Sorted0))
        ->  true
        ;   ranking_(T, Q, Cand, Pieces, Sorted0),
            assertz(choice_memo_(S, Key, ranked(Sorted0)))
        )
    ;   Key = none,
        ranking_(T, Q, Cand, Pieces, Sorted0)
    ),
    Sorted = Sorted0.

ranking_(T, Q, Cand, Pieces, Sorted) :-
    findall(Q-Cand, grasper_ebg:prove(T, Cand, _), Sols),
    maplist(score_(Pieces), Sols, Scored),
    keysort(Scored, Sorted).

%!  best_of(+Theory, +Param, ?Quantity, +Candidate, +Pieces, +Room) is nondet.
%
%   As best_of/5, with a room preference `room(Of, Threshold, Goals, R)`:
%   first the candidates at which Goals (proved in Theory) give Of's room R
%   above Threshold, best first; then the others, roomiest first (ties
%   best first), those where the room cannot be computed last.

best_of(T, _P, Q, Cand, Pieces, room(_, Thr, Goals, R)) :-
    ranked_(T, Q, Cand, Pieces, Pieces-Thr-Goals-R, Key, Sorted),
    (   nth1(I, Sorted, _-(Q-Cand)), room_at_(T, Key, I, Q-Cand, Q-Cand, Goals, R, Room), Room > Thr
    ;   % reached only when no roomy candidate gives a plan: the rooms of all
        findall(Room-QC, ( nth1(I, Sorted, _-QC), room_at_(T, Key, I, Q-Cand, QC, Goals, R, Room) ),
                Rooms),
        findall(Key1-QC, ( member(Room-QC, Rooms), Room =< Thr, Key1 is -Room ), Tight0),
        keysort(Tight0, Tight),
        (   member(_-(Q-Cand), Tight)
        ;   member(_-(Q-Cand), Sorted), \+ memberchk(_-(Q-Cand), Rooms)
        )
    ).

% room_at_(T, Key, I, QCand, QC, Goals, R, Room): Room is R after Goals,
% with the candidate QC (the I-th of ranking Key) in place of QCand (the
% goals' other variables left unbound); fails if it cannot be computed.
% Kept in the choice memo.
room_at_(T, Key, I, QCand, QC, Goals, R, Room) :-
    (   Key \== none, memo_scope_(S)
    ->  (   choice_memo_(S, Key-I, Room0)
        ->  true
        ;   room_(T, QCand, QC, Goals, R, Room0),
            assertz(choice_memo_(S, Key-I, Room0))
        )
    ;   room_(T, QCand, QC, Goals, R, Room0)
    ),
    Room0 \== none,
    Room = Room0.

room_(T, QCand, QC, Goals, R, Room) :-
    copy_term(QCand-Goals-R, QC-G1-R1),
    (   maplist(call_goal_(T), G1) -> Room = R1 ; Room = none ).

%!  room_preference(?Theory, ?Param, ?Id, ?Of, ?Room) is nondet.
%
%   Preference Id of discrete Param prefers candidates at which continuous
%   parameter Of has more room than Room (see the module doc).

room_preference(T, P, Id, Of, R) :- pref_(T, P, Id, increasing, room(Of, R), _).

%!  choice_room(+Theory, +Discrete, +Context, +Param, -Room:number) is semidet.
%
%   Room is Param's room L_high - L_low at the candidate of Discrete in
%   Context (Discrete's rule consequent as instantiated at a failure), as
%   best_of/6 judges candidates: if Theory declares that Discrete's choice
%   sets up Param's context (choice_setting/5).

choice_room(T, D, Ctx, P, Room) :-
    current_predicate(T:choice_setting/5),
    copy_term(Ctx, C),
    room_goals_(T, D, C, P, Room, Goals),
    maplist(call_goal_(T), Goals), !.

score_(Pieces, Q-C, NegS-(Q-C)) :-
    Pieces = [X0-F0|_],
    (   Q < X0 -> S = F0 ; piece_value_(Pieces, Q, S) ),
    NegS is -S.

                 /*******************************
                 *             STATE            *
                 *******************************/

%!  params_reset(+Theory) is det.
%
%   Forget all preferences and regenerated rules of Theory (initial KB).

params_reset(T) :-
    retractall(rule_(T, _, _, _, _, _)),
    retractall(stamp_(T, _, _)),
    retractall(pref_(T, _, _, _, _, _)),
    retractall(where_(T, _, _, _)),
    retractall(order_(T, _, _)),
    retractall(generation_(T, _, _)).

%!  params_snapshot(+Theory, -Clauses:list) is det.
%
%   The learned state of Theory's parameters as clauses for a learned file:
%   `learned_preference(Param, Id, Relation, FailPoint, Origin)`,
%   `learned_context(Param, Id, Where)` (the context a preference holds
%   in, if it has one), `learned_order(Param, Ids)`, `learned_generation(Param, N)` and
%   `learned_rule(Param, Id, Head, Body, Value)` (the regenerated rules).

params_snapshot(T, Clauses) :-
    findall(learned_preference(P, Id, R, F, O), pref_(T, P, Id, R, F, O), C1),
    findall(learned_order(P, Ids), order_(T, P, Ids), C2),
    findall(learned_generation(P, N), generation_(T, P, N), C3),
    findall(learned_rule(P, Id, H, B, V),
            ( rule_(T, P, Id, H, B, V), once(pref_(T, P, _, _, _, _)) ), C4),
    findall(learned_context(P, Id, W), where_(T, P, Id, W), C5),
    append([C1, C5, C2, C3, C4], Clauses).

%!  params_restore(+Theory, +Clauses:list) is det.
%
%   Replace Theory's parameter state by the learned clauses of
%   params_snapshot/2 (other clauses are ignored).

params_restore(T, Clauses) :-
    params_reset(T),
    forall(member(learned_preference(P, Id, R, F, O), Clauses),
           assertz(pref_(T, P, Id, R, F, O))),
    forall(member(learned_context(P, Id, W), Clauses), assertz(where_(T, P, Id, W))),
    forall(member(learned_order(P, Ids), Clauses), assertz(order_(T, P, Ids))),
    forall(member(learned_generation(P, N), Clauses),
           assertz(generation_(T, P, N))),
    forall(member(learned_rule(P, Id, H, B, V), Clauses),
           assertz(rule_(T, P, Id, H, B, V))).
