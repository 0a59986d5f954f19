"""Forward kinematics and Jacobians on the one joint representation, compiled, for one configuration or a batch.

Link frame i = link frame i−1 · T_parent_joint_i · Motion_i(q_i + offset_i); link frame 0 = T_world_base;
the tool = link frame n · T_flange_tool.

This module also holds the compiled core that every algorithm shares (numba, cached in ``__pycache__``): the
chain walk (`link_frames`) on the model packed as one array (`RobotModel.kernel_array`), used
by FK, J and J̇ here, by RNEA, CRBA, C, g and forward dynamics in `toolkit.dynamics` and by the LM iteration of
`toolkit.ik.numeric`. Each algorithm is a one-configuration kernel that checks its inputs and result (finite,
the right length) and returns a status (`raise_for_status` turns a bad one into the error), called

* for one float64 (n,) configuration through its `entry` (no Python-side checks: the lean path, about a
  microsecond in all), and
* for anything else through `compiled`: arrays normalised once (`joint_array`), then the entry or the batch
  kernel, which runs the rows (N, n) in this thread below `PARALLEL_ROWS` and on every core (`numba.prange`)
  above, so that a small batch pays no thread start-up.

Each algorithm has its own batch kernel of the same few lines (``_tool_pose_batch`` …): numba cannot cache a
kernel that takes the per-configuration function as an argument, and one uncached kernel would recompile in
every process.
"""

from __future__ import annotations

import sys
from typing import Literal

import numpy as np
from numba import njit, prange
from numba.core import event

from .model import (K_OFFSET, K_REVOLUTE, K_T, STATUS_INPUT, STATUS_OK, STATUS_OVERFLOW, RobotModel, joint_array,
                    raise_for_status, same_shapes)
from .spatial import GIMBAL_TOL, matrix_to_euler_zyx, rot_h, trans

#: Batches of at least this many configurations run on every core.
PARALLEL_ROWS = 1024


class _CompileNotice(event.Listener):
    """Says once per process, on stderr, that the toolkit's kernels are being compiled: numba does it on their
    first use in a fresh checkout (or after an edit) and loads them from its cache afterwards."""

    said = False

    def on_start(self, ev: event.Event) -> None:
        function = getattr(ev.data.get("dispatcher"), "py_func", None)
        if not _CompileNotice.said and getattr(function, "__module__", "").startswith("toolkit."):
            _CompileNotice.said = True
            print("toolkit: compiling the numba kernels (once per checkout, then cached in __pycache__)",
                  file=sys.stderr, flush=True)

    def on_end(self, ev: event.Event) -> None:
        pass


event.register("numba:compile", _CompileNotice())


# --- calling the compiled kernels -----------------------------------------------------------


def entry(body):
    """The Python-facing twin of a one-configuration kernel `body` (njit): the same function (and the same cache
    entry), compiled for the argument types of its first call (which `compiled` makes, with normalised arrays),
    then locked — numba's ``_can_compile`` switch, what `Dispatcher.disable_compile` sets — so that other
    argument types (a list, an int, read-only or strided array, a batch) raise TypeError at once instead of
    compiling another version. A public function calls its entry first and answers TypeError with `compiled`;
    the batch kernels call `body` itself (not inlined: numba's parallel passes would turn its array statements
    into nested parallel loops).

    >>> kernel = entry(cholesky_solve)                        # locked until its first call through call_entry
    >>> call_entry(kernel, np.eye(2), np.ones(2)), len(kernel.overloads)
    (True, 1)
    """
    kernel = njit(cache=True)(body.py_func)
    kernel._can_compile = False
    return kernel


def call_entry(kernel, *args):
    """kernel(*args), compiling it (or loading it from numba's cache) on its first call in this process.

    >>> call_entry(entry(first_status), np.array([0, 3], np.int8))
    3
    """
    if kernel.overloads:
        return kernel(*args)
    kernel._can_compile = True
    try:
        return kernel(*args)
    finally:
        kernel._can_compile = False


def compiled(model: RobotModel, one, batch, shape: tuple[int, ...], what: str, options: tuple = (), *,
             other=None, **arrays: np.ndarray) -> np.ndarray:
    """The normalising path of a compiled algorithm: the joint arrays (named as in errors) made float64 (n,) or
    (N, n) of one shape, then one call of the entry `one` or of `batch` with (P, *arrays, *options, result);
    `shape` is one configuration's result shape. Raises what a bad status stands for (`raise_for_status`).

    >>> import toolkit as tk
    >>> compiled(tk.load_model("planar2r"), _tool_pose_one, _tool_pose_batch, (4, 4), "FK", q=[[0.0, 0.0]]).shape
    (1, 4, 4)
    """
    xs = {name: joint_array(model, x, name) for name, x in arrays.items()}
    same_shapes(model, **xs)
    first = next(iter(xs.values()))
    out = np.empty(first.shape[:-1] + shape)
    args = (model.kernel_array, *xs.values(), *options, out)
    status = call_entry(one, *args) if first.ndim == 1 else batch(*args)
    if status:
        raise_for_status(model, status, what, out, other=other, **xs)
    return out


@njit(cache=True)
def first_status(status: np.ndarray) -> int:
    """The first non-zero entry of a status vector (STATUS_OK when there is none).

    >>> first_status(np.array([0, 2, 1], np.int8))
    2
    """
    for s in status:
        if s:
            return s
    return STATUS_OK


# --- the compiled chain (shared by every algorithm) -----------------------------------------


@njit(cache=True, inline="always")
def _finite_vector(x: np.ndarray) -> bool:
    """True when every entry of the vector x is finite (branch-free: x · 0 is 0 for finite x, NaN otherwise)."""
    s = 0.0
    for i in range(x.shape[0]):
        s += x[i] * 0.0
    return s == 0.0


@njit(cache=True, inline="always")
def all_finite(x: np.ndarray) -> bool:
    """True when every entry of x (any shape, C-contiguous) is finite.

    >>> all_finite(np.array([[1.0, 2.0], [3.0, np.inf]]))
    False
    """
    return _finite_vector(x.ravel())


@njit(cache=True, inline="always")
def joint_vector_ok(P: np.ndarray, x: np.ndarray) -> bool:
    """True when x is a finite vector of the model's n joint values (P: the kernel array, n + 2 rows).

    >>> import toolkit as tk
    >>> P = tk.load_model("planar2r").kernel_array
    >>> joint_vector_ok(P, np.zeros(2)), joint_vector_ok(P, np.zeros(3)), joint_vector_ok(P, np.array([0.0, np.nan]))
    (True, False, False)
    """
    return x.shape[0] == P.shape[0] - 2 and _finite_vector(x)


@njit(cache=True, inline="always")
def _base_pose(P: np.ndarray, F: np.ndarray, i: int) -> None:
    """F[i] (a frame of F (m, 4, 4)) = T_world_base (row 0 of the kernel array)."""
    for r in range(3):
        for c in range(4):
            F[i, r, c] = P[0, K_T + 4 * r + c]
    F[i, 3, 0], F[i, 3, 1], F[i, 3, 2], F[i, 3, 3] = 0.0, 0.0, 0.0, 1.0


@njit(cache=True, inline="always")
def _compose(P: np.ndarray, row: int, F: np.ndarray, src: int, dst: int) -> None:
    """F[dst] = F[src] · T_row, T_row the fixed transform of kernel-array row `row` (T_parent_joint of joint `row`,
    or T_flange_tool for row n + 1); frames (4, 4) with last row [0 0 0 1]. The compiled kernels index arrays
    instead of taking views of them (a view costs more than the arithmetic here)."""
    for r in range(3):
        a, b, c_, d = F[src, r, 0], F[src, r, 1], F[src, r, 2], F[src, r, 3]
        for c in range(4):
            F[dst, r, c] = a * P[row, K_T + c] + b * P[row, K_T + 4 + c] + c_ * P[row, K_T + 8 + c]
        F[dst, r, 3] += d
    F[dst, 3, 0], F[dst, 3, 1], F[dst, 3, 2], F[dst, 3, 3] = 0.0, 0.0, 0.0, 1.0


@njit(cache=True, inline="always")
def _move(P: np.ndarray, row: int, value: float, F: np.ndarray, i: int) -> None:
    """F[i] = F[i] · Rot(z, value + offset) (revolute) or F[i] · Trans(z, value + offset) (prismatic), joint `row`."""
    value += P[row, K_OFFSET]
    if P[row, K_REVOLUTE] != 0.0:
        cs, sn = np.cos(value), np.sin(value)
        for r in range(3):
            x, y = F[i, r, 0], F[i, r, 1]
            F[i, r, 0] = cs * x + sn * y
            F[i, r, 1] = cs * y - sn * x
    else:
        for r in range(3):
            F[i, r, 3] += value * F[i, r, 2]


@njit(cache=True)
def link_frames(P: np.ndarray, q: np.ndarray, poses: np.ndarray) -> None:
    """poses[i] = T_world_link_i for i = 0..n at q (n,), and the tool at poses[n + 1] when poses has n + 2 frames.
    The one forward-kinematics loop.

    >>> import toolkit as tk
    >>> poses = np.empty((4, 4, 4))
    >>> link_frames(tk.load_model("planar2r").kernel_array, np.zeros(2), poses)
    >>> poses[-1, :3, 3].round(3).tolist()                     # the tool
    [0.9, 0.0, 1.0]
    """
    n = q.shape[0]
    _base_pose(P, poses, 0)
    for i in range(1, n + 1):
        _compose(P, i, poses, i - 1, i)
        _move(P, i, q[i - 1], poses, i)
    if poses.shape[0] > n + 1:
        _compose(P, n + 1, poses, n, n + 1)


@njit(cache=True, inline="always")
def cross(a0: float, a1: float, a2: float, b0: float, b1: float, b2: float) -> tuple[float, float, float]:
    """a × b on scalars (no temporaries in the compiled loops).

    >>> cross(1.0, 0.0, 0.0, 0.0, 1.0, 0.0)
    (0.0, 0.0, 1.0)
    """
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True)
def cholesky_solve(A: np.ndarray, b: np.ndarray) -> bool:
    """Solve A x = b in place for a symmetric positive definite A (n, n): A's lower triangle becomes its Cholesky
    factor L (A = L Lᵀ; the diagonal holds 1 / L_jj), b becomes x. False (A, b partly overwritten) when A is not
    positive definite.

    >>> A, b = np.array([[4.0, 2.0], [2.0, 3.0]]), np.array([2.0, 1.0])
    >>> cholesky_solve(A, b), (b + 0.0).round(6).tolist()
    (True, [0.5, 0.0])
    """
    n = b.shape[0]
    for j in range(n):
        d = A[j, j]
        for k in range(j):
            d -= A[j, k] * A[j, k]
        if not d > 0.0:
            return False
        inv = 1.0 / np.sqrt(d)
        A[j, j] = inv
        for i in range(j + 1, n):
            s = A[i, j]
            for k in range(j):
                s -= A[i, k] * A[j, k]
            A[i, j] = s * inv
    for i in range(n):                 # L y = b
        s = b[i]
        for k in range(i):
            s -= A[i, k] * b[k]
        b[i] = s * A[i, i]
    for i in range(n - 1, -1, -1):     # Lᵀ x = y
        s = b[i]
        for k in range(i + 1, n):
            s -= A[k, i] * b[k]
        b[i] = s * A[i, i]
    return True


# --- forward kinematics -----------------------------------------------------------------------


@njit(cache=True)
def _tool_pose(P: np.ndarray, q: np.ndarray, T: np.ndarray) -> int:
    """T (4, 4) = T_world_tool at q (n,), through two alternating 4×4 buffers (the other frames are not kept)."""
    if not joint_vector_ok(P, q):
        return STATUS_INPUT
    n = q.shape[0]
    buf = np.empty((2, 4, 4))
    _base_pose(P, buf, 0)
    for i in range(1, n + 2):
        _compose(P, i, buf, (i - 1) % 2, i % 2)
        if i <= n:
            _move(P, i, q[i - 1], buf, i % 2)
    last = (n + 1) % 2
    for r in range(4):
        for c in range(4):
            T[r, c] = buf[last, r, c]
    return STATUS_OK if all_finite(T) else STATUS_OVERFLOW


_tool_pose_one = entry(_tool_pose)


@njit(cache=True, parallel=True)
def _tool_pose_batch(P: np.ndarray, Q: np.ndarray, T: np.ndarray) -> int:
    status = np.empty(Q.shape[0], np.int8)
    if Q.shape[0] < PARALLEL_ROWS:
        for k in range(Q.shape[0]):
            status[k] = _tool_pose(P, Q[k], T[k])
    else:
        for k in prange(Q.shape[0]):
            status[k] = _tool_pose(P, Q[k], T[k])
    return first_status(status)


@njit(cache=True)
def _link_poses(P: np.ndarray, q: np.ndarray, poses: np.ndarray) -> int:
    """poses (n+1, 4, 4) = T_world_link_i at q (n,), checked."""
    if not joint_vector_ok(P, q):
        return STATUS_INPUT
    link_frames(P, q, poses)
    return STATUS_OK if all_finite(poses) else STATUS_OVERFLOW


_link_poses_one = entry(_link_poses)


@njit(cache=True, parallel=True)
def _link_poses_batch(P: np.ndarray, Q: np.ndarray, poses: np.ndarray) -> int:
    status = np.empty(Q.shape[0], np.int8)
    if Q.shape[0] < PARALLEL_ROWS:
        for k in range(Q.shape[0]):
            status[k] = _link_poses(P, Q[k], poses[k])
    else:
        for k in prange(Q.shape[0]):
            status[k] = _link_poses(P, Q[k], poses[k])
    return first_status(status)


def link_poses(model: RobotModel, q: np.ndarray) -> np.ndarray:
    """T_world_link_i for i = 0..n (link 0 = base): (n+1, 4, 4) for q (n,), (N, n+1, 4, 4) for q (N, n).

    These are the link frames of the joint representation (the URDF/MJCF `link{i}` frames): joint i+1's
    motion acts on z of frame i. For modified DH they are the DH frames; for standard DH they are not
    (see `dh_frames` for the course's ⁰T_i).

    >>> import toolkit as tk
    >>> model = tk.load_model("planar2r")        # links of 0.5 m and 0.4 m, base rolled +90° about x
    >>> link_poses(model, [0.0, 0.0])[:, :3, 3].round(3).tolist()    # standard DH: frame i sits on axis i
    [[0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [0.5, 0.0, 1.0]]
    """
    poses = np.empty((model.n + 1, 4, 4))
    try:                                    # the lean path: one kernel call
        if q.ndim == 1 and not _link_poses_one(model.kernel_array, q, poses):
            return poses
    except (AttributeError, TypeError):      # not one float64 (n,) configuration: `compiled` normalises (and raises)
        pass
    return compiled(model, _link_poses_one, _link_poses_batch, (model.n + 1, 4, 4), "link_poses", q=q)


def link_poses_batch(model: RobotModel, Q: np.ndarray) -> np.ndarray:
    """`link_poses` of a batch, always (N, n+1, 4, 4) (a single (n,) q gives N = 1).

    >>> import toolkit as tk
    >>> link_poses_batch(tk.load_model("planar2r"), np.zeros(2)).shape
    (1, 3, 4, 4)
    """
    return compiled(model, _link_poses_one, _link_poses_batch, (model.n + 1, 4, 4), "link_poses",
                    q=np.atleast_2d(np.asarray(Q, dtype=float)))


def dh_frames(model: RobotModel, q: np.ndarray) -> np.ndarray:
    """The DH frames T_world_frame_i, i = 0..n, that A_1…A_i place (the course's ⁰T_i, after the base):
    (n+1, 4, 4) or (N, n+1, 4, 4). For standard DH, frame i = link frame i · Trans(x, a_i)·Rot(x, α_i).
    The course's own product A_1⋯A_n of the DH matrices, without the base, is `toolkit.dh.dh_forward_kinematics`
    (tests/test_dh.py holds it equal to `forward_kinematics` between the base and the tool).

    >>> import toolkit as tk
    >>> dh_frames(tk.load_model("ur5"), np.zeros(6)).shape
    (7, 4, 4)
    """
    if model.dh is None:
        raise ValueError(f"{model.name} has no DH table (it was loaded from {model.convention}): use link_poses")
    poses = link_poses(model, q)
    if model.convention == "standard":
        tails = np.stack([np.eye(4)] + [trans("x", row.a) @ rot_h("x", row.alpha) for row in model.dh])
        poses = poses @ tails
    return poses


def forward_kinematics(model: RobotModel, q: np.ndarray) -> np.ndarray:
    """T_world_tool: (4, 4) for q (n,), (N, 4, 4) for q (N, n); computed without forming the other frames.

    >>> import toolkit as tk
    >>> model = tk.load_model("planar2r")        # links of 0.5 m and 0.4 m, base rolled +90° about x
    >>> forward_kinematics(model, [0.0, np.pi / 2])[:3, 3].round(3).tolist()
    [0.5, 0.0, 1.4]
    """
    T = np.empty((4, 4))
    try:                                    # the lean path: one kernel call
        if q.ndim == 1 and not _tool_pose_one(model.kernel_array, q, T):
            return T
    except (AttributeError, TypeError):      # not one float64 (n,) configuration: `compiled` normalises (and raises)
        pass
    return compiled(model, _tool_pose_one, _tool_pose_batch, (4, 4), "forward_kinematics", q=q)


# --- Jacobians ----------------------------------------------------------------------------

Frame = Literal["world", "tool"]


@njit(cache=True)
def point_jacobian(P: np.ndarray, poses: np.ndarray, target: int, point: np.ndarray, tool_axes: bool,
                   J: np.ndarray) -> None:
    """J (6, n): rows [v; ω] of `point` (3,), given in frame poses[target] (target n + 1 = the tool), from the
    frames of `link_frames`; world axes, or the target frame's axes when `tool_axes`. Joints ≥ target give zero
    columns. Column i: [z × (p − o); z] (revolute) or [z; 0] (prismatic), z and o the axis and origin of link
    frame i + 1.

    >>> import toolkit as tk
    >>> P, poses, J = tk.load_model("planar2r").kernel_array, np.empty((4, 4, 4)), np.empty((6, 2))
    >>> link_frames(P, np.zeros(2), poses)
    >>> point_jacobian(P, poses, 3, np.zeros(3), False, J)
    >>> J[2].round(3).tolist()                                  # v_z of the tool, as `jacobian`
    [0.9, 0.4]
    """
    F = poses[target]
    px = F[0, 0] * point[0] + F[0, 1] * point[1] + F[0, 2] * point[2] + F[0, 3]
    py = F[1, 0] * point[0] + F[1, 1] * point[1] + F[1, 2] * point[2] + F[1, 3]
    pz = F[2, 0] * point[0] + F[2, 1] * point[1] + F[2, 2] * point[2] + F[2, 3]
    for i in range(J.shape[1]):
        zx, zy, zz = poses[i + 1, 0, 2], poses[i + 1, 1, 2], poses[i + 1, 2, 2]
        if i >= target:
            for r in range(6):
                J[r, i] = 0.0
        elif P[i + 1, K_REVOLUTE] != 0.0:
            dx, dy, dz = px - poses[i + 1, 0, 3], py - poses[i + 1, 1, 3], pz - poses[i + 1, 2, 3]
            J[0, i], J[1, i], J[2, i] = zy * dz - zz * dy, zz * dx - zx * dz, zx * dy - zy * dx
            J[3, i], J[4, i], J[5, i] = zx, zy, zz
        else:
            J[0, i], J[1, i], J[2, i] = zx, zy, zz
            J[3, i], J[4, i], J[5, i] = 0.0, 0.0, 0.0
    if tool_axes:
        _to_axes(F, J)


@njit(cache=True)
def _to_axes(F: np.ndarray, J: np.ndarray) -> None:
    """Re-express the rows [v; ω] of J (6, n), world axes, in the axes of frame F (4, 4): each block ← Rᵀ block."""
    for i in range(J.shape[1]):
        for block in (0, 3):
            a, b, c = J[block, i], J[block + 1, i], J[block + 2, i]
            for r in range(3):
                J[block + r, i] = F[0, r] * a + F[1, r] * b + F[2, r] * c


@njit(cache=True)
def _jacobian(P: np.ndarray, q: np.ndarray, target: int, point: np.ndarray, tool_axes: bool, J: np.ndarray) -> int:
    """`point_jacobian` at q (n,), checked."""
    if not joint_vector_ok(P, q):
        return STATUS_INPUT
    poses = np.empty((q.shape[0] + 2, 4, 4))
    link_frames(P, q, poses)
    point_jacobian(P, poses, target, point, tool_axes, J)
    return STATUS_OK if all_finite(J) else STATUS_OVERFLOW


_jacobian_one = entry(_jacobian)


@njit(cache=True)
def _tool_jacobian(P: np.ndarray, q: np.ndarray, J: np.ndarray) -> int:
    """`_jacobian` with the default options (the tool origin, world axes): fewer arguments to pass per call."""
    return _jacobian(P, q, P.shape[0] - 1, np.zeros(3), False, J)


_tool_jacobian_one = entry(_tool_jacobian)


@njit(cache=True, parallel=True)
def _jacobian_batch(P: np.ndarray, Q: np.ndarray, target: int, point: np.ndarray, tool_axes: bool,
                    J: np.ndarray) -> int:
    status = np.empty(Q.shape[0], np.int8)
    if Q.shape[0] < PARALLEL_ROWS:
        for k in range(Q.shape[0]):
            status[k] = _jacobian(P, Q[k], target, point, tool_axes, J[k])
    else:
        for k in prange(Q.shape[0]):
            status[k] = _jacobian(P, Q[k], target, point, tool_axes, J[k])
    return first_status(status)


@njit(cache=True)
def _jacobian_dot(P: np.ndarray, q: np.ndarray, qd: np.ndarray, target: int, point: np.ndarray, tool_axes: bool,
                  Jd: np.ndarray) -> int:
    """J̇ (6, n) of `point_jacobian` at (q, q̇), checked (the recursion of `jacobian_dot`)."""
    if not (joint_vector_ok(P, q) and joint_vector_ok(P, qd)):
        return STATUS_INPUT
    n = q.shape[0]
    poses, J = np.empty((n + 2, 4, 4)), np.empty((6, n))
    link_frames(P, q, poses)
    point_jacobian(P, poses, target, point, False, J)
    jacobian_rate(P, poses, target, point, qd, J, Jd)
    if tool_axes:                      # J̇_tool = Rᵀ (J̇ − [ω]× J), ω the target frame's angular velocity
        w = np.zeros(3)
        for i in range(n):
            for r in range(3):
                w[r] += J[3 + r, i] * qd[i]
        for i in range(n):
            for block in (0, 3):
                x, y, z = cross(w[0], w[1], w[2], J[block, i], J[block + 1, i], J[block + 2, i])
                Jd[block, i] -= x
                Jd[block + 1, i] -= y
                Jd[block + 2, i] -= z
        _to_axes(poses[target], Jd)
    return STATUS_OK if all_finite(Jd) else STATUS_OVERFLOW


@njit(cache=True)
def jacobian_rate(P: np.ndarray, poses: np.ndarray, target: int, point: np.ndarray, qd: np.ndarray,
                  J: np.ndarray, Jd: np.ndarray) -> None:
    """Jd (6, n) = J̇ in world axes from the frames, the world Jacobian J of `point` and q̇ (see `jacobian_dot`)."""
    n = qd.shape[0]
    s = np.zeros(6)                    # [ṗ; ω] of the point = J q̇
    for i in range(n):
        for r in range(6):
            s[r] += J[r, i] * qd[i]
    p = np.empty(3)
    for r in range(3):
        p[r] = (poses[target, r, 0] * point[0] + poses[target, r, 1] * point[1] + poses[target, r, 2] * point[2]
                + poses[target, r, 3])
    wx = wy = wz = vx = vy = vz = 0.0      # ω of link i−1; velocity of its point at the origin of frame i
    for i in range(n):
        zx, zy, zz = poses[i + 1, 0, 2], poses[i + 1, 1, 2], poses[i + 1, 2, 2]
        ox, oy, oz = poses[i + 1, 0, 3], poses[i + 1, 1, 3], poses[i + 1, 2, 3]
        dx, dy, dz = cross(wx, wy, wz, zx, zy, zz)                                            # żᵢ = ω × zᵢ
        ux, uy, uz = cross(wx, wy, wz, ox - poses[i, 0, 3], oy - poses[i, 1, 3], oz - poses[i, 2, 3])
        vx, vy, vz = vx + ux, vy + uy, vz + uz                                                # ȯᵢ
        for r in range(6):
            Jd[r, i] = 0.0
        revolute = P[i + 1, K_REVOLUTE] != 0.0
        if i < target and revolute:    # [ż × (p − o) + z × (ṗ − ȯ); ż]
            ax, ay, az = cross(dx, dy, dz, p[0] - ox, p[1] - oy, p[2] - oz)
            bx, by, bz = cross(zx, zy, zz, s[0] - vx, s[1] - vy, s[2] - vz)
            Jd[0, i], Jd[1, i], Jd[2, i] = ax + bx, ay + by, az + bz
            Jd[3, i], Jd[4, i], Jd[5, i] = dx, dy, dz
        elif i < target:               # [ż; 0]
            Jd[0, i], Jd[1, i], Jd[2, i] = dx, dy, dz
        if revolute:
            wx, wy, wz = wx + zx * qd[i], wy + zy * qd[i], wz + zz * qd[i]
        else:
            vx, vy, vz = vx + zx * qd[i], vy + zy * qd[i], vz + zz * qd[i]


_jacobian_dot_one = entry(_jacobian_dot)


@njit(cache=True, parallel=True)
def _jacobian_dot_batch(P: np.ndarray, Q: np.ndarray, QD: np.ndarray, target: int, point: np.ndarray,
                        tool_axes: bool, Jd: np.ndarray) -> int:
    status = np.empty(Q.shape[0], np.int8)
    if Q.shape[0] < PARALLEL_ROWS:
        for k in range(Q.shape[0]):
            status[k] = _jacobian_dot(P, Q[k], QD[k], target, point, tool_axes, Jd[k])
    else:
        for k in prange(Q.shape[0]):
            status[k] = _jacobian_dot(P, Q[k], QD[k], target, point, tool_axes, Jd[k])
    return first_status(status)


_ORIGIN = np.zeros(3)


def _jacobian_options(model: RobotModel, frame: str, link: int | None, point) -> tuple[int, np.ndarray, bool]:
    """(target frame index: link 0..n or n + 1 for the tool, the point (3,), tool axes?) from the public options."""
    if frame != "world" and frame != "tool":
        raise ValueError(f"frame must be 'world' or 'tool', got {frame!r}")
    if link is None:
        target = model.n + 1
    elif isinstance(link, (int, np.integer)) and 0 <= link <= model.n:
        target = int(link)
    else:
        raise ValueError(f"link must be an integer in 0..{model.n} (link frame index, 0 = base) or None (tool), got {link!r}")
    if point is None:
        return target, _ORIGIN, frame == "tool"
    p = np.array(point, dtype=float)
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise ValueError(f"point must be a finite vector of shape (3,) in the target frame, got {p.shape}")
    return target, p, frame == "tool"


def jacobian(model: RobotModel, q: np.ndarray, frame: Frame = "world", *, link: int | None = None,
             point: np.ndarray | None = None) -> np.ndarray:
    """Geometric Jacobian, rows [v; ω] of a point: (6, n) for q (n,), (N, 6, n) for q (N, n).

    The point is the tool origin (``link=None``) or the origin of link frame ``link`` (0..n), or ``point``
    (3,) given in that frame's coordinates. ``frame="world"``: v and ω in world axes (Pinocchio's
    LOCAL_WORLD_ALIGNED); ``frame="tool"``: in the axes of the target frame itself (Pinocchio's LOCAL).

    >>> import toolkit as tk
    >>> model = tk.load_model("planar2r")        # links of 0.5 m and 0.4 m in the world xz plane
    >>> (jacobian(model, [0.0, 0.0])[:3].round(3) + 0.0).tolist()     # v of the tool: along world z
    [[0.0, 0.0], [0.0, 0.0], [0.9, 0.4]]
    """
    J = np.empty((6, model.n))
    try:                                    # the lean path: one kernel call (the default options)
        if link is None and point is None and frame == "world" and q.ndim == 1 and not _tool_jacobian_one(
                model.kernel_array, q, J):
            return J
    except (AttributeError, TypeError):      # not one float64 (n,) configuration: `compiled` normalises (and raises)
        pass
    target, p, tool_axes = _jacobian_options(model, frame, link, point)
    if not _tool_jacobian_one.overloads:    # compile (or load) the lean path's kernel on the first call
        call_entry(_tool_jacobian_one, model.kernel_array, np.zeros(model.n), J)
    return compiled(model, _jacobian_one, _jacobian_batch, (6, model.n), "jacobian", (target, p, tool_axes), q=q)


def jacobian_dot(model: RobotModel, q: np.ndarray, qd: np.ndarray, frame: Frame = "world", *,
                 link: int | None = None, point: np.ndarray | None = None) -> np.ndarray:
    """Time derivative J̇(q, q̇) of `jacobian` (same point, frame and shapes), so that a = J q̈ + J̇ q̇.

    Column i (revolute): d/dt [zᵢ × (p − oᵢ); zᵢ] = [(ωᵢ₋₁ × zᵢ) × (p − oᵢ) + zᵢ × (ṗ − ȯᵢ); ωᵢ₋₁ × zᵢ];
    (prismatic): [ωᵢ₋₁ × zᵢ; 0], with ωᵢ₋₁, ȯᵢ the angular velocity of link i−1 and the velocity of the
    axis point oᵢ. In the tool frame, J̇_tool = Rᵀ(J̇ − [ω]× J) row block by row block.

    >>> import toolkit as tk
    >>> model = tk.load_model("planar2r")
    >>> jacobian_dot(model, [0.0, 0.0], [1.0, 0.0])[:3].round(3).tolist()   # ȧ of the tool: centripetal, −x
    [[-0.9, -0.4], [0.0, 0.0], [0.0, 0.0]]
    """
    target, p, tool_axes = _jacobian_options(model, frame, link, point)
    return compiled(model, _jacobian_dot_one, _jacobian_dot_batch, (6, model.n), "jacobian_dot",
                    (target, p, tool_axes), q=q, qd=qd)


# --- analytic Jacobian (ZYX Euler rates) --------------------------------------------------


def euler_zyx_rate_matrix(angles: np.ndarray) -> np.ndarray:
    """E(α, β, γ) with ω_world = E · (α̇, β̇, γ̇) for R = Rz(α)Ry(β)Rx(γ): columns ẑ, Rz(α)ŷ, Rz(α)Ry(β)x̂, (..., 3, 3).

    >>> (euler_zyx_rate_matrix([0.0, 0.0, 0.0]) + 0.0).tolist()      # columns ẑ, ŷ, x̂
    [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]
    """
    a = np.asarray(angles, dtype=float)
    ca, sa, cb, sb = np.cos(a[..., 0]), np.sin(a[..., 0]), np.cos(a[..., 1]), np.sin(a[..., 1])
    E = np.zeros(a.shape[:-1] + (3, 3))
    E[..., 2, 0] = 1.0
    E[..., 0, 1], E[..., 1, 1] = -sa, ca
    E[..., 0, 2], E[..., 1, 2], E[..., 2, 2] = ca * cb, sa * cb, -sb
    return E


def geometric_to_analytic(J: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """Analytic Jacobian [ṗ; (α̇, β̇, γ̇)] rows from a world-frame geometric one: J_A = diag(I, E⁻¹)·J, (..., 6, n).

    Raises ValueError at the representation's own singularity, cos β ≈ 0 (gimbal lock), where E⁻¹ does not exist.

    >>> J = np.vstack([np.zeros((5, 1)), [[1.0]]])            # a rotation about world z ...
    >>> geometric_to_analytic(J, [0.0, 0.0, 0.0])[3:, 0].tolist()   # ... is a rate of α alone
    [1.0, 0.0, 0.0]
    """
    angles = np.asarray(angles, dtype=float)
    cb = np.abs(np.cos(angles[..., 1]))
    if np.any(cb < GIMBAL_TOL):
        raise ValueError(f"the ZYX-Euler analytic Jacobian does not exist at gimbal lock (|cos β| < {GIMBAL_TOL}), "
                         f"got β = {angles[..., 1][cb < GIMBAL_TOL].ravel()[:3].tolist()} rad")
    J = np.asarray(J, dtype=float)
    E_inv = np.linalg.inv(euler_zyx_rate_matrix(angles))
    return np.concatenate([J[..., :3, :], E_inv @ J[..., 3:, :]], axis=-2)


def analytic_to_geometric(J_A: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """World-frame geometric Jacobian from an analytic (ZYX-rate) one: J = diag(I, E)·J_A, (..., 6, n).

    >>> J_A = np.vstack([np.zeros((3, 1)), [[0.0], [0.0], [1.0]]])     # a rate of γ at α = β = 0 ...
    >>> analytic_to_geometric(J_A, [0.0, 0.0, 0.0])[3:, 0].tolist()    # ... is a rotation about world x
    [1.0, 0.0, 0.0]
    """
    J_A = np.asarray(J_A, dtype=float)
    return np.concatenate([J_A[..., :3, :], euler_zyx_rate_matrix(angles) @ J_A[..., 3:, :]], axis=-2)


def analytic_jacobian(model: RobotModel, q: np.ndarray) -> np.ndarray:
    """Analytic Jacobian of the tool: rows [ṗ_world; ZYX-Euler rates (α̇, β̇, γ̇)], (6, n) or (N, 6, n).

    >>> import toolkit as tk
    >>> analytic_jacobian(tk.load_model("ur5"), np.full(6, 0.3)).shape
    (6, 6)
    """
    J = jacobian(model, q)
    return geometric_to_analytic(J, matrix_to_euler_zyx(forward_kinematics(model, q)[..., :3, :3]))
