:- module(grasper_tune,
          [ tune/5,                     % +Theory, +Proof, +GenProof, +Justification, -Tuning
            tuning_quantity_values/2,   % +Tuning, -Values
            suspect_ranking/2,          % +Tuning, -Ranking
            suspect_ranking_lines/2,    % +Tuning, -Lines
            unexplained_summary/2       % +Tuning, -Text
          ]).
:- use_module(library(apply), [maplist/3, maplist/4, foldl/4, include/3]).
:- use_module(library(lists), [member/2, append/3, nth1/3]).
:- use_module(library(pairs), [pairs_values/2]).
:- use_module(grasper_prolog(qcalc),
              [calc_influence/4, test_goal/1, test_sides/3, test_margin/2]).

:- dynamic
    node_/5,        % Session, Id, GenGoal, Kind, ChildIds
    inf_/4,         % Session, Out, In, Sign     Q+(Out, In) / Q-(Out, In)
    infdef_/4,      % Session, Out, In, Goal     the leaf defining the influence
    da_/3,          % Session, Quantity, Leaf
    pp_/3,          % Session, Quantity, Param
    value_/3,       % Session, Quantity, SpecificValue
    plausible_test_/2, % Session, TestId     within its error bound at the failure
    movable_/3.     % Session, Quantity, Direction   the parameter has room that way

/** <module> Qualitative tuning proofs (paper section 4)

tune/5 takes the specific and the generalized proof of a plan and the goal
that justified a violated expectation, and proves how to raise the
probability of success of that goal, PS_up, by moving a plan parameter.

  1. The generalized proof is made ground: each variable becomes a quantity
     `'Q<n>'`; the specific proof gives each quantity its value.
  2. Influences Q+(x, y) / Q-(x, y) come from the calculation leaves
     (grasper_qcalc's qualitative definitions) and the theory's declarations
     for its foreign predicates (influence/4); DA(q) from the theory's
     data_approximate/2; PP(q) from the parameter goals of the proof.
  3. The proof uses the four rule categories:
     - *general qualitative inference*: Q_up(q) <= PP(q), Q_down(q) <= PP(q);
       influence chains Q+(x,z) <= Q+(x,y), Q+(y,z) (signs multiply, and all
       paths between two quantities must agree); PQ+(p,y) <= PQ+(p,x),
       Q+(x,y) and PQ+(p,y) <= PQ-(p,x), Q-(x,y) (and mirrored for PQ-);
     - *qualitative predicate definitions*: the Q+/Q- facts of each leaf;
     - *approximation definition rules*, for a test in the normal form
       Small =< Big: PQ+(t, Big) <= DA-influenced(Small or Big), not
       Q(Small, Big); PQ-(t, Small) <= DA-influenced(Small or Big), not
       Q(Big, Small).  A test is lifted to a quantity y only if every one of
       its arguments that y influences pushes the same way;
     - *qualitative probability rules*: PS_up(p) <= PQ+(p,q), Q_up(q);
       PS_up(p) <= PQ-(p,q), Q_down(q); and rule 2.2: PQ+(p1,q) <=
       ANT(p1,p2), PQ+(p2,q), and no other antecedent x of p1 is PQ-(x,q).
       The side condition is checked soundly: no test anywhere under x may be
       PQ-(., q) (an antecedent whose own tests disagree could otherwise pass).
  4. The (parameter, direction) pairs are the uses of Q_up/Q_down <= PP,
     for a parameter that has room in that direction: its value at the
     failure lies below L_high(C) (for Q_up) or above L_low(C) (for
     Q_down) in the failure's context.  A parameter already at its bound
     cannot raise anything's probability of success.

**Only tests that may have been falsified count.**  A test whose margin at
the failure lies beyond the error bound of the data approximations it
depends on (see below) cannot have been made false by them: under the
paper's model of external data approximations it held, and a small move of
a parameter keeps it holding.  So the proofs above use only the
*plausibly falsified* tests: a test supports PQ+/PQ- of its goal only if it
is one, and only such a test can violate rule 2.2's side condition.  An
isolated piece's stub is thus explained by the object tests alone (the
neighbour test, a metre of margin, neither supports nor blocks), and a stub
beside a neighbour by whichever of the object and neighbour tests were
tight.

If the plausible tests exist but none of them leads to a parameter that can
move (a slip on near-parallel faces: the overlap, a data approximation, is
within its bound, the face angle is not), the proof falls back to the
paper's rule over every test under the justification, recorded as
`every_test(Goal)`.

**Conflicts.**  When the plausible tests under the justification pull one
parameter both ways (clearing the object wants a wider opening, clearing
the neighbour a narrower one), rule 2.2 fails for it in both directions;
the proof then goes on to the parameters for which it holds (moving the
pads along the faces, away from the neighbour, raises the neighbour test
and lowers no object test), and records each conflict as
`conflict(Param, raised_by(Tests), lowered_by(Tests))` with
`resolved_by(Tuned)`, in the proof's text and graph.

**Most suspect test: relative margins (paper 2.1).**  When PS_up of the
justification cannot be proved for any parameter (typically because its
tests pull one parameter both ways: clearing the object wants a wider
opening, clearing a neighbour a narrower one), the tuner asks which test
under the justification the real world most probably falsified.  Sensed
values are external data approximations whose error, under the paper's
model, is ever less probable the larger it is; so what makes a test
suspect is its margin *relative to the error bound of the DA quantities it
depends on*, not its raw margin:

  - margin M: Big - Small of the test in the specific proof (its units);
  - bound of an argument: the largest declared bound among the DA
    quantities it is or depends on through the influence chains above
    (0 if none; `unknown` if one of them has no declared bound); the
    bound of a DA quantity comes from the theory's
    `data_approximation_bound(Goal, Quantity, Bound)` beside its
    `data_approximate/2`, in the quantity's own units;
  - bound B of the test: the sum of the bounds of its two sides (Small and
    Big); relative margin R = M / B.
  - the test is *plausibly falsified* iff B > 0 and M =< B (R =< 1), or B
    is `unknown` (nothing rules it out).  A test with B = 0 depends on no
    data approximation and is never a suspect.

Suspects are tried in order of R (smallest first; tests with an unknown
bound after those with a known one, by M), and the tuning proof is built
for the first one whose PS_up can be proved, unless another plausible test
is as suspect (R within 0.1 of it) and would tune one of the same
parameters the other way: then the evidence cannot tell which test the
world falsified (beside a neighbour, an opening midway between the
object's and the neighbour's failure points has equal margins both ways)
and nothing is tuned at that parameter.  If the theory declares that a
discrete parameter of the plan sets up that parameter's context
(`choice_setting/5`: the face pair sets up the opening), more room for it
raises the probability of both tests at once: the proof records
`conflict(Param, raised_by(..), lowered_by(..))` with
`more_room(Param, chosen_by(Discrete))`, and Tuned is
`[Discrete-room(Param)]` (grasper_plan posts a room preference:
prefer candidates with more room than this failure's).  Otherwise the
failure is *unexplained*; the proof records the whole
ranking as `Test-relative_margin(M, B, R)` (R `infinite` when B = 0).  If
no test under the justification is plausibly falsified the failure is
*unexplained*: nothing is tuned, and tune/5 returns
`unexplained(Justification, Ranking, Values)` instead.  Nothing else
chooses the parameter.

The bounds combine as a first-order approximation: influence chains carry
signs, not gains, so a bound passes along a chain unchanged (exact for
sum/dif/same/neg, conservative for half and for times by a factor of
magnitude at most 1, optimistic for larger factors); errors of several DA
quantities behind one side are not added (a side is as uncertain as its
worst input), while the two sides of a test, usually sensed apart (the
object and a neighbour, or a reading and a parameter), are added.
*/

%!  tune(+Theory, +Proof, +GenProof, +Justification, -Tuning) is semidet.
%
%   Tuning is `tuning(Target, TuningProof, Tuned, Quantities)`: the goal
%   whose PS_up was proved (the justification or its most suspect test),
%   the proof term, the list of `Param-Direction` (`increase`/`decrease`)
%   and the `Name=Value` list of the quantities' specific values.  Or,
%   when PS_up of the justification cannot be proved and no test under it
%   is plausibly falsified (see the module doc), `unexplained(Goal,
%   Ranking, Quantities)`: nothing is to be tuned.  Justification is the
%   general goal (a subterm of GenProof) that justified the failed
%   expectation.  Fails if no parameter can be tuned otherwise (no test
%   under the justification, or no plausible suspect whose PS_up can be
%   proved).

tune(T, Proof, GenProof, Just, Tuning) :-
    gensym(tune_, S),
    setup_call_cleanup(
        true,
        tune_(S, T, Proof, GenProof, Just, Tuning),
        cleanup_(S)).

cleanup_(S) :-
    retractall(node_(S, _, _, _, _)), retractall(inf_(S, _, _, _)),
    retractall(infdef_(S, _, _, _)), retractall(da_(S, _, _)),
    retractall(pp_(S, _, _)), retractall(value_(S, _, _)),
    retractall(plausible_test_(S, _)), retractall(movable_(S, _, _)).

tune_(S, T, Proof, GenProof, Just0, Tuning) :-
    copy_term(GenProof-Just0, GP-Just),
    flatten_(GP, Proof, T, Nodes, []),
    term_variables(GP-Just, Vars),
    foldl(name_quantity_, Vars, 1, _),
    maplist(assert_node_(S), Nodes),
    record_values_(S, Nodes),
    record_marks_(S, T, Nodes),
    once(( member(n(JId, JG, _, _, _), Nodes), JG == Just )),
    suspects_(S, T, JId, Nodes, Ranked),
    forall(( member(s(_, TId, _, RM), Ranked), plausible_(RM) ),
           assertz(plausible_test_(S, TId))),
    findall(G-RM, member(s(_, _, G, RM), Ranked), Ranking),
    findall(Q=V, value_(S, Q, V), Values),
    (   ps_up_all_(S, T, JId, Proofs0, Tuned0), Proofs0 \== []
    ->  conflicts_(S, T, JId, Tuned0, Conflicts),
        append(Conflicts, Proofs0, Proofs),
        Tuning = tuning(Just, Proofs, Tuned0, Values)
    ;   Ranked \== [],
        (   member(s(_, TId, TG, RM), Ranked), plausible_(RM),
            ps_up_all_(S, T, TId, Proofs, Tuned), Proofs \== []
        ->  (   equally_suspect_opposite_(S, T, Ranked, TId, RM, Tuned)
            ->  (   room_tuning_(S, T, JId, Just, Values, equally_suspect, Tuning0)
                ->  Tuning = Tuning0
                ;   Tuning = unexplained(Just, Ranking, Values)
                )
            ;   Tuning = tuning(TG, [proof(most_suspect(TG, RM),
                                           suspect_ranking(Ranking), Proofs)],
                                Tuned, Values)
            )
        ;   \+ ( member(s(_, _, _, RM), Ranked), plausible_(RM) )
        ->  Tuning = unexplained(Just, Ranking, Values)
        ;   room_tuning_(S, T, JId, Just, Values, no_room, Tuning0)
        ->  Tuning = Tuning0
        ;   % tests within their bounds exist, but none leads to a parameter
            % that can move: the paper's rule over every test under the
            % justification (e.g. a slip on near-parallel faces: the face
            % angle is tuned although its margin was beyond its bound)
            forall(test_under_(S, JId, TId2), assertz(plausible_test_(S, TId2))),
            ps_up_all_(S, T, JId, Proofs, Tuned), Proofs \== [],
            Tuning = tuning(Just, [proof(every_test(Just), no_plausible_test_tunes,
                                         Proofs)], Tuned, Values)
        )
    ).

% equally_suspect_opposite_(S, T, Ranked, TId, RM, Tuned): another plausible
% test, as suspect as the most suspect one (relative margins within
% suspect_tie_/1), would tune one of the same parameters the other way: the
% evidence does not say which the world falsified, so nothing is tuned.
equally_suspect_opposite_(S, T, Ranked, TId, relative_margin(_, _, R1), Tuned) :-
    number(R1), suspect_tie_(Eps),
    member(s(_, TId2, _, RM2), Ranked), TId2 \== TId, plausible_(RM2),
    RM2 = relative_margin(_, _, R2), number(R2), abs(R2 - R1) =< Eps,
    ps_up_all_(S, T, TId2, _, Tuned2),
    member(P-D1, Tuned), member(P-D2, Tuned2), D1 \== D2, !.

% room_tuning_(S, T, JId, Just, Values, Why, Tuning): the plausible tests
% under the justification pull a parameter P both ways, and nothing else
% resolves it (Why: `equally_suspect`, the tests are as suspect as each
% other; `no_room`, P cannot move either way and no other parameter can
% help).  If the plan's discrete parameter D sets up P's context (the
% theory's choice_setting/5), a candidate of D at which P has more room
% raises the probability of both: Tuned is `[D-room(P)]`.
room_tuning_(S, T, JId, Just, Values, Why,
             tuning(Just, [proof(conflict(P, raised_by(Ups), lowered_by(Downs)),
                                 qualitative_probability(Why),
                                 [proof(more_room(P, chosen_by(D)), qualitative_probability(room),
                                        [proof(pp_choice(D, P), plan_parameter, [])])])],
                    [D-room(P)], Values)) :-
    current_predicate(T:choice_setting/5),
    T:choice_setting(D, _, P, _, _),
    T:parameter(D, discrete, _, _),
    once(pp_(S, _, D)),
    pp_(S, Y, P),
    pulling_tests_(S, T, JId, Y, +, Ups), Ups \== [],
    pulling_tests_(S, T, JId, Y, -, Downs), Downs \== [], !.

suspect_tie_(0.1).          % relative margins this close are equally suspect

name_quantity_(V, N, N1) :- format(atom(V), 'Q~d', [N]), N1 is N + 1.

                 /*******************************
                 *        PROOF STRUCTURE       *
                 *******************************/

% flatten_(+Gen, +Spec, +T, -Nodes, ?Tail): pair general and specific trees
% into n(Id, GenGoal, SpecGoal, Kind, ChildIds) records.
flatten_(Gen, Spec, T, [n(Id, GG, SG, Kind, Ids)|Ns0], Ns) :-
    gensym(n, Id),
    gen_parts_(Gen, GG, GCs),
    spec_parts_(Spec, SG, SCs),
    kind_(T, Gen, GG, Kind),
    (   GCs == [] -> Ids = [], Ns0 = Ns
    ;   flatten_children_(GCs, SCs, T, Ids, Ns0, Ns)
    ).

flatten_children_([], _, _, [], Ns, Ns).
flatten_children_([G|Gs], [S|Ss], T, [Id|Ids], Ns0, Ns) :-
    Ns0 = [n(Id, _, _, _, _)|_],
    flatten_(G, S, T, Ns0, Ns1),
    flatten_children_(Gs, Ss, T, Ids, Ns1, Ns).

gen_parts_(node(_, G, Cs), G, Cs).
gen_parts_(leaf(G), G, []).
gen_parts_(param(_, G), G, []).

spec_parts_(node(_, G, Cs), G, Cs).
spec_parts_(leaf(G), G, []).
spec_parts_(pnode(_, _, _, G, _), G, []).
spec_parts_(all(G, _), G, []).

kind_(_, node(_, _, _), _, rule) :- !.
kind_(T, param(P, _), _, param(P)) :- !, T = T.
kind_(T, leaf(_), G, test) :- test_form_(T, G, _, _), !.
kind_(_, leaf(_), _, leaf).

test_form_(T, G, Small, Big) :-
    (   test_goal(G) -> test_sides(G, Small, Big)
    ;   catch(T:test_definition(G, Cmp), _, fail), test_sides(Cmp, Small, Big)
    ).

assert_node_(S, n(Id, G, _, K, Cs)) :- assertz(node_(S, Id, G, K, Cs)).

record_values_(S, Nodes) :-
    forall(( member(n(_, G, SG, _, _), Nodes), nonvar(SG),
             G =.. [_|GAs], SG =.. [_|SAs], same_length_(GAs, SAs),
             nth1(I, GAs, Q), atom(Q), sub_atom(Q, 0, 1, _, 'Q'),
             nth1(I, SAs, V), number(V), \+ value_(S, Q, _) ),
           assertz(value_(S, Q, V))).

same_length_(A, B) :- length(A, N), length(B, N).

record_marks_(S, T, Nodes) :-
    forall(member(n(_, G, SG, K, _), Nodes), mark_(S, T, G, SG, K)).

mark_(S, T, G, SG, K) :-
    (   K == leaf, calc_like_(G)
    ->  forall(calc_influence(G, O, I, Sg), add_inf_(S, O, I, Sg, G))
    ;   true
    ),
    forall(catch(T:influence(G, O, I, Sg), _, fail), add_inf_(S, O, I, Sg, G)),
    forall(catch(T:data_approximate(G, Q), _, fail),
           ( quantity_(Q) -> assertz(da_(S, Q, G)) ; true )),
    (   K = param(P), T:parameter(P, _, Tmpl, QV), copy_term(Tmpl-QV, G-Q),
        quantity_(Q)
    ->  assertz(pp_(S, Q, P)),
        forall(room_(T, P, SG, Dir), assertz(movable_(S, Q, Dir)))
    ;   true
    ).

% room_(+T, +P, +SpecGoal, -Dir): parameter P, as chosen in SpecGoal, can
% still move in direction Dir within its bounds L_low(C)..L_high(C) there
% (Q_up(q) <= PP(q) needs room above q; a bound it cannot be evaluated at
% does not stop it).
room_(T, P, SG, Dir) :-
    T:parameter(P, _, Tmpl, QV), copy_term(Tmpl-QV, SG-V),
    member(Dir-Bound, [increase-l_high, decrease-l_low]),
    (   number(V), grasper_params:eval_expr(T, P, SG, Bound, BV), number(BV)
    ->  (   Dir == increase -> V < BV - 1.0e-6 ; V > BV + 1.0e-6 )
    ;   true
    ).

calc_like_(G) :- catch(grasper_qcalc:calculation_goal(G), _, fail).

add_inf_(S, O, I, Sg, G) :-
    (   quantity_(O), quantity_(I), O \== I
    ->  assertz(inf_(S, O, I, Sg)), assertz(infdef_(S, O, I, G))
    ;   true
    ).

quantity_(Q) :- atom(Q), sub_atom(Q, 0, 1, _, 'Q').

                 /*******************************
                 *       INFLUENCE CHAINS       *
                 *******************************/

% influenced_(S, X, Y, Sign, Proof): X depends on Y with a unique Sign.
influenced_(S, X, Y, Sign, Proof) :-
    findall(Sg-P, chain_(S, X, Y, Sg, [X], P), Chains),
    Chains = [Sign-Proof|_],
    forall(member(Sg2-_, Chains), Sg2 == Sign).

chain_(S, X, Y, Sg, _, proof(q(Sg, X, Y), qualitative_predicate_definition(G), [])) :-
    inf_(S, X, Y, Sg), once(infdef_(S, X, Y, G)).
chain_(S, X, Y, Sg, Seen, proof(q(Sg, X, Y), general_qualitative_inference, [P1, P2])) :-
    inf_(S, X, Z, S1), Z \== Y, \+ memberchk(Z, Seen),
    once(infdef_(S, X, Z, G)),
    P1 = proof(q(S1, X, Z), qualitative_predicate_definition(G), []),
    chain_(S, Z, Y, S2, [Z|Seen], P2),
    mult_(S1, S2, Sg).

depends_(S, X, Y) :- chain_(S, X, Y, _, [X], _), !.

mult_(+, +, +).
mult_(+, -, -).
mult_(-, +, -).
mult_(-, -, +).

opp_(+, -).
opp_(-, +).

% da_influenced_(S, Q, Proof): Q is DA or depends on a DA quantity.
da_influenced_(S, Q, proof(da(Q), approximation_definition, [proof(data_approximate(G), declared, [])])) :-
    da_(S, Q, G), !.
da_influenced_(S, Q, proof(da_influenced(Q), general_qualitative_inference,
                           [proof(da(D), approximation_definition,
                                  [proof(data_approximate(G), declared, [])]),
                            Chain])) :-
    da_(S, D, G),
    once(chain_(S, Q, D, _, [Q], Chain)), !.

                 /*******************************
                 *   PROBABILITY OF SUCCESS     *
                 *******************************/

ps_up_all_(S, T, Id, Proofs, Tuned) :-
    findall(P-(Param-Dir), ps_up_(S, T, Id, P, Param, Dir), Pairs),
    pairs_keys_values_(Pairs, Proofs, Tuned).

pairs_keys_values_([], [], []).
pairs_keys_values_([K-V|T], [K|Ks], [V|Vs]) :- pairs_keys_values_(T, Ks, Vs).

ps_up_(S, T, Id, proof(ps_up(G), qualitative_probability, [PQ, QP]), Param, Dir) :-
    node_(S, Id, G, _, _),
    pp_(S, Y, Param),
    member(Sign-Dir-QDir, [(+)-increase-q_up, (-)-decrease-q_down]),
    movable_(S, Y, Dir),
    once(pq_(S, T, Id, Y, Sign, PQ)),
    QD =.. [QDir, Y],
    QP = proof(QD, general_qualitative_inference,
               [proof(pp(Y, Param), plan_parameter, [])]).

% pq_(S, T, Id, Y, Sign, Proof): PQ<Sign>(goal of Id, Y).
pq_(S, T, Id, Y, Sign, Proof) :-
    node_(S, Id, G, K, Cs),
    (   K == test -> plausible_test_(S, Id), pq_test_(S, T, G, Y, Sign, Proof)
    ;   K == rule -> pq_rule_(S, T, Id, G, Cs, Y, Sign, Proof)
    ).

pq_rule_(S, T, _Id, G, Cs, Y, Sign, Proof) :-
    opp_(Sign, Opp),
    member(C, Cs),
    pq_(S, T, C, Y, Sign, PC),
    forall(( member(X, Cs), X \== C ), \+ some_test_(S, T, X, Y, Opp)), !,
    node_(S, C, CG, _, _),
    findall(XG, ( member(X, Cs), X \== C, node_(S, X, XG, _, _) ), Others),
    Proof = proof(pq(Sign, G, Y), qualitative_probability('2.2'),
                  [ proof(ant(G, CG), antecedent, []), PC,
                    proof(no_antecedent_opposes(Opp, Others, Y),
                          qualitative_probability('2.2 side condition'), []) ]).

some_test_(S, T, Id, Y, Sign) :-
    node_(S, Id, G, K, Cs),
    (   K == test -> plausible_test_(S, Id), pq_test_(S, T, G, Y, Sign, _)
    ;   member(C, Cs), some_test_(S, T, C, Y, Sign)
    ), !.

pq_test_(S, T, G, Y, Sign, Proof) :-
    test_form_(T, G, Small, Big),
    findall(Sg-P, arg_effect_(S, G, Small, Big, Y, Sg, P), Effects),
    Effects = [Sign-Proof|_],
    forall(member(S2-_, Effects), S2 == Sign).

% The effect on PS of test G of raising Y through one of its arguments.
arg_effect_(S, G, Small, Big, Y, Sign, Proof) :-
    member(Side-Arg-ArgSign, [big-Big-(+), small-Small-(-)]),
    quantity_(Arg),
    approx_(S, G, Side, Small, Big, ApproxProof),
    (   Arg == Y
    ->  Sign = ArgSign, Proof = ApproxProof
    ;   influenced_(S, Arg, Y, ISign, Chain),
        mult_(ArgSign, ISign, Sign),
        Proof = proof(pq(Sign, G, Y), general_qualitative_inference,
                      [ApproxProof, Chain])
    ).

approx_(S, G, big, Small, Big,
        proof(pq(+, G, Big), approximation_definition, [DA])) :-
    ( da_influenced_(S, Small, DA) -> true ; da_influenced_(S, Big, DA) ),
    \+ ( quantity_(Small), depends_(S, Small, Big) ).
approx_(S, G, small, Small, Big,
        proof(pq(-, G, Small), approximation_definition, [DA])) :-
    ( da_influenced_(S, Big, DA) -> true ; da_influenced_(S, Small, DA) ),
    \+ ( quantity_(Big), depends_(S, Big, Small) ).

                 /*******************************
                 *           CONFLICTS          *
                 *******************************/

% conflicts_(S, T, JId, Tuned, Proofs): for each parameter that the
% plausible tests under the justification pull both ways (some PQ+, some
% PQ-, so rule 2.2's side condition fails for it in either direction), a
% node `conflict(Param, raised_by(Ups), lowered_by(Downs))` showing the
% conflict and `resolved_by(Tuned)`: the parameters rule 2.2 found instead.

conflicts_(S, T, JId, Tuned, Proofs) :-
    findall(P, ( pp_(S, _, P), \+ memberchk(P-_, Tuned) ), Ps0),
    sort(Ps0, Ps),
    findall(proof(conflict(P, raised_by(Ups), lowered_by(Downs)),
                  qualitative_probability('2.2 side condition fails both ways'),
                  [proof(resolved_by(Tuned), qualitative_probability('2.2'), [])]),
            ( member(P, Ps), pp_(S, Y, P),
              pulling_tests_(S, T, JId, Y, +, Ups), Ups \== [],
              pulling_tests_(S, T, JId, Y, -, Downs), Downs \== [] ),
            Proofs).

pulling_tests_(S, T, JId, Y, Sign, Goals) :-
    findall(G, ( test_under_(S, JId, Id), plausible_test_(S, Id),
                 node_(S, Id, G, _, _), once(pq_test_(S, T, G, Y, Sign, _)) ),
            Goals).

                 /*******************************
                 *           SUSPECTS           *
                 *******************************/

% suspects_(+S, +T, +JId, +Nodes, -Ranked): the tests under JId as
% s(Key, Id, GenGoal, relative_margin(M, B, R)), most suspect first (the
% module doc): plausible ones by R, then those of unknown bound by M, then
% the others by R, those of bound 0 last.  The sort is stable, so ties keep
% the proof's order.
suspects_(S, T, JId, Nodes, Ranked) :-
    findall(Id, test_under_(S, JId, Id), Ids),
    findall(Key-s(Key, Id, G, RM),
            ( member(Id, Ids), member(n(Id, G, SG, _, _), Nodes),
              spec_margin_(T, SG, M),
              test_bound_(S, T, G, B),
              relative_margin_(M, B, RM),
              rank_key_(RM, Key) ),
            Pairs),
    keysort(Pairs, Sorted),
    pairs_values(Sorted, Ranked).

test_under_(S, Id, Id) :- node_(S, Id, _, test, _).
test_under_(S, Id, T) :- node_(S, Id, _, rule, Cs), member(C, Cs), test_under_(S, C, T).

spec_margin_(T, SG, M) :-
    (   test_margin(SG, M) -> true
    ;   catch(T:test_definition(SG, Cmp), _, fail), test_margin(Cmp, M)
    ).

% test_bound_(+S, +T, +Test, -Bound): the sum of its sides' bounds.
test_bound_(S, T, G, B) :-
    test_form_(T, G, Small, Big),
    arg_bound_(S, T, Small, B1),
    arg_bound_(S, T, Big, B2),
    add_bound_(B1, B2, B).

% arg_bound_(+S, +T, +Arg, -Bound): the largest bound among the DA
% quantities Arg is or depends on (0 if none, unknown if one is undeclared).
arg_bound_(S, T, Arg, B) :-
    (   quantity_(Arg)
    ->  findall(DB, ( da_(S, D, G), ( D == Arg -> true ; depends_(S, Arg, D) ),
                      da_bound_(T, G, D, DB) ),
                DBs),
        foldl(max_bound_, DBs, 0, B)
    ;   B = 0
    ).

da_bound_(T, G, D, B) :-
    (   current_predicate(T:data_approximation_bound/3),
        T:data_approximation_bound(G, D, B0), number(B0), B0 >= 0
    ->  B = B0
    ;   B = unknown
    ).

max_bound_(B1, B0, B) :-
    (   ( B1 == unknown ; B0 == unknown ) -> B = unknown ; B is max(B0, B1) ).

add_bound_(B1, B2, B) :-
    (   ( B1 == unknown ; B2 == unknown ) -> B = unknown ; B is B1 + B2 ).

relative_margin_(M, B, relative_margin(M, B, R)) :-
    (   B == unknown -> R = unknown
    ;   B =:= 0 -> R = infinite
    ;   R is M / B
    ).

% plausible_(+RelativeMargin): the test may have been falsified by the
% error of the data approximations it depends on (relative margin =< 1).
plausible_(relative_margin(_, _, R)) :-
    (   R == unknown -> true
    ;   number(R), R =< 1
    ).

rank_key_(RM, Key) :-
    RM = relative_margin(M, _, R),
    (   plausible_(RM), number(R) -> Key = k(0, R, M)
    ;   R == unknown -> Key = k(1, M, M)
    ;   number(R) -> Key = k(2, R, M)
    ;   Key = k(3, M, M)
    ).

%!  suspect_ranking(+Tuning, -Ranking:list) is det.
%
%   The `Test-relative_margin(Margin, Bound, Ratio)` ranking of a tuning
%   result that went through the suspect ranking (or an unexplained one);
%   `[]` when PS_up of the justification itself was proved.

suspect_ranking(unexplained(_, Ranking, _), Ranking) :- !.
suspect_ranking(tuning(_, TP, _, _), Ranking) :-
    TP = [proof(most_suspect(_, _), suspect_ranking(Ranking), _)], !.
suspect_ranking(_, []).

%!  suspect_ranking_lines(+Tuning, -Lines:list(string)) is det.
%
%   One line per test of the suspect ranking, most suspect first: the test
%   with its specific values, its margin, bound and ratio, and whether it
%   is plausibly falsified (e.g. "le(-36.6,0): margin 36.6, bound 10,
%   ratio 3.66, not within its error bound").

suspect_ranking_lines(Tuning, Lines) :-
    suspect_ranking(Tuning, Ranking),
    (   Ranking == [] -> Lines = []
    ;   tuning_quantity_values(Tuning, Values),
        maplist(ranking_line_(Values), Ranking, Lines)
    ).

ranking_line_(Values, G-M, Line) :-          % a raw margin (older learned files)
    number(M), !,
    specific_goal_text_(G, Values, GT),
    num_text_(M, MT),
    format(string(Line), "~s: margin ~s, no error bound recorded", [GT, MT]).
ranking_line_(Values, G-RM, Line) :-
    RM = relative_margin(M, B, R),
    specific_goal_text_(G, Values, GT),
    maplist(num_text_, [M, B, R], [MT, BT, RT]),
    (   plausible_(RM) -> V = "plausibly falsified" ; V = "not within its error bound" ),
    format(string(Line), "~s: margin ~s, bound ~s, ratio ~s, ~s",
           [GT, MT, BT, RT, V]).

%!  unexplained_summary(+Tuning, -Text:string) is semidet.
%
%   For an `unexplained(Goal, Ranking, Values)` result: "no test under
%   <Goal's name> is within its error bound (closest: <test> margin M vs
%   bound B)", the closest being the first of the ranking; or, when the
%   most suspect tests were equally suspect and pulled a parameter both
%   ways, "the most suspect tests under <Goal's name> pull a parameter
%   both ways equally (first: ...)".

unexplained_summary(unexplained(Just, [G-relative_margin(M, B, R)|_], Values), Text) :-
    functor(Just, JName, _),
    specific_goal_text_(G, Values, GT),
    maplist(num_text_, [M, B], [MT, BT]),
    (   plausible_(relative_margin(M, B, R))
    ->  Format = "the most suspect tests under ~w pull a parameter both ways equally (first: ~s margin ~s vs bound ~s)"
    ;   Format = "no test under ~w is within its error bound (closest: ~s margin ~s vs bound ~s)"
    ),
    format(string(Text), Format, [JName, GT, MT, BT]).

% The test with the specific values of its quantities, numbers to 4
% significant digits: le(-36.6,0).
specific_goal_text_(G, Values, Text) :-
    G =.. [F|As],
    maplist(specific_arg_text_(Values), As, Ts),
    atomic_list_concat(Ts, ',', ArgsText),
    format(string(Text), "~q(~w)", [F, ArgsText]).

specific_arg_text_(Values, A, T) :-
    (   atom(A), memberchk(A=V, Values), number(V) -> num_text_(V, T)
    ;   format(string(T), "~q", [A])
    ).

num_text_(X, S) :-
    (   number(X) -> format(string(S), "~4g", [X]) ; format(string(S), "~w", [X]) ).

%!  tuning_quantity_values(+Tuning, -Values:list) is det.
%
%   The `Name=Value` specific values of the quantities of a tuning result.

tuning_quantity_values(tuning(_, _, _, Values), Values).
tuning_quantity_values(unexplained(_, _, Values), Values).
tuning_quantity_values(none, []).
