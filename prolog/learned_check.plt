/*  Tests of grasper_learned_check: the clauses a learning run writes pass;
    goals that are not the theory's own, and knowledge that does not fit
    together, are refused with a reason.  */

:- use_module(grasper).
:- use_module(learned_check).
:- use_module('../kb/domain').
:- use_module(library(plunit)).
:- use_module(library(lists), [member/2, nth1/3, select/3, append/3]).
:- use_module(library(apply), [maplist/3]).

:- begin_tests(grasper_learned_check).

reset_ :-
    grasper_params:params_reset(grasper_domain),
    grasper_plan:plans_reset(grasper_domain).

scene_ :-
    findall([X, Y], ( between(0, 11, K), A is 2*pi*K/12 + pi/12,
                      X is 330 + 20*cos(A), Y is 14*sin(A) ), Vs),
    grasper_scene:scene_assert([object(o1, Vs)], o1, gripper(g, 10, 90, 20, 8)).

% A trapezoid whose first face pair is 35 deg apart: within the angle error
% bound of the 60 deg limit, so a slip there tunes the face angle.
wedge_scene_ :-
    grasper_scene:scene_assert([object(o1, [[310, -15], [350, -15], [350, 45],
                                            [310, 17]])],
                               o1, gripper(g, 10, 90, 20, 8)).

% What a run that tuned the opening once, then the face angle once, saves.
learned_clauses_(Clauses) :-
    reset_, scene_,
    grasper_plan:plan_goal(grasper_domain, grasp_object(g, o1), Id1, _),
    grasper_plan:refine_step(Id1, 2, ['force(zed)'-60, 'position(zed)'-6],
                             t1, _, _),
    wedge_scene_,
    grasper_plan:plan_goal(grasper_domain, grasp_object(g, o1), Id2, _),
    grasper_plan:refine_step(Id2, 3, [opening-2.0], t2, _, _),
    grasper_params:params_snapshot(grasper_domain, C1),
    grasper_plan:plans_snapshot(grasper_domain, C2),
    append(C1, C2, Clauses),
    reset_.

lined_(Clauses, Lined) :-
    findall(L-C, nth1(L, Clauses, C), Lined).

check_(C) :- learned_clause_check(grasper_domain, C).

% The reason (Why) of a refused clause.
refused_(C, Kind, Why) :-
    catch(check_(C), error(domain_error(Kind, _), context(_, Why)), true),
    nonvar(Why).

rule_with_body_(Body, learned_rule(opening_width, r1, H, Body, l_high)) :-
    grasper_domain:parameter(opening_width, _, H, _).

plan_with_conditions_(Conds, learned_plan(p1, G, Conds,
                                          node(grasp_object, G, Leaves))) :-
    G = grasp_object(_, _),
    maplist(leaf_, Conds, Leaves).

leaf_(param(N, G), param(N, G)) :- !.
leaf_(G, leaf(G)).

                 /*******************************
                 *       WHAT A RUN WRITES      *
                 *******************************/

test("every clause a learning run saves passes, and they fit together",
     [ true(Problems == []) ]) :-
    learned_clauses_(Clauses),
    assertion(member(learned_rule(grasp_faces, _, _, _, _), Clauses)),
    assertion(member(learned_context(opening_width, _, where(room, _, _)), Clauses)),
    assertion(member(learned_plan(_, _, _, _), Clauses)),
    forall(member(C, Clauses), check_(C)),
    lined_(Clauses, Lined),
    findall(L-M, learned_set_problem(grasper_domain, Lined, L, M), Problems).

test("the regenerated discrete rule calls best_of of this theory, accepted") :-
    learned_clauses_(Clauses),
    member(learned_rule(grasp_faces, _, _, [grasper_params:best_of(T, _, _, _, _)], _),
           Clauses), !,
    assertion(T == grasper_domain).

                 /*******************************
                 *        GOALS THAT RUN CODE   *
                 *******************************/

test("a system: goal in a learned rule body is refused",
     [ true(sub_string(Why, _, _, _, "module-qualified")) ]) :-
    rule_with_body_([system:shell('touch /tmp/owned')], C),
    refused_(C, learned_goal, Why).

test("a module-qualified goal hidden as a plan condition is refused",
     [ true(Kind == learned_goal) ]) :-
    plan_with_conditions_([gripper(_), user:halt], C),
    refused_(C, Kind, _).

test("a module-qualified generator of all/2 is refused",
     [ true(sub_string(Why, _, _, _, "generator")) ]) :-
    rule_with_body_([all(system:shell(x), object(_))], C),
    refused_(C, learned_goal, Why).

test("a variable goal is refused", [ true(sub_string(Why, _, _, _, "variable")) ]) :-
    rule_with_body_([object(_), _], C),
    refused_(C, learned_goal, Why).

test("a predicate the theory does not define is refused",
     [ true(sub_string(Why, _, _, _, "not a predicate of the theory")) ]) :-
    rule_with_body_([shell('rm -rf /')], C),
    refused_(C, learned_goal, Why).

test("call/1, assert/1 and other built-ins are not theory predicates") :-
    forall(member(G, [call(object(_)), assertz(object(x)), halt,
                      format("~w", [x]), consult(x)]),
           ( rule_with_body_([G], C),
             assertion(refused_(C, learned_goal, _)) )).

test("best_of of another theory is refused") :-
    rule_with_body_([grasper_params:best_of(other_theory, grasp_faces, _,
                                            grasp_face_candidate(_, _, _, _, _),
                                            [0-0])], C),
    refused_(C, learned_goal, _).

test("best_of with a candidate that is not the parameter's is refused") :-
    rule_with_body_([grasper_params:best_of(grasper_domain, grasp_faces, _,
                                            object(_), [0-0])], C),
    refused_(C, learned_goal, _).

test("best_of with a room preference over theory goals is accepted") :-
    rule_with_body_([grasper_params:best_of(grasper_domain, grasp_faces, _,
                                            grasp_face_candidate(_, _, _, _, _), [0-0],
                                            room(opening_width, 3.5, [object(_), dif(1, 2, R)], R))], C),
    grasper_learned_check:learned_clause_check(grasper_domain, C).

test("best_of with a room preference hiding a foreign goal is refused") :-
    forall(member(Room, [room(opening_width, 3.5, [shell(x)], _),
                         room(grasp_faces, 3.5, [], _),
                         room(opening_width, inf, [], _),
                         room(opening_width, 3.5, [], 1.0)]),
           ( rule_with_body_([grasper_params:best_of(grasper_domain, grasp_faces, _,
                                                     grasp_face_candidate(_, _, _, _, _),
                                                     [0-0], Room)], C),
             assertion(refused_(C, learned_goal, _)) )).

test("an arithmetic expression as an argument of a test is refused",
     [ true(sub_string(Why, _, _, _, "arguments")) ]) :-
    rule_with_body_([lt(_, 2**(2**(2**100)))], C),
    refused_(C, learned_goal, Why).

test("a number beyond 1e12 or not finite is refused") :-
    Big is 10**40,
    forall(member(N, [1.0e300, Big, 1.5NaN, -1.0Inf]),
           ( rule_with_body_([le(_, N)], C),
             assertion(refused_(C, learned_goal, _)) )),
    rule_with_body_([le(_, 1.0e12)], Ok),
    check_(Ok).

test("the fallback test is accepted in a rule body, not in a plan's conditions") :-
    rule_with_body_([grasper_params:fallback, le(_, 1.0)], Ok),
    check_(Ok),
    plan_with_conditions_([gripper(_), grasper_params:fallback], C),
    refused_(C, learned_goal, _),
    rule_with_body_([grasper_params:fallback(x)], C2),
    refused_(C2, learned_goal, _).

test("param/2 belongs in plan conditions, not in rule bodies") :-
    rule_with_body_([param(opening_width, chosen_opening_width(_, _, _, _, _, _, _, _, _, _))], C),
    refused_(C, learned_goal, _).

test("an operator step that is no instance of the theory's is refused",
     [ true(sub_string(Why, _, _, _, "operator step")) ]) :-
    plan_with_conditions_([operator(descend, [z_mm=_],
                                    monitor([force(zed)], lt(force(zed), 99999),
                                            le(position(zed), _), x(_)))], C),
    refused_(C, learned_goal, Why).

test("a plan whose proof does not match its conditions is refused",
     [ true(Kind == learned_plan) ]) :-
    plan_with_conditions_([gripper(_), target(_)], learned_plan(Id, G, Cs, _)),
    refused_(learned_plan(Id, G, Cs, node(grasp_object, G, [leaf(object(_))])),
             Kind, _).

test("a rule whose head is not its parameter's goal is refused") :-
    refused_(learned_rule(opening_width, r1, chosen_opening_width(g, _, _, _, _, _, _, _, _, _),
                          [], l_high), parameter_rule_head, _).

test("an expression outside grasper_params' syntax is refused") :-
    forall(member(E, [ctx(no_such_quantity), foo(1), shell(x), _, l_low/2]),
           assertion(refused_(learned_preference(opening_width, p1, increasing, E,
                                                 origin(trial(t1), expectation("x", []),
                                                        tuning(t))),
                              parameter_expression, _))),
    check_(learned_preference(opening_width, p1, increasing,
                              mid(ctx(object_width), l_high) - 2,
                              origin(trial(t1), expectation("x", []), tuning(t)))).

test("a context is where(room, =< or >, Bound), else refused",
     [ true(sub_string(Why, _, _, _, "where(room")) ]) :-
    check_(learned_context(opening_width, p1, where(room, =<, 40.0))),
    check_(learned_context(opening_width, p1, where(room, >, 0))),
    forall(member(W, [none, where(room, <, 40.0), where(room, >, -1), where(gap, >, 1),
                      where(room, >, _), _]),
           assertion(refused_(learned_context(opening_width, p1, W),
                              preference_context, _))),
    refused_(learned_context(opening_width, p1, somewhere), preference_context, Why).

test("an undeclared parameter and an unknown kind of clause are refused") :-
    forall(member(C-K, [learned_order(no_param, [])-parameter,
                        foo(bar)-learned_clause,
                        (learned_order(opening_width, []) :- true)-learned_clause,
                        learned_generation(opening_width, -1)-generation]),
           assertion(refused_(C, K, _))).

                 /*******************************
                 *   KNOWLEDGE THAT DOES NOT FIT *
                 *******************************/

% Lined clauses of a real run with Edit applied, and their first problem.
problem_after_(Edit, Line, Message) :-
    learned_clauses_(Clauses0),
    once(call(Edit, Clauses0, Clauses)),
    lined_(Clauses, Lined),
    learned_set_problem(grasper_domain, Lined, Line, Message).

duplicate_first_pref_(Cs0, Cs) :-
    member(P, Cs0), P = learned_preference(_, _, _, _, _), !,
    append(Cs0, [P], Cs).

order_with_unknown_(Cs0, Cs) :-
    select(learned_order(opening_width, Ids), Cs0,
           learned_order(opening_width, [ghost|Ids]), Cs).

order_twice_(Cs0, Cs) :-
    select(learned_order(opening_width, [Id|Ids]), Cs0,
           learned_order(opening_width, [Id, Id|Ids]), Cs).

order_missing_(Cs0, Cs) :-
    select(learned_order(opening_width, _), Cs0, learned_order(opening_width, []), Cs).

tuning_missing_(Cs0, Cs) :-
    select(learned_tuning(_, _, _), Cs0, Cs), !.

rule_without_prefs_(Cs0, Cs) :-
    exclude_prefs_(opening_width, Cs0, Cs).

exclude_prefs_(P, Cs0, Cs) :-
    findall(C, ( member(C, Cs0),
                 \+ C = learned_preference(P, _, _, _, _),
                 \+ C = learned_context(P, _, _),
                 \+ C = learned_order(P, _) ), Cs).

% (in the same context, if it has one)
same_pref_twice_(Cs0, Cs) :-
    member(learned_preference(P, Id, R, F, O), Cs0), !,
    atom_concat(Id, '_copy', Id2),
    select(learned_order(P, Ids), Cs0, learned_order(P, Ids2), Cs1),
    append(Ids, [Id2], Ids2),
    (   memberchk(learned_context(P, Id, W), Cs0)
    ->  Ctx = [learned_context(P, Id2, W)]
    ;   Ctx = []
    ),
    append([Cs1, [learned_preference(P, Id2, R, F, O)], Ctx], Cs).

increasing_at_l_high_(Cs0, Cs) :-
    select(learned_preference(opening_width, Id, increasing, _, O), Cs0,
           learned_preference(opening_width, Id, increasing, l_high, O), Cs).

face_angle_(F, Cs0, Cs) :-
    select(learned_preference(grasp_faces, Id, R, _, O), Cs0,
           learned_preference(grasp_faces, Id, R, F, O), Cs).

faces_out_of_order_(Cs0, Cs) :-
    member(learned_preference(grasp_faces, _, _, F, O), Cs0), !,
    F2 is F - 10,
    select(learned_order(grasp_faces, Ids), Cs0,
           learned_order(grasp_faces, Ids2), Cs1),
    append(Ids, [late], Ids2),
    append(Cs1, [learned_preference(grasp_faces, late, decreasing, F2, O)], Cs).

context_of_unknown_(Cs0, Cs) :-
    append(Cs0, [learned_context(opening_width, ghost, where(room, >, 40.0))], Cs).

% The context a preference of opening_width holds in, in the clauses.
context_in_(Cs, Id, W) :-
    (   memberchk(learned_context(opening_width, Id, W0), Cs) -> W = W0 ; W = none ).

other_context_(none, where(room, >, 40.0)).
other_context_(where(room, =<, B), where(room, >, B)).
other_context_(where(room, >, B), where(room, =<, B)).

context_twice_(Cs0, Cs) :-
    member(learned_preference(opening_width, Id, _, _, _), Cs0), !,
    context_in_(Cs0, Id, W),
    other_context_(W, W2),
    append(Cs0, [learned_context(opening_width, Id, W2)], Cs1),
    (   W == none
    ->  other_context_(W2, W3), append(Cs1, [learned_context(opening_width, Id, W3)], Cs)
    ;   Cs = Cs1
    ).

% The same preference, but in the other context: no duplicate.
same_pref_other_context_(Cs0, Cs) :-
    member(learned_preference(opening_width, Id, R, F, O), Cs0), !,
    context_in_(Cs0, Id, W),
    other_context_(W, W2),
    atom_concat(Id, '_other', Id2),
    select(learned_order(opening_width, Ids), Cs0, learned_order(opening_width, Ids2), Cs1),
    append(Ids, [Id2], Ids2),
    (   W == none
    ->  other_context_(W2, W1), Cs2 = [learned_context(opening_width, Id, W1)|Cs1]
    ;   Cs2 = Cs1
    ),
    append(Cs2, [learned_preference(opening_width, Id2, R, F, O),
                 learned_context(opening_width, Id2, W2)], Cs).

test("a context naming no preference of its parameter is a problem",
     [ true(sub_string(M, _, _, _, "ghost")) ]) :-
    problem_after_(context_of_unknown_, _, M).

test("a preference with two contexts is a problem",
     [ true(sub_string(M, _, _, _, "used twice")) ]) :-
    problem_after_(context_twice_, _, M).

test("the same preference in two contexts is not a duplicate",
     [ true(Problems == []) ]) :-
    learned_clauses_(Cs0),
    once(same_pref_other_context_(Cs0, Cs)),
    lined_(Cs, Lined),
    findall(L-M, learned_set_problem(grasper_domain, Lined, L, M), Problems).

test("a preference id used twice is a problem at the second line",
     [ true(sub_string(M, _, _, _, "used twice")) ]) :-
    problem_after_(duplicate_first_pref_, _, M).

test("an order naming an unknown id is a problem",
     [ true(sub_string(M, _, _, _, "ghost")) ]) :-
    problem_after_(order_with_unknown_, _, M).

test("an order naming an id twice is a problem",
     [ true(sub_string(M, _, _, _, "twice")) ]) :-
    problem_after_(order_twice_, _, M).

test("a preference in no order is a problem",
     [ true(sub_string(M, _, _, _, "in no learned_order")) ]) :-
    problem_after_(order_missing_, _, M).

test("a preference naming a tuning the file lacks is a problem",
     [ true(sub_string(M, _, _, _, "does not hold")) ]) :-
    problem_after_(tuning_missing_, _, M).

test("regenerated rules without preferences are a problem",
     [ true(sub_string(M, _, _, _, "without any preference")) ]) :-
    problem_after_(rule_without_prefs_, _, M).

test("the same preference twice is a problem",
     [ true(sub_string(M, _, _, _, "the same")) ]) :-
    problem_after_(same_pref_twice_, _, M).

test("an increasing preference at l_high is empty, a problem",
     [ true(sub_string(M, _, _, _, "empty")) ]) :-
    problem_after_(increasing_at_l_high_, _, M).

test("a face angle outside 0..90 is a problem",
     [ true(sub_string(M, _, _, _, "outside the bounds")) ]) :-
    problem_after_(face_angle_(120), _, M).

test("discrete preferences out of grasper_params' order are a problem",
     [ true(sub_string(M, _, _, _, "after a preference")) ]) :-
    problem_after_(faces_out_of_order_, _, M).

test("the line of the problem is the line of the clause at fault",
     [ true(Line == N) ]) :-
    learned_clauses_(Cs0),
    duplicate_first_pref_(Cs0, Cs),
    length(Cs, N),
    lined_(Cs, Lined),
    learned_set_problem(grasper_domain, Lined, Line, _).

:- end_tests(grasper_learned_check).
