/*  Tests of grasper_tune.  Test (d): a small domain theory `lift`, unknown to
    prolog/, with its own tunable parameter (lift_height) and its own test
    predicate (clears/2); the tuner finds the parameter and its direction.
    Also the most-suspect-test rule when one justification pulls a parameter
    both ways: tests ranked by margin relative to the error bound of their
    data approximations, and an unexplained failure when no test is within
    its bound.  */

:- use_module(grasper).
:- use_module(tune).
:- use_module(library(plunit)).

:- begin_tests(grasper_tune).

% Carry an item over an obstacle and under a ceiling.
:- dynamic lift:ceiling/2.
:- dynamic lift:bound_/2.                % Which, BoundMM: the DA error bounds
lift:rule(transfer, transfer(O), [chosen_lift(O, Z), path_clear(O, Z)]).
lift:rule(path_clear, path_clear(O, Z), [clear_of_obstacle(O, Z), below_ceiling(O, Z)]).
lift:rule(clear_of_obstacle, clear_of_obstacle(O, Z),
          [obstacle_top(O, Top), dif(Z, Top, Gap), min_gap_mm(G), clears(Gap, G)]).
lift:rule(below_ceiling, below_ceiling(O, Z),
          [item_height(O, H), sum(Z, H, Up), ceiling(O, C), le(Up, C)]).
lift:operational(G) :- functor(G, N, A),
    memberchk(N/A, [obstacle_top/2, min_gap_mm/1, item_height/2, ceiling/2,
                    clears/2, dif/3, sum/3, le/2, lt/2, min/3, mid/3, same/2]).
lift:parameter(lift_height, continuous, chosen_lift(_, Z), Z).
lift:parameter_bounds(lift_height, chosen_lift(_, _), ctx(lowest), ctx(highest)).
lift:context_quantity(lift_height, chosen_lift(O, _), lowest, V,
                      [obstacle_top(O, T), min_gap_mm(G), sum(T, G, V)]).
lift:context_quantity(lift_height, chosen_lift(O, _), highest, V,
                      [item_height(O, H), ceiling(O, C), dif(C, H, V)]).
lift:test_definition(clears(A, B), ge(A, B)).
lift:data_approximate(obstacle_top(_, T), T).
lift:data_approximate(ceiling(_, C), C).
lift:data_approximation_bound(obstacle_top(_, T), T, B) :- lift:bound_(obstacle, B).
lift:data_approximation_bound(ceiling(_, C), C, B) :- lift:bound_(ceiling, B).
lift:influence(_, _, _, _) :- fail.
lift:clears(A, B) :- A >= B.
lift:obstacle_top(box, 100.0).
lift:min_gap_mm(5.0).
lift:item_height(box, 30.0).
lift:ceiling(box, 300.0).
lift:dif(A, B, C) :- grasper_qcalc:dif(A, B, C).
lift:sum(A, B, C) :- grasper_qcalc:sum(A, B, C).
lift:le(A, B) :- grasper_qcalc:le(A, B).
lift:lt(A, B) :- grasper_qcalc:lt(A, B).
lift:min(A, B, C) :- grasper_qcalc:min(A, B, C).
lift:mid(A, B, C) :- grasper_qcalc:mid(A, B, C).
lift:same(A, B) :- grasper_qcalc:same(A, B).

reset_ :- bounds_(2.0, 2.0).

% bounds_(+ObstacleMM, +CeilingMM): the declared error bounds (none if `none`).
bounds_(Ob, Ce) :-
    grasper_params:params_reset(lift),
    retractall(lift:bound_(_, _)),
    forall(( member(W-B, [obstacle-Ob, ceiling-Ce]), B \== none ),
           assertz(lift:bound_(W, B))).

% Both preferences, so the lift is the midpoint of its bounds (187.5 mm):
% the gap and the ceiling test both have margin 82.5 mm.
mid_lift_ :-
    forall(member(Rel-FP, [increasing-l_low, decreasing-l_high]),
           grasper_params:post_preference(lift, lift_height, Rel, FP,
                                          chosen_lift(box, _), origin(t, e, x), _)).

% Proofs of transfer(box) and the general goal named Name in them.
explain_(Name, P, GP, Just) :-
    grasper_ebg:ebg(lift, transfer(box), P, GP, _), !,
    once(gen_node_(GP, Name, Just)).

gen_node_(node(Name, G, _), Name, G).
gen_node_(node(_, _, Cs), Name, G) :- member(C, Cs), gen_node_(C, Name, G).

% checked_(+Goal): an assertion that also stops the test when it fails (a
% failed plunit assertion is reported but the test goes on), for checks the
% rest of the test relies on, e.g. that a term is bound before its parts are
% unified out and enumerated.
checked_(Goal) :- assertion(Goal), call(Goal).

% The proofs of transfer(box) and the min_gap_mm leaf of the general proof,
% which no tunable parameter influences.  Run as a setup, so a change of the
% proof's shape fails the test instead of passing it without calling tune.
gap_leaf_(P, GP, MinGap) :-
    grasper_ebg:ebg(lift, transfer(box), P, GP, _), !,
    Shape = node(transfer, _, [_, node(path_clear, _,
                 [node(clear_of_obstacle, _, [_, _, leaf(min_gap_mm(_)), _])|_])]),
    subsumes_term(Shape, GP),
    GP = node(_, _, [_, node(_, _, [node(_, _, [_, _, leaf(MinGap), _])|_])]).


test(new_theory_new_test_predicate_tunes_lift_height_up, [setup(reset_)]) :-
    explain_(clear_of_obstacle, P, GP, Just),
    tune(lift, P, GP, Just, tuning(Target, _, Tuned, _)),
    assertion(subsumes_term(clear_of_obstacle(_, _), Target)), assertion(nonvar(Just)),
    assertion(Tuned == [lift_height-increase]).

test(ceiling_test_alone_tunes_lift_height_down,
     [setup(( bounds_(2.0, 200.0), mid_lift_ ))]) :-
    % the ceiling's 82.5 mm margin lies within a 200 mm bound: plausibly
    % falsified; the lift, midway, has room to go down
    explain_(below_ceiling, P, GP, Just),
    tune(lift, P, GP, Just, tuning(_, _, Tuned, _)),
    assertion(Tuned == [lift_height-decrease]).

test(only_plausible_tests_count_low_lift, [setup(reset_)]) :-
    % initial rule: the lowest lift, so the obstacle gap has margin 0 (within
    % its 2 mm bound) and the ceiling 165 mm (far outside): the ceiling test
    % neither supports nor blocks, so PS_up of path_clear itself is proved
    explain_(path_clear, P, GP, Just),
    tune(lift, P, GP, Just, tuning(Target, Proofs, Tuned, _)),
    assertion(subsumes_term(path_clear(_, _), Target)),
    assertion(Tuned == [lift_height-increase]),
    assertion(\+ sub_term(conflict(_, _, _), Proofs)).

test(only_plausible_tests_count_high_lift, [setup(reset_)]) :-
    grasper_params:post_preference(lift, lift_height, increasing, l_low,
                                   chosen_lift(box, _), origin(t, e, x), _),
    explain_(path_clear, P, GP, Just),
    tune(lift, P, GP, Just, tuning(Target, _, Tuned, _)),
    assertion(subsumes_term(path_clear(_, _), Target)),
    assertion(Tuned == [lift_height-decrease]).

test(conflict_picks_the_test_nearest_its_boundary,
     [setup(( bounds_(100.0, 85.0), mid_lift_ ))]) :-
    % equal raw margins (82.5), both within their bounds: the lift is pulled
    % both ways and nothing else is tunable, so the most suspect test (the
    % smaller margin relative to its bound: the gap, 0.825) is tuned
    explain_(path_clear, P, GP, Just),
    tune(lift, P, GP, Just, tuning(Target, [Proof], Tuned, _)),
    assertion(subsumes_term(clears(_, _), Target)),
    assertion(Tuned == [lift_height-increase]),
    checked_(subsumes_term(proof(most_suspect(_, _), suspect_ranking(_), _), Proof)),
    Proof = proof(most_suspect(_, Most), suspect_ranking(Ranking), _),
    assertion(Most == relative_margin(82.5, 100.0, 0.825)),
    checked_(subsumes_term([clears(_, _)-relative_margin(_, _, _),
                            le(_, _)-relative_margin(_, _, _)], Ranking)),
    Ranking = [_, _-relative_margin(M2, B2, R2)],
    assertion(M2 =:= 82.5), assertion(B2 =:= 85.0),
    assertion(abs(R2 - 82.5/85) < 1.0e-9).

test(equally_suspect_tests_pulling_both_ways_tune_nothing,
     [setup(( bounds_(100.0, 90.0), mid_lift_ ))]) :-
    % 0.825 and 0.917: within 0.1 of each other, one wants the lift up, the
    % other down: the evidence does not say which, so nothing is tuned
    explain_(path_clear, P, GP, Just),
    tune(lift, P, GP, Just, Tuning),
    checked_(subsumes_term(unexplained(path_clear(_, _), [_, _], _), Tuning)),
    unexplained_summary(Tuning, Text),
    assertion(sub_string(Text, _, _, _, "pull a parameter both ways equally")).

test(suspects_ranked_by_margin_relative_to_error_bound,
     [setup(( bounds_(50.0, 100.0), mid_lift_ ))]) :-
    % equal raw margins (82.5); the gap is outside its 50 mm bound (1.65),
    % the ceiling within its 100 mm one (0.825): only the ceiling counts
    explain_(path_clear, P, GP, Just),
    tune(lift, P, GP, Just, tuning(Target, _, Tuned, _)),
    assertion(subsumes_term(path_clear(_, _), Target)),
    assertion(Tuned == [lift_height-decrease]).

test(no_test_within_its_error_bound_is_unexplained,
     [setup(( bounds_(2.0, 2.0), mid_lift_ ))]) :-
    explain_(path_clear, P, GP, Just),
    tune(lift, P, GP, Just, Tuning),
    % both tests, each with a relative margin, so the forall below is not vacuous
    checked_(subsumes_term(unexplained(path_clear(_, _),
                                       [_-relative_margin(_, _, _),
                                        _-relative_margin(_, _, _)], _), Tuning)),
    Tuning = unexplained(_, Ranking, _),
    forall(member(_-relative_margin(M, B, R), Ranking),
           ( assertion(M =:= 82.5), assertion(B =:= 2.0), assertion(R > 1) )),
    suspect_ranking_lines(Tuning, Lines),
    assertion(subsumes_term([_, _], Lines)),
    assertion(forall(member(Line, Lines), string(Line))),
    unexplained_summary(Tuning, Text),
    assertion(sub_string(Text, 0, _, _, "no test under path_clear is within its error bound")),
    assertion(sub_string(Text, _, _, _, "margin 82.5 vs bound 2")).

test(a_bound_at_the_margin_is_still_plausible,
     [setup(( bounds_(82.5, 1.0), mid_lift_ ))]) :-
    explain_(path_clear, P, GP, Just),
    tune(lift, P, GP, Just, tuning(Target, _, Tuned, _)),
    assertion(subsumes_term(path_clear(_, _), Target)),
    assertion(Tuned == [lift_height-increase]).

test(undeclared_bound_is_a_suspect_after_declared_ones,
     [setup(( bounds_(none, 2.0), mid_lift_ ))]) :-
    % the obstacle's error is unknown: the gap test cannot be ruled out (the
    % ceiling, 82.5 mm from a 2 mm bound, is)
    explain_(path_clear, P, GP, Just),
    tune(lift, P, GP, Just, tuning(Target, _, Tuned, _)),
    assertion(subsumes_term(path_clear(_, _), Target)),
    assertion(Tuned == [lift_height-increase]).

test(undeclared_bounds_both_ways_rank_after_declared_ones,
     [setup(( bounds_(none, 90.0), mid_lift_ ))]) :-
    % both plausible (unknown; 82.5 of 90): a conflict; the declared one first
    explain_(path_clear, P, GP, Just),
    tune(lift, P, GP, Just, tuning(Target, [Proof], _, _)),
    assertion(subsumes_term(le(_, _), Target)),
    checked_(subsumes_term(proof(most_suspect(_, _), suspect_ranking(_), _), Proof)),
    Proof = proof(_, suspect_ranking([_, _-Last]), _),
    assertion(subsumes_term(relative_margin(_, unknown, unknown), Last)).

test(a_parameter_at_its_bound_is_not_tuned_that_way, [setup(bounds_(2.0, 200.0))]) :-
    % the lowest lift: the ceiling test wants it lower, but it cannot go
    % lower; nothing else is tunable, and the ceiling is the only suspect
    explain_(below_ceiling, P, GP, Just),
    \+ tune(lift, P, GP, Just, tuning(_, _, [lift_height-decrease], _)).

test(nothing_tunable_fails, [setup(( reset_, gap_leaf_(P, GP, MinGap) )), fail]) :-
    tune(lift, P, GP, MinGap, _).

test(tuning_proof_uses_the_four_rule_categories, [setup(reset_)]) :-
    explain_(clear_of_obstacle, P, GP, Just),
    tune(lift, P, GP, Just, tuning(_, Proofs, _, _)),
    % a sub-term that is already a proof of category Cat (sub_term/2 alone
    % would unify the pattern with an unbound Proofs)
    forall(member(Cat, [general_qualitative_inference,
                        qualitative_predicate_definition(_),
                        approximation_definition,
                        qualitative_probability('2.2')]),
           assertion(once(( sub_term(S, Proofs),
                            subsumes_term(proof(_, Cat, _), S) )))).

:- end_tests(grasper_tune).
