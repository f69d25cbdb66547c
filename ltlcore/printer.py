"""PLACEHOLDER (to be replaced by the parser/printer helper): fully parenthesised printing."""
from .formula import Formula, Op

_SYM = {Op.NOT: "!", Op.NEXT: "X", Op.STRONG_NEXT: "X[!]", Op.EVENTUALLY: "F", Op.ALWAYS: "G",
        Op.AND: "&", Op.OR: "|", Op.XOR: "xor", Op.IMPLIES: "->", Op.IFF: "<->",
        Op.UNTIL: "U", Op.RELEASE: "R", Op.WEAK_UNTIL: "W", Op.STRONG_RELEASE: "M"}


def to_spot(f: Formula) -> str:
    def show(n, kids):
        if n.op is Op.TRUE:
            return "1"
        if n.op is Op.FALSE:
            return "0"
        if n.op is Op.AP:
            return n.name
        if len(kids) == 1:
            return f"{_SYM[n.op]}({kids[0]})"
        return "(" + f" {_SYM[n.op]} ".join(kids) + ")"
    return f.fold(show)


to_latex = to_unicode = to_spot
