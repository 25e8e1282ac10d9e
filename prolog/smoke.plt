/*  Smoke test of the Prolog -> Python direction of the bridge: SWI-Prolog's own
    janus embeds Python and imports from the project's .venv (VIRTUAL_ENV).  */
:- use_module(library(janus)).
:- use_module(library(plunit)).

:- begin_tests(smoke).

test(grasper_package_imports_from_the_venv, [true(V == '0.1.0')]) :-
    py_call(grasper:'__version__', V).

test(shapely_computes_an_area_through_py_call, [true(abs(A - 1200.0) < 1.0e-9)]) :-
    py_call('shapely.geometry':'Polygon'([[0,0],[40,0],[40,30],[0,30]]), P),
    py_call(P:area, A).

test(python_errors_arrive_as_prolog_errors, [error(python_error('ZeroDivisionError', _), _)]) :-
    py_call(operator:truediv(1, 0), _).

:- end_tests(smoke).
