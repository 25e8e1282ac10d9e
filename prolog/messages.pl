/*  Messages of GRASPER's Prolog side (print_message/2 terms grasper(...)).  */

:- module(grasper_messages, []).

:- multifile prolog:message//1.

prolog:message(grasper(text(S))) --> [ '~s'-[S] ].
prolog:message(grasper(no_tuning(Step))) -->
    [ 'No tunable parameter supports the expectation of step ~w'-[Step] ].
prolog:message(grasper(stale_plan(Id))) -->
    [ 'Stored plan ~w no longer follows the theory: dropped'-[Id] ].
prolog:message(error(existence_error(grasp, Target), Context)) -->
    [ 'No grasp exists for ~w in the current scene'-[Target] ],
    grasp_refusal_reason_(Context).

% A refusal's reason (prolog/bridge.pl: the geometry refused the scene).
grasp_refusal_reason_(Context) -->
    { nonvar(Context), Context = context(_, Why), string(Why) }, !,
    [ ': ~s'-[Why] ].
grasp_refusal_reason_(_) --> [].
