"""The planar wheeled snake in pymunk (thesis ch. 3 and 6; docs/conventions.md#planar-servo).

A chain of N + 1 rigid modules (module 0 = head) joined by N yaw joints, built procedurally
from :class:`SnakeParams`. The physics, per module and per joint:

- **Passive wheels.** Each module rides on an axle of passive wheels at its centre. Rolling
  costs little, sliding sideways a lot: a one-degree-of-freedom constraint (pymunk
  ``GrooveJoint`` along the module's axis against a kinematic ground anchor) stops lateral
  sliding as long as the force it needs stays below μ_lat·m·g, the Coulomb limit of the tyres;
  beyond it the module slides. A second, isotropic constraint (``PivotJoint`` without position
  correction) gives rolling resistance μ_long·m·g. Both are solved implicitly by pymunk's
  solver, so stiff friction costs no stability.
- **Servos.** Every joint carries a PD position servo with velocity feed-forward and a torque
  limit, applied as equal and opposite torques on the two modules it joins; the applied torque is
  recorded. It is a *stable PD* servo (Tan, Liu & Turk 2011): the gains act on the joint state one
  step ahead, τ = [k_p·(φ_cmd − φ − φ̇·dt) + k_d·(φ̇_cmd − φ̇)] / (1 + (k_p·dt + k_d)·dt/J), with J
  a diagonal estimate of the inertia the servo drives (:attr:`Snake2D.joint_inertia`). This stays
  stable for any gains at a 5 ms step, where a plain explicit PD diverges for the light modules;
  the price is that the effective stiffness cannot exceed about J/dt². An earlier model that
  enforced the joint rate as a rigid constraint over-constrained the chain together with the
  wheels (N + 1 no-slip conditions on 3 free coordinates): its torques were solver noise.
  The available torque follows a DC motor's torque–speed line (stall torque
  ``torque_limit``, no-load speed ``servo_max_speed``).
- **Joint limits** ±``joint_limit`` (``RotaryLimitJoint``, a hard stop; a joint moving at the
  servo's speed enters it by about one step of motion, ``servo_max_speed``·dt, before it pushes
  back; a fast wave that makes the 5 ms step chatter drives it deeper (0.29 rad measured at
  2 Hz): docs/conventions.md, "Planar servo model").

Conventions as in :mod:`snakelab.gait`: joint angle φ_i = θ_{i−1} − θ_i (front relative to rear).
Units: SI, rad. The simulation is deterministic: same parameters and commands give bit-identical
trajectories (pymunk is single-threaded here and draws no random numbers).

Speed: the solver's step takes a few µs; what costs is Python around it. :meth:`Snake2D.step`
therefore reads every module's state in one call of pymunk's batch API
(``pymunk.batch.get_space_bodies``), computes the servo torques in one compiled loop
(:func:`_servo_torques`, numba when installed) and writes the torques and the wheel anchors back
in one ``set_space_bodies`` call. The loop does the same floating-point operations in the same
order as the array formulas in its docstring, so the trajectories are the same bit for bit as
with per-body property access, which is still used when the space holds bodies of its own
(walls and obstacles on the space's static body do not count: its record is written back
unchanged). The two batch calls are made through :class:`_BatchIO`, which builds their C
records once instead of at every call (with the pymunk it was written for; otherwise through
``pymunk.batch``), and the record keeps each step's batch rows. With numba and that pymunk, the
whole step — read, servo torques, write, ``cpSpaceStep``, the clock, the record's row — is one
compiled call (:func:`_physics_step`, calling pymunk's C functions by address through
:mod:`snakelab.sim2d._ccall`), followed by what pymunk's ``Space.step`` does after the solver
(:func:`_space_chores`); a controller may run several steps in one such call
(:meth:`snakelab.control.CPGController.drive`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Callable

import numpy as np
import pymunk
import pymunk.batch as _batch

from snakelab import _validate as check

from snakelab._jit import ENGINE
from snakelab._jit import jit as _jit
from snakelab.sim2d import _ccall

GRAVITY = 9.81

_F = _batch.BodyFields
#: read per step: id (to check the record order), angle, position, angular velocity
_GET = _F.BODY_ID | _F.ANGLE | _F.POSITION | _F.ANGULAR_VELOCITY
#: written per step: position (the wheel anchors follow their module), torque
_SET = _F.POSITION | _F.TORQUE
_GET_LAYOUT = _batch.get_body_layout(_GET)
_SET_LAYOUT = _batch.get_body_layout(_SET)
_G_STRIDE, _G_ANGLE, _G_POS, _G_W = (_GET_LAYOUT.float_stride, _GET_LAYOUT[_F.ANGLE][0],
                                     _GET_LAYOUT[_F.POSITION][0], _GET_LAYOUT[_F.ANGULAR_VELOCITY][0])
_S_STRIDE, _S_POS, _S_TAU = (_SET_LAYOUT.float_stride, _SET_LAYOUT[_F.POSITION][0],
                             _SET_LAYOUT[_F.TORQUE][0])

try:  # the C entry points behind pymunk.batch, to skip its per-call set-up (see _BatchIO)
    from pymunk._chipmunk import ffi as _ffi
    from pymunk._chipmunk import lib as _lib

    _GET_FN = _ffi.addressof(_lib, "pmSpaceBodyGetIteratorFuncBatched")
    _SET_FN = _ffi.addressof(_lib, "pmSpaceBodySetIteratorFuncBatched")
    _ID_SIZE = _ffi.sizeof("uintptr_t")
    _FLOAT_SIZE = _ffi.sizeof("cpFloat")
    _DIRECT = _FLOAT_SIZE == 8 and hasattr(_batch.Buffer(), "_float_arr")
    #: the whole step in one compiled call (:func:`_physics_step`): numba, 64-bit addresses
    #: and the Space internals that :func:`_space_chores` repeats (pymunk 7)
    _COMPILED_STEP = (_DIRECT and _ccall.AVAILABLE and _ID_SIZE == 8
                      and _ffi.offsetof("pmFloatArray", "num") == 0
                      and all(hasattr(pymunk.Space(), a) for a in (
                          "_bodies_to_check", "_add_later", "_remove_later",
                          "_post_step_callbacks", "_removed_shapes", "_locked", "threaded",
                          "_handlers")))
except (ImportError, AttributeError):  # pragma: no cover - another pymunk: the public batch API
    _DIRECT = _COMPILED_STEP = False


def _address(cdata) -> int:
    return int(_ffi.cast("uintptr_t", cdata))


#: slots of :class:`_Kernel`'s address array (uint64) and parameter array (float64)
(_P_SPACE, _P_EACH, _P_STEP, _P_GET_FN, _P_GET_DATA, _P_SET_FN, _P_SET_DATA, _P_GET_NUM,
 _P_GET_IDS_NUM, _P_PUT_NUM, _P_GET_ARR, _P_GET_IDS_ARR, _P_FLOATS, _P_IDS, _P_PUT_N) = range(15)
(_Q_DT, _Q_KP, _Q_KD, _Q_SCALE, _Q_MAX_SPEED, _Q_TORQUE_LIMIT, _Q_LIMIT,
 _Q_STATIC_TORQUE) = range(8)


class _BatchIO:
    """The two batch calls of one step (``get_space_bodies`` into ``get``, ``set_space_bodies``
    from ``put``) with their C records made once, not at every call.

    ``pymunk.batch`` builds a ``pmBatchedData`` record and looks up the iterator function at
    every call (a few µs in Python, more than the solver's step of the bare snake takes in C);
    this does the same C calls with both made once. The float records of ``get`` are read as
    a numpy view that is made again only when pymunk has moved its array (it grows it when
    the space gains bodies). Used only with the pymunk it was written for (its ``Buffer``
    keeps ``_float_arr``/``_int_arr``); otherwise :class:`Snake2D` calls ``pymunk.batch``.
    """

    def __init__(self, get: "_batch.Buffer", put: "_batch.Buffer") -> None:
        self.get_floats, self.get_ints = get._float_arr, get._int_arr
        self.get_data = _ffi.new("pmBatchedData *")
        self.get_data.fields = _GET.value
        self.get_data.floatArray = self.get_floats
        self.get_data.intArray = self.get_ints
        self.put_floats = put._float_arr
        self.put_data = _ffi.new("pmBatchedData *")
        self.put_data.fields = _SET.value
        self.put_data.floatArray = self.put_floats
        self.put_data.intArray = put._int_arr
        self._buffers = (get, put)                 # the arrays above live as long as these
        self._at = (0, -1)
        self._view = np.zeros(0)

    def read(self, space) -> tuple[bytes, np.ndarray]:
        """(body ids as bytes, float records) of every body of ``space``, as pymunk.batch
        returns them (the float view is overwritten by the next read)."""
        floats, ints = self.get_floats, self.get_ints
        floats.num = 0
        ints.num = 0
        _lib.cpSpaceEachBody(space._space, _GET_FN, self.get_data)
        at = (int(_ffi.cast("uintptr_t", floats.arr)), floats.num)
        if at != self._at:
            self._view = np.frombuffer(_ffi.buffer(floats.arr, _FLOAT_SIZE * floats.num),
                                       dtype=float)
            self._at = at
        return _ffi.buffer(ints.arr, _ID_SIZE * ints.num)[:], self._view

    def write(self, space) -> None:
        """``set_space_bodies`` with the records of ``put``."""
        floats = self.put_floats
        n = floats.num
        floats.num = 0
        _lib.cpSpaceEachBody(space._space, _SET_FN, self.put_data)
        floats.num = n


@_jit
def _servo_torques(state, rows, anchor_rows, tgt, ff, dt, kp, kd, scale, max_speed, torque_limit,
                   limit, tau, out, static_row, static_torque):  # pragma: no cover - compiled
    """The servo torques of one step, written into pymunk's batch records.

    Element by element, in this order of operations (the array formulas of
    :meth:`Snake2D.step`)::

        φ̇ = w[:-1] − w[1:]
        err = (φ_cmd − (θ[:-1] − θ[1:])) − φ̇·dt
        τ = (k_p·err + k_d·(φ̇_ff − φ̇))·scale
        τ = min(max(τ, −τ_max·clip(1 + φ̇/ω_max, 0, 1)), τ_max·clip(1 − φ̇/ω_max, 0, 1))
        body torque k = (0 + τ_k) − τ_{k−1}   (the terms that exist)

    Args:
        state: the float records of ``get_space_bodies`` (angle, x, y, w per body).
        rows, anchor_rows: record index of module k and of its wheel anchor, (M,).
        tgt, ff: commanded angles (rad) and rates (rad/s), (N,).
        tau: out, the joint torques, (N,).
        out: out, the float records for ``set_space_bodies`` (x, y, torque per body).
        static_row: record index of the space's static body (−1: none), whose record is
            written as it is: its position read this step and ``static_torque``.

    Returns:
        0, or 1 when a target is not finite or beyond ±(limit + 1e-9), 2 when a rate is not
        finite (nothing is written then).
    """
    n = tgt.shape[0]
    for i in range(n):
        if not abs(tgt[i]) <= limit + 1e-9:
            return 1
        if not math.isfinite(ff[i]):
            return 2
    for i in range(n):
        a = rows[i] * _G_STRIDE
        b = rows[i + 1] * _G_STRIDE
        dphi = state[a + _G_W] - state[b + _G_W]
        err = (tgt[i] - (state[a + _G_ANGLE] - state[b + _G_ANGLE])) - dphi * dt
        t = (kp * err + kd * (ff[i] - dphi)) * scale
        speed = dphi / max_speed
        upper = torque_limit * min(max(1.0 - speed, 0.0), 1.0)
        lower = -torque_limit * min(max(1.0 + speed, 0.0), 1.0)
        tau[i] = min(max(t, lower), upper)
    for k in range(n + 1):
        bt = 0.0
        if k < n:
            bt += tau[k]
        if k > 0:
            bt -= tau[k - 1]
        src = rows[k] * _G_STRIDE + _G_POS
        x, y = state[src], state[src + 1]
        dst = rows[k] * _S_STRIDE
        out[dst + _S_POS] = x
        out[dst + _S_POS + 1] = y
        out[dst + _S_TAU] = bt
        dst = anchor_rows[k] * _S_STRIDE
        out[dst + _S_POS] = x
        out[dst + _S_POS + 1] = y
        out[dst + _S_TAU] = 0.0
    if static_row >= 0:
        src = static_row * _G_STRIDE + _G_POS
        dst = static_row * _S_STRIDE
        out[dst + _S_POS] = state[src]
        out[dst + _S_POS + 1] = state[src + 1]
        out[dst + _S_TAU] = static_torque
    return 0


@_jit
def _read_bodies(ptrs, ids, bound):  # pragma: no cover - compiled
    """``get_space_bodies`` into pymunk's batch arrays (the records ``state`` views).

    Returns:
        0, or 3 when the records are not the bound ones (another number of bodies, other ids,
        or pymunk moved its arrays): then the views must not be read.
    """
    _ccall.store_int(ptrs[_P_GET_NUM], 0)
    _ccall.store_int(ptrs[_P_GET_IDS_NUM], 0)
    _ccall.each_body(ptrs[_P_EACH], ptrs[_P_SPACE], ptrs[_P_GET_FN], ptrs[_P_GET_DATA])
    if (_ccall.load_address(ptrs[_P_GET_ARR]) != ptrs[_P_FLOATS]
            or _ccall.load_address(ptrs[_P_GET_IDS_ARR]) != ptrs[_P_IDS]
            or _ccall.load_int(ptrs[_P_GET_IDS_NUM]) != bound.shape[0]):
        return 3
    for i in range(bound.shape[0]):
        if ids[i] != bound[i]:
            return 3
    return 0


@_jit
def _physics_step(ptrs, state, ids, bound, rows, anchor_rows, tgt, ff, par, tau, out, clock,
                  rec, count):  # pragma: no cover - compiled
    """One physics step of :meth:`Snake2D.step` in C calls: read the bodies, the servo torques
    (:func:`_servo_torques`), write torques and anchors, ``cpSpaceStep``, the clock, and
    (when ``rec`` has rows) the record's row of this step.

    Args:
        ptrs: addresses (:class:`_Kernel`); state, ids: views of the read records; bound:
            the body ids the rows belong to.
        rows: record index of every module, then of the static body (−1: none);
            anchor_rows: of every wheel anchor.
        par: dt, k_p, k_d, the stable-PD scale, ω_max, τ_max, the joint limit, the static
            body's torque.
        clock: [time] s, advanced by dt (the same addition as ``time += dt``).
        rec, count: the record (rows t, module records, commands, torques) and its length.

    Returns:
        0, or what :func:`_read_bodies` or :func:`_servo_torques` return when nothing was
        written (3: bind anew; 1, 2: bad commands).
    """
    status = _read_bodies(ptrs, ids, bound)
    if status:
        return status
    n = tgt.shape[0]
    status = _servo_torques(state, rows, anchor_rows, tgt, ff, par[_Q_DT], par[_Q_KP],
                            par[_Q_KD], par[_Q_SCALE], par[_Q_MAX_SPEED], par[_Q_TORQUE_LIMIT],
                            par[_Q_LIMIT], tau, out, rows[n + 1], par[_Q_STATIC_TORQUE])
    if status:
        return status
    _ccall.store_int(ptrs[_P_PUT_NUM], 0)
    _ccall.each_body(ptrs[_P_EACH], ptrs[_P_SPACE], ptrs[_P_SET_FN], ptrs[_P_SET_DATA])
    _ccall.store_int(ptrs[_P_PUT_NUM], ptrs[_P_PUT_N])
    _ccall.space_step(ptrs[_P_STEP], ptrs[_P_SPACE], par[_Q_DT])
    clock[0] = clock[0] + par[_Q_DT]
    if rec.shape[0] > 0:
        _read_bodies(ptrs, ids, bound)        # the same bodies: pymunk defers adding others
        k = count[0]
        rec[k, 0] = clock[0]
        c = 1
        for m in range(n + 1):
            src = rows[m] * _G_STRIDE
            for j in range(_G_STRIDE):
                rec[k, c] = state[src + j]
                c += 1
        for i in range(n):
            rec[k, c + i] = tgt[i]
            rec[k, c + n + i] = tau[i]
        count[0] = k + 1
    return 0



@_jit
def _drive_step(k, x, rate, cmd, done, ptrs, state, ids, bound, rows, anchor_rows, par, tau,
                out, clock, rec, count):  # pragma: no cover - compiled
    """Step ``k`` of a controller's compiled drive loop (``CPGController.drive``,
    ``SlitheringController.drive``): :func:`_physics_step` towards the targets ``x`` at the
    rates ``rate``; taken, the targets go into ``cmd`` and ``done[0] = k + 1``; not taken,
    ``done[1]`` gets the status. Returns the status (0: go on)."""
    status = _physics_step(ptrs, state, ids, bound, rows, anchor_rows, x, rate, par, tau, out,
                           clock, rec, count)
    if status:
        done[1] = status
        return status
    for i in range(x.shape[0]):
        cmd[i] = x[i]
    done[0] = k + 1
    return 0


_NO_RECORD = np.zeros((0, 1))
#: physics steps per call of a controller's ``drive`` in :meth:`Snake2D.run`
_DRIVE_CHUNK = 1000


def _space_chores(space) -> None:
    """What pymunk's ``Space.step`` does after ``cpSpaceStep`` (pymunk 7): clear the removed
    shapes, add and remove what the collision callbacks deferred, run the post-step
    callbacks."""
    space._removed_shapes.clear()
    if space._add_later:
        space.add(*space._add_later)
        space._add_later.clear()
    removed = set()
    while space._remove_later:
        to_remove, _ = space._remove_later.popitem()
        if to_remove not in removed:
            removed.add(to_remove)
            space._remove(to_remove)
    if space._post_step_callbacks:
        for key in space._post_step_callbacks:
            space._post_step_callbacks[key](space)
        space._post_step_callbacks.clear()


class _Kernel:
    """The arguments of :func:`_physics_step` for one binding of a snake to its space's batch
    records: the C addresses, views of pymunk's arrays, the index arrays, the parameters."""

    def __init__(self, snake: "Snake2D", io: _BatchIO, ids: bytes) -> None:
        get, put = snake._get_buf, snake._set_buf
        floats, ints = get._float_arr, get._int_arr
        arr = _ffi.offsetof("pmFloatArray", "arr")
        iarr = _ffi.offsetof("pmIntArray", "arr")
        ptrs = np.zeros(15, dtype=np.uint64)
        ptrs[_P_SPACE] = _address(snake.space._space)
        ptrs[_P_EACH] = _address(_ffi.addressof(_lib, "cpSpaceEachBody"))
        ptrs[_P_STEP] = _address(_ffi.addressof(_lib, "cpSpaceStep"))
        ptrs[_P_GET_FN], ptrs[_P_SET_FN] = _address(_GET_FN), _address(_SET_FN)
        ptrs[_P_GET_DATA], ptrs[_P_SET_DATA] = _address(io.get_data), _address(io.put_data)
        ptrs[_P_GET_NUM] = _address(floats) + _ffi.offsetof("pmFloatArray", "num")
        ptrs[_P_GET_IDS_NUM] = _address(ints) + _ffi.offsetof("pmIntArray", "num")
        ptrs[_P_PUT_NUM] = _address(put._float_arr) + _ffi.offsetof("pmFloatArray", "num")
        ptrs[_P_GET_ARR], ptrs[_P_GET_IDS_ARR] = _address(floats) + arr, _address(ints) + iarr
        ptrs[_P_FLOATS], ptrs[_P_IDS] = _address(floats.arr), _address(ints.arr)
        ptrs[_P_PUT_N] = put._float_arr.num
        self.ptrs = ptrs
        self.state = np.frombuffer(_ffi.buffer(floats.arr, _FLOAT_SIZE * floats.num), dtype=float)
        self.ids = np.frombuffer(_ffi.buffer(ints.arr, _ID_SIZE * ints.num), dtype=np.uint64)
        self.bound = np.frombuffer(ids, dtype=np.uint64).copy()
        self.rows = np.append(snake._rows, snake._static_row).astype(np.int64)
        self.anchor_rows = snake._anchor_rows
        p = snake.params
        self.par = np.array([p.dt, p.servo_kp, p.servo_kd, snake._spd_scale, p.servo_max_speed,
                             p.torque_limit, p.joint_limit, 0.0])
        self.n = p.n_joints
        self.params = p                            # the parameters ``par`` was made from
        #: the space's static body when it has a record (its torque is written back as read)
        self.static = snake.space.static_body if snake._static_row >= 0 else None
        self._buffers = (get, put)                 # the memory above lives as long as these


@dataclass(frozen=True)
class SnakeParams:
    """Mechanical and numerical parameters of the planar snake.

    Defaults follow the thesis author's public MuJoCo model of this robot (docs/conventions.md#planar-servo):
    0.35 m modules, servos limited to ±20 N·m.

    Attributes:
        n_modules: N + 1 modules (≥ 3, i.e. N ≥ 2 joints).
        module_length: m, joint-to-joint length l_0.
        module_width: m, for drawing and collisions.
        module_mass: kg per module.
        friction_lateral: Coulomb coefficient across a module (wheels sliding sideways).
        friction_longitudinal: rolling-resistance coefficient along a module.
        head_caster: the head rides on a ball caster (isotropic rolling resistance, no lateral
            grip) instead of a wheel axle. Real snakes lift the head off the ground to look
            ahead; a head without lateral grip lets joint 1 turn it without dragging the body
            sideways, which head compensation (docs/conventions.md#head-compensation) relies on. ``False`` gives the head
            the same wheels as the body.
        servo_kp: proportional gain of the servos, N·m/rad.
        servo_kd: derivative gain of the servos, N·m·s/rad.
        torque_limit: N·m, servo stall torque.
        servo_max_speed: rad/s, no-load speed of the servos: the available torque falls
            linearly from ``torque_limit`` at rest to 0 at this joint speed (a DC motor's line).
        joint_limit: rad, mechanical range ±joint_limit.
        dt: physics step, s.
        solver_iterations: pymunk solver iterations per step.
    """

    n_modules: int = 9
    module_length: float = 0.35
    module_width: float = 0.10
    module_mass: float = 0.5
    friction_lateral: float = 3.0
    friction_longitudinal: float = 0.02
    head_caster: bool = True
    servo_kp: float = 1000.0
    servo_kd: float = 0.5
    torque_limit: float = 20.0
    servo_max_speed: float = 2.0 * math.pi
    joint_limit: float = math.pi / 2
    dt: float = 0.005
    solver_iterations: int = 10

    def __post_init__(self) -> None:
        check.integer("n_modules", self.n_modules, lo=3)
        check.real("module_length", self.module_length, 0.01, 10.0, unit="m")
        check.real("module_width", self.module_width, 0.001, 10.0, unit="m")
        check.real("module_mass", self.module_mass, 0.0, 1e3, lo_open=True, unit="kg")
        check.real("friction_lateral", self.friction_lateral, 0.0, 100.0)
        check.real("friction_longitudinal", self.friction_longitudinal, 0.0, 100.0)
        check.real("servo_kp", self.servo_kp, 0.0, 1e5, lo_open=True, unit="N·m/rad")
        check.real("servo_kd", self.servo_kd, 0.0, 1e3, unit="N·m·s/rad")
        check.real("torque_limit", self.torque_limit, 0.0, 1e4, lo_open=True, unit="N·m")
        check.real("servo_max_speed", self.servo_max_speed, 0.0, 1e3, lo_open=True, unit="rad/s")
        check.real("joint_limit", self.joint_limit, 0.0, math.pi, lo_open=True, unit="rad")
        check.real("dt", self.dt, 0.0, 0.02, lo_open=True, unit="s")
        check.integer("solver_iterations", self.solver_iterations, lo=1, hi=1000)
        if not isinstance(self.head_caster, bool):
            raise TypeError(f"head_caster must be a bool, got {self.head_caster!r}")

    @property
    def n_joints(self) -> int:
        """Number of yaw joints N (modules − 1)."""
        return self.n_modules - 1

    def with_(self, **changes) -> "SnakeParams":
        """A copy with the named fields changed (validated again)."""
        return replace(self, **changes)


@dataclass
class SnakeRecord:
    """Per-step records of a run (one row per physics step, after the step).

    Attributes:
        t: s, (T,).
        positions: module centres, m, (T, M, 2), module 0 = head.
        yaw: module yaw, rad, (T, M), unwrapped over time.
        joint_angles: measured φ, rad, (T, N).
        commanded: commanded φ, rad, (T, N).
        torques: applied servo torques, N·m, (T, N); positive drives φ up.
    """

    t: np.ndarray
    positions: np.ndarray
    yaw: np.ndarray
    joint_angles: np.ndarray
    commanded: np.ndarray
    torques: np.ndarray

    @property
    def head_yaw(self) -> np.ndarray:
        """rad, the head module's yaw at every recorded step, shape (T,)."""
        return self.yaw[:, 0]

    @property
    def head_xy(self) -> np.ndarray:
        """m, the head module's centre at every recorded step, shape (T, 2)."""
        return self.positions[:, 0]

    @property
    def com_xy(self) -> np.ndarray:
        """m, the mean of the module centres (centre of mass, equal masses), shape (T, 2)."""
        return self.positions.mean(axis=1)

    def after(self, t0: float) -> "SnakeRecord":
        """The part of the record with t ≥ t0."""
        m = self.t >= t0
        return SnakeRecord(self.t[m], self.positions[m], self.yaw[m], self.joint_angles[m],
                           self.commanded[m], self.torques[m])


class Snake2D:
    """The planar wheeled snake.

    It copies and pickles (``copy.deepcopy``, ``pickle``): a copy of a fresh snake runs as the
    original bit for bit; a copy of one that has run continues close to it, not exactly
    (measured: 0.17 mm apart after 0.5 s, 2.2 mm after 6 s; two copies agree with each other,
    so pymunk's copy probably leaves out the solver's warm start).

    Args:
        params: mechanics and numerics.
        head_pose: initial (x, y, yaw) of the head, the body laid straight behind it.
        space: an existing ``pymunk.Space`` to build into (worlds with walls add theirs);
            a new one is made when omitted.

    Example:
        >>> snake = Snake2D()
        >>> snake.step(np.zeros(8))
        >>> snake.joint_angles.shape
        (8,)
    """

    COLLISION_GROUP = 1
    #: collision callbacks that neither add nor remove anything nor register post-step
    #: callbacks (a :class:`~snakelab.sim2d.World` adds its contact log's): with only these
    #: (or none), several physics steps may run in one compiled call
    quiet_callbacks: frozenset = frozenset()

    def __init__(self, params: SnakeParams | None = None, head_pose=(0.0, 0.0, 0.0),
                 space: pymunk.Space | None = None) -> None:
        self.params = params or SnakeParams()
        if not isinstance(self.params, SnakeParams):
            raise TypeError(f"params must be a SnakeParams, got {type(self.params).__name__}")
        pose = check.array("head_pose", head_pose, shape=(3,))
        p = self.params
        self.space = space if space is not None else pymunk.Space()
        self.space.iterations = p.solver_iterations
        self.space.gravity = (0.0, 0.0)
        self._build(pose)
        self._clock = np.zeros(1)                 # [time]: the compiled step advances it
        self.time = 0.0
        self._yaw_prev = np.array([b.angle for b in self.modules])
        self._zero_rates = np.zeros(p.n_joints)
        self._get_buf = _batch.Buffer()
        self._io: _BatchIO | None = None          # the batch calls made once (when bound)
        self._kernel: _Kernel | None = None       # the whole step compiled (when bound)
        self._bound: bytes | None = None          # body ids in batch order, when bound
        self._unbound: bytes | None = None        # ids of a space batch access does not fit
        self._batch_state()
        self._cmd = np.zeros(p.n_joints)
        # one row per step: the time, the modules' batch rows (angle, x, y, w), commands,
        # torques; positions, yaw and joint angles are taken from the rows in record()
        self._rec = np.zeros((0, 1 + p.n_modules * _G_STRIDE + 2 * p.n_joints))
        self._rec_count = np.zeros(1, dtype=np.int64)
        self.recording = True

    @property
    def time(self) -> float:
        """Simulated time, s."""
        return float(self._clock[0])

    @time.setter
    def time(self, value: float) -> None:
        self._clock[0] = value

    # -- construction ---------------------------------------------------------------------
    def _build(self, pose: np.ndarray) -> None:
        p = self.params
        L, m = p.module_length, p.module_mass
        moment = pymunk.moment_for_box(m, (L, p.module_width))
        x0, y0, yaw0 = pose
        u = np.array([math.cos(yaw0), math.sin(yaw0)])
        filt = pymunk.ShapeFilter(group=self.COLLISION_GROUP)
        self.modules: list[pymunk.Body] = []
        self.shapes: list[pymunk.Shape] = []
        self._anchors: list[pymunk.Body] = []
        for k in range(p.n_modules):
            body = pymunk.Body(m, moment)
            body.position = tuple(np.array([x0, y0]) - k * L * u)
            body.angle = float(yaw0)
            shape = pymunk.Poly.create_box(body, (L * 0.96, p.module_width))
            shape.filter = filt
            shape.friction = 0.5
            shape.module_index = k
            anchor = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
            anchor.position = body.position
            rolling = pymunk.PivotJoint(body, anchor, (0.0, 0.0), (0.0, 0.0))
            rolling.max_bias = 0.0
            rolling.max_force = p.friction_longitudinal * m * GRAVITY
            self.space.add(body, shape, anchor, rolling)
            if not (k == 0 and p.head_caster):
                lateral = pymunk.GrooveJoint(body, anchor, (-L / 2, 0.0), (L / 2, 0.0), (0.0, 0.0))
                lateral.max_bias = 0.0
                lateral.max_force = p.friction_lateral * m * GRAVITY
                self.space.add(lateral)
            self.modules.append(body)
            self.shapes.append(shape)
            self._anchors.append(anchor)
        for k in range(1, p.n_modules):
            front, rear = self.modules[k - 1], self.modules[k]
            pivot = pymunk.PivotJoint(front, rear, (-L / 2, 0.0), (L / 2, 0.0))
            pivot.collide_bodies = False
            limit = pymunk.RotaryLimitJoint(front, rear, -p.joint_limit, p.joint_limit)
            limit.error_bias = 0.0            # a hard stop: remove any penetration in the next step
            self.space.add(pivot, limit)
        self._tau = np.zeros(p.n_joints)
        self._spd_scale = 1.0 / (1.0 + (p.servo_kp * p.dt + p.servo_kd) * p.dt / self.joint_inertia)

    @property
    def joint_inertia(self) -> float:
        """Diagonal estimate of the inertia a servo drives, kg·m²: one module's moment of inertia
        about its centre (used by the stable-PD servo; a smaller value damps more and tracks
        worse, measured: I/2 doubles the tracking error, with no gain in stability)."""
        p = self.params
        return pymunk.moment_for_box(p.module_mass, (p.module_length, p.module_width))

    # -- batch access to the bodies ----------------------------------------------------------
    def _bind_batch(self, ids: bytes) -> None:
        """Find the record of every module and anchor among the batch records with body ids
        ``ids`` (bodies in the order the space iterates them). Batch access is used only while
        the space holds the snake's bodies and, besides them, at most the space's static body
        (the one a :class:`~snakelab.sim2d.World`'s walls and obstacles are attached to, listed
        once it has shapes), since ``set_space_bodies`` writes every body: the static body's
        record is given its own position and torque back at every step (a no-op)."""
        order = memoryview(ids).cast("P").tolist()
        row = {bid: k for k, bid in enumerate(order)}
        mine = [b.id for b in self.modules] + [a.id for a in self._anchors]
        static = self.space.static_body
        extra = set(row) - set(mine)
        self._bound = self._kernel = None
        if (len(row) != len(order) or not set(mine) <= set(row) or not extra <= {static.id}
                or (extra and tuple(static.center_of_gravity) != (0.0, 0.0))):
            self._unbound = ids
            return
        m = len(self.modules)
        self._rows = np.array([row[i] for i in mine[:m]], dtype=np.int64)
        self._anchor_rows = np.array([row[i] for i in mine[m:]], dtype=np.int64)
        self._static_row = row.get(static.id, -1)
        self._set_arr = np.zeros(len(order) * _S_STRIDE)
        self._set_buf = _batch.Buffer()
        self._set_buf.set_float_buf(self._set_arr)
        if _DIRECT:
            self._io = _BatchIO(self._get_buf, self._set_buf)
        self._bound, self._unbound = ids, None
        self._kernel = (_Kernel(self, self._io, ids) if _COMPILED_STEP and self._io is not None
                        else None)

    def _static_torque(self) -> float:
        """The torque of the space's static body (its batch record is written back as it is)."""
        return self.space.static_body.torque if self._static_row >= 0 else 0.0

    def _batch_state(self) -> np.ndarray | None:
        """The batch records (angle, x, y, w per body) now, or ``None`` when batch access does
        not apply (the space holds other bodies than the snake's and its static body)."""
        io = self._io
        if io is not None:
            ids, state = io.read(self.space)
        else:
            buf = self._get_buf
            buf.clear()
            _batch.get_space_bodies(self.space, _GET, buf)
            ids, state = bytes(buf.int_buf()), None
        if ids != self._bound:
            if ids == self._unbound:
                return None
            self._bind_batch(ids)
            if self._bound is None:
                return None
        if state is None:
            state = np.frombuffer(self._get_buf.float_buf(), dtype=float)
        return state

    def __getstate__(self) -> dict:
        # pymunk's batch buffers do not pickle or copy: the copy binds anew at its first step
        state = self.__dict__.copy()
        for key in ("_get_buf", "_set_buf", "_set_arr"):
            state.pop(key, None)
        state["_bound"] = state["_unbound"] = state["_io"] = state["_kernel"] = None
        state["_rec"] = self._rec[:int(self._rec_count[0])].copy()
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._get_buf = _batch.Buffer()

    def _module_records(self) -> np.ndarray | None:
        """(M, 4) rows (angle, x, y, w) of the modules now, or ``None`` (see :meth:`_batch_state`)."""
        state = self._batch_state()
        if state is None:
            return None
        return state.reshape(-1, _G_STRIDE)[self._rows]

    # -- state ----------------------------------------------------------------------------
    @property
    def n_joints(self) -> int:
        """Number of yaw joints N (modules − 1)."""
        return self.params.n_joints

    @property
    def module_yaw(self) -> np.ndarray:
        """Yaw of every module, rad, (M,), continuous over time (not wrapped)."""
        rec = self._module_records()
        if rec is None:
            return np.array([b.angle for b in self.modules])
        return rec[:, _G_ANGLE].copy()

    @property
    def positions(self) -> np.ndarray:
        """Module centres, m, (M, 2)."""
        rec = self._module_records()
        if rec is None:
            return np.array([tuple(b.position) for b in self.modules])
        return rec[:, _G_POS:_G_POS + 2].copy()

    @property
    def joint_angles(self) -> np.ndarray:
        """Measured joint angles φ_i = θ_{i−1} − θ_i, rad, (N,)."""
        yaw = self.module_yaw
        return yaw[:-1] - yaw[1:]

    @property
    def joint_velocities(self) -> np.ndarray:
        """rad/s, joint angular velocities dφ_i/dt (joint 1 = the neck), shape (N,)."""
        w = np.array([b.angular_velocity for b in self.modules])
        return w[:-1] - w[1:]

    @property
    def head_pose(self) -> np.ndarray:
        """(x, y, yaw) of the head module."""
        h = self.modules[0]
        return np.array([h.position.x, h.position.y, h.angle])

    # -- stepping -------------------------------------------------------------------------
    def step(self, targets, rates=None) -> None:
        """Advance one physics step ``params.dt`` with the servos aiming at ``targets``.

        Args:
            targets: commanded joint angles, rad, (N,), each within ±joint_limit.
            rates: commanded joint rates for feed-forward, rad/s, (N,); zeros when omitted.

        Raises:
            ValueError: wrong shape, non-finite values or targets beyond the joint limit.
        """
        tgt = np.asarray(targets, dtype=float)
        ff = self._zero_rates if rates is None else np.asarray(rates, dtype=float)
        n = self._zero_rates.shape[0]
        if tgt.shape != (n,) or ff.shape != (n,):
            self._step_bodies(tgt, ff, rates)                 # raises
            return
        if self._kernel is not None and self._compiled_step(tgt, ff):
            return
        p = self.params
        state = self._batch_state()
        if state is None:
            self._step_bodies(tgt, ff, rates)
            return
        tau = np.empty(n)
        status = _servo_torques(state, self._rows, self._anchor_rows, tgt, ff, p.dt, p.servo_kp,
                                p.servo_kd, self._spd_scale, p.servo_max_speed, p.torque_limit,
                                p.joint_limit, tau, self._set_arr, self._static_row,
                                self._static_torque())
        if status:                       # bad commands: nothing written, raise the full message
            self._step_bodies(tgt, ff, rates)
            return
        if self._io is not None:
            self._io.write(self.space)
        else:
            _batch.set_space_bodies(self.space, _SET, self._set_buf)
        self._advance(tgt, tau)

    def _compiled_step(self, tgt: np.ndarray, ff: np.ndarray) -> bool:
        """:meth:`step` as one compiled call (:func:`_physics_step`) and pymunk's chores after
        ``cpSpaceStep`` (:func:`_space_chores`); ``False`` when it did not step (bodies to
        check, a threaded space, records to bind anew, bad commands: :meth:`step` goes on)."""
        ready = self._begin_compiled(1, quiet_only=False)
        if ready is None:
            return False
        k, rec, tau = ready
        clock = self._clock
        before = clock[0]
        try:
            status = _physics_step(k.ptrs, k.state, k.ids, k.bound, k.rows, k.anchor_rows, tgt, ff,
                                   k.par, tau, self._set_arr, clock, rec, self._rec_count)
        finally:
            self.space._locked = False
        space = self.space
        if status == 0 and (space._removed_shapes or space._add_later or space._remove_later
                            or space._post_step_callbacks):
            # pymunk's chores see the clock (and leave the bodies) as Space.step leaves them,
            # before the time advances and the step is recorded
            after = clock[0]
            clock[0] = before
            _space_chores(space)
            clock[0] = after
            self._cmd, self._tau = tgt, tau
            if self.recording:
                self._rec_count[0] -= 1
                self._record()
        return self._end_compiled(status, None if status else tgt, tau)

    def _begin_compiled(self, steps: int, quiet_only: bool = True) -> tuple | None:
        """Ready the space for ``steps`` physics steps in compiled code (:func:`_physics_step`,
        or a controller's loop around it, e.g. :meth:`snakelab.control.CPGController.drive`).

        Returns:
            (the :class:`_Kernel`, the record or an empty one, a fresh torque array): with
            ``_set_arr``, ``_clock`` and ``_rec_count`` the arguments of :func:`_physics_step`
            besides the commands; the space is then locked as pymunk locks it in a step. Or
            ``None``
            when compiled steps do not apply: no compiled kernel, bodies that pymunk still has
            to check, a threaded space, or (with ``quiet_only``, which several steps in one
            call need) a collision callback that is not known to leave the space alone
            (:attr:`quiet_callbacks`): what such a callback defers must be done right after
            its step, so those steps are taken one at a time.
        """
        space, k = self.space, self._kernel
        if k is None or space._bodies_to_check or space.threaded or k.params is not self.params:
            return None                             # (new params: the Python path reads them)
        if quiet_only:
            quiet = self.quiet_callbacks
            for handler in space._handlers.values():
                for cb in (handler.begin, handler.pre_solve, handler.post_solve,
                           handler.separate):
                    if cb is not None and cb not in quiet:
                        return None
        if self.recording:
            if self._rec_count[0] + steps > len(self._rec):
                self._reserve(steps)
            rec = self._rec
        else:
            rec = _NO_RECORD
        if k.static is not None:
            k.par[_Q_STATIC_TORQUE] = k.static.torque
        space._locked = True
        return k, rec, np.empty(k.n)

    def _end_compiled(self, status: int, tgt: np.ndarray | None, tau: np.ndarray) -> bool:
        """After compiled steps (the space already unlocked): pymunk's chores; the last taken
        step's commands and torques (``tgt``, ``tau``; ``tgt`` ``None``: no step taken) kept.
        Returns whether every step was taken (``status`` 0 of :func:`_physics_step`)."""
        if status == 3:
            self._kernel = None                     # the next _batch_state binds anew
        space = self.space
        if (space._post_step_callbacks or space._add_later or space._remove_later
                or space._removed_shapes):
            _space_chores(space)
        if tgt is not None:
            self._cmd = tgt
            self._tau = tau
        return status == 0

    def _reserve(self, steps: int) -> None:
        """Room in the record for ``steps`` more rows."""
        n = int(self._rec_count[0])
        if n + steps > len(self._rec):
            grown = np.zeros((max(2 * len(self._rec), n + steps, 1024), self._rec.shape[1]))
            grown[:n] = self._rec[:n]
            self._rec = grown

    def _check_commands(self, tgt, ff, rates) -> np.ndarray:
        p = self.params
        n = p.n_joints
        tgt = check.joint_targets("targets", tgt, n, p.joint_limit)
        if rates is not None and (ff.shape != (n,) or not np.all(np.isfinite(ff))):
            raise ValueError(f"rates must be a finite array of shape ({n},), got {ff!r}")
        return tgt

    def _step_bodies(self, tgt, ff, rates) -> None:
        """:meth:`step` through the bodies' properties, one body at a time (the space holds
        other bodies, or the commands are malformed: then this raises)."""
        p = self.params
        tgt = self._check_commands(tgt, ff, rates)
        yaw = np.array([b.angle for b in self.modules])
        w = np.array([b.angular_velocity for b in self.modules])
        dphi = w[:-1] - w[1:]
        # stable PD (Tan, Liu & Turk 2011): the gains act on the state one step ahead, with the
        # joint's acceleration taken from a diagonal estimate of its inertia
        err = tgt - (yaw[:-1] - yaw[1:]) - dphi * p.dt
        tau = (p.servo_kp * err + p.servo_kd * (ff - dphi)) * self._spd_scale
        # torque-speed line of the motor: less torque to speed up the faster the joint turns
        speed = dphi / p.servo_max_speed
        upper = p.torque_limit * np.clip(1.0 - speed, 0.0, 1.0)
        lower = -p.torque_limit * np.clip(1.0 + speed, 0.0, 1.0)
        tau = np.minimum(np.maximum(tau, lower), upper)
        # φ = θ_front − θ_rear: a positive τ turns the front module counter-clockwise
        body_torque = np.zeros(p.n_modules)
        body_torque[:-1] += tau
        body_torque[1:] -= tau
        for body, anchor, t in zip(self.modules, self._anchors, body_torque):
            body.torque = float(t)
            anchor.position = body.position
        self._advance(tgt, tau)

    def _advance(self, tgt: np.ndarray, tau: np.ndarray) -> None:
        dt = self.params.dt
        self.space.step(dt)
        self.time += dt
        self._cmd = tgt
        self._tau = tau
        if self.recording:
            self._record()

    def _record(self) -> None:
        self._reserve(1)
        rows = self._module_records()
        if rows is None:
            rows = np.zeros((len(self.modules), _G_STRIDE))
            rows[:, _G_ANGLE] = [b.angle for b in self.modules]
            rows[:, _G_POS:_G_POS + 2] = [tuple(b.position) for b in self.modules]
        k = int(self._rec_count[0])
        n = self.params.n_joints
        row = self._rec[k]
        row[0] = self.time
        row[1:1 + rows.size] = rows.ravel()
        row[1 + rows.size:1 + rows.size + n] = self._cmd
        row[1 + rows.size + n:] = self._tau
        self._rec_count[0] = k + 1

    def run(self, controller: Callable[[float, "Snake2D"], tuple], duration: float,
            progress: bool = False) -> SnakeRecord:
        """Run ``controller(t, snake) -> (targets, rates)`` for ``duration`` seconds.

        ``rates`` may be ``None``. Returns the whole record so far (see :meth:`record`).
        A controller with a method ``drive(snake, steps) -> steps taken`` (the controllers of
        :mod:`snakelab.control` have one) is handed the steps in chunks, which it may take in
        one compiled call each (the same steps as the call per step; what it does not take,
        the call per step takes).
        """
        if not callable(controller):
            raise TypeError(f"controller must be a callable (t, snake) -> (targets, rates), got "
                            f"{controller!r} ({type(controller).__name__})")
        duration = check.real("duration", duration, 0.0, unit="s")
        steps = int(round(duration / self.params.dt))
        if progress:
            from tqdm.auto import tqdm
            for _ in tqdm(range(steps), desc="sim2d", leave=False):
                self._controlled_step(controller)
            return self.record()
        # a controller that can take many steps in one compiled call (``drive``, e.g.
        # SlitheringController's and CPGController's: the same steps) takes them in chunks
        drive = getattr(controller, "drive", None)
        done = 0
        while done < steps:
            if drive is not None:
                taken = drive(self, min(steps - done, _DRIVE_CHUNK))
                done += taken
                if taken:
                    continue
                if done > 0:
                    drive = None                # it does not apply: the plain loop from here
            self._controlled_step(controller)
            done += 1
        return self.record()

    def _controlled_step(self, controller) -> None:
        out = controller(self.time, self)
        if not isinstance(out, (tuple, list)) or len(out) != 2:
            raise TypeError(f"controller must return a pair (targets, rates) (rates may be "
                            f"None), got {_describe(out)}")
        self.step(*out)

    def record(self) -> SnakeRecord:
        """Everything recorded so far as arrays."""
        m, n = self.params.n_modules, self.params.n_joints
        r = self._rec[:int(self._rec_count[0])]
        w = m * _G_STRIDE
        rows = r[:, 1:1 + w].reshape(-1, m, _G_STRIDE)
        yaw = np.ascontiguousarray(rows[:, :, _G_ANGLE])
        return SnakeRecord(t=r[:, 0].copy(),
                           positions=np.ascontiguousarray(rows[:, :, _G_POS:_G_POS + 2]),
                           yaw=yaw, joint_angles=yaw[:, :-1] - yaw[:, 1:],
                           commanded=r[:, 1 + w:1 + w + n].copy(), torques=r[:, 1 + w + n:].copy())


def _describe(value) -> str:
    """A short description of a controller's output for an error message."""
    if isinstance(value, np.ndarray):
        return f"a bare array of shape {value.shape}"
    if isinstance(value, tuple | list):
        return f"a {type(value).__name__} of {len(value)} items"
    return f"{value!r} ({type(value).__name__})"
