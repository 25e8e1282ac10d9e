/*  Tests of grasper_plan: monitored plans (Figure 7 form), checks in Prolog,
    stored generalized plans and their reuse, and bad requests.  */

:- use_module(grasper).
:- use_module(plan).
:- use_module('../kb/domain').
:- use_module(library(plunit)).

:- begin_tests(grasper_plan).

reset_ :-
    grasper_params:params_reset(grasper_domain),
    plans_reset(grasper_domain),
    findall([X, Y], ( between(0, 9, K), A is 2*pi*K/10,
                      X is 330 + 18*cos(A), Y is 12*sin(A) ), Vs),
    grasper_scene:scene_assert([object(o1, Vs)], o1, gripper(g, 10, 90, 20, 8)).

plan_(Id, Stored) :- plan_goal(grasper_domain, grasp_object(g, o1), Id, Stored).


test(operators_and_monitors_in_figure_7_form, [setup(reset_)]) :-
    plan_(Id, _),
    plan_operators(Id, Ops),
    findall(N, member(op(N, _, _), Ops), Names),
    assertion(Names == [move_to, open_to, descend, close, lift, hold]),
    nth0(2, Ops, op(descend, _, monitor(Rec, Exp, Term, Just))),
    assertion(Rec == [position(zed), force(zed)]),
    assertion(Exp == lt(force(zed), 30)),
    assertion(subsumes_term(le(position(zed), _), Term)),
    assertion(subsumes_term(no_gripper_collision(g, o1, _, _, _, _, _, _, _, _), Just)),
    nth0(4, Ops, op(lift, _, monitor(_, _, _, stable_grasp(g, o1, _, _, _, _)))).

test(expectations_are_checked_here, [setup(reset_)]) :-
    plan_(Id, _),
    check_step(Id, 2, ['force(zed)'-12, 'position(zed)'-1.0], Ok1, _),
    assertion(Ok1 == true),
    check_step(Id, 2, ['force(zed)'-61, 'position(zed)'-9.0], Ok2, _),
    assertion(Ok2 == false),
    check_step(Id, 0, [], Ok3, T3), assertion(Ok3-T3 == true-"none").

test(close_expects_the_opening_near_the_face_separation, [setup(reset_)]) :-
    plan_(Id, _),
    plan_operators(Id, Ops),
    nth0(3, Ops, op(close, _, monitor(_, near(opening, Sep, Tol), _, _))),
    Near is Sep + Tol / 2, Far is Sep + 2 * Tol,
    check_step(Id, 3, [opening-Near], Ok1, _), assertion(Ok1 == true),
    check_step(Id, 3, [opening-Far], Ok2, _), assertion(Ok2 == false).

test(second_plan_reuses_the_stored_plan_with_the_same_operators,
     [setup(reset_)]) :-
    plan_(Id1, S1), plan_(Id2, S2),
    assertion(S1-S2 == false-true),
    plan_operators(Id1, Ops1), plan_operators(Id2, Ops2),
    assertion(Ops1 == Ops2),
    aggregate_all(count, stored_plan(grasper_domain, _, _, _, _), N),
    assertion(N == 1).

test(unknown_plan, [setup(reset_), error(existence_error(plan, nope))]) :-
    check_step(nope, 2, [], _, _).

test(unknown_step, [setup(reset_), error(existence_error(step, 17))]) :-
    plan_(Id, _), check_step(Id, 17, [], _, _).

test(missing_reading, [setup(reset_), error(existence_error(reading, 'force(zed)'))]) :-
    plan_(Id, _), check_step(Id, 2, [opening-3], _, _).

test(unknown_reading_name, [setup(reset_), error(domain_error(reading_name, torque))]) :-
    plan_(Id, _), check_step(Id, 2, [torque-3], _, _).

test(refining_a_step_that_held_is_an_error,
     [setup(reset_), error(domain_error(violated_expectation, 2))]) :-
    plan_(Id, _),
    refine_step(Id, 2, ['force(zed)'-5, 'position(zed)'-1.0], t, _, _).

% The scene is made in setup/1: a setup that fails is a failed test, where
% a failure in the body would pass this [fail] test without planning.
too_wide_scene_ :-
    reset_,
    grasper_scene:scene_assert([object(o1, [[0, 0], [200, 0], [200, 150], [0, 150]])],
                               o1, gripper(g, 10, 90, 20, 8)).

test(no_grasp_when_the_piece_is_too_wide, [setup(too_wide_scene_), fail]) :-
    assertion(grasper_scene:target(o1)),
    plan_(_, _).

% --- a theory with one continuous parameter whose best value may fail a
% later test: the second pass tries its fallback values -------------------
:- dynamic fbt:lo/2, fbt:hi/2, fbt:limit/2.
fbt:rule(pick, pick(X, W), [seen(X), item(X), chosen_width(X, W), limit(X, L), le(W, L)]).
fbt:operational(G) :- functor(G, N, A), memberchk(N/A, [seen/1, item/1, lo/2, hi/2, limit/2]), !.
fbt:operational(G) :- grasper_qcalc:calculation_goal(G), !.
fbt:operational(G) :- grasper_qcalc:test_goal(G).
fbt:parameter(width, continuous, chosen_width(_X, W), W).
fbt:parameter_bounds(width, chosen_width(_, _), ctx(lo), ctx(hi)).
fbt:context_quantity(width, chosen_width(X, _), lo, V, [lo(X, V)]).
fbt:context_quantity(width, chosen_width(X, _), hi, V, [hi(X, V)]).
fbt:seen(_) :- flag(fbt_seen, N, N + 1).   % counts the searches
fbt:item(a).
fbt:lo(a, 20).
fbt:hi(a, 60).
fbt:same(A, B) :- grasper_qcalc:same(A, B).
fbt:le(A, B) :- grasper_qcalc:le(A, B).

fbt_reset_(Limit) :-
    grasper_params:params_reset(fbt), plans_reset(fbt),
    retractall(fbt:limit(_, _)), assertz(fbt:limit(a, Limit)),
    grasper_params:post_preference(fbt, width, increasing, l_low,
                                   chosen_width(a, _), origin(t, e, x), _).

fbt_width_(W, Stored) :-
    plan_goal(fbt, pick(a, W), Id, Stored),
    plan_record(Id, _, pick(a, W), _, _, _).

test(the_best_value_is_planned_when_it_passes, [setup(fbt_reset_(100))]) :-
    fbt_width_(W, _), assertion(W =:= 60).

test(a_fallback_value_is_planned_when_no_plan_has_the_best_one,
     [setup(fbt_reset_(30))]) :-
    fbt_width_(W1, S1), assertion(W1-S1 =@= 20-false),
    fbt_width_(W2, S2), assertion(W2-S2 =@= 20-true),
    assertion(\+ grasper_params:fallback).

test(no_plan_when_the_fallbacks_fail_too, [setup(fbt_reset_(10)), fail]) :-
    fbt_width_(_, _).

test(a_search_that_asked_for_no_fallback_is_not_repeated, [setup(fbt_reset_(10))]) :-
    searches_(plan_goal(fbt, pick(b, _), _, _), Refused),       % no item b
    assertion(Refused == 1),
    searches_(plan_goal(fbt, pick(a, _), _, _), Fallen),        % both passes fail
    assertion(Fallen == 2).

searches_(G, N) :-
    flag(fbt_seen, _, 0),
    assertion(\+ G),
    flag(fbt_seen, N, N).

:- end_tests(grasper_plan).
