:- module(grasper_bench,
          [ bench/2,                    % +Options, -Report
            bench_scene/3               % +Seed, +NObjects, -Objects
          ]).
:- use_module(library(option), [option/3]).
:- use_module(library(lists), [nth1/3, max_list/2, min_list/2, numlist/3]).
:- use_module(library(apply), [maplist/3]).
:- use_module(grasper_prolog(scene), [scene_assert/3]).
:- use_module(grasper_prolog(ebg), [proof_size/3]).
:- use_module(grasper_prolog(plan)).
:- use_module(grasper_prolog(params), [params_reset/1]).

/** <module> A small benchmark of the reasoning core (not a timed test)

bench/2 plans grasps in seeded random scenes of up to six 12-gons (the
target in the middle), first with full proofs, then with the stored
generalized plan, and tunes after a simulated descend stub, reporting the
median wall-clock times in ms and the proof sizes.

```
?- bench([scenes(30)], R).
```
*/

%!  bench(+Options, -Report:dict) is det.
%
%   Options: scenes(N) (default 30), objects(K) (default 6).  Report has
%   `full_ms`, `stored_ms`, `tune_ms` (medians), `nodes`, `depth` (median
%   and max of the full proofs) and `scenes`.

bench(Options, R) :-
    option(scenes(N), Options, 30),
    option(objects(K), Options, 6),
    T = grasper_domain,
    numlist(1, N, Seeds),
    maplist(full_run_(T, K), Seeds, Fulls),
    maplist(stored_run_(T, K), Seeds, Stored),
    maplist(tune_run_(T, K), Seeds, Tunes),
    maplist([F-_-_, F]>>true, Fulls, FMs),
    maplist([_-Nd-_, Nd]>>true, Fulls, Ns),
    maplist([_-_-D, D]>>true, Fulls, Ds),
    median_(FMs, FM), median_(Stored, SM), median_(Tunes, TM),
    median_(Ns, NM), max_list(Ns, NMax), min_list(Ns, NMin), max_list(Ds, DMax),
    params_reset(T), plans_reset(T),
    R = bench{scenes: N, full_ms: FM, stored_ms: SM, tune_ms: TM,
              nodes_median: NM, nodes_min: NMin, nodes_max: NMax, depth_max: DMax}.

full_run_(T, K, Seed, Ms-N-D) :-
    params_reset(T), plans_reset(T),
    scene_(Seed, K),
    timed_(plan_goal(T, grasp_object(g, o1), Id, false), Ms),
    plan_record(Id, _, _, P, _, _),
    proof_size(P, N, D).

stored_run_(T, K, Seed, Ms) :-
    scene_(Seed, K),
    timed_(plan_goal(T, grasp_object(g, o1), _, true), Ms).

tune_run_(T, K, Seed, Ms) :-
    params_reset(T), plans_reset(T),
    scene_(Seed, K),
    plan_goal(T, grasp_object(g, o1), Id, _),
    timed_(refine_step(Id, 2, ['force(zed)'-60, 'position(zed)'-6], Seed, _, _), Ms).

timed_(G, Ms) :-
    get_time(T0), once(G), get_time(T1),
    Ms is (T1 - T0) * 1000.

scene_(Seed, K) :-
    bench_scene(Seed, K, Objs),
    scene_assert(Objs, o1, gripper(g, 10, 90, 20, 8)).

%!  bench_scene(+Seed, +NObjects, -Objects) is det.
%
%   A seeded scene: o1, a 12-gon 30-50 mm by 20-34 mm at the workspace
%   centre, and NObjects-1 others on a ring 70 mm away.

bench_scene(Seed, K, [object(o1, V1)|Others]) :-
    set_random(seed(Seed)),
    Rx is 15 + random_float * 10, Ry is 10 + random_float * 7,
    Rot is random_float * 180,
    ngon_(330, 0, Rx, Ry, Rot, V1),
    K1 is K - 1,
    findall(object(Name, Vs),
            ( between(1, K1, I), I1 is I + 1, atom_concat(o, I1, Name),
              A is 2 * pi * I / K1,
              Cx is 330 + 70 * cos(A), Cy is 70 * sin(A),
              ngon_(Cx, Cy, 15, 10, 30 * I, Vs) ),
            Others).

ngon_(Cx, Cy, Rx, Ry, RotDeg, Vs) :-
    R is RotDeg * pi / 180,
    findall([X, Y], ( between(0, 11, J), T is 2 * pi * J / 12 + pi / 12,
                      Ux is Rx * cos(T), Uy is Ry * sin(T),
                      X is Cx + Ux * cos(R) - Uy * sin(R),
                      Y is Cy + Ux * sin(R) + Uy * cos(R) ), Vs).

median_(L, M) :-
    msort(L, S), length(S, N),
    (   N mod 2 =:= 1
    ->  I is N // 2 + 1, nth1(I, S, M)
    ;   I is N // 2, J is I + 1, nth1(I, S, A), nth1(J, S, B), M is (A + B) / 2
    ).
