/*  Plan parameters of the grasping domain (included by kb/domain.pl).

    Each parameter: its kind, the consequent of its rules and the quantity
    along its dimension; its bounds L_low(C), L_high(C) as expressions over
    context quantities; each context quantity as the theory goals that
    compute it; how it is reported (parameter_field/4).  The initial rules
    are generated from the (flat) quality function by grasper_params: for
    opening_width they are the paper's three initial rules, the "below" one
    being Figure 6 (open to the minimum that surrounds the object in the
    approximate model); the shift and the offset start at their lower
    bound, 0 (the pads centred on the faces' overlap).  Nothing outside kb/
    names a parameter.
*/

%!  parameter(?Name, ?Kind, ?Goal, ?Quantity) is nondet.
%
%   Name is a plan parameter of Kind (continuous or discrete) chosen by the
%   rules for Goal; Quantity is its value along its dimension.

parameter(grasp_faces, discrete, chosen_grasp_faces(_G, _O, _F1, _F2, Ang), Ang).
parameter(grasp_shift, continuous,
          chosen_grasp_shift(_G, _O, _F1, _F2, _X0, _Y0, _A, _Su, _Sv, S), S).
parameter(closing_offset, continuous,
          chosen_closing_offset(_G, _O, _X0, _Y0, _A, _Su, _Sv, _S, Off), Off).
parameter(opening_width, continuous,
          chosen_opening_width(_G, _O, _X0, _Y0, _A, _Su, _Sv, _S, _Off, W), W).

%!  parameter_unit(?Name, ?Unit) is nondet.
%
%   The unit of parameter Name's quantity, for people (plots and reports).

parameter_unit(grasp_faces, deg).
parameter_unit(grasp_shift, mm).
parameter_unit(closing_offset, mm).
parameter_unit(opening_width, mm).

%!  parameter_field(?Name, ?Goal, ?Key, ?Value) is nondet.
%
%   What a plan reports of parameter Name, chosen by Goal: Key = Value
%   (the plan's `params`; Value a number or an atomic term).

parameter_field(grasp_faces, chosen_grasp_faces(_, _, F1, F2, _), face_pair, F1-F2).
parameter_field(grasp_faces, chosen_grasp_faces(_, _, _, _, Ang), face_angle_deg, Ang).
parameter_field(grasp_shift, chosen_grasp_shift(_, _, _, _, _, _, _, _, _, S), grasp_shift_mm, S).
parameter_field(closing_offset, chosen_closing_offset(_, _, _, _, _, _, _, _, Off),
                closing_offset_mm, Off).
parameter_field(opening_width, chosen_opening_width(_, _, _, _, _, _, _, _, _, W),
                opening_width_mm, W).

%!  parameter_bounds(?Name, ?Goal, ?Low, ?High) is nondet.
%
%   L_low(C) and L_high(C):
%   - the face angle lies in [0, 90) deg;
%   - the shift runs from the middle of the faces' overlap (0) to the shift
%     that takes the pads' band off the nearest neighbour with
%     shift_clearance_mm to spare, if that keeps each pad on the faces over
%     min_pad_contact_mm (else there is nothing to gain: 0);
%   - the offset runs from 0 to the offset that centres the pads on the
%     object's extent in their band (half the far extent minus the near
%     one, at least 0), at most max_closing_offset_mm: beyond it the near
%     pad needs more opening, not less;
%   - the opening must surround the object's extent on both sides of the
%     pads' centre and may not exceed what the nearer neighbour and the
%     gripper allow.

parameter_bounds(grasp_faces, chosen_grasp_faces(_, _, _, _, _), 0, 90).
parameter_bounds(grasp_shift, chosen_grasp_shift(_, _, _, _, _, _, _, _, _, _),
                 0, ctx(clear_shift)).
parameter_bounds(closing_offset, chosen_closing_offset(_, _, _, _, _, _, _, _, _),
                 0, min(ctx(balance), ctx(max_offset))).
parameter_bounds(opening_width, chosen_opening_width(_, _, _, _, _, _, _, _, _, _),
                 ctx(object_width), min(ctx(neighbour_width), ctx(max_opening))).

%!  context_quantity(?Name, ?Goal, ?QName, ?Value, ?Body) is nondet.
%
%   Context quantity QName of parameter Name: Value computed by Body.

context_quantity(grasp_shift, chosen_grasp_shift(G, O, F1, F2, _, _, _, _, _, _),
                 max_shift, V,
                 [ finger_parallel_width(G, B), face_overlap(O, F1, F2, Ov),
                   min_pad_contact_mm(MinC), sum(Ov, B, OB), half(OB, H),
                   dif(H, MinC, V0), max(V0, 0, V) ]).
context_quantity(grasp_shift, chosen_grasp_shift(G, O, F1, F2, X0, Y0, A, _, Sv, _),
                 clear_shift, V,
                 [ finger_parallel_width(G, B), face_overlap(O, F1, F2, Ov),
                   min_pad_contact_mm(MinC), sum(Ov, B, OB), half(OB, H),
                   dif(H, MinC, M0), max(M0, 0, MaxS),
                   shift_clearance_mm(Margin),
                   neighbour_clear_shift(O, X0, Y0, A, B, Sv, Margin, MaxS, V) ]).
context_quantity(closing_offset, chosen_closing_offset(G, O, X0, Y0, A, Su, Sv, S, _),
                 balance, V,
                 [ finger_parallel_width(G, B),
                   object_extents(O, X0, Y0, A, B, Su, Sv, S, 0, N, F),
                   dif(F, N, D), half(D, H), max(H, 0, V) ]).
context_quantity(closing_offset, chosen_closing_offset(_, _, _, _, _, _, _, _, _),
                 max_offset, V, [ max_closing_offset_mm(V) ]).
context_quantity(opening_width, chosen_opening_width(G, O, X0, Y0, A, Su, Sv, S, Off, _),
                 object_width, V,
                 [ finger_parallel_width(G, B),
                   object_extents(O, X0, Y0, A, B, Su, Sv, S, Off, N, F),
                   max(N, F, M), times(M, 2, V) ]).
context_quantity(opening_width, chosen_opening_width(G, O, X0, Y0, A, Su, Sv, S, Off, _),
                 neighbour_width, V,
                 [ gripper_perp_width(G, T), finger_parallel_width(G, B),
                   neighbour_gaps(O, X0, Y0, A, B, Su, Sv, S, Off, NG, FG),
                   min(NG, FG, Gap), dif(Gap, T, Room), times(Room, 2, V) ]).
context_quantity(opening_width, chosen_opening_width(G, _, _, _, _, _, _, _, _, _),
                 max_opening, V, [ max_gripper_opening(G, V) ]).
context_quantity(opening_width, chosen_opening_width(G, _, _, _, _, _, _, _, _, _),
                 current, V, [ gripper_opening(G, V) ]).

%!  parameter_candidates(?Name, ?Goal, ?Candidate) is nondet.
%
%   The legal choices of discrete parameter Name.

parameter_candidates(grasp_faces, chosen_grasp_faces(G, O, F1, F2, Ang),
                     grasp_face_candidate(G, O, F1, F2, Ang)).

%!  choice_setting(?Discrete, ?Goal, ?Param, ?Context, ?Body) is nondet.
%
%   Choosing a candidate of discrete parameter Discrete (its rule
%   consequent Goal, the choice bound) sets up continuous parameter
%   Param's context: Context is Param's rule consequent with its inputs
%   computed by the theory goals Body, the parameters in between at their
%   initial values.  So Param's room L_high - L_low at a candidate is known
%   before the candidate is chosen: the tuner may ask for candidates with
%   more room when the tests under a failure pull Param both ways and none
%   of them is more suspect than the other (grasper_tune).  The face pair
%   sets up the opening: where the pads go and which neighbours lie in
%   their band, the shift and the offset at 0.

choice_setting(grasp_faces, chosen_grasp_faces(G, O, F1, F2, _), opening_width,
               chosen_opening_width(G, O, X0, Y0, A, Su, Sv, 0, 0, _),
               [ grasp_point(O, F1, F2, X0, Y0), grasp_angle(O, F1, F2, A),
                 finger_parallel_width(G, B),
                 neighbour_side(O, X0, Y0, A, B, Su, Sv) ]).
