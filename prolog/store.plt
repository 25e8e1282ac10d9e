/*  Tests of grasper_store: test (f) persistence round trip and writes that
    fail leave the old file; test (g) learned files with a syntax error or an
    unknown parameter are clear errors, kept aside, nothing lost.  */

:- use_module(grasper).
:- use_module(store).
:- use_module('../kb/domain').
:- use_module(library(plunit)).
:- use_module(library(filesex), [directory_file_path/3]).

:- begin_tests(grasper_store).

reset_ :-
    grasper_params:params_reset(grasper_domain),
    grasper_plan:plans_reset(grasper_domain).

tmp_kb_(D) :-
    tmp_file(kb, D), make_directory(D).

scene_ :-
    findall([X, Y], ( between(0, 11, K), A is 2*pi*K/12 + pi/12,
                      X is 330 + 20*cos(A), Y is 14*sin(A) ), Vs),
    grasper_scene:scene_assert([object(o1, Vs)], o1, gripper(g, 10, 90, 20, 8)).

width_(W, Stored) :-
    grasper_plan:plan_goal(grasper_domain, grasp_object(g, o1), Id, Stored),
    grasper_plan:plan_parameter_values(Id, PVs),
    memberchk(opening_width-chosen_opening_width(_, _, _, _, _, _, _, _, _, W), PVs).

learn_once_ :-
    grasper_plan:plan_goal(grasper_domain, grasp_object(g, o1), Id, _),
    grasper_plan:refine_step(Id, 2, ['force(zed)'-60, 'position(zed)'-6],
                             t1, _, _).

prefs_(N) :- aggregate_all(count, grasper_params:preference(grasper_domain, _, _, _, _, _), N).

dir_files_(D, Fs) :-
    directory_files(D, All), exclude([F]>>memberchk(F, ['.', '..']), All, Fs0),
    msort(Fs0, Fs).


test(round_trip_gives_the_same_choices, [setup(reset_)]) :-
    tmp_kb_(D), scene_, learn_once_,
    width_(W1, _),
    learned_save(grasper_domain, D, F),
    assertion(exists_file(F)),
    reset_, width_(W0, _),
    assertion(W0 < W1),                         % really back to the initial KB
    learned_load(grasper_domain, D),
    width_(W2, Stored),
    assertion(W2 =:= W1), assertion(Stored == true),
    prefs_(N), assertion(N == 1).

test(a_preference_context_survives_the_round_trip, [setup(reset_), cleanup(reset_)]) :-
    % a preference learned once (on the isolated piece), and one that holds
    % only where the opening has little room, from the same tuning
    tmp_kb_(D), scene_, learn_once_,
    grasper_params:preference(grasper_domain, opening_width, _, _, _, Origin),
    grasper_plan:plan_goal(grasper_domain, grasp_object(g, o1), Id, _),
    grasper_plan:plan_parameter_values(Id, PVs),
    memberchk(opening_width-Ctx, PVs),
    Where = where(room, =<, 40.0),
    grasper_params:post_preference(grasper_domain, opening_width, decreasing, l_high,
                                   Ctx, Origin, Where, PId),
    findall(I-W, grasper_params:preference_where(grasper_domain, opening_width, I, W), IWs0),
    assertion(memberchk(PId-Where, IWs0)),
    learned_save(grasper_domain, D, F),
    read_file_to_string(F, S, []),
    assertion(sub_string(S, _, _, _, "learned_context(opening_width")),
    reset_,
    assertion(\+ grasper_params:preference_where(grasper_domain, opening_width, _, _)),
    learned_load(grasper_domain, D),
    findall(I-W, grasper_params:preference_where(grasper_domain, opening_width, I, W), IWs),
    assertion(IWs == IWs0).

test(learned_file_is_readable_prolog_with_a_header, [setup(reset_)]) :-
    tmp_kb_(D), scene_, learn_once_,
    learned_save(grasper_domain, D, F),
    read_file_to_string(F, S, []),
    assertion(sub_string(S, 0, _, _, "%")),
    assertion(sub_string(S, _, _, _, "learned_preference(opening_width")),
    assertion(sub_string(S, _, _, _, "learned_rule(opening_width")),
    assertion(sub_string(S, _, _, _, "raise PS(no_gripper_collision)")).

test(a_most_suspect_test_is_named_with_its_values_in_the_header) :-
    grasper_store:target_text_(le('Q47', 'Q43'), ['Q43'=33.549, 'Q47'=32.6912], T1),
    assertion(T1 == "le(32.69, 33.55), the most suspect test"),
    grasper_store:target_text_(no_gripper_collision('Q1', 'Q2'), ['Q1'=1], T2),
    assertion(T2 == "no_gripper_collision").

test(a_write_that_fails_leaves_the_old_file, [setup(reset_), cleanup(reset_)]) :-
    tmp_kb_(D), scene_, learn_once_,
    learned_save(grasper_domain, D, F),
    read_file_to_string(F, Old, []),
    current_output(Blob),
    assertz(grasper_params:pref_(grasper_domain, opening_width, bad, increasing,
                                 l_low, origin(Blob, x, y))),
    catch(learned_save(grasper_domain, D, _), E, true),
    assertion(nonvar(E)),
    read_file_to_string(F, Now, []),
    assertion(Now == Old),
    dir_files_(D, Files), assertion(Files == ['learned.pl']).

test(syntax_error_in_learned_file_is_reported_with_its_line_and_kept,
     [setup(reset_)]) :-
    tmp_kb_(D), scene_, learn_once_, prefs_(N0),
    directory_file_path(D, 'learned.pl', F),
    setup_call_cleanup(open(F, write, S),
                       format(S, "learned_generation(opening_width, 1).~nlearned_order(opening_width, [a, ).~n", []),
                       close(S)),
    catch(learned_load(grasper_domain, D), E, true),
    assertion(nonvar(E)),
    assertion(subsumes_term(error(kb_error(_, 2, _), _), E)),
    prefs_(N1), assertion(N1 == N0),            % what was in memory is kept
    dir_files_(D, Files),
    assertion(\+ memberchk('learned.pl', Files)),
    assertion(( member(K, Files), sub_atom(K, 0, _, _, 'learned.pl.corrupt-') )).

test(unknown_parameter_in_learned_file_is_an_error_with_its_line,
     [setup(reset_)]) :-
    tmp_kb_(D),
    directory_file_path(D, 'learned.pl', F),
    setup_call_cleanup(open(F, write, S),
                       format(S, "learned_order(opening_width, []).~nlearned_preference(nope, p1, increasing, l_low, origin(t, e, x)).~n", []),
                       close(S)),
    catch(learned_load(grasper_domain, D), E, true),
    assertion(nonvar(E)),
    assertion(subsumes_term(error(kb_error(_, 2, _), _), E)).

test(fresh_sets_the_learned_file_aside_and_resets, [setup(reset_)]) :-
    tmp_kb_(D), scene_, learn_once_,
    learned_save(grasper_domain, D, _),
    learned_fresh(grasper_domain, D, Kept),
    assertion(exists_file(Kept)),
    prefs_(N), assertion(N == 0),
    learned_fresh(grasper_domain, D, Kept2),
    assertion(Kept2 == none).

:- end_tests(grasper_store).
