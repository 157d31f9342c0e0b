"""The commands of ``ridechaos``: where each one lives and its one-line help.

A leaf: it imports nothing, so that ``ridechaos --help`` lists the commands without loading any
of them, and any module may read it without an import cycle. ``tests/test_startup.py`` checks
that each line here is the command's own short help.
"""

# name -> (module, attribute, short help)
COMMANDS = {
    "simulate": ("ridechaos.cli._simulate", "simulate",
                 "Simulate one constant speed or one speed profile."),
    "sweep": ("ridechaos.cli._sweep", "sweep",
              "Bifurcation sweep over a speed grid: sections, Lyapunov exponents, classes and "
              "regions."),
    "analyze": ("ridechaos.cli._analyze", "analyze",
                "Analyse one constant speed: class and its evidence, Lyapunov spectrum, 0-1 test, "
                "and the four-panel figures."),
    "reproduce": ("ridechaos.cli._reproduce", "reproduce",
                  "Run the paper's study (constant speed, deceleration, acceleration) and write a "
                  "report."),
    "advise": ("ridechaos.cli._advise", "advise",
               "Speed advice over a hump field: speed windows ranked by comfort."),
    "map": ("ridechaos.cli._advise", "chaos_map_command",
            "Chaos map: the largest Lyapunov exponent and the motion class over speed x a "
            "parameter."),
    "orbit": ("ridechaos.cli._orbit", "orbit",
              "The period-n orbit at one speed by Newton on the stroboscopic map: its section "
              "point, Floquet multipliers and exponents, stability, and the events of one "
              "period."),
    "continue": ("ridechaos.cli._orbit", "continue_command",
                 "Continue a periodic orbit in speed or in a vehicle or road parameter: stability "
                 "along the branch, and the folds, period doublings, tori and grazings on it, "
                 "located."),
    "road": ("ridechaos.cli._roads", "road",
             "Write a road profile (CSV s_m,z_m, a summary and a figure) from a preset, a hump "
             "sequence, an ISO 8608 class or a measured CSV, optionally through a tyre's "
             "envelope."),
    "ride": ("ridechaos.cli._roads", "ride",
             "Passes over a road at constant speeds: ISO 2631-1 comfort (a_w, VDV, MTVV, crest "
             "factor), road holding (dynamic load coefficient, smallest tyre load, time off the "
             "road), peak body acceleration and suspension travel, per speed, with figures."),
    "plan": ("ridechaos.cli._plan", "plan",
             "The speed profile to drive over a road: minimum travel time plus weighted "
             "discomfort, within the speed, acceleration and jerk limits, with the body's peak "
             "acceleration, the tyre loads and the bump stops kept in bounds, found by dynamic "
             "programming over the batched nonlinear simulation, refined on the real pass and "
             "checked by one continuous simulation of the whole pass at every RK4 step."),
    "bumps": ("ridechaos.cli._bumps", "bumps",
              "A crossing speed for every speed bump of a Lanelet2 map (as Autoware writes "
              "them): the fastest constant speed at which the nonlinear car holds the peak "
              "acceleration, tyre load, stop and ISO 2631-1 comfort limits over the whole pass, "
              "beside Autoware's and Apollo's speeds; writes the map with slow_down_speed tags, "
              "Autoware's speed_bump.param.yaml fitted to the bumps, Apollo's flag, a CSV and a "
              "figure."),
    "explore": ("ridechaos.cli._explore", "explore",
                "The half car in the browser: the four panels live for any speed, a bifurcation "
                "diagram to tap and zoom, Floquet multipliers, comfort, and downloads of the data "
                "and the configuration."),
    "basins": ("ridechaos.cli._basins", "basins",
               "Coexisting attractors at one speed: many initial states, each run to its "
               "attractor, polished by Newton where periodic, grouped, with each group's fraction "
               "and its 95 % interval."),
    "info": ("ridechaos.cli._info", "info",
             "What made a ridechaos file: kind, version, git revision, time, configuration."),
    "config": ("ridechaos.cli._info", "config",
               "Print a complete, commented configuration file (use it with --config FILE.toml)."),
}  # fmt: skip
