"""The PLaSM grammar (lark, LALR(1)).

Precedence, loosest first: ``OR``, ``AND``, comparisons (``== != < <= > >=``), a
function name used infix (``a TOP b`` is ``TOP:<a, b>``), ranges ``a..b``, ``+ - ^``,
``* / &``, unary minus, ``**``, composition ``~``, application ``f:x`` (left
associative, so ``T:2:-18`` is ``(T:2):-18``). Sequence elements ``< … >`` are
parsed one level above comparisons, so ``>`` closes the sequence; write
``(a > b)`` to compare inside one. An operator standing alone where a function is
expected (``AA:/``, ``*:(CAT:…)``, ``- ~ [K:1, ID]``) is that operator's function.
"""

GRAMMAR = r"""
start: _item* expr?

_item: definition ";"?
     | expr ";"

definition: _DEF NAME formals* "=" expr where?
formals: "(" section (";" section)* ")"
section: NAME ("," NAME)* ("::" predicate)?
predicate: infix
where: _WHERE local ("," local | ";" local)* ";"? _END
local: NAME formals* "=" expr

?expr: or_expr
?or_expr: and_expr (_OR and_expr)*          -> or_
?and_expr: cmp_expr (_AND cmp_expr)*        -> and_
?cmp_expr: infix (_cmp infix)?               -> compare
?infix: range (NAME range)*                 -> infix
?range: sum ".." sum                        -> range_
      | sum
?sum: term (_sumop term)*                    -> binary
?term: unary (_prodop unary)*                -> binary
?unary: MINUS unary                          -> neg
      | power
?power: comp "**" unary                     -> power
      | comp
?comp: app ("~" app)*                       -> compose
?app: atom (":" arg)*                       -> apply
?arg: atom
    | MINUS arg                             -> neg

?atom: NUMBER                               -> number
     | STRING                               -> string
     | NAME                                 -> name
     | OPFUN                                -> opfun
     | _AND                                 -> and_fun
     | _OR                                  -> or_fun
     | "(" expr ")"
     | LANGLE [_items] RANGLE                  -> sequence
     | "[" [_items] "]"                     -> construction

_items: infix ("," infix)*

_DEF.2: /def\b/i
_WHERE.2: /where\b/i
_END.2: /end\b/i
_AND.2: /and\b/i
_OR.2: /or\b/i
NAME: /(?!(?:def|where|end|and|or)\b)[A-Za-z_][A-Za-z0-9_]*/i | "##" | "#"
OPFUN.3: /(\*\*|[-+*\/&^])(?=\s*[:~)\],>;])/
_cmp: EQ | NE | LE | GE | LANGLE | RANGLE
EQ: "=="
NE: "!="
LE: "<="
GE: ">="
LANGLE: "<"
RANGLE: ">"
_sumop: PLUS | MINUS | CARET
_prodop: STAR | SLASH | AMP
PLUS: "+"
MINUS: "-"
CARET: "^"
STAR: "*"
SLASH: "/"
AMP: "&"
NUMBER: /(\d+\.(?!\.)\d*|\.\d+|\d+)([eE][-+]?\d+)?/
STRING: /'[^'\n]*'/ | /"[^"\n]*"/
COMMENT: /%[^%]*%/

%import common.WS
%ignore WS
%ignore COMMENT
"""
