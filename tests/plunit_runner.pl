%   Run every plunit test file of GRASPER and report per unit.
%
%   Usage (what `make test` does):
%   VIRTUAL_ENV=.venv swipl --on-error=status -g run -t "halt(1)" tests/plunit_runner.pl [FILE.plt ...]
%
%   Without arguments it loads every prolog/*.plt and kb/*.plt (each .plt loads the
%   module it tests).  It prints one line per unit (passed/failed counts), writes
%   recordings/plunit-junit.xml, and halts with status 1 if any test failed or any
%   file failed to load (--on-error=status turns load errors into status 1 too).


:- use_module(library(plunit)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(library(aggregate)).
:- use_module(library(filesex)).

:- dynamic test_result/4.           % Unit, Test, Result, WallSeconds

:- multifile user:message_hook/3.
user:message_hook(plunit(progress(Unit:Test, Result, _Prog, Time)), _, _) :-
    assertz(test_result(Unit, Test, Result, Time.wall)), fail.
user:message_hook(plunit(nondet(_File:_Line, Unit:Test, _)), _, _) :-
    assertz(test_result(Unit, Test, passed, 0.0)), fail.

test_files(Files) :-
    current_prolog_flag(argv, Argv),
    (   Argv \== []
    ->  Files = Argv
    ;   findall(F, ( member(Dir, [prolog, kb]),
                     directory_file_path(Dir, '*.plt', Pattern),
                     expand_file_name(Pattern, Fs), member(F, Fs) ), Files)
    ).

run :-
    test_files(Files),
    (   Files == []
    ->  format(user_error, "plunit: no .plt files found~n", []), halt(1)
    ;   true
    ),
    maplist(load_test_file_, Files),
    (   run_tests(all, [summary(Summary)]) -> true ; Summary = plunit{failed:1} ),
    report_units,
    write_junit('recordings/plunit-junit.xml'),
    Failed = Summary.get(failed, 0),
    Timeout = Summary.get(timeout, 0),
    Passed = Summary.get(passed, 0),
    Bad is Failed + Timeout,
    statistics(errors, LoadErrors),
    format(user_error, "plunit: ~d passed, ~d failed~n", [Passed, Bad]),
    (   LoadErrors > 0
    ->  format(user_error, "plunit: ~d errors while loading or running (see above)~n",
               [LoadErrors])
    ;   true
    ),
    (   Bad =:= 0, LoadErrors =:= 0 -> halt(0) ; halt(1) ).

load_test_file_(File) :-
    format(user_error, "plunit: loading ~w~n", [File]),
    consult(File).

report_units :-
    findall(U, test_result(U, _, _, _), Us0), sort(Us0, Units),
    forall(member(U, Units),
           ( aggregate_all(count, test_result(U, _, passed, _), P),
             aggregate_all(count, (test_result(U, _, R, _), R \== passed), F),
             aggregate_all(sum(T), test_result(U, _, _, T), Wall),
             ( F =:= 0 -> Mark = ok ; Mark = 'FAILED' ),
             format(user_error, "plunit unit ~w: ~d passed, ~d failed (~3f s) ~w~n",
                    [U, P, F, Wall, Mark]) )).

write_junit(File) :-
    catch(write_junit_(File), E, print_message(warning, E)).

write_junit_(File) :-
    file_directory_name(File, Dir), make_directory_path(Dir),
    aggregate_all(count, test_result(_, _, _, _), N),
    aggregate_all(count, (test_result(_, _, R, _), R \== passed), NF),
    setup_call_cleanup(
        open(File, write, S, [encoding(utf8)]),
        ( format(S, '<?xml version="1.0" encoding="UTF-8"?>~n', []),
          format(S, '<testsuite name="plunit" tests="~d" failures="~d">~n', [N, NF]),
          forall(test_result(U, T, R, W), junit_case_(S, U, T, R, W)),
          format(S, '</testsuite>~n', []) ),
        close(S)).

junit_case_(S, U, T, R, W) :-
    format(atom(Name), '~w', [T]), xml_quote_(Name, QName),
    (   R == passed
    ->  format(S, '  <testcase classname="~w" name="~w" time="~4f"/>~n',
               [U, QName, W])
    ;   format(S, '  <testcase classname="~w" name="~w" time="~4f">\c
                   <failure message="~w"/></testcase>~n', [U, QName, W, R])
    ).

xml_quote_(In, Out) :-
    atom_codes(In, Cs), foldl(xml_code_, Cs, Parts, []),
    atomic_list_concat(Parts, Out).
xml_code_(0'<) --> !, ['&lt;'].
xml_code_(0'>) --> !, ['&gt;'].
xml_code_(0'&) --> !, ['&amp;'].
xml_code_(0'") --> !, ['&quot;'].
xml_code_(C) --> { char_code(A, C) }, [A].

