:- use_module(library(plunit)).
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

test(proof_fails_before_anything_is_planned, [fail]) :-
    \+ grasper_plan:plan_record(_, _, _, _, _, _),
    proof.

:- end_tests(grasper_toplevel).
