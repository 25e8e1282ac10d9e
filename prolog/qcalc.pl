:- module(grasper_qcalc,
          [ % Calculation predicates (always succeed on numbers)
            sum/3,                      % +A, +B, -C          C = A + B
            dif/3,                      % +A, +B, -C          C = A - B
            times/3,                    % +A, +B, -C          C = A * B
            min/3,                      % +A, +B, -C          C = min(A, B)
            max/3,                      % +A, +B, -C          C = max(A, B)
            half/2,                     % +A, -H              H = A / 2
            neg/2,                      % +A, -N              N = -A
            mid/3,                      % +A, +B, -M          M = (A + B) / 2
            same/2,                     % +A, -B              B = A
            % Test predicates (designed to fail for some inputs)
            lt/2,                       % +A, +B              A < B
            le/2,                       % +A, +B              A =< B
            gt/2,                       % +A, +B              A > B
            ge/2,                       % +A, +B              A >= B
            % Their qualitative definitions
            calculation_goal/1,         % ?Goal
            test_goal/1,                % ?Goal
            calc_influence/4,           % +Goal, -Out, -In, -Sign
            test_sides/3,               % +Goal, -Small, -Big
            test_margin/2               % +Goal, -Margin
          ]).

/** <module> Named calculation and test predicates with qualitative definitions

The domain theory does arithmetic only through these predicates, so that the
qualitative tuner (grasper_tune) can see every functional relation (paper
section 4).  A *calculation predicate* always succeeds and computes its last
argument(s); its qualitative definition is a set of influences
`calc_influence(Goal, Out, In, Sign)`: Sign is `+` when Out rises with In
(Q+(Out, In)) and `-` when it falls (Q-(Out, In)), e.g. `dif(A, B, C)` gives
Q+(C, A) and Q-(C, B).  `times/3` has a sign only when the other factor is a
number written in the rule (a constant survives generalization).

A *test predicate* can fail; `test_sides(Test, Small, Big)` puts every test in
the normal form "Small below Big" (`ge(A, B)` is `le(B, A)`), and
`test_margin/2` says by how much a ground test holds (negative: violated).

```
?- calc_influence(dif(a, b, c), c, In, S).
In = a, S = (+) ;
In = b, S = (-).
```
*/

                 /*******************************
                 *        CALCULATIONS          *
                 *******************************/

%!  sum(+A:number, +B:number, -C:number) is det.
%!  dif(+A:number, +B:number, -C:number) is det.
%!  times(+A:number, +B:number, -C:number) is det.
%!  min(+A:number, +B:number, -C:number) is det.
%!  max(+A:number, +B:number, -C:number) is det.
%!  half(+A:number, -H:number) is det.
%!  neg(+A:number, -N:number) is det.
%!  mid(+A:number, +B:number, -M:number) is det.
%!  same(+A:number, -B:number) is det.
%
%   The calculation predicates: C is A+B, A-B, A*B, min, max; H is A/2; N is
%   -A; M is the midpoint (A+B)/2; B is A.

sum(A, B, C) :- C is A + B.
dif(A, B, C) :- C is A - B.
times(A, B, C) :- C is A * B.
min(A, B, C) :- C is min(A, B).
max(A, B, C) :- C is max(A, B).
half(A, H) :- H is A / 2.
neg(A, N) :- N is -A.
mid(A, B, M) :- M is (A + B) / 2.
same(A, A).

                 /*******************************
                 *            TESTS             *
                 *******************************/

%!  lt(+A:number, +B:number) is semidet.
%!  le(+A:number, +B:number) is semidet.
%!  gt(+A:number, +B:number) is semidet.
%!  ge(+A:number, +B:number) is semidet.
%
%   The comparison test predicates A < B, A =< B, A > B, A >= B.

lt(A, B) :- A < B.
le(A, B) :- A =< B.
gt(A, B) :- A > B.
ge(A, B) :- A >= B.

                 /*******************************
                 *   QUALITATIVE DEFINITIONS    *
                 *******************************/

%!  calculation_goal(?Goal) is nondet.
%
%   Goal is a call of one of the calculation predicates.

calculation_goal(sum(_, _, _)).
calculation_goal(dif(_, _, _)).
calculation_goal(times(_, _, _)).
calculation_goal(min(_, _, _)).
calculation_goal(max(_, _, _)).
calculation_goal(half(_, _)).
calculation_goal(neg(_, _)).
calculation_goal(mid(_, _, _)).
calculation_goal(same(_, _)).

%!  test_goal(?Goal) is nondet.
%
%   Goal is a call of one of the test predicates.

test_goal(lt(_, _)).
test_goal(le(_, _)).
test_goal(gt(_, _)).
test_goal(ge(_, _)).

%!  calc_influence(+Goal, -Out, -In, -Sign) is nondet.
%
%   The qualitative definition of calculation Goal: Q+(Out, In) when Sign is
%   `+`, Q-(Out, In) when Sign is `-` (the sign of dOut/dIn).  Arguments that
%   are numbers (constants of the rule) are not quantities and yield nothing.

calc_influence(G, Out, In, S) :-
    influence_(G, Out, In, S),
    \+ number(In).

influence_(sum(A, B, C), C, I, +) :- member(I, [A, B]).
influence_(dif(A, _, C), C, A, +).
influence_(dif(_, B, C), C, B, -).
influence_(times(A, B, C), C, A, S) :- number(B), B =\= 0, sign_(B, S).
influence_(times(A, B, C), C, B, S) :- number(A), A =\= 0, sign_(A, S).
influence_(min(A, B, C), C, I, +) :- member(I, [A, B]).
influence_(max(A, B, C), C, I, +) :- member(I, [A, B]).
influence_(half(A, H), H, A, +).
influence_(neg(A, N), N, A, -).
influence_(mid(A, B, M), M, I, +) :- member(I, [A, B]).
influence_(same(A, B), B, A, +).

sign_(X, +) :- X > 0, !.
sign_(_, -).

%!  test_sides(+Test, -Small, -Big) is semidet.
%
%   Test holds when Small is below (or at) Big.

test_sides(lt(A, B), A, B).
test_sides(le(A, B), A, B).
test_sides(gt(A, B), B, A).
test_sides(ge(A, B), B, A).

%!  test_margin(+Test, -Margin:number) is semidet.
%
%   Margin is Big - Small for a ground test: how far its arguments are from
%   the boundary where it would fail.  Fails if Test is not a test goal.

test_margin(Test, Margin) :-
    test_sides(Test, Small, Big),
    Margin is Big - Small.
