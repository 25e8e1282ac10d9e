/*  Tests of the grasping domain theory in clutter (issue 10): a conflict on
    the opening resolved by moving the pads along the faces (rule 2.2 with
    its side condition), and preferences that hold in the context they were
    learned in.  */

:- use_module('../prolog/grasper').
:- use_module(domain).
:- use_module(library(plunit)).
:- use_module(library(lists)).

:- begin_tests(grasper_clutter).

reset_ :-
    grasper_params:params_reset(grasper_domain),
    grasper_plan:plans_reset(grasper_domain).

% A 40 x 30 mm plate closing along y (faces f1, f3, 30 mm apart), and a
% neighbour 10 mm beyond its +y face whose corner reaches 2 mm into the
% pads' 20 mm band: the opening at the object's width leaves the pad 2 mm
% from it, within the sensing error of both.
clutter_scene_ :-
    grasper_scene:scene_assert(
        [ object(o1, [[310, -15], [350, -15], [350, 15], [310, 15]]),
          object(o2, [[338, 25], [378, 25], [378, 55], [338, 55]]) ],
        o1, gripper(g, 10, 90, 20, 8)).

isolated_scene_ :-
    grasper_scene:scene_assert(
        [ object(o1, [[310, -15], [350, -15], [350, 15], [310, 15]]) ],
        o1, gripper(g, 10, 90, 20, 8)).

plan_(Id, PVs) :-
    grasper_plan:plan_goal(grasper_domain, grasp_object(g, o1), Id, _),
    grasper_plan:plan_parameter_values(Id, PVs).

value_(P, PVs, V) :-
    memberchk(P-Goal, PVs),
    grasper_domain:parameter(P, _, Tmpl, Q), copy_term(Tmpl-Q, Goal-V).

descend_stub_(Id, R) :-
    grasper_plan:refine_step(Id, 2, ['force(zed)'-60, 'position(zed)'-6.0],
                             trial_c, R, _).

sub_proof_(P, P) :- nonvar(P).
sub_proof_(P, S) :-
    nonvar(P), P = proof(_, _, Ps), is_list(Ps),
    member(P1, Ps), sub_proof_(P1, S).

checked_(Goal) :- assertion(Goal), call(Goal).

test(opening_pulled_both_ways_is_resolved_by_the_shift, [setup(reset_)]) :-
    clutter_scene_,
    plan_(Id, PVs0),
    value_(grasp_shift, PVs0, S0), assertion(S0 =:= 0),
    descend_stub_(Id, refinement(_, Tuning, Posted)),
    checked_(Tuning = tuning(_, Proofs, Tuned, _)),
    assertion(Tuned == [grasp_shift-increase]),
    % the conflict is in the proof: the opening raised by the object tests,
    % lowered by the neighbour test, and what resolved it
    checked_(once(( member(P0, Proofs), sub_proof_(P0, C),
                    C = proof(conflict(opening_width, raised_by(Up), lowered_by(Down)), _, Res) ))),
    assertion(( Up \== [], Down \== [] )),
    assertion(Res = [proof(resolved_by([grasp_shift-increase]), _, _)]),
    assertion(memberchk(posted(grasp_shift, increase, _), Posted)),
    % replanned: the pads move along the faces, off the neighbour
    plan_(_, PVs1),
    value_(grasp_shift, PVs1, S1),
    assertion(S1 > 0),
    memberchk(grasp_shift-chosen_grasp_shift(_, O, _, _, X0, Y0, A, Su, Sv, _), PVs1),
    grasper_domain:neighbour_gaps(O, X0, Y0, A, 20, Su, Sv, S1, 0, NearGap, _),
    assertion(NearGap > 1.0e5).

test(the_conflict_is_in_the_tuning_text_and_graph, [setup(reset_)]) :-
    clutter_scene_,
    plan_(Id, _),
    descend_stub_(Id, refinement(_, Tuning, _)),
    grasper_repl:tuning_text(Tuning, Text),
    assertion(sub_string(Text, _, _, _, "conflict(opening_width")),
    assertion(sub_string(Text, _, _, _, "resolved_by([grasp_shift-increase])")),
    % the graph the rerun view draws (grasper_bridge:kb_refine's tuning_graph)
    grasper_repl:tuning_graph(Tuning, _, Labels, Edges),
    assertion(once(( member(L, Labels), sub_string(L, _, _, _, "conflict(opening_width") ))),
    assertion(once(( member(L2, Labels), sub_string(L2, _, _, _, "resolved_by") ))),
    assertion(Edges \== []).

test(an_isolated_stub_widens_in_its_own_context_only, [setup(reset_)]) :-
    isolated_scene_,
    plan_(Id, PVs0),
    value_(opening_width, PVs0, W0),
    descend_stub_(Id, refinement(_, tuning(_, _, Tuned, _), Posted)),
    assertion(Tuned == [opening_width-increase]),
    checked_(memberchk(posted(opening_width, increase, PId), Posted)),
    grasper_params:preference_where(grasper_domain, opening_width, PId, Where),
    assertion(Where = where(room, >, _)),          % roomy: nothing near
    plan_(_, PVs1), value_(opening_width, PVs1, W1),
    assertion(W1 > W0 + 10),                         % opens wide alone
    % beside a neighbour (a tight room) the preference does not hold: the
    % opening is the initial one there
    reset_plans_only_,
    clutter_scene_,
    plan_(_, PVs2), value_(opening_width, PVs2, W2),
    memberchk(opening_width-Ctx2, PVs2),
    grasper_params:eval_expr(grasper_domain, opening_width, Ctx2, l_low, Lo2),
    assertion(abs(W2 - Lo2) < 1.0e-6).

reset_plans_only_ :- grasper_plan:plans_reset(grasper_domain).

test(a_room_bound_comes_from_the_declared_error_bounds) :-
    % opening: the object's width and the neighbour width, each 2 x 10 mm
    grasper_params:room_bound(grasper_domain, opening_width, BW),
    assertion(BW =:= 40),
    % the offset's room is half a difference of extents: 10 / 2 mm
    grasper_params:room_bound(grasper_domain, closing_offset, BO),
    assertion(BO =:= 5),
    % the face angle's bounds are numbers: no context
    grasper_params:room_bound(grasper_domain, grasp_faces, BF),
    assertion(BF =:= 0).

test(rules_of_a_parameter_with_a_number_bound_save_and_load, [setup(reset_)]) :-
    % the shift's lower bound is the number 0: its rules' heads must keep
    % fresh variables, or the learned file would not load back
    clutter_scene_,
    plan_(Id, _),
    descend_stub_(Id, refinement(_, _, Posted)),
    checked_(memberchk(posted(grasp_shift, increase, _), Posted)),
    tmp_file(clutter_kb, Dir), make_directory(Dir),
    grasper_store:learned_save(grasper_domain, Dir, File),
    grasper_params:params_snapshot(grasper_domain, Before),
    grasper_store:learned_load(grasper_domain, Dir),
    grasper_params:params_snapshot(grasper_domain, After),
    assertion(Before =@= After),
    delete_file(File), delete_directory(Dir).


% The plate beside a long neighbour 8 mm (a pad's thickness) beyond its +y
% face.  Closing along y (faces f1, f3) the opening at the object's width
% puts the near pad flush with both: the object and the neighbour tests
% are equally suspect and pull the opening both ways, and neither the shift
% (the neighbour spans the band however far the pads move along the faces)
% nor the offset (the plate is symmetric) has room.  Closing along x (f2,
% f4) nothing is in the band.
flush_scene_ :-
    grasper_scene:scene_assert(
        [ object(o1, [[310, -15], [350, -15], [350, 15], [310, 15]]),
          object(o2, [[250, 23], [410, 23], [410, 53], [250, 53]]) ],
        o1, gripper(g, 10, 90, 20, 8)).

% The same, with neighbours flush beyond the x faces too: no roomy pair.
boxed_scene_ :-
    grasper_scene:scene_assert(
        [ object(o1, [[310, -15], [350, -15], [350, 15], [310, 15]]),
          object(o2, [[250, 23], [410, 23], [410, 53], [250, 53]]),
          object(o3, [[272, -10], [302, -10], [302, 10], [272, 10]]),
          object(o4, [[358, -10], [388, -10], [388, 10], [358, 10]]) ],
        o1, gripper(g, 10, 90, 20, 8)).

faces_(PVs, F1-F2) :- memberchk(grasp_faces-chosen_grasp_faces(_, _, F1, F2, _), PVs).

test(equally_suspect_pulls_ask_the_face_choice_for_room, [setup(reset_)]) :-
    flush_scene_,
    plan_(Id, PVs0),
    faces_(PVs0, Pair0), assertion(Pair0 == f1-f3),
    descend_stub_(Id, refinement(_, Tuning, Posted)),
    checked_(Tuning = tuning(_, Proofs, Tuned, _)),
    assertion(Tuned == [grasp_faces-room(opening_width)]),
    checked_(once(( member(P0, Proofs), sub_proof_(P0, C),
                    C = proof(conflict(opening_width, raised_by(Up), lowered_by(Down)), _, Res) ))),
    assertion(( Up \== [], Down \== [] )),
    assertion(Res = [proof(more_room(opening_width, chosen_by(grasp_faces)), _, _)]),
    checked_(memberchk(posted(grasp_faces, increase, PId), Posted)),
    grasper_params:room_preference(grasper_domain, grasp_faces, PId, opening_width, R),
    assertion(abs(R) < 0.01),                       % flush: no room at f1-f3
    grasper_repl:tuning_text(Tuning, Text),
    assertion(sub_string(Text, _, _, _, "more_room(opening_width")),
    % replanned: the roomier pair first
    plan_(_, PVs1), faces_(PVs1, Pair1),
    assertion(Pair1 == f2-f4),
    % a preference, not a rule: with no roomier pair the tight one is still planned
    reset_plans_only_,
    boxed_scene_,
    plan_(_, PVs2), faces_(PVs2, Pair2),
    assertion(Pair2 == f1-f3).

test(a_room_preference_saves_loads_and_reads, [setup(reset_)]) :-
    flush_scene_,
    plan_(Id, _),
    descend_stub_(Id, refinement(_, _, Posted)),
    checked_(memberchk(posted(grasp_faces, increase, RId), Posted)),
    % a face-angle preference posted after it keeps both
    grasper_params:preference(grasper_domain, grasp_faces, RId, _, _, Origin),
    grasper_params:post_preference(grasper_domain, grasp_faces, decreasing, 30.0,
                                   chosen_grasp_faces(g, o1, f1, f3, 0.0), Origin, none, AId),
    assertion(grasper_params:preference(grasper_domain, grasp_faces, AId, decreasing, 30.0, _)),
    assertion(grasper_params:room_preference(grasper_domain, grasp_faces, RId, opening_width, _)),
    % a larger room learned later supersedes it; a smaller one is known already
    Origin = origin(_, E, Tu),
    grasper_params:post_preference(grasper_domain, grasp_faces, increasing, room(opening_width, 5.0),
                                   chosen_grasp_faces(g, o1, f1, f3, 0.0),
                                   origin(trial(t9), E, Tu), none, RId2),
    assertion(RId2 == grasp_faces_room_t9),
    findall(I-R, grasper_params:room_preference(grasper_domain, grasp_faces, I, _, R), Rooms),
    assertion(Rooms == [grasp_faces_room_t9-5.0]),
    catch(grasper_params:post_preference(grasper_domain, grasp_faces, increasing,
                                         room(opening_width, 2.0), chosen_grasp_faces(g, o1, f1, f3, 0.0),
                                         origin(trial(t10), E, Tu), none, _),
          error(domain_error(consistent_preferences, Why), _), true),
    assertion(Why == grasp_faces-already_known(grasp_faces_room_t9)),
    tmp_file(clutter_kb, Dir), make_directory(Dir),
    grasper_store:learned_save(grasper_domain, Dir, File),
    read_file_to_string(File, Saved, []),
    assertion(sub_string(Saved, _, _, _, "nothing else resolves it: prefer grasp_faces with more room for it")),
    grasper_params:params_snapshot(grasper_domain, Before),
    grasper_store:learned_load(grasper_domain, Dir),
    grasper_params:params_snapshot(grasper_domain, After),
    assertion(Before =@= After),
    grasper_repl:preferences_text(grasper_domain, grasp_faces, PT),
    assertion(sub_string(PT, _, _, _, "prefer candidates where the room of opening_width > 5")),
    % a room preference of a continuous parameter is no learned clause
    catch(grasper_learned_check:learned_clause_check(grasper_domain,
              learned_preference(opening_width, p1, increasing, room(opening_width, 1.0),
                                 origin(trial(t1), expectation("x", []), tuning(tuning_1)))),
          error(domain_error(K, _), _), true),
    assertion(K == room_preference),
    delete_file(File), delete_directory(Dir).

:- end_tests(grasper_clutter).
