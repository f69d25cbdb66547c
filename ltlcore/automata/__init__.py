"""Automata over LTL formulas: progression DFAs, generalised Büchi automata, their emptiness
check, edge guards, negation normal form, the HOA/DOT writers and the decision procedures."""
