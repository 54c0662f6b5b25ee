"""What the filter sees: obstacle trackers, the robot's state estimate, and delays."""

from c3bf_mj.perception.delays import DelayLine
from c3bf_mj.perception.tracker import ConstantVelocityKalman, ObstaclePerceiver

__all__ = ["DelayLine", "ConstantVelocityKalman", "ObstaclePerceiver"]
