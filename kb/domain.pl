:- module(grasper_domain,
          [ % The theory, as data for the EBG meta-interpreter
            rule/3,                     % ?Id, ?Head, ?Body
            operational/1,              % +Goal
            % Plan parameters (kb/parameters.pl)
            parameter/4,                % ?Name, ?Kind, ?Goal, ?Quantity
            parameter_bounds/4,         % ?Name, ?Goal, ?Low, ?High
            context_quantity/5,         % ?Name, ?Goal, ?QName, ?Value, ?Body
            parameter_candidates/3,     % ?Name, ?Goal, ?Candidate
            parameter_field/4,          % ?Name, ?Goal, ?Key, ?Value
            choice_setting/5,           % ?Discrete, ?Goal, ?Param, ?Context, ?Body
            % Declarations of the foreign (geometry) predicates
            data_approximate/2,         % +Goal, -Quantity
            data_approximation_bound/3, % +Goal, +Quantity, -Bound
            influence/4,                % +Goal, -Out, -In, -Sign
            test_definition/2           % +Goal, -Comparison
          ]).
:- use_module(library(janus), [py_call/2]).
:- use_module(library(lists), [member/2]).
:- use_module(grasper_prolog(qcalc)).
:- use_module(grasper_prolog(scene)).

:- dynamic
    face_pair_memo_/10,     % Generation, O, F1, F2, Angle, Overlap, Sep, X, Y, A
    face_pairs_done_/2,     % Generation, O
    side_memo_/8,           % Generation, O, X, Y, A, Band, Su, Sv
    site_memo_/14,          % Generation, O, X, Y, A, Band, Su, Sv, S, Off, Near, Far, NearGap, FarGap
    clear_memo_/10,         % Generation, O, X, Y, A, Band, Sv, Margin, MaxS, Shift
    protrusion_memo_/9,     % Generation, O, F1, F2, X, Y, A, Band, P
    memo_generation_/1,     % Generation of the side, site, clear and protrusion memos
    error_bound_cache_/2.   % Unit, Bound (grasper.perception.error_bounds)

/** <module> The grasping domain theory

Horn clauses for grasp_object/2 and its subgoals, stored as
`rule(Id, Head, Body)` for grasper_ebg.  Arithmetic goes only through the
calculation predicates of grasper_qcalc and comparisons through its test
predicates; numeric geometry comes from `grasper.geometry` (shapely) through
py_call.  Each foreign predicate declares its data-approximate outputs
(data_approximate/2), their error bounds (data_approximation_bound/3, used
only when a failure is explained) and its qualitative influences
(influence/4).
Thresholds are named facts with their units.

The plan: choose a face pair (parameter grasp_faces), compute the grasp
point (X0, Y0: midway between the faces, centred on their overlap) and the
closing angle, find on which side the nearest neighbour in the pads' band
lies, choose how far to move the pads away from it along the faces (the
shift) and along the closing axis (the offset), and the opening; check the
descent is collision free (object and neighbours, on each pad's side), that
the fingers surround the object (every vertex between the two faces) and
that the grasp is stable (face angle, face overlap, pad contact), then the
operators with their monitors (the paper's Figure 7 form: record,
expectation, termination, justification).  The plan parameters, their
bounds and contexts are declared in kb/parameters.pl.

Grasp frame: closing axis u at angle A through (X0, Y0), v along the faces;
the pads' centre is moved to u = -Su*Off, v = -Sv*S, and their inner faces
sit W/2 either side of it along u, each 8 mm thick (gripper_perp_width) and
20 mm wide along the faces (finger_parallel_width).
*/

:- include(parameters).

                 /*******************************
                 *          THRESHOLDS          *
                 *******************************/

monitor_force_limit(30).                % zed CURRENT_FORCE during descent, drive units
finger_overlap_limit_mm(0.0).           % object may reach this far past a pad's inner face
max_face_angle_deg(60.0).               % faces further from parallel are not a grasp pair
min_face_overlap_mm(5.0).               % faces must overlap this much along the faces
min_pad_contact_mm(5.0).                % each pad must bear on the faces over this length
max_closing_offset_mm(12.0).            % the pads' centre may move this far along the closing axis
shift_clearance_mm(3.0).                % a shift off a neighbour leaves this much between band and neighbour
surround_tolerance_mm(2.0).             % vertices may lie this far outside the face lines
safe_height_mm(40.0).                   % finger-tip height for moves above the pieces
piece_thickness_mm(6.0).                % laminar pieces
grasp_tip_height_mm(1.0).               % finger-tip height when grasping
lift_height_mm(60.0).                   % finger-tip height after the lift
hold_time_s(1.0).                       % hold after the lift
close_opening_tolerance_mm(4.0).        % final opening vs face separation after close
hold_opening_change_limit_mm(2.0).      % opening change allowed while lifting/holding

                 /*******************************
                 *             RULES            *
                 *******************************/

%!  rule(?Id, ?Head, ?Body:list) is nondet.
%
%   The domain theory: Head holds if every goal of Body does.

rule(grasp_object, grasp_object(G, O),
     [ gripper(G), target(O), object(O),
       grasp_configuration(G, O, F1, F2, Ang, X0, Y0, A, Su, Sv, S, Off,
                           Xf, Yf, X, Y, Sep, W),
       safe_descent(G, O, X0, Y0, A, Su, Sv, S, Off, W),
       secure_grasp(G, O, F1, F2, Ang, Xf, Yf, A, S, Sep, W),
       grasp_operators(G, O, F1, F2, Ang, X0, Y0, A, Su, Sv, S, Off,
                       X, Y, Sep, W)
     ]).
rule(grasp_configuration,
     grasp_configuration(G, O, F1, F2, Ang, X0, Y0, A, Su, Sv, S, Off,
                         Xf, Yf, X, Y, Sep, W),
     [ chosen_grasp_faces(G, O, F1, F2, Ang),
       grasp_faces_opposed(O, F1, F2, Ang),
       faces_fit_gripper(G, O, F1, F2, Sep),
       grasp_pose(O, F1, F2, X0, Y0, A),
       finger_parallel_width(G, B),
       neighbour_side(O, X0, Y0, A, B, Su, Sv),
       chosen_grasp_shift(G, O, F1, F2, X0, Y0, A, Su, Sv, S),
       chosen_closing_offset(G, O, X0, Y0, A, Su, Sv, S, Off),
       chosen_opening_width(G, O, X0, Y0, A, Su, Sv, S, Off, W),
       grasp_point_at(X0, Y0, A, Su, Sv, S, 0, Xf, Yf),
       grasp_point_at(X0, Y0, A, Su, Sv, S, Off, X, Y)
     ]).
rule(grasp_face_candidate, grasp_face_candidate(G, O, F1, F2, Ang),
     [ face_pair(O, F1, F2, Ang),
       grasp_faces_opposed(O, F1, F2, Ang),
       faces_fit_gripper(G, O, F1, F2, _)
     ]).
rule(grasp_faces_opposed, grasp_faces_opposed(O, F1, F2, Ang),
     [ face(O, F1, _, _, _, _), face(O, F2, _, _, _, _),
       max_face_angle_deg(MaxAng), lt(Ang, MaxAng),
       face_overlap(O, F1, F2, Ov), min_face_overlap_mm(MinOv), ge(Ov, MinOv)
     ]).
rule(faces_fit_gripper, faces_fit_gripper(G, O, F1, F2, Sep),
     [ face_separation(O, F1, F2, Sep), max_gripper_opening(G, Max),
       lt(Sep, Max)
     ]).
rule(grasp_pose, grasp_pose(O, F1, F2, X, Y, A),
     [ grasp_point(O, F1, F2, X, Y), grasp_angle(O, F1, F2, A) ]).
rule(safe_descent, safe_descent(G, O, X0, Y0, A, Su, Sv, S, Off, W),
     [ approach_clear(_Zs),
       no_gripper_collision(G, O, X0, Y0, A, Su, Sv, S, Off, W)
     ]).
rule(approach_clear, approach_clear(Zs),
     [ safe_height_mm(Zs), piece_thickness_mm(Tk), lt(Tk, Zs) ]).
rule(no_gripper_collision, no_gripper_collision(G, O, X0, Y0, A, Su, Sv, S, Off, W),
     [ no_gripper_collision_object(G, O, X0, Y0, A, Su, Sv, S, Off, W),
       no_gripper_collision_neighbours(G, O, X0, Y0, A, Su, Sv, S, Off, W)
     ]).
% The pads' centre is moved away from the nearest neighbour by the shift (along
% the faces) and the offset (along the closing axis); each pad must clear the
% object on its own side (near: the neighbour's side, far: the other).
rule(no_gripper_collision_object,
     no_gripper_collision_object(G, O, X0, Y0, A, Su, Sv, S, Off, W),
     [ finger_parallel_width(G, B),
       object_extents(O, X0, Y0, A, B, Su, Sv, S, Off, Near, Far),
       half(W, H),
       finger_clear_of_extent(Near, H),
       finger_clear_of_extent(Far, H)
     ]).
rule(finger_clear_of_extent, finger_clear_of_extent(Extent, H),
     [ dif(Extent, H, Intrusion),
       finger_overlap_limit_mm(Limit),
       le(Intrusion, Limit)
     ]).
rule(no_gripper_collision_neighbours,
     no_gripper_collision_neighbours(G, O, X0, Y0, A, Su, Sv, S, Off, W),
     [ finger_parallel_width(G, B),
       neighbour_gaps(O, X0, Y0, A, B, Su, Sv, S, Off, NearGap, FarGap),
       gripper_perp_width(G, T),
       half(W, H),
       sum(H, T, Outer),
       le(Outer, NearGap),
       le(Outer, FarGap)
     ]).
rule(secure_grasp, secure_grasp(G, O, F1, F2, Ang, Xf, Yf, A, S, Sep, W),
     [ fingers_surround_object(G, O, Xf, Yf, A, Sep, W),
       pads_meet_faces(G, O, F1, F2, Xf, Yf, A),
       stable_grasp(G, O, F1, F2, Ang, S)
     ]).
% Within the pads' band the piece reaches past the grasped faces (its
% edges as well as its vertices: a dumbbell's bell beside a bar shorter
% than the pads, a comb's next tine), on both sides together, by no more
% than the close expects the opening to differ from their separation: the
% pads close on the faces.
rule(pads_meet_faces, pads_meet_faces(G, O, F1, F2, X, Y, A),
     [ finger_parallel_width(G, B),
       face_protrusion(O, F1, F2, X, Y, A, B, P),
       close_opening_tolerance_mm(Tol),
       le(P, Tol)
     ]).
rule(fingers_surround_object, fingers_surround_object(G, O, X, Y, A, Sep, W),
     [ surround_tolerance_mm(Tol),
       sum(W, Tol, Reach),
       le(Sep, Reach),
       axis_direction(A, C, S),
       half(Sep, HalfSep),
       sum(HalfSep, Tol, Hi),
       neg(Hi, Lo),
       finger_parallel_width(G, B),
       half(B, Band),
       all(vertex(O, _, VX, VY),
           vertex_between_faces(VX, VY, X, Y, C, S, Lo, Hi, Band))
     ]).
% Only the vertices the pads can touch matter: those within the pads' band
% (half the pad width either side of the closing axis) must lie between the
% faces; the others are left or right of the pads.
rule(vertex_left_of_pads,
     vertex_between_faces(VX, VY, X, Y, C, S, _Lo, _Hi, Band),
     [ across_closing_axis(VX, VY, X, Y, C, S, V), ge(V, Band) ]).
rule(vertex_right_of_pads,
     vertex_between_faces(VX, VY, X, Y, C, S, _Lo, _Hi, Band),
     [ across_closing_axis(VX, VY, X, Y, C, S, V), neg(Band, NBand),
       le(V, NBand) ]).
rule(vertex_within_pads,
     vertex_between_faces(VX, VY, X, Y, C, S, Lo, Hi, Band),
     [ across_closing_axis(VX, VY, X, Y, C, S, V), neg(Band, NBand),
       lt(NBand, V), lt(V, Band),
       along_closing_axis(VX, VY, X, Y, C, S, U), le(Lo, U), le(U, Hi) ]).
rule(along_closing_axis, along_closing_axis(VX, VY, X, Y, C, S, U),
     [ dif(VX, X, DX), dif(VY, Y, DY), times(DX, C, PX), times(DY, S, PY),
       sum(PX, PY, U)
     ]).
rule(across_closing_axis, across_closing_axis(VX, VY, X, Y, C, S, V),
     [ dif(VX, X, DX), dif(VY, Y, DY), times(DY, C, PY), times(DX, S, PX),
       dif(PY, PX, V)
     ]).
% Stable: faces near enough parallel that they do not squeeze the piece out,
% overlapping enough, and the pads, moved along the faces by the shift, still
% bearing on them over enough of their width.
rule(stable_grasp, stable_grasp(G, O, F1, F2, Ang, S),
     [ max_face_angle_deg(MaxAng), lt(Ang, MaxAng),
       face_overlap(O, F1, F2, Ov), min_face_overlap_mm(MinOv), ge(Ov, MinOv),
       finger_parallel_width(G, B),
       pad_face_contact(Ov, B, S, C),
       min_pad_contact_mm(MinC), ge(C, MinC)
     ]).
% The length of a pad (width B, centred S along the faces from the middle of
% their overlap Ov) that lies on the overlap: min(B, Ov, (Ov + B)/2 - S).
rule(pad_face_contact, pad_face_contact(Ov, B, S, C),
     [ sum(Ov, B, OB), half(OB, HOB), dif(HOB, S, C1),
       min(Ov, B, M), min(M, C1, C)
     ]).
rule(grasp_operators,
     grasp_operators(G, O, F1, F2, Ang, X0, Y0, A, Su, Sv, S, Off, X, Y, Sep, W),
     [ safe_height_mm(Zs), grasp_tip_height_mm(Zg), lift_height_mm(Zl),
       hold_time_s(Th), monitor_force_limit(FL),
       close_opening_tolerance_mm(CT), hold_opening_change_limit_mm(HL),
       operator(move_to, [x_mm=X, y_mm=Y, z_mm=Zs, angle_deg=A], none),
       operator(open_to, [width_mm=W], none),
       operator(descend, [z_mm=Zg],
                monitor([position(zed), force(zed)], lt(force(zed), FL),
                        le(position(zed), Zg),
                        no_gripper_collision(G, O, X0, Y0, A, Su, Sv, S, Off, W))),
       operator(close, [],
                monitor([opening], near(opening, Sep, CT), stalled(gripper),
                        stable_grasp(G, O, F1, F2, Ang, S))),
       operator(lift, [z_mm=Zl],
                monitor([opening_change], le(opening_change, HL),
                        ge(position(zed), Zl), stable_grasp(G, O, F1, F2, Ang, S))),
       operator(hold, [seconds=Th],
                monitor([opening_change], le(opening_change, HL),
                        elapsed(Th), stable_grasp(G, O, F1, F2, Ang, S)))
     ]).

                 /*******************************
                 *          OPERATIONAL         *
                 *******************************/

%!  operational(+Goal) is semidet.
%
%   Goal is a leaf: a scene fact, a threshold, a calculation or test, a
%   foreign geometry predicate or an operator.

operational(G) :- leaf_(G), !.
operational(G) :- grasper_qcalc:calculation_goal(G), !.
operational(G) :- grasper_qcalc:test_goal(G).

leaf_(object(_)).
leaf_(vertex(_, _, _, _)).
leaf_(face(_, _, _, _, _, _)).
leaf_(target(_)).
leaf_(gripper(_)).
leaf_(gripper_opening(_, _)).
leaf_(max_gripper_opening(_, _)).
leaf_(finger_parallel_width(_, _)).
leaf_(gripper_perp_width(_, _)).
leaf_(monitor_force_limit(_)).
leaf_(finger_overlap_limit_mm(_)).
leaf_(max_face_angle_deg(_)).
leaf_(min_face_overlap_mm(_)).
leaf_(min_pad_contact_mm(_)).
leaf_(max_closing_offset_mm(_)).
leaf_(shift_clearance_mm(_)).
leaf_(neighbour_clear_shift(_, _, _, _, _, _, _, _, _)).
leaf_(surround_tolerance_mm(_)).
leaf_(safe_height_mm(_)).
leaf_(piece_thickness_mm(_)).
leaf_(grasp_tip_height_mm(_)).
leaf_(lift_height_mm(_)).
leaf_(hold_time_s(_)).
leaf_(close_opening_tolerance_mm(_)).
leaf_(hold_opening_change_limit_mm(_)).
leaf_(neighbour_side(_, _, _, _, _, _, _)).
leaf_(object_extents(_, _, _, _, _, _, _, _, _, _, _)).
leaf_(neighbour_gaps(_, _, _, _, _, _, _, _, _, _, _)).
leaf_(grasp_point_at(_, _, _, _, _, _, _, _, _)).
leaf_(face_protrusion(_, _, _, _, _, _, _, _)).
leaf_(face_pair(_, _, _, _)).
leaf_(face_overlap(_, _, _, _)).
leaf_(face_separation(_, _, _, _)).
leaf_(grasp_point(_, _, _, _, _)).
leaf_(grasp_angle(_, _, _, _)).
leaf_(axis_direction(_, _, _)).
leaf_(operator(_, _, _)).

%!  operator(+Name, +Args, +Monitor) is det.
%
%   A plan step (always succeeds in the model); Monitor is `none` or
%   `monitor(Record, Expectation, Termination, Justification)`.

operator(_, _, _).

                 /*******************************
                 *      FOREIGN PREDICATES      *
                 *******************************/

%!  data_approximate(+Goal, -Quantity) is nondet.
%
%   Quantity, an output of leaf Goal, is data-approximate (DA).

data_approximate(vertex(_, _, X, Y), Q) :- member(Q, [X, Y]).
data_approximate(object_extents(_, _, _, _, _, _, _, _, _, N, F), Q) :- member(Q, [N, F]).
data_approximate(neighbour_gaps(_, _, _, _, _, _, _, _, _, N, F), Q) :- member(Q, [N, F]).
data_approximate(neighbour_clear_shift(_, _, _, _, _, _, _, _, V), V).
data_approximate(face_pair(_, _, _, Ang), Ang).
data_approximate(face_overlap(_, _, _, Ov), Ov).
data_approximate(face_protrusion(_, _, _, _, _, _, _, P), P).
data_approximate(face_separation(_, _, _, Sep), Sep).
data_approximate(grasp_point(_, _, _, X, Y), Q) :- member(Q, [X, Y]).
data_approximate(grasp_angle(_, _, _, A), A).
data_approximate(chosen_grasp_faces(_, _, _, _, Ang), Ang).

%!  data_approximation_bound(+Goal, +Quantity, -Bound:number) is semidet.
%
%   Bound is the error bound of the DA output Quantity of leaf Goal, in
%   Quantity's own units: how far the sensed value may lie from the real
%   one.  Positions, spans and distances (mm) share perception's position
%   bound, angles (deg) its angle bound; both are derived and documented in
%   `grasper/perception/error_bounds.py` from perception's and the camera
%   calibration's own documentation (never the simulator).  Read only by the
%   tuner when it explains a failure (prolog/tune.pl), never while planning.

data_approximation_bound(G, Q, B) :-
    data_approximate(G, Q), !,
    (   da_unit_(G, deg) -> Unit = deg ; Unit = mm ),
    error_bound_(Unit, B).

da_unit_(face_pair(_, _, _, _), deg).
da_unit_(grasp_angle(_, _, _, _), deg).
da_unit_(chosen_grasp_faces(_, _, _, _, _), deg).

error_bound_(Unit, B) :-
    (   error_bound_cache_(Unit, B0)
    ->  B = B0
    ;   py_call('grasper.perception.error_bounds':bound(Unit), B0),
        assertz(error_bound_cache_(Unit, B0)),
        B = B0
    ).

%!  influence(+Goal, -Out, -In, -Sign) is nondet.
%
%   Qualitative influence of a foreign predicate: Q+(Out, In) (Sign `+`) or
%   Q-(Out, In) (Sign `-`).  A wider pad band sees more of the object (its
%   extents grow) and nearer neighbours (the gaps shrink).  Moving the pads'
%   centre away from the nearest neighbour along the closing axis (the
%   offset) moves it away from the object's edge on the far side and toward
%   the edge on the neighbour's side, so the near extent and the near gap
%   grow and the far extent and the far gap shrink; moving it along the
%   faces (the shift) takes the band off the nearest neighbour, so the near
%   gap grows.  The shift's effect on the object's extents depends on the
%   outline and is not declared.

influence(object_extents(_, _, _, _, B, _, _, _, _, N, F), Out, B, +) :- member(Out, [N, F]).
influence(face_protrusion(_, _, _, _, _, _, B, P), P, B, +).
influence(object_extents(_, _, _, _, _, _, _, _, Off, N, _), N, Off, +).
influence(object_extents(_, _, _, _, _, _, _, _, Off, _, F), F, Off, -).
influence(neighbour_gaps(_, _, _, _, B, _, _, _, _, N, F), Out, B, -) :- member(Out, [N, F]).
influence(neighbour_gaps(_, _, _, _, _, _, _, S, _, N, _), N, S, +).
influence(neighbour_gaps(_, _, _, _, _, _, _, _, Off, N, _), N, Off, +).
influence(neighbour_gaps(_, _, _, _, _, _, _, _, Off, _, F), F, Off, -).

%!  test_definition(+Goal, -Comparison) is semidet.
%
%   Theory-specific test predicates defined as a comparison (none here).

test_definition(_, _) :- fail.

%!  neighbour_side(+O, +X0, +Y0, +A, +Band, -Su, -Sv) is det.
%
%   Su, Sv (1 or -1): the side of the nearest other object in the pad band
%   of the grasp at (X0, Y0) along the closing axis and along the faces
%   (grasper.geometry:neighbour_side/5; computed once per scene and
%   arguments).  The shift and the offset move away from it.

neighbour_side(O, X, Y, A, B, Su, Sv) :-
    scene_generation(N),
    (   side_memo_(N, O, X, Y, A, B, Su0, Sv0)
    ->  true
    ;   object_shapes(O, _, Ps),
        py_call('grasper.geometry':neighbour_side(Ps, X, Y, A, B), Su0-Sv0),
        remember_(N, side_memo_(N, O, X, Y, A, B, Su0, Sv0))
    ),
    Su = Su0, Sv = Sv0.

%!  face_protrusion(+O, +F1, +F2, +X, +Y, +A, +Band, -P) is det.
%
%   P (mm) is how far object O reaches past its faces F1 and F2 along the
%   closing axis at angle A within the pads' band of width Band centred on
%   (X, Y), both sides together (grasper.geometry:face_protrusion/6;
%   computed once per scene and arguments).

face_protrusion(O, F1, F2, X, Y, A, B, P) :-
    scene_generation(N),
    (   protrusion_memo_(N, O, F1, F2, X, Y, A, B, P0)
    ->  true
    ;   object_shapes(O, Vs, _),
        face(O, F1, X1, Y1, X2, Y2),
        face(O, F2, X3, Y3, X4, Y4),
        py_call('grasper.geometry':face_protrusion(Vs, [[X1, Y1], [X2, Y2], [X3, Y3], [X4, Y4]],
                                                   X, Y, A, B), P0),
        remember_(N, protrusion_memo_(N, O, F1, F2, X, Y, A, B, P0))
    ),
    P = P0.

%!  object_extents(+O, +X0, +Y0, +A, +Band, +Su, +Sv, +S, +Off, -Near, -Far) is det.
%!  neighbour_gaps(+O, +X0, +Y0, +A, +Band, +Su, +Sv, +S, +Off, -NearGap, -FarGap) is det.
%
%   From the pads' centre, moved from the grasp point (X0, Y0) by the shift
%   S along the faces and the offset Off along the closing axis away from
%   the nearest neighbour (Su, Sv), within the pad band: the object's
%   extent (mm) toward the neighbour's side and away from it, and the
%   distance to the nearest other object on each side (1.0e6 if none)
%   (grasper.geometry:grasp_site/10, computed once per scene and arguments).

object_extents(O, X, Y, A, B, Su, Sv, S, Off, Near, Far) :-
    site_(O, X, Y, A, B, Su, Sv, S, Off, Near, Far, _, _).
neighbour_gaps(O, X, Y, A, B, Su, Sv, S, Off, NearGap, FarGap) :-
    site_(O, X, Y, A, B, Su, Sv, S, Off, _, _, NearGap, FarGap).

site_(O, X, Y, A, B, Su, Sv, S, Off, Near, Far, NG, FG) :-
    scene_generation(N),
    (   site_memo_(N, O, X, Y, A, B, Su, Sv, S, Off, Near0, Far0, NG0, FG0)
    ->  true
    ;   object_shapes(O, Vs, Ps),
        py_call('grasper.geometry':grasp_site(Vs, Ps, X, Y, A, B, Su, Sv, S, Off),
                -(Near0, Far0, NG0, FG0)),
        remember_(N, site_memo_(N, O, X, Y, A, B, Su, Sv, S, Off, Near0, Far0, NG0, FG0))
    ),
    Near = Near0, Far = Far0, NG = NG0, FG = FG0.

% The site memos hold one scene generation: the first result of a new one
% clears them.
remember_(N, Fact) :-
    (   memo_generation_(N)
    ->  true
    ;   retractall(side_memo_(_, _, _, _, _, _, _, _)),
        retractall(site_memo_(_, _, _, _, _, _, _, _, _, _, _, _, _, _)),
        retractall(clear_memo_(_, _, _, _, _, _, _, _, _, _)),
        retractall(protrusion_memo_(_, _, _, _, _, _, _, _, _)),
        retractall(memo_generation_(_)),
        assertz(memo_generation_(N))
    ),
    assertz(Fact).

%!  neighbour_clear_shift(+O, +X0, +Y0, +A, +Band, +Sv, +Margin, +MaxS, -V) is det.
%
%   V (mm) is the shift along the faces, away from the nearest neighbour
%   in the pad band (side Sv), that takes the band off it with Margin to
%   spare, at most MaxS; 0 if there is none or MaxS is not enough
%   (grasper.geometry:clear_shift/8, computed once per scene and arguments).

neighbour_clear_shift(O, X, Y, A, B, Sv, Margin, MaxS, V) :-
    scene_generation(N),
    (   clear_memo_(N, O, X, Y, A, B, Sv, Margin, MaxS, V0)
    ->  true
    ;   object_shapes(O, _, Ps),
        py_call('grasper.geometry':clear_shift(Ps, X, Y, A, B, Sv, Margin, MaxS), V0),
        remember_(N, clear_memo_(N, O, X, Y, A, B, Sv, Margin, MaxS, V0))
    ),
    V = V0.

%!  grasp_point_at(+X0, +Y0, +A, +Su, +Sv, +S, +Off, -X, -Y) is det.
%
%   (X, Y) is the grasp point (X0, Y0) moved by S along the faces and Off
%   along the closing axis at angle A (deg), away from the side (Su, Sv).

grasp_point_at(X0, Y0, A, Su, Sv, S, Off, X, Y) :-
    C is cos(A * pi / 180), Sn is sin(A * pi / 180),
    Du is -Su * Off, Dv is -Sv * S,
    X is X0 + Du * C - Dv * Sn,
    Y is Y0 + Du * Sn + Dv * C.

%!  face_pair(+O, ?F1, ?F2, -Angle) is nondet.
%!  face_overlap(+O, +F1, +F2, -Overlap) is semidet.
%!  face_separation(+O, +F1, +F2, -Sep) is semidet.
%!  grasp_point(+O, +F1, +F2, -X, -Y) is semidet.
%!  grasp_angle(+O, +F1, +F2, -A) is semidet.
%
%   Geometry of the opposed face pairs of O (grasper.geometry:face_pairs/1,
%   computed once per scene): the angle between the faces (deg), their
%   overlap along the faces and separation along the closing axis (mm), the
%   grasp point midway between them and the closing-axis angle.

face_pair(O, F1, F2, Ang) :- pair_(O, F1, F2, Ang, _, _, _, _, _).
face_overlap(O, F1, F2, Ov) :-
    scene_generation(N),
    (   face_pair_memo_(N, O, F1, F2, _, Ov0, _, _, _, _) -> Ov = Ov0
    ;   pair_(O, F1, F2, _, Ov, _, _, _, _)
    ), !.
face_separation(O, F1, F2, Sep) :-
    scene_generation(N),
    (   face_pair_memo_(N, O, F1, F2, _, _, Sep0, _, _, _) -> Sep = Sep0
    ;   pair_(O, F1, F2, _, _, Sep, _, _, _)
    ), !.
grasp_point(O, F1, F2, X, Y) :- pair_(O, F1, F2, _, _, _, X, Y, _), !.
grasp_angle(O, F1, F2, A) :- pair_(O, F1, F2, _, _, _, _, _, A), !.

pair_(O, F1, F2, Ang, Ov, Sep, X, Y, A) :-
    scene_generation(N),
    (   face_pair_memo_(N, O, F1, F2, Ang, Ov, Sep, X, Y, A)
    *-> true
    ;   \+ face_pairs_done_(N, O),
        face_pairs_computed_(N, O),
        face_pair_memo_(N, O, F1, F2, Ang, Ov, Sep, X, Y, A)
    ).

face_pairs_computed_(N, O) :-
    face_pairs_done_(N, O), !.
face_pairs_computed_(N, O) :-
    object_polygon(O, Vs),
    py_call('grasper.geometry':face_pairs(Vs), Pairs),
    forall(( face_pairs_done_(N0, _), N0 \== N ),
           ( retractall(face_pair_memo_(N0, _, _, _, _, _, _, _, _, _)),
             retractall(face_pairs_done_(N0, _)) )),
    forall(member(-(I, J, Ang, Ov, Sep, X, Y, A), Pairs),
           ( atom_concat(f, I, F1), atom_concat(f, J, F2),
             assertz(face_pair_memo_(N, O, F1, F2, Ang, Ov, Sep, X, Y, A)) )),
    assertz(face_pairs_done_(N, O)).

%!  axis_direction(+A, -C, -S) is det.
%
%   C and S are the cosine and sine of the angle A (deg).

axis_direction(A, C, S) :-
    C is cos(A * pi / 180),
    S is sin(A * pi / 180).
