:- module(grasper_hand_eye,
          [ hand_eye_file/2,            % +KbDir, -File
            hand_eye_open/3,            % +KbDir, +Fresh, -KeptAs
            hand_eye_record/5,          % +KbDir, +Workcell, +Looks, +Offset, -File
            hand_eye_look/4,            % ?Workcell, ?Trial, ?AxisDeg, ?OffsetMm
            hand_eye_offset/4           % ?Workcell, ?DxMm, ?DyMm, ?Used
          ]).
:- use_module(library(error), [must_be/2, permission_error/3]).
:- use_module(library(apply), [maplist/2, maplist/3]).
:- use_module(library(lists), [member/2, append/3]).
:- use_module(library(aggregate), [aggregate_all/3]).
:- use_module(grasper_prolog(kb_io), [kb_save/3, kb_load/3, kb_fresh/2]).

/** <module> The camera-to-arm offset each workcell learned from its put-back looks

A workcell's camera and arm disagree by a constant offset: where the camera
sees a point is not where the arm goes when told to go there (the camera's
mounting, the arm's joint offsets).  After a grasp whose expectations all
held, the trial loop puts the piece back where it was grasped, releases it
and looks again (grasper/hand_eye.py): the pads centred the piece on the
commanded grasp point along the closing axis, so how far the seen piece's
centre in the pad band lies from that point, along that axis, is one
component of the offset.  These looks and the offset fitted to them are
learned knowledge, kept per workcell in `<KbDir>/hand_eye.pl`, a readable
Prolog snapshot written atomically by grasper_kb_io:

```
hand_eye_offset(Workcell, DxMm, DyMm, Used).    % add to what the camera sees
hand_eye_look(Workcell, Trial, AxisDeg, OffsetMm).
```

The fit (a least-squares estimate, in Python, from the looks) is not
redone here: the offset fact is what the last look left, for a person or
the REPL to read (`?- hand_eye_offset(W, Dx, Dy, N).`).  Nothing here is
read while planning: the trial loop moves the perceived scene by the
offset before it is asserted.
*/

:- dynamic
    hand_eye_look/4,
    hand_eye_offset/4,
    opened_/1.                          % the KbDir whose file the facts are

%!  hand_eye_look(?Workcell, ?Trial:integer, ?AxisDeg:number, ?OffsetMm:number) is nondet.
%
%   After trial Trial of Workcell, the piece put back lay OffsetMm along the
%   closing axis at AxisDeg (table frame, CCW from +x) from where the pads
%   were commanded to centre it, as the camera saw it.

%!  hand_eye_offset(?Workcell, ?DxMm:number, ?DyMm:number, ?Used:integer) is nondet.
%
%   The offset fitted to Used of Workcell's looks (the others were not a
%   centred piece): a point the camera sees at (X, Y) is where the arm goes
%   when told (X + DxMm, Y + DyMm).

%!  hand_eye_file(+KbDir, -File) is det.
%
%   The hand-eye file of KbDir.

hand_eye_file(Dir, File) :-
    must_be(text, Dir),
    directory_file_path(Dir, 'hand_eye.pl', File).

%!  hand_eye_open(+KbDir, +Fresh:boolean, -KeptAs) is det.
%
%   Replace the looks and offsets by KbDir's hand-eye file (none if there is
%   none).  With Fresh `true` the file is renamed to KeptAs first (`none` if
%   there was none); nothing is deleted.
%
%   @error kb_error(File, Line, Message) for a bad file (kept aside as
%          `hand_eye.pl.corrupt-<time>` by grasper_kb_io).

hand_eye_open(Dir, Fresh, KeptAs) :-
    must_be(boolean, Fresh),
    hand_eye_file(Dir, File),
    retractall(hand_eye_look(_, _, _, _)),
    retractall(hand_eye_offset(_, _, _, _)),
    retractall(opened_(_)),
    (   Fresh == true
    ->  kb_fresh(File, KeptAs)
    ;   KeptAs = none,
        (   access_file(File, exist)
        ->  kb_load(File, grasper_hand_eye:valid_clause_, Clauses),
            maplist(assertz, Clauses)
        ;   true
        )
    ),
    assertz(opened_(File)).

%!  hand_eye_record(+KbDir, +Workcell:text, +Looks:list, +Offset, -File) is det.
%
%   Workcell's (an atom or a string) looks become Looks, each `[Trial, AxisDeg, OffsetMm]`, and
%   its offset Offset, `[DxMm, DyMm, Used]`; every workcell's looks and
%   offsets are then written to KbDir's hand-eye file, atomically.  KbDir
%   is the one hand_eye_open/3 opened last (the facts are its file's).
%
%   @error type_error(hand_eye_clause, C) if a look or the offset is not of
%          that form; nothing changes.
%   @error permission_error(record, hand_eye_file, File) if KbDir is not
%          the open one.

hand_eye_record(Dir, Workcell0, Looks, [Dx, Dy, Used], File) :-
    must_be(text, Workcell0), atom_string(Workcell, Workcell0), must_be(list, Looks),
    maplist(look_clause_(Workcell), Looks, New),
    Offset = hand_eye_offset(Workcell, Dx, Dy, Used),
    maplist(must_be_valid_, [Offset|New]),
    hand_eye_file(Dir, File),
    (   opened_(File) -> true ; permission_error(record, hand_eye_file, File) ),
    retractall(hand_eye_look(Workcell, _, _, _)),
    retractall(hand_eye_offset(Workcell, _, _, _)),
    assertz(Offset), maplist(assertz, New),
    findall(hand_eye_offset(W, X, Y, N), hand_eye_offset(W, X, Y, N), Os),
    findall(hand_eye_look(W, T, A, M), hand_eye_look(W, T, A, M), Ls),
    append(Os, Ls, Clauses),
    findall(Line, header_line_(Line), Header),
    kb_save(File, Header, Clauses).

look_clause_(W, [T, A, M], hand_eye_look(W, T, A, M)).

header_line_("GRASPER hand-eye calibration (written by grasper_hand_eye; do not edit while a run is going).").
header_line_("hand_eye_offset(Workcell, Dx, Dy, Used): add (Dx, Dy) mm to what the camera sees to get where").
header_line_("the arm goes; fitted to Used of the workcell's looks.  hand_eye_look(Workcell, Trial, AxisDeg,").
header_line_("OffsetMm): after Trial the piece put back lay OffsetMm from the commanded grasp point along the").
header_line_("closing axis at AxisDeg, as seen (grasper/hand_eye.py).").
header_line_(Line) :-
    aggregate_all(count, hand_eye_look(_, _, _, _), N),
    findall(W-Dx-Dy-U, hand_eye_offset(W, Dx, Dy, U), Os),
    member(W-Dx-Dy-U, Os),
    format(string(Line), "Workcell ~w: offset (~2f, ~2f) mm from ~d looks (~d looks kept in all).",
           [W, Dx, Dy, U, N]).

must_be_valid_(C) :-
    (   valid_clause_(C) -> true
    ;   must_be(hand_eye_clause, C)
    ).

:- multifile error:has_type/2.
error:has_type(hand_eye_clause, C) :- valid_clause_(C).

%!  valid_clause_(+Clause) is semidet.
%
%   Clause is one the hand-eye file may hold.

valid_clause_(hand_eye_offset(W, Dx, Dy, N)) :-
    atom(W), number(Dx), number(Dy), integer(N), N >= 0.
valid_clause_(hand_eye_look(W, T, A, M)) :-
    atom(W), integer(T), number(A), number(M).
