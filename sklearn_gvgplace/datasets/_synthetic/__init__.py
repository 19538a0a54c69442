"""The synthetic office-building generator (private).

``_buildings`` makes the buildings (:func:`make_office_building`,
:func:`make_buildings`); ``_layouts`` draws the floor plans of each style,
``_floorplan`` their rooms, walls and doors and the raster, ``_furniture``
the furniture and ``_artefacts`` the look of a scanned map. Its public names
are re-exported from :mod:`sklearn_gvgplace.datasets` only.
"""
