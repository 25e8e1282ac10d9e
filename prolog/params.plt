/*  Tests of grasper_params on a small theory `pt`: initial rules from the flat
    quality function, argmax after preferences, the shared-bound rule,
    consistency checking and the discrete best-of.  */

:- use_module(grasper).
:- use_module(params).
:- use_module(library(plunit)).

:- begin_tests(grasper_params).

:- dynamic pt:lo/2, pt:hi/2, pt:cur/2, pt:item/2.
pt:rule(_, _, _) :- fail.
pt:operational(G) :- functor(G, N, A), memberchk(N/A, [lo/2, hi/2, cur/2, item/2]), !.
pt:operational(G) :- grasper_qcalc:calculation_goal(G), !.
pt:operational(G) :- grasper_qcalc:test_goal(G).
pt:parameter(width, continuous, chosen_width(_C, W), W).
pt:parameter(pick, discrete, chosen_item(_C, _I, A), A).
pt:parameter_bounds(width, chosen_width(_, _), ctx(lo), ctx(hi)).
pt:parameter_bounds(pick, chosen_item(_, _, _), 0, 90).
pt:context_quantity(width, chosen_width(C, _), lo, V, [lo(C, V)]).
pt:context_quantity(width, chosen_width(C, _), hi, V, [hi(C, V)]).
pt:context_quantity(width, chosen_width(C, _), current, V, [cur(C, V)]).
pt:parameter_candidates(pick, chosen_item(C, I, A), item(C, I-A)).
pt:item(c, i1-30.0).
pt:item(c, i2-10.0).
pt:item(c, i3-20.0).
pt:lo(_, _) :- fail.
pt:sum(A, B, C) :- grasper_qcalc:sum(A, B, C).
pt:mid(A, B, C) :- grasper_qcalc:mid(A, B, C).
pt:same(A, B) :- grasper_qcalc:same(A, B).
pt:le(A, B) :- grasper_qcalc:le(A, B).
pt:lt(A, B) :- grasper_qcalc:lt(A, B).
pt:min(A, B, C) :- grasper_qcalc:min(A, B, C).

context_(Lo, Hi, Cur) :-
    retractall(pt:lo(_, _)), retractall(pt:hi(_, _)), retractall(pt:cur(_, _)),
    assertz(pt:lo(c, Lo)), assertz(pt:hi(c, Hi)), assertz(pt:cur(c, Cur)).

reset_ :- params_reset(pt), context_(20, 60, 5).

choose_(W) :-
    grasper_params:parameter_rule(pt, width, _, chosen_width(c, W), B, _),
    maplist(grasper_ebg:holds(pt), B), !.

choose_all_(W) :-
    grasper_params:parameter_rule(pt, width, _, chosen_width(c, W0), B, _),
    maplist(grasper_ebg:holds(pt), B),
    W is W0.

% Some parameter of T has a rule that starts with fallback/0.
has_fallback_rule_(T) :-
    parameter_rule(T, _, _, _, [M|_], _), M == grasper_params:fallback, !.

post_(R, FP) :- post_preference(pt, width, R, FP, chosen_width(c, _), origin(t, e, x), _).


test(flat_quality_gives_three_rules_nearest_the_current_value,
     [setup(reset_), true(Vs == [l_low, ctx(current), l_high])]) :-
    findall(V, parameter_rule(pt, width, _, _, _, V), Vs).

test(flat_rules_choose_nearest_point_of_the_plateau, [setup(reset_)]) :-
    context_(20, 60, 5), choose_(W1), assertion(W1 =:= 20),
    context_(20, 60, 35), choose_(W2), assertion(W2 =:= 35),
    context_(20, 60, 80), choose_(W3), assertion(W3 =:= 60).

test(increasing_preference_moves_choice_to_the_high_bound, [setup(reset_)]) :-
    post_(increasing, l_low),
    findall(V, parameter_rule(pt, width, _, _, _, V), Vs),
    assertion(Vs == [l_high, l_low]),
    choose_(W), assertion(W =:= 60).

test(the_other_breakpoints_are_fallbacks_tried_only_in_the_second_pass,
     [setup(reset_)]) :-
    post_(increasing, l_low),
    post_(decreasing, l_high),
    findall(V-Fb, ( parameter_rule(pt, width, _, _, B, V),
                    ( B = [M|_], M == grasper_params:fallback -> Fb = yes ; Fb = no ) ), Rs),
    assertion(Rs == [mid(l_low, l_high)-no, l_low-yes, l_high-yes]),
    assertion(has_fallback_rule_(pt)),
    findall(W, choose_all_(W), Ws1),
    assertion(Ws1 == [40]),
    findall(W, with_fallbacks(( choose_all_(W), W > 50 )), Ws2),
    assertion(Ws2 == [60]),
    assertion(\+ fallback).

test(the_rules_stamp_changes_with_the_rules_and_only_with_them, [setup(reset_)]) :-
    rules_stamp(pt, width, S0),
    rules_stamp(pt, width, S0b),
    assertion(S0 == S0b),
    post_(increasing, l_low),
    rules_stamp(pt, width, S1),
    assertion(S1 \== S0),
    params_reset(pt),                  % the initial rules again: the initial stamp
    rules_stamp(pt, width, S2),
    assertion(S2 == S0).

test(a_flat_quality_has_no_fallbacks, [setup(reset_)]) :-
    assertion(\+ has_fallback_rule_(pt)).

test(shared_bound_is_the_midpoint_of_the_two_failure_points, [setup(reset_)]) :-
    post_(increasing, l_low),
    post_(decreasing, l_high),
    preference_intervals(pt, width, Ints),
    assertion(subsumes_term([preference(_, l_low, mid(l_low, l_high), increasing, _),
                             preference(_, mid(l_low, l_high), l_high, decreasing, _)],
                            Ints)),
    choose_(W), assertion(W =:= 40).

test(a_failure_between_two_failure_points_narrows_the_shared_bound,
     [setup(reset_)]) :-
    post_(increasing, l_low),
    post_(decreasing, l_high),
    post_(increasing, mid(l_low, l_high)),
    choose_(W), assertion(W =:= 50).

test(quality_function_rises_then_falls, [setup(reset_)]) :-
    post_(increasing, l_low),
    post_(decreasing, l_high),
    quality_samples(pt, width, chosen_width(c, _), 4, S),
    assertion(S == [20-0, 30-0.5, 40-1, 50-0.5, 60-0]).

test(preference_at_the_high_bound_is_inconsistent_and_changes_nothing,
     [setup(reset_)]) :-
    post_(increasing, l_low),
    findall(I, preference(pt, width, I, _, _, _), Before),
    catch(post_(increasing, l_high), E, true),
    assertion(nonvar(E)),
    assertion(subsumes_term(error(domain_error(consistent_preferences, width-_), _), E)),
    findall(I, preference(pt, width, I, _, _, _), After),
    assertion(After == Before),
    choose_(W), assertion(W =:= 60).

test(preference_out_of_order_is_inconsistent,
     [setup(reset_), error(domain_error(consistent_preferences, _))]) :-
    post_(increasing, 100).

test(unknown_parameter_is_an_existence_error,
     [setup(reset_), error(existence_error(parameter, nope))]) :-
    post_preference(pt, nope, increasing, 1, x, o, _).

test(bad_relation_is_a_domain_error,
     [setup(reset_), error(domain_error(oneof(_), sideways))]) :-
    post_(sideways, l_low).

test(discrete_flat_takes_the_first_candidate, [setup(reset_), true(I == i1)]) :-
    once(( parameter_rule(pt, pick, _, chosen_item(c, I, _), [B], _),
           call(B) )).

test(discrete_decreasing_preference_takes_the_smallest, [setup(reset_)]) :-
    post_preference(pt, pick, decreasing, 30.0, chosen_item(c, _, _), o, _),
    once(( parameter_rule(pt, pick, _, chosen_item(c, I, A), [B], _), call(B) )),
    assertion(I == i2), assertion(A =:= 10.0).

% Within one best_first/1 call a discrete parameter's ranking is computed
% once (a candidate added meanwhile is not seen); outside it, afresh; and
% the memo is gone when the call ends.
test(the_choice_memo_ranks_once_per_best_first_call,
     [setup(reset_), cleanup(retractall(pt:item(c, i4-_)))]) :-
    post_preference(pt, pick, decreasing, 30.0, chosen_item(c, _, _), o, _),
    once(parameter_rule(pt, pick, _, chosen_item(c, I, A), [B], _)),
    findall(I-A, B, Plain),
    best_first(( findall(I-A, B, In1),
                 assertz(pt:item(c, i4-5.0)),
                 findall(I-A, B, In2),
                 aggregate_all(count, grasper_params:choice_memo_(_, _, _), N) )),
    assertion(Plain == [i2-10.0, i3-20.0, i1-30.0]),
    assertion(In1 == Plain), assertion(In2 == Plain), assertion(N == 1),
    assertion(\+ grasper_params:choice_memo_(_, _, _)),
    findall(I-A, B, After),
    assertion(After = [i4-5.0|_]).

test(bad_expression_is_a_domain_error,
     [setup(reset_), error(domain_error(parameter_expression, foo(1)))]) :-
    compile_expr(pt, width, chosen_width(c, _), foo(1), _, _).

test(a_preference_already_known_is_refused_and_nothing_changes,
     [setup(reset_),
      error(domain_error(consistent_preferences, width-already_known(_)))]) :-
    post_(increasing, l_low),
    findall(V, parameter_rule(pt, width, _, _, _, V), Vs0),
    catch(post_(increasing, l_low), E, true),
    findall(V, parameter_rule(pt, width, _, _, _, V), Vs),
    assertion(Vs == Vs0),
    aggregate_all(count, preference(pt, width, _, _, _, _), N),
    assertion(N == 1),
    throw(E).

:- end_tests(grasper_params).
