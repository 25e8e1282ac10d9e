/*  Tests of grasper_tune.  Test (d): a small domain theory `lift`, unknown to
    prolog/, with its own tunable parameter (lift_height) and its own test
    predicate (clears/2); the tuner finds the parameter and its direction.
    Also the most-suspect-test rule when one justification pulls a parameter
    both ways.  */

:- use_module(grasper).
:- use_module(tune).
:- use_module(library(plunit)).

:- begin_tests(grasper_tune).

% Carry an item over an obstacle and under a ceiling.
:- dynamic lift:ceiling/2.
lift:rule(transfer, transfer(O), [chosen_lift(O, Z), path_clear(O, Z)]).
lift:rule(path_clear, path_clear(O, Z), [clear_of_obstacle(O, Z), below_ceiling(O, Z)]).
lift:rule(clear_of_obstacle, clear_of_obstacle(O, Z),
          [obstacle_top(O, Top), dif(Z, Top, Gap), min_gap_mm(G), clears(Gap, G)]).
lift:rule(below_ceiling, below_ceiling(O, Z),
          [item_height(O, H), sum(Z, H, Up), ceiling(O, C), le(Up, C)]).
lift:operational(G) :- functor(G, N, A),
    memberchk(N/A, [obstacle_top/2, min_gap_mm/1, item_height/2, ceiling/2,
                    clears/2, dif/3, sum/3, le/2, lt/2, min/3, same/2]).
lift:parameter(lift_height, continuous, chosen_lift(_, Z), Z).
lift:parameter_bounds(lift_height, chosen_lift(_, _), ctx(lowest), ctx(highest)).
lift:context_quantity(lift_height, chosen_lift(O, _), lowest, V,
                      [obstacle_top(O, T), min_gap_mm(G), sum(T, G, V)]).
lift:context_quantity(lift_height, chosen_lift(O, _), highest, V,
                      [item_height(O, H), ceiling(O, C), dif(C, H, V)]).
lift:test_definition(clears(A, B), ge(A, B)).
lift:data_approximate(obstacle_top(_, T), T).
lift:data_approximate(ceiling(_, C), C).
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
lift:same(A, B) :- grasper_qcalc:same(A, B).

reset_ :- grasper_params:params_reset(lift).

% Proofs of transfer(box) and the general goal named Name in them.
explain_(Name, P, GP, Just) :-
    grasper_ebg:ebg(lift, transfer(box), P, GP, _), !,
    once(gen_node_(GP, Name, Just)).

gen_node_(node(Name, G, _), Name, G).
gen_node_(node(_, _, Cs), Name, G) :- member(C, Cs), gen_node_(C, Name, G).


test(new_theory_new_test_predicate_tunes_lift_height_up, [setup(reset_)]) :-
    explain_(clear_of_obstacle, P, GP, Just),
    tune(lift, P, GP, Just, tuning(Target, _, Tuned, _)),
    assertion(Target = clear_of_obstacle(_, _)), assertion(nonvar(Just)),
    assertion(Tuned == [lift_height-increase]).

test(ceiling_test_alone_tunes_lift_height_down, [setup(reset_)]) :-
    explain_(below_ceiling, P, GP, Just),
    tune(lift, P, GP, Just, tuning(_, _, Tuned, _)),
    assertion(Tuned == [lift_height-decrease]).

test(conflict_picks_the_test_nearest_its_boundary_low_lift, [setup(reset_)]) :-
    % initial rule: the lowest lift, so the obstacle gap has margin 0
    explain_(path_clear, P, GP, Just),
    tune(lift, P, GP, Just, tuning(Target, [Proof], Tuned, _)),
    assertion(Target = clears(_, _)),
    assertion(Tuned == [lift_height-increase]),
    assertion(Proof = proof(most_suspect(_, 0.0), suspect_ranking([_, _]), _)).

test(conflict_picks_the_test_nearest_its_boundary_high_lift, [setup(reset_)]) :-
    grasper_params:post_preference(lift, lift_height, increasing, l_low,
                                   chosen_lift(box, _), origin(t, e, x), _),
    explain_(path_clear, P, GP, Just),
    tune(lift, P, GP, Just, tuning(Target, _, Tuned, _)),
    assertion(Target = le(_, _)),
    assertion(Tuned == [lift_height-decrease]).

test(nothing_tunable_fails, [setup(reset_), fail]) :-
    grasper_ebg:ebg(lift, transfer(box), P, GP, _), !,
    GP = node(transfer, _, [_, node(path_clear, _, [node(_, _, [_, _, L, _])|_])]),
    L = leaf(MinGap),
    tune(lift, P, GP, MinGap, _).

test(tuning_proof_uses_the_four_rule_categories, [setup(reset_)]) :-
    explain_(clear_of_obstacle, P, GP, Just),
    tune(lift, P, GP, Just, tuning(_, Proofs, _, _)),
    forall(member(Cat, [general_qualitative_inference,
                        qualitative_predicate_definition(_),
                        approximation_definition,
                        qualitative_probability('2.2')]),
           assertion(once(sub_term(proof(_, Cat, _), Proofs)))).

:- end_tests(grasper_tune).
