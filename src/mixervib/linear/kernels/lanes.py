"""Four lanes at a time, written out: the FRF kernel's inner loops over its lanes as
explicit 4-wide vector operations (LLVM IR through numba intrinsics).

numba's own loop over the lanes took 1.6-2.5 ns per column and lane for a rotation,
this one 0.7-1.1 ns (measured in alternation, data in L1). The likely cause: LLVM
vectorises such a loop only behind run-time checks that the four to seven arrays it
touches do not overlap (numba cannot tell it so), which for 32 lanes cost more than the
work. Each function below is the scalar expression its docstring gives, on lanes
``lane`` to ``lane + 3`` (the caller steps by four over a lane count that four divides),
with the same operations in the same order, contracted to FMA as numba contracts them:
the numbers are the scalar loop's, bit for bit (tested).

None where numba is absent (the kernels' numpy twins are used then).
"""

from __future__ import annotations

from mixervib.linear.kernels._numba import njit

rotate4 = submul4 = scale4 = None

if njit is not None:
    from llvmlite import ir
    from numba import types
    from numba.core import cgutils
    from numba.extending import intrinsic

    _V4 = ir.VectorType(ir.DoubleType(), 4)
    _FAST = ("contract",)  # numba's fastmath={"contract"}: a * b + c may become one FMA

    def _contiguous(*arrays):
        """Whether every one is a C-contiguous float64 array (four lanes then lie side
        by side from any element): the typing refuses the others."""
        return all(isinstance(a, types.Array) and a.layout == "C" and a.dtype == types.float64
                   for a in arrays)

    def _indices(context, builder, sig, args, which):
        """The arguments at positions ``which`` as intp (the indices of an element)."""
        return {k: context.cast(builder, args[k], sig.args[k], types.intp) for k in which}

    def _at(context, builder, aryty, ary, index):
        """A <4 x double>* at ary[index] (the lanes contiguous from there)."""
        a = context.make_array(aryty)(context, builder, ary)
        ptr = cgutils.get_item_pointer(context, builder, aryty, a, index, wraparound=False)
        return builder.bitcast(ptr, _V4.as_pointer())

    class _Ops:
        def __init__(self, builder):
            self.b = builder

        def mul(self, x, y):
            return self.b.fmul(x, y, flags=_FAST)

        def add(self, x, y):
            return self.b.fadd(x, y, flags=_FAST)

        def sub(self, x, y):
            return self.b.fsub(x, y, flags=_FAST)

        def load(self, ptr):
            return self.b.load(ptr, align=8)

        def store(self, value, ptr):
            self.b.store(value, ptr, align=8)

    @intrinsic
    def rotate4(typingctx, Ar, Ai, c, r, j, lane, cg, sr, si):
        """Rows c and r of column j times the rotation [[cg, s], [-conj(s), cg]],
        s = sr + j si: with x = A[c, j], y = A[r, j] (real parts xr, yr; imaginary
        xi, yi), A[c, j] = cg x + s y and A[r, j] = cg y - conj(s) x, written
        xr' = cg xr + sr yr - si yi, xi' = cg xi + sr yi + si yr,
        yr' = cg yr - sr xr - si xi, yi' = cg yi - sr xi + si xr."""
        if not _contiguous(Ar, Ai, cg, sr, si):
            return None
        sig = types.void(Ar, Ai, c, r, j, lane, cg, sr, si)

        def codegen(context, builder, sig, args):
            t, (Ar_, Ai_, _, _, _, _, cg_, sr_, si_) = sig.args, args
            c_, r_, j_, l_ = _indices(context, builder, sig, args, (2, 3, 4, 5)).values()
            o = _Ops(builder)
            pxr, pxi = (_at(context, builder, t[k], a, [c_, j_, l_])
                        for k, a in ((0, Ar_), (1, Ai_)))
            pyr, pyi = (_at(context, builder, t[k], a, [r_, j_, l_])
                        for k, a in ((0, Ar_), (1, Ai_)))
            g, s, u = (o.load(_at(context, builder, t[k], a, [l_]))
                       for k, a in ((6, cg_), (7, sr_), (8, si_)))
            xr, xi, yr, yi = (o.load(p) for p in (pxr, pxi, pyr, pyi))
            o.store(o.sub(o.add(o.mul(g, xr), o.mul(s, yr)), o.mul(u, yi)), pxr)
            o.store(o.add(o.add(o.mul(g, xi), o.mul(s, yi)), o.mul(u, yr)), pxi)
            o.store(o.sub(o.sub(o.mul(g, yr), o.mul(s, xr)), o.mul(u, xi)), pyr)
            o.store(o.add(o.sub(o.mul(g, yi), o.mul(s, xi)), o.mul(u, xr)), pyi)
            return context.get_dummy_value()

        return sig, codegen

    @intrinsic
    def submul4(typingctx, Xr, Xi, c, r, j, Zr, Zi, lane):
        """X[c, j] -= Z[c, r] X[r, j] (complex), written
        Xr[c, j] -= zr Xr[r, j] - zi Xi[r, j], Xi[c, j] -= zr Xi[r, j] + zi Xr[r, j]
        with zr + j zi = Z[c, r]."""
        if not _contiguous(Xr, Xi, Zr, Zi):
            return None
        sig = types.void(Xr, Xi, c, r, j, Zr, Zi, lane)

        def codegen(context, builder, sig, args):
            t, (Xr_, Xi_, _, _, _, Zr_, Zi_, _) = sig.args, args
            c_, r_, j_, l_ = _indices(context, builder, sig, args, (2, 3, 4, 7)).values()
            o = _Ops(builder)
            pcr, pci = (_at(context, builder, t[k], a, [c_, j_, l_])
                        for k, a in ((0, Xr_), (1, Xi_)))
            xr, xi = (o.load(_at(context, builder, t[k], a, [r_, j_, l_]))
                      for k, a in ((0, Xr_), (1, Xi_)))
            zr, zi = (o.load(_at(context, builder, t[k], a, [c_, r_, l_]))
                      for k, a in ((5, Zr_), (6, Zi_)))
            o.store(o.sub(o.load(pcr), o.sub(o.mul(zr, xr), o.mul(zi, xi))), pcr)
            o.store(o.sub(o.load(pci), o.add(o.mul(zr, xi), o.mul(zi, xr))), pci)
            return context.get_dummy_value()

        return sig, codegen

    @intrinsic
    def scale4(typingctx, Xr, Xi, c, j, gr, gi, lane):
        """X[c, j] *= gr + j gi (complex), written
        Xr[c, j] = xr gr - xi gi, Xi[c, j] = xr gi + xi gr."""
        if not _contiguous(Xr, Xi, gr, gi):
            return None
        sig = types.void(Xr, Xi, c, j, gr, gi, lane)

        def codegen(context, builder, sig, args):
            t, (Xr_, Xi_, _, _, gr_, gi_, _) = sig.args, args
            c_, j_, l_ = _indices(context, builder, sig, args, (2, 3, 6)).values()
            o = _Ops(builder)
            pr, pi = (_at(context, builder, t[k], a, [c_, j_, l_])
                      for k, a in ((0, Xr_), (1, Xi_)))
            g, h = (o.load(_at(context, builder, t[k], a, [l_]))
                    for k, a in ((4, gr_), (5, gi_)))
            xr, xi = o.load(pr), o.load(pi)
            o.store(o.sub(o.mul(xr, g), o.mul(xi, h)), pr)
            o.store(o.add(o.mul(xr, h), o.mul(xi, g)), pi)
            return context.get_dummy_value()

        return sig, codegen
