"""PLACEHOLDER (to be replaced): naive Bacchus-Kabanza progression with constant folding."""
from .formula import FALSE, TRUE, And, Formula, Not, Op, Or


def _and(a, b):
    if a is FALSE or b is FALSE:
        return FALSE
    if a is TRUE:
        return b
    if b is TRUE:
        return a
    return And(a, b)


def _or(a, b):
    if a is TRUE or b is TRUE:
        return TRUE
    if a is FALSE:
        return b
    if b is FALSE:
        return a
    return Or(a, b)


def _not(a):
    return FALSE if a is TRUE else TRUE if a is FALSE else Not(a)


def progress(f: Formula, assignment) -> Formula:
    def prog(n, k):
        op = n.op
        if op in (Op.TRUE, Op.FALSE):
            return n
        if op is Op.AP:
            return TRUE if n.name in assignment else FALSE
        if op is Op.NOT:
            return _not(k[0])
        if op is Op.AND:
            r = TRUE
            for x in k:
                r = _and(r, x)
            return r
        if op is Op.OR:
            r = FALSE
            for x in k:
                r = _or(r, x)
            return r
        if op in (Op.NEXT, Op.STRONG_NEXT):
            return n.children[0]
        if op is Op.EVENTUALLY:
            return _or(k[0], n)
        if op is Op.ALWAYS:
            return _and(k[0], n)
        if op is Op.UNTIL:
            return _or(k[1], _and(k[0], n))
        raise NotImplementedError(op)
    return f.fold(prog)
