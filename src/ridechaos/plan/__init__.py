"""Speed planning over a road: ``plan_speed(road, vehicle, limits, grid)`` (docs/planning.md)."""

from ridechaos.plan._planner import (
                                     NoAdmissiblePlan,
                                     PlanGrid,
                                     PlanLimits,
                                     dp_plan,
                                     drive,
                                     plan_speed,
                                     smooth_profile,
                                     stretch_table,
)

__all__ = ["plan_speed", "PlanLimits", "PlanGrid", "NoAdmissiblePlan", "stretch_table",
           "dp_plan", "smooth_profile", "drive"]
