/*  The libraries the rule modules share, included by each (`:- include(libraries).`).

The triple store and its RDFS view, lists and pairs, the higher-order predicates with their
compile-time expansion (apply_macros: maplist/N, forall/2, once/1, phrase/2,3 inline) and yall's
lambdas (compiled; globals are declared `{X}/`). A module loads what it needs beyond these
itself. In kb.pl these imports are also what an ask goal may call (ask.pl).
*/

:- use_module(library(semweb/rdf_db)).
:- use_module(library(semweb/rdfs)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(library(apply_macros)).
:- use_module(library(yall)).
:- use_module(library(pairs)).
