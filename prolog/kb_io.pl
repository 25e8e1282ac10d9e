:- module(grasper_kb_io,
          [ % Writing
            kb_save/3,                  % +File, +HeaderLines, +Clauses
            % Reading
            kb_load/3,                  % +File, :Validator, -Clauses
            kb_load/4,                  % +File, :Validator, :SetCheck, -Clauses
            kb_header/2,                % +File, -HeaderLines
            % Limits of a learned file
            kb_max_file_bytes/1,        % -Bytes
            kb_max_term_depth/1,        % -Levels
            % Starting from the initial KB
            kb_fresh/1,                 % +File
            kb_fresh/2                  % +File, -KeptAs
          ]).
:- use_module(library(error),
              [must_be/2, domain_error/2, existence_error/2,
               permission_error/3]).
:- use_module(library(apply), [maplist/2, maplist/3]).
:- use_module(library(pairs), [pairs_values/2]).
:- use_module(library(readutil), [read_line_to_string/2]).
:- use_module(library(janus), [py_call/2]).

:- meta_predicate
    kb_load(+, 1, -),
    kb_load(+, 1, 3, -).

:- multifile
    prolog:message//1.

/** <module> Learned knowledge files: atomic save, validating load, fresh start

A learned-knowledge file under `kb/` is a readable Prolog snapshot: a header
comment block, `:- encoding(utf8).`, then one clause per term as written by
portray_clause/2.  kb_save/3 produces the text here and hands it to Python's
`grasper.atomic:atomic_write_text/2`, which writes a temp file in the same
folder, fsyncs it, renames it over the target and fsyncs the folder (SWI-Prolog
has no fsync; docs/apis.md section 2.2).  A crash leaves the old file or the new
one, never a torn one.

kb_load/3 reads the terms back with read_term/3, checks each with a validator
and, on a syntax error or a rejected clause, moves the file aside to
`File.corrupt-<YYYYmmddTHHMMSS>` (never overwriting, never deleting) and throws
`error(kb_error(File, Line, Message), context(kb_load/3, kept_as(Kept)))`.
kb_fresh/1 moves an existing file aside to `File.bak-<YYYYmmddTHHMMSS>` so the
caller starts from the initial KB without losing what was learned.

```
?- kb_save('kb/learned_prefs.pl', ["Preferences"], [pref(w, 1.5, "why")]),
   kb_load('kb/learned_prefs.pl', callable, Clauses).
Clauses = [pref(w, 1.5, "why")].
```

@see prolog/kb_io.plt for the tests; grasper/atomic.py for the writer.
*/

% Options of every read_term/3 on a learned file; kb_save/3 uses the same
% reader to check that each clause reads back as written.
read_options_([ syntax_errors(error),
                double_quotes(string),
                back_quotes(codes),
                module(grasper_kb_io)
              ]).

                 /*******************************
                 *            SAVING            *
                 *******************************/

%!  kb_save(+File, +HeaderLines:list(string), +Clauses:list) is det.
%
%   Replace File by a readable snapshot of Clauses: a comment block with
%   HeaderLines (atoms or strings; embedded newlines start new comment lines)
%   followed by a generated-by line with the date, `:- encoding(utf8).`, and
%   each clause written by portray_clause/2.  Every clause is checked to read
%   back =@= itself before anything is written.  The write is atomic and
%   durable (see the module comment).
%
%   @error instantiation_error if File, HeaderLines or Clauses is unbound or
%          a clause is a variable.
%   @error type_error(list, Clauses), type_error(text, Line) or
%          type_error(callable, Clause) for arguments of the wrong type.
%   @error domain_error(kb_clause, Clause) if Clause is a directive or query,
%          is cyclic, or would not read back =@= itself (for example it holds
%          a blob or a '$VAR'/1 term).
%   @error existence_error(directory, Dir) if the folder of File is missing.
%   @error permission_error(write, kb_file, File) if Python may not write it.
%   @error io_error(write, File) if writing failed otherwise (a full disk, a
%          read-only file system, File a folder).  These three errors have the
%          context `context(grasper_kb_io:kb_save/3, Why)`, Why a string (the
%          operating system's message), and leave the old file unchanged.

kb_save(File, HeaderLines, Clauses) :-
    must_be(text, File),
    must_be(list(text), HeaderLines),
    must_be(list, Clauses),
    maplist(must_be_saveable_clause_, Clauses),
    absolute_file_name(File, Abs),
    file_directory_name(Abs, Dir),
    (   exists_directory(Dir)
    ->  true
    ;   throw(error(existence_error(directory, Dir),
                    context(grasper_kb_io:kb_save/3, "no such folder")))
    ),
    maplist(clause_text_, Clauses, ClauseTexts),
    header_text_(HeaderLines, Header),
    concat_strings_([Header, "\n:- encoding(utf8).\n\n" | ClauseTexts], Text),
    write_atomically_(Abs, Text).

must_be_saveable_clause_(Clause) :-
    must_be(callable, Clause),
    (   directive_(Clause)
    ->  domain_error(kb_clause, Clause)
    ;   \+ acyclic_term(Clause)
    ->  domain_error(kb_clause, Clause)
    ;   true
    ).

directive_((:- _)).
directive_((?- _)).

% One clause as portray_clause/2 text, refused unless it reads back =@=.
clause_text_(Clause, Text) :-
    with_output_to(string(Text), portray_clause(Clause)),
    read_options_(Options),
    (   catch(setup_call_cleanup(open_string(Text, In),
                                 read_term(In, Back, Options),
                                 close(In)),
              error(syntax_error(_), _), fail),
        Back =@= Clause
    ->  true
    ;   domain_error(kb_clause, Clause)
    ).

header_text_(HeaderLines, Header) :-
    header_comment_(HeaderLines, Comment),
    get_time(Now),
    format_time(string(Date), '%FT%T%z', Now),
    format(string(Header),
           "~s%~n% Generated by grasper_kb_io:kb_save/3 on ~s.~n\c
            % Read back by kb_load/3, which validates every clause.~n",
           [Comment, Date]).

header_comment_(HeaderLines, Comment) :-
    maplist(comment_lines_, HeaderLines, Parts),
    concat_strings_(Parts, Comment).

comment_lines_(Line, Comment) :-
    split_string(Line, "\n", "\r", Pieces),
    maplist(comment_line_, Pieces, Commented),
    concat_strings_(Commented, Comment).

comment_line_("", "%\n") :- !.
comment_line_(Piece, Line) :-
    string_concat("% ", Piece, Line0),
    string_concat(Line0, "\n", Line).

concat_strings_(Parts, String) :-
    atomic_list_concat(Parts, Atom),
    atom_string(Atom, String).

% The Python writer: temp file, fsync, os.replace, folder fsync.  Its
% errors become ISO errors whose context names kb_save/3 and says why.
write_atomically_(Abs, Text) :-
    catch(py_call('grasper.atomic':atomic_write_text(Abs, Text)),
          error(python_error(Class, Value), _),
          save_failed_(Class, Value, Abs)).

save_failed_(Class, Value, Abs) :-
    catch(py_call(str(Value), Why0), _, Why0 = Class),
    atom_string(Why0, Why),
    save_error_(Class, Abs, Formal),
    throw(error(Formal, context(grasper_kb_io:kb_save/3, Why))).

save_error_('PermissionError', Abs, permission_error(write, kb_file, Abs)) :- !.
save_error_('FileNotFoundError', Abs, existence_error(directory, Dir)) :- !,
    file_directory_name(Abs, Dir).
save_error_(_, Abs, io_error(write, Abs)).

                 /*******************************
                 *            LOADING           *
                 *******************************/

%!  kb_load(+File, :Validator, -Clauses:list) is det.
%!  kb_load(+File, :Validator, :SetCheck, -Clauses:list) is det.
%
%   Read every term of File with read_term/3 and return the clauses in file
%   order.  `:- encoding(Enc)` directives are obeyed and left out of Clauses;
%   any other directive or query is refused.  Each clause must satisfy
%   `call(Validator, Clause)`; the call runs under double negation, so it
%   binds nothing, and an error it throws counts as a rejection whose message
%   is kept.  Then `call(SetCheck, LinedClauses, Line, Message)` is asked for
%   a problem of the clauses together (LinedClauses is a list of
%   `Line-Clause`); it fails if there is none (kb_load/3 checks nothing
%   here).  On a syntax error (a torn last clause included), a refused
%   clause or a problem of the set, File is moved aside to
%   `File.corrupt-<YYYYmmddTHHMMSS>` (with `-N` appended if that name exists)
%   and the error below is thrown; the file's bytes are kept unchanged under
%   the new name.
%
%   Limits, so that no file can hang or crash the process (docs/apis.md; an
%   embedded SWI-Prolog cannot survive a C-stack overflow): a learned file
%   is a regular file (not a folder, FIFO or device, which are refused and
%   left in place) of at most kb_max_file_bytes/1 bytes, whose brackets nest
%   at most `grasper.kb_guard.MAX_NESTING` deep (checked before reading, by
%   grasper.kb_guard), and each of whose terms nests at most
%   kb_max_term_depth/1 compound levels (a list counts as one level).
%
%   @error existence_error(kb_file, File) if File does not exist.
%   @error kb_error(File, Line, Message) with context
%          `context(grasper_kb_io:kb_load/4, kept_as(Kept))`: File (absolute)
%          is bad at Line (1-based; the line of the syntax error, or the first
%          line of the refused term; 0 for the whole file); Message is a
%          string saying what is wrong; Kept is where the file now is, or
%          `none` if it was not moved.

kb_load(File, Validator, Clauses) :-
    kb_load(File, Validator, grasper_kb_io:no_set_problem_, Clauses).

kb_load(File, Validator, SetCheck, Clauses) :-
    existing_kb_file_(File, Abs),
    guard_file_(Abs),
    setup_call_cleanup(open(Abs, read, In, [encoding(utf8)]),
                       read_clauses_(In, Validator, Result),
                       close(In)),
    (   Result = ok(Lined)
    ->  (   call(SetCheck, Lined, Line, Message)
        ->  bad_file_(Abs, Line, Message, true)
        ;   pairs_values(Lined, Clauses)
        )
    ;   Result = bad(Line, Message),
        bad_file_(Abs, Line, Message, true)
    ).

no_set_problem_(_, _, _) :- fail.

% Throw the kb_error of a bad file, kept aside first if Keep is true.
bad_file_(Abs, Line, Message, Keep) :-
    (   Keep == true
    ->  keep_aside_(Abs, Kept)
    ;   Kept = none
    ),
    throw(error(kb_error(Abs, Line, Message),
                context(grasper_kb_io:kb_load/4, kept_as(Kept)))).

%!  kb_max_file_bytes(-Bytes:integer) is det.
%!  kb_max_term_depth(-Levels:integer) is det.
%
%   The size limit of a learned file (a 60-trial run writes about 11 kB) and
%   the nesting limit of one of its terms (written terms nest < 20 levels).

kb_max_file_bytes(33554432).
kb_max_term_depth(200).

% The checks of grasper.kb_guard, before the reader sees the file.
guard_file_(Abs) :-
    kb_max_file_bytes(Max),
    current_prolog_flag(executable, Swipl),
    catch(py_call('grasper.kb_guard':learned_file_problem(Abs, Max, Swipl),
                  Problem),
          error(python_error(_, Value), _),
          ( py_call(str(Value), Why),
            Problem = py{line: 0, message: Why, keep: @(false)} )),
    (   Problem == @(none)
    ->  true
    ;   get_dict(line, Problem, Line),
        get_dict(message, Problem, Message0),
        get_dict(keep, Problem, @(Keep)),
        atom_string(Message0, Message),
        bad_file_(Abs, Line, Message, Keep)
    ).

% read_clauses_(+In, +Validator, -Result): ok(Line-Clauses) or bad(Line, Message).
read_clauses_(In, Validator, Result) :-
    read_options_(Options),
    catch(read_term(In, Term, [term_position(Pos) | Options]),
          error(Formal, Context),
          true),
    (   nonvar(Formal)
    ->  syntax_error_line_(Context, In, Line),
        message_to_string_(error(Formal, _), Message),
        Result = bad(Line, Message)
    ;   Term == end_of_file
    ->  Result = ok([])
    ;   stream_position_data(line_count, Pos, Line),
        (   term_problem_(Term, In, Validator, Message)
        ->  Result = bad(Line, Message)
        ;   Term = (:- encoding(_))
        ->  read_clauses_(In, Validator, Result)
        ;   read_clauses_(In, Validator, Result1),
            (   Result1 = ok(Clauses)
            ->  Result = ok([Line-Term | Clauses])
            ;   Result = Result1
            )
        )
    ).

% term_problem_(+Term, +In, :Validator, -Message) succeeds if Term is bad.
term_problem_(Term, _, _, Message) :-
    kb_max_term_depth(Max),
    deeper_than_(Term, Max),
    !,
    format(string(Message),
           "the term nests more than ~d levels deep (~W)",
           [Max, Term, [quoted(true), max_depth(4)]]).
term_problem_(Term, In, Validator, Message) :-
    clause_problem_(Term, In, Validator, Message).

% deeper_than_(+Term, +Max): Term nests more than Max compound levels; the
% elements of a list are one level below it.  Never descends past Max.
deeper_than_(T, Max) :-
    compound(T),
    (   Max =< 0
    ->  true
    ;   M is Max - 1,
        (   T = [_|_]
        ->  list_deeper_(T, M)
        ;   compound_name_arity(T, _, Arity),
            args_deeper_(1, Arity, T, M)
        )
    ).

list_deeper_(L, M) :-
    (   compound(L), L = [H|T]
    ->  (   deeper_than_(H, M)
        ->  true
        ;   list_deeper_(T, M)
        )
    ;   deeper_than_(L, M)
    ).

args_deeper_(I, Arity, T, M) :-
    I =< Arity,
    arg(I, T, A),
    (   deeper_than_(A, M)
    ->  true
    ;   I1 is I + 1,
        args_deeper_(I1, Arity, T, M)
    ).

% clause_problem_(+Term, +In, :Validator, -Message) succeeds if Term is bad.
clause_problem_(Term, _, _, "a variable is not a clause") :-
    var(Term), !.
clause_problem_((:- Directive), In, _, Message) :-
    !,
    (   nonvar(Directive),
        Directive = encoding(Encoding),
        atom(Encoding),
        catch(set_stream(In, encoding(Encoding)), _, fail)
    ->  fail
    ;   format(string(Message),
               "directive ~W is not allowed in a learned file",
               [(:- Directive), [quoted(true), max_depth(10)]])
    ).
clause_problem_((?- Query), _, _, Message) :-
    !,
    format(string(Message), "query ~W is not allowed in a learned file",
           [(?- Query), [quoted(true), max_depth(10)]]).
clause_problem_(Term, _, Validator, Message) :-
    catch(( \+ \+ call(Validator, Term) -> Error = none ; Error = failed ),
          Thrown, Error = thrown(Thrown)),
    validator_message_(Error, Term, Message).

validator_message_(none, _, _) :- !, fail.
validator_message_(failed, Term, Message) :-
    format(string(Message), "the validator rejected ~W",
           [Term, [quoted(true), max_depth(4)]]).
validator_message_(thrown(Thrown), Term, Message) :-
    message_to_string_(Thrown, Why),
    format(string(Message), "the validator rejected ~W: ~s",
           [Term, [quoted(true), max_depth(4)], Why]).

syntax_error_line_(stream(_, Line, _, _), _, Line) :- !.
syntax_error_line_(file(_, Line, _, _), _, Line) :- !.
syntax_error_line_(_, In, Line) :-
    line_count(In, Line).

% message_to_string_(+Term, -Text): Term as print_message/2 would render it.
message_to_string_(Term, Text) :-
    (   catch(phrase(prolog:translate_message(Term), Lines), _, fail)
    ->  with_output_to(string(Text0),
                       print_message_lines(current_output, '', Lines)),
        split_string(Text0, "", "\n ", [Text])
    ;   format(string(Text), "~q", [Term])
    ).

% Keep a bad file under a new name; Kept is `none` if that failed.
keep_aside_(Abs, Kept) :-
    catch(py_call('grasper.atomic':move_aside(Abs, corrupt), Kept0),
          Error,
          ( print_message(warning, Error), Kept0 = none )),
    atom_string(Kept, Kept0).

%!  kb_header(+File, -HeaderLines:list(string)) is det.
%
%   HeaderLines are the comment lines at the top of File without their `% `
%   prefix, including the generated-by lines kb_save/3 adds.  Reading stops
%   at the first line that is not a `%` comment.
%
%   @error existence_error(kb_file, File) if File is not an existing regular
%          file.

% The absolute path of File, which must exist (as a file of any kind: what
% is not a regular file is refused by guard_file_/1 with a message).
existing_kb_file_(File, Abs) :-
    must_be(text, File),
    absolute_file_name(File, Abs),
    (   access_file(Abs, exist)
    ->  true
    ;   existence_error(kb_file, File)
    ).

kb_header(File, HeaderLines) :-
    must_be(text, File),
    absolute_file_name(File, Abs),
    (   exists_file(Abs)
    ->  true
    ;   existence_error(kb_file, File)
    ),
    setup_call_cleanup(open(Abs, read, In, [encoding(utf8)]),
                       header_lines_(In, HeaderLines),
                       close(In)).

header_lines_(In, Lines) :-
    read_line_to_string(In, Line),
    (   Line \== end_of_file,
        string_concat("%", Rest, Line)
    ->  (   string_concat(" ", Text, Rest)
        ->  true
        ;   Text = Rest
        ),
        Lines = [Text | More],
        header_lines_(In, More)
    ;   Lines = []
    ).

                 /*******************************
                 *          FRESH START         *
                 *******************************/

%!  kb_fresh(+File) is det.
%!  kb_fresh(+File, -KeptAs) is det.
%
%   Start from the initial KB: if File exists it is moved aside to
%   `File.bak-<YYYYmmddTHHMMSS>` (with `-N` appended if that name exists),
%   and KeptAs is that absolute path; otherwise nothing happens and KeptAs is
%   `none`.  Nothing is ever deleted.
%
%   @error permission_error(rename, kb_file, File) if File cannot be moved.

kb_fresh(File) :-
    kb_fresh(File, _).

kb_fresh(File, KeptAs) :-
    must_be(text, File),
    absolute_file_name(File, Abs),
    (   exists_file(Abs)
    ->  catch(py_call('grasper.atomic':move_aside(Abs, bak), Kept),
              error(python_error('PermissionError', _), _),
              permission_error(rename, kb_file, File)),
        atom_string(KeptAs, Kept)
    ;   KeptAs = none
    ).

                 /*******************************
                 *           MESSAGES           *
                 *******************************/

prolog:message(error(kb_error(File, Line, Message), Context)) -->
    [ 'Learned KB file ~w:~w: ~s'-[File, Line, Message], nl ],
    kept_message_(Context).

kept_message_(Context) -->
    { nonvar(Context),
      Context = context(_, kept_as(Kept)),
      Kept \== none
    },
    !,
    [ '    The file was kept as ~w (nothing was deleted);'-[Kept], nl,
      '    repair it and rename it back, or go on from the initial KB.' ].
kept_message_(_) -->
    [ '    The file could not be moved aside and was left in place.' ].
