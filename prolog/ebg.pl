:- module(grasper_ebg,
          [ % Explanation-based generalization
            ebg/5,                      % +Theory, +Goal, -Proof, -GenProof, -Conditions
            generalize_goal/2,          % +Goal, -General
            % Proving without generalizing
            prove/3,                    % +Theory, +Goal, -Proof
            holds/2,                    % +Theory, +Goal
            prove_condition/3,          % +Theory, +Condition, -Proof
            % Proof trees
            proof_goal/2,               % +Proof, -Goal
            proof_children/2,           % +Proof, -Children
            proof_size/3                % +Proof, -Nodes, -Depth
          ]).
:- use_module(library(apply), [maplist/3, foldl/4]).


/** <module> PROLOG-EBG meta-interpreter over a theory given as data

A theory is a module that defines:

  - rule(Id, Head, Body): a Horn clause Head :- Body (Body a list of goals);
  - operational(Goal): Goal is a leaf (a fact, calculation, test, foreign or
    operator predicate), executed as `call(Theory:Goal)`;
  - parameter(Name, Kind, Goal, Quantity): Goal is the consequent of the
    parameter rules of plan parameter Name (grasper_params holds the rules);
    a theory without parameters declares parameter/4 dynamic.

ebg/5 proves Goal and, in lock-step, a generalized copy of it (the classic
PROLOG-EBG shape: every rule step fetches one clause and uses two renamed
copies, one unified with the specific goal, one with the general goal).
Operational leaves execute on the specific side only; their general form
becomes a condition.  Two goal kinds stop generalization but are still
explained in the specific proof:

  - a *parameter goal* is proved by its parameter rules (specific proof node
    `pnode(Name, RuleId, ValueExpr, Goal, Children)`), while the general proof
    keeps `param(Name, General)` as a condition, so a stored plan calls the
    parameter rules current when it is applied (paper section 5);
  - `all(Generator, Goal)` proves Goal for every solution of the operational
    Generator (specific node `all(Goal, Children)`), kept whole as a condition.

A goal `Module:Goal` is a leaf of a mechanism module (e.g. best-of in
grasper_params).  Specific proof trees are `leaf(G)`, `node(Id, G, Ps)`,
`pnode(...)`, `all(...)`; general trees `leaf(G)`, `node(Id, G, Ps)`,
`param(Name, G)` and `leaf(all(Gen, G))`.

```
?- ebg(cup_theory, cup(obj1), _, _, Conds).
Conds = [light(X), part_of(X, Y), handle(Y), ...].
```
*/

%!  ebg(+Theory, +Goal, -Proof, -GenProof, -Conditions:list) is nondet.
%
%   Proof is a specific proof of Goal in Theory, GenProof the general proof of
%   the same shape for the generalized goal (left in Goal's generalization,
%   see generalize_goal/2, which Goal is an instance of), and Conditions the
%   general operational leaves in proof order: `General :- Conditions` is the
%   learned rule.

ebg(T, Goal, Proof, GenProof, Conds) :-
    generalize_goal(Goal, Gen),
    ebg_(T, Goal, Gen, Proof, GenProof, Conds, []).

%!  generalize_goal(+Goal, -General) is det.
%
%   General has Goal's functor with fresh variables for every argument.

generalize_goal(Goal, Gen) :-
    functor(Goal, Name, Arity),
    functor(Gen, Name, Arity).

ebg_(_, M:G, M:GG, leaf(M:G), leaf(M:GG), [M:GG|C], C) :- !,
    call(M:G).
ebg_(T, all(Gen, G), all(GenG, GG), P, leaf(all(GenG, GG)),
     [all(GenG, GG)|C], C) :- !,
    prove(T, all(Gen, G), P).
ebg_(T, G, GG, leaf(G), leaf(GG), [GG|C], C) :-
    T:operational(G), !,
    call(T:G).
ebg_(T, G, GG, P, param(Name, GG), [param(Name, GG)|C], C) :-
    T:parameter(Name, _, G, _), !,
    prove_param_(T, Name, G, P).
ebg_(T, G, GG, node(Id, G, Ps), node(Id, GG, GPs), C0, C) :-
    T:rule(Id, GH, GB),
    copy_term(GH-GB, H-B),
    G = H,
    GG = GH,
    ebg_list_(T, B, GB, Ps, GPs, C0, C).

ebg_list_(_, [], [], [], [], C, C).
ebg_list_(T, [G|Gs], [GG|GGs], [P|Ps], [GP|GPs], C0, C) :-
    ebg_(T, G, GG, P, GP, C0, C1),
    ebg_list_(T, Gs, GGs, Ps, GPs, C1, C).

%!  prove(+Theory, +Goal, -Proof) is nondet.
%
%   Proof is a specific proof tree of Goal in Theory (no generalization).

prove(_, M:G, leaf(M:G)) :- !,
    call(M:G).
prove(T, all(Gen, G), all(all(Gen, G), Ps)) :- !,
    findall(Gen-G, call(T:Gen), Insts),
    maplist(prove_instance_(T), Insts, Ps).
prove(T, G, leaf(G)) :-
    T:operational(G), !,
    call(T:G).
prove(T, G, P) :-
    T:parameter(Name, _, G, _), !,
    prove_param_(T, Name, G, P).
prove(T, G, node(Id, G, Ps)) :-
    T:rule(Id, G, B),
    maplist(prove(T), B, Ps).

prove_instance_(T, Gen-G, node(instance, Gen, [leaf(Gen), P])) :-
    prove(T, G, P), !.

prove_param_(T, Name, G, P) :-
    grasper_params:distinct_values(T, Name, G, grasper_ebg:prove_rule_(T, Name, G, P)).

prove_rule_(T, Name, G, pnode(Name, Id, Value, G, Ps)) :-
    grasper_params:parameter_rule(T, Name, Id, H, B, Value),
    G = H,
    maplist(prove(T), B, Ps).

%!  holds(+Theory, +Goal) is semidet.
%
%   Goal is provable in Theory (first proof, no tree is kept).

holds(T, G) :-
    prove(T, G, _), !.

%!  prove_condition(+Theory, +Condition, -Proof) is nondet.
%
%   Prove one condition of a learned rule (an element of the Conditions of
%   ebg/5), giving the specific proof that stands in for its general leaf.

prove_condition(T, param(Name, G), P) :- !,
    prove_param_(T, Name, G, P).
prove_condition(T, G, P) :-
    prove(T, G, P).

%!  proof_goal(+Proof, -Goal) is det.
%
%   The goal a (specific or general) proof node proves.

proof_goal(leaf(G), G).
proof_goal(node(_, G, _), G).
proof_goal(pnode(_, _, _, G, _), G).
proof_goal(all(G, _), G).
proof_goal(param(_, G), G).

%!  proof_children(+Proof, -Children:list) is det.
%
%   The sub-proofs of a proof node ([] for leaves).

proof_children(leaf(_), []).
proof_children(node(_, _, Ps), Ps).
proof_children(pnode(_, _, _, _, Ps), Ps).
proof_children(all(_, Ps), Ps).
proof_children(param(_, _), []).

%!  proof_size(+Proof, -Nodes:integer, -Depth:integer) is det.
%
%   Nodes counts every node of the tree, Depth is the longest root-to-leaf
%   path in nodes (a single leaf has depth 1).

proof_size(P, N, D) :-
    proof_children(P, Ps),
    maplist(proof_size_pair_, Ps, Sizes),
    foldl(add_size_, Sizes, 1-0, N-D0),
    D is D0 + 1.

proof_size_pair_(P, N-D) :- proof_size(P, N, D).

add_size_(N1-D1, N0-D0, N-D) :- N is N0 + N1, D is max(D0, D1).
