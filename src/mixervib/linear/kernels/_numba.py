"""numba's ``njit`` when numba is installed (extra ``fast``), else None: the one place that
asks, so that every kernel module has the same answer. Also the few operations numba
does not spell that the kernels use (a non-temporal store, a store fence, an array's
address, an atomic counter), as intrinsics; None where numba is absent."""

from __future__ import annotations

import os

try:  # numba is optional: every kernel has a numpy twin that gives the same numbers
    from numba import njit
except ImportError:  # pragma: no cover - exercised where numba is absent
    njit = None

if os.environ.get("MIXERVIB_KERNELS", "").lower() == "numpy":
    njit = None  # the numpy twins everywhere (the tests run both)


def inlined(*functions, reassociate: bool = False):
    """A kernel's steps compiled to be inlined into it (one compiled loop nest), or the
    Python functions themselves where numba is absent. ``reassociate``: sums may be
    reordered (vectorised); their rounding then differs from the written order's."""
    if njit is None:
        return functions
    jit = njit(cache=True, nogil=True, error_model="numpy", inline="always",
               fastmath={"contract", "reassoc"} if reassociate else {"contract"})
    return tuple(jit(f) for f in functions)


def helpers(*functions, reassociate: bool = False):
    """A kernel's steps compiled as functions of their own (each cached, called from the
    kernel and left to LLVM to inline): quicker to compile than :func:`inlined` where the
    steps are many and call each other; the Python functions where numba is absent."""
    if njit is None:
        return functions
    jit = njit(cache=True, nogil=True, error_model="numpy",
               **({"fastmath": {"contract", "reassoc"}} if reassociate else {}))
    return tuple(jit(f) for f in functions)


# None where numba is absent: only the compiled kernels call these (as kernels.lanes)
stream_complex = store_fence = address = claim = None

if njit is not None:
    import platform

    from llvmlite import ir
    from numba import types
    from numba.core import cgutils
    from numba.extending import intrinsic

    _X86 = platform.machine().lower() in {"x86_64", "amd64", "i386", "i686", "x86"}

    @intrinsic
    def stream_complex(typingctx, h, k, re, im):
        """h[k] = re + j im (h: 1-D complex128, its elements 16-byte aligned, which the
        caller checks) as a non-temporal store: the line is written to memory without
        first being read into the cache, so a result far larger than the caches costs
        half the memory traffic. Whole 64-byte lines written in turn are what makes it
        pay: a line written in part costs more than a cached store. :func:`store_fence`
        after the last one, before the result is handed on."""
        sig = types.void(h, k, re, im)

        def codegen(context, builder, sig, args):
            ary = context.make_array(sig.args[0])(context, builder, args[0])
            ptr = cgutils.get_item_pointer(context, builder, sig.args[0], ary, [args[1]],
                                           wraparound=False)
            vec = ir.VectorType(ir.DoubleType(), 2)
            value = ir.Constant(vec, ir.Undefined)
            for lane, part in enumerate(args[2:]):
                value = builder.insert_element(value, part, ir.Constant(ir.IntType(32), lane))
            store = builder.store(value, builder.bitcast(ptr, vec.as_pointer()), align=16)
            store.set_metadata("nontemporal", builder.module.add_metadata(
                [ir.Constant(ir.IntType(32), 1)]))
            return context.get_dummy_value()

        return sig, codegen

    @intrinsic
    def store_fence(typingctx):
        """The stores before it ordered before any after it, non-temporal ones included:
        sfence on x86 (whose non-temporal stores are weakly ordered, and which LLVM's
        sequentially consistent fence, a locked instruction there, does not order), and
        that fence everywhere (dmb on ARM, whose barrier orders every store)."""
        sig = types.void()

        def codegen(context, builder, sig, args):
            if _X86:
                builder.call(cgutils.get_or_insert_function(
                    builder.module, ir.FunctionType(ir.VoidType(), []), "llvm.x86.sse.sfence"),
                    [])
            builder.fence("seq_cst")
            return context.get_dummy_value()

        return sig, codegen

    @intrinsic
    def address(typingctx, a):
        """The address of array a's first element, an unsigned integer."""
        sig = types.uintp(a)

        def codegen(context, builder, sig, args):
            ary = context.make_array(sig.args[0])(context, builder, args[0])
            return builder.ptrtoint(ary.data, context.get_value_type(types.uintp))

        return sig, codegen

    @intrinsic
    def claim(typingctx, counter):
        """counter[0] before it is raised by one, in one atomic step (counter: an int64
        array): threads running the same kernel share its blocks out this way, each
        taking the next one left, so that a thread the machine slows takes fewer."""
        if not (isinstance(counter, types.Array) and counter.dtype == types.int64):
            return None
        sig = types.int64(counter)

        def codegen(context, builder, sig, args):
            ary = context.make_array(sig.args[0])(context, builder, args[0])
            first = context.get_constant(types.intp, 0)
            ptr = cgutils.get_item_pointer(context, builder, sig.args[0], ary, [first],
                                           wraparound=False)
            return builder.atomic_rmw("add", ptr, ir.Constant(ir.IntType(64), 1),
                                      "monotonic")

        return sig, codegen
