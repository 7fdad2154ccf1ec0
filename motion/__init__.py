"""Motion: conservative occupancy, ESDF, A*, Slerp, relaxed IK and f_plan (paper IV-C).

Agent side: sees only depth, intrinsics, camera pose, proprioception and the robot
description; never imports the simulator. The one call the tools make is
:meth:`MotionPlanner.plan` (f_plan) or :meth:`MotionPlanner.plan_from_observation`
(depth frame to trajectory).
"""

from unimanip.motion.esdf import compute_esdf, esdf_at, free_space
from unimanip.motion.grid import VoxelGrid
from unimanip.motion.ik import IKResult, RelaxedIK, RelaxedIKConfig
from unimanip.motion.kinematics import IKSolution, RobotKinematics
from unimanip.motion.occupancy import ExclusionBox, OccupancyConfig, OccupancyMap, build_occupancy
from unimanip.motion.planner import MotionPlanner, PlannedMotion, PlannerConfig
from unimanip.motion.search import SearchResult, astar, heapq_astar, plan_voxel_path

__all__ = [
    "ExclusionBox", "IKResult", "IKSolution", "MotionPlanner", "OccupancyConfig", "OccupancyMap",
    "PlannedMotion", "PlannerConfig", "RelaxedIK", "RelaxedIKConfig", "RobotKinematics",
    "SearchResult", "VoxelGrid", "astar", "build_occupancy", "compute_esdf", "esdf_at",
    "free_space", "heapq_astar", "plan_voxel_path",
]
