"""``ridechaos explore``: the half car in the browser (Panel on the Bokeh server).

The views' data come from :mod:`ridechaos.explore._compute` (pure numerics: dicts of arrays);
:mod:`ridechaos.explore._app` lays them out. Panel and Bokeh are an optional extra:
``pip install "ridechaos[explore]"``.
"""
