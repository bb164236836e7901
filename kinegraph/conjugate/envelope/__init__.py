"""The envelope solver: the surface a moving cutter generates.

For every sample (g, t) of the grid parameter g (the surface parameter that is not
solved for) and the time t, the condition of contact con(u, v, t) = 0 is solved for
the other parameter s — on the whole grid at once:

1. *scan* (:mod:`.scan`): con on a (g, s, t) lattice as one matrix product
   (surface part ⊗ twist, see :mod:`kinegraph.conjugate.symbolic`), done in chunks
   of t to bound memory; sign changes along s are brackets;
2. *refine*: every bracket at once by vectorized Illinois regula falsi
   (:mod:`kinegraph.conjugate.roots`);
3. *classify*: a parallel circle whose |con| stays below a tolerance for every s is
   *sliding contact* (:mod:`.sliding`: the whole circle touches; flagged, filled
   from its neighbours, never a failure); roots are labelled by the slope of con
   (rising or falling) and their rank, which keeps sheets continuous; a point where
   the generated surface's tangents ∂r2/∂g, ∂r2/∂t become parallel, or where its
   orientation flips, is *singular* (:mod:`.evaluate`): flagged, reported, and the
   mesh is split there;
4. *mesh* (:mod:`.assemble`): sheets are triangulated in the blank frame, the
   trimming surfaces at the first and last instant are added (:mod:`.trim`),
   non-tangent profile corners are bridged by seams (:mod:`.seams`), boundary
   vertices are welded, triangles face out of the cut.

:func:`solve_envelope` (in :mod:`.driver`) runs the stages under
:class:`EnvelopeOptions`; it returns an :class:`EnvelopeResult` (:mod:`.results`).
Lengths in scene units, angles in radians, time in seconds.
"""

from kinegraph.conjugate.envelope.assemble import ENVELOPE_COLOR, TRIM_COLOR, assemble
from kinegraph.conjugate.envelope.driver import solve_envelope, solve_with
from kinegraph.conjugate.envelope.options import EnvelopeOptions
from kinegraph.conjugate.envelope.patch import PatchSolution
from kinegraph.conjugate.envelope.results import CompositeEnvelopeResult, EnvelopeResult, Sheet

__all__ = ["solve_envelope", "solve_with", "EnvelopeOptions", "EnvelopeResult",
           "CompositeEnvelopeResult", "PatchSolution", "Sheet", "assemble",
           "ENVELOPE_COLOR", "TRIM_COLOR"]
