/*  Tests of grasper_repl: readable proofs, tuning proofs, preferences.  */

:- use_module(grasper).
:- use_module(repl).
:- use_module('../kb/domain').
:- use_module(library(plunit)).

:- begin_tests(grasper_repl, [setup(learned_)]).

learned_ :-
    grasper_params:params_reset(grasper_domain),
    grasper_plan:plans_reset(grasper_domain),
    grasper_scene:scene_assert([object(o1, [[310, -12], [350, -12], [350, 12], [310, 12]])],
                               o1, gripper(g, 10, 90, 20, 8)),
    grasper_plan:plan_goal(grasper_domain, grasp_object(g, o1), Id, _),
    nb_setval(repl_plan, Id),
    grasper_plan:refine_step(Id, 2, ['force(zed)'-60, 'position(zed)'-6], t7,
                             refinement(_, Tuning, _), _),
    nb_setval(repl_tuning, Tuning).


test(proof_text_is_an_indented_tree) :-
    nb_getval(repl_plan, Id),
    grasper_plan:plan_record(Id, _, _, P, _, _),
    proof_text(P, S),
    split_string(S, "\n", "", [L1, L2|_]),
    assertion(sub_string(L1, 0, _, _, "grasp_object(g,o1)")),
    assertion(sub_string(L2, 0, 2, _, "  ")),
    assertion(sub_string(S, _, _, _, "[parameter opening_width")).

test(proof_graph_has_one_edge_less_than_nodes) :-
    nb_getval(repl_plan, Id),
    grasper_plan:plan_record(Id, _, _, P, _, _),
    proof_graph(P, Ids, Ls, Es),
    length(Ids, N), length(Ls, N), length(Es, NE),
    assertion(NE =:= N - 1),
    grasper_ebg:proof_size(P, N2, _), assertion(N == N2).

test(tuning_text_shows_ps_up_categories_and_values) :-
    nb_getval(repl_tuning, T),
    tuning_text(T, S),
    assertion(sub_string(S, 0, _, _, "PS_up(")),
    assertion(sub_string(S, _, _, _, "approximation_definition")),
    assertion(sub_string(S, _, _, _, "pp(")),
    assertion(sub_string(S, _, _, _, "tuned: [opening_width-increase]")),
    assertion(sub_string(S, _, _, _, "quantities: ")).

test(preferences_text_shows_bounds_and_origin) :-
    preferences_text(grasper_domain, opening_width, S),
    assertion(sub_string(S, _, _, _, "<l_low, l_high, increasing>")),
    assertion(sub_string(S, _, _, _, "from trial t7, violated force(zed) < 30")).

test(rules_text_is_prolog_that_reads_back) :-
    rules_text(grasper_domain, opening_width, S),
    split_string(S, "\n", "", [Comment|_]),
    assertion(sub_string(Comment, 0, _, _, "% rule ")),
    term_string(T, S),
    assertion(subsumes_term((chosen_opening_width(_, _, _, _, _, _, _, _, _, _) :- _), T)).

:- end_tests(grasper_repl).
