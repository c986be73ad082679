"""The ISCM maths, pure and ROS-free: geometry, closed form, limits, crank timeline, multibody."""

from iscm_ros.kinematics.closed_form import (crank_motion, loop_closure_residual, MechanismState,
                                             solve_state, solve_states, STATE_FIELDS, TWO_PI,
                                             wrap_angle)
from iscm_ros.kinematics.crank_timeline import CrankTimeline
from iscm_ros.kinematics.geometry import (ASSEMBLY_BRANCHES, check_length, Geometry, GeometryError,
                                          MAX_LENGTH, MIN_COUPLER_FRACTION, MIN_LENGTH,
                                          validate_geometry)
from iscm_ros.kinematics.limits import Extreme, limit_positions, LimitPositions

__all__ = [
    'ASSEMBLY_BRANCHES', 'check_length', 'CrankTimeline', 'crank_motion', 'Extreme',
    'Geometry', 'GeometryError', 'limit_positions', 'LimitPositions', 'loop_closure_residual',
    'MAX_LENGTH', 'MechanismState', 'MIN_COUPLER_FRACTION', 'MIN_LENGTH', 'solve_state',
    'solve_states', 'STATE_FIELDS', 'TWO_PI', 'validate_geometry', 'wrap_angle',
]
