"""Inverse problems on measured motion, as OpenSim's tools do them, in numpy:
inverse kinematics (weighted marker fit per frame), marker registration, inverse
dynamics with external loads, static optimization (min Σa²)."""
from .ik_tasks import IKCoordinateTask, IKTaskSet, read_ik_tasks
from .inverse_dynamics_tool import run_inverse_dynamics, write_generalized_forces
from .inverse_kinematics import IKResult, inverse_kinematics
from .marker_registration import RegisteredMarker, model_with_markers, register_markers
from .static_optimization import StaticOptimizationResult, static_optimization

__all__ = ["IKCoordinateTask", "IKTaskSet", "read_ik_tasks", "IKResult",
           "inverse_kinematics", "run_inverse_dynamics", "write_generalized_forces",
           "RegisteredMarker", "register_markers", "model_with_markers",
           "StaticOptimizationResult", "static_optimization"]
