/*  Loader of GRASPER's Prolog side: defines the grasper_prolog path alias
    and loads the domain-independent modules.  It loads modules only.  */

:- module(grasper, []).

:- prolog_load_context(directory, Dir),
   (   user:file_search_path(grasper_prolog, Dir) -> true
   ;   asserta(user:file_search_path(grasper_prolog, Dir))
   ).

:- use_module(grasper_prolog(qcalc), []).
:- use_module(grasper_prolog(scene), []).
:- use_module(grasper_prolog(ebg), []).
:- use_module(grasper_prolog(params), []).
:- use_module(grasper_prolog(tune), []).
:- use_module(grasper_prolog(plan), []).
:- use_module(grasper_prolog(messages), []).
:- use_module(grasper_prolog(store), []).
:- use_module(grasper_prolog(hand_eye), []).   % before repl, which lists its facts
:- use_module(grasper_prolog(repl), []).
:- use_module(grasper_prolog(bridge), []).
:- use_module(grasper_prolog(toplevel), []).
