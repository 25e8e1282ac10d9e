/*  Tests of the grasping domain theory: the paper's worked example and the
    learning scenarios of issue 3, tests (a)-(c), through the whole core
    (EBG, parameter rules, monitors, qualitative tuning, preferences).  */

:- use_module('../prolog/grasper').
:- use_module(domain).
:- use_module(library(plunit)).
:- use_module(library(lists)).

:- begin_tests(grasper_domain).


reset_ :-
    grasper_params:params_reset(grasper_domain),
    grasper_plan:plans_reset(grasper_domain).

% An isolated 12-gon, 40 x 28 mm, centred in the workspace.
ellipse_(Cx, Cy, Vs) :-
    findall([X, Y], ( between(0, 11, K), A is 2*pi*K/12 + pi/12,
                      X is Cx + 20*cos(A), Y is Cy + 14*sin(A) ), Vs).

isolated_scene_ :-
    ellipse_(330, 0, Vs),
    grasper_scene:scene_assert([object(o1, Vs)], o1, gripper(g, 10, 90, 20, 8)).

% The same piece with a neighbour 35 mm from the grasp point along the
% closing axis (the grasp closes along y on this piece).
cluttered_scene_ :-
    ellipse_(330, 0, Vs),
    grasper_scene:scene_assert(
        [ object(o1, Vs),
          object(o2, [[310, 35], [350, 35], [350, 55], [310, 55]]) ],
        o1, gripper(g, 10, 90, 20, 8)).

plan_(Id, W, Stored) :-
    grasper_plan:plan_goal(grasper_domain, grasp_object(g, o1), Id, Stored),
    grasper_plan:plan_parameter_values(Id, PVs),
    memberchk(opening_width-chosen_opening_width(_, _, _, _, _, _, _, _, _, W), PVs).

object_width_(Id, Wmin) :-
    grasper_plan:plan_parameter_values(Id, PVs),
    memberchk(opening_width-Ctx, PVs),
    grasper_params:eval_expr(grasper_domain, opening_width, Ctx, l_low, Wmin).

descend_stub_(Id, R) :-
    grasper_plan:refine_step(Id, 2, ['force(zed)'-60, 'position(zed)'-6.0],
                             trial_a, R, _).

% sub_proof_(+Proof, -Sub): Proof or a proof below it; bound nodes only, so
% an unbound Proof (or sub-proof list) yields nothing instead of matching.
sub_proof_(P, P) :- nonvar(P).
sub_proof_(P, S) :-
    nonvar(P), P = proof(_, _, Ps), is_list(Ps),
    member(P1, Ps), sub_proof_(P1, S).

% has_proof_(?Pattern, +Proof): a sub-proof of Proof is an instance of
% Pattern; Pattern's variables are then bound to its parts.
has_proof_(Pattern, P) :-
    sub_proof_(P, S), subsumes_term(Pattern, S), Pattern = S.

% checked_(+Goal): an assertion that also stops the test when it fails (a
% failed plunit assertion is reported but the test goes on), for checks the
% rest of the test relies on, e.g. that a term is bound before its parts are
% unified out and enumerated.
checked_(Goal) :- assertion(Goal), call(Goal).

% has_(+Pattern, +List): an element of the proper list List is an instance
% of Pattern (memberchk/2 would unify with an unbound list or element).
has_(Pattern, List) :-
    is_list(List), member(X, List), subsumes_term(Pattern, X), !.

% tight_guarded_(+Body): a rule body generated for the tight context of a
% context-dependent parameter (its guard compares the room with a number).
tight_guarded_(Body) :- member(le(_, B), Body), number(B), !.

% (a) -----------------------------------------------------------------------

test(initial_rule_picks_the_minimum_opening_figure_6, [setup(reset_)]) :-
    isolated_scene_,
    plan_(Id, W, Stored),
    assertion(Stored == false),
    object_width_(Id, Wmin),
    assertion(abs(W - Wmin) < 1.0e-9),
    grasper_plan:plan_record(Id, _, _, Proof, _, _),
    once(( sub_term(PNode, Proof),
           subsumes_term(pnode(opening_width, _, _, _, _), PNode) )),
    PNode = pnode(_, _, Value, _, Ants),
    assertion(Value == l_low),
    assertion(has_(leaf(gripper_opening(g, _)), Ants)),
    assertion(has_(leaf(lt(_, W)), Ants)).

test(proof_of_one_grasp_has_hundreds_of_nodes, [setup(reset_)]) :-
    isolated_scene_,
    plan_(Id, _, _),
    grasper_plan:plan_record(Id, _, _, Proof, _, _),
    grasper_ebg:proof_size(Proof, N, D),
    assertion(N >= 200), assertion(D >= 8).

test(worked_example_descend_stub_tunes_opening_width_up, [setup(reset_)]) :-
    isolated_scene_,
    plan_(Id, W0, _),
    grasper_plan:check_step(Id, 2, ['force(zed)'-60, 'position(zed)'-6.0], Ok, E),
    assertion(Ok == false), assertion(E == "force(zed) < 30"),
    descend_stub_(Id, refinement(_, Tuning, Posted)),
    Tuning = tuning(Target, Proofs, Tuned, _),
    assertion(Tuned == [opening_width-increase]),
    assertion(subsumes_term([posted(opening_width, increase, _)], Posted)),
    % only the object clearances are within their error bound (the neighbour
    % test has a metre of margin), so PS_up of the justification itself is
    % proved: no suspect ranking
    assertion(subsumes_term(no_gripper_collision(_, _, _, _, _, _, _, _, _, _), Target)),
    checked_(is_list(Proofs)),
    assertion(\+ has_(proof(most_suspect(_, _), _, _), Proofs)),
    % the closing offset (0.03 mm of room on this piece) is pulled both ways
    % by the two object clearances: a conflict, resolved by the opening
    assertion(has_(proof(conflict(closing_offset, raised_by([_]), lowered_by([_])), _,
                         [proof(resolved_by([opening_width-increase]), _, _)]), Proofs)),
    % Figure 9's structure: the test predicate, its DA quantity, and the
    % plan parameter reached through an inverse influence.
    once(( member(P0, Proofs),
           has_proof_(proof(ps_up(Target), _, _), P0),
           has_proof_(proof(pq(-, Test, Tq), approximation_definition, DA), P0) )),
    assertion(subsumes_term(le(_, _), Test)),
    assertion(once(( sub_term(D, DA), subsumes_term(da(_), D) ))),
    once(has_proof_(proof(pp(Wq, opening_width), plan_parameter, []), P0)),
    assertion(once(has_proof_(proof(q(-, Tq, Wq), _, _), P0))),
    % the preference is posted at the failure point, as an expression
    grasper_params:preference(grasper_domain, opening_width, _, increasing, FP, _),
    assertion(FP == l_low),
    grasper_plan:plan_parameter_values(Id, PVs),
    memberchk(opening_width-Ctx, PVs),
    grasper_params:eval_expr(grasper_domain, opening_width, Ctx, FP, FV),
    assertion(abs(FV - W0) < 1.0e-9).

test(regenerated_rule_has_figure_11_form_and_opens_as_wide_as_allowed,
     [setup(reset_)]) :-
    isolated_scene_,
    plan_(Id, _, _),
    descend_stub_(Id, _),
    findall(V-B, grasper_params:parameter_rule(grasper_domain, opening_width,
                                               _, _, B, V), Rules),
    % one rule opens to l_high; with context-dependent preferences it is
    % guarded by the roomy context's test and the initial rules of the tight
    % context (guarded by le(Room, Bound)), where nothing was learned, follow
    checked_(findall(B, ( member(l_high-B, Rules), \+ tight_guarded_(B) ), [Body])),
    checked_(is_list(Body)),
    assertion(has_(neighbour_gaps(_, _, _, _, _, _, _, _, _, _, _), Body)),
    assertion(has_(min(_, _, _), Body)),
    assertion(( last(Body, Last), subsumes_term(le(_, _), Last) )),
    plan_(_, W, Stored),
    assertion(Stored == true),
    assertion(abs(W - 90.0) < 1.0e-9).

% (b) -----------------------------------------------------------------------

% Preferences hold in the context they were learned in (issue 10): beside
% the neighbour the opening's room (L_high - L_low, 25 mm) is within its
% error bound, alone it is not, so "open wide" learned on the isolated piece
% does not carry over.  Both failures are therefore made beside the
% neighbour: the minimum opening first, then the widest it allows.
test(too_wide_stub_on_neighbour_posts_decreasing_preference_between_failures,
     [setup(reset_)]) :-
    cluttered_scene_,
    plan_(Id1, W1, _),
    object_width_(Id1, Wmin1),
    assertion(abs(W1 - Wmin1) < 1.0e-9),      % Figure 6: the minimum opening
    descend_stub_(Id1, refinement(_, T1, _)),
    assertion(subsumes_term(tuning(_, _, [opening_width-increase], _), T1)),
    plan_(Id2, W2, _),
    grasper_plan:plan_parameter_values(Id2, PVs),
    memberchk(opening_width-Ctx, PVs),
    grasper_params:eval_expr(grasper_domain, opening_width, Ctx, l_high, Whigh),
    assertion(abs(W2 - Whigh) < 1.0e-9),       % as wide as the neighbour allows
    assertion(Whigh < 90.0),
    grasper_plan:refine_step(Id2, 2, ['force(zed)'-60, 'position(zed)'-6.0],
                             trial_b, refinement(_, T2, _), _),
    T2 = tuning(Target2, Proofs2, Tuned2, _),
    % both moves raise the neighbour clearance (margin 0): a narrower opening
    % and the pads' centre moved away from the neighbour (the offset, 0.03 mm
    % of room on this piece); the object clearances, 12 mm from the pads,
    % beyond their 10 mm bound, block neither
    assertion(Tuned2 == [closing_offset-increase, opening_width-decrease]),
    assertion(subsumes_term(no_gripper_collision(_, _, _, _, _, _, _, _, _, _), Target2)),
    % the opening is tuned through the neighbour clearance test
    once(( member(P2, Proofs2),
           has_proof_(proof(pp(Wq, opening_width), plan_parameter, []), P2) )),
    assertion(has_proof_(proof(pq(-, no_gripper_collision_neighbours(_, _, _, _, _, _, _, _, _, _),
                                  Wq), _, _), P2)),
    assertion(\+ has_proof_(proof(pq(_, no_gripper_collision_object(_, _, _, _, _, _, _, _, _, _),
                                     _), _, _), P2)),
    grasper_params:preference_intervals(grasper_domain, opening_width, Ints),
    assertion(subsumes_term(
                  [preference(_, l_low, mid(l_low, l_high), increasing, _),
                   preference(_, mid(l_low, l_high), l_high, decreasing, _)], Ints)),
    plan_(Id3, W3, _),
    % the midpoint of its own context (the offset moved the pads' centre)
    object_width_(Id3, Wmin3),
    grasper_plan:plan_parameter_values(Id3, PVs3),
    memberchk(opening_width-Ctx3, PVs3),
    grasper_params:eval_expr(grasper_domain, opening_width, Ctx3, l_high, Whigh3),
    assertion(W3 > Wmin3 + 1.0), assertion(W3 < Whigh3 - 1.0),
    assertion(abs(W3 - (Wmin3 + Whigh3) / 2) < 1.0e-6).

% Issue 10, requirement 3: "open wide" learned on the isolated piece holds
% where it was learned (a roomy opening), not beside the neighbour, where
% the first plan opens to the minimum again; alone it still opens wide.
test(open_wide_learned_alone_does_not_hold_beside_a_neighbour,
     [setup(reset_)]) :-
    isolated_scene_,
    plan_(Id1, _, _),
    descend_stub_(Id1, refinement(_, _, [posted(opening_width, increase, PId)])),
    grasper_params:preference_where(grasper_domain, opening_width, PId, Where),
    assertion(subsumes_term(where(room, >, _), Where)),
    cluttered_scene_,
    plan_(Id2, W2, _),
    object_width_(Id2, Wmin2),
    assertion(abs(W2 - Wmin2) < 1.0e-9),
    isolated_scene_,
    plan_(_, W3, _),
    assertion(abs(W3 - 90.0) < 1.0e-9).

% Suspects (issue 9): relative margins and unexplained failures -----------

% The isolated piece with a neighbour 28 mm from the grasp point: both
% clearances of the descent are within the position error bound.
near_neighbour_scene_ :-
    ellipse_(330, 0, Vs),
    grasper_scene:scene_assert(
        [ object(o1, Vs),
          object(o2, [[310, 28], [350, 28], [350, 48], [310, 48]]) ],
        o1, gripper(g, 10, 90, 20, 8)).

position_bound_(B) :-
    grasper_domain:data_approximation_bound(
        neighbour_gaps(o, 0, 0, 0, 20, 1, 1, 0, 0, n, f), n, B).

test(position_and_angle_bounds_are_declared_beside_data_approximate) :-
    position_bound_(B),
    assertion(number(B)), assertion(B > 0),
    grasper_domain:data_approximation_bound(face_pair(o, f1, f2, a), a, BA),
    assertion(number(BA)), assertion(BA > 0),
    assertion(\+ grasper_domain:data_approximation_bound(face(o, f1, 0, 0, 1, 1), 0, _)).

test(both_ways_object_test_within_its_bound_is_the_suspect, [setup(reset_)]) :-
    near_neighbour_scene_,
    plan_(Id, _, _),
    descend_stub_(Id, refinement(TId, Tuning, Posted)),
    assertion(nonvar(TId)), assertion(TId \== none),
    Tuning = tuning(Target, [Proof], Tuned, Values),
    % the object clearance at margin 0 is raised by a wider opening and by
    % moving the pads' centre away from the neighbour (the offset, 0.03 mm of
    % room on this piece)
    assertion(Tuned == [closing_offset-increase, opening_width-increase]),
    assertion(subsumes_term([posted(opening_width, increase, _),
                             posted(closing_offset, increase, _)], Posted)),
    % the object clearance at margin 0 first, the neighbour's within its
    % bound too but further from its boundary
    checked_(subsumes_term(proof(most_suspect(_, relative_margin(_, _, _)),
                                 suspect_ranking(_), _), Proof)),
    Proof = proof(most_suspect(Target, relative_margin(M0, B0, R0)),
                  suspect_ranking(Ranking), _),
    position_bound_(B),
    assertion(M0 =:= 0), assertion(B0 =:= B), assertion(R0 =:= 0),
    checked_(is_list(Ranking)),
    % the neighbour clearance: the test le(Outer, NearGap), NearGap the gap
    % to the neighbour the plan's pads face
    grasper_plan:plan_parameter_values(Id, PVs),
    memberchk(opening_width-chosen_opening_width(_, O, X0, Y0, A, Su, Sv, S, Off, _), PVs),
    grasper_domain:neighbour_gaps(O, X0, Y0, A, 20, Su, Sv, S, Off, NearGap, _),
    assertion(NearGap < 1.0e5),
    checked_(once(( nth1(K, Ranking, le(_, QG)-relative_margin(MN, BN, RN)),
                    memberchk(QG=NG, Values), abs(NG - NearGap) < 1.0e-9 ))),
    assertion(K > 1),
    assertion(BN =:= B), assertion(MN > 0), assertion(RN > 0), assertion(RN =< 1),
    % last, the gap on the far side, with no neighbour: not plausible
    last(Ranking, _-relative_margin(_, _, RL)),
    assertion(RL > 1).

test(wide_opening_stub_without_neighbour_is_unexplained, [setup(reset_)]) :-
    % the case of issue 9: after the increase the fingers open 90 mm, no
    % neighbour in the pad band; the object clearances are far outside
    % their bound, so no test is suspect and nothing is tuned
    isolated_scene_,
    plan_(Id1, _, _),
    descend_stub_(Id1, _),
    plan_(Id2, W2, _),
    assertion(abs(W2 - 90.0) < 1.0e-9),
    findall(P, grasper_params:preference(grasper_domain, _, P, _, _, _), Prefs0),
    findall(T, grasper_plan:tuning_record(grasper_domain, T, _, _), Tunings0),
    grasper_plan:refine_step(Id2, 2, ['force(zed)'-60, 'position(zed)'-6.0],
                             trial_issue9, refinement(TId, Tuning, Posted), Notes),
    assertion(TId == none), assertion(Posted == []),
    % a non-empty ranking, so the forall below is not vacuous
    checked_(subsumes_term(unexplained(no_gripper_collision(_, _, _, _, _, _, _, _, _, _),
                                       [_|_], _), Tuning)),
    Tuning = unexplained(_, Ranking, _),
    checked_(is_list(Ranking)),
    position_bound_(B),
    forall(member(E, Ranking),
           ( checked_(subsumes_term(_-relative_margin(_, _, _), E)),
             E = _-relative_margin(M, BT, R),
             assertion(BT =:= B), assertion(M > BT), assertion(R > 1) )),
    grasper_tune:suspect_ranking_lines(Tuning, Lines),
    assertion(once(( member(L, Lines), sub_string(L, 0, _, _, "le(53,1e+06)") ))),
    Notes = [Note],
    assertion(sub_string(Note, 0, _, _,
                         "unexplained: no test under no_gripper_collision is within its error bound (closest: ")),
    findall(P, grasper_params:preference(grasper_domain, _, P, _, _, _), Prefs1),
    findall(T, grasper_plan:tuning_record(grasper_domain, T, _, _), Tunings1),
    assertion(Prefs1 == Prefs0),
    assertion(Tunings1 == Tunings0).

% (c) -----------------------------------------------------------------------

% First pair in enumeration order: f1-f3, 35 deg apart (within the 33 deg
% angle error bound of the 60 deg limit, so the face-angle test is plausibly
% falsified); f2-f4 are parallel.
wedge_scene_ :-
    grasper_scene:scene_assert([object(o1, [[310, -15], [350, -15], [350, 45],
                                            [310, 17]])],
                               o1, gripper(g, 10, 90, 20, 8)).

faces_(Id, F1-F2, Ang) :-
    grasper_plan:plan_parameter_values(Id, PVs),
    memberchk(grasp_faces-chosen_grasp_faces(_, _, F1, F2, Ang), PVs).

test(unstable_grasp_prefers_more_parallel_faces, [setup(reset_)]) :-
    wedge_scene_,
    plan_(Id, _, _),
    faces_(Id, Pair1, Ang1),
    assertion(Pair1 == f1-f3), assertion(Ang1 > 30.0),
    grasper_domain:data_approximation_bound(face_pair(o, f1, f2, a), a, BA),
    assertion(60.0 - Ang1 =< BA),
    grasper_plan:refine_step(Id, 4, ['opening_change'-6.0], trial_c,
                             refinement(_, Tuning, _), _),
    Tuning = tuning(Target, _, Tuned, _),
    assertion(subsumes_term(stable_grasp(_, _, _, _, _, _), Target)),
    assertion(Tuned == [grasp_faces-decrease]),
    grasper_params:preference(grasper_domain, grasp_faces, _, decreasing, FP, _),
    assertion(abs(FP - Ang1) < 1.0e-9),
    plan_(Id2, _, _),
    faces_(Id2, Pair2, Ang2),
    assertion(Pair2 == f2-f4), assertion(Ang2 < 1.0e-6).

test(squeeze_out_while_closing_also_prefers_more_parallel_faces,
     [setup(reset_)]) :-
    wedge_scene_,
    plan_(Id, _, _),
    faces_(Id, Pair, _),
    assertion(Pair == f1-f3),
    grasper_plan:refine_step(Id, 3, [opening-0.5], trial_close,
                             refinement(_, Tuning, _), _),
    Tuning = tuning(Target, _, Tuned, _),
    assertion(subsumes_term(stable_grasp(_, _, _, _, _, _), Target)),
    assertion(Tuned == [grasp_faces-decrease]).

% The wedge of issue 3: f1-f3 only 5.7 deg apart, 54 deg from the limit,
% far beyond the angle error bound; every test under stable_grasp is.
flat_wedge_scene_ :-
    grasper_scene:scene_assert([object(o1, [[310, -15], [350, -15], [350, 15],
                                            [310, 11]])],
                               o1, gripper(g, 10, 90, 20, 8)).

test(slipping_with_faces_far_from_the_angle_limit_is_unexplained, [setup(reset_)]) :-
    flat_wedge_scene_,
    plan_(Id, _, _),
    faces_(Id, Pair, Ang),
    assertion(Pair == f1-f3), assertion(Ang < 10.0),
    grasper_plan:refine_step(Id, 4, ['opening_change'-6.0], trial_c,
                             refinement(TId, Tuning, Posted), _),
    assertion(TId == none), assertion(Posted == []),
    assertion(subsumes_term(unexplained(stable_grasp(_, _, _, _, _, _), [_|_], _), Tuning)),
    assertion(\+ grasper_params:preference(grasper_domain, grasp_faces, _, _, _, _)).

test(hold_within_limit_is_not_a_violation, [setup(reset_), true(Ok == true)]) :-
    wedge_scene_,
    plan_(Id, _, _),
    grasper_plan:check_step(Id, 5, ['opening_change'-0.5], Ok, _).


% A bar 4 mm wide and 12 long between two bells whose edges slant across the
% pads' band: no vertex of a bell lies in the band, but the bells' edges
% cross it 5 mm beyond each of the bar's faces (f4, f10), so the pads would
% close 10 mm wide on them.  The bells' ends (f1, f7) are met squarely.
dumbbell_scene_ :-
    Vs0 = [[-12,-20],[12,-20],[12,-14],[2,-6],[2,6],[12,14],[12,20],[-12,20],
           [-12,14],[-2,6],[-2,-6],[-12,-14]],
    findall([X,Y], ( member([X0,Y], Vs0), X is X0 + 330 ), Vs),
    grasper_scene:scene_assert([object(o1, Vs)], o1, gripper(g, 10, 90, 20, 8)).

pads_meet_(F1, F2) :-
    grasper_domain:grasp_point(o1, F1, F2, X, Y),
    grasper_domain:grasp_angle(o1, F1, F2, A),
    grasper_ebg:prove(grasper_domain, pads_meet_faces(g, o1, F1, F2, X, Y, A), _).

test(pads_do_not_grasp_a_bar_between_slanted_bells, [setup(reset_)]) :-
    dumbbell_scene_,
    grasper_domain:grasp_point(o1, f4, f10, X, Y),
    grasper_domain:grasp_angle(o1, f4, f10, A),
    grasper_domain:face_protrusion(o1, f4, f10, X, Y, A, 20, P),
    assertion(abs(P - 10.0) < 1.0e-6),
    assertion(\+ pads_meet_(f4, f10)),
    assertion(pads_meet_(f1, f7)),
    % planned: another pair (the vertices of the bar pair all lie on its faces)
    grasper_plan:plan_goal(grasper_domain, grasp_object(g, o1), Id, _),
    grasper_plan:plan_parameter_values(Id, PVs),
    memberchk(grasp_faces-chosen_grasp_faces(_, _, G1, G2, _), PVs),
    assertion(G1-G2 \== f4-f10).

:- end_tests(grasper_domain).
