"""The same PLaSM expressions in pyplasm and in kinegraph.plasm, summarised so the
two can be compared (tests/test_plasm_pyplasm.py) and pyplasm's answers recorded
(tests/fixtures/pyplasm_reference.json).

Run it with pyplasm's Python (pyplasm publishes wheels for Python 3.10 only, and
its library opens an X display when imported, so run it under ``xvfb-run``)::

    python3.10 -m venv .venv310 && .venv310/bin/pip install pyplasm numpy scipy
    xvfb-run -a .venv310/bin/python tools/pyplasm_reference.py pyplasm tests/fixtures/pyplasm_reference.json

``make pyplasm-reference`` does both. ``... pyplasm_reference.py kinegraph [FILE]``
writes kinegraph's summaries in the same form (to stdout without FILE). Each summary is a JSON object:

* a geometric value: ``{"kind": "pol", "rn", "dim", "bbox": [[min…], [max…]],
  "cells", "measure"}`` — the bounding box of the first three coordinates, the
  number of cells of its UKPOL and the sum of the cells' dim-dimensional measures
  (length, area or volume; cells of lower dimension count 0);
* a number, a truth value, a string or a (nested) sequence of them: ``{"kind":
  "value", "value": …}``.

This file runs under both Pythons, so it uses nothing newer than Python 3.10 and
imports neither library at the top.
"""

import json
import math
import sys

# (expression, what to compare):
#   "all"     bounding box, measure and cell count (or the plain value);
#   "shape"   bounding box and measure: the two libraries cut the value into different
#             cells — booleans (pyplasm's BSP fragments, kinegraph's boundary mesh
#             or triangulated plane region),
#             MAP (pyplasm keeps the domain's cells, kinegraph maps their simplices),
#             CYLINDER (sectors against one prism), DODECAHEDRON (pyplasm's STRUCT);
#   "bbox"    bounding box only: pyplasm reports MAPped surfaces (SPHERE, TORUS) as
#             3-dimensional, so its measure is their volume, 0; DISPLAYNUBSPLINE marks
#             every vertex of pyplasm's unwelded curve;
#   "differs" recorded, not compared, for the reason in DIFFERENCES.
DIFFERENCES = {
    "TENSORPRODSURFACE": "pyplasm adds each term once per coordinate (a doubled loop), so its "
                         "tensor-product patches (BILINEAR-, BIQUADRATIC-, HERMITE-, BEZIERSURFACE, "
                         "THINSOLID over them) are the correct point times the number of coordinates",
    "MAP": "a MAP that bends a cell out of its plane: pyplasm's cell is the convex hull of the mapped "
           "vertices (a solid sliver), kinegraph maps the cell's simplices (a surface)",
    "SOLIDIFY": "pyplasm's float32 BSP loses about 1e-5 against the far point of its shadows "
                "(the hexagon's corner at x = 0.99999237); kinegraph's is exact",
    "BEZIERSTRIPE": "pyplasm's stripe domain runs to u = 1 + 1e-5 and extrapolates the curve; "
                    "kinegraph's Bezier maps stay on [0, 1]",
}
CASES = [
    # ---------------------------------------------------------------- FL and sequences
    ("AA(SQRT)([4.0, 9.0])", "all"),
    ("AL([0, [1, 2]])", "all"),
    ("AR([[1, 2], 3])", "all"),
    ("CAT([[1, 2], [3], [4, 5]])", "all"),
    ("COMP([SQRT, ABS])(-16.0)", "all"),
    ("CONS([S1, S2])([5, 6, 7])", "all"),
    ("DISTL([1, [2, 3]])", "all"),
    ("DISTR([[2, 3], 1])", "all"),
    ("FIRST([7, 8, 9])", "all"),
    ("LAST([7, 8, 9])", "all"),
    ("TAIL([7, 8, 9])", "all"),
    ("RTAIL([7, 8, 9])", "all"),
    ("REVERSE([1, 2, 3])", "all"),
    ("LEN([1, 2, 3, 4])", "all"),
    ("LIST(5)", "all"),
    ("ID(3)", "all"),
    ("K(2)(99)", "all"),
    ("S3([1, 2, 3, 4])", "all"),
    ("SEL(2)([1, 2, 3])", "all"),
    ("S4([1, 2, 3, 4, 5])", "all"),
    ("S5([1, 2, 3, 4, 5])", "all"),
    ("INSL(DIV)([64.0, 4.0, 2.0])", "all"),
    ("INSR(DIV)([64.0, 4.0, 2.0])", "all"),
    ("TREE(SUM)([1, 2, 3, 4, 5])", "all"),
    ("TRANS([[1, 2, 3], [4, 5, 6]])", "all"),
    ("INTSTO(5)", "all"),
    ("FROMTO([3, 6])", "all"),
    ("RANGE([5, 2])", "all"),
    ("DIESIS(3)(7)", "all"),
    ("N(2)([1])", "all"),
    ("DOUBLE_DIESIS(2)([1, 2])", "all"),
    ("NN(3)([0])", "all"),
    ("IF([ISNUM, K(1), K(0)])(5)", "all"),
    ("FILTER(GT(2))([1, 2, 3, 4])", "all"),
    ("APPLY([SQRT, 25.0])", "all"),
    ("C(SUM)(2)(3)", "all"),
    ("AS(SEL)([1, 3])([5, 6, 7])", "all"),
    ("AC(SEL)([1, 1])([[5, 6], 7])", "all"),
    ("LIFT(SUM)([ID, ID])(4)", "all"),
    ("RAISE(SUM)([1, 2, 3])", "all"),
    ("RAISE(PROD)([ID, K(3)])(5)", "all"),
    ("CASE([[LT(0), K(-1)], [TT, K(1)]])(-5)", "all"),
    ("MERGE(lambda a, b: a > b)([[1, 4, 6], [2, 3, 9]])", "all"),
    ("PROGRESSIVESUM([1, 2, 3, 4])", "all"),
    ("SUBSEQ([2, 4])([1, 2, 3, 4, 5])", "all"),
    ("PERMUTATIONS([1, 2, 3])", "all"),
    ("CART([[1, 2], [3, 4]])", "all"),
    ("POWERSET([1, 2, 3])", "all"),
    ("CHARSEQ('abc')", "all"),
    ("STRING(['a', 'b', 'c'])", "all"),
    ("CHAR(65)", "all"),
    ("ORD('A')", "all"),
    ("PRINT(42)", "all"),
    # ---------------------------------------------------------------- predicates
    ("[ISNUM(1.5), ISNUM('a'), ISFUN(SQRT), ISFUN(3)]", "all"),
    ("[ISNUMPOS(2.0), ISNUMNEG(2.0), ISINT(3), ISINTPOS(3), ISINTNEG(-3)]", "all"),
    ("[ISREAL(2.5), ISREALPOS(2.5), ISREALNEG(-2.5), ISLONG(4), ISCOMPLEX(1j)]", "all"),
    ("[ISSEQ([1]), ISSEQ(1), ISSEQ_NOT_VOID([]), ISNULL([]), ISPAIR([1, 2])]", "all"),
    ("[ISBOOL(True), ISCHAR('a'), ISSTRING('ab'), ISNAT(0), ISZERO(0)]", "all"),
    ("[ISSEQOF(ISNUM)([1, 2]), ISSEQOF(ISNUM)([1, 'a'])]", "all"),
    ("[ISREALVECT([1.0, 2.0]), ISFUNVECT([SIN, COS]), ISVECT([1.0]), ISPOINT([1.0, 2.0])]", "all"),
    ("[ISPOINTSEQ([[1.0, 2.0], [3.0, 4.0]]), ISMAT([[1.0, 2.0], [3.0, 4.0]]), ISSQRMAT([[1.0, 2.0], [3.0, 4.0]])]", "all"),  # noqa: E501 - one expression a line
    ("[ISPOL(CUBOID([1, 1])), ISPOL(3), ISPOLDIM([2, 2])(CUBOID([1, 1]))]", "all"),
    ("[NUMBER_FROM_ZERO_TO_ONE_P(0.5), IS_PLASM_POINT_2D([1, 2])]", "all"),
    ("[EQ([2, 2, 2]), EQ([2, 3]), NEQ([2, 3])]", "all"),
    ("[LT(3)(2), LE(3)(3), GT(3)(2), GE(3)(4)]", "all"),
    ("[ISLT([1, 2]), ISLE([2, 2]), ISGT([1, 2]), ISGE([3, 2])]", "all"),
    ("[BIGGER([3, 8]), SMALLER([3, 8]), BIGGEST([4, 9, 2]), SMALLEST([4, 9, 2])]", "all"),
    ("[AND([True, False]), OR([True, False]), NOT([True, False]), TRUE, FALSE, TT(0)]", "all"),
    # ---------------------------------------------------------------- numbers
    ("[SIN(1.0), COS(1.0), TAN(1.0), ASIN(0.5), ACOS(0.5), ATAN(0.5)]", "all"),
    ("[SINH(1.0), COSH(1.0), TANH(1.0), SQRT(2.0), EXP(1.0), LN(2.0), ABS(-3)]", "all"),
    ("[CEIL(2.2), FLOOR(2.8), PI]", "all"),
    ("[ATAN2([1.0, 1.0]), MOD([7, 3]), SIGN(-2), SIGN(0)]", "all"),
    ("[FACT(5), CHOOSE([5, 2]), ARC([90, 0])]", "all"),
    ("PASCALTRIANGLE(4)", "all"),
    ("SPLIT_2PI(4)", "all"),
    ("[SUM([1, 2, 3]), ADD([1, 2]), DIFF([10, 3, 2]), DIFF(5), PROD([2, 3, 4]), DIV([12.0, 4.0])]", "all"),
    ("[SUM([[1, 2], [3, 4]]), DIFF([[5, 5], [1, 2]]), PROD([[1, 2], [3, 4]])]", "all"),
    ("SUM([[[1, 2], [3, 4]], [[10, 20], [30, 40]]])", "all"),
    ("POWER([2, 10])", "all"),
    ("SQR(3)", "all"),
    # ---------------------------------------------------------------- vectors, matrices
    ("VECTSUM([[1, 2, 3], [10, 20, 30]])", "all"),
    ("VECTDIFF([[10, 20, 30], [1, 2, 3]])", "all"),
    ("MEANPOINT([[0.0, 0.0], [2.0, 4.0]])", "all"),
    ("INNERPROD([[1, 2, 3], [4, 5, 6]])", "all"),
    ("VECTPROD([[1, 0, 0], [0, 1, 0]])", "all"),
    ("VECTNORM([3, 4])", "all"),
    ("UNITVECT([3.0, 4.0])", "all"),
    ("SCALARVECTPROD([2, [1, 2, 3]])", "all"),
    ("MIXEDPROD([[1, 0, 0], [0, 1, 0], [0, 0, 1]])", "all"),
    ("DIRPROJECT([1.0, 0.0, 0.0])([3.0, 4.0, 5.0])", "all"),
    ("ORTHOPROJECT([1.0, 0.0, 0.0])([3.0, 4.0, 5.0])", "all"),
    ("IDNT(3)", "all"),
    ("MATHOM([[1, 2], [3, 4]])", "all"),
    ("INV([[2.0, 0.0], [0.0, 4.0]])", "all"),
    ("TRACE([[1, 2], [3, 4]])", "all"),
    ("SCALARMATPROD([2, [[1, 2], [3, 4]]])", "all"),
    ("MATDOTPROD([[[1, 2], [3, 4]], [[1, 0], [0, 1]]])", "all"),
    ("ORTHO([[1.0, 2.0], [4.0, 3.0]])", "all"),
    ("SKEW([[1.0, 2.0], [4.0, 3.0]])", "all"),
    ("VECT2MAT([1, 2, 3])", "all"),
    ("VECT2DTOANGLE([0.0, 1.0])", "all"),
    ("len(CURVE2MAPVECT(BEZIERCURVE([[0, 0], [1, 2]])))", "all"),
    # ---------------------------------------------------------------- elementary complexes
    ("CUBOID([1, 2, 3])", "all"),
    ("CUBOID([2, 3])", "all"),
    ("CUBE(2)", "all"),
    ("SIMPLEX(3)", "all"),
    ("SIMPLEX(2)", "all"),
    ("QUOTE([1, -1, 2])", "all"),
    ("GRID([1, 1, -1, 1])", "all"),
    ("Q(3)", "all"),
    ("INTERVALS(2)(4)", "all"),
    ("MESH([[1, 1], [2]])", "all"),
    ("NU_GRID([[[0], [1], [3]], [[0], [2]]])", "all"),
    ("MKPOL([[[0, 0], [1, 0], [1, 1], [0, 1]], [[1, 2, 3, 4]], [[1]]])", "all"),
    ("MK([1, 2, 3])", "all"),
    ("CONVEXHULL([[0, 0], [2, 0], [0, 2], [2, 2], [1, 1]])", "all"),
    ("len(UKPOL(CUBOID([1, 1]))[0])", "all"),
    ("UK(T([1, 2])([3, 4])(MK([0, 0])))", "all"),
    ("POLYPOINT([[0, 0], [1, 1], [2, 0]])", "all"),
    ("POLYLINE([[0, 0], [1, 1], [2, 0]])", "all"),
    ("TRIANGLESTRIPE([[0, 0], [1, 0], [0, 1], [1, 1], [0, 2]])", "all"),
    ("TRIANGLEFAN([[0, 0], [1, 0], [1, 1], [0, 1]])", "all"),
    ("JOIN([MK([0, 0, 0]), CUBOID([1, 1])])", "all"),
    ("JOIN([CUBOID([1, 1]), T(3)(2)(MK([0.5, 0.5]))])", "all"),
    ("EMBED(1)(CUBOID([1, 1]))", "all"),
    ("PROD([PROD([QUOTE([1]), QUOTE([2])]), QUOTE([3])])", "all"),
    ("POWER([QUOTE([1, 1]), QUOTE([2])])", "all"),
    ("PROD([CUBOID([1, 1]), QUOTE([2])])", "all"),
    ("OPTIMIZE(CUBOID([1, 2]))", "all"),
    ("[RN(CUBOID([1, 1])), DIM(CUBOID([1, 1])), RN(EMBED(1)(CUBOID([1, 1])))]", "all"),
    # ---------------------------------------------------------------- polyhedra
    ("HEXAHEDRON", "all"),
    ("TETRAHEDRON", "all"),
    ("DODECAHEDRON", "shape"),
    ("ICOSAHEDRON", "all"),
    ("CROSSPOLYTOPE(3)", "all"),
    ("CROSSPOLYTOPE(2)", "all"),
    ("PERMUTAHEDRON(2)", "all"),
    ("PERMUTAHEDRON(3)", "all"),
    ("FRACTALSIMPLEX(2)(2)", "all"),
    ("FRACTALSIMPLEX(3)(1)", "all"),
    ("STAR(5)", "all"),
    ("NGON(6)", "all"),
    ("CIRCUMFERENCE(2)(8)", "all"),
    ("CIRCLE(1)([8, 2])", "shape"),
    ("RING([1, 2])([8, 2])", "shape"),
    ("TUBE([1, 2, 3])(8)", "shape"),
    ("CYLINDER([1, 2])(8)", "shape"),
    ("MY_CYLINDER([1, 2])(8)", "all"),
    ("CONE([1, 3])(8)", "all"),
    ("TRUNCONE([1, 2, 3])(8)", "shape"),
    ("SPHERE(1)([8, 16])", "bbox"),
    ("TORUS([1, 3])([8, 16])", "bbox"),
    ("FINITECONE(T([1, 2])([1, 1])(CUBOID([1, 1])))", "all"),
    ("PYRAMID(2)(CUBOID([2, 2]))", "all"),
    ("PRISM(3)(CUBOID([1, 2]))", "all"),
    ("EXTRUDE([1, CUBOID([1, 2]), 3])", "all"),
    ("MULTEXTRUDE(CUBOID([1, 1]))(2)", "all"),
    ("SEGMENT(0.5)([[0, 0], [4, 2]])", "all"),
    ("POLYMARKER(1)([[0, 0], [1, 1]])", "all"),
    ("POLYMARKER(4, 0.2)([[0, 0], [1, 1], [3, 0]])", "all"),
    ("RIF(2)", "all"),
    ("MKVERSORK", "shape"),
    ("MKVECTOR([0, 0, 0])([1, 1, 1])", "shape"),
    # ---------------------------------------------------------------- transformations
    ("T(1)(3)(CUBOID([1, 1, 1]))", "all"),
    ("T([1, 2])([1, -2])(CUBOID([1, 1]))", "all"),
    ("TRANSLATE([2, 3])([5, 6])(CUBOID([1, 1, 1]))", "all"),
    ("S(2)(3)(CUBOID([1, 1]))", "all"),
    ("SCALE([1, 2, 3])([2, 3, 4])(CUBOID([1, 1, 1]))", "all"),
    ("R([1, 2])(PI / 4)(CUBOID([1, 1]))", "all"),
    ("ROTATE([2, 3])(PI / 3)(CUBOID([1, 2, 3]))", "all"),
    ("R([1, 3])(PI / 2)(CUBOID([1, 2, 3]))", "all"),
    ("MAT([[1, 0, 0], [5, 1, 0], [1, 0, 2]])(CUBOID([1, 1]))", "all"),
    ("ROTN([PI / 2, [1, 1, 0]])(CUBOID([1, 1, 1]))", "all"),
    ("ROTN([PI / 3, [0, 0, 1]])(CUBOID([1, 1, 1]))", "all"),
    ("MIRROR(1)(CUBOID([1, 1]))", "all"),
    ("LOCATE([CUBOID([1, 1]), 1, [2, 3]])", "all"),
    ("STRUCT([CUBOID([1, 1]), T(1)(2), CUBOID([1, 2])])", "all"),
    ("STRUCT([T(2)(1), R([1, 2])(PI / 2), CUBOID([1, 1]), T(1)(5), CUBOID([2, 2])])", "all"),
    ("STRUCT([CUBOID([1, 1, 1]), T(3)(1), CUBOID([1, 1, 1])])", "all"),
    ("MXMY(CUBOID([2, 4]))", "all"),
    ("MXBY(CUBOID([2, 4]))", "all"),
    ("MXTY(CUBOID([2, 4]))", "all"),
    ("LXMY(CUBOID([2, 4]))", "all"),
    ("RXMY(CUBOID([2, 4]))", "all"),
    ("NORTH(CUBOID([2, 4]))", "all"),
    ("[SOUTH(CUBOID([2, 4])), WEST(CUBOID([2, 4])), EAST(CUBOID([2, 4]))]", "all"),
    # ---------------------------------------------------------------- measures, alignment
    ("SIZE([1, 2, 3])(CUBOID([1, 2, 3]))", "all"),
    ("SIZE(2)(CUBOID([1, 2, 3]))", "all"),
    ("MIN([1, 2])(T([1, 2])([3, 4])(CUBOID([1, 1])))", "all"),
    ("MAX(1)(T([1, 2])([3, 4])(CUBOID([1, 1])))", "all"),
    ("MED([1, 2])(CUBOID([2, 6]))", "all"),
    ("BOX([1, 2])(T([1, 2])([1, 2])(CUBOID([3, 4])))", "all"),
    ("BOX([1, 2, 3])(SIMPLEX(3))", "all"),
    ("ALIGN([[1, MAX, MIN], [2, MED, MED]])([CUBOID([1, 1]), CUBOID([2, 2])])", "all"),
    ("TOP([CUBOID([1, 1, 1]), CUBOID([2, 2, 2])])", "all"),
    ("BOTTOM([CUBOID([1, 1, 1]), CUBOID([2, 2, 2])])", "all"),
    ("LEFT([CUBOID([1, 1, 1]), CUBOID([2, 2, 2])])", "all"),
    ("RIGHT([CUBOID([1, 1, 1]), CUBOID([2, 2, 2])])", "all"),
    ("UP([CUBOID([1, 1, 1]), CUBOID([2, 2, 2])])", "all"),
    ("DOWN([CUBOID([1, 1, 1]), CUBOID([2, 2, 2])])", "all"),
    # ---------------------------------------------------------------- cells
    ("SKELETON(1)(CUBOID([1, 1, 1]))", "all"),
    ("SKEL_0(CUBOID([1, 1, 1]))", "all"),
    ("SKEL_1(CUBOID([2, 3]))", "all"),
    ("SKEL_2(CUBOID([1, 2, 3]))", "all"),
    ("SKEL_1(SIMPLEX(3))", "all"),
    ("SKEL_1(PROD([QUOTE([1, 1]), QUOTE([1])]))", "all"),
    ("SKEL_1(ICOSAHEDRON)", "all"),
    ("len(SPLITCELLS(QUOTE([1, 1, 1])))", "all"),
    ("len(SPLITPOLS(PROD([CUBOID([1, 1]), QUOTE([1, 1])])))", "all"),
    ("len(EXTRACT_WIRES(CUBOID([1, 1])))", "all"),
    ("PROJECT(1)(CUBOID([1, 2, 3]))", "all"),
    ("len(BOUNDARY(CUBOID([1, 1]), 1)[1])", "all"),
    ("len(BOUNDARY(CUBOID([1, 1, 1]), 2)[1])", "all"),
    ("len(UKPOLF(CUBOID([1, 1]))[0])", "all"),
    ("len(FLAT(STRUCT([CUBOID([1]), T(1)(2), CUBOID([1])])))", "all"),
    ("POLAR(T([1, 2])([-1, -1])(CUBOID([2, 2])))", "all"),
    ("SWEEP([1, 1])(CUBOID([1, 1]))", "all"),
    ("MINKOWSKI([[1, 0], [0, 1]])(MK([0, 0]))", "all"),
    ("OFFSET([1, 2])(CUBOID([1, 1]))", "all"),
    ("EXTRUSION(0)(2)(CUBOID([1, 1]))", "all"),
    ("EX([1, 3])(CUBOID([1, 1]))", "all"),
    ("LEX([0, 2])(CUBOID([1, 1]))", "all"),
    # ---------------------------------------------------------------- booleans
    ("UNION([CUBOID([2, 2, 2]), T(1)(1)(CUBOID([2, 2, 2]))])", "shape"),
    ("INTERSECTION([CUBOID([2, 2, 2]), T([1, 2])([1, 1])(CUBOID([2, 2, 2]))])", "shape"),
    ("DIFFERENCE([CUBOID([3, 3, 3]), T([1, 2])([1, 1])(CUBOID([1, 1, 3]))])", "shape"),
    ("DIFF([CUBOID([3, 3, 3]), T([1, 2, 3])([1, 1, 1])(CUBOID([1, 1, 1]))])", "shape"),
    ("XOR([CUBOID([2, 2, 2]), T(1)(1)(CUBOID([2, 2, 2]))])", "shape"),
    ("SUM([CUBOID([1, 1, 1]), T(3)(1)(CUBOID([1, 1, 1]))])", "shape"),
    ("UNION([CUBOID([1, 1, 1]), T(1)(0.5)(CUBOID([1, 1, 1])), T(2)(0.5)(CUBOID([1, 1, 1]))])", "shape"),
    ("DIFFERENCE([CUBOID([4, 4, 1]), T([1, 2])([2, 2])(CYLINDER([1, 1])(16))])", "shape"),
    ("UNION([CUBOID([2, 2]), T(1)(1)(CUBOID([2, 2]))])", "shape"),
    ("INTERSECTION([CUBOID([2, 2]), T([1, 2])([1, 1])(CUBOID([2, 2]))])", "shape"),
    ("DIFFERENCE([CUBOID([3, 3]), T([1, 2])([1, 1])(CUBOID([1, 1]))])", "shape"),
    ("XOR([CUBOID([2, 2]), T(1)(1)(CUBOID([2, 2]))])", "shape"),
    ("DIFF([CIRCLE(2)([16, 1]), CIRCLE(1)([16, 1])])", "shape"),
    ("PROD([DIFF([CUBOID([3, 3]), T([1, 2])([1, 1])(CUBOID([1, 1]))]), QUOTE([2])])", "shape"),
    ("SOLIDIFY(POLYLINE([[0, 0], [2, 0], [2, 1], [0, 1], [0, 0]]))", "shape"),
    ("SOLIDIFY(NGON(6))", "differs"),
    # ---------------------------------------------------------------- curves and surfaces
    ("MAP(BEZIERCURVE([[0, 0], [1, 2], [2, 0]]))(INTERVALS(1)(8))", "all"),
    ("MAP(BEZIER(S1)([[0, 0, 0], [1, 2, 1], [3, 0, 2]]))(INTERVALS(1)(8))", "all"),
    ("BEZIERCURVE([[0, 0], [1, 2], [2, 0]])([0.25])", "all"),
    ("BEZIER(S2)([[0, 0], [1, 1]])([0.5, 0.25])", "all"),
    ("CUBICHERMITE(S1)([[0, 0], [2, 0], [1, 1], [1, -1]])([0.3])", "all"),
    ("MAP(HERMITE([[0, 0], [2, 0], [1, 3], [1, -3]]))(INTERVALS(1)(10))", "all"),
    ("[f([0.3]) for f in BERNSTEINBASIS(S1)(3)]", "all"),
    ("RATIONALBEZIER([[1, 0, 1], [1, 1, 1], [0, 1, 2]])([0.5])", "all"),
    ("DERBEZIER([[0, 0], [1, 2], [3, 3]])([0.5])", "all"),
    ("CURVE_NORMAL(DERBEZIER([[0, 0], [1, 2], [3, 3]]))([0.5])", "all"),
    ("BEZIERSTRIPE([[[0, 0], [1, 2], [3, 3]], 0.5, 8])", "differs"),
    ("MAP(RULEDSURFACE([BEZIERCURVE([[0, 0, 0], [2, 0, 1]]), K([0, 1, 0])]))(EMBED(1)(PROD([INTERVALS(1)(4), INTERVALS(1)(2)])))", "shape"),  # noqa: E501 - one expression a line
    ("MAP(CYLINDRICALSURFACE([BEZIERCURVE([[1, 0, 0], [0, 1, 0]]), [0, 0, 2]]))(EMBED(1)(PROD([INTERVALS(1)(4), INTERVALS(1)(2)])))", "shape"),  # noqa: E501 - one expression a line
    ("MAP(CONICALSURFACE([[0, 0, 2], BEZIERCURVE([[1, 0, 0], [0, 1, 0]])]))(EMBED(1)(PROD([INTERVALS(1)(4), INTERVALS(1)(2)])))", "shape"),  # noqa: E501 - one expression a line
    ("PROFILEPRODSURFACE([BEZIERCURVE([[1, 0, 0], [2, 0, 1]]), BEZIERCURVE([[1, 0, 0], [0, 1, 0]])])([0.5, 0.5, 0])", "all"),  # noqa: E501 - one expression a line
    ("ROTATIONALSURFACE(BEZIERCURVE([[1, 0, 0], [2, 0, 1]]))([0.5, PI / 2, 0])", "all"),
    ("COONSPATCH([BEZIERCURVE([[0, 0, 0], [1, 0, 0]]), BEZIERCURVE([[0, 1, 0], [1, 1, 1]]), BEZIERCURVE([[0, 0, 0], [0, 1, 0]]), BEZIERCURVE([[1, 0, 0], [1, 1, 1]])])([0.3, 0.6, 0])", "all"),  # noqa: E501 - one expression a line
    ("BILINEARSURFACE([[[0, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 1, 1]]])([0.5, 0.5, 0])", "differs"),
    ("BIQUADRATICSURFACE([[[0, 0, 0], [0, 1, 0], [0, 2, 0]], [[1, 0, 1], [1, 1, 2], [1, 2, 1]], [[2, 0, 0], [2, 1, 0], [2, 2, 0]]])([0.25, 0.75, 0])", "differs"),  # noqa: E501 - one expression a line
    ("HERMITESURFACE([[[0, 0, 0], [2, 0, 0], [0, 3, 0], [0, 3, 0]], [[0, 2, 0], [2, 2, 0], [0, 3, 0], [0, 3, 0]], [[0, 0, 3], [0, 0, 3], [0, 0, 0], [0, 0, 0]], [[0, 0, 3], [0, 0, 3], [0, 0, 0], [0, 0, 0]]])([0.3, 0.6, 0])", "differs"),  # noqa: E501 - one expression a line
    ("BEZIERSURFACE([[[0, 0, 0], [0, 1, 1], [0, 2, 0]], [[1, 0, 1], [1, 1, 2], [1, 2, 1]]])([0.4, 0.7, 0])", "differs"),
    ("MAP(BEZIERSURFACE([[[0, 0, 0], [0, 1, 1], [0, 2, 0]], [[1, 0, 1], [1, 1, 2], [1, 2, 1]]]))(EMBED(1)(PROD([INTERVALS(1)(4), INTERVALS(1)(4)])))", "differs"),  # noqa: E501 - one expression a line
    ("TENSORPRODSURFACE([BERNSTEINBASIS(S1)(1), BERNSTEINBASIS(S1)(1)])([[[0, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 1, 2]]])([0.5, 0.5, 0])", "differs"),  # noqa: E501 - one expression a line
    ("MAP(CUBICHERMITE(S1)([[0, 0], [2, 0], [0, 2], [0, -2]]))(INTERVALS(1)(6))", "all"),
    ("CUBICUBSPLINE(INTERVALS(1)(6))([[0, 0], [1, 2], [3, 2], [4, 0]])", "all"),
    ("CUBICCARDINAL(INTERVALS(1)(6))([[0, 0], [1, 2], [3, 2], [4, 0]])", "all"),
    ("SPLINE(CUBICUBSPLINE(INTERVALS(1)(4)))([[0, 0], [1, 2], [3, 2], [4, 0], [5, 1]])", "all"),
    ("BSPLINE(2)([0, 0, 0, 1, 2, 2, 2])([[0, 0], [1, 2], [3, 2], [4, 0]])([1.5])", "all"),
    ("NUBSPLINE(2, 20)([0, 0, 0, 1, 2, 2, 2])([[0, 0], [1, 2], [3, 2], [4, 0]])", "shape"),
    ("RATIONALBSPLINE(1)([0, 0, 1, 1])([[0, 0, 1], [2, 2, 2]])([0.5])", "all"),
    ("NURBSPLINE(2, 20)([0, 0, 0, 1, 1, 1])([[1, 0, 1], [1, 1, 0.7], [0, 1, 1]])", "shape"),
    ("DISPLAYNUBSPLINE([2, [0, 0, 0, 1, 2, 2, 2], [[0, 0], [1, 2], [3, 2], [4, 0]]])", "bbox"),
    ("ELLIPSE([2, 1])(8)", "all"),
    ("THINSOLID(BEZIERSURFACE([[[0, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 1, 0]]]))([0.5, 0.5, 0.25])", "differs"),
    ("PLANE([[0, 0, 0], [1, 0, 0], [0, 1, 0]])[0]", "all"),
    ("PLANE([[0, 0, 1], [1, 0, 1], [0, 1, 1]])[2]", "all"),
    ("MAP([S1, S2, lambda p: S1(p) * S2(p)])(PROD([INTERVALS(1)(3), INTERVALS(1)(3)]))", "differs"),
    ("MAP(lambda p: [p[0], p[0] * p[0]])(INTERVALS(2)(8))", "all"),
    ("SCHLEGEL2D(1)(T(3)(2)(CUBOID([1, 1, 1])))", "all"),
    # ---------------------------------------------------------------- colours, views
    ("COLOR(RED)(CUBOID([1, 1]))", "all"),
    ("COLOR([0.2, 0.4, 0.6])(CUBOID([1, 2]))", "all"),
    ("[[c[0], c[1], c[2], c[3]] for c in [RED, GREEN, BLUE, BLACK, WHITE, YELLOW]]", "all"),
    ("[[c[0], c[1], c[2], c[3]] for c in [CYAN, MAGENTA, GRAY, BROWN, PURPLE, ORANGE]]", "all"),
    ("HEX('#ff0000')(CUBOID([1, 1]))", "all"),
    ("MATERIAL([0.1, 0.1, 0.1, 1, 0.5, 0.2, 0.2, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0.2])(CUBOID([1, 1]))", "all"),
    ("SETPROPERTY(['name', 'box'])(STRUCT([CUBOID([1, 1])]))", "all"),
    ("PRINTPOL(CUBOID([1, 2]))", "all"),
    ("[DEFAULT_TOLERANCE, DEFAULT_MAX_NUM_SPLIT, DEFAULT_USE_OCTREE_PLANES]", "all"),
]


# Programs in pyplasm's own style (after the examples pyplasm ships), run unchanged by
# both libraries; each leaves its result in `out`. (name, mode, source)
PROGRAMS = [
    ("temple", "shape", """
def column(r, h):
    plinth = CUBOID([2.4 * r, 2.4 * r, h / 12.0])
    shaft = CYLINDER([r, (10.0 / 12.0) * h])(16)
    lintel = S(1)(3)(plinth)
    return TOP([TOP([TOP([plinth, shaft]), plinth]), lintel])

def gable(r, h, n):
    width = n * 3 * (2.4 * r)
    triangle = MKPOL([[[0, 0], [width, 0], [width / 2.0, h / 2]], [[1, 2, 3]], [[1]]])
    return R([2, 3])(PI / 2)(POWER([triangle, QUOTE([1.2 * r])]))

col = column(1, 12)
def colrow(n):
    return INSR(RIGHT)([col for i in range(n)])

front = TOP([colrow(4), gable(1, 12, 4)])
temple = STRUCT(CAT([[front, T(2)(6)], DOUBLE_DIESIS(3)([colrow(4), T(2)(6)]), [front]]))
ground = EMBED(1)(BOX([1, 2])(temple))
beams = POWER([POWER([QUOTE(DOUBLE_DIESIS(10)([0.6, -1.2])), QUOTE(AL([-0.7, DOUBLE_DIESIS(4)([-1, 5])]))]),
               QUOTE([-13, 0.6])])
out = STRUCT([temple, beams, ground])
VIEW(out)
"""),
    ("arm", "all", """
path = BEZIERCURVE([[0, 0, 0], [90, 0, 0], [90, 90, 0], [90, 90, 90]])
def sampling(n):
    return [[i / float(n)] for i in range(n + 1)]
def DOF(alpha):
    return COMP([T(2)(-18), R([1, 2])((PI / 180) * alpha)])
rod = T([1, 2])([-1, -19])(CUBOID([2, 20]))
def arm(angles):
    a1, a2, a3 = angles
    return STRUCT([rod, DOF(a1), rod, DOF(a2), rod, DOF(a3), rod])
out = S([1, 2])([0.1, 0.1])(STRUCT(AA(arm)(AA(path)(sampling(8)))))
"""),
    ("ashtray", "shape", """
bowl = DIFF([CYLINDER([10.0, 3.0])(48), T(3)(0.5)(CYLINDER([8.0, 3.0])(48))])
bar = CYLINDER([1.5, 30.0])(24)
notch_x = T([1, 3])([15, 3.0])(R([1, 3])(PI / 2)(bar))
notch_y = T([2, 3])([15, 3.0])(R([2, 3])(PI / 2)(bar))
out = DIFF([DIFF([bowl, notch_x]), notch_y])
VIEW(out)
"""),
    ("lathe", "shape", """
def lathe(section):
    def map_fn(point):
        u, v, w = point
        x, y, z = section([u, v])
        return [x * math.cos(w), x * math.sin(w), z]
    return map_fn
axis = BEZIER(S1)([[0, 0, 0], [0, 0, 3]])
rim = BEZIER(S1)([[2, 0, 0], [4, 0, 1], [0, 0, 2], [1, 0, 3]])
section = BEZIER(S2)([rim, axis])
dom = INTERVALS(1)(12)
out = MAP(lathe(section))(PROD([PROD([dom, INTERVALS(1)(1)]), S(1)(2 * PI)(INTERVALS(1)(16))]))
"""),
    ("colours", "all", """
point = MKPOL([[[0]], [[1]], [[1]]])
step = T([1, 2, 3])([1.5, 0, 0])
items = []
for shape in [point, CUBOID([1]), CUBOID([1, 1]), CUBOID([1, 1, 1])]:
    for colour in [RED, GREEN, BLUE]:
        items += [COLOR(colour)(shape), step]
out = STRUCT(items[:-1])
"""),
    ("tower", "shape", """
floor = DIFF([CUBOID([6, 6, 3]), T([1, 2, 3])([0.5, 0.5, 0.5])(CUBOID([5, 5, 3]))])
window = T([1, 3])([2, 1])(CUBOID([2, 1, 1.2]))
floor = DIFF([floor, window, T(2)(5.5)(window)])
storeys = STRUCT(DOUBLE_DIESIS(5)([floor, T(3)(3)]))
roof = T(3)(15)(JOIN([CUBOID([6, 6]), T([1, 2, 3])([3, 3, 4])(MK([0, 0, 0]))]))
out = STRUCT([storeys, roof])
"""),
    ("surfaces", "bbox", """
def u_dom(n):
    return INTERVALS(1)(n)
c1 = BEZIERCURVE([[0, 0, 0], [1, 2, 0], [2, 0, 0]])
c2 = BEZIERCURVE([[0, 0, 2], [1, 3, 3], [2, 0, 2]])
band = MAP(BEZIER(S2)([c1, c2]))(PROD([u_dom(8), u_dom(4)]))
walls = MAP(CYLINDRICALSURFACE([c1, [0, 0, 1]]))(EMBED(1)(PROD([u_dom(8), u_dom(1)])))
ring = RING([1, 2])([12, 1])
out = STRUCT([band, T(1)(4)(walls), T(2)(-4)(EMBED(1)(ring))])
"""),
]


# ------------------------------------------------------------------ summaries
def _plain(value):
    """Numbers, truth values, strings and (nested) sequences as JSON values, or None."""
    if isinstance(value, bool):
        return value
    if isinstance(value, (int, float)):
        return float(value)
    if isinstance(value, complex):
        return [value.real, value.imag]
    if isinstance(value, str):
        return value
    try:
        import numpy as np

        if isinstance(value, np.bool_):
            return bool(value)
        if isinstance(value, np.number):
            return float(value)
        if isinstance(value, np.ndarray):
            return _plain(value.tolist())
    except ImportError:
        pass
    if isinstance(value, (list, tuple)) or type(value).__name__ in ("map", "zip", "range"):
        items = [_plain(v) for v in value]
        return None if any(i is None and v is not None for i, v in zip(items, value)) else items
    return None


def _cell_measure(points, dim):
    import numpy as np

    p = np.asarray(points, dtype=np.float64)
    if dim == 0 or len(p) <= dim:
        return 0.0
    centred = p - p.mean(axis=0)
    _, s, vt = np.linalg.svd(centred, full_matrices=False)
    if len(s) < dim or s[dim - 1] <= 1e-9 * max(1.0, s[0]):
        return 0.0  # the cell has a lower dimension than the complex
    local = centred @ vt[:dim].T
    if dim == 1:
        return float(local.max() - local.min())
    from scipy.spatial import ConvexHull

    return float(ConvexHull(local).volume)


def _pol_summary(vertices, cells, dim, rn, bbox, cell_count=None):
    measure = sum(_cell_measure([vertices[i] for i in c], dim) for c in cells)
    return {"kind": "pol", "rn": rn, "dim": dim, "bbox": bbox,
            "cells": len(cells) if cell_count is None else cell_count, "measure": measure}


def summary_pyplasm(value):
    import pyplasm

    if isinstance(value, pyplasm.Hpc):
        rn, dim = pyplasm.RN(value), pyplasm.DIM(value)
        box = pyplasm.Plasm.limits(value)
        k = min(3, rn)
        bbox = [[box.p1[i] for i in range(1, k + 1)], [box.p2[i] for i in range(1, k + 1)]]
        verts, cells, _ = pyplasm.UKPOL(value)
        return _pol_summary(verts, [[i - 1 for i in c] for c in cells], dim, rn, bbox)
    return _value_summary(value)


def _value_summary(value):
    plain = _plain(value)
    if plain is None and value is not None:
        return {"kind": "other", "type": type(value).__name__}
    return {"kind": "value", "value": plain}


def summary_kinegraph(value):
    import numpy as np

    from kinegraph.geometry.mesh import Mesh
    from kinegraph.plasm.hpc import Hpc
    from kinegraph.plasm.values import bounds3
    from kinegraph.scene.node import Node

    if isinstance(value, Mesh):
        b = np.asarray(value.bounds)
        return {"kind": "pol", "rn": 3, "dim": 3, "bbox": b.tolist(), "cells": None,
                "measure": float(value.volume)}
    if isinstance(value, (Hpc, Node)):
        if isinstance(value, Node) and any(leaf.mesh is not None and leaf.hpc is None
                                           for _, leaf, _ in value.walk()):
            b = bounds3(value, "summary")
            total = sum(float(leaf.mesh.transformed(w).volume) for _, leaf, w in value.walk()
                        if leaf.mesh is not None)
            return {"kind": "pol", "rn": 3, "dim": 3, "bbox": b.tolist(), "cells": None, "measure": total}
        if isinstance(value, Node):
            leaves = [leaf.hpc.transformed(w, leaf.hpc.rn if np.allclose(w[2, :3], [0, 0, 1]) and w[2, 3] == 0
                                           and np.allclose(w[:2, 2], 0) else 3)
                      for _, leaf, w in value.walk() if leaf.hpc is not None]
            dim = max(h.dim for h in leaves)
            rn = max(h.rn for h in leaves)
            cells = sum(h.cell_count for h in leaves)
            measure = sum(h.measure for h in leaves if h.dim == dim)
            pts = np.concatenate([np.hstack([h.used_vertices(), np.zeros((len(h.used_vertices()), rn - h.rn))])
                                  for h in leaves])
            k = min(3, rn)
            bbox = [pts.min(axis=0)[:k].tolist(), pts.max(axis=0)[:k].tolist()]
            return {"kind": "pol", "rn": rn, "dim": dim, "bbox": bbox, "cells": cells, "measure": measure}
        k = min(3, value.rn)
        bbox = [value.bounds[0][:k].tolist(), value.bounds[1][:k].tolist()]
        return {"kind": "pol", "rn": value.rn, "dim": value.dim, "bbox": bbox,
                "cells": value.cell_count, "measure": value.measure}
    return _value_summary(value)


def evaluate(backend, cases=None):
    """{expression: summary} for every case, in the given backend's namespace; an
    expression that raises is summarised as ``{"kind": "error", "error": …}``."""
    namespace = {}
    if backend == "pyplasm":
        exec("from pyplasm import *", namespace)
        summarise = summary_pyplasm
    else:
        exec("from kinegraph.plasm import *", namespace)
        summarise = summary_kinegraph
    namespace["VIEW"] = lambda obj, *rest: obj  # pyplasm's VIEW opens a window and waits
    out = {}
    for expression, _ in (cases or CASES):
        try:
            out[expression] = summarise(eval(expression, dict(namespace)))
        except Exception as exc:  # noqa: BLE001 - a refusal is a result to record
            out[expression] = {"kind": "error", "error": f"{type(exc).__name__}: {exc}"[:200]}
    if cases is None:
        for name, _, source in PROGRAMS:
            names = dict(namespace)
            try:
                exec(source, names)
                out["program " + name] = summarise(names["out"])
            except Exception as exc:  # noqa: BLE001 - a failing program is a result to record
                out["program " + name] = {"kind": "error", "error": f"{type(exc).__name__}: {exc}"[:200]}
    return out


def language_names():
    """The upper-case names pyplasm.fenvs defines (functions and constants): the
    vocabulary of the language, without the C++ classes fenvs imports."""
    import inspect
    import re

    import pyplasm.fenvs

    with open(inspect.getsourcefile(pyplasm.fenvs)) as f:
        source = f.read()
    return sorted(set(re.findall(r"^(?:def\s+)?([A-Z][A-Z0-9_]*)\b\s*[(=]", source, re.M)))


def main(argv):
    backend = argv[1] if len(argv) > 1 else "kinegraph"
    if backend not in ("pyplasm", "kinegraph"):
        print("usage: pyplasm_reference.py pyplasm|kinegraph", file=sys.stderr)
        return 2
    import contextlib
    import io

    with contextlib.redirect_stdout(io.StringIO()):  # PRINT and PRINTPOL write to stdout
        results = evaluate(backend)
    record = {"made_by": "tools/pyplasm_reference.py " + backend, "python": sys.version.split()[0],
              "results": results}
    if backend == "pyplasm":
        import importlib.metadata

        record["pyplasm"] = importlib.metadata.version("pyplasm")
        record["names"] = language_names()
    text = json.dumps(record, indent=1, sort_keys=True, default=_nan_safe) + "\n"
    if len(argv) > 2:  # a file: pyplasm's C++ library writes to the process's stdout too
        with open(argv[2], "w") as out:
            out.write(text)
    else:
        sys.stdout.write(text)
    return 0


def _nan_safe(value):
    return None if isinstance(value, float) and not math.isfinite(value) else str(value)


if __name__ == "__main__":
    sys.exit(main(sys.argv))
