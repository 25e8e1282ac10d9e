:- module(grasper_bench,
          [ bench/2,                    % +Options, -Report
            bench_scene/3,              % +Seed, +NObjects, -Objects
            bench_crowded_scene/1,      % -Objects
            bench_ngon/7                % +Cx, +Cy, +Rx, +Ry, +RotDeg, +N, -Vertices
          ]).
:- use_module(library(option), [option/3]).
:- use_module(library(lists), [nth1/3, max_list/2, min_list/2, numlist/3]).
:- use_module(library(apply), [maplist/3]).
:- use_module(library(aggregate), [aggregate_all/3]).
:- use_module(grasper_prolog(scene), [scene_assert/3]).
:- use_module(grasper_prolog(ebg), [ebg/5, proof_size/3]).
:- use_module(grasper_prolog(plan)).
:- use_module(grasper_prolog(params), [params_reset/1]).

/** <module> A small benchmark of the reasoning core (not a timed test)

bench/2 plans grasps in seeded scenes of up to six 12-gons (the target in
the middle), each scene twice: once explained in full (EBG, as if no plan
were stored) and once by the stored generalized plan (compiled), and
reports the medians of both, in inferences (load-independent) and in
wall-clock ms; then a scene with no grasp (bench_crowded_scene/1),
refused by the stored plan and by a full search; then the tuning
after a simulated descend stub.  The parameters are the initial ones.

```
?- bench([scenes(30)], R).
```
*/

%!  bench(+Options, -Report:dict) is det.
%
%   Options: scenes(N) (default 30), objects(K) (default 6).  Report has
%   `full_inferences`, `stored_inferences` (medians: planning by a full
%   explanation and by the stored plan, each including the plan record),
%   `ebg_inferences` (median of the explanation itself, ebg/5),
%   `full_ms`, `stored_ms`, `tune_ms` (medians), `refused_ms`,
%   `refused_full_ms`, `refused_inferences`, `refused_full_inferences`
%   (the scene with no grasp, by the stored plan and by a full search),
%   `nodes_*`, `depth_max` (the full proofs), `stored_plans` and `scenes`.

bench(Options, R) :-
    option(scenes(N), Options, 30),
    option(objects(K), Options, 6),
    T = grasper_domain,
    params_reset(T), plans_reset(T),
    scene_(1, K), plan_goal(T, grasp_object(g, o1), _, _),   % stores the plan
    numlist(1, N, Seeds),
    maplist(pair_run_(T, K), Seeds, Runs),
    maplist(column_(Runs), [fi, si, ei, fm, sm, nd, dp],
            [FIs, SIs, EIs, FMs, SMs, Ns, Ds]),
    maplist(tune_run_(T, K), Seeds, Tunes),
    refused_(T, RefMs, RefI, RefFullMs, RefFullI),
    maplist(median_, [FIs, SIs, EIs, FMs, SMs, Tunes, Ns],
            [FI, SI, EI, FM, SM, TM, NM]),
    max_list(Ns, NMax), min_list(Ns, NMin), max_list(Ds, DMax),
    aggregate_all(count, stored_plan(T, _, _, _, _), NStored),
    params_reset(T), plans_reset(T),
    R = bench{scenes: N, full_inferences: FI, stored_inferences: SI,
              ebg_inferences: EI, full_ms: FM, stored_ms: SM, tune_ms: TM,
              refused_ms: RefMs, refused_inferences: RefI,
              refused_full_ms: RefFullMs, refused_full_inferences: RefFullI,
              nodes_median: NM, nodes_min: NMin, nodes_max: NMax,
              depth_max: DMax, stored_plans: NStored}.

column_(Runs, F, Col) :- maplist(field_(F), Runs, Col).

field_(F, Run, V) :- get_dict(F, Run, V).

% One scene, explained in full (stored(false): the stored plan is not
% used, and as a variant of it is stored already nothing is recompiled),
% then the same scene anew (a new scene generation: no geometry cached)
% by the stored plan; both choose the same plan.
pair_run_(T, K, Seed, r{fi: FI, si: SI, ei: EI, fm: FM, sm: SM, nd: N, dp: D}) :-
    scene_(Seed, K),
    measured_(plan_goal(T, grasp_object(g, o1), [stored(false)], Id, false), FI, FM),
    plan_record(Id, _, _, P, _, _),
    proof_size(P, N, D),
    scene_(Seed, K),
    measured_(ebg(T, grasp_object(g, o1), _, _, _), EI, _),
    scene_(Seed, K),
    measured_(plan_goal(T, grasp_object(g, o1), _, true), SI, SM).

tune_run_(T, K, Seed, Ms) :-
    scene_(Seed, K),
    plan_goal(T, grasp_object(g, o1), Id, _),
    measured_(refine_step(Id, 2, ['force(zed)'-60, 'position(zed)'-6], Seed, _, _),
              _, Ms),
    params_reset(T).

% The crowded scene: every face pair is tried, none leaves the fingers room.
refused_(T, Ms, I, FullMs, FullI) :-
    bench_crowded_scene(Refused),
    Gripper = gripper(g, 10, 90, 20, 8),
    scene_assert(Refused, o1, Gripper),
    measured_(\+ plan_goal(T, grasp_object(g, o1), _, _), I, Ms),
    scene_assert(Refused, o1, Gripper),
    measured_(\+ plan_goal(T, grasp_object(g, o1), [stored(false)], _, _), FullI, FullMs).

measured_(G, Inferences, Ms) :-
    statistics(inferences, I0), get_time(T0),
    once(G),
    get_time(T1), statistics(inferences, I1),
    Inferences is I1 - I0,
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
    bench_ngon(330, 0, Rx, Ry, Rot, 12, V1),
    K1 is K - 1,
    findall(object(Name, Vs),
            ( between(1, K1, I), I1 is I + 1, atom_concat(o, I1, Name),
              A is 2 * pi * I / K1,
              Cx is 330 + 70 * cos(A), Cy is 70 * sin(A),
              R is 30 * I,
              bench_ngon(Cx, Cy, 15, 10, R, 12, Vs) ),
            Others).

%!  bench_crowded_scene(-Objects) is det.
%
%   A scene with no grasp: o1, a 12-gon 32 mm by 24 mm at the workspace
%   centre, ringed by 16 small octagons 25 mm from its centre, so that each
%   face pair of o1 is a candidate and none leaves room for the fingers.

bench_crowded_scene([object(o1, V1)|Others]) :-
    bench_ngon(330, 0, 16, 12, 0, 12, V1),
    findall(object(Name, Vs),
            ( between(1, 16, I), I1 is I + 1, atom_concat(o, I1, Name),
              A is 2 * pi * I / 16,
              Cx is 330 + 25 * cos(A), Cy is 25 * sin(A),
              bench_ngon(Cx, Cy, 5, 5, 0, 8, Vs) ),
            Others).

%!  bench_ngon(+Cx, +Cy, +Rx, +Ry, +RotDeg, +N, -Vertices) is det.
%
%   The N-gon inscribed in an ellipse of semi-axes Rx, Ry (mm) centred at
%   (Cx, Cy), turned by RotDeg, CCW, as `[X, Y]` lists.

bench_ngon(Cx, Cy, Rx, Ry, RotDeg, N, Vs) :-
    R is RotDeg * pi / 180,
    N1 is N - 1,
    findall([X, Y], ( between(0, N1, J), T is 2 * pi * J / N + pi / N,
                      Ux is Rx * cos(T), Uy is Ry * sin(T),
                      X is Cx + Ux * cos(R) - Uy * sin(R),
                      Y is Cy + Ux * sin(R) + Uy * cos(R) ), Vs).

median_(L, M) :-
    msort(L, S), length(S, N),
    (   N mod 2 =:= 1
    ->  I is N // 2 + 1, nth1(I, S, M)
    ;   I is N // 2, J is I + 1, nth1(I, S, A), nth1(J, S, B), M is (A + B) / 2
    ).
