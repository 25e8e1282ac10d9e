/*  Plan parameters of the grasping domain (included by kb/domain.pl).

    Each parameter: its kind, the consequent of its rules and the quantity
    along its dimension; its bounds L_low(C), L_high(C) as expressions over
    context quantities; each context quantity as the theory goals that
    compute it.  The initial rules are generated from the (flat) quality
    function by grasper_params: for opening_width they are the paper's three
    initial rules, the "below" one being Figure 6 (open to the minimum that
    surrounds the object in the approximate model).
*/

%!  parameter(?Name, ?Kind, ?Goal, ?Quantity) is nondet.
%
%   Name is a plan parameter of Kind (continuous or discrete) chosen by the
%   rules for Goal; Quantity is its value along its dimension.

parameter(opening_width, continuous, chosen_opening_width(_G, _X, _Y, _A, _O, W), W).
parameter(grasp_faces, discrete, chosen_grasp_faces(_G, _O, _F1, _F2, Ang), Ang).

%!  parameter_unit(?Name, ?Unit) is nondet.
%
%   The unit of parameter Name's quantity, for people (plots and reports).

parameter_unit(opening_width, mm).
parameter_unit(grasp_faces, deg).

%!  parameter_bounds(?Name, ?Goal, ?Low, ?High) is nondet.
%
%   L_low(C) and L_high(C): the opening must surround the object's extent
%   on both sides of the grasp point and may not exceed what the nearest
%   neighbour and the gripper allow; the face angle lies in [0, 90) deg.

parameter_bounds(opening_width, chosen_opening_width(_, _, _, _, _, _),
                 ctx(object_width), min(ctx(neighbour_width), ctx(max_opening))).
parameter_bounds(grasp_faces, chosen_grasp_faces(_, _, _, _, _), 0, 90).

%!  context_quantity(?Name, ?Goal, ?QName, ?Value, ?Body) is nondet.
%
%   Context quantity QName of parameter Name: Value computed by Body.

context_quantity(opening_width, chosen_opening_width(G, X, Y, A, O, _),
                 object_width, V,
                 [ finger_parallel_width(G, B),
                   min_span_for_object(O, X, Y, A, B, L, R),
                   max(L, R, M), times(M, 2, V) ]).
context_quantity(opening_width, chosen_opening_width(G, X, Y, A, O, _),
                 neighbour_width, V,
                 [ gripper_perp_width(G, T), finger_parallel_width(G, B),
                   distance_to_closest_object(O, X, Y, A, B, Radius),
                   dif(Radius, T, NRadius), times(NRadius, 2, V) ]).
context_quantity(opening_width, chosen_opening_width(G, _, _, _, _, _),
                 max_opening, V, [ max_gripper_opening(G, V) ]).
context_quantity(opening_width, chosen_opening_width(G, _, _, _, _, _),
                 current, V, [ gripper_opening(G, V) ]).

%!  parameter_candidates(?Name, ?Goal, ?Candidate) is nondet.
%
%   The legal choices of discrete parameter Name.

parameter_candidates(grasp_faces, chosen_grasp_faces(G, O, F1, F2, Ang),
                     grasp_face_candidate(G, O, F1, F2, Ang)).
