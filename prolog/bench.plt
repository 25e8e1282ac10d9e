/*  Tests of grasper_bench (it runs and reports sane figures; not timed).  */

:- use_module(grasper).
:- use_module(bench).
:- use_module('../kb/domain').
:- use_module(library(plunit)).

:- begin_tests(grasper_bench).

test(bench_reports_sizes_and_times) :-
    bench([scenes(2), objects(3)], R),
    assertion(R.nodes_min >= 200),
    assertion(R.full_ms > 0), assertion(R.stored_ms > 0), assertion(R.tune_ms > 0),
    assertion(R.refused_ms > 0), assertion(R.refused_full_ms > 0),
    assertion(R.stored_plans == 1).

test(reuse_costs_fewer_inferences_than_a_full_explanation) :-
    bench([scenes(3), objects(6)], R),
    assertion(R.stored_inferences * 2 < R.full_inferences),
    assertion(R.ebg_inferences < R.full_inferences),
    assertion(R.refused_inferences < R.refused_full_inferences).

test(the_crowded_scene_has_no_grasp) :-
    bench_crowded_scene(Objs),
    grasper_scene:scene_assert(Objs, o1, gripper(g, 10, 90, 20, 8)),
    assertion(\+ grasper_ebg:ebg(grasper_domain, grasp_object(g, o1), _, _, _)).

test(bench_scene_has_the_requested_objects) :-
    bench_scene(4, 6, Objs), length(Objs, N), assertion(N == 6).

:- end_tests(grasper_bench).
