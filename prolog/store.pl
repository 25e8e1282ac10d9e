:- module(grasper_store,
          [ learned_file/2,             % +KbDir, -File
            learned_save/3,             % +Theory, +KbDir, -File
            learned_load/2,             % +Theory, +KbDir
            learned_fresh/3,            % +Theory, +KbDir, -KeptAs
            valid_learned_clause/2      % +Theory, +Clause
          ]).
:- use_module(library(lists), [append/3, member/2]).
:- use_module(library(error), [must_be/2]).
:- use_module(grasper_prolog(kb_io), [kb_save/3, kb_load/4, kb_fresh/2]).
:- use_module(grasper_prolog(learned_check),
              [learned_clause_check/2, learned_set_problem/4]).
:- use_module(grasper_prolog(params), [params_snapshot/2, params_restore/2, params_reset/1]).
:- use_module(grasper_prolog(plan), [plans_snapshot/2, plans_restore/2, plans_reset/1,
                                     tuning_record/4]).
:- use_module(grasper_prolog(params), [preference/6, preference_where/4, where_text/2]).

/** <module> Learned knowledge on disk

Everything learned (preferences with their origins, regenerated parameter
rules, generalized plans, tuning proofs) is one readable Prolog snapshot,
`<KbDir>/learned.pl`, written atomically by grasper_kb_io after every
refinement and validated clause by clause when loaded.  A file that does not
load is moved aside by grasper_kb_io (`learned.pl.corrupt-<time>`) and the
error names its file and line; learned_fresh/3 moves the file aside
(`learned.pl.bak-<time>`) so the theory starts from the initial KB.
*/

%!  learned_file(+KbDir, -File) is det.
%
%   The learned-knowledge file of KbDir.

learned_file(Dir, File) :-
    must_be(text, Dir),
    directory_file_path(Dir, 'learned.pl', File).

%!  learned_save(+Theory, +KbDir, -File) is det.
%
%   Write Theory's learned state to KbDir's learned file (atomically).

learned_save(T, Dir, File) :-
    learned_file(Dir, File),
    params_snapshot(T, C1),
    plans_snapshot(T, C2),
    append(C1, C2, Clauses),
    length(Clauses, N),
    format(string(L2), "Theory ~w: ~d clauses (preferences with their origins, regenerated parameter rules, generalized plans, tuning proofs).", [T, N]),
    summary_lines_(T, Summary),
    append(["GRASPER learned knowledge (written by grasper_store; do not edit while a run is going).", L2],
           Summary, Header),
    kb_save(File, Header, Clauses).

% What was learned and why, one line per preference, for a person reading
% the file: the preference, where it holds, the trial and violated
% expectation it came from, and what its tuning proof raised (with the
% conflicts rule 2.2 resolved).
summary_lines_(T, Lines) :-
    findall(Line, summary_line_(T, Line), Lines0),
    (   Lines0 == [] -> Lines = []
    ;   Lines = ["", "What was learned (one line per preference; the clauses below hold the whole record):"|Lines0]
    ).

summary_line_(T, Line) :-
    preference(T, P, Id, R, F, origin(trial(Tr), expectation(E, _), tuning(TId))),
    preference_where(T, P, Id, W), where_text(W, WT),
    (   tuning_record(T, TId, _, tuning(Target, Proofs, _, Values))
    ->  target_text_(Target, Values, TN),
        findall(C, ( member(proof(conflict(C, _, _), _, Sub), Proofs),
                     \+ memberchk(proof(more_room(_, _), _, _), Sub) ), Cs),
        findall(C-D, ( member(proof(conflict(C, _, _), _, Sub), Proofs),
                       memberchk(proof(more_room(_, chosen_by(D)), _, _), Sub) ), Rs),
        (   Cs == [] -> Why0 = ""
        ;   format(string(Why0), "; ~w pulled both ways, resolved by rule 2.2", [Cs])
        ),
        (   Rs == [] -> Why = Why0
        ;   Rs = [C1-D1|_],
            format(string(Why), "~s; ~w pulled both ways and nothing else resolves it: prefer ~w with more room for it",
                   [Why0, C1, D1])
        ),
        format(string(Tuned), "raise PS(~w)~s", [TN, Why])
    ;   Tuned = "tuning record not kept"
    ),
    format(string(Line), "  ~w ~w: ~w from ~q~s -- trial ~w violated ~s; ~w: ~s",
           [P, Id, R, F, WT, Tr, E, TId, Tuned]).

% A goal's name; a test (the most suspect one) with its values at the failure.
target_text_(Target, Values, Text) :-
    (   Target =.. [Op, A, B], memberchk(Op, [lt, le, gt, ge]), is_list(Values)
    ->  maplist(value_of_(Values), [A, B], [VA, VB]),
        format(string(Text), "~w(~w, ~w), the most suspect test", [Op, VA, VB])
    ;   functor(Target, N, _), format(string(Text), "~w", [N])
    ).

value_of_(Values, Q, V) :-
    (   memberchk(Q=V0, Values), number(V0) -> V is round(V0 * 100) / 100 ; V = Q ).

%!  learned_load(+Theory, +KbDir) is det.
%
%   Replace Theory's learned state by KbDir's learned file, or by the initial
%   KB if there is none.
%
%   @error kb_error(File, Line, Message) for a bad file (kept aside).

learned_load(T, Dir) :-
    learned_file(Dir, File),
    (   access_file(File, exist)        % kb_load/4 refuses a folder or FIFO
    ->  kb_load(File, grasper_learned_check:learned_clause_check(T),
                grasper_learned_check:learned_set_problem(T), Clauses),
        params_restore(T, Clauses),
        plans_restore(T, Clauses)
    ;   params_reset(T), plans_reset(T)
    ).

%!  learned_fresh(+Theory, +KbDir, -KeptAs) is det.
%
%   Start Theory from the initial KB: its learned file (if any) is renamed
%   to KeptAs (`none` if there was none); nothing is deleted.

learned_fresh(T, Dir, KeptAs) :-
    learned_file(Dir, File),
    kb_fresh(File, KeptAs),
    params_reset(T),
    plans_reset(T).

%!  valid_learned_clause(+Theory, +Clause) is semidet.
%
%   Clause is a well-formed learned clause of Theory whose goals are all
%   the theory's own (grasper_learned_check:learned_clause_check/2, which
%   says why a clause is not).

valid_learned_clause(T, Clause) :-
    catch(learned_clause_check(T, Clause), error(domain_error(_, _), _), fail).
