:- module(grasper_params,
          [ % Parameter rules
            parameter_rule/6,           % +Theory, ?Param, ?Id, ?Head, ?Body, ?Value
            regenerate_rules/2,         % +Theory, +Param
            % Preferences
            post_preference/7,          % +Theory, +Param, +Relation, +FailPoint, +Context, +Origin, -Id
            preference/6,               % ?Theory, ?Param, ?Id, ?Relation, ?FailPoint, ?Origin
            preference_intervals/3,     % +Theory, +Param, -Intervals
            % Quality functions
            quality_breakpoints/3,      % +Theory, +Param, -Breaks
            quality_samples/5,          % +Theory, +Param, +Context, +N, -Samples
            eval_expr/5,                % +Theory, +Param, +Context, +Expr, -Value
            compile_expr/6,             % +Theory, +Param, +Head, +Expr, -Value, -Goals
            best_of/5,                  % +Theory, +Param, ?Quantity, +Candidate, +Pieces
            % State
            params_reset/1,             % +Theory
            params_snapshot/2,          % +Theory, -Clauses
            params_restore/2            % +Theory, +Clauses
          ]).
:- use_module(library(error),
              [must_be/2, domain_error/2, existence_error/2]).
:- use_module(library(apply), [maplist/2, maplist/3, foldl/4]).
:- use_module(library(lists),
              [append/3, append/2, nth1/3, last/2, max_list/2, member/2,
               reverse/2]).
:- use_module(library(pairs), [pairs_values/2]).

:- dynamic
    rule_/6,                % Theory, Param, Id, Head, Body, ValueExpr
    pref_/6,                % Theory, Param, Id, Relation, FailExpr, Origin
    order_/3,               % Theory, Param, Ids (ordered along the dimension)
    generation_/3.          % Theory, Param, N (rule generation counter)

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

The failure point of a continuous parameter is the value expression of the
rule that chose the failing value (so it is general: `l_low` for the initial
minimum-opening rule), plus the offset `+ D` only if the chosen value
differs from that expression in the failure context by more than 1e-6 mm.
For a discrete parameter it is the chosen candidate's quantity (a number:
the dimension, e.g. degrees between faces, does not depend on context).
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

%!  regenerate_rules(+Theory, +Param) is det.
%
%   Replace the rules of Param by rules choosing a potential maximum of its
%   current quality function (see the module doc).
%
%   @error existence_error(parameter, Param) if Theory declares no Param.

regenerate_rules(T, P) :-
    declared_(T, P, Kind, Head, Q),
    retractall(rule_(T, P, _, _, _, _)),
    next_generation_(T, P, Gen),
    rules_for_(Kind, T, P, Head, Q, Rules),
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

rules_for_(discrete, T, P, Head, Q, [rule(Head, [Best], quantity)]) :-
    T:parameter_candidates(P, Head, Cand),
    quality_breakpoints(T, P, Breaks),
    eval_breaks_(T, P, Head, Breaks, Pieces),
    Best = grasper_params:best_of(T, P, Q, Cand, Pieces).
rules_for_(continuous, T, P, Head, Q, Rules) :-
    quality_breakpoints(T, P, Breaks),
    max_region_(Breaks, Ea, Eb),
    (   Ea == Eb
    ->  Rules = [Rule], peak_rule_(T, P, Head, Q, Ea, Rule)
    ;   plateau_rules_(T, P, Head, Q, Ea, Eb, Rules)
    ).

peak_rule_(T, P, Head, W, E, rule(Head, Body, E)) :-
    compile_expr(T, P, Head, E, W, G1),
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
        compile_expr(T, P, Hb, Ea, Wb, GWb),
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
        compile_expr(T, P, Ha, Eb, Wa, GWa),
        compile_expr(T, P, Ha, Ea, Loa, GLa),
        append([GCa, GWa, GLa, [le(Loa, Wa), lt(Wa, Ca)]], BA),
        Above = rule(Ha, BA, Eb)
    ;   Rules = [Rule], peak_rule_(T, P, Head, W, Ea, Rule)
    ).

rule_copy_(Head, W, H, W1) :- copy_term(Head-W, H-W1).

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
    declared_(T, P, _, _, _),
    (   memberchk(R, [increasing, decreasing]) -> true
    ;   domain_error(oneof([increasing, decreasing]), R)
    ),
    (   eval_expr(T, P, Ctx, F, FV) -> true
    ;   domain_error(consistent_preferences, P-cannot_evaluate(F))
    ),
    (   pref_(T, P, Known, R, F0, _), F0 =@= F
    ->  domain_error(consistent_preferences, P-already_known(Known))
    ;   true
    ),
    new_pref_id_(T, P, Id),
    ( order_(T, P, Ids0) -> true ; Ids0 = [] ),
    insert_pref_(T, P, Ctx, Ids0, Id-R-FV, Ids),
    assertz(pref_(T, P, Id, R, F, Origin)),
    retractall(order_(T, P, _)), assertz(order_(T, P, Ids)),
    catch(( check_consistent_(T, P, Ctx, Id) -> Ok = true ; Ok = false ),
          E, Ok = error(E)),
    (   Ok == true
    ->  regenerate_rules(T, P)
    ;   retract(pref_(T, P, Id, R, F, Origin)),
        retractall(order_(T, P, _)), assertz(order_(T, P, Ids0)),
        (   Ok = error(Err) -> throw(Err)
        ;   domain_error(consistent_preferences, P-inconsistent)
        )
    ).

new_pref_id_(T, P, Id) :-
    aggregate_all(count, pref_(T, P, _, _, _, _), N0),
    between(N0, inf, N), N1 is N + 1,
    format(atom(Id), '~w_pref_~w', [P, N1]),
    \+ pref_(T, P, Id, _, _, _), !.

insert_pref_(T, P, Ctx, Ids0, New, Ids) :-
    maplist(keyed_(T, P, Ctx), Ids0, Keyed0),
    New = Id-R-V,
    rel_rank_(R, RR),
    append(Keyed0, [(V-RR)-Id], Keyed),
    msort_stable_(Keyed, Sorted),
    pairs_values(Sorted, Ids).

keyed_(T, P, Ctx, Id, (V-RR)-Id) :-
    pref_(T, P, Id, R, F, _),
    rel_rank_(R, RR),
    (   eval_expr(T, P, Ctx, F, V) -> true ; V = 0 ).

rel_rank_(increasing, 0).
rel_rank_(decreasing, 1).

msort_stable_(Pairs, Sorted) :- keysort(Pairs, Sorted).

check_consistent_(T, P, Ctx, NewId) :-
    preference_intervals(T, P, Ints),
    quality_breakpoints(T, P, Breaks),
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
    ( order_(T, P, Ids) -> true ; Ids = [] ),
    findall(p(Id, R, F, O), ( member(Id, Ids), pref_(T, P, Id, R, F, O) ), Ps),
    intervals_(Ps, none, Ints).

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
    preference_intervals(T, P, Ints),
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
    findall(Q-Cand, grasper_ebg:prove(T, Cand, _), Sols),
    maplist(score_(Pieces), Sols, Scored),
    keysort(Scored, Sorted),
    member(_-(Q-Cand), Sorted).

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
    retractall(pref_(T, _, _, _, _, _)),
    retractall(order_(T, _, _)),
    retractall(generation_(T, _, _)).

%!  params_snapshot(+Theory, -Clauses:list) is det.
%
%   The learned state of Theory's parameters as clauses for a learned file:
%   `learned_preference(Param, Id, Relation, FailPoint, Origin)`,
%   `learned_order(Param, Ids)`, `learned_generation(Param, N)` and
%   `learned_rule(Param, Id, Head, Body, Value)` (the regenerated rules).

params_snapshot(T, Clauses) :-
    findall(learned_preference(P, Id, R, F, O), pref_(T, P, Id, R, F, O), C1),
    findall(learned_order(P, Ids), order_(T, P, Ids), C2),
    findall(learned_generation(P, N), generation_(T, P, N), C3),
    findall(learned_rule(P, Id, H, B, V),
            ( rule_(T, P, Id, H, B, V), once(pref_(T, P, _, _, _, _)) ), C4),
    append([C1, C2, C3, C4], Clauses).

%!  params_restore(+Theory, +Clauses:list) is det.
%
%   Replace Theory's parameter state by the learned clauses of
%   params_snapshot/2 (other clauses are ignored).

params_restore(T, Clauses) :-
    params_reset(T),
    forall(member(learned_preference(P, Id, R, F, O), Clauses),
           assertz(pref_(T, P, Id, R, F, O))),
    forall(member(learned_order(P, Ids), Clauses), assertz(order_(T, P, Ids))),
    forall(member(learned_generation(P, N), Clauses),
           assertz(generation_(T, P, N))),
    forall(member(learned_rule(P, Id, H, B, V), Clauses),
           assertz(rule_(T, P, Id, H, B, V))).
