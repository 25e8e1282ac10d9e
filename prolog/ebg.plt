/*  Tests of grasper_ebg: test (e), the textbook EBG examples (Mitchell,
    Keller & Kedar-Cabelli 1986: safe-to-stack and cup), pinned up to
    variable renaming, and coverage beyond the training example.  */

:- use_module(grasper).
:- use_module(ebg).
:- use_module(library(plunit)).

:- begin_tests(grasper_ebg).

% --- safe-to-stack ---------------------------------------------------------
:- dynamic sts:parameter/4.
:- discontiguous sts:is_a/2, sts:volume/2, sts:density/2.
sts:rule(safe_to_stack, safe_to_stack(X, Y), [lighter(X, Y)]).
sts:rule(lighter, lighter(X, Y), [weight(X, W1), weight(Y, W2), lt(W1, W2)]).
sts:rule(weight_from_volume, weight(X, W), [volume(X, V), density(X, D), times(V, D, W)]).
sts:rule(weight_of_endtable, weight(X, 5), [is_a(X, endtable)]).
sts:operational(G) :- functor(G, N, A), memberchk(N/A, [volume/2, density/2, is_a/2, times/3, lt/2]).
sts:times(A, B, C) :- C is A * B.
sts:lt(A, B) :- A < B.
sts:on(obj1, obj2).
sts:is_a(obj1, box).
sts:is_a(obj2, endtable).
sts:color(obj1, red).
sts:volume(obj1, 1).
sts:density(obj1, 0.1).
sts:is_a(obj4, endtable).
sts:volume(obj3, 2).
sts:density(obj3, 1.5).

% --- cup -------------------------------------------------------------------
:- dynamic cup:parameter/4.
:- discontiguous cup:small/1, cup:part_of/2, cup:handle/1, cup:bottom/1,
   cup:flat/1, cup:concavity/1, cup:upward_pointing/1.
cup:rule(cup, cup(X), [liftable(X), stable(X), open_vessel(X)]).
cup:rule(liftable, liftable(X), [light(X), part_of(Y, X), handle(Y)]).
cup:rule(stable, stable(X), [part_of(Y, X), bottom(Y), flat(Y)]).
cup:rule(open_vessel, open_vessel(X), [part_of(Y, X), concavity(Y), upward_pointing(Y)]).
cup:rule(light, light(X), [small(X)]).
cup:operational(G) :- functor(G, N, A), memberchk(N/A, [small/1, part_of/2, handle/1, bottom/1, flat/1, concavity/1, upward_pointing/1]).
cup:small(obj1).
cup:color(obj1, red).
cup:part_of(handle1, obj1).
cup:handle(handle1).
cup:part_of(bottom1, obj1).
cup:bottom(bottom1).
cup:flat(bottom1).
cup:part_of(conc1, obj1).
cup:concavity(conc1).
cup:upward_pointing(conc1).
cup:small(mug2).
cup:part_of(h2, mug2).
cup:handle(h2).
cup:part_of(b2, mug2).
cup:bottom(b2).
cup:flat(b2).
cup:part_of(c2, mug2).
cup:concavity(c2).
cup:upward_pointing(c2).

holds_all_(_, []).
holds_all_(T, [C|Cs]) :- call(T:C), holds_all_(T, Cs).

learned_rule_(T, Goal, (G :- Conds)) :-
    ebg(T, Goal, _, GP, Conds), !,
    proof_goal(GP, G).


test(safe_to_stack_gives_the_textbook_rule) :-
    learned_rule_(sts, safe_to_stack(obj1, obj2), R),
    assertion(R =@= (safe_to_stack(X, Y) :-
                        [volume(X, V), density(X, D), times(V, D, W),
                         is_a(Y, endtable), lt(W, 5)])).

test(safe_to_stack_rule_covers_another_pair) :-
    learned_rule_(sts, safe_to_stack(obj1, obj2), (G :- Conds)),
    G = safe_to_stack(obj3, obj4),
    once(holds_all_(sts, Conds)).

test(cup_gives_the_textbook_rule) :-
    learned_rule_(cup, cup(obj1), R),
    assertion(R =@= (cup(X) :- [small(X), part_of(H, X), handle(H),
                                part_of(B, X), bottom(B), flat(B),
                                part_of(C, X), concavity(C),
                                upward_pointing(C)])).

test(cup_rule_covers_a_new_mug_and_ignores_colour) :-
    learned_rule_(cup, cup(obj1), (G :- Conds)),
    \+ ( sub_term(S, Conds), compound(S), S = color(_, _) ),
    G = cup(mug2),
    once(holds_all_(cup, Conds)).

test(specific_and_general_proofs_have_the_same_shape) :-
    ebg(cup, cup(obj1), P, GP, _), !,
    proof_size(P, N, D), proof_size(GP, N2, D2),
    assertion(N == N2), assertion(D == D2),
    assertion(N == 14), assertion(D == 4).

test(unprovable_goal_fails, [fail]) :-
    ebg(cup, cup(handle1), _, _, _).

test(generalize_goal_replaces_every_argument) :-
    generalize_goal(f(a, g(b), 3), G),
    assertion(G =@= f(_, _, _)).

:- end_tests(grasper_ebg).
