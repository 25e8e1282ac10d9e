/*  Tests of prolog/hand_eye.pl (module grasper_hand_eye).  Every test works
    in its own temporary folder, never in the repository's kb/.  */
:- use_module(grasper).
:- use_module(hand_eye).
:- use_module(library(plunit)).
:- use_module(library(lists), [member/2]).
:- use_module(library(readutil), [read_file_to_string/3]).

:- begin_tests(grasper_hand_eye).

% A fresh temporary KB folder per test, opened.
tmp_dir(Dir) :-
    tmp_file(hand_eye, Dir),
    make_directory(Dir),
    hand_eye_open(Dir, false, none).

files_with_prefix(Dir, Prefix, Files) :-
    directory_files(Dir, All),
    findall(F, ( member(F, All), atom_concat(Prefix, _, F) ), Files).

test(record_then_open_reads_the_same_facts) :-
    tmp_dir(D),
    hand_eye_record(D, "cell A", [[3, -21.3, -3.37], [4, 45.0, -2.5]], [3.3, 0.9, 2], File),
    hand_eye_record(D, cell_b, [[1, 0.0, 0.5]], [-0.4, 0.0, 1], File),
    hand_eye_open(D, false, none),
    findall(W-T-A-M, hand_eye_look(W, T, A, M), Looks),
    assertion(Looks == ['cell A'-3-(-21.3)-(-3.37), 'cell A'-4-45.0-(-2.5), cell_b-1-0.0-0.5]),
    assertion(hand_eye_offset('cell A', 3.3, 0.9, 2)),
    assertion(hand_eye_offset(cell_b, -0.4, 0.0, 1)).

test(record_replaces_only_its_own_workcell) :-
    tmp_dir(D),
    hand_eye_record(D, a, [[1, 0.0, 0.5]], [-0.4, 0.0, 1], _),
    hand_eye_record(D, b, [[2, 0.0, 0.5]], [-0.4, 0.0, 1], _),
    hand_eye_record(D, a, [[5, 90.0, 1.0]], [0.0, -1.0, 1], _),
    hand_eye_open(D, false, _),
    findall(W-T, hand_eye_look(W, T, _, _), Looks),
    assertion(Looks == [b-2, a-5]).

test(the_file_is_readable_prolog_with_a_summary) :-
    tmp_dir(D),
    hand_eye_record(D, w, [[7, 10.0, -1.0]], [1.0, 0.2, 1], File),
    read_file_to_string(File, Text, []),
    assertion(sub_string(Text, _, _, _, "Workcell w: offset (1.00, 0.20) mm from 1 looks")),
    assertion(sub_string(Text, _, _, _, "hand_eye_look(w, 7, 10.0, -1.0).")).

test(a_malformed_look_is_refused_and_nothing_written, [error(type_error(hand_eye_clause, _))]) :-
    tmp_dir(D),
    hand_eye_record(D, w, [[seven, 10.0, -1.0]], [1.0, 0.2, 1], _).

test(only_the_open_kb_is_recorded_into, [error(permission_error(record, hand_eye_file, _))]) :-
    tmp_dir(D1), tmp_dir(_D2),
    hand_eye_record(D1, w, [[1, 0.0, 0.5]], [-0.4, 0.0, 1], _).

test(a_corrupt_file_is_set_aside_with_an_error) :-
    tmp_dir(D),
    hand_eye_file(D, File),
    setup_call_cleanup(open(File, write, S), format(S, "hand_eye_look(w, 1, [).~n", []), close(S)),
    catch(hand_eye_open(D, false, _), error(kb_error(F, _, _), _), true),
    assertion(F == File),
    files_with_prefix(D, 'hand_eye.pl.corrupt-', Kept),
    assertion(Kept = [_]).

test(fresh_sets_the_file_aside) :-
    tmp_dir(D),
    hand_eye_record(D, w, [[1, 0.0, 0.5]], [-0.4, 0.0, 1], _),
    hand_eye_open(D, true, Kept),
    assertion(Kept \== none),
    assertion(\+ hand_eye_look(_, _, _, _)),
    files_with_prefix(D, 'hand_eye.pl.bak-', [_]).

:- end_tests(grasper_hand_eye).
