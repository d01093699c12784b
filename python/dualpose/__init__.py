"""dualpose: rigid-body poses in seven forms, the higher-order Cayley transform, the integrator
of ``dualpose integrate`` and a live DDS client (docs/python.md).

Array layouts (float64, any leading batch shape; a JSON null is NaN)::

  dual_quaternion      (..., 8)        real w x y z, dual w x y z
  matrix               (..., 4, 4)     the homogeneous transform
  position_quaternion  (..., 7)        position x y z, orientation w x y z
  dual_tensor          (..., 2, 3, 3)  primal, dual
  rodrigues            (..., 6)        vector primal x y z, dual x y z (order n, branch k)
  screw                (..., 12)       angle, displacement, axis primal 3, axis dual 3, point 3, pitch
  exponential          (..., 6)        primal 3, dual 3
"""

from ._dualpose import (  # noqa: F401
    FORMS,
    GAP_POLICIES,
    HOLDS,
    METHODS,
    InputError,
    Integrator,
    PoseSubscriber,
    TwistPublisher,
    __version__,
    cayley,
    cayley_inverse,
    convert,
    integrate,
    set_pose,
    tangent,
)

__all__ = [
    "FORMS",
    "GAP_POLICIES",
    "HOLDS",
    "METHODS",
    "InputError",
    "Integrator",
    "PoseSubscriber",
    "TwistPublisher",
    "__version__",
    "cayley",
    "cayley_inverse",
    "convert",
    "integrate",
    "set_pose",
    "tangent",
]
