/*  Tests of grasper_scene: the fact schema and test (g), malformed scenes
    are clear errors and leave the previous scene intact.  */

:- use_module(grasper).
:- use_module(scene).
:- use_module(library(plunit)).
:- use_module(library(janus), [py_call/2]).

:- begin_tests(grasper_scene).

good_ :-
    scene_assert([object(o1, [[0, 0], [40, 0], [40, 20], [0, 20]]),
                  object(o2, [100-0, 120-0, 110-15])],
                 o1, gripper(g, 10, 90, 20, 8)).


test(facts_follow_the_schema, [setup(good_)]) :-
    assertion(target(o1)),
    assertion(vertex(o1, 2, 40.0, 0.0)),
    assertion(face(o1, f4, 0.0, 20.0, 0.0, 0.0)),
    assertion(gripper_opening(g, 10.0)),
    assertion(max_gripper_opening(g, 90.0)),
    assertion(finger_parallel_width(g, 20.0)),
    assertion(gripper_perp_width(g, 8.0)),
    other_polygons(o1, Ps), assertion(Ps == [[[100.0, 0.0], [120.0, 0.0], [110.0, 15.0]]]).

test(object_shapes_stand_for_the_polygons, [setup(good_)]) :-
    object_shapes(o1, S1, O1),
    object_shapes(o2, S2, _),
    object_polygon(o2, Vs2),
    % o1's neighbours are o2 alone: its shapes and o2's vertices give one answer
    py_call('grasper.geometry':neighbour_side(O1, 20, 10, 0, 20), A),
    py_call('grasper.geometry':neighbour_side([Vs2], 20, 10, 0, 20), B),
    assertion(A == B),
    py_call(S1:polygons, P1), py_call(S2:polygons, P2),
    assertion(P1 \== P2),
    good_,
    object_shapes(o1, S1b, _),
    assertion(S1b \== S1).                 % a new scene, new references

test(scene_generation_changes_with_the_scene, [setup(good_)]) :-
    scene_generation(N0), good_, scene_generation(N1),
    assertion(N1 > N0).

% The refused scene must raise an error that Expected subsumes (nothing
% raised, or another error, fails the test) and leave the old scene intact.
bad_(Objs, Target, Gripper, Expected) :-
    good_,
    catch(scene_assert(Objs, Target, Gripper), E, true),
    assertion(nonvar(E)),
    assertion(subsumes_term(Expected, E)),
    assertion(target(o1)), assertion(object(o2)),       % old scene intact
    assertion(\+ object(o3)),
    assertion(vertex(o1, 2, 40.0, 0.0)),
    assertion(( object_shapes(o1, _, _), object_shapes(o2, _, _) )),
    assertion(\+ object_shapes(o3, _, _)).

test(too_few_vertices) :-
    bad_([object(o1, [[0, 0], [1, 0]])], o1, gripper(g, 1, 90, 20, 8),
         error(domain_error(polygon_with_3_or_more_vertices, o1), _)).

test(clockwise_polygon) :-
    bad_([object(o1, [[0, 0], [0, 10], [10, 0]])], o1, gripper(g, 1, 90, 20, 8),
         error(domain_error(simple_ccw_polygon, o1-clockwise), _)).

test(self_intersecting_polygon) :-
    bad_([object(o1, [[0, 0], [10, 10], [10, 0], [0, 10]])], o1,
         gripper(g, 1, 90, 20, 8),
         error(domain_error(simple_ccw_polygon, o1-'self-intersecting'), _)).

test(non_numeric_coordinate) :-
    bad_([object(o1, [[0, 0], [a, 0], [0, 1]])], o1, gripper(g, 1, 90, 20, 8),
         error(type_error(number, a), _)).

test(duplicate_names) :-
    Sq = [[0, 0], [1, 0], [1, 1]],
    bad_([object(o3, Sq), object(o3, Sq)], o3, gripper(g, 1, 90, 20, 8),
         error(domain_error(unique_object_names, o3), _)).

test(unknown_target) :-
    bad_([object(o3, [[0, 0], [1, 0], [1, 1]])], o9, gripper(g, 1, 90, 20, 8),
         error(existence_error(object, o9), _)).

test(opening_beyond_the_maximum) :-
    bad_([object(o3, [[0, 0], [1, 0], [1, 1]])], o3, gripper(g, 95, 90, 20, 8),
         error(domain_error(gripper_opening_within_0_and_max, 95), _)).

test(malformed_object_spec) :-
    bad_([blob], o3, gripper(g, 1, 90, 20, 8),
         error(type_error(object_spec, blob), _)).

:- end_tests(grasper_scene).
