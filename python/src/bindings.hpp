#pragma once
/// @file bindings.hpp
/// The parts of the extension module dualpose._dualpose, each bound by its own file, and the
/// docstrings they share with docs/python.md.

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "dualpose/cayley_order.hpp"
#include "json/pose_json.hpp"

namespace dualpose::python {

/// convert, cayley, cayley_inverse, tangent, FORMS (core_bindings.cpp).
void bind_core(py::module_& m);
/// integrate, Integrator (integrate_bindings.cpp).
void bind_integrate(py::module_& m);
/// PoseSubscriber, TwistPublisher, set_pose (live_bindings.cpp).
void bind_live(py::module_& m);

/// The Cayley order n; ValueError unless 1 <= n <= CayleyOrder::kMaxOrder.
const CayleyOrder& checked_order(int order);
/// The branch k; ValueError unless 0 <= k < n.
int checked_branch(int branch, const CayleyOrder& order);

/// Every row of `x` (forms `src`) converted to `dst`; ValueError naming the row at fault.
Array convert_array(const py::handle& x, json::Form src, json::Form dst, const CayleyOrder& order, int branch,
                    const char* argument);

namespace docs {
inline constexpr const char* kLayouts = R"doc(Array layouts (float64, any leading batch shape; a JSON null is NaN):
  dual_quaternion      (..., 8)        real w x y z, dual w x y z (real w >= 0 on output)
  matrix               (..., 4, 4)     the homogeneous transform [R rho; 0 0 0 1]
  position_quaternion  (..., 7)        position x y z, orientation w x y z
  dual_tensor          (..., 2, 3, 3)  primal R, dual skew(rho) R
  rodrigues            (..., 6)        vector primal x y z, dual x y z (order n, branch k)
  screw                (..., 12)       angle, displacement, axis primal 3, axis dual 3, point 3, pitch
  exponential          (..., 6)        primal 3, dual 3)doc";

inline constexpr const char* kConvert = R"doc(convert(x, src, dst, *, order=2, branch=0) -> ndarray

Converts poses from form `src` to form `dst`, the whole batch in C++.

x: float64 array of shape (..., *FORMS[src]); the result has shape (..., *FORMS[dst]).
order, branch: of the rodrigues form (input: the order; output: order and branch, NaN where the
branch is singular, e.g. order 1 at a half turn).

Raises ValueError naming the row (e.g. "row 3: dual_quaternion.real: quaternion norm 1.5 is not 1
(tolerance 1e-06)") for an input that is not a valid pose with the CLI's tolerances (README
"Input tolerances"), a NaN where the form has no null, or a wrong shape; TypeError for an input
that is not numbers.

)doc";

inline constexpr const char* kCayley = R"doc(cayley(v, order, *, to="dual_quaternion") -> ndarray

cay_n(v): the pose of the Rodrigues dual vector v of order n (Condurache eq. 3-5).

v: (..., 6) primal x y z, dual x y z. Returns (..., *FORMS[to]). Same as
convert(v, "rodrigues", to, order=order). ValueError for a non-finite v (naming the row).)doc";

inline constexpr const char* kCayleyInverse =
    R"doc(cayley_inverse(pose, order, branch=0, *, form="dual_quaternion") -> ndarray

The Rodrigues dual vector v_k of order n of each pose (Condurache eq. 4): (..., 6), NaN where
branch k is singular. branch="all" gives every branch k = 0..n-1: (..., n, 6), as
`dualpose convert --all-branches`. pose: (..., *FORMS[form]), checked as convert() does.)doc";

inline constexpr const char* kTangent = R"doc(tangent(v, order) -> (S, T)

The tensors S and T of a Rodrigues dual vector of order n (Condurache eq. 8-10; space frame:
v_dot = S w_hat, w_hat = T v_dot), as `dualpose tangent --order n`.

v: (..., 6) primal 3, dual 3. S and T: (..., 2, 3, 3), primal then dual, each row-major 3x3.
S is NaN where it is singular (q_n(s) = 0); T is always defined.)doc";

inline constexpr const char* kIntegrate = R"doc(integrate(samples, *, to="dual_quaternion", **config) -> list[dict]

Runs `dualpose integrate` over `samples`: each a dict of one input line, a twist sample
{"body","stamp_ns","seq","frame","twist":{"primal":[3],"dual":[3]}} or a set-pose line
{"body","stamp_ns","set_pose":POSE_OBJECT}. Returns the output lines as dicts, bit for bit the
CLI's with the same options: {"body","stamp_ns","seq",<form>:<JSON form>} after each accepted
sample, {"error": "..."} for a line that fails (errors="raise": ValueError instead, naming the
sample's index), nothing for a set pose before a body's first sample.

to: a form name or a list of them. config (the CLI's long options, - as _): method, hold, order,
initial (a pose object dict, e.g. {"matrix": [...]}, or its JSON text), max_step, gap_policy,
max_gap_ns, history_s, reorder_window_s. A bad option raises ValueError naming it.)doc";

inline constexpr const char* kIntegrator = R"doc(Integrator(**config)

The stateful form of integrate(): one BodyTimeline per body, the code of the service and of
`dualpose integrate`. config: as integrate()'s (method, hold, order, initial, max_step,
gap_policy, max_gap_ns, history_s, reorder_window_s).)doc";

inline constexpr const char* kPush = R"doc(push(body, stamp_ns, seq, frame, twist) -> str

One twist sample: frame "space" or "body", twist (6,) primal (rad/s) then dual (m/s). Returns the
status ("first_sample", "accepted", "accepted_gap_reset", "accepted_gap_held"); ValueError
"<body>: <status>" when the body rejects it (nothing changes).)doc";

inline constexpr const char* kPushMany =
    R"doc(push_many(bodies, stamps, seqs, frames, twists, *, form="dual_quaternion") -> ndarray

N samples in order, each exactly as push(): bodies a str or N str, stamps (N,) int64, seqs (N,)
unsigned integers, frames "space"/"body" or N of them (or (N,) integers 0 space, 1 body), twists
(N, 6). Returns (N, *FORMS[form]): each sample's body's pose after it. A rejected sample raises
ValueError("row i: <body>: <status>"); the samples before it stay applied.)doc";

inline constexpr const char* kSetPose = R"doc(set_pose(body, stamp_ns, pose, *, form="dual_quaternion") -> str

The body's pose at stamp_ns is `pose` ((*FORMS[form]), checked as convert() does), as a
set-pose line: "started" (a body not started starts there), "applied" or "rewound" (inside the
retained history: re-integrated). ValueError "<body>: <status>" otherwise.)doc";

inline constexpr const char* kPose = R"doc(pose(body, form="dual_quaternion", *, branch=0) -> ndarray

The body's latest pose in `form` (rodrigues: of the integrator's order, branch `branch`).
KeyError for a body that has had no sample.)doc";

inline constexpr const char* kPoseSubscriber =
    R"doc(PoseSubscriber(form="dual_quaternion", *, order=2, branch=0, domain=None, prefix="dualpose/", depth=1000)

Reads the poses dualposed publishes (reliable, transient-local: the latest pose of every body
arrives at once, then every update). Subscribes to <prefix>pose/dual_quaternion and gives each
pose in `form` (order and branch for rodrigues) by the core calls the service uses, so the
numbers are those the service publishes on <prefix>pose/<form>. domain=None: CYCLONEDDS_URI's
domain, else 0 (the CLI's default).

take(timeout=1.0) -> list of (body, stamp_ns, seq, ndarray): every pose received, waiting up to
`timeout` s for the first (the GIL released; Ctrl-C raises KeyboardInterrupt). Iterating yields
the same tuples, waiting as long as it takes.)doc";

inline constexpr const char* kTwistPublisher =
    R"doc(TwistPublisher(*, domain=None, prefix="dualpose/", depth=1000, durability="transient-local")

Writes twist samples on <prefix>twist with the contract's QoS (reliable, keep-last `depth` per
body; transient-local: a (re)started dualposed gets the last `depth` samples).

send(body, stamp_ns, seq, frame, twist): frame "space" or "body", twist (6,) primal then dual.)doc";

inline constexpr const char* kSetPoseLive =
    R"doc(set_pose(body, pose, *, form="dual_quaternion", stamp_ns=None, domain=None, prefix="dualpose/", timeout=10.0)

Tells a running dualposed that body's pose at stamp_ns (default: the wall clock now) is `pose`,
as `dualpose set-pose`: one sample on <prefix>set_pose once the service's reader is matched, and
waits for its acknowledgement (each wait at most `timeout` s; RuntimeError after).)doc";
}  // namespace docs

}  // namespace dualpose::python
