:- module(grasper_repl,
          [ % Text for people (the REPL, `grasper explain`, rerun documents)
            proof_text/2,               % +Proof, -Text
            tuning_text/2,              % +Tuning, -Text
            preferences_text/3,         % +Theory, +Param, -Text
            rules_text/3,               % +Theory, +Param, -Text
            goal_label/2,               % +Goal, -Label
            % Graphs (node ids, labels, edges)
            proof_graph/4,              % +Proof, -Ids, -Labels, -Edges
            tuning_graph/4,             % +Tuning, -Ids, -Labels, -Edges
            % Printing
            show_proof/1,               % +Proof
            show_tuning/1,              % +Tuning
            show_preferences/2,         % +Theory, +Param
            show_rules/2                % +Theory, +Param
          ]).
:- use_module(library(apply), [maplist/3, foldl/4]).
:- use_module(library(lists), [member/2, append/3]).
:- use_module(grasper_prolog(ebg), [proof_goal/2, proof_children/2]).
:- use_module(grasper_prolog(params),
              [preference_intervals/3, parameter_rule/6]).
:- use_module(grasper_prolog(messages), []).
:- use_module(grasper_prolog(tune),
              [suspect_ranking_lines/2, unexplained_summary/2]).

/** <module> Readable proofs, tuning proofs, preferences and rules

Renderers returning strings (for Python and rerun) and `show_*` printers
that emit them with print_message/2 (`grasper(text(S))`).

```
?- grasper_plan:plan_record(plan_1, _, _, P, _, _), show_proof(P).
grasp_object(g,o1)  [grasp_object]
  gripper(g)
  ...
```
*/

%!  goal_label(+Goal, -Label:string) is det.
%
%   Goal written with floats to 4 significant digits, at most 100 chars.

goal_label(G, L) :-
    format(string(S0), "~W", [G, [quoted(true), float_format('~4g'),
                                  portray(true), max_depth(12)]]),
    (   string_length(S0, N), N > 100
    ->  sub_string(S0, 0, 97, _, S1), string_concat(S1, "...", L)
    ;   L = S0
    ).

%!  proof_text(+Proof, -Text:string) is det.
%
%   One line per node, indented by depth; rule nodes show the rule id,
%   parameter nodes the parameter, rule and value expression.

proof_text(P, Text) :-
    with_output_to(string(Text), proof_lines_(P, 0)).

proof_lines_(P, D) :-
    proof_goal(P, G), goal_label(G, L), tag_(P, Tag),
    Ind is D * 2,
    format("~t~*|~s~s~n", [Ind, L, Tag]),
    proof_children(P, Cs), D1 is D + 1,
    forall(member(C, Cs), proof_lines_(C, D1)).

tag_(node(Id, _, _), S) :- !, format(string(S), "  [~w]", [Id]).
tag_(pnode(P, R, V, _, _), S) :- !,
    format(string(S), "  [parameter ~w, rule ~w, value ~q]", [P, R, V]).
tag_(all(_, _), "  [for every solution]") :- !.
tag_(param(P, _), S) :- !, format(string(S), "  [parameter ~w]", [P]).
tag_(_, "").

%!  proof_graph(+Proof, -Ids:list, -Labels:list, -Edges:list) is det.
%
%   The proof as a directed graph: node ids `n0`, `n1`, ... (preorder),
%   their labels and `From-To` edges.

proof_graph(P, Ids, Labels, Edges) :-
    graph_(P, proof_goal_label_, none, 0, _, Ns, [], Es, []),
    pairs_(Ns, Ids, Labels), Edges = Es.

proof_goal_label_(P, L, Cs) :-
    proof_goal(P, G), goal_label(G, L), proof_children(P, Cs).

graph_(P, LabelG, Parent, N0, N, [Id-L|Ns0], Ns, Es0, Es) :-
    format(atom(Id), 'n~d', [N0]),
    call(LabelG, P, L, Cs),
    (   Parent == none -> Es1 = Es0 ; Es0 = [Parent-Id|Es1] ),
    N1 is N0 + 1,
    graph_children_(Cs, LabelG, Id, N1, N, Ns0, Ns, Es1, Es).

graph_children_([], _, _, N, N, Ns, Ns, Es, Es).
graph_children_([C|Cs], LG, Id, N0, N, Ns0, Ns, Es0, Es) :-
    graph_(C, LG, Id, N0, N1, Ns0, Ns1, Es0, Es1),
    graph_children_(Cs, LG, Id, N1, N, Ns1, Ns, Es1, Es).

pairs_([], [], []).
pairs_([I-L|T], [I|Is], [L|Ls]) :- pairs_(T, Is, Ls).

%!  tuning_text(+Tuning, -Text:string) is det.
%
%   The tuning proof, one conclusion per line with its rule category,
%   followed by the tuned parameters, the suspect ranking if the tuner
%   had to rank the tests (margin, error bound, ratio; grasper_tune) and
%   the values of the quantities used.  An unexplained failure gives its
%   summary and the ranking.

tuning_text(none, "no tuning proof (no tunable parameter)") :- !.
tuning_text(Tuning, Text) :-
    Tuning = unexplained(_, _, _), !,
    unexplained_summary(Tuning, Summary),
    suspect_ranking_lines(Tuning, Lines),
    with_output_to(string(Text),
                   ( format("unexplained: ~s~ntuned: []~n", [Summary]),
                     ranking_lines_(Lines) )).
tuning_text(tuning(Target, Proofs, Tuned, Values), Text) :-
    suspect_ranking_lines(tuning(Target, Proofs, Tuned, Values), Lines),
    with_output_to(string(Text),
                   ( goal_label(Target, TL),
                     format("PS_up(~s)~n", [TL]),
                     forall(member(P, Proofs), tuning_lines_(P, 1)),
                     format("tuned: ~q~n", [Tuned]),
                     ranking_lines_(Lines),
                     used_values_(Proofs, Values, Used),
                     format("quantities: ~W~n",
                            [Used, [quoted(true), float_format('~4g')]]) )).

ranking_lines_([]) :- !.
ranking_lines_(Lines) :-
    format("suspects (margin, error bound, margin/bound; most suspect first):~n"),
    forall(member(L, Lines), format("  ~s~n", [L])).

tuning_lines_(proof(C, Cat, Ps), D) :-
    goal_label(C, L), Ind is D * 2,
    format("~t~*|~s   <= ~q~n", [Ind, L, Cat]),
    D1 is D + 1,
    forall(member(P, Ps), tuning_lines_(P, D1)).

used_values_(Proofs, Values, Used) :-
    findall(Q=V, ( member(Q=V, Values), sub_term_atom_(Q, Proofs) ), Used).

sub_term_atom_(A, T) :- sub_term(S, T), S == A, !.

%!  tuning_graph(+Tuning, -Ids, -Labels, -Edges) is det.
%
%   The tuning proof as a graph (as proof_graph/4).

tuning_graph(none, [], [], []) :- !.
tuning_graph(unexplained(Just, Ranking, _), Ids, Labels, Edges) :- !,
    findall(proof(G, RM, []), member(G-RM, Ranking), Ps),
    Root = proof(unexplained(Just), no_test_within_its_error_bound, Ps),
    graph_(Root, tuning_label_, none, 0, _, Ns, [], Edges, []),
    pairs_(Ns, Ids, Labels).
tuning_graph(tuning(Target, Proofs, _, _), Ids, Labels, Edges) :-
    Root = proof(ps_up(Target), root, Proofs),
    graph_(Root, tuning_label_, none, 0, _, Ns, [], Edges, []),
    pairs_(Ns, Ids, Labels).

tuning_label_(proof(C, Cat, Ps), L, Ps) :-
    goal_label(C, CL), format(string(L), "~s <= ~q", [CL, Cat]).

%!  preferences_text(+Theory, +Param, -Text:string) is det.
%
%   Param's preferences in order, with bounds and origins.

preferences_text(T, P, Text) :-
    preference_intervals(T, P, Ints),
    findall(Id-Of-R-O, ( grasper_params:room_preference(T, P, Id, Of, R),
                         grasper_params:preference(T, P, Id, _, _, O) ), Rooms),
    with_output_to(string(Text),
                   (   Ints == [], Rooms == []
                   ->  format("~w: no preferences (flat quality function)~n", [P])
                   ;   forall(member(I, Ints), pref_line_(P, I)),
                       forall(member(Room, Rooms), room_line_(P, Room))
                   )).

room_line_(P, Id-Of-R-O) :-
    format("~w ~w: prefer candidates where the room of ~w > ~4g", [P, Id, Of, R]),
    origin_text_(O).

pref_line_(P, preference(Id, Lo, Hi, R, O)) :-
    (   grasper_params:preference_where(_, P, Id, W) -> true ; W = none ),
    grasper_params:where_text(W, WT),
    format("~w ~w: <~q, ~q, ~w>~s", [P, Id, Lo, Hi, R, WT]),
    origin_text_(O).

origin_text_(O) :-
    (   O = origin(trial(Tr), expectation(E, _), tuning(Tu))
    ->  format("  from trial ~w, violated ~s, ~w~n", [Tr, E, Tu])
    ;   format("  origin ~q~n", [O])
    ).

%!  rules_text(+Theory, +Param, -Text:string) is det.
%
%   Param's current parameter rules as Prolog clauses.

rules_text(T, P, Text) :-
    with_output_to(string(Text),
                   forall(parameter_rule(T, P, Id, H, B, V),
                          ( format("% rule ~w of ~w, value ~q~n", [Id, P, V]),
                            list_conj_(B, Body),
                            portray_clause((H :- Body)) ))).

list_conj_([], true).
list_conj_([G], G) :- !.
list_conj_([G|Gs], (G, C)) :- list_conj_(Gs, C).

%!  show_proof(+Proof) is det.
%!  show_tuning(+Tuning) is det.
%!  show_preferences(+Theory, +Param) is det.
%!  show_rules(+Theory, +Param) is det.
%
%   Print the texts above with print_message/2.

show_proof(P) :- proof_text(P, S), say_(S).
show_tuning(T) :- tuning_text(T, S), say_(S).
show_preferences(T, P) :- preferences_text(T, P, S), say_(S).
show_rules(T, P) :- rules_text(T, P, S), say_(S).

say_(S) :- print_message(informational, grasper(text(S))).
