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

:- end_tests(grasper_toplevel).
