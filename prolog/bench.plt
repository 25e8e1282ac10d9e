/*  Tests of grasper_bench (it runs and reports sane figures; not timed).  */

:- use_module(grasper).
:- use_module(bench).
:- use_module('../kb/domain').
:- use_module(library(plunit)).

:- begin_tests(grasper_bench).

test(bench_reports_sizes_and_times) :-
    bench([scenes(2), objects(3)], R),
    assertion(R.nodes_min >= 200),
    assertion(R.full_ms > 0), assertion(R.stored_ms > 0), assertion(R.tune_ms > 0).

test(bench_scene_has_the_requested_objects) :-
    bench_scene(4, 6, Objs), length(Objs, N), assertion(N == 6).

:- end_tests(grasper_bench).
