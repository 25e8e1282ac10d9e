:- module(grasper_tune,
          [ tune/5,                     % +Theory, +Proof, +GenProof, +Justification, -Tuning
            tuning_quantity_values/2    % +Tuning, -Values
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
    value_/3.       % Session, Quantity, SpecificValue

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
  4. The (parameter, direction) pairs are the uses of Q_up/Q_down <= PP.

**Most suspect test.**  When PS_up of the justification cannot be proved
for any parameter (typically because its tests pull one parameter both
ways: clearing the object wants a wider opening, clearing a neighbour a
narrower one), the tuner does not give up.  Under the monotone error model
of data approximations (paper 2.1) the test closest to its boundary in the
specific proof is the one most probably falsified by the real world, so the
test leaves under the justification are ranked by their margin (Big -
Small in the specific proof, in the tests' own units) and the tuning proof
is built for the first one, in that order, for which PS_up can be proved.
The result records the ranking.  Nothing else chooses the parameter.
*/

%!  tune(+Theory, +Proof, +GenProof, +Justification, -Tuning) is semidet.
%
%   Tuning is `tuning(Target, TuningProof, Tuned, Quantities)`: the goal
%   whose PS_up was proved (the justification or its most suspect test),
%   the proof term, the list of `Param-Direction` (`increase`/`decrease`)
%   and the `Name=Value` list of the quantities' specific values.
%   Justification is the general goal (a subterm of GenProof) that
%   justified the failed expectation.  Fails if no parameter can be tuned.

tune(T, Proof, GenProof, Just, Tuning) :-
    gensym(tune_, S),
    setup_call_cleanup(
        true,
        tune_(S, T, Proof, GenProof, Just, Tuning),
        cleanup_(S)).

cleanup_(S) :-
    retractall(node_(S, _, _, _, _)), retractall(inf_(S, _, _, _)),
    retractall(infdef_(S, _, _, _)), retractall(da_(S, _, _)),
    retractall(pp_(S, _, _)), retractall(value_(S, _, _)).

tune_(S, T, Proof, GenProof, Just0, tuning(Target, TP, Tuned, Values)) :-
    copy_term(GenProof-Just0, GP-Just),
    flatten_(GP, Proof, T, Nodes, []),
    term_variables(GP-Just, Vars),
    foldl(name_quantity_, Vars, 1, _),
    maplist(assert_node_(S), Nodes),
    record_values_(S, Nodes),
    record_marks_(S, T, Nodes),
    once(( member(n(JId, JG, _, _, _), Nodes), JG == Just )),
    (   ps_up_all_(S, T, JId, Proofs, Tuned0), Proofs \== []
    ->  Target = Just, TP = Proofs, Tuned = Tuned0
    ;   suspects_(S, T, JId, Nodes, Ranked),
        member(Margin-TId, Ranked),
        ps_up_all_(S, T, TId, Proofs, Tuned), Proofs \== [], !,
        node_(S, TId, TG, _, _),
        Target = TG,
        pairs_ranking_(S, Ranked, Ranking),
        TP = [proof(most_suspect(TG, Margin), suspect_ranking(Ranking), Proofs)]
    ),
    findall(Q=V, value_(S, Q, V), Values).

name_quantity_(V, N, N1) :- format(atom(V), 'Q~d', [N]), N1 is N + 1.

pairs_ranking_(S, Ranked, Ranking) :-
    findall(G-M, ( member(M-Id, Ranked), node_(S, Id, G, _, _) ), Ranking).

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
    forall(member(n(_, G, _, K, _), Nodes), mark_(S, T, G, K)).

mark_(S, T, G, K) :-
    (   K == leaf, calc_like_(G)
    ->  forall(calc_influence(G, O, I, Sg), add_inf_(S, O, I, Sg, G))
    ;   true
    ),
    forall(catch(T:influence(G, O, I, Sg), _, fail), add_inf_(S, O, I, Sg, G)),
    forall(catch(T:data_approximate(G, Q), _, fail),
           ( quantity_(Q) -> assertz(da_(S, Q, G)) ; true )),
    (   K = param(P), T:parameter(P, _, Tmpl, QV), copy_term(Tmpl-QV, G-Q),
        quantity_(Q)
    ->  assertz(pp_(S, Q, P))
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
    once(pq_(S, T, Id, Y, Sign, PQ)),
    QD =.. [QDir, Y],
    QP = proof(QD, general_qualitative_inference,
               [proof(pp(Y, Param), plan_parameter, [])]).

% pq_(S, T, Id, Y, Sign, Proof): PQ<Sign>(goal of Id, Y).
pq_(S, T, Id, Y, Sign, Proof) :-
    node_(S, Id, G, K, Cs),
    (   K == test -> pq_test_(S, T, G, Y, Sign, Proof)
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
    (   K == test -> pq_test_(S, T, G, Y, Sign, _)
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
                 *           SUSPECTS           *
                 *******************************/

suspects_(S, T, JId, Nodes, Ranked) :-
    findall(Id, test_under_(S, JId, Id), Ids),
    findall(M-Id, ( member(Id, Ids), member(n(Id, _, SG, _, _), Nodes),
                    spec_margin_(T, SG, M) ), Pairs),
    keysort(Pairs, Ranked).

test_under_(S, Id, Id) :- node_(S, Id, _, test, _).
test_under_(S, Id, T) :- node_(S, Id, _, rule, Cs), member(C, Cs), test_under_(S, C, T).

spec_margin_(T, SG, M) :-
    (   test_margin(SG, M) -> true
    ;   catch(T:test_definition(SG, Cmp), _, fail), test_margin(Cmp, M)
    ).

%!  tuning_quantity_values(+Tuning, -Values:list) is det.
%
%   The `Name=Value` specific values of the quantities of a tuning result.

tuning_quantity_values(tuning(_, _, _, Values), Values).
