"""Where numba inlines the kernels' functions: into the batched loops only.

Every call of a compiled function that takes arrays costs an atomic increment and
decrement of each array's reference count (numba's runtime), and a batched loop calls
dozens per sample: about half its time went there. Inlined (numba's ``inline=`` at the
IR level), the calls vanish and numba's reference-count pruning removes the counts. The
per-sample step kernels of :class:`grfdist.Distributor` call the same functions without
inlining them: each is compiled for three argument layouts, and inlining every function
there would multiply its compile time for a per-call cost that Python's call overhead
dominates.
"""

from __future__ import annotations


def in_batch(expr, caller, callee) -> bool:
    """numba's inline cost model (``njit(inline=in_batch)``): True where the function
    being compiled (``caller``, the root of the inlining, whose work list receives the
    inlined blocks and so their calls too) is a batched kernel, named ``*_batch``."""
    return caller.func_id.func_name.endswith("_batch")
