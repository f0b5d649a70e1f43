"""Calls into pymunk's C library from compiled code (numba), by address.

A physics step of :class:`~snakelab.sim2d.Snake2D` is four C calls: read every body's state
(``cpSpaceEachBody`` with pymunk's batch iterator), write the torques and anchors back (the same
with the setter), and ``cpSpaceStep``. Made from Python, each goes through cffi and costs more
than the solver's step of the bare snake; made from one compiled function (:mod:`numba`), they
cost what the C functions cost. These intrinsics call a C function whose address is a
``uint64`` (taken from pymunk's cffi library once, see ``snake._BatchIO``) and read and write
the ``int`` counters of pymunk's batch arrays. Pointers are passed as ``uint64`` (``uintptr_t``
on the 64-bit platforms pymunk ships wheels for; ``snake._DIRECT`` checks it). They are
intrinsics, not ``ctypes`` objects, so the functions that use them are cached on disk and
their calls cost no Python.

Only with numba (``AVAILABLE``); without it, nothing here is used.
"""

from __future__ import annotations

from snakelab._jit import ENGINE

AVAILABLE = False

if ENGINE == "numba":  # pragma: no branch - the environment decides
    try:
        from llvmlite import ir
        from numba import types
        from numba.extending import intrinsic

        AVAILABLE = True
    except ImportError:  # pragma: no cover
        AVAILABLE = False

if AVAILABLE:
    _I64 = ir.IntType(64)
    _I32 = ir.IntType(32)

    @intrinsic
    def each_body(typingctx, fn, space, func, data):  # pragma: no cover - compiled
        """``fn(space, func, data)`` (``cpSpaceEachBody``), all ``uint64`` addresses."""
        sig = types.void(types.uint64, types.uint64, types.uint64, types.uint64)

        def codegen(context, builder, signature, args):
            fnty = ir.FunctionType(ir.VoidType(), [_I64, _I64, _I64])
            builder.call(builder.inttoptr(args[0], fnty.as_pointer()), args[1:])
            return context.get_dummy_value()

        return sig, codegen

    @intrinsic
    def space_step(typingctx, fn, space, dt):  # pragma: no cover - compiled
        """``fn(space, dt)`` (``cpSpaceStep``): ``fn`` and ``space`` ``uint64`` addresses, ``dt`` s."""
        sig = types.void(types.uint64, types.uint64, types.float64)

        def codegen(context, builder, signature, args):
            fnty = ir.FunctionType(ir.VoidType(), [_I64, ir.DoubleType()])
            builder.call(builder.inttoptr(args[0], fnty.as_pointer()), args[1:])
            return context.get_dummy_value()

        return sig, codegen

    @intrinsic
    def store_int(typingctx, address, value):  # pragma: no cover - compiled
        """``*(int *)address = value`` (a counter of a pymunk batch array)."""
        sig = types.void(types.uint64, types.int64)

        def codegen(context, builder, signature, args):
            ptr = builder.inttoptr(args[0], _I32.as_pointer())
            builder.store(builder.trunc(args[1], _I32), ptr)
            return context.get_dummy_value()

        return sig, codegen

    @intrinsic
    def load_int(typingctx, address):  # pragma: no cover - compiled
        """``*(int *)address`` as an int64."""
        sig = types.int64(types.uint64)

        def codegen(context, builder, signature, args):
            ptr = builder.inttoptr(args[0], _I32.as_pointer())
            return builder.sext(builder.load(ptr), _I64)

        return sig, codegen

    @intrinsic
    def load_address(typingctx, address):  # pragma: no cover - compiled
        """``*(uintptr_t *)address`` (where a pymunk batch array keeps its data)."""
        sig = types.uint64(types.uint64)

        def codegen(context, builder, signature, args):
            return builder.load(builder.inttoptr(args[0], _I64.as_pointer()))

        return sig, codegen
