:- use_module(library(plunit)).
:- use_module(library(apply), [maplist/2]).
:- use_module(grasper).
:- use_module(toplevel).

:- begin_tests(grasper_toplevel).

test(trials_prints_the_loaded_records, [ setup(assertz(grasper_toplevel:trial_record(3, p, true, none, []))),
                                         cleanup(retractall(grasper_toplevel:trial_record(_,_,_,_,_))),
                                         true(sub_string(S, _, _, _, "trial 3 p success=true")) ]) :-
    with_output_to(string(S),
                   ( asserta((user:message_hook(_, informational, Lines) :-
                                 print_message_lines(current_output, '', Lines)), Ref),
                     call_cleanup(trials, erase(Ref)) )).

% The plan records of every theory are set aside for the test and put back
% after it, so "nothing is planned" holds whatever ran before.
plans_aside_(Saved) :-
    findall(grasper_plan:plan_(I, T, G, P, GP, S),
            grasper_plan:plan_(I, T, G, P, GP, S), Saved),
    retractall(grasper_plan:plan_(_, _, _, _, _, _)).

plans_back_(Saved) :-
    retractall(grasper_plan:plan_(_, _, _, _, _, _)),
    maplist(assertz, Saved).

test(proof_fails_before_anything_is_planned,
     [ setup(plans_aside_(Saved)), cleanup(plans_back_(Saved)), fail ]) :-
    assertion(\+ grasper_plan:plan_record(_, _, _, _, _, _)),
    proof.

% What an informational message prints, as a string.
printed_(Goal, S) :-
    with_output_to(string(S),
                   ( asserta((user:message_hook(_, informational, Lines) :-
                                 print_message_lines(current_output, '', Lines)), Ref),
                     call_cleanup(Goal, erase(Ref)) )).

test(hand_eye_prints_each_workcells_offset,
     [ setup(( assertz(grasper_hand_eye:hand_eye_offset(w1, 3.3, -0.25, 2)),
               assertz(grasper_hand_eye:hand_eye_look(w1, 1, 0.0, -3.3)),
               assertz(grasper_hand_eye:hand_eye_look(w1, 2, 90.0, 0.25)),
               assertz(grasper_hand_eye:hand_eye_look(w1, 3, 90.0, 9.0)) )),
       cleanup(( retractall(grasper_hand_eye:hand_eye_offset(_, _, _, _)),
                 retractall(grasper_hand_eye:hand_eye_look(_, _, _, _)) )),
       true(sub_string(S, _, _, _, "workcell w1: add (3.30, -0.25) mm to what the camera sees (fitted to 2 of its 3 looks)")) ]) :-
    printed_(hand_eye, S).

test(hand_eye_says_when_nothing_is_learned,
     [ setup(( findall(O, ( O = grasper_hand_eye:hand_eye_offset(_, _, _, _), call(O) ), Saved),
               retractall(grasper_hand_eye:hand_eye_offset(_, _, _, _)) )),
       cleanup(maplist(assertz, Saved)),
       true(sub_string(S, _, _, _, "no hand-eye offset learned yet")) ]) :-
    printed_(hand_eye, S).

:- end_tests(grasper_toplevel).
