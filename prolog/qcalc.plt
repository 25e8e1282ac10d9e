/*  Tests of grasper_qcalc: calculations, tests and their qualitative
    definitions.  */

:- use_module(qcalc).
:- use_module(library(plunit)).

:- begin_tests(grasper_qcalc).


test(calculations_compute) :-
    sum(1, 2, A), dif(5, 2, B), times(2, 3, C), min(4, 2, D), max(4, 2, E),
    half(9, F), neg(3, G), mid(2, 6, H), same(7, I),
    assertion([A, B, C, D, E, F, G, H, I] == [3, 3, 6, 2, 4, 4.5, -3, 4, 7]).

test(tests_fail_for_some_inputs) :-
    assertion(lt(1, 2)), assertion(\+ lt(2, 2)), assertion(le(2, 2)),
    assertion(\+ gt(1, 2)), assertion(ge(2, 2)).

test(dif_is_positive_in_its_first_and_inverse_in_its_second,
     [all(I-S == [a-(+), b-(-)])]) :-
    calc_influence(dif(a, b, c), c, I, S).

test(times_by_a_constant_has_its_sign, [all(S == [-])]) :-
    calc_influence(times(x, -2, y), y, x, S).

test(times_of_two_quantities_has_no_sign, [fail]) :-
    calc_influence(times(x, z, y), y, x, _).

test(constants_are_not_quantities, [all(I == [x])]) :-
    calc_influence(sum(x, 3, y), y, I, _).

test(tests_in_normal_form) :-
    test_sides(ge(a, b), S, B), assertion(S-B == b-a),
    test_margin(le(3, 5), M1), assertion(M1 =:= 2),
    test_margin(gt(3, 5), M2), assertion(M2 =:= -2).

:- end_tests(grasper_qcalc).
