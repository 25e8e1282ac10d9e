/*  Tests of prolog/kb_io.pl (module grasper_kb_io).  Every test works in its
    own temporary folder, never in the repository's kb/.  */
:- use_module(kb_io).
:- use_module(library(plunit)).
:- use_module(library(lists), [member/2, last/2, append/3, numlist/3]).
:- use_module(library(apply), [maplist/2]).
:- use_module(library(janus), [py_call/1]).
:- use_module(library(readutil), [read_file_to_string/3]).
:- use_module(library(filesex), [delete_directory_and_contents/1,
                                 directory_file_path/3]).

:- begin_tests(grasper_kb_io).

                 /*******************************
                 *           FIXTURES           *
                 *******************************/

% A fresh temporary folder per test.
tmp_dir(Dir) :-
    tmp_file(kb_io, Dir),
    make_directory(Dir).

kb_path(Dir, Base, Path) :-
    directory_file_path(Dir, Base, Path).

% Write text byte for byte (no Prolog quoting), as a hand-edited file would be.
write_raw(Path, Text) :-
    setup_call_cleanup(open(Path, write, S, [encoding(utf8)]),
                       write(S, Text),
                       close(S)).

read_raw(Path, Text) :-
    read_file_to_string(Path, Text, [encoding(utf8)]).

% The files in Dir whose name starts with Prefix.
files_with_prefix(Dir, Prefix, Files) :-
    directory_files(Dir, All),
    findall(F, ( member(F, All), atom_concat(Prefix, _, F) ), Files0),
    msort(Files0, Files).

% Run Goal, which must throw a kb_error; return its parts.
kb_error_of(Goal, File, Line, Message, Kept) :-
    catch(Goal, error(kb_error(File, Line, Message), Context), true),
    nonvar(File),
    Context = context(_, kept_as(Kept)).

rendered(Error, Text) :-
    message_to_codes_(Error, Codes),
    string_codes(Text, Codes).

message_to_codes_(Error, Codes) :-
    phrase(prolog:translate_message(Error), Lines),
    with_output_to(codes(Codes),
                   print_message_lines(current_output, '', Lines)).

% Clauses chosen to trip portray_clause/read_term round trips.
tricky_clauses(
    [ num(1.5, -3, -0.25, 1.0e-300, 6.02e23, 123456789012345678901234567890),
      num(-(3), - 1.5, 0.1, 1r3, -0.0),
      num(inf, 1.0Inf),
      atom('it''s', 'Hello World', [], '[]', {}, 'größe', 'A', '\n', ''),
      text("a string", "with \"quotes\" and \\ and\nnewline", "", `codes`),
      nested(f(g(h(i(j([a, [b, [c]], k-v, 1-(-2)])))), p{x: 1, y: [2]})),
      vars(X, Y, X, _Single, f(Y)),
      ops(a:b:c, (x, y ; z -> w), {p, q}, - (-), \+ a, 1 - -1),
      (rule(A, B) :- member(A, B), \+ A == B, B = [_|_]),
      (chain(N, M) :- ( N > 0 -> M is N - 1 ; M = 0 )),
      learned_pref(opening_width, increasing, origin(trial(7), "force", t(1)))
    ]).

                 /*******************************
                 *          ROUND TRIP          *
                 *******************************/

test("save then load gives clauses =@= the originals",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)),
       true(Loaded =@= Clauses) ]) :-
    tricky_clauses(Clauses),
    kb_path(Dir, 'learned.pl', File),
    kb_save(File, ["Round trip"], Clauses),
    kb_load(File, callable, Loaded).

test("shared and distinct variables survive the round trip",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)),
       true(Loaded =@= [f(A, B, A), g(C, C)]) ]) :-
    kb_path(Dir, 'vars.pl', File),
    kb_save(File, [], [f(A, B, A), g(C, C)]),
    kb_load(File, callable, Loaded),
    Loaded \=@= [f(A, A, A), g(C, C)].

test("saving replaces the old content and leaves no temp file",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)),
       true(Left-Loaded == ['new.pl']-[second(2)]) ]) :-
    kb_path(Dir, 'new.pl', File),
    kb_save(File, ["v1"], [first(1)]),
    kb_save(File, ["v2"], [second(2)]),
    kb_load(File, callable, Loaded),
    directory_files(Dir, All),
    subtract_dots(All, Left).

subtract_dots(All, Left) :-
    findall(F, ( member(F, All), F \== '.', F \== '..' ), Left).

test("an empty clause list saves and loads as []",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)),
       true(Loaded == []) ]) :-
    kb_path(Dir, 'empty.pl', File),
    kb_save(File, ["nothing learned yet"], []),
    kb_load(File, callable, Loaded).

test("a file written by kb_save/3 also consults as plain Prolog",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)),
       true(Xs == [1.5, 'it''s', "s"]) ]) :-
    kb_path(Dir, 'consult.pl', File),
    kb_save(File, ["consult me"],
            [kb_io_test_fact(1.5), kb_io_test_fact('it''s'),
             kb_io_test_fact("s")]),
    load_files(kb_io_test_consulted:File, [silent(true)]),
    findall(X, kb_io_test_consulted:kb_io_test_fact(X), Xs).

                 /*******************************
                 *            HEADER            *
                 *******************************/

test("the header block holds the given lines and a generated-by line",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)) ]) :-
    kb_path(Dir, 'head.pl', File),
    kb_save(File, ["GRASPER learned preferences", 'second line',
                   "multi\nline"], [p(1)]),
    kb_header(File, Lines),
    assertion(subsumes_term(["GRASPER learned preferences", "second line",
                             "multi", "line", "" | _], Lines)),
    Generated = "Generated by grasper_kb_io:kb_save/3 on ",
    assertion(( member(L, Lines), sub_string(L, 0, _, _, Generated) )),
    read_raw(File, Text),
    assertion(sub_string(Text, 0, _, _, "% GRASPER learned preferences\n")),
    assertion(sub_string(Text, _, _, _, "\n:- encoding(utf8).\n")),
    assertion(sub_string(Text, _, _, _, "\np(1).\n")).

test("the generated-by line carries an ISO date",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)),
       true(Year == Now) ]) :-
    kb_path(Dir, 'date.pl', File),
    kb_save(File, [], [p]),
    kb_header(File, Lines),
    member(L, Lines),
    sub_string(L, B, _, _, " on "), !,
    B1 is B + 4,
    sub_string(L, B1, 4, _, YearS),
    number_string(Year, YearS),
    get_time(T), stamp_date_time(T, date(Now, _, _, _, _, _, _, _, _), local).

                 /*******************************
                 *        SAVE ARGUMENTS        *
                 *******************************/

test("a directive is not a saveable clause",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)),
       error(domain_error(kb_clause, (:- initialization(halt)))) ]) :-
    kb_path(Dir, 'd.pl', File),
    kb_save(File, [], [ok, (:- initialization(halt))]).

test("a '$VAR' term would not read back, so it is refused",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)),
       error(domain_error(kb_clause, p('$VAR'('X')))) ]) :-
    kb_path(Dir, 'v.pl', File),
    kb_save(File, [], [p('$VAR'('X'))]).

test("a blob would not read back, so it is refused and nothing is written",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)),
       true(Caught-Exists == true-false) ]) :-
    kb_path(Dir, 'b.pl', File),
    stream_property(S, alias(user_input)),
    catch(kb_save(File, [], [p(S)]),
          error(domain_error(kb_clause, p(_)), _),
          Caught = true),
    (   exists_file(File)
    ->  Exists = true
    ;   Exists = false
    ).

test("a variable clause is an instantiation error",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)),
       error(instantiation_error) ]) :-
    kb_path(Dir, 'i.pl', File),
    kb_save(File, [], [_]).

test("a number is not a clause", [error(type_error(callable, 42))]) :-
    kb_save('/nonexistent/x.pl', [], [42]).

test("clauses must be a list", [error(type_error(list, foo))]) :-
    kb_save('/nonexistent/x.pl', [], foo).

test("saving into a missing folder is an existence error",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)),
       error(existence_error(directory, Missing)) ]) :-
    kb_path(Dir, 'no/such', Missing),
    kb_path(Missing, 'x.pl', File),
    kb_save(File, [], [p]).

                 /*******************************
                 *         BAD FILES            *
                 *******************************/

test("a syntax error on line 3 names line 3 and keeps the original bytes",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)) ]) :-
    kb_path(Dir, 'syn.pl', File),
    Bytes = "% header\np(1).\np(2 q).\np(3).\n",
    write_raw(File, Bytes),
    kb_error_of(kb_load(File, callable, _), ErrFile, Line, _Msg, Kept),
    assertion(Line == 3),
    assertion(ErrFile == File),
    assertion(\+ exists_file(File)),
    atom_concat(File, '.corrupt-', KeptPrefix),
    assertion(atom_concat(KeptPrefix, _, Kept)),
    read_raw(Kept, KeptBytes),
    assertion(KeptBytes == Bytes).

test("the message names the file, the line and where the file was kept",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)) ]) :-
    kb_path(Dir, 'msg.pl', File),
    write_raw(File, "p(1).\n\n\np(]).\n"),
    catch(kb_load(File, callable, _), Error, true),
    assertion(nonvar(Error)),
    assertion(subsumes_term(error(kb_error(_, _, _), context(_, kept_as(_))), Error)),
    Error = error(_, context(_, kept_as(Kept))),
    assertion(atom(Kept)),
    rendered(Error, Text),
    format(string(FileLine), "~w:4:", [File]),
    assertion(sub_string(Text, _, _, _, FileLine)),
    assertion(sub_string(Text, _, _, _, "Syntax error")),
    assertion(sub_atom(Text, _, _, _, Kept)).

test("a torn last clause (no full stop) is a syntax error, file kept",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)) ]) :-
    kb_path(Dir, 'torn.pl', File),
    write_raw(File, "p(1).\np(2).\npref(opening_wid"),
    kb_error_of(kb_load(File, callable, _), _, Line, Msg, Kept),
    assertion(Line == 3),
    assertion(sub_string(Msg, _, _, _, "end of file")),
    read_raw(Kept, Bytes),
    assertion(Bytes == "p(1).\np(2).\npref(opening_wid").

test("a validator rejection names the first line of the clause",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)) ]) :-
    kb_path(Dir, 'val.pl', File),
    write_raw(File, "good(1).\ngood(2).\n\n% a comment\nbad(\n  3).\n\c
                     good(4).\n"),
    kb_error_of(kb_load(File, good_clause, _), _, Line, Msg, Kept),
    assertion(Line == 5),
    assertion(sub_string(Msg, _, _, _, "bad(3)")),
    assertion(exists_file(Kept)),
    assertion(\+ exists_file(File)).

good_clause(good(_)).

test("a validator that throws counts as a rejection with its reason",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)) ]) :-
    kb_path(Dir, 'thr.pl', File),
    write_raw(File, "pref(width, 10).\npref(width, ten).\n"),
    kb_error_of(kb_load(File, typed_pref, _), _, Line, Msg, _),
    assertion(Line == 2),
    assertion(sub_string(Msg, _, _, _, "ten")),
    assertion(sub_string(Msg, _, _, _, "integer")).

typed_pref(pref(Name, Value)) :-
    must_be(atom, Name),
    must_be(integer, Value).

test("the validator binds nothing in the loaded clauses",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)),
       true(Loaded =@= [p(_)]) ]) :-
    kb_path(Dir, 'bind.pl', File),
    kb_save(File, [], [p(_)]),
    kb_load(File, =(p(bound)), Loaded).

test("a directive other than encoding is refused on its line",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)) ]) :-
    kb_path(Dir, 'dir.pl', File),
    write_raw(File, ":- encoding(utf8).\np(1).\n:- initialization(halt).\n"),
    kb_error_of(kb_load(File, callable, _), _, Line, Msg, _),
    assertion(Line == 3),
    assertion(sub_string(Msg, _, _, _, "initialization")).

test("an encoding directive is obeyed and left out",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)),
       true(Loaded == [p('größe')]) ]) :-
    kb_path(Dir, 'enc.pl', File),
    write_raw(File, ":- encoding(utf8).\np('größe').\n"),
    kb_load(File, callable, Loaded).

test("a second corrupt file in the same second gets a counter",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)) ]) :-
    kb_path(Dir, 'twice.pl', File),
    write_raw(File, "first(.\n"),
    kb_error_of(kb_load(File, callable, _), _, _, _, Kept1),
    write_raw(File, "second(.\n"),
    kb_error_of(kb_load(File, callable, _), _, _, _, Kept2),
    assertion(Kept1 \== Kept2),
    read_raw(Kept1, B1), read_raw(Kept2, B2),
    assertion(B1-B2 == "first(.\n"-"second(.\n").

test("an existing corrupt name is never overwritten",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)) ]) :-
    kb_path(Dir, 'keep.pl', File),
    write_raw(File, "x(.\n"),
    kb_error_of(kb_load(File, callable, _), _, _, _, Kept),
    files_with_prefix(Dir, 'keep.pl.corrupt-', Corrupt),
    assertion(subsumes_term([_], Corrupt)),
    read_raw(Kept, Bytes),
    assertion(Bytes == "x(.\n").

test("a missing file is an existence error",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)),
       error(existence_error(kb_file, File)) ]) :-
    kb_path(Dir, 'absent.pl', File),
    kb_load(File, callable, _).

test("a missing file has no header either",
     [ error(existence_error(kb_file, '/nonexistent/kb.pl')) ]) :-
    kb_header('/nonexistent/kb.pl', _).

                 /*******************************
                 *             FRESH            *
                 *******************************/

test("fresh moves an existing file aside to .bak-<stamp>, bytes kept",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)) ]) :-
    kb_path(Dir, 'fresh.pl', File),
    kb_save(File, ["learned"], [pref(w, 1)]),
    read_raw(File, Before),
    kb_fresh(File, Kept),
    assertion(\+ exists_file(File)),
    atom_concat(File, '.bak-', Prefix),
    atom_concat(Prefix, Stamp, Kept),
    assertion(atom_length(Stamp, 15)),
    read_raw(Kept, After),
    assertion(After == Before),
    catch(kb_load(File, callable, _),
          error(existence_error(kb_file, _), _), Missing = true),
    assertion(Missing == true).

test("fresh on a missing file does nothing",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)),
       true(Kept-Files == none-[]) ]) :-
    kb_path(Dir, 'none.pl', File),
    kb_fresh(File, Kept),
    kb_fresh(File),
    files_with_prefix(Dir, 'none.pl', Files).

test("fresh twice keeps both backups",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)),
       true(N == 2) ]) :-
    kb_path(Dir, 'twofresh.pl', File),
    kb_save(File, [], [a]),
    kb_fresh(File),
    kb_save(File, [], [b]),
    kb_fresh(File),
    files_with_prefix(Dir, 'twofresh.pl.bak-', Baks),
    length(Baks, N).


                 /*******************************
                 *     LIMITS AND SET CHECKS    *
                 *******************************/

% Text of N nested f( ... ) around a.
nested_text_(N, Text) :-
    length(Opens, N), maplist(=("f("), Opens),
    length(Closes, N), maplist(=(")"), Closes),
    atomic_list_concat(Opens, O), atomic_list_concat(Closes, C),
    format(string(Text), "ok(1).~np(~w~w~w).~n", [O, a, C]).

test("brackets nested 100,000 deep are refused before reading, file kept",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)) ]) :-
    kb_path(Dir, 'deep.pl', File),
    nested_text_(100000, Text),
    write_raw(File, Text),
    kb_error_of(kb_load(File, callable, _), _, Line, Msg, Kept),
    assertion(Line == 2),
    assertion(sub_string(Msg, _, _, _, "nested")),
    read_raw(Kept, Bytes),
    assertion(Bytes == Text).

test("nesting the scanner does not follow is read by a standalone swipl",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)) ]) :-
    kb_path(Dir, 'char.pl', File),
    nested_text_(5000, Text0),
    string_concat("c(0'a).\n", Text0, Text),
    write_raw(File, Text),
    kb_error_of(kb_load(File, callable, _), _, Line, Msg, _),
    assertion(Line == 3),
    assertion(sub_string(Msg, _, _, _, "too deeply")).

test("a shallow file with 0'c syntax loads after the standalone check",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)),
       true(Loaded == [c(0'a), p(f(f(a)))]) ]) :-
    kb_path(Dir, 'charok.pl', File),
    write_raw(File, "c(0'a).\np(f(f(a))).\n"),
    kb_load(File, callable, Loaded).

test("a term nesting deeper than the limit without brackets is refused",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)) ]) :-
    kb_path(Dir, 'ops.pl', File),
    length(As, 20000), maplist(=(a), As),
    atomic_list_concat(As, '+', Sum),
    format(string(Text), "ok.~nsum(~w).~n", [Sum]),
    write_raw(File, Text),
    kb_error_of(kb_load(File, callable, _), _, Line, Msg, _),
    assertion(Line == 2),
    kb_max_term_depth(Max),
    format(string(Expected), "more than ~d levels", [Max]),
    assertion(sub_string(Msg, _, _, _, Expected)).

test("a long list is one level deep and loads",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)),
       true(N == 100000) ]) :-
    kb_path(Dir, 'list.pl', File),
    numlist(1, 100000, L),
    kb_save(File, [], [long(L)]),
    kb_load(File, callable, [long(Back)]),
    length(Back, N).

test("a file larger than the limit is refused and kept",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)) ]) :-
    kb_path(Dir, 'big.pl', File),
    write_raw(File, "p(1).\n"),
    kb_max_file_bytes(Max),
    Size is Max + 1,
    py_call(os:truncate(File, Size)),
    kb_error_of(kb_load(File, callable, _), _, Line, Msg, Kept),
    assertion(Line == 0),
    assertion(sub_string(Msg, _, _, _, "bytes")),
    size_file(Kept, KeptSize),
    assertion(KeptSize == Size).

test("a FIFO is refused without being read or moved",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)) ]) :-
    kb_path(Dir, 'fifo.pl', File),
    py_call(os:mkfifo(File)),
    catch(kb_load(File, callable, _), error(Formal, context(_, kept_as(Kept))), true),
    assertion(subsumes_term(kb_error(_, 0, _), Formal)),
    Formal = kb_error(_, _, Msg),
    assertion(sub_string(Msg, _, _, _, "FIFO")),
    assertion(Kept == none),
    directory_files(Dir, Names),
    assertion(memberchk('fifo.pl', Names)).

test("the set check sees the clauses with their lines, and its problem is the error",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)) ]) :-
    kb_path(Dir, 'set.pl', File),
    write_raw(File, "id(a).\nid(b).\n\nid(a).\n"),
    kb_error_of(kb_load(File, callable, twice_, _), _, Line, Msg, Kept),
    assertion(Line == 4),
    assertion(Msg == "a twice"),
    read_raw(Kept, Bytes),
    assertion(Bytes == "id(a).\nid(b).\n\nid(a).\n").

twice_(Lined, Line, "a twice") :-
    append(_, [_-id(X)|Rest], Lined),
    memberchk(Line-id(X), Rest).

test("clauses that fit together load through kb_load/4",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)),
       true(Loaded == [id(a), id(b)]) ]) :-
    kb_path(Dir, 'setok.pl', File),
    kb_save(File, [], [id(a), id(b)]),
    kb_load(File, callable, twice_, Loaded).

test("a failed write is an ISO error whose context names kb_save/3 and why",
     [ setup(tmp_dir(Dir)), cleanup(delete_directory_and_contents(Dir)) ]) :-
    kb_path(Dir, 'isdir.pl', File),
    make_directory(File),
    catch(kb_save(File, [], [p]), error(Formal, Context), true),
    assertion(Formal == io_error(write, File)),
    assertion(subsumes_term(context(grasper_kb_io:kb_save/3, _), Context)),
    Context = context(_, Why),
    assertion(string(Why)),
    assertion(sub_string(Why, _, _, _, "directory")).

:- end_tests(grasper_kb_io).
