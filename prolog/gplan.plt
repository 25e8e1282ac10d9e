/*  Tests of grasper_gplan: compiled generalized plans choose what a full
    explanation chooses (same specific proof), refuse what it refuses, keep
    several plans in one clause, and follow re-tuned parameter rules.  */

:- use_module(grasper).
:- use_module(gplan).
:- use_module(plan).
:- use_module(bench, [bench_scene/3, bench_crowded_scene/1]).
:- use_module('../kb/domain').
:- use_module(library(plunit)).
:- use_module(library(lists), [member/2, nth1/3]).
:- use_module(library(apply), [maplist/2, foldl/4]).

% --- a theory with cases: several rules for way/2, a nondeterministic item/1
% before the case split, and a test after it -------------------------------
:- dynamic ways:parameter/4, ways:item/1, ways:light/1, ways:heavy/1,
   ways:flat/1, ways:round/1, ways:allowed/1.
ways:rule(pick, pick(X, How), [item(X), way(X, How), allowed(How)]).
ways:rule(way_lift, way(X, lift), [light(X)]).
ways:rule(way_push, way(X, push), [heavy(X), flat(X)]).
ways:rule(way_roll, way(X, roll), [round(X)]).
ways:operational(G) :-
    functor(G, N, A),
    memberchk(N/A, [item/1, light/1, heavy/1, flat/1, round/1, allowed/1]).

ways_reset_ :- plans_reset(ways), ways_scene_([]).

ways_scene_(Facts) :-
    forall(member(P, [item, light, heavy, flat, round, allowed]),
           ( functor(G, P, 1), retractall(ways:G) )),
    forall(member(F, Facts), assertz(ways:F)).

% Seeded random scenes of items a..d with random properties.
ways_random_scene_(Seed) :-
    set_random(seed(Seed)),
    findall(F, ( member(X, [a, b, c, d]), random_float < 0.6,
                 member(F, [item(X), light(X), heavy(X), flat(X), round(X)]),
                 ( F = item(_) -> true ; random_float < 0.5 ) ), Fs),
    findall(allowed(H), ( member(H, [lift, push, roll]), random_float < 0.6 ), As),
    append(Fs, As, All),
    ways_scene_(All).

full_proof_(T, Goal, P) :-
    plan_goal(T, Goal, [stored(false)], Id, false),
    plan_record(Id, _, _, P, _, _).

stored_proof_(T, Goal, P, Stored) :-
    plan_goal(T, Goal, Id, Stored),
    plan_record(Id, _, _, P, _, _).

% Same outcome: both fail, or both succeed with the same specific proof
% (the stored plans first, then the full explanation).
same_outcome_(T, Goal) :-
    copy_term(Goal, G1), copy_term(Goal, G2),
    (   stored_proof_(T, G1, PS, _)
    ->  full_proof_(T, G2, PF),
        PF =@= PS
    ;   \+ full_proof_(T, G2, _)
    ).

count_(G, N) :- aggregate_all(count, G, N).

% --- the grasping domain --------------------------------------------------
domain_reset_ :-
    grasper_params:params_reset(grasper_domain),
    plans_reset(grasper_domain).

domain_scene_(Seed, K) :-
    bench_scene(Seed, K, Objs),
    grasper_scene:scene_assert(Objs, o1, gripper(g, 10, 90, 20, 8)).

crowded_scene_ :-
    bench_crowded_scene(Objs),
    grasper_scene:scene_assert(Objs, o1, gripper(g, 10, 90, 20, 8)).

domain_same_(Goal) :-
    domain_same_(Goal, _).
domain_same_(Goal, Stored) :-
    copy_term(Goal, G1), copy_term(Goal, G2),
    (   stored_proof_(grasper_domain, G1, PS, Stored)
    ->  full_proof_(grasper_domain, G2, PF),
        PF =@= PS
    ;   Stored = refused,
        \+ full_proof_(grasper_domain, G2, _)
    ).

% The goals a compiled clause body calls (conjunctions, disjunctions,
% negations and findall/3 opened up).
body_goal_(V, _) :- var(V), !, fail.
body_goal_((A, B), G) :- !, ( body_goal_(A, G) ; body_goal_(B, G) ).
body_goal_((A ; B), G) :- !, ( body_goal_(A, G) ; body_goal_(B, G) ).
body_goal_((A -> B), G) :- !, ( body_goal_(A, G) ; body_goal_(B, G) ).
body_goal_(\+ A, G) :- !, body_goal_(A, G).
body_goal_(findall(_, A, _), G) :- !, body_goal_(A, G).
body_goal_(G, G).

direct_goal_(T, T:L) :- T:operational(L).
direct_goal_(_, param_code_(_, _, _, _)).             % in grasper_gplan
direct_goal_(_, G) :- functor(G, N, _), sub_atom(N, _, _, _, ':').
direct_goal_(_, G) :-
    functor(G, N, 2), memberchk(N, [=, is, <, >, =<, >=, memberchk]).
direct_goal_(_, true).
direct_goal_(_, !).                       % a compiled all/2 ends at its first failure

:- begin_tests(grasper_gplan).

test(cases_choose_what_the_full_explanation_chooses, [setup(ways_reset_)]) :-
    forall(between(1, 300, Seed),
           ( ways_random_scene_(Seed),
             assertion(same_outcome_(ways, pick(_, _))) )),
    count_(stored_plan(ways, _, _, _, _), N),
    assertion(N == 3),
    aggregate_all(count, ( between(301, 400, Seed), ways_random_scene_(Seed),
                           plan_goal(ways, pick(_, _), _, true) ), Reused),
    assertion(Reused > 50).

test(several_plans_are_one_clause_tried_in_the_theory_order,
     [setup(ways_reset_), true(Ids == [gplan_1, gplan_2])]) :-
    ways_scene_([item(a), heavy(a), flat(a), allowed(push)]),
    plan_goal(ways, pick(_, _), _, false),
    ways_scene_([item(a), light(a), allowed(lift)]),
    plan_goal(ways, pick(_, _), _, false),
    grasper_gplan:trie_plans_(ways, pick/2, Ids),
    aggregate_all(count, gplan_clause(ways, pick(_, _), _), 1),
    % both apply: the full explanation takes way_lift, the earlier rule
    ways_scene_([item(a), light(a), heavy(a), flat(a), allowed(lift), allowed(push)]),
    plan_goal(ways, pick(_, How), _, true),
    assertion(How == lift).

test(a_rule_no_plan_covers_is_explained_in_full, [setup(ways_reset_)]) :-
    ways_scene_([item(a), heavy(a), flat(a), allowed(push)]),
    plan_goal(ways, pick(_, _), _, false),
    ways_scene_([item(a), round(a), allowed(roll)]),
    gplan_apply(ways, pick(_, _), Outcome),
    assertion(Outcome == uncovered(way_roll)),
    plan_goal(ways, pick(_, How), _, Stored),
    assertion(How-Stored == roll-false),
    plan_goal(ways, pick(_, _), _, Again),
    assertion(Again == true).

test(an_uncovered_rule_whose_rest_fails_does_not_stop_the_plan,
     [setup(ways_reset_), true(How-Stored == push-true)]) :-
    ways_scene_([item(a), heavy(a), flat(a), allowed(push)]),
    plan_goal(ways, pick(_, _), _, false),
    % way_lift is uncovered and its body holds, but lift is not allowed
    ways_scene_([item(a), light(a), heavy(a), flat(a), allowed(push)]),
    plan_goal(ways, pick(_, How), _, Stored).

test(no_proof_is_refused_by_the_compiled_plans_alone, [setup(ways_reset_)]) :-
    ways_scene_([item(a), light(a), allowed(lift)]),
    plan_goal(ways, pick(_, _), _, false),
    ways_scene_([item(a), item(b), light(a), light(b), allowed(push)]),
    assertion(\+ gplan_apply(ways, pick(_, _), _)),
    assertion(\+ plan_goal(ways, pick(_, _), [stored(false)], _, _)).

test(a_plan_that_does_not_apply_costs_only_its_failing_step, [setup(ways_reset_)]) :-
    ways_scene_([item(a), heavy(a), flat(a), allowed(push)]),
    plan_goal(ways, pick(_, _), _, false),
    inferences_(gplan_apply(ways, pick(_, _), plan(_, _, _)), Alone),
    ways_scene_([item(a), light(a), allowed(lift)]),
    plan_goal(ways, pick(_, _), _, false),
    ways_scene_([item(a), heavy(a), flat(a), allowed(push)]),
    inferences_(gplan_apply(ways, pick(_, _), plan(_, _, _)), Both),
    assertion(Both =< Alone + 2).

test(a_stale_plan_is_dropped_when_compiled, [setup(ways_reset_)]) :-
    GP = node(pick, pick(X, H), [leaf(item(X)), node(way_fly, way(X, H), []),
                                 leaf(allowed(H))]),
    gplan_compile(ways, pick(_, _), [gone-GP], grasper_plan:conditions_view_, Rejected),
    assertion(Rejected == [gone]),
    gplan_apply(ways, pick(_, _), Outcome),
    assertion(Outcome == none).

test(stored_grasp_plans_choose_what_a_full_explanation_chooses,
     [setup(domain_reset_), cleanup(domain_reset_)]) :-
    forall(( member(K, [1, 3, 6]), between(1, 12, Seed) ),
           ( domain_scene_(Seed, K), assertion(domain_same_(grasp_object(g, o1))) )),
    count_(stored_plan(grasper_domain, _, _, _, _), N),
    assertion(N == 1).

% A room preference on the face pair makes its rule best_of/6, whose room
% goals the compiled plans compile: they must choose as the full proof does.
test(stored_plans_with_a_room_preference_choose_what_a_full_explanation_chooses,
     [setup(domain_reset_), cleanup(domain_reset_)]) :-
    forall(member(Room, [45.0, 52.0, 58.0]),
           ( grasper_params:post_preference(grasper_domain, grasp_faces, increasing,
                                            room(opening_width, Room), _, origin(t, e, x), _),
             once(( grasper_params:parameter_rule(grasper_domain, grasp_faces, _, _, [B], _),
                    B = grasper_params:best_of(_, _, _, _, _, room(_, Room, _, _)) )),
             forall(( member(K, [3, 6]), between(1, 12, Seed) ),
                    ( domain_scene_(Seed, K), assertion(domain_same_(grasp_object(g, o1))) )) )).

test(a_scene_with_no_grasp_is_refused_alike,
     [setup(domain_reset_), cleanup(domain_reset_)]) :-
    domain_scene_(1, 3), plan_goal(grasper_domain, grasp_object(g, o1), _, _),
    crowded_scene_,
    assertion(domain_same_(grasp_object(g, o1), refused)),
    assertion(\+ gplan_apply(grasper_domain, grasp_object(g, o1), _)).

test(stored_plans_follow_re_tuned_parameter_rules,
     [setup(domain_reset_), cleanup(domain_reset_)]) :-
    domain_scene_(2, 6),
    plan_goal(grasper_domain, grasp_object(g, o1), _, false),
    plan_goal(grasper_domain, grasp_object(g, o1), Id0, true),  % rules compiled
    plan_parameter_values(Id0, PVs0),
    memberchk(opening_width-chosen_opening_width(_, _, _, _, _, _, _, _, _, W0), PVs0),
    refine_step(Id0, 2, ['force(zed)'-60, 'position(zed)'-6], t1, _, _),
    forall(between(1, 8, Seed),
           ( domain_scene_(Seed, 6), assertion(domain_same_(grasp_object(g, o1))) )),
    domain_scene_(2, 6),
    plan_goal(grasper_domain, grasp_object(g, o1), Id1, Stored),
    plan_parameter_values(Id1, PVs1),
    memberchk(opening_width-chosen_opening_width(_, _, _, _, _, _, _, _, _, W1), PVs1),
    assertion(Stored == true),
    assertion(W1 > W0).

test(the_compiled_plan_calls_operational_predicates_directly,
     [setup(domain_reset_), cleanup(domain_reset_)]) :-
    domain_scene_(1, 3),
    plan_goal(grasper_domain, grasp_object(g, o1), _, _),
    gplan_clause(grasper_domain, grasp_object(_, _), (_ :- Body)),
    forall(body_goal_(Body, G), assertion(direct_goal_(grasper_domain, G))),
    assertion(( body_goal_(Body, grasper_domain:L), L = object_extents(_, _, _, _, _, _, _, _, _, _, _) )).

test(plan_records_are_kept_for_the_latest_200_plans,
     [setup(domain_reset_), cleanup(domain_reset_)]) :-
    domain_scene_(1, 1),
    findall(Id, ( between(1, 205, _),
                  plan_goal(grasper_domain, grasp_object(g, o1), Id, _) ), Ids),
    nth1(5, Ids, Gone), nth1(6, Ids, Kept), last_(Ids, Newest),
    assertion(\+ plan_record(Gone, _, _, _, _, _)),
    assertion(plan_record(Kept, _, _, _, _, _)),
    count_(plan_record(_, grasper_domain, _, _, _, _), N),
    assertion(N == 200),
    once(latest_plan(Latest)),
    assertion(Latest == Newest).

:- end_tests(grasper_gplan).

:- begin_tests(grasper_domain_memo).

% site_calls_(-N): the new site memo entries of calling object_extents/11 and
% neighbour_gaps/11 twice each at one grasp site (one py_call: they share
% grasper.geometry:grasp_site/10).
site_calls_(N) :-
    grasper_scene:scene_generation(Gen),
    aggregate_all(count, grasper_domain:site_memo_(Gen, _, _, _, _, _, _, _, _, _, _, _, _, _), N0),
    E = grasper_domain:object_extents(o1, 330, 0, 0, 20, 1, 1, 2, 1, _, _),
    G = grasper_domain:neighbour_gaps(o1, 330, 0, 0, 20, 1, 1, 2, 1, _, _),
    E, G, E, G,
    aggregate_all(count, grasper_domain:site_memo_(Gen, _, _, _, _, _, _, _, _, _, _, _, _, _), N1),
    N is N1 - N0.

side_calls_(N) :-
    grasper_scene:scene_generation(Gen),
    aggregate_all(count, grasper_domain:side_memo_(Gen, _, _, _, _, _, _, _), N0),
    G = grasper_domain:neighbour_side(o1, 330, 0, 0, 20, _, _),
    G, G,
    aggregate_all(count, grasper_domain:side_memo_(Gen, _, _, _, _, _, _, _), N1),
    N is N1 - N0.

clear_calls_(N) :-
    grasper_scene:scene_generation(Gen),
    aggregate_all(count, grasper_domain:clear_memo_(Gen, _, _, _, _, _, _, _, _, _), N0),
    G = grasper_domain:neighbour_clear_shift(o1, 330, 0, 0, 20, 1, 3.0, 10.0, _),
    G, G,
    aggregate_all(count, grasper_domain:clear_memo_(Gen, _, _, _, _, _, _, _, _, _), N1),
    N is N1 - N0.

test(grasp_site_is_computed_once_per_scene_and_arguments,
     [true(N-M-NS-NC == 1-1-1-1)]) :-
    domain_scene_(3, 3),
    site_calls_(N),
    side_calls_(NS),
    clear_calls_(NC),
    domain_scene_(3, 3),          % a new scene: computed again, old results gone
    site_calls_(M),
    grasper_scene:scene_generation(Gen),
    assertion(\+ ( grasper_domain:site_memo_(G2, _, _, _, _, _, _, _, _, _, _, _, _, _),
                   G2 \== Gen )),
    assertion(\+ ( grasper_domain:side_memo_(G3, _, _, _, _, _, _, _), G3 \== Gen )),
    assertion(\+ ( grasper_domain:clear_memo_(G4, _, _, _, _, _, _, _, _, _), G4 \== Gen )).

test(a_memoized_grasp_site_is_the_computed_one) :-
    domain_scene_(4, 3),
    grasper_scene:object_polygon(o1, Vs),
    grasper_scene:other_polygons(o1, Ps),
    py_call('grasper.geometry':grasp_site(Vs, Ps, 331, 1, 10, 20, 1, -1, 2, 1),
            -(N0, F0, NG0, FG0)),
    grasper_domain:object_extents(o1, 331, 1, 10, 20, 1, -1, 2, 1, N1, F1),
    grasper_domain:neighbour_gaps(o1, 331, 1, 10, 20, 1, -1, 2, 1, NG1, FG1),
    grasper_domain:object_extents(o1, 331, 1, 10, 20, 1, -1, 2, 1, N2, F2),
    grasper_domain:neighbour_gaps(o1, 331, 1, 10, 20, 1, -1, 2, 1, NG2, FG2),
    assertion(N0-F0-NG0-FG0 == N1-F1-NG1-FG1),
    assertion(N1-F1-NG1-FG1 == N2-F2-NG2-FG2).

test(a_memoized_neighbour_side_and_clear_shift_are_the_computed_ones) :-
    domain_scene_(4, 3),
    grasper_scene:other_polygons(o1, Ps),
    py_call('grasper.geometry':neighbour_side(Ps, 331, 1, 10, 20), Su0-Sv0),
    grasper_domain:neighbour_side(o1, 331, 1, 10, 20, Su1, Sv1),
    grasper_domain:neighbour_side(o1, 331, 1, 10, 20, Su2, Sv2),
    assertion(Su0-Sv0 == Su1-Sv1), assertion(Su1-Sv1 == Su2-Sv2),
    py_call('grasper.geometry':clear_shift(Ps, 331, 1, 10, 20, Sv0, 3.0, 10.0), V0),
    grasper_domain:neighbour_clear_shift(o1, 331, 1, 10, 20, Sv0, 3.0, 10.0, V1),
    grasper_domain:neighbour_clear_shift(o1, 331, 1, 10, 20, Sv0, 3.0, 10.0, V2),
    assertion(V0 == V1), assertion(V1 == V2).

:- end_tests(grasper_domain_memo).

inferences_(G, N) :-
    statistics(inferences, I0), once(G), statistics(inferences, I1),
    N is I1 - I0.

last_([X], X) :- !.
last_([_|T], X) :- last_(T, X).
