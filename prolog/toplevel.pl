:- module(grasper_toplevel,
          [ % Shortcuts for `grasper repl` (SWI-Prolog's toplevel, KB loaded)
            help_grasper/0,
            prefs/0,                    % every parameter's preferences
            prefs/1,                    % +Param
            rules/1,                    % +Param
            proof/0,                    % the latest plan's explanation
            proof/1,                    % +PlanId
            tuning/0,                   % the latest tuning proof
            tuning/1,                   % +TuningId
            trials/0,                   % the trial records loaded with --records
            hand_eye/0                  % each workcell's learned camera-to-arm offset
          ]).
:- use_module(library(lists), [last/2]).
:- use_module(library(aggregate), [aggregate_all/3]).
:- use_module(grasper_prolog(plan), [plan_record/6, tuning_record/4]).
:- use_module(grasper_prolog(hand_eye), [hand_eye_offset/4, hand_eye_look/4]).
:- use_module(grasper_prolog(repl),
              [ show_proof/1, show_tuning/1, show_preferences/2, show_rules/2 ]).

:- dynamic trial_record/5.         % Index, Piece, Success, Violation, Tuned

/** <module> Shortcuts of the GRASPER REPL

`grasper repl` starts SWI-Prolog's toplevel in the Python process with the
knowledge base loaded.  These predicates print what people ask about: the
preferences of a parameter with their origins, its current rules, the
latest explanation and tuning proof, and the trial records of a run.

```
?- prefs(opening_width).
?- rules(grasp_faces).
?- proof.  tuning.  trials.  hand_eye.
```
*/

theory_(grasper_domain).

%!  help_grasper is det.
%
%   Print the shortcuts, with the plan parameters the theory declares.
help_grasper :-
    theory_(T),
    findall(P, T:parameter(P, _, _, _), Ps),
    atomic_list_concat(Ps, ', ', PsText),
    print_message(informational, format(
        "GRASPER: prefs, prefs(P), rules(P) for P in ~w;~n\c
         proof, proof(PlanId), tuning, tuning(Id), trials, hand_eye", [PsText])).

%!  prefs is det.
%
%   Print the preferences of every parameter the theory declares.
prefs :- theory_(T), forall(T:parameter(P, _, _, _), show_preferences(T, P)).

%!  prefs(+Param) is det.
%
%   Print Param's preferences with their origins.
prefs(P) :- theory_(T), show_preferences(T, P).

%!  rules(+Param) is det.
%
%   Print Param's current parameter rules.
rules(P) :- theory_(T), show_rules(T, P).

%!  proof is semidet.
%
%   Print the latest plan's explanation; fails if nothing was planned.
proof :- findall(Id, plan_record(Id, _, _, _, _, _), Ids), last(Ids, Id), proof(Id).

%!  proof(+PlanId) is semidet.
proof(Id) :- plan_record(Id, _, _, P, _, _), show_proof(P).

%!  tuning is semidet.
%
%   Print the latest tuning proof; fails if nothing was tuned.
tuning :- findall(Id, tuning_record(_, Id, _, _), Ids), last(Ids, Id), tuning(Id).

%!  tuning(+TuningId) is semidet.
tuning(Id) :- tuning_record(_, Id, _, Tuning), show_tuning(Tuning).

%!  trials is det.
%
%   Print the loaded trial records, one line each.
trials :-
    forall(trial_record(I, Piece, Ok, V, Tuned),
           print_message(informational,
                         format("trial ~w ~w success=~w violation=~w tuned=~w",
                                [I, Piece, Ok, V, Tuned]))).

%!  hand_eye is det.
%
%   Print each workcell's learned camera-to-arm offset (grasper_hand_eye)
%   and how many of its put-back looks it was fitted to.
hand_eye :-
    (   hand_eye_offset(_, _, _, _)
    ->  forall(hand_eye_offset(W, Dx, Dy, N),
               ( aggregate_all(count, hand_eye_look(W, _, _, _), K),
                 print_message(informational,
                               format("workcell ~w: add (~2f, ~2f) mm to what the camera sees \c
                                       (fitted to ~d of its ~d looks)", [W, Dx, Dy, N, K])) ))
    ;   print_message(informational, format("no hand-eye offset learned yet", []))
    ).
