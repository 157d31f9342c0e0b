"""Bump crossing speeds for autonomous-vehicle stacks (``docs/av-stacks.md``): the fastest
constant speed per bump from the nonlinear half car, beside Autoware's height line and Apollo's
one speed, and the stacks' own parameter files."""

from ridechaos.av._apollo import APOLLO_SPEED_BUMP_LIMIT, apollo_flag_line, apollo_speed
from ridechaos.av._autoware import (
    AutowareParams,
    autoware_speed,
    fit_autoware,
    speed_bump_param_yaml,
    write_speed_bump_param_yaml,
)
from ridechaos.av._bumps import (
    CONSTRAINTS,
    MTVV_LIMIT,
    BumpSpec,
    CrossingLimits,
    admissible_speeds,
    bump_fields,
    bump_road,
    crossing_speeds,
    failures,
    speed_grid,
)
from ridechaos.av._files import bump_rows, plot_crossing_speeds, write_bumps_csv

__all__ = ["BumpSpec", "CrossingLimits", "crossing_speeds", "admissible_speeds", "bump_road",
           "bump_fields", "speed_grid", "failures", "CONSTRAINTS", "MTVV_LIMIT",
           "AutowareParams", "autoware_speed", "fit_autoware", "speed_bump_param_yaml",
           "write_speed_bump_param_yaml", "APOLLO_SPEED_BUMP_LIMIT", "apollo_speed",
           "apollo_flag_line", "bump_rows", "write_bumps_csv", "plot_crossing_speeds"]  # fmt: skip
from ridechaos.av._compare import (
    APOLLO,
    AUTOWARE,
    STACKS,
    KnownBump,
    Stack,
    StackLimits,
    compare_stacks,
    fore_aft_seat,
    road_bumps,
    sickness_doses,
    stack_plan,
    stack_profile,
    stack_speed,
)

__all__ += ["stack_profile", "stack_plan", "compare_stacks", "sickness_doses", "road_bumps",
            "stack_speed", "fore_aft_seat", "KnownBump", "Stack", "StackLimits", "STACKS",
            "AUTOWARE", "APOLLO"]  # fmt: skip
