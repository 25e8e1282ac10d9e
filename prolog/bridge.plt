/*  Tests of grasper_bridge, the predicates grasper/kb.py calls: dicts out,
    plain lists in, ISO errors for bad input.  */

:- use_module(grasper).
:- use_module(bridge).
:- use_module(library(plunit)).

:- begin_tests(grasper_bridge, [setup(open_)]).

open_ :-
    tmp_file(kb, D), make_directory(D),
    absolute_file_name('../kb/domain.pl', Dom, [relative_to(prolog), access(read)]),
    atom_string(DA, D),
    kb_open(DA, Dom, false, _),
    kb_assert_scene([[o1, [[310, -12], [350, -12], [350, 12], [310, 12]]]], o1,
                    [g, 10, 90, 20, 8]).


test(plan_is_a_dict_for_python) :-
    kb_plan(o1, P),
    assertion(is_dict(P, py)),
    Stored = P.from_stored_plan,
    assertion(( Stored == @(true) ; Stored == @(false) )),
    assertion(P.params.face_pair == "f1-f3"),
    length(P.operators, 6),
    nth0(2, P.operators, Descend),
    assertion(Descend.monitor.expectation == "force(zed) < 30"),
    assertion(P.proof_nodes > 100),
    kb_explanation(P.plan_id, V),
    length(V.graph.ids, N), assertion(N =:= P.proof_nodes),
    assertion(sub_string(V.text, 0, _, _, "grasp_object(g,o1)")).

test(explanation_of_an_unknown_plan, [error(existence_error(plan, no_such_plan))]) :-
    kb_explanation(no_such_plan, _).

test(check_returns_a_verdict) :-
    kb_plan(o1, P),
    kb_check(P.plan_id, 2, [['force(zed)', 61.0], ['position(zed)', 7.0]], V),
    assertion(V.ok == @(false)).

test(no_grasp_is_an_existence_error_of_a_grasp,
     [error(existence_error(grasp, o1))]) :-
    kb_assert_scene([[o1, [[0, 0], [200, 0], [200, 150], [0, 150]]]], o1,
                    [g, 10, 90, 20, 8]),
    catch(kb_plan(o1, _), E, (open_, throw(E))).

test(an_object_that_is_not_a_simple_polygon_is_a_refusal_with_the_reason,
     [error(existence_error(grasp, o1),
            context(kb_assert_scene/3,
                    "o2's polygon is not a simple CCW one: self-intersecting"))]) :-
    catch(kb_assert_scene([[o1, [[310, -12], [350, -12], [350, 12], [310, 12]]],
                           [o2, [[360, -5], [380, 5], [380, -5], [360, 5]]]], o1,
                          [g, 10, 90, 20, 8]),
          E, (open_, throw(E))).

test(a_geometry_refusal_reads_as_the_reason) :-
    message_to_codes_(error(existence_error(grasp, o1),
                            context(kb_plan_chosen/2, "the geometry refused the scene: x")),
                      Text),
    assertion(Text == "No grasp exists for o1 in the current scene: the geometry refused the scene: x"),
    message_to_codes_(error(existence_error(grasp, o1), _), Plain),
    assertion(Plain == "No grasp exists for o1 in the current scene").

message_to_codes_(Term, Text) :-
    once(phrase(prolog:message(Term), Lines)),
    with_output_to(string(Text0), print_message_lines(current_output, '', Lines)),
    split_string(Text0, "", "\n", [Text]).

test(malformed_gripper_is_a_type_error, [error(type_error(gripper_spec, [g]))]) :-
    kb_assert_scene([[o1, [[0, 0], [2, 0], [2, 1]]]], o1, [g]).

test(another_domain_file_is_refused, [error(permission_error(load, domain_theory, _))]) :-
    tmp_file(dom, F0), atom_concat(F0, '.pl', F),
    setup_call_cleanup(open(F, write, S), format(S, ":- module(grasper_domain, []).~n", []), close(S)),
    tmp_file(kb, D), make_directory(D),
    kb_open(D, F, false, _).

test(quality_function_of_an_unknown_parameter,
     [error(existence_error(parameter, nope))]) :-
    kb_quality(nope, _).

test(parameters_are_the_theorys_with_their_units) :-
    kb_parameters(Ps),
    findall(N, grasper_domain:parameter(N, _, _, _), Names),
    findall(N, ( member(D, Ps), N = D.name ), Listed),
    assertion(Listed == Names),
    once(( member(W, Ps), W.name == opening_width )),
    assertion(W.unit == "mm"),
    assertion(W.kind == continuous).

test(quality_function_marks_the_value_the_plan_chose) :-
    kb_plan(o1, P),
    kb_quality(opening_width, Q),
    assertion(Q.chosen =:= P.params.opening_width_mm),
    kb_quality(grasp_faces, F),
    assertion(F.chosen =:= P.params.face_angle_deg).

:- end_tests(grasper_bridge).
