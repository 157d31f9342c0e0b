"""Maps of the autonomous-driving stack: Lanelet2 OSM files as Autoware writes them.

``read_lanelet_map`` gives a map's lanelets (centrelines from their bounds) and its speed bumps
where they cross them (position along the lanelet, length, height, shape, speeds);
``write_with_speeds`` writes a copy of a map with a ``slow_down_speed`` on chosen bumps. Bad maps
raise ``MapError``, one line naming the element.
"""

from ridechaos._lazy import lazy

__getattr__, __dir__, __all__ = lazy(__name__, {
    "Lanelet": "ridechaos.maps._lanelet",
    "LaneletMap": "ridechaos.maps._lanelet",
    "MapBump": "ridechaos.maps._lanelet",
    "MapError": "ridechaos.maps._lanelet",
    "Route": "ridechaos.maps._route",
    "route": "ridechaos.maps._route",
    "trajectory": "ridechaos.maps._trajectory",
    "write_trajectory_csv": "ridechaos.maps._trajectory",
    "TRAJECTORY_FIELDS": "ridechaos.maps._trajectory",
    "read_lanelet_map": "ridechaos.maps._lanelet",
    "write_with_speeds": "ridechaos.maps._write",
})  # fmt: skip
