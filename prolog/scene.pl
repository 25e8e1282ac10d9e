:- module(grasper_scene,
          [ % Changing the scene
            scene_assert/3,             % +Objects, +Target, +Gripper
            scene_clear/0,
            % Scene facts (read by the domain theory)
            object/1,                   % ?Object
            vertex/4,                   % ?Object, ?Index, ?Xmm, ?Ymm
            face/6,                     % ?Object, ?Face, ?X1, ?Y1, ?X2, ?Y2
            target/1,                   % ?Object
            gripper/1,                  % ?Gripper
            gripper_opening/2,          % ?Gripper, ?OpeningMM
            max_gripper_opening/2,      % ?Gripper, ?MaxOpeningMM
            finger_parallel_width/2,    % ?Gripper, ?PadWidthMM
            gripper_perp_width/2,       % ?Gripper, ?PadThicknessMM
            % Derived views
            object_polygon/2,           % +Object, -Vertices
            other_polygons/2,           % +Object, -ListOfVertices
            object_shapes/3,            % +Object, -Shape, -OtherShapes
            scene_generation/1          % -N
          ]).
:- use_module(library(error),
              [must_be/2, domain_error/2, existence_error/2, type_error/2]).
:- use_module(library(apply), [maplist/2, maplist/3, maplist/4, foldl/4]).
:- use_module(library(lists), [member/2]).
:- use_module(library(janus), [py_call/2]).

:- dynamic
    object/1,                           % Object
    vertex/4,                           % Object, Index, Xmm, Ymm
    face/6,                             % Object, Face, X1, Y1, X2, Y2
    target/1,                           % Object
    gripper/1,                          % Gripper
    gripper_opening/2,                  % Gripper, OpeningMM
    max_gripper_opening/2,              % Gripper, MaxOpeningMM
    finger_parallel_width/2,            % Gripper, PadWidthMM
    gripper_perp_width/2,               % Gripper, PadThicknessMM
    shapes_/3,                          % Object, Shape, OtherShapes (Python references)
    face_name_memo_/2,                  % I, FaceName
    generation_/1.                      % N: bumped on every scene change

/** <module> Scene facts: the planner's model of the initial situation

The perceived objects (n-gons, millimetres, table frame, CCW) and the gripper,
as facts the domain theory reads.  The schema:

  - object(O): O is an approximated object (`o1`, `o2`, ...).
  - vertex(O, I, X, Y): vertex I (1..n, CCW) of O at (X, Y) mm.  External
    data approximations (paper section 2.1).
  - face(O, F, X1, Y1, X2, Y2): face F (`f1`..`fn`) of O runs from vertex I
    to vertex I+1 (cyclic), F = fI.
  - target(O): the object to grasp.
  - gripper(G), gripper_opening(G, mm) (current, per trial),
    max_gripper_opening(G, mm), finger_parallel_width(G, mm) (pad extent
    along the grasped face), gripper_perp_width(G, mm) (pad thickness along
    the closing axis).

scene_assert/3 validates everything before it changes anything, so a
malformed scene leaves the previous one intact.

```
?- scene_assert([object(o1, [[0,0],[40,0],[40,20],[0,20]])], o1,
                gripper(g, 10, 90, 20, 8)),
   face(o1, f2, X1, Y1, X2, Y2).
X1 = 40, Y1 = 0, X2 = 40, Y2 = 20.
```
*/

generation_(0).

%!  scene_assert(+Objects:list, +Target:atom, +Gripper) is det.
%
%   Replace the scene.  Objects is a list of `object(Name, Vertices)` with
%   Vertices a list of `[X, Y]` (or `X-Y`) pairs in mm, CCW, at least three;
%   Gripper is `gripper(Name, OpeningMM, MaxOpeningMM, ParallelWidthMM,
%   PerpWidthMM)`.
%
%   @error type_error(list, Objects), type_error(object_spec, Spec),
%          type_error(number, V) for malformed input.
%   @error domain_error(polygon_with_3_or_more_vertices, O),
%          domain_error(simple_ccw_polygon, O-Problem),
%          domain_error(unique_object_names, O),
%          domain_error(gripper_opening_within_0_and_max, Opening).
%   @error existence_error(object, Target) if Target is not among Objects.

scene_assert(Objects, Target, Gripper) :-
    must_be(list, Objects),
    maplist(object_spec_, Objects, Specs),
    unique_names_(Specs),
    must_be(atom, Target),
    (   memberchk(Target-_, Specs) -> true ; existence_error(object, Target) ),
    gripper_spec_(Gripper, GSpec),
    findall(Pts, member(_-Pts, Specs), AllPts),
    py_call('grasper.geometry':scene_shapes(AllPts), Shapes),
    scene_clear,
    maplist(assert_object_, Specs),
    maplist(assert_shapes_, Specs, Shapes),
    assertz(target(Target)),
    assert_gripper_(GSpec).

%!  scene_clear is det.
%
%   Remove every scene fact.

scene_clear :-
    retractall(object(_)), retractall(vertex(_, _, _, _)),
    retractall(face(_, _, _, _, _, _)), retractall(target(_)),
    retractall(gripper(_)), retractall(gripper_opening(_, _)),
    retractall(max_gripper_opening(_, _)),
    retractall(finger_parallel_width(_, _)),
    retractall(gripper_perp_width(_, _)),
    retractall(shapes_(_, _, _)),
    retract(generation_(N)), N1 is N + 1, assertz(generation_(N1)).

%!  scene_generation(-N:integer) is det.
%
%   N changes whenever the scene does (for caches keyed on the scene).

scene_generation(N) :- generation_(N).

%!  object_polygon(+Object, -Vertices:list) is semidet.
%
%   Vertices of Object as `[X, Y]` lists in CCW order.

object_polygon(O, Vs) :-
    object(O),
    findall([X, Y], vertex(O, _, X, Y), Vs).

%!  object_shapes(+Object, -Shape, -OtherShapes) is semidet.
%
%   Shape and OtherShapes are Python references (grasper.geometry:Shapes)
%   to Object's polygon and to those of every other object, checked once
%   when the scene was asserted: the geometry foreign predicates take them
%   in place of object_polygon/2's and other_polygons/2's vertex lists,
%   so a plan's calls neither convert nor check the polygons again.

object_shapes(O, S, Os) :-
    shapes_(O, S, Os).

%!  other_polygons(+Object, -Polygons:list) is det.
%
%   The vertex lists of every object other than Object.

other_polygons(O, Ps) :-
    findall(Vs, ( object(O2), O2 \== O, object_polygon(O2, Vs) ), Ps).

object_spec_(object(Name, Vertices), Name-Pts) :- !,
    must_be(atom, Name),
    must_be(list, Vertices),
    maplist(point_, Vertices, Pts),
    length(Pts, N),
    (   N >= 3 -> true
    ;   domain_error(polygon_with_3_or_more_vertices, Name)
    ),
    py_call('grasper.geometry':polygon_problem(Pts), Problem),
    (   Problem == ok -> true
    ;   domain_error(simple_ccw_polygon, Name-Problem)
    ).
object_spec_(Spec, _) :-
    type_error(object_spec, Spec).

point_([X, Y], [X1, Y1]) :- !, coord_(X, X1), coord_(Y, Y1).
point_(X-Y, [X1, Y1]) :- !, coord_(X, X1), coord_(Y, Y1).
point_(P, _) :- type_error(point_xy, P).

coord_(V, F) :-
    must_be(number, V),
    F is float(V),
    (   F =:= F, abs(F) < 1.0e9 -> true ; domain_error(finite_number, V) ).

unique_names_(Specs) :-
    findall(N, member(N-_, Specs), Ns),
    msort(Ns, Sorted),
    (   append_dup_(Sorted, D) -> domain_error(unique_object_names, D) ; true ).

append_dup_([A, B|_], A) :- A == B, !.
append_dup_([_|T], D) :- append_dup_(T, D).

gripper_spec_(gripper(G, Open, Max, Par, Perp), g(G, O1, M1, P1, Q1)) :- !,
    must_be(atom, G),
    maplist(coord_, [Open, Max, Par, Perp], [O1, M1, P1, Q1]),
    (   O1 >= 0, O1 =< M1 -> true
    ;   domain_error(gripper_opening_within_0_and_max, Open)
    ).
gripper_spec_(Spec, _) :-
    type_error(gripper_spec, Spec).

assert_object_(Name-Pts) :-
    assertz(object(Name)),
    foldl(assert_vertex_(Name), Pts, 1, _),
    Pts = [First|_],
    assert_faces_(Pts, First, 1, Name).

assert_vertex_(Name, [X, Y], I, I1) :-
    assertz(vertex(Name, I, X, Y)),
    I1 is I + 1.

% Face I runs from vertex I to the next, the last one back to the first.
assert_faces_([[X1, Y1]|T], First, I, Name) :-
    (   T = [[X2, Y2]|_] -> true ; First = [X2, Y2] ),
    face_name_(I, F),
    assertz(face(Name, F, X1, Y1, X2, Y2)),
    (   T == [] -> true ; I1 is I + 1, assert_faces_(T, First, I1, Name) ).

% face_name_(+I, -F): F is the face's name, `f` followed by I (kept: a
% scene's faces are named again in every scene).
face_name_(I, F) :-
    (   face_name_memo_(I, F0)
    ->  F = F0
    ;   atom_concat(f, I, F),
        assertz(face_name_memo_(I, F))
    ).

assert_shapes_(Name-_, [Self, Others]) :-
    assertz(shapes_(Name, Self, Others)).


assert_gripper_(g(G, O, M, P, Q)) :-
    assertz(gripper(G)), assertz(gripper_opening(G, O)),
    assertz(max_gripper_opening(G, M)),
    assertz(finger_parallel_width(G, P)),
    assertz(gripper_perp_width(G, Q)).
